//! Reader for text: to be written (see record/mod.rs for the contract).
use super::{ReadError, ReadOptions, Record};
use std::path::Path;

pub fn sniff_two_column(_text: &str) -> bool {
    false
}
pub fn sniff_one_column(_text: &str) -> bool {
    false
}
pub fn read_two_column(
    path: &Path,
    _text: &str,
    _opts: &ReadOptions,
) -> Result<Vec<Record>, ReadError> {
    Err(ReadError::new(path, None, "reader not written yet"))
}
pub fn read_one_column(
    path: &Path,
    _text: &str,
    _opts: &ReadOptions,
) -> Result<Vec<Record>, ReadError> {
    Err(ReadError::new(path, None, "reader not written yet"))
}
