//! The hydrodynamic loads a flow model hands to the body.
//!
//! A flow model (elongated-body theory, the immersed-boundary lattice) reads the body's
//! kinematics and fills a [`Loads`]; the rod treats it as a dead load (world-fixed) held
//! constant over its next step.

use serde::{Deserialize, Serialize};

use crate::Vec3;

/// Distributed external loads on a rod, lumped per node (forces) and per element (couples),
/// in world components. Hydrostatic buoyancy and gravity are NOT in here: the rod applies
/// them itself from its section volumes and masses.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Loads {
    /// Force on each node [N] (world), `elements + 1` entries; the entry of a clamped node
    /// goes straight into the clamp reaction.
    pub force_n: Vec<Vec3>,
    /// Couple on each element [N m] (world), `elements` entries (zero for a flow model that
    /// gives forces only).
    pub couple_n_m: Vec<Vec3>,
}

/// Why a [`Loads`] does not fit its rod.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{name}` = {value} is out of range: it must be {expected}")]
pub struct LoadsError {
    /// Which part (`loads.force_n`, `loads.couple_n_m (length)`, ...).
    pub name: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

impl Loads {
    /// Zero loads for a rod of `elements` elements.
    #[must_use]
    pub fn zeros(elements: usize) -> Self {
        Loads {
            force_n: vec![[0.0; 3]; elements + 1],
            couple_n_m: vec![[0.0; 3]; elements],
        }
    }

    /// Zero loads for a midline of `nodes` nodes (`nodes - 1` elements; none for fewer than 2).
    #[must_use]
    pub fn for_nodes(nodes: usize) -> Self {
        Loads {
            force_n: vec![[0.0; 3]; nodes],
            couple_n_m: vec![[0.0; 3]; nodes.saturating_sub(1)],
        }
    }

    /// Number of nodes the loads are for.
    #[must_use]
    pub fn nodes(&self) -> usize {
        self.force_n.len()
    }

    /// Sets every force and couple to zero (keeps the sizes).
    pub fn clear(&mut self) {
        self.force_n.iter_mut().for_each(|f| *f = [0.0; 3]);
        self.couple_n_m.iter_mut().for_each(|c| *c = [0.0; 3]);
    }

    /// Copies `other`'s values into `self` (same sizes: no allocation after the first step).
    pub fn copy_from(&mut self, other: &Loads) {
        self.force_n.clone_from(&other.force_n);
        self.couple_n_m.clone_from(&other.couple_n_m);
    }

    /// Checks sizes against a rod of `elements` elements and that every entry is finite.
    ///
    /// # Errors
    /// [`LoadsError`] naming the wrong length or the first non-finite entry.
    pub fn validate(&self, elements: usize) -> Result<(), LoadsError> {
        if self.force_n.len() != elements + 1 {
            return Err(LoadsError {
                name: "loads.force_n (length)",
                value: self.force_n.len() as f64,
                expected: "elements + 1 entries",
            });
        }
        if self.couple_n_m.len() != elements {
            return Err(LoadsError {
                name: "loads.couple_n_m (length)",
                value: self.couple_n_m.len() as f64,
                expected: "elements entries",
            });
        }
        let bad = |a: &[Vec3]| a.iter().flatten().copied().find(|x| !x.is_finite());
        if let Some(x) = bad(&self.force_n) {
            return Err(LoadsError {
                name: "loads.force_n",
                value: x,
                expected: "finite",
            });
        }
        if let Some(x) = bad(&self.couple_n_m) {
            return Err(LoadsError {
                name: "loads.couple_n_m",
                value: x,
                expected: "finite",
            });
        }
        Ok(())
    }

    /// The resultant force [N].
    #[must_use]
    pub fn total_force_n(&self) -> Vec3 {
        self.force_n
            .iter()
            .fold([0.0; 3], |a, f| [a[0] + f[0], a[1] + f[1], a[2] + f[2]])
    }

    /// Total force [N] and moment [N m] about `point_m` (world), e.g. for a thrust balance.
    #[must_use]
    pub fn resultant(&self, positions_m: &[Vec3], point_m: Vec3) -> (Vec3, Vec3) {
        let add = |a: Vec3, b: Vec3| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        let mut force = [0.0; 3];
        let mut moment = [0.0; 3];
        for (f, x) in self.force_n.iter().zip(positions_m) {
            let r = [x[0] - point_m[0], x[1] - point_m[1], x[2] - point_m[2]];
            let r_x_f = [
                r[1] * f[2] - r[2] * f[1],
                r[2] * f[0] - r[0] * f[2],
                r[0] * f[1] - r[1] * f[0],
            ];
            force = add(force, *f);
            moment = add(moment, r_x_f);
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
        let mut loads = Loads::zeros(4);
        assert!(loads.validate(4).is_ok());
        assert!(loads.validate(5).is_err());
        loads.couple_n_m[2][1] = f64::NAN;
        assert_eq!(
            loads.validate(4).map_err(|e| e.name),
            Err("loads.couple_n_m")
        );
        loads.clear();
        assert!(loads.validate(4).is_ok());
        assert_eq!(Loads::for_nodes(5), Loads::zeros(4));
    }

    #[test]
    fn resultant_moment_of_a_force_pair() {
        let mut loads = Loads::zeros(1);
        loads.force_n[0] = [0.0, 1.0, 0.0];
        loads.force_n[1] = [0.0, -1.0, 0.0];
        let (f, m) = loads.resultant(&[[0.0; 3], [2.0, 0.0, 0.0]], [0.0; 3]);
        assert_eq!(f, [0.0; 3]);
        assert_eq!(m, [0.0, 0.0, -2.0]);
        assert_eq!(loads.total_force_n(), [0.0; 3]);
    }
}
