//! Internal forces and couples of the rod and their tangent (stiffness) blocks.
//!
//! The rod is hyperelastic with the quadratic strain energy of Gazzola et al. (2018, eq. 2.11)
//! U = Σ_k ½ l̂_k (σ_k − σ̂_k)ᵀ S_k (σ_k − σ̂_k) + Σ_j ½ D̂_j (κ_j − κ̂_j)ᵀ B_j (κ_j − κ̂_j),
//! and the generalised forces are −∂U/∂x_i (world) and −∂U/∂ϑ_k (material, for a right
//! perturbation Q_k ← Q_k Exp(ϑ_k)), i.e. the discrete versions of n' and m' + x' × n of the
//! Simo-Reissner rod (Simo 1985; Simo & Vu-Quoc 1986, the tangent used here):
//!
//! * element shear/stretch stress N = S(σ − σ̂) (+ Kelvin–Voigt part), world n = Q N, nodal
//!   forces ±n, element couple l̂ (Qᵀt) × N;
//! * Voronoi couple m = B(κ − κ̂) − m_active, element couples −J_l⁻¹(ψ) m on the distal and
//!   +J_r⁻¹(ψ) m on the proximal element (ψ = D̂ κ, J the SO(3) Jacobians).
//!
//! Kelvin–Voigt damping (internal viscoelasticity): stresses S(σ − σ̂ + τ_d σ̇) and couples
//! B(κ − κ̂ + τ_d κ̇), with σ̇ ≈ (σ − σ_n)/(α Δt) from the strains at the start of the step, so
//! the dissipated power τ_d σ̇ᵀSσ̇ is ≥ 0.
//!
//! Tangent `K = ∂(−F)/∂u` with u = (ϑ_k, x_{k+1}) per block; the derivative of J⁻¹(ψ) is kept
//! to first order in ψ (exact at ψ = 0; ψ per region is small), which only affects Newton's
//! convergence rate, never the converged solution.

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::blocktri::{BlockTridiagonal, Mat6};
use super::math::{
    Mat3, Quat, Vec3, ZERO3, add, cross, dot, hadamard, half_angle_terms, inverse_jacobians,
    mat_add, mat_diag, mat_mul, mat_scale, mat_t_vec, mat_vec, scale, skew, sub, transpose,
};
use super::model::Rod;
use super::strains::{relative_rotation, shear_strain};

/// Where the internal forces are evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Configuration {
    /// At the configuration held in `ws.positions` / `ws.orientations` (statics, modes).
    Current,
    /// Over the time step from the state at t_n to the end configuration x_n + Δx,
    /// Q_n Exp(Θ) (`ws.step_translation`, `ws.step_rotation`), with strain-averaged stresses
    /// (energy-momentum form, see [`Rod::evaluate`]). Writes the end configuration into
    /// `ws.positions` / `ws.orientations`. Needs [`Rod::store_step_start`] first.
    Step { alpha: f64, time_step_s: f64 },
}

/// What [`Rod::evaluate`] computes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EvalOptions {
    pub configuration: Configuration,
    /// Multiplies gravity/buoyancy and the external loads (static load stepping).
    pub load_scale: f64,
    /// Kelvin–Voigt damping time τ_d [s] (used only in `Configuration::Step`).
    pub damping_time_s: f64,
    /// Also assemble the stiffness blocks into `ws.jacobian` (derivative with respect to the
    /// end configuration), multiplied by `tangent_scale` (the tangent blocks are linear in
    /// the stress, couple and stiffness they are built from, which carry the factor).
    pub jacobian: bool,
    /// Factor on the assembled stiffness (the integrator's α; 1 for statics and modes).
    pub tangent_scale: f64,
}

impl EvalOptions {
    pub fn statics(load_scale: f64, jacobian: bool) -> Self {
        EvalOptions {
            configuration: Configuration::Current,
            load_scale,
            damping_time_s: 0.0,
            jacobian,
            tangent_scale: 1.0,
        }
    }
}

