//! Archives from bytes: the first byte picks the kind (by the name it gets), the rest is the
//! archive; every member goes through read_bytes.
#![no_main]

mod bound;

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use quakespec::record::ReadOptions;
use quakespec::record::archive::read_archive_bytes;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let name = match pick % 4 {
        0 => "fuzz.zip",
        1 => "fuzz.tar",
        2 => "fuzz.tar.gz",
        _ => "fuzz.AT2.gz",
    };
    let _ = read_archive_bytes(Path::new(name), bytes, &ReadOptions::default());
});
