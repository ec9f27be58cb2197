//! Reader for this format: to be written (see record/mod.rs for the contract).
use super::{ReadError, ReadOptions, Record};
use std::path::Path;

pub fn sniff(_text: &str) -> bool {
    false
}

pub fn read(path: &Path, _text: &str, _opts: &ReadOptions) -> Result<Vec<Record>, ReadError> {
    Err(ReadError::new(path, None, "reader not written yet"))
}