#[inline]
fn add_block(m: &mut Mat6, r0: usize, c0: usize, b: &Mat3, sign: f64) {
    for i in 0..3 {
        for j in 0..3 {
            m[r0 + i][c0 + j] += sign * b[i][j];
        }
    }
}

/// Shear/stretch tangent of element k: with A = [N]× − [t']× S, K_ϑϑ = l̂ A [t']×,
/// K_ϑx± = ±A Qᵀ, K_x±ϑ = ±Q Aᵀ, K_x±x± = Q S Qᵀ / l̂ with the signs of a two-node spring.
fn assemble_shear_tangent(
    jac: &mut BlockTridiagonal,
    k: usize,
    q: &Mat3,
    t_mat: Vec3,
    stress: Vec3,
    s_eff: Vec3,
    l: f64,
) {
    let tx = skew(t_mat);
    let mut a = skew(stress);
    let ts = mat_diag(&tx, s_eff);
    for i in 0..3 {
        for j in 0..3 {
            a[i][j] -= ts[i][j];
        }
    }
    let qt = transpose(q);
    let k_tt = mat_scale(&mat_mul(&a, &tx), l);
    let k_tx = mat_mul(&a, &qt);
    let k_xt = transpose(&k_tx);
    let cmat = mat_scale(&mat_mul(&mat_diag(q, s_eff), &qt), 1.0 / l);
    add_block(&mut jac.diag[k], 0, 0, &k_tt, 1.0);
    add_block(&mut jac.diag[k], 0, 3, &k_tx, 1.0);
    add_block(&mut jac.diag[k], 3, 0, &k_xt, 1.0);
    add_block(&mut jac.diag[k], 3, 3, &cmat, 1.0);
    if k > 0 {
        add_block(&mut jac.lower[k], 0, 3, &k_tx, -1.0);
        add_block(&mut jac.lower[k], 3, 3, &cmat, -1.0);
        add_block(&mut jac.upper[k - 1], 3, 0, &k_xt, -1.0);
        add_block(&mut jac.upper[k - 1], 3, 3, &cmat, -1.0);
        add_block(&mut jac.diag[k - 1], 3, 3, &cmat, 1.0);
    }
}

/// Bend/twist tangent of Voronoi region j (elements a = j−1, b = j): with
/// H_b = J_l⁻¹ B/D̂ + ½[m]×, H_a = J_r⁻¹ B/D̂ − ½[m]×: K_bb = H_b J_r⁻¹, K_ba = −H_b J_l⁻¹,
/// K_ab = −H_a J_r⁻¹, K_aa = H_a J_l⁻¹ (region 0: only K_bb, the clamp does not move).
fn assemble_bend_tangent(
    jac: &mut BlockTridiagonal,
    j: usize,
    jl: &Mat3,
    jr: &Mat3,
    m: Vec3,
    b_over_d: Vec3,
) {
    let half_m = skew(scale(m, 0.5));
    let h_b = mat_add(&mat_diag(jl, b_over_d), &half_m);
    let mut h_a = mat_diag(jr, b_over_d);
    for i in 0..3 {
        for k in 0..3 {
            h_a[i][k] -= half_m[i][k];
        }
    }
    add_block(&mut jac.diag[j], 0, 0, &mat_mul(&h_b, jr), 1.0);
    if j > 0 {
        add_block(&mut jac.lower[j], 0, 0, &mat_mul(&h_b, jl), -1.0);
        add_block(&mut jac.upper[j - 1], 0, 0, &mat_mul(&h_a, jr), -1.0);
        add_block(&mut jac.diag[j - 1], 0, 0, &mat_mul(&h_a, jl), 1.0);
    }
}

impl Rod {
    /// Caches what [`Configuration::Step`] needs from the state at t_n: orientations as
    /// matrices, shear strains Γ_n and relative rotations ψ_n.
    pub(crate) fn store_step_start(&mut self) {
        let n = self.element_count();
        let s = &self.state;
        for k in 0..n {
            let q = s.orientations[k].to_matrix();
            self.ws.shear_start[k] = shear_strain(
                &q,
                s.positions_m[k],
                s.positions_m[k + 1],
                self.elements[k].rest_length_m,
            );
            self.ws.rotations_start[k] = q;
            let qa = if k == 0 {
                self.layout.clamp.orientation
            } else {
                s.orientations[k - 1]
            };
            self.ws.psi_start[k] = relative_rotation(qa, s.orientations[k]);
        }
    }

