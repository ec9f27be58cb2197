//! `--damping` as the command line parses it, then the grid it would make.
#![no_main]

mod bound;

use libfuzzer_sys::fuzz_target;
use quakespec::grid::{OscillatorGrid, parse_dampings};

fuzz_target!(|data: &[u8]| {
    match parse_dampings(&String::from_utf8_lossy(data)) {
        Ok(dampings) => {
            let n = dampings.len();
            let grid =
                OscillatorGrid::new(vec![0.1, 1.0], dampings).expect("parsed dampings make a grid");
            assert_eq!(grid.len(), 2 * n);
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
