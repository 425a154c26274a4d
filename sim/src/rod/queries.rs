//! What sensors read from the rod: directors and tangents at an arc length, the signed lateral
//! bending angle between two arc lengths (a bend sensor), the integral of curvature over an arc
//! range, positions along the body. Arc lengths are rest (material) arc lengths from the clamp.

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::math::{Quat, Vec3, add, cross, dot, norm, scale, sub};
use super::model::{Rod, column};
use super::strains::relative_rotation;
use crate::SimError;

impl Rod {
    fn check_arc(&self, name: &str, s: f64) -> Result<(), SimError> {
        let l = self.length_m();
        if s.is_finite() && (0.0..=l * (1.0 + 1e-12)).contains(&s) {
            Ok(())
        } else {
            Err(SimError::invalid(
                name,
                s,
                &format!("an arc length in [0, {l}] m"),
            ))
        }
    }

    /// Section orientation at arc length `s`: element frames live at element midpoints and are
    /// interpolated geodesically (Q_a Exp(w Log(Q_aᵀQ_b))); between the clamp (s = 0) and the
    /// first midpoint the clamp frame is the other end; beyond the last midpoint the last
    /// element's frame holds.
    pub fn orientation_at(&self, s: f64) -> Result<Quat, SimError> {
        self.check_arc("arc length", s)?;
        let n = self.element_count();
        let dl = self.element_length_m();
        let q = &self.state.orientations;
        let x = s / dl - 0.5; // position in units of element midpoints
        let (a, b, w) = if x < 0.0 {
            (
                self.clamp().orientation,
                q[0],
                (s / (0.5 * dl)).clamp(0.0, 1.0),
            )
        } else {
            let k = (x.floor() as usize).min(n - 1);
            if k + 1 >= n {
                return Ok(q[n - 1]);
            }
            (q[k], q[k + 1], x - k as f64)
        };
        Ok(a.compose(Quat::from_rotation_vector(scale(
            relative_rotation(a, b),
            w,
        ))))
    }

    /// Unit tangent of the section (director d3, world) at arc length `s`.
    pub fn tangent_at(&self, s: f64) -> Result<Vec3, SimError> {
        Ok(column(&self.orientation_at(s)?.to_matrix(), 2))
    }

    /// Position of the centreline at arc length `s` (linear between nodes) [m].
    pub fn position_at(&self, s: f64) -> Result<Vec3, SimError> {
        self.check_arc("arc length", s)?;
        let n = self.element_count();
        let x = s / self.element_length_m();
        let k = (x.floor() as usize).min(n - 1);
        let w = x - k as f64;
        let p = &self.state.positions_m;
        Ok(add(scale(p[k], 1.0 - w), scale(p[k + 1], w)))
    }

    /// Signed bending angle [rad] from the tangent at `s0` to the tangent at `s1`, measured in
    /// the lateral plane of the section at `s0` (the plane normal to its d2, the foil's soft
    /// bending axis): atan2((t0 × t1)·d2, t0·t1) after projecting t1 onto that plane. Positive
    /// when the body bends toward +d1. This is what a bend sensor whose ends rest at s0 and s1
    /// measures.
    pub fn lateral_bending_angle_rad(&self, s0: f64, s1: f64) -> Result<f64, SimError> {
        let q0 = self.orientation_at(s0)?.to_matrix();
        let t0 = column(&q0, 2);
        let axis = column(&q0, 1);
        let t1 = self.tangent_at(s1)?;
        let t1p = sub(t1, scale(axis, dot(t1, axis)));
        if norm(t1p) < 1e-12 {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                cause: "tangent normal to the lateral plane".into(),
            });
        }
        Ok(dot(cross(t0, t1p), axis).atan2(dot(t0, t1p)))
    }

    /// ∫ κ ds over [s0, s1] (material components: vertical bending, lateral bending, twist)
    /// [rad]. Each Voronoi region carries a constant curvature over [midpoint_{j−1}, midpoint_j]
    /// (region 0 over [0, l̂/2]); the last half element is free of bending.
    pub fn integrated_curvature(&self, s0: f64, s1: f64) -> Result<Vec3, SimError> {
        self.check_arc("arc length s0", s0)?;
        self.check_arc("arc length s1", s1)?;
        let (lo, hi, sign) = if s1 >= s0 {
            (s0, s1, 1.0)
        } else {
            (s1, s0, -1.0)
        };
        let dl = self.element_length_m();
        let (_, kappa) = self.strains();
        let mut total = [0.0; 3];
        for (j, k) in kappa.iter().enumerate() {
            let (a, b) = if j == 0 {
                (0.0, 0.5 * dl)
            } else {
                ((j as f64 - 0.5) * dl, (j as f64 + 0.5) * dl)
            };
            let overlap = (hi.min(b) - lo.max(a)).max(0.0);
            total = add(total, scale(*k, overlap));
        }
        Ok(scale(total, sign))
    }
}

#[cfg(test)]
mod tests {
    use super::super::params::{Clamp, RodLayout, RodParams, RodSegment};
    use super::super::section::{Material, SectionProperties};
    use super::*;

    fn bent_rod(curv: f64) -> Rod {
        let m = Material {
            youngs_modulus_pa: 1e9,
            poisson_ratio: 0.3,
            density_kg_m3: 1000.0,
        };
        let layout = RodLayout {
            segments: vec![RodSegment {
                name: "a".into(),
                length_m: 0.2,
                section: SectionProperties::rectangle(&m, 0.001, 0.02, 0.0),
            }],
            elements: 20,
            clamp: Clamp::default(),
        };
        let mut rod = Rod::new(layout, RodParams::default()).expect("valid");
        // Prescribe a uniform lateral arc of curvature `curv` (rotation about d2 = +z).
        let dl = rod.element_length_m();
        let mut state = rod.state().clone();
        let c = rod.clamp().orientation;
        for k in 0..rod.element_count() {
            state.orientations[k] = c.compose(Quat::from_rotation_vector([
                0.0,
                curv * (k as f64 + 0.5) * dl,
                0.0,
            ]));
        }
        rod.set_state(state).expect("valid state");
        rod
    }

    #[test]
    fn bending_angle_of_a_uniform_arc_is_curvature_times_length() {
        let curv = 2.5;
        let rod = bent_rod(curv);
        let (s0, s1) = (0.03, 0.17);
        let angle = rod.lateral_bending_angle_rad(s0, s1).expect("in range");
        assert!((angle - curv * (s1 - s0)).abs() < 1e-12, "{angle}");
        // Positive rotation about d2 = +z turns the tangent from +x toward +y = +d1.
        assert!(rod.tangent_at(0.19).expect("in range")[1] > 0.0);
        let integral = rod.integrated_curvature(0.0, 0.195).expect("in range");
        assert!((integral[1] - curv * 0.195).abs() < 1e-12, "{integral:?}");
        assert!(integral[0].abs() < 1e-14 && integral[2].abs() < 1e-14);
    }

    #[test]
    fn out_of_range_arc_length_is_an_invalid_parameter() {
        let rod = bent_rod(0.0);
        assert!(matches!(
            rod.tangent_at(0.3),
            Err(SimError::InvalidParameter { .. })
        ));
        assert!(matches!(
            rod.integrated_curvature(-0.1, 0.1),
            Err(SimError::InvalidParameter { .. })
        ));
    }
}
