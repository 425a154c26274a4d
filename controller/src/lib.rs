//! Controllers of the soft robotic fish, as the paper specifies them (sign error corrected).
//!
//! Blocks, each stepped once per control tick (1 kHz in the paper):
//! - [`reference`]: the envelope reference q*(t) (eq. 1);
//! - [`envelope`]: the bending-angle envelope (the paper's sliding max of |angle|, or the lab
//!   target's smoothed newest peak);
//! - [`feedback`]: the error e = q - q* and the filtered feedback signal F (eq. 2);
//! - [`pid`]: the PID block in both parameterisations (eq. 3-5);
//! - [`pade`] and [`lrles`]: the Padé-approximated repetitive learning filter LC(s) (eq. 6-8)
//!   and its modal, per-mode Tustin realisation;
//! - [`tracking`]: PID and PID-LRLES (eq. 9, corrected) with one anti-windup for both;
//! - [`valves`]: the antagonistic valve rhythm (flapping frequency, duty, co-contraction);
//! - [`presets`]: the paper's gains (Table 2) and designs that do learn the fundamental.
//!
//! The crate is `no_std` (with `alloc` for construction-time buffers); stepping never allocates.
//! With the `std` feature it also carries the design maths ([`lrles::design`]) and the gain
//! pre-validation report ([`report`]).
#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

pub mod block;
#[cfg(feature = "std")]
pub mod build;
pub mod envelope;
pub mod error;
pub mod feedback;
pub mod lrles;
pub mod pade;
pub mod pid;
pub mod presets;
pub mod reference;
#[cfg(feature = "std")]
pub mod report;
pub mod saturation;
pub mod tracking;
pub mod valves;

pub use error::ControllerError;
pub use num_complex::Complex64;
