//! The text1 reader on any bytes, through read_bytes with the format forced (no sniffing,
//! no classification: every input reaches the reader).
#![no_main]

mod bound;

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use quakespec::record::{Format, ReadOptions, read_bytes};
use quakespec::units::AccelUnit;

fuzz_target!(|data: &[u8]| {
    let opts = ReadOptions {
        format: Some(Format::Text1),
        dt_s: Some(0.01),
        units: Some(AccelUnit::G),
    };
    let _ = read_bytes(Path::new("fuzz.rec"), data, &opts);
});
