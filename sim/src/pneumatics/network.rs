//! Backward-Euler update of a small network of gas volumes joined by orifices.
//!
//! Each volume `i` stores gas with the storage function `G_i(p)` of [`super::chamber`]
//! (`dG_i/dt` = net mass inflow); links are ISO 6358 orifices between two volumes or between a
//! volume and a fixed pressure (regulator output, atmosphere). The orifice time constants
//! (0.1-10 ms) are far below the 1 ms control period, so the update is implicit:
//!
//! ```text
//! G_i(p_i^{k+1}) - G_i(p_i^k) = h sum_links q_il(p^{k+1})
//! ```
//!
//! solved by Newton's method with the analytic Jacobian (the laminar band of the orifice model
//! keeps it regular at equal pressures) and a backtracking line search. Backward Euler is
//! L-stable, so any step is stable; a step where Newton fails is split in halves. Link flows are
//! evaluated once at the new pressures and added to both ends, so mass moved between volumes
//! is conserved to round-off.

use super::GasParams;
use super::orifice::OrificeParams;

/// Newton iterations before a step is split.
const MAX_NEWTON_ITERATIONS: usize = 40;
/// How many times a failing step may be halved.
const MAX_SPLIT_DEPTH: u32 = 12;
/// Convergence: pressure update below this [Pa] (plus a relative part).
const PRESSURE_TOLERANCE_PA: f64 = 1e-7;

/// A gas volume V(p) = V0 + c (p - p_ref).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GasStorage {
    pub rest_volume_m3: f64,
    pub compliance_m3_per_pa: f64,
    pub reference_pressure_pa: f64,
}

impl GasStorage {
    /// G(p) [kg-equivalent] and G'(p) [kg/Pa]; see [`super::chamber`].
    pub fn storage(&self, pressure_pa: f64, gas: &GasParams) -> (f64, f64) {
        let n = gas.polytropic_index;
        let rt = gas.gas_constant_j_kg_k * gas.temperature_k;
        let c = self.compliance_m3_per_pa;
        let v_at_zero = self.rest_volume_m3 - c * self.reference_pressure_pa;
        let g =
            (v_at_zero * pressure_pa + 0.5 * (1.0 + n) * c * pressure_pa * pressure_pa) / (n * rt);
        let dg = (v_at_zero + (1.0 + n) * c * pressure_pa) / (n * rt);
        (g, dg)
    }
}

/// One end of a link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Port {
    /// Volume number `i` of the network.
    Volume(usize),
    /// A boundary held at this absolute pressure [Pa].
    Fixed(f64),
}

/// An open orifice from port `a` to port `b` (positive flow a -> b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Link {
    pub a: Port,
    pub b: Port,
    pub orifice: OrificeParams,
}

/// Why an update failed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NoConvergence {
    pub cause: String,
}

fn port_pressure(port: Port, p: &[f64]) -> f64 {
    match port {
        Port::Volume(i) => p[i],
        Port::Fixed(value) => value,
    }
}

/// The implicit equations of one step.
struct Problem<'a> {
    storages: &'a [GasStorage],
    links: &'a [Link],
    gas: &'a GasParams,
    /// G_i at the start of the step.
    g_old: Vec<f64>,
    /// Step length [s].
    h: f64,
}

/// Residual, Jacobian (row-major, n x n) and link flows [kg/s] at one pressure vector.
#[derive(Clone)]
struct Evaluation {
    r: Vec<f64>,
    jac: Vec<f64>,
    flows: Vec<f64>,
}

impl Evaluation {
    fn new(volumes: usize, links: usize) -> Self {
        Self {
            r: vec![0.0; volumes],
            jac: vec![0.0; volumes * volumes],
            flows: vec![0.0; links],
        }
    }
}

impl Problem<'_> {
    /// r_i = G_i(p_i) - G_i(p_old_i) - h Q_i(p) and its Jacobian.
    fn evaluate(&self, p: &[f64], out: &mut Evaluation) {
        let n = self.storages.len();
        let h = self.h;
        let (r, jac) = (&mut out.r, &mut out.jac);
        jac.iter_mut().for_each(|x| *x = 0.0);
        for i in 0..n {
            let (g, dg) = self.storages[i].storage(p[i], self.gas);
            r[i] = g - self.g_old[i];
            jac[i * n + i] = dg;
        }
        for (k, link) in self.links.iter().enumerate() {
            let pa = port_pressure(link.a, p);
            let pb = port_pressure(link.b, p);
            let q = link.orifice.mass_flow(pa, pb, self.gas.temperature_k);
            out.flows[k] = q.mass_flow_kg_s;
            // Flow a -> b leaves a (r_a += h q) and enters b (r_b -= h q).
            if let Port::Volume(i) = link.a {
                r[i] += h * q.mass_flow_kg_s;
                jac[i * n + i] += h * q.d_flow_d_pa;
                if let Port::Volume(j) = link.b {
                    jac[i * n + j] += h * q.d_flow_d_pb;
                }
            }
            if let Port::Volume(j) = link.b {
                r[j] -= h * q.mass_flow_kg_s;
                jac[j * n + j] -= h * q.d_flow_d_pb;
                if let Port::Volume(i) = link.a {
                    jac[j * n + i] -= h * q.d_flow_d_pa;
                }
            }
        }
    }
}

