//! Implicit time stepping and static equilibrium of the rod.
//!
//! Dynamics: the one-parameter family of implicit Lie-group midpoint schemes (Simo & Wong 1991,
//! "Unconditionally stable algorithms for rigid body dynamics", and Simo & Vu-Quoc 1988 for
//! rods). Unknowns per step are the node displacements Δx_i and the material rotation
//! increments Θ_k (Q_{n+1} = Q_n Exp(Θ_k)). With α the `implicitness`:
//!
//!   x_α = x_n + α Δx,     Q_α = Q_n Exp(α Θ),
//!   Δx = Δt((1−α) v_n + α v_{n+1}),   Θ = Δt((1−α) ω_n + α ω_{n+1}),
//!   m_i (v_{n+1} − v_n)/Δt = F_i(x_α, Q_α),
//!   J_k (ω_{n+1} − ω_n)/Δt + ω̄ × J_k ω̄ = T_k(x_α, Q_α),   ω̄ = Θ/Δt.
//!
//! α = ½ is the implicit midpoint rule: second order and, for the quadratic energy of small
//! vibrations, exactly energy conserving (the discrete work F_α·Δx equals −ΔU), with bounded
//! energy error otherwise (it is symplectic). Its stability does not depend on the stiff
//! shear/stretch waves that limit explicit schemes to ~1 µs here (docs/rod.md §2).
//!
//! The nonlinear system is solved by Newton's method on the block-tridiagonal Jacobian
//! `M/(αΔt²) + gyroscopic + α K` (block Thomas, O(n)). After the first iteration the
//! factorisation is reused (chord iterations) while they contract fast, and refreshed when they
//! do not.

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::forces::{Configuration, EvalOptions};
use super::math::{Quat, Vec3, ZERO3, add, cross, hadamard, norm, scale, skew, sub};
use super::model::Rod;
use crate::SimError;

/// Summary of a static solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticReport {
    pub load_steps: usize,
    pub newton_iterations: usize,
}

impl Rod {
    /// Advances the rod by one time step `params.time_step_s`, with the loads in
    /// [`Rod::loads`] and the active moments held constant over the step.
    pub fn step(&mut self) -> Result<(), SimError> {
        let dt = self.params.time_step_s;
        self.step_with(dt)
    }

