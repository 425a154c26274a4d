//! The load interface between the body and whatever flow model is plugged in.
//!
//! A flow model (elongated-body theory, drag, the immersed-boundary LBM) reads the rod state,
//! fills an [`ExternalLoads`] each step and hands it to the rod (`Rod::loads_mut`); the rod
//! treats it as a dead load (world-fixed) held constant over its next step.

use serde::{Deserialize, Serialize};

use crate::SimError;
use crate::rod::math::Vec3;

/// Distributed external loads on a rod, lumped per node (forces) and per element (couples),
/// in world components. Hydrostatic buoyancy and gravity are NOT in here: the rod applies
/// them itself from its section volumes and masses.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ExternalLoads {
    /// Force on each node [N] (world), `elements + 1` entries; the entry of the clamped node
    /// goes straight into the clamp reaction.
    pub force_n: Vec<Vec3>,
    /// Couple on each element [N m] (world), `elements` entries.
    pub couple_n_m: Vec<Vec3>,
}

impl ExternalLoads {
    /// Zero loads for a rod of `elements` elements.
    pub fn zeros(elements: usize) -> Self {
        ExternalLoads {
            force_n: vec![[0.0; 3]; elements + 1],
            couple_n_m: vec![[0.0; 3]; elements],
        }
    }

    /// Sets every force and couple to zero (keeps the sizes).
    pub fn clear(&mut self) {
        self.force_n.iter_mut().for_each(|f| *f = [0.0; 3]);
        self.couple_n_m.iter_mut().for_each(|c| *c = [0.0; 3]);
    }

    /// Checks sizes against a rod of `elements` elements and that every entry is finite.
    pub fn validate(&self, elements: usize) -> Result<(), SimError> {
        if self.force_n.len() != elements + 1 {
            return Err(SimError::invalid(
                "loads.force_n (length)",
                self.force_n.len() as f64,
                "elements + 1 entries",
            ));
        }
        if self.couple_n_m.len() != elements {
            return Err(SimError::invalid(
                "loads.couple_n_m (length)",
                self.couple_n_m.len() as f64,
                "elements entries",
            ));
        }
        let bad = |a: &[Vec3]| a.iter().flatten().copied().find(|x| !x.is_finite());
        if let Some(x) = bad(&self.force_n) {
            return Err(SimError::invalid("loads.force_n", x, "finite"));
        }
        if let Some(x) = bad(&self.couple_n_m) {
            return Err(SimError::invalid("loads.couple_n_m", x, "finite"));
        }
        Ok(())
    }

    /// Total force [N] and moment [N m] about `point_m` (world), e.g. for a thrust balance.
    pub fn resultant(&self, positions_m: &[Vec3], point_m: Vec3) -> (Vec3, Vec3) {
        use crate::rod::math::{add, cross, sub};
        let mut force = [0.0; 3];
        let mut moment = [0.0; 3];
        for (f, x) in self.force_n.iter().zip(positions_m) {
            force = add(force, *f);
            moment = add(moment, cross(sub(*x, point_m), *f));
        }
        for c in &self.couple_n_m {
            moment = add(moment, *c);
        }
        (force, moment)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_finiteness_are_checked() {
        let mut loads = ExternalLoads::zeros(4);
        assert!(loads.validate(4).is_ok());
        assert!(loads.validate(5).is_err());
        loads.couple_n_m[2][1] = f64::NAN;
        assert!(matches!(
            loads.validate(4),
            Err(SimError::InvalidParameter { .. })
        ));
        loads.clear();
        assert!(loads.validate(4).is_ok());
    }

    #[test]
    fn resultant_moment_of_a_force_pair() {
        let mut loads = ExternalLoads::zeros(1);
        loads.force_n[0] = [0.0, 1.0, 0.0];
        loads.force_n[1] = [0.0, -1.0, 0.0];
        let (f, m) = loads.resultant(&[[0.0; 3], [2.0, 0.0, 0.0]], [0.0; 3]);
        assert_eq!(f, [0.0; 3]);
        assert_eq!(m, [0.0, 0.0, -2.0]);
    }
}