    /// Generalised forces: `ws.node_force` (world, total incl. gravity, buoyancy and loads)
    /// and `ws.element_torque` (material); with `opt.jacobian`, K into `ws.jacobian`.
    ///
    /// In `Configuration::Step` the stresses come from the α-average of the strains at the
    /// two ends of the step, N = S((1−α)Γ_n + αΓ_{n+1} − Γ̂) + τ_d S (Γ_{n+1} − Γ_n)/Δt, and
    /// are applied through the averaged operator: with R = Qᵀ, R̄ = (R_n + R_{n+1})/2 and
    /// t̄ = (t_n + t_{n+1})/2 the identity Γ_{n+1} − Γ_n = R̄ Δt + (Exp(−Θ) − I) R_n t̄ holds
    /// exactly, so the nodal forces ∓R̄ᵀN and the couple −l̂ A(Θ, R_n t̄)ᵀ N (A from
    /// (Exp(−Θ) − I) v = A Θ) do work equal to −ΔU for α = ½: the shear/stretch part is
    /// exactly energy conserving (Simo & Tarnow 1992, ZAMP 43:757; Simo, Tarnow & Doblaré
    /// 1995, IJNME 38:1431). Evaluating the stiff stretch at the midpoint configuration
    /// instead (plain implicit midpoint) creates a spurious compression ~EA Θ²/8 in every
    /// rotating element and destabilises the scheme. Bending uses the averaged ψ with the
    /// SO(3) Jacobians at that average (exact for planar bending).
    pub(crate) fn evaluate(&mut self, opt: EvalOptions) {
        for j in 0..self.elements.len() {
            self.ws.active_couple[j] = self.voronoi_active_couple(j);
        }
        let Rod {
            elements,
            voronoi,
            rest_shear,
            rest_curvature,
            loads,
            ws,
            layout,
            state,
            ..
        } = self;
        let n = elements.len();
        let (alpha, dt) = match opt.configuration {
            Configuration::Current => (1.0, f64::INFINITY),
            Configuration::Step { alpha, time_step_s } => (alpha, time_step_s),
        };
        let stepping = matches!(opt.configuration, Configuration::Step { .. });
        let rate = if stepping {
            opt.damping_time_s / dt
        } else {
            0.0
        };
        // Tangent is taken with respect to the end configuration: d(average)/d(end) = α.
        let stiff_factor = if stepping { 1.0 + rate / alpha } else { 1.0 };
        if stepping {
            for i in 0..=n {
                ws.positions[i] = add(state.positions_m[i], ws.step_translation[i]);
            }
            for k in 0..n {
                ws.orientations[k] =
                    state.orientations[k].compose(Quat::from_rotation_vector(ws.step_rotation[k]));
            }
        }
        for k in 0..n {
            ws.rotations[k] = ws.orientations[k].to_matrix();
        }
        for f in ws.node_force.iter_mut() {
            *f = ZERO3;
        }
        for t in ws.element_torque.iter_mut() {
            *t = ZERO3;
        }
        if opt.jacobian {
            ws.jacobian.clear();
        }
        // Gravity, buoyancy and external loads (dead loads: their potential is linear, so
        // any consistent evaluation conserves energy).
        let ls = opt.load_scale;
        for k in 0..n {
            let half = scale(elements[k].net_weight_n, 0.5 * ls);
            ws.node_force[k] = add(ws.node_force[k], half);
            ws.node_force[k + 1] = add(ws.node_force[k + 1], half);
        }
        for (f, ext) in ws.node_force.iter_mut().zip(&loads.force_n) {
            *f = add(*f, scale(*ext, ls));
        }
        for k in 0..n {
            let couple_material = mat_t_vec(&ws.rotations[k], scale(loads.couple_n_m[k], ls));
            ws.element_torque[k] = add(ws.element_torque[k], couple_material);
            if opt.jacobian {
                // δ(Qᵀc) = [Qᵀc]× δϑ for a world-fixed couple c, so K gets −[Qᵀc]×.
                add_block(
                    &mut ws.jacobian.diag[k],
                    0,
                    0,
                    &skew(couple_material),
                    -opt.tangent_scale,
                );
            }
        }
        // Shear/stretch of each element.
        for k in 0..n {
            let e = &elements[k];
            let l = e.rest_length_m;
            let q_end = &ws.rotations[k];
            let sigma_end = shear_strain(q_end, ws.positions[k], ws.positions[k + 1], l);
            let s_eff = scale(e.shear_stiffness_n, stiff_factor);
            if stepping {
                let sigma_n = ws.shear_start[k];
                let sigma_bar = add(scale(sigma_n, 1.0 - alpha), scale(sigma_end, alpha));
                let strain = add(
                    sub(sigma_bar, rest_shear[k]),
                    scale(sub(sigma_end, sigma_n), rate),
                );
                let stress = hadamard(e.shear_stiffness_n, strain);
                let q_n = &ws.rotations_start[k];
                let q_bar = mat_scale(&mat_add(q_n, q_end), 0.5);
                let n_world = mat_vec(&q_bar, stress);
                ws.node_force[k + 1] = sub(ws.node_force[k + 1], n_world);
                ws.node_force[k] = add(ws.node_force[k], n_world);
                // v = R_n t̄; couple −l̂ Aᵀ N = l̂ (s v × N − c₂ (Θ × v) × N).
                let t_bar = scale(
                    add(
                        sub(state.positions_m[k + 1], state.positions_m[k]),
                        sub(ws.positions[k + 1], ws.positions[k]),
                    ),
                    0.5 / l,
                );
                let v = mat_t_vec(q_n, t_bar);
                let theta = ws.step_rotation[k];
                // sin θ/θ = 2 k w and (1 − cos θ)/θ² = 2 k² from the half-angle terms
                // (w, k) = (cos(θ/2), sin(θ/2)/θ) of Exp(Θ).
                let (w, kh) = half_angle_terms(dot(theta, theta));
                let (s1, c2) = (2.0 * kh * w, 2.0 * kh * kh);
                let couple = sub(
                    scale(cross(v, stress), s1),
                    scale(cross(cross(theta, v), stress), c2),
                );
                ws.element_torque[k] = add(ws.element_torque[k], scale(couple, l));
                if opt.jacobian {
                    let t_mat = [sigma_bar[0], sigma_bar[1], sigma_bar[2] + 1.0];
                    assemble_shear_tangent(
                        &mut ws.jacobian,
                        k,
                        &q_bar,
                        t_mat,
                        scale(stress, opt.tangent_scale),
                        scale(s_eff, opt.tangent_scale),
                        l,
                    );
                }
            } else {
                let strain = sub(sigma_end, rest_shear[k]);
                let stress = hadamard(e.shear_stiffness_n, strain);
                let n_world = mat_vec(q_end, stress);
                let t_mat = [sigma_end[0], sigma_end[1], sigma_end[2] + 1.0];
                ws.node_force[k + 1] = sub(ws.node_force[k + 1], n_world);
                ws.node_force[k] = add(ws.node_force[k], n_world);
                ws.element_torque[k] = add(ws.element_torque[k], scale(cross(t_mat, stress), l));
                if opt.jacobian {
                    assemble_shear_tangent(
                        &mut ws.jacobian,
                        k,
                        q_end,
                        t_mat,
                        scale(stress, opt.tangent_scale),
                        scale(s_eff, opt.tangent_scale),
                        l,
                    );
                }
            }
        }
        // Bend/twist of each Voronoi region (j = 0: clamp frame ↔ element 0).
        let clamp_q = layout.clamp.orientation;
        for j in 0..n {
            let vd = &voronoi[j];
            let qa = if j == 0 {
                clamp_q
            } else {
                ws.orientations[j - 1]
            };
            let psi_end = relative_rotation(qa, ws.orientations[j]);
            let d = vd.rest_length_m;
            let (psi, strain) = if stepping {
                let psi_n = ws.psi_start[j];
                let psi_bar = add(scale(psi_n, 1.0 - alpha), scale(psi_end, alpha));
                (
                    psi_bar,
                    add(
                        sub(scale(psi_bar, 1.0 / d), rest_curvature[j]),
                        scale(sub(psi_end, psi_n), rate / d),
                    ),
                )
            } else {
                (psi_end, sub(scale(psi_end, 1.0 / d), rest_curvature[j]))
            };
            let m = sub(
                hadamard(vd.bending_stiffness_n_m2, strain),
                ws.active_couple[j],
            );
            let (jl, jr) = inverse_jacobians(psi);
            ws.element_torque[j] = sub(ws.element_torque[j], mat_vec(&jl, m));
            let g_a = mat_vec(&jr, m);
            if j > 0 {
                ws.element_torque[j - 1] = add(ws.element_torque[j - 1], g_a);
            } else {
                ws.clamp_couple_material = g_a;
            }
            if opt.jacobian {
                assemble_bend_tangent(
                    &mut ws.jacobian,
                    j,
                    &jl,
                    &jr,
                    scale(m, opt.tangent_scale),
                    scale(
                        vd.bending_stiffness_n_m2,
                        opt.tangent_scale * stiff_factor / d,
                    ),
                );
            }
        }
    }

