//! read_bytes as a run calls it: name rules, binary and own-output checks, sniffing, the
//! reader, and the classification of what no reader recognizes.
#![no_main]

mod bound;

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use quakespec::record::{FileOutcome, ReadOptions, read_bytes};

fuzz_target!(|data: &[u8]| {
    if let FileOutcome::NotRecord { reason } =
        read_bytes(Path::new("fuzz.rec"), data, &ReadOptions::default())
    {
        // Messages are built from the content: they must format too.
        let _ = reason.to_string();
    }
});
