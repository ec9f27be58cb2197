//! The rotd.csv and pairs.csv readers (what `suite`, `scale` and `plot` read for pairs) on
//! any bytes, in memory; the first byte picks the reader.
#![no_main]

mod bound;

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use quakespec::output::{pairs_csv, rotd_csv};
use quakespec::stats::PairMeasure;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    if pick % 2 == 0 {
        match rotd_csv::read_from(Path::new("fuzz/rotd.csv"), bytes) {
            Ok(table) => {
                // What was read groups by pair and turns into each measure's spectra
                // without panicking.
                let _ = table.rows_by_pair();
                for m in PairMeasure::ALL {
                    let _ = table.spectra_of(m);
                }
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    } else if let Err(e) = pairs_csv::read_from(Path::new("fuzz/pairs.csv"), bytes) {
        let _ = e.to_string();
    }
});