    /// Advances the rod by `dt` [s] (may differ from the configured step, e.g. to land on a
    /// co-simulation instant).
    pub fn step_with(&mut self, dt: f64) -> Result<(), SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::invalid("time_step_s", dt, "finite and > 0"));
        }
        self.loads.validate(self.element_count())?;
        let n = self.element_count();
        let alpha = self.params.implicitness;
        self.store_step_start();
        let extrapolate = self.ws.previous_step_s == Some(dt);
        self.ws.previous_step_s = None;
        // The extrapolating predictor can mislead Newton on strongly aliased stiff modes
        // (undamped, ω Δt ≫ 1); retry once from constant velocities before giving up.
        let iterations = match self.newton_step(dt, extrapolate) {
            Ok(it) => it,
            Err(_) if extrapolate => self.newton_step(dt, false)?,
            Err(e) => return Err(e),
        };
        self.last_newton_iterations = iterations;
        self.update_clamp_reaction();
        // Commit the step.
        for i in 1..=n {
            let v_n = self.state.velocities_m_s[i];
            let dx = self.ws.step_translation[i];
            self.state.velocities_m_s[i] = scale(
                sub(scale(dx, 1.0 / dt), scale(v_n, 1.0 - alpha)),
                1.0 / alpha,
            );
            self.state.positions_m[i] = add(self.state.positions_m[i], dx);
        }
        for k in 0..n {
            let w_n = self.state.angular_velocities_rad_s[k];
            let theta = self.ws.step_rotation[k];
            self.state.angular_velocities_rad_s[k] = scale(
                sub(scale(theta, 1.0 / dt), scale(w_n, 1.0 - alpha)),
                1.0 / alpha,
            );
            self.state.orientations[k] = self.state.orientations[k]
                .compose(Quat::from_rotation_vector(theta))
                .normalized();
        }
        self.time_s += dt;
        self.ws.previous_step_s = Some(dt);
        if !self.state.is_finite() {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                cause: "non-finite state".into(),
            });
        }
        Ok(())
    }

    /// Predictor and Newton iterations of one step; leaves the converged increments in
    /// `ws.step_translation` / `ws.step_rotation` and returns the iteration count.
    fn newton_step(&mut self, dt: f64, extrapolate: bool) -> Result<usize, SimError> {
        let n = self.element_count();
        let alpha = self.params.implicitness;
        let damping_time_s = self.params.damping_time_s;
        let length = self.length_m();
        let tol = self.params.newton_tolerance;
        // Predictor. After a step of the same size, extrapolate the mean velocity linearly:
        // Δx ≈ Δt v_{n+½} ≈ Δt (2 v_n − v_{n−½}) = 2 Δt v_n − Δx_prev (second order; the
        // previous increments are still in the workspace). Otherwise constant velocities.
        for i in 1..=n {
            let v = scale(self.state.velocities_m_s[i], dt);
            self.ws.step_translation[i] = if extrapolate {
                sub(scale(v, 2.0), self.ws.step_translation[i])
            } else {
                v
            };
        }
        self.ws.step_translation[0] = ZERO3;
        for k in 0..n {
            let w = scale(self.state.angular_velocities_rad_s[k], dt);
            self.ws.step_rotation[k] = if extrapolate {
                sub(scale(w, 2.0), self.ws.step_rotation[k])
            } else {
                w
            };
        }
        let mut refactor = true;
        let mut previous_correction = f64::INFINITY;
        let mut iterations = 0;
        loop {
            iterations += 1;
            if iterations > self.params.newton_max_iterations {
                return Err(SimError::Diverged {
                    time_s: self.time_s,
                    cause: format!(
                        "Newton did not converge in {} iterations (last correction {previous_correction:.3e}); reduce time_step_s",
                        self.params.newton_max_iterations
                    ),
                });
            }
            self.evaluate(EvalOptions {
                configuration: Configuration::Step {
                    alpha,
                    time_step_s: dt,
                },
                load_scale: 1.0,
                damping_time_s,
                jacobian: refactor,
                tangent_scale: alpha,
            });
            // Residual r = inertia − force, and (when refactoring) J = M/(αΔt²) + gyro + α K.
            for k in 0..n {
                let e = &self.elements[k];
                let w_n = self.state.angular_velocities_rad_s[k];
                let theta = self.ws.step_rotation[k];
                let w_bar = scale(theta, 1.0 / dt);
                let w_new = scale(sub(w_bar, scale(w_n, 1.0 - alpha)), 1.0 / alpha);
                let jw = hadamard(e.rotary_inertia_kg_m2, w_bar);
                let r_rot = sub(
                    add(
                        scale(hadamard(e.rotary_inertia_kg_m2, sub(w_new, w_n)), 1.0 / dt),
                        cross(w_bar, jw),
                    ),
                    self.ws.element_torque[k],
                );
                let v_n = self.state.velocities_m_s[k + 1];
                let v_new = scale(
                    sub(
                        scale(self.ws.step_translation[k + 1], 1.0 / dt),
                        scale(v_n, 1.0 - alpha),
                    ),
                    1.0 / alpha,
                );
                let r_pos = sub(
                    scale(sub(v_new, v_n), self.node_mass_kg[k + 1] / dt),
                    self.ws.node_force[k + 1],
                );
                self.ws.rhs[k] = [
                    -r_rot[0], -r_rot[1], -r_rot[2], -r_pos[0], -r_pos[1], -r_pos[2],
                ];
                if refactor {
                    // (α K was assembled by `evaluate`.)
                    let d = &mut self.ws.jacobian.diag[k];
                    let mass_rot = scale(e.rotary_inertia_kg_m2, 1.0 / (alpha * dt * dt));
                    // d/dΘ (ω̄ × J ω̄) = ([ω̄]× J − [J ω̄]×)/Δt.
                    let sw = skew(w_bar);
                    let sjw = skew(jw);
                    for i in 0..3 {
                        d[i][i] += mass_rot[i];
                        for j in 0..3 {
                            d[i][j] += (sw[i][j] * e.rotary_inertia_kg_m2[j] - sjw[i][j]) / dt;
                        }
                        d[3 + i][3 + i] += self.node_mass_kg[k + 1] / (alpha * dt * dt);
                    }
                }
            }
            if refactor {
                self.ws.jacobian.factor().map_err(|s| SimError::Diverged {
                    time_s: self.time_s,
                    cause: format!("singular Jacobian block {} (non-physical parameters or a collapsed element)", s.block),
                })?;
            }
            let Rod { ws, .. } = self;
            ws.jacobian.solve(&mut ws.rhs);
            let correction = self.apply_correction(length);
            if !correction.is_finite() {
                return Err(SimError::Diverged {
                    time_s: self.time_s,
                    cause: "non-finite Newton correction".into(),
                });
            }
            if correction <= tol {
                break;
            }
            // Chord iterations while they contract at least 4x per iteration, else refresh K.
            refactor = correction > 0.25 * previous_correction;
            previous_correction = correction;
        }
        Ok(iterations)
    }

    /// Adds the solved correction (in `ws.rhs`) to the step unknowns; returns its size
    /// (max of |δx|/L and |δΘ|).
    fn apply_correction(&mut self, length: f64) -> f64 {
        let mut size: f64 = 0.0;
        for k in 0..self.element_count() {
            let r = self.ws.rhs[k];
            let dth = [r[0], r[1], r[2]];
            let dx = [r[3], r[4], r[5]];
            self.ws.step_rotation[k] = add(self.ws.step_rotation[k], dth);
            self.ws.step_translation[k + 1] = add(self.ws.step_translation[k + 1], dx);
            size = size.max(norm(dth)).max(norm(dx) / length);
        }
        size
    }

    /// Static equilibrium under gravity/buoyancy, the loads in [`Rod::loads`] and the active
    /// moments, by Newton's method with `load_steps` equal load increments (for large
    /// deflections), starting from the current configuration. Velocities are set to zero.
    pub fn solve_static(&mut self, load_steps: usize) -> Result<StaticReport, SimError> {
        if load_steps == 0 {
            return Err(SimError::invalid("load_steps", 0.0, "at least 1"));
        }
        self.loads.validate(self.element_count())?;
        let n = self.element_count();
        let length = self.length_m();
        let tol = self.params.newton_tolerance;
        let max_iter = self.params.newton_max_iterations.max(50);
        self.ws.positions.clone_from(&self.state.positions_m);
        self.ws.orientations.clone_from(&self.state.orientations);
        self.ws.previous_step_s = None;
        let mut total = 0;
        for step in 1..=load_steps {
            let load_scale = step as f64 / load_steps as f64;
            let mut it = 0;
            loop {
                it += 1;
                total += 1;
                if it > max_iter {
                    return Err(SimError::Diverged {
                        time_s: self.time_s,
                        cause: format!(
                            "static Newton did not converge at load step {step}/{load_steps}; use more load steps"
                        ),
                    });
                }
                self.evaluate(EvalOptions::statics(load_scale, true));
                for k in 0..n {
                    let t = self.ws.element_torque[k];
                    let f = self.ws.node_force[k + 1];
                    self.ws.rhs[k] = [t[0], t[1], t[2], f[0], f[1], f[2]];
                }
                self.ws.jacobian.factor().map_err(|s| SimError::Diverged {
                    time_s: self.time_s,
                    cause: format!("singular stiffness block {} in the static solve", s.block),
                })?;
                let Rod { ws, .. } = self;
                ws.jacobian.solve(&mut ws.rhs);
                let mut size: f64 = 0.0;
                for k in 0..n {
                    let r = self.ws.rhs[k];
                    let dth: Vec3 = [r[0], r[1], r[2]];
                    let dx: Vec3 = [r[3], r[4], r[5]];
                    // Limit rotation corrections to 0.5 rad per iteration (Newton far from the
                    // solution can overshoot the rotations' periodicity).
                    let lim = (0.5 / norm(dth).max(1e-300)).min(1.0);
                    self.ws.orientations[k] = self.ws.orientations[k]
                        .compose(Quat::from_rotation_vector(scale(dth, lim)))
                        .normalized();
                    self.ws.positions[k + 1] = add(self.ws.positions[k + 1], dx);
                    size = size.max(norm(dth)).max(norm(dx) / length);
                }
                if !size.is_finite() {
                    return Err(SimError::Diverged {
                        time_s: self.time_s,
                        cause: "non-finite static correction".into(),
                    });
                }
                if size <= tol {
                    break;
                }
            }
        }
        // Reaction from the equilibrium configuration.
        self.evaluate(EvalOptions::statics(1.0, false));
        self.update_clamp_reaction();
        self.state.positions_m.clone_from(&self.ws.positions);
        self.state.orientations.clone_from(&self.ws.orientations);
        for v in &mut self.state.velocities_m_s {
            *v = ZERO3;
        }
        for w in &mut self.state.angular_velocities_rad_s {
            *w = ZERO3;
        }
        self.last_newton_iterations = total;
        Ok(StaticReport {
            load_steps,
            newton_iterations: total,
        })
    }

    /// Residual size of the static equilibrium at the current state: max |F_i| and |T_k|
    /// (useful to check that a dynamic run has settled).
    pub fn static_residual(&mut self) -> (f64, f64) {
        self.ws.positions.clone_from(&self.state.positions_m);
        self.ws.orientations.clone_from(&self.state.orientations);
        self.evaluate(EvalOptions::statics(1.0, false));
        let f = self
            .ws
            .node_force
            .iter()
            .skip(1)
            .map(|f| norm(*f))
            .fold(0.0, f64::max);
        let t = self
            .ws
            .element_torque
            .iter()
            .map(|t| norm(*t))
            .fold(0.0, f64::max);
        (f, t)
    }
}
