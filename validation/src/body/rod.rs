//! (being written)
use crate::{Case, SuiteOptions};
/// Cases.
pub fn cases(_options: SuiteOptions) -> Vec<Case> {
    Vec::new()
}
