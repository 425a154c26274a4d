//! The measurement: both models driven by the same prescribed [`Motion`] (every body step the
//! same `BodyView`, 1 ms, the lattice coupling's longest; the reduced-order model without the
//! body-carried added mass and the lattice tank without its added-mass stabilisation:
//! prescribed motion, the body's inertia does not enter), and per model, over whole periods
//! after a start-up, the mean thrust `-sum F_x` and the fundamental (flapping-frequency)
//! harmonic of the total lateral force `sum F_y` (a least-squares fit of the mean and the
//! first two harmonics): its amplitude, its RMS about the mean and its phase against the
//! tip's lateral displacement (docs/validation/rom-cross-check.md §4).

use super::kinematics::Motion;
use flowtank_fsi::coupling::{LbmTank, TankParams};
use flowtank_fsi::lbm::{ChannelFlowParams, Placement};
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_fsi::{BodyView, FlowError, FlowModel, Loads, Vec3, Water};
use std::f64::consts::PI;
use std::time::Instant;

/// The body step [s]: the lattice coupling's longest (`MAX_BODY_STEP_S`).
pub const BODY_STEP_S: f64 = 1e-3;

/// Least-squares fit of `c_0 + sum_{j=1,2} (a_j cos(j omega t) + b_j sin(j omega t))`.
fn harmonic_fit(times: &[f64], values: &[f64], omega: f64) -> [f64; 5] {
    let basis = |t: f64| {
        let (s1, c1) = (omega * t).sin_cos();
        let (s2, c2) = (2.0 * omega * t).sin_cos();
        [1.0, c1, s1, c2, s2]
    };
    let mut m = [[0.0; 6]; 5];
    for (&t, &v) in times.iter().zip(values) {
        let b = basis(t);
        for (r, &bi) in m.iter_mut().zip(&b) {
            for (x, &bj) in r.iter_mut().zip(&b) {
                *x += bi * bj;
            }
            r[5] += bi * v;
        }
    }
    // Gaussian elimination with partial pivoting
    for col in 0..5 {
        let pivot = (col..5)
            .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
            .unwrap_or(col);
        m.swap(col, pivot);
        let d = m[col][col];
        if d.abs() < f64::MIN_POSITIVE {
            return [f64::NAN; 5];
        }
        let pivot_row = m[col];
        for (row, r) in m.iter_mut().enumerate() {
            if row != col {
                let f = r[col] / d;
                for (x, &p) in r[col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= f * p;
                }
            }
        }
    }
    std::array::from_fn(|i| m[i][5] / m[i][i])
}

/// Wraps an angle to (-pi, pi].
pub(super) fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// What one model gives over the measured periods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelForces {
    /// Mean thrust `-<sum F_x>` [N].
    pub thrust_n: f64,
    /// Amplitude of the fundamental of `sum F_y` [N].
    pub lateral_amplitude_n: f64,
    /// RMS of `sum F_y` about its mean [N].
    pub lateral_rms_n: f64,
    /// Mean of `sum F_y` [N]: zero for the symmetric motion unless the flow breaks the
    /// symmetry (a deflected wake).
    pub lateral_mean_n: f64,
    /// Phase of the fundamental of `sum F_y` minus the tip displacement's [rad].
    pub lateral_phase_rad: f64,
}

/// Time series of one model's total force.
#[derive(Debug, Clone, Default)]
struct Series {
    times: Vec<f64>,
    fx: Vec<f64>,
    fy: Vec<f64>,
}

impl Series {
    fn push(&mut self, t: f64, forces: &[Vec3]) {
        self.times.push(t);
        self.fx.push(forces.iter().map(|f| f[0]).sum());
        self.fy.push(forces.iter().map(|f| f[1]).sum());
    }

    fn reduce(&self, omega: f64, tip_phase: f64) -> ModelForces {
        let cx = harmonic_fit(&self.times, &self.fx, omega);
        let cy = harmonic_fit(&self.times, &self.fy, omega);
        let mean_y = self.fy.iter().sum::<f64>() / self.fy.len().max(1) as f64;
        let rms = (self.fy.iter().map(|f| (f - mean_y).powi(2)).sum::<f64>()
            / self.fy.len().max(1) as f64)
            .sqrt();
        // a cos + b sin = R sin(omega t + phi): R cos phi = b, R sin phi = a
        let phase = cy[1].atan2(cy[2]);
        ModelForces {
            thrust_n: -cx[0],
            lateral_amplitude_n: cy[1].hypot(cy[2]),
            lateral_rms_n: rms,
            lateral_mean_n: mean_y,
            lateral_phase_rad: wrap(phase - tip_phase),
        }
    }
}

