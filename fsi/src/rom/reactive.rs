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

use super::{NodeFrame, add_to, dot, scale};
use crate::flow::{BodyView, Vec3};

/// What the previous flow step left for the time derivatives.
#[derive(Debug, Clone)]
struct Previous {
    time_s: f64,
    /// m_a w n per node.
    momenta: Vec<Vec3>,
    /// The inflow's share -m_a (U . n) n per node.
    fluid_momenta: Vec<Vec3>,
    normals: Vec<Vec3>,
}

/// History of the reactive forces.
#[derive(Debug, Clone, Default)]
pub struct ReactiveState {
    previous: Option<Previous>,
}

fn added_mass_per_length(density: f64, height: f64) -> f64 {
    density * std::f64::consts::PI * height * height / 4.0
}

fn diff(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

impl ReactiveState {
    /// Adds the reactive forces [N] to `forces`. With `added_mass_in_body` the body carries
    /// m_a ds as inertia, so the part -m_a (a . n) n of -d/dt(m_a w n) is left to the body's
    /// implicit step and only the rest is applied: with w n = (v . n) n - (U . n) n,
    /// d/dt(m_a w n) - m_a (a . n) n = m_a [(v . n') n + (v . n) n'] + d/dt(-m_a (U . n) n).
    pub(crate) fn add_forces(
        &mut self,
        body: &BodyView<'_>,
        frames: &[NodeFrame],
        density: f64,
        added_mass_in_body: bool,
        forces: &mut [Vec3],
    ) {
        let n = frames.len();
        let added: Vec<f64> = body
            .heights_m
            .iter()
            .map(|&h| added_mass_per_length(density, h))
            .collect();
        let momenta: Vec<Vec3> = frames
            .iter()
            .zip(&added)
            .map(|(f, &ma)| scale(f.normal, ma * f.normal_velocity_m_s))
            .collect();
        let fluid_momenta: Vec<Vec3> = frames
            .iter()
            .zip(&added)
            .zip(body.velocities_m_s)
            .map(|((f, &ma), v)| {
                let inflow_normal = dot(*v, f.normal) - f.normal_velocity_m_s;
                scale(f.normal, -ma * inflow_normal)
            })
            .collect();
        let flux: Vec<Vec3> = frames
            .iter()
            .zip(&added)
            .map(|(f, &ma)| {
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
        if let Some(prev) = &self.previous {
            let dt = body.time_s - prev.time_s;
            if dt > 0.0 && prev.momenta.len() == n {
                for i in 0..n {
                    let rate = if added_mass_in_body {
                        let normal_rate = scale(diff(frames[i].normal, prev.normals[i]), 1.0 / dt);
                        let v = body.velocities_m_s[i];
                        let mut r = scale(diff(fluid_momenta[i], prev.fluid_momenta[i]), 1.0 / dt);
                        add_to(
                            &mut r,
                            scale(frames[i].normal, added[i] * dot(v, normal_rate)),
                        );
                        add_to(
                            &mut r,
                            scale(normal_rate, added[i] * dot(v, frames[i].normal)),
                        );
                        r
                    } else {
                        scale(diff(momenta[i], prev.momenta[i]), 1.0 / dt)
                    };
                    add_to(&mut forces[i], scale(rate, -frames[i].cell_length_m));
                }
            }
        }
        self.previous = Some(Previous {
            time_s: body.time_s,
            momenta,
            fluid_momenta,
            normals: frames.iter().map(|f| f.normal).collect(),
        });
    }
}
