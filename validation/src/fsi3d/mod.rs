//! The `fsi3d` suite (issue 20): the fish in the 3D tank. So far the body's own part: the rod's
//! torsion under a couple at the fin against its static solution (`torsion.rs`), the check
//! that the twist an asymmetric fin's loads put into the body is the rod's, not the
//! coupling's. The published 3D cases (a low-aspect-ratio flapping plate, a flag in uniform
//! flow) and the 2D-against-3D comparison of the same fish are not in it yet (README, "The
//! fish in the 3D tank").

pub mod torsion;

use crate::{Case, SuiteOptions};

const SUITE: &str = "fsi3d";

/// All fsi3d cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    torsion::cases(options)
}
