//! `flowtank study ...`: studies built on many trials' worth of simulation.
//!
//! - [`bumps`]: the bump study, open loop and each controller per flow model and speed;
//! - [`continuation`]: the U continuation, a bifurcation-style diagram of the response in the
//!   flow speed (one run through the speeds, each started from the previous state).

pub mod bumps;
pub mod continuation;
mod continuation_outputs;