    /// Clamp reaction from the forces last evaluated: the clamped node's force balance (node 0
    /// does not move, so the clamp supplies −F_0) and the couple of the clamp's Voronoi spring.
    pub(crate) fn update_clamp_reaction(&mut self) {
        let q_c = self.layout.clamp.orientation.to_matrix();
        self.clamp_reaction.force_n = scale(self.ws.node_force[0], -1.0);
        self.clamp_reaction.moment_n_m = scale(mat_vec(&q_c, self.ws.clamp_couple_material), -1.0);
    }

    /// Elastic strain energy of the current state [J] (without the damping and active parts).
    pub fn strain_energy_j(&self) -> f64 {
        let s = &self.state;
        let mut u = 0.0;
        for (k, e) in self.elements.iter().enumerate() {
            let sigma = shear_strain(
                &s.orientations[k].to_matrix(),
                s.positions_m[k],
                s.positions_m[k + 1],
                e.rest_length_m,
            );
            let d = sub(sigma, self.rest_shear[k]);
            u += 0.5 * e.rest_length_m * super::math::dot(d, hadamard(e.shear_stiffness_n, d));
        }
        for (j, vd) in self.voronoi.iter().enumerate() {
            let qa = if j == 0 {
                self.layout.clamp.orientation
            } else {
                s.orientations[j - 1]
            };
            let kappa = scale(
                relative_rotation(qa, s.orientations[j]),
                1.0 / vd.rest_length_m,
            );
            let d = sub(kappa, self.rest_curvature[j]);
            u += 0.5
                * vd.rest_length_m
                * super::math::dot(d, hadamard(vd.bending_stiffness_n_m2, d));
        }
        u
    }

