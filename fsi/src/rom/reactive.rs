//! Reactive forces of Lighthill's large-amplitude elongated-body theory.
//!
//! Per unit length (Lighthill 1971; Candelier, Boyer & Leroyer 2011, eq. 2.10 in 2D):
//!   f = -d/dt (m_a w n) + d/ds (m_a w u n) - d/ds (1/2 m_a w^2 t),
//! with m_a = rho pi h^2 / 4, w and u the normal and tangential relative velocities, d/dt
//! following the body section. Integrated over the body, the two d/ds terms leave the
//! momentum flux at the trailing edge; for small amplitudes the mean thrust is Lighthill's
//! (1/2) m_a(L) <(dh/dt)^2 - U^2 (dh/dx)^2> at the tail, which the tests check.
//!
//! Discretisation: node momenta P_i = m_a w n; d/dt by a backward difference between flow
//! steps; the flux G = m_a w u n - 1/2 m_a w^2 t differenced across each node's dual cell
//! (cell faces at segment midpoints, the end faces at the end nodes), so the nodal forces sum
//! exactly to G(tail) - G(head) - d/dt sum(P ds): momentum is moved without loss.

use super::{NodeFrame, add_to, scale};
use crate::flow::{BodyView, Vec3};

/// Momenta of the previous flow step (for d/dt).
#[derive(Debug, Clone, Default)]
pub struct ReactiveState {
    previous: Option<(f64, Vec<Vec3>)>,
}

fn added_mass_per_length(density: f64, height: f64) -> f64 {
    density * std::f64::consts::PI * height * height / 4.0
}

impl ReactiveState {
    /// Adds the reactive forces [N] to `forces`.
    pub(crate) fn add_forces(
        &mut self,
        body: &BodyView<'_>,
        frames: &[NodeFrame],
        density: f64,
        forces: &mut [Vec3],
    ) {
        let n = frames.len();
        let momenta: Vec<Vec3> = frames
            .iter()
            .zip(body.heights_m)
            .map(|(f, &h)| {
                scale(
                    f.normal,
                    added_mass_per_length(density, h) * f.normal_velocity_m_s,
                )
            })
            .collect();
        let flux: Vec<Vec3> = frames
            .iter()
            .zip(body.heights_m)
            .map(|(f, &h)| {
                let ma = added_mass_per_length(density, h);
                let w = f.normal_velocity_m_s;
                let mut g = scale(f.normal, ma * w * f.tangential_velocity_m_s);
                add_to(&mut g, scale(f.tangent, -0.5 * ma * w * w));
                g
            })
            .collect();
        let face = |i: usize| -> Vec3 {
            // Face between node i-1 and i; faces 0 and n are the end nodes themselves.
            if i == 0 {
                flux[0]
            } else if i == n {
                flux[n - 1]
            } else {
                scale(
                    [
                        flux[i - 1][0] + flux[i][0],
                        flux[i - 1][1] + flux[i][1],
                        flux[i - 1][2] + flux[i][2],
                    ],
                    0.5,
                )
            }
        };
        for (i, force) in forces.iter_mut().enumerate().take(n) {
            let (lo, hi) = (face(i), face(i + 1));
            add_to(force, [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]);
        }
        if let Some((t_prev, prev)) = &self.previous {
            let dt = body.time_s - t_prev;
            if dt > 0.0 && prev.len() == n {
                for i in 0..n {
                    let rate = scale(
                        [
                            momenta[i][0] - prev[i][0],
                            momenta[i][1] - prev[i][1],
                            momenta[i][2] - prev[i][2],
                        ],
                        -frames[i].cell_length_m / dt,
                    );
                    add_to(&mut forces[i], rate);
                }
            }
        }
        self.previous = Some((body.time_s, momenta));
    }
}