/// Resolution and length of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Cells across the 0.6 m test section.
    pub cells_across: usize,
    /// Test-section length [m].
    pub length_m: f64,
    /// Periods before the measurement (the first is the smooth start).
    pub startup_periods: usize,
    /// Periods measured.
    pub measured_periods: usize,
}

/// The quick set-up: dx = 4 mm (150 cells across 0.6 m), a 1.0 m test section, 2 + 2 periods.
#[must_use]
pub const fn quick() -> Setup {
    Setup {
        cells_across: 150,
        length_m: 1.0,
        startup_periods: 2,
        measured_periods: 2,
    }
}

/// The full set-up: dx = 2 mm (300 cells across, the tank scenario's), 2 + 4 periods.
#[must_use]
pub const fn full() -> Setup {
    Setup {
        cells_across: 300,
        length_m: 1.0,
        startup_periods: 2,
        measured_periods: 4,
    }
}

impl Setup {
    /// The tank's mid-plane channel: `scenarios/tank-plate-lbm.toml` (Smagorinsky BGK,
    /// free-slip side walls, pressure outlet, absorbing layers) without the plate and the
    /// inflow turbulence, at this resolution and length.
    #[must_use]
    pub fn channel(&self) -> ChannelFlowParams {
        ChannelFlowParams {
            length_m: self.length_m,
            width_m: 0.6,
            cells_across: self.cells_across,
            sponge_m: [0.05, 0.15],
            ..ChannelFlowParams::default()
        }
    }
}

/// Both models on one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Free stream [m/s].
    pub speed_m_s: f64,
    /// The reduced-order model.
    pub rom: ModelForces,
    /// The lattice-Boltzmann tank.
    pub lbm: ModelForces,
    /// Worst relative no-slip error of the tank's markers over the measured periods (the
    /// impulsive start, the body at rest in the moving stream, is left out: its error is
    /// relative to the 1e-3 floor of the body's speed).
    pub no_slip_error: f64,
    /// Worst momentum-balance error of the tank's coupling over the whole run.
    pub momentum_balance_error: f64,
    /// Lattice cell [m].
    pub dx_m: f64,
    /// Lattice steps per body step.
    pub lattice_steps_per_body_step: u64,
    /// Wall time of the lattice tank and of the reduced-order model [s].
    pub wall_s: [f64; 2],
}