    /// Kinetic energy [J]: ½ Σ m_i |v_i|² + ½ Σ ωᵀ J ω.
    pub fn kinetic_energy_j(&self) -> f64 {
        let s = &self.state;
        let mut t = 0.0;
        for (m, v) in self.node_mass_kg.iter().zip(&s.velocities_m_s).skip(1) {
            t += 0.5 * m * super::math::dot(*v, *v);
        }
        for (e, w) in self.elements.iter().zip(&s.angular_velocities_rad_s) {
            t += 0.5 * super::math::dot(*w, hadamard(e.rotary_inertia_kg_m2, *w));
        }
        t
    }

    /// Potential energy of gravity and buoyancy [J] (zero at the clamp point).
    pub fn gravity_energy_j(&self) -> f64 {
        let s = &self.state;
        let x0 = self.layout.clamp.position_m;
        let mut p = 0.0;
        for (k, e) in self.elements.iter().enumerate() {
            let mid = scale(
                add(sub(s.positions_m[k], x0), sub(s.positions_m[k + 1], x0)),
                0.5,
            );
            p -= super::math::dot(e.net_weight_n, mid);
        }
        p
    }

    /// Strains of the current state: shear/stretch per element and curvature per Voronoi
    /// region (material components).
    pub fn strains(&self) -> (Vec<Vec3>, Vec<Vec3>) {
        let s = &self.state;
        let shear = (0..self.element_count())
            .map(|k| {
                shear_strain(
                    &s.orientations[k].to_matrix(),
                    s.positions_m[k],
                    s.positions_m[k + 1],
                    self.elements[k].rest_length_m,
                )
            })
            .collect();
        let curv = (0..self.element_count())
            .map(|j| {
                let qa = if j == 0 {
                    self.layout.clamp.orientation
                } else {
                    s.orientations[j - 1]
                };
                scale(
                    relative_rotation(qa, s.orientations[j]),
                    1.0 / self.voronoi[j].rest_length_m,
                )
            })
            .collect();
        (shear, curv)
    }
}

