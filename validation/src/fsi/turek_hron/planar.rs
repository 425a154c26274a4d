//! The rod kept in the benchmark's plane (docs/validation/turek-hron.md §11).

use flowtank_sim::rod::{Quat, RodState};

/// The largest out-of-plane component of `state` (positions, velocities, the directors'
/// tilt, the angular velocities about the in-plane directors) that [`planar`] leaves alone.
const PLANAR_TOLERANCE: f64 = 1e-12;

/// `state` projected on the x-y plane, or `None` when it lies in it to
/// [`PLANAR_TOLERANCE`]: the rod is 3D, and the bar's section per unit depth has a twist
/// mode of 0.2 Hz (the torsional inertia of a metre of depth against the plate's torsion
/// stiffness) that the flapping excites parametrically from round-off until the flapping
/// collapses (docs/validation/turek-hron.md §11). The benchmark is 2D: nodes at z = 0,
/// element directors `d3` in the plane, `d2 = +z`, angular velocities about `d2` only.
#[must_use]
pub fn planar(state: &RodState) -> Option<RodState> {
    let off = state
        .positions_m
        .iter()
        .chain(&state.velocities_m_s)
        .map(|p| p[2].abs())
        .chain(state.orientations.iter().map(|q| {
            let m = q.to_matrix();
            m[2][0].abs().max(m[2][2].abs())
        }))
        .chain(
            state
                .angular_velocities_rad_s
                .iter()
                .map(|w| w[0].abs().max(w[2].abs())),
        )
        .fold(0.0_f64, f64::max);
    if off <= PLANAR_TOLERANCE {
        return None;
    }
    let mut out = state.clone();
    for p in out
        .positions_m
        .iter_mut()
        .chain(out.velocities_m_s.iter_mut())
    {
        p[2] = 0.0;
    }
    for q in &mut out.orientations {
        let m = q.to_matrix();
        let angle = m[1][2].atan2(m[0][2]);
        let (s, c) = angle.sin_cos();
        *q = Quat::from_directors([-s, c, 0.0], [0.0, 0.0, 1.0], [c, s, 0.0]);
    }
    for w in &mut out.angular_velocities_rad_s {
        *w = [0.0, w[1], 0.0];
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fsi::turek_hron::fsi2;

    #[test]
    fn planar_removes_the_out_of_plane_drift_and_keeps_the_in_plane_state() {
        let rod = fsi2(20, 8, 1.0).rod().unwrap();
        assert!(planar(rod.state()).is_none());
        let mut tilted = rod.state().clone();
        let angle = 0.3_f64;
        let twist = Quat::from_rotation_vector([0.0, 0.0, angle])
            .compose(Quat::from_rotation_vector([1e-6, 0.0, 0.0]));
        tilted.orientations[3] = twist.compose(tilted.orientations[3]);
        tilted.positions_m[4][2] = 1e-7;
        tilted.angular_velocities_rad_s[2] = [1e-5, 0.5, 1e-5];
        let flat = planar(&tilted).unwrap();
        assert!(planar(&flat).is_none());
        assert_eq!(flat.positions_m[4][2], 0.0);
        assert_eq!(flat.angular_velocities_rad_s[2], [0.0, 0.5, 0.0]);
        let d3 = flat.orientations[3].to_matrix();
        assert!((d3[1][2].atan2(d3[0][2]) - angle).abs() < 1e-5);
    }
}
