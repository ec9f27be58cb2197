//! The design-target reader (`design file`, `scale --target`) on any bytes, in memory.
#![no_main]

mod bound;

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use quakespec::design::target::read_from;

fuzz_target!(|data: &[u8]| {
    match read_from(Path::new("fuzz/target.csv"), data) {
        Ok(spectrum) => {
            // A target that was accepted can be asked for its PSA inside its range.
            if let Some(&t) = spectrum.periods_s.first() {
                let _ = spectrum.psa_g_at(t);
            }
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
