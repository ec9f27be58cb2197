//! A compute run as a whole: which inputs a shard covers ([`shard`]), the ids its records
//! get whichever shard reads them ([`ids`]), the record of its options and progress kept in
//! the output folder ([`manifest`]) so `--resume` and `merge` can check they continue the
//! same run, and stopping cleanly on a signal ([`interrupt`]).

pub mod collect;
pub mod execute;
pub mod ids;
pub mod inelastic;
pub mod interrupt;
pub mod manifest;
pub mod merge;
pub mod pairs;
pub mod rows;
pub mod shard;
pub mod suite;

pub use execute::{RunConfig, RunError, RunEvent, RunReport, execute};
