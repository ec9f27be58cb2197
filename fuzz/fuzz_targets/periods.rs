//! `--periods` as the command line parses it (`nga-west2`, `log:MIN:MAX:COUNT`, a list),
//! and a period file's text (`@FILE` is read by `parse_period_list`; the target hands it the
//! bytes instead of a path), then the grid they would make.
#![no_main]

mod bound;

use libfuzzer_sys::fuzz_target;
use quakespec::grid::{OscillatorGrid, parse_period_list, parse_periods};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let periods = match text.trim().strip_prefix('@') {
        Some(list) => parse_period_list(list, "fuzz.periods"),
        None => parse_periods(&text),
    };
    match periods {
        Ok(periods_s) => {
            let n = periods_s.len();
            let grid =
                OscillatorGrid::new(periods_s, vec![0.05]).expect("parsed periods make a grid");
            assert_eq!(grid.len(), n);
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
