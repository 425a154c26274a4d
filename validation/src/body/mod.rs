//! The `body` suite: the Cosserat rod, pneumatics and sensor against analytic and published
//! references.

pub mod actuation;
pub mod plant;
pub mod rod;

use crate::{Case, SuiteOptions};

/// All body cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let mut cases = rod::cases(options);
    cases.extend(actuation::cases(options));
    cases.extend(plant::cases(options));
    cases
}