#[cfg(test)]
mod tests {
    use super::super::math::Quat;
    use super::super::params::{Clamp, RodLayout, RodParams, RodSegment};
    use super::super::section::{Material, SectionProperties};
    use super::*;

    fn test_rod(n: usize) -> Rod {
        let m = Material {
            youngs_modulus_pa: 2.0e6,
            poisson_ratio: 0.4,
            density_kg_m3: 1100.0,
        };
        let a = SectionProperties::rectangle(&m, 0.004, 0.012, 0.0);
        let b = SectionProperties::rectangle(&m, 0.006, 0.010, 0.0);
        let layout = RodLayout {
            segments: vec![
                RodSegment {
                    name: "a".into(),
                    length_m: 0.05,
                    section: a,
                },
                RodSegment {
                    name: "b".into(),
                    length_m: 0.07,
                    section: b,
                },
            ],
            elements: n,
            clamp: Clamp::default(),
        };
        Rod::new(layout, RodParams::default()).expect("valid rod")
    }

    /// A generic, strongly deformed configuration (rotations of ~0.3 rad between elements,
    /// shear and stretch of a few percent).
    fn deform(rod: &mut Rod) {
        let n = rod.element_count();
        for k in 0..n {
            let f = k as f64;
            rod.ws.orientations[k] =
                Quat::from_rotation_vector([0.3 * (0.7 * f).sin(), 0.2 * f, 0.1 * f.cos()]);
        }
        let mut x = rod.clamp().position_m;
        rod.ws.positions[0] = x;
        for k in 0..n {
            let dir = add(
                mat_vec(&rod.ws.orientations[k].to_matrix(), [0.02, -0.03, 1.03]),
                [0.0, 0.01 * k as f64, 0.0],
            );
            x = add(x, scale(dir, rod.elements[k].rest_length_m));
            rod.ws.positions[k + 1] = x;
        }
        for k in 0..n {
            rod.active_moment[k] = [1e-5 * k as f64, -2e-5, 3e-6];
            rod.rest_curvature[k] = [0.1, -0.2 * k as f64, 0.05];
        }
        rod.loads.couple_n_m[1] = [1e-4, 2e-4, -3e-4];
    }

    /// Total potential Π = U − (active) − loads, whose negative gradient the forces must be.
    fn potential(rod: &Rod) -> f64 {
        let mut r = rod.clone();
        r.state.positions_m = r.ws.positions.clone();
        r.state.orientations = r.ws.orientations.clone();
        let mut p = r.strain_energy_j() + r.gravity_energy_j();
        // Active couple is linear in κ: its potential is −Σ D̂ m_aᵀ κ.
        let (_, curv) = r.strains();
        for j in 0..r.element_count() {
            let a = r.voronoi_active_couple(j);
            p -= r.voronoi[j].rest_length_m * super::super::math::dot(a, curv[j]);
        }
        p
    }

