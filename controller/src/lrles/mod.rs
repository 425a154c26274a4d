//! The Linear Repetitive Learning Estimation Scheme (eq. 6-8).
//!
//! - [`params`]: p, m, alpha_i, alpha, beta, mu, T, validated at construction;
//! - [`response`]: the continuous LC(jw) evaluated from degree-m Padé factors (the oracle);
//! - [`modal`]: the realisation that is stepped: a sum of first-order modes, each discretised
//!   by Tustin, in f64;
//! - [`design`] (feature `std`): poles and residues of LC(s), i.e. the modal table.
//!
//! LC(s) = -mu b d_p(s) / q_pi(s) with q_pi = (alpha s + 1) d_p - beta n_p (eq. 8), which is the
//! Padé version of the time-domain law alpha xi' + xi = beta sum alpha_i xi(t - iT) - mu b F.

#[cfg(feature = "std")]
pub mod design;
pub mod modal;
pub mod params;
pub mod response;

pub use modal::{LcMode, ModalLc};
pub use params::LrlesParams;
