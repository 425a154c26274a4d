//! flowtank as a library: scenario files, analysis of recorded signals and reports. The
//! `flowtank` binary (`src/main.rs`, `src/commands/`) is a thin CLI over it.

pub mod analysis;
pub mod calibration;
pub mod campaign;
pub mod measured;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sweep;