/// Solves `a x = b` in place (Gaussian elimination with partial pivoting); false if singular.
fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for col in 0..n {
        let mut pivot = col;
        for row in col + 1..n {
            if a[row * n + col].abs() > a[pivot * n + col].abs() {
                pivot = row;
            }
        }
        if a[pivot * n + col].abs() == 0.0 || !a[pivot * n + col].is_finite() {
            return false;
        }
        if pivot != col {
            for k in 0..n {
                a.swap(col * n + k, pivot * n + k);
            }
            b.swap(col, pivot);
        }
        for row in col + 1..n {
            let factor = a[row * n + col] / a[col * n + col];
            for k in col..n {
                a[row * n + k] -= factor * a[col * n + k];
            }
            b[row] -= factor * b[col];
        }
    }
    for col in (0..n).rev() {
        let mut sum = b[col];
        for k in col + 1..n {
            sum -= a[col * n + k] * b[k];
        }
        b[col] = sum / a[col * n + col];
    }
    b.iter().all(|x| x.is_finite())
}

/// Scaled residual norm: max_i |r_i| / G'_i, i.e. in pascals.
fn residual_norm_pa(r: &[f64], jac: &[f64], n: usize) -> f64 {
    (0..n)
        .map(|i| (r[i] / jac[i * n + i].abs().max(f64::MIN_POSITIVE)).abs())
        .fold(0.0, f64::max)
}

/// One backward-Euler step of length `h`: updates `pressures_pa` and returns the link flows
/// at the new pressures [kg/s].
fn single_step(
    storages: &[GasStorage],
    links: &[Link],
    gas: &GasParams,
    pressures_pa: &mut [f64],
    h: f64,
) -> Result<Vec<f64>, NoConvergence> {
    let n = storages.len();
    let problem = Problem {
        storages,
        links,
        gas,
        g_old: (0..n)
            .map(|i| storages[i].storage(pressures_pa[i], gas).0)
            .collect(),
        h,
    };
    let mut p = pressures_pa.to_vec();
    let mut trial = vec![0.0; n];
    let mut now = Evaluation::new(n, links.len());
    let mut next = now.clone();
    problem.evaluate(&p, &mut now);
    let mut norm = residual_norm_pa(&now.r, &now.jac, n);
    for _ in 0..MAX_NEWTON_ITERATIONS {
        let mut delta: Vec<f64> = now.r.iter().map(|x| -x).collect();
        let mut a = now.jac.clone();
        if !solve_dense(&mut a, &mut delta, n) {
            return Err(NoConvergence {
                cause: "singular pneumatic Jacobian".to_owned(),
            });
        }
        // Keep pressures positive: never go below half the current value in one update.
        let mut alpha: f64 = 1.0;
        for i in 0..n {
            if p[i] + delta[i] < 0.5 * p[i] {
                alpha = alpha.min(0.5 * p[i] / -delta[i]);
            }
        }
        let mut accepted = false;
        for _ in 0..30 {
            for i in 0..n {
                trial[i] = p[i] + alpha * delta[i];
            }
            problem.evaluate(&trial, &mut next);
            let norm_trial = residual_norm_pa(&next.r, &next.jac, n);
            if norm_trial.is_finite() && (norm_trial < norm || norm_trial <= PRESSURE_TOLERANCE_PA)
            {
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(NoConvergence {
                cause: "pneumatic Newton line search failed".to_owned(),
            });
        }
        let step_size = (0..n)
            .map(|i| (alpha * delta[i]).abs() / (1.0 + 1e-12 * p[i].abs()))
            .fold(0.0, f64::max);
        std::mem::swap(&mut p, &mut trial);
        std::mem::swap(&mut now, &mut next);
        norm = residual_norm_pa(&now.r, &now.jac, n);
        if step_size <= PRESSURE_TOLERANCE_PA || norm <= PRESSURE_TOLERANCE_PA {
            pressures_pa.copy_from_slice(&p);
            return Ok(now.flows);
        }
    }
    Err(NoConvergence {
        cause: format!("pneumatic Newton did not converge (residual {norm:.3e} Pa)"),
    })
}

/// Backward-Euler update over `h`, halving the step where Newton fails. Returns the mass that
/// passed through each link over `h` [kg] (positive a -> b).
pub(crate) fn step(
    storages: &[GasStorage],
    links: &[Link],
    gas: &GasParams,
    pressures_pa: &mut [f64],
    h: f64,
) -> Result<Vec<f64>, NoConvergence> {
    step_split(storages, links, gas, pressures_pa, h, 0)
}

fn step_split(
    storages: &[GasStorage],
    links: &[Link],
    gas: &GasParams,
    pressures_pa: &mut [f64],
    h: f64,
    depth: u32,
) -> Result<Vec<f64>, NoConvergence> {
    let saved = pressures_pa.to_vec();
    match single_step(storages, links, gas, pressures_pa, h) {
        Ok(flows) => Ok(flows.into_iter().map(|q| q * h).collect()),
        Err(e) if depth >= MAX_SPLIT_DEPTH => Err(e),
        Err(_) => {
            pressures_pa.copy_from_slice(&saved);
            let first = step_split(storages, links, gas, pressures_pa, 0.5 * h, depth + 1)?;
            let second = step_split(storages, links, gas, pressures_pa, 0.5 * h, depth + 1)?;
            Ok(first.iter().zip(&second).map(|(a, b)| a + b).collect())
        }
    }
}