    #[test]
    fn forces_are_the_negative_gradient_of_the_energy() {
        let mut rod = test_rod(6);
        rod.loads.couple_n_m[1] = [0.0; 3];
        deform(&mut rod);
        rod.loads.couple_n_m[1] = [0.0; 3];
        rod.evaluate(EvalOptions::statics(1.0, false));
        let f = rod.ws.node_force.clone();
        let t = rod.ws.element_torque.clone();
        let h = 1e-7;
        for i in 1..=rod.element_count() {
            for a in 0..3 {
                let mut p = rod.clone();
                p.ws.positions[i][a] += h;
                let mut m = rod.clone();
                m.ws.positions[i][a] -= h;
                let grad = (potential(&p) - potential(&m)) / (2.0 * h);
                assert!(
                    (f[i][a] + grad).abs() < 1e-6 * (1.0 + grad.abs()),
                    "node {i} axis {a}: {} vs {}",
                    f[i][a],
                    -grad
                );
            }
        }
        for k in 0..rod.element_count() {
            for a in 0..3 {
                let mut e = ZERO3;
                e[a] = h;
                let mut p = rod.clone();
                p.ws.orientations[k] = p.ws.orientations[k].compose(Quat::from_rotation_vector(e));
                let mut m = rod.clone();
                m.ws.orientations[k] =
                    m.ws.orientations[k].compose(Quat::from_rotation_vector(scale(e, -1.0)));
                let grad = (potential(&p) - potential(&m)) / (2.0 * h);
                assert!(
                    (t[k][a] + grad).abs() < 1e-6 * (1.0 + grad.abs()),
                    "element {k} axis {a}: {} vs {}",
                    t[k][a],
                    -grad
                );
            }
        }
    }

    /// The tangent blocks against central differences of the forces. The J⁻¹ derivative is
    /// kept to first order, so the comparison allows an error of O(|ψ|²) relative.
    #[test]
    fn tangent_blocks_match_finite_differences_of_the_forces() {
        let mut rod = test_rod(5);
        deform(&mut rod);
        rod.evaluate(EvalOptions::statics(1.0, true));
        let jac = rod.ws.jacobian.clone();
        let n = rod.element_count();
        let h = 1e-7;
        let gen_force = |r: &Rod| -> Vec<[f64; 6]> {
            (0..n)
                .map(|k| {
                    let t = r.ws.element_torque[k];
                    let f = r.ws.node_force[k + 1];
                    [t[0], t[1], t[2], f[0], f[1], f[2]]
                })
                .collect()
        };
        let mut max_err: f64 = 0.0;
        let mut max_entry: f64 = 0.0;
        for col_block in 0..n {
            for c in 0..6 {
                let perturb = |sign: f64| {
                    let mut r = rod.clone();
                    if c < 3 {
                        let mut e = ZERO3;
                        e[c] = sign * h;
                        r.ws.orientations[col_block] =
                            r.ws.orientations[col_block].compose(Quat::from_rotation_vector(e));
                    } else {
                        r.ws.positions[col_block + 1][c - 3] += sign * h;
                    }
                    r.evaluate(EvalOptions::statics(1.0, false));
                    gen_force(&r)
                };
                let (fp, fm) = (perturb(1.0), perturb(-1.0));
                for row_block in 0..n {
                    let blk = if row_block == col_block {
                        Some(&jac.diag[row_block])
                    } else if row_block + 1 == col_block {
                        Some(&jac.upper[row_block])
                    } else if row_block == col_block + 1 {
                        Some(&jac.lower[row_block])
                    } else {
                        None
                    };
                    for r in 0..6 {
                        let fd = -(fp[row_block][r] - fm[row_block][r]) / (2.0 * h);
                        let an = blk.map_or(0.0, |b| b[r][c]);
                        max_err = max_err.max((fd - an).abs());
                        max_entry = max_entry.max(fd.abs());
                    }
                }
            }
        }
        assert!(
            max_err < 2e-2 * max_entry,
            "max tangent error {max_err} vs max entry {max_entry}"
        );
    }
}
