//! The spectra.csv reader (what `suite`, `scale`, `plot` and `merge` read back) on any
//! bytes, in memory.
#![no_main]

mod bound;

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use quakespec::output::spectra_csv::read_from;

fuzz_target!(|data: &[u8]| {
    match read_from(Path::new("fuzz/spectra.csv"), data) {
        Ok(table) => {
            // What was read groups by record without panicking.
            let _ = table.points_by_record();
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