/// Runs both models on `motion` at `speed_m_s`.
///
/// # Errors
/// A model's error (set-up or divergence).
pub fn run(
    motion: &Motion,
    speed_m_s: f64,
    setup: &Setup,
    placement: &Placement,
) -> Result<Measurement, FlowError> {
    let water = Water::default();
    let mut lbm = LbmTank::new(
        placement,
        &setup.channel(),
        TankParams {
            added_mass_stabilisation: false,
            ..TankParams::default()
        },
        speed_m_s,
        water,
        BODY_STEP_S,
    )?;
    let mut rom = ReducedOrderFlow::new(
        RomParams {
            added_mass_in_body: false,
            turbulence: None,
            ..RomParams::default()
        },
        water,
        speed_m_s,
        0,
    )?;
    let n = motion.arc_m.len();
    let (mut x, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut loads = Loads::for_nodes(n);
    let period = motion.period_s();
    let start = setup.startup_periods as f64 * period;
    let end = start + setup.measured_periods as f64 * period;
    let steps = (end / BODY_STEP_S).ceil() as usize;
    let (mut s_rom, mut s_lbm) = (Series::default(), Series::default());
    let mut wall = [0.0; 2];
    let (mut no_slip_error, mut momentum_balance_error) = (0.0_f64, 0.0_f64);
    for k in 0..steps {
        let t = k as f64 * BODY_STEP_S;
        motion.state(t, &mut x, &mut v);
        let body = BodyView {
            time_s: t,
            positions_m: &x,
            velocities_m_s: &v,
            heights_m: &motion.heights_m,
            frames: None,
        };
        let clock = Instant::now();
        lbm.compute_loads(&body, &mut loads)?;
        wall[0] += clock.elapsed().as_secs_f64();
        // the tank's force is the mean over [t, t + dt]
        let t_lbm = t + 0.5 * BODY_STEP_S;
        if t_lbm >= start && t_lbm < end {
            s_lbm.push(t_lbm, &loads.force_n);
            if let Some(r) = lbm.last_report() {
                no_slip_error = no_slip_error.max(r.no_slip_error);
                momentum_balance_error = momentum_balance_error.max(r.momentum_balance_error);
            }
        }
        let clock = Instant::now();
        rom.compute_loads(&body, &mut loads)?;
        wall[1] += clock.elapsed().as_secs_f64();
        if t >= start && t < end {
            s_rom.push(t, &loads.force_n);
        }
    }
    let omega = motion.omega();
    let tip = motion.tip_phase_rad();
    // the whole run's momentum balance (Newton's third law holds from the first step)
    let momentum_balance_error = momentum_balance_error.max(lbm.worst_errors().1);
    Ok(Measurement {
        speed_m_s,
        rom: s_rom.reduce(omega, tip),
        lbm: s_lbm.reduce(omega, tip),
        no_slip_error,
        momentum_balance_error,
        dx_m: lbm.units().dx_m,
        lattice_steps_per_body_step: lbm.lattice_steps_per_body_step(),
        wall_s: wall,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;

    #[test]
    fn the_harmonic_fit_recovers_a_signal() {
        let w = 7.0;
        let times: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
        let values: Vec<f64> = times
            .iter()
            .map(|&t| 0.3 + 2.0 * (w * t + 0.4).sin() + 0.5 * (2.0 * w * t).cos())
            .collect();
        let c = harmonic_fit(&times, &values, w);
        assert!((c[0] - 0.3).abs() < 1e-9);
        assert!((c[1].hypot(c[2]) - 2.0).abs() < 1e-9);
        assert!((c[1].atan2(c[2]) - 0.4).abs() < 1e-9);
        assert!((c[3] - 0.5).abs() < 1e-9);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod mirror {
    use super::*;
    use flowtank_fsi::lbm::Precision;

    /// The tank (lattice, immersed boundary, strip scaling and coupling) is mirror-symmetric
    /// about its centreline, where the head is clamped: the motion mirrored (y -> -y) gives
    /// the lateral force mirrored and the same thrust. So a mean side force of the symmetric
    /// motion in still water (docs/validation/rom-cross-check.md §7) is the flow's choice of
    /// side, made by the start, not a bias of the discretisation. The reference is exact
    /// symmetry; the bound is round-off carried through 2 periods of a flow that amplifies
    /// it (f64 populations; measured 1e-11 of the lateral amplitude): 1e-6 of the amplitude,
    /// which a head clamped a quarter cell off the centreline already exceeds about 60 times.
    #[test]
    fn the_mirrored_motion_gives_the_mirrored_forces_in_still_water() {
        let motion = Motion::default_fish().unwrap();
        let mirrored = Motion {
            tip_amplitude_m: -motion.tip_amplitude_m,
            ..motion.clone()
        };
        // 8 mm cells: 75 across the 0.6 m section, 1 + 1 periods
        let setup = Setup {
            cells_across: 75,
            length_m: 0.6,
            startup_periods: 1,
            measured_periods: 1,
        };
        let placement = Placement::Cpu(Precision::F64);
        let a = run(&motion, 0.0, &setup, &placement).unwrap().lbm;
        let b = run(&mirrored, 0.0, &setup, &placement).unwrap().lbm;
        let scale = a.lateral_amplitude_n;
        assert!(scale > 0.1, "{a:?}");
        assert!(
            (a.lateral_mean_n + b.lateral_mean_n).abs() < 1e-6 * scale,
            "{a:?} {b:?}"
        );
        assert!(
            (a.thrust_n - b.thrust_n).abs() < 1e-6 * scale,
            "{a:?} {b:?}"
        );
        assert!((a.lateral_amplitude_n - b.lateral_amplitude_n).abs() < 1e-6 * scale);
        assert!((wrap(a.lateral_phase_rad - b.lateral_phase_rad - PI)).abs() < 1e-6);
    }
}
