//! The reduced-order flow model against the lattice-Boltzmann tank, on the same prescribed
//! body kinematics at each of the tank's five speeds.
//!
//! Kinematics: the default fish's midline (`FishBodyParams::default()`, 51 nodes over
//! 0.23 m, node heights as `FishPlant` gives them: the foil width 68.1 mm along the cuffs and
//! the active section, the fin height 60 mm on the fin) moves with a backward travelling wave
//! `y(s, t) = r(t) A(s) sin(omega t - k s)`, `A(s) = A_tip (s / L)^2` (zero displacement and
//! slope at the clamp), `A_tip` = 40 mm, `f` = 1.2 Hz (the paper's valve rhythm,
//! `ValveRhythm::paper()`), wavelength 1.5 L, `r(t)` a smooth start over the first period.
//! The streamwise positions keep each element's length exactly
//! (`x_{i+1} = x_i + sqrt(ds^2 - (y_{i+1} - y_i)^2)`), and the velocities are the exact time
//! derivatives of the positions. Both models see the same [`BodyView`] every body step (1 ms,
//! the lattice coupling's longest), the reduced-order model without the body-carried added
//! mass and the lattice tank without its added-mass stabilisation (prescribed motion: the
//! body's inertia does not enter).
//!
//! Measured per model, over whole periods after a start-up: the mean thrust `-sum F_x`, and
//! the fundamental (flapping-frequency) harmonic of the total lateral force `sum F_y` (a
//! least-squares fit of the mean and the first two harmonics): its amplitude, its RMS about
//! the mean and its phase against the tip's lateral displacement.
//!
//! What the two models are, and so where they must differ: the reduced-order model is
//! Lighthill's elongated-body theory (cross-flow in the y-z plane of each section, added mass
//! `rho pi h^2 / 4` per length: the slender-body limit `h << L`) plus resistive drag; the tank
//! resolves the horizontal mid-plane (cross-flow in the x-y plane, the body an infinitely tall
//! wavy plate, the 2D force per depth times the local height: the limit `h >> L`). The two
//! limits bracket the 3D body (h / L = 0.3, nearer the slender limit).
//!
//! The references are each model's linear (small-amplitude) potential theory, computed here
//! from the kinematics ([`Motion::linear_theory`]): Lighthill's small-amplitude elongated-body
//! theory for the strip, and the 2D waving plate (unsteady thin-aerofoil theory, Wu 1961; a
//! discrete-vortex solution with Kutta condition and wake, checked against Theodorsen) for the
//! mid-plane. Their ratio is what the strip assumption alone makes of the two models' lateral
//! forces: 3.78 in still water for this wave, 5.15 at 32.6 cm/s.
//!
//! Cases (`fsi` suite):
//! - `rom-cross-check-small-amplitude`: A_tip = 4 mm in still water, where both theories hold:
//!   the ROM's lateral force against the strip theory (5 %), the tank's against the plate
//!   theory (`0.1 + 15 dx / L`: the immersed boundary over-predicts at first order in dx), and
//!   the phase between the two models against the theories' (15 deg);
//! - `rom-cross-check-<U>cm_s` at each tank speed, the robot's amplitude: each model's mean
//!   thrust (positive in still water, falling with U), the thrust difference (within the ROM's
//!   still-water thrust), each model's lateral-force amplitude against its own linear theory
//!   and their ratio against the theories' ratio (60 %: the large-amplitude reduction, cos^2
//!   of the tail angle ~ 0.6, is not the same in both), the phase difference (45 deg), the
//!   coupling's momentum balance (1e-9) and no-slip error (5 %);
//! - `rom-cross-check-straight-body-32.6cm_s`: the straight body at rest in the top speed's
//!   stream, both drags against Blasius' laminar friction (the tank's excess is what it loses
//!   in thrust against the ROM at the top speeds).
//!
//! Grids: quick 150 cells across the 0.6 m test section (dx = 4 mm), 1.0 m long, 2 start-up +
//! 2 measured periods, about 25 s on 2 busy cores for all seven runs; full 300 cells (2 mm,
//! the tank scenario's), 2 + 4 periods, about 2.5 min.

use super::SUITE;
use crate::lbm::Backend;
use crate::{Case, CaseBuilder, Comparison, SuiteOptions};
use flowtank_fsi::coupling::{LbmTank, TankParams};
use flowtank_fsi::lbm::{ChannelFlowParams, Placement};
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_fsi::{BodyView, FlowError, FlowModel, Loads, Vec3, Water};
use flowtank_sim::plant::{FishPlant, FishPlantParams};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::time::Instant;

/// The tank's bulk speeds [m/s] (the paper's 0, 5.10, 13.6, 22.7, 32.6 cm/s).
pub const SPEEDS_M_S: [f64; 5] = [0.0, 0.051, 0.136, 0.227, 0.326];

/// The body step [s]: the lattice coupling's longest (`MAX_BODY_STEP_S`).
pub const BODY_STEP_S: f64 = 1e-3;

/// The prescribed midline motion.
#[derive(Debug, Clone)]
pub struct Motion {
    /// Rest arc length of each node [m].
    pub arc_m: Vec<f64>,
    /// Local body height at each node [m].
    pub heights_m: Vec<f64>,
    /// Tip half-amplitude [m].
    pub tip_amplitude_m: f64,
    /// Flapping frequency [Hz].
    pub frequency_hz: f64,
    /// Wavelength [m].
    pub wavelength_m: f64,
    /// Smooth start of the amplitude over this time [s].
    pub ramp_s: f64,
}

/// The smooth start `r = 3 tau^2 - 2 tau^3`, `tau = t / T_r` clamped to [0, 1], and its
/// time derivative.
fn ramp(t: f64, ramp_s: f64) -> [f64; 2] {
    if t >= ramp_s {
        return [1.0, 0.0];
    }
    let tau = (t / ramp_s).max(0.0);
    [
        tau * tau * (3.0 - 2.0 * tau),
        6.0 * tau * (1.0 - tau) / ramp_s,
    ]
}

impl Motion {
    /// The default fish body (its rod layout and node heights) with the wave of the module
    /// docs.
    ///
    /// # Errors
    /// The plant could not be built (a parameter check).
    pub fn default_fish() -> Result<Self, String> {
        let params = FishPlantParams::default();
        let plant = FishPlant::new(&params).map_err(|e| e.to_string())?;
        let rod = plant.body().rod();
        let arc_m: Vec<f64> = (0..=rod.element_count())
            .map(|i| rod.node_arc_length_m(i))
            .collect();
        let length = rod.length_m();
        let frequency_hz = flowtank_controller::valves::ValveRhythm::paper().flap_frequency_hz;
        Ok(Self {
            arc_m,
            heights_m: plant.node_heights_m().to_vec(),
            tip_amplitude_m: 0.04,
            frequency_hz,
            wavelength_m: 1.5 * length,
            ramp_s: 1.0 / frequency_hz,
        })
    }

    /// Body length [m].
    #[must_use]
    pub fn length_m(&self) -> f64 {
        self.arc_m.last().copied().unwrap_or(0.0)
    }

    /// omega [rad/s].
    #[must_use]
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }

    /// k [rad/m].
    #[must_use]
    pub fn wavenumber(&self) -> f64 {
        2.0 * PI / self.wavelength_m
    }

    /// Period [s].
    #[must_use]
    pub fn period_s(&self) -> f64 {
        1.0 / self.frequency_hz
    }

    fn amplitude(&self, s: f64) -> f64 {
        let l = self.length_m();
        self.tip_amplitude_m * (s / l) * (s / l)
    }

    /// Lateral displacement and velocity of each node at `t`.
    fn lateral(&self, t: f64) -> Vec<[f64; 2]> {
        let [r, rd] = ramp(t, self.ramp_s);
        let (w, k) = (self.omega(), self.wavenumber());
        self.arc_m
            .iter()
            .map(|&s| {
                let a = self.amplitude(s);
                let (sn, cs) = (w * t - k * s).sin_cos();
                [r * a * sn, rd * a * sn + r * a * w * cs]
            })
            .collect()
    }

    /// Node positions and velocities at `t` (head at the origin, x downstream).
    pub fn state(&self, t: f64, positions: &mut Vec<Vec3>, velocities: &mut Vec<Vec3>) {
        let lat = self.lateral(t);
        let n = lat.len();
        positions.clear();
        velocities.clear();
        positions.push([0.0, lat[0][0], 0.0]);
        velocities.push([0.0, lat[0][1], 0.0]);
        for i in 1..n {
            let ds = self.arc_m[i] - self.arc_m[i - 1];
            let (dy, dv) = (lat[i][0] - lat[i - 1][0], lat[i][1] - lat[i - 1][1]);
            let dx = (ds * ds - dy * dy).max(0.0).sqrt();
            let dxdt = if dx > 0.0 { -dy * dv / dx } else { 0.0 };
            let (p, v) = (positions[i - 1], velocities[i - 1]);
            positions.push([p[0] + dx, lat[i][0], 0.0]);
            velocities.push([v[0] + dxdt, lat[i][1], 0.0]);
        }
    }

    /// Phase of the tip's lateral displacement, `y_tip = A sin(omega t + phase)` [rad].
    #[must_use]
    pub fn tip_phase_rad(&self) -> f64 {
        -self.wavenumber() * self.length_m()
    }
}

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
fn wrap(a: f64) -> f64 {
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

/// The added mass per length of a strip of height `h`, `rho pi h^2 / 4` [kg/m].
fn strip_added_mass(density: f64, h: f64) -> f64 {
    density * PI * h * h / 4.0
}

/// Solves `a x = b` (complex, partial pivoting); `None` for a singular matrix.
fn solve_complex(mut a: Vec<Vec<Complex64>>, mut b: Vec<Complex64>) -> Option<Vec<Complex64>> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm()))?;
        if a[pivot][col].norm() < f64::MIN_POSITIVE {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..n {
            let f = a[row][col] / a[col][col];
            if f.norm() == 0.0 {
                continue;
            }
            let (upper, lower) = a.split_at_mut(row);
            for (x, &p) in lower[0][col..].iter_mut().zip(&upper[col][col..]) {
                *x -= f * p;
            }
            let bc = b[col];
            b[row] -= f * bc;
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    for row in (0..n).rev() {
        let mut acc = b[row];
        for k in row + 1..n {
            acc -= a[row][k] * x[k];
        }
        x[row] = acc / a[row][row];
    }
    Some(x)
}

/// Linear (small-amplitude) potential-flow lateral forces of the motion's fundamental, as
/// complex amplitudes against `sin(omega t)`: `F(t) = Im(F e^(i omega t))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTheory {
    /// Slender-body (elongated-body) theory, the reduced-order model's limit [N].
    pub strip: Complex64,
    /// The infinitely tall waving plate, the lattice tank's limit, strip-scaled by the local
    /// height [N].
    pub plate: Complex64,
}

impl LinearTheory {
    /// `|plate| / |strip|`.
    #[must_use]
    pub fn ratio(&self) -> f64 {
        self.plate.norm() / self.strip.norm()
    }

    /// `arg(plate / strip)` [rad].
    #[must_use]
    pub fn phase_rad(&self) -> f64 {
        (self.plate / self.strip).arg()
    }
}

/// The lateral force of a flat plate of chord `length` (leading edge at 0) in the plane,
/// moving with the required normal velocity `normal_velocity(x)` (complex amplitude at
/// `omega`) in a stream `speed` along +x, by linear 2D potential flow, each chordwise strip's
/// force per depth weighted by `height_at(x)`; `height_integral_from(x)` is `int_x^L h`.
/// See [`Motion::linear_theory`].
fn plate_force(
    length: f64,
    omega: f64,
    speed: f64,
    density: f64,
    normal_velocity: &dyn Fn(f64) -> Complex64,
    height_at: &dyn Fn(f64) -> f64,
    height_integral_from: &dyn Fn(f64) -> f64,
) -> Complex64 {
    let i = Complex64::i();
    let nan = Complex64::new(f64::NAN, f64::NAN);
    if speed > 0.0 {
        let panels = 400;
        let d = length / panels as f64;
        let xv: Vec<f64> = (0..panels).map(|j| (j as f64 + 0.25) * d).collect();
        let xc: Vec<f64> = (0..panels).map(|j| (j as f64 + 0.75) * d).collect();
        let wake_wavelength = 2.0 * PI * speed / omega;
        let dw = d.min(wake_wavelength / 40.0);
        let wake_length = (60.0 * wake_wavelength).max(20.0 * length);
        let wake_count = (wake_length / dw) as usize;
        let mut a = vec![vec![Complex64::new(0.0, 0.0); panels]; panels];
        let mut rhs = Vec::with_capacity(panels);
        for (row, &x) in a.iter_mut().zip(&xc) {
            // the wake's downwash at x per unit bound circulation
            let mut wake = Complex64::new(0.0, 0.0);
            for m in 0..wake_count {
                let xw = length + 0.25 * d + m as f64 * dw;
                let strength = -(i * omega / speed)
                    * Complex64::from_polar(dw, -omega * (xw - length) / speed);
                wake += strength / (2.0 * PI * (x - xw));
            }
            for (entry, &xj) in row.iter_mut().zip(&xv) {
                *entry = Complex64::new(1.0 / (2.0 * PI * (x - xj)), 0.0) + wake;
            }
            rhs.push(normal_velocity(x));
        }
        solve_complex(a, rhs).map_or(nan, |gamma| {
            -density
                * gamma
                    .iter()
                    .zip(&xv)
                    .map(|(&g, &x)| {
                        g * (i * omega * height_integral_from(x) + speed * height_at(x))
                    })
                    .sum::<Complex64>()
        })
    } else {
        let nodes = 200;
        let b = 0.5 * length;
        let t: Vec<f64> = (1..=nodes)
            .map(|k| ((2 * k - 1) as f64 * PI / (2 * nodes) as f64).cos())
            .collect();
        let mut a = vec![vec![Complex64::new(0.0, 0.0); nodes]; nodes];
        let mut rhs = vec![Complex64::new(0.0, 0.0); nodes];
        for (j, (row, r)) in a.iter_mut().zip(&mut rhs).take(nodes - 1).enumerate() {
            let x = ((j + 1) as f64 * PI / nodes as f64).cos();
            for (entry, &tk) in row.iter_mut().zip(&t) {
                *entry = Complex64::new(1.0 / (nodes as f64 * (tk - x)), 0.0);
            }
            *r = -2.0 * normal_velocity(b + b * x);
        }
        // Kelvin: no net circulation
        a[nodes - 1]
            .iter_mut()
            .for_each(|e| *e = Complex64::new(1.0, 0.0));
        solve_complex(a, rhs).map_or(nan, |g| {
            -density
                * i
                * omega
                * b
                * (PI / nodes as f64)
                * g.iter()
                    .zip(&t)
                    .map(|(&gk, &tk)| gk * height_integral_from(b + b * tk))
                    .sum::<Complex64>()
        })
    }
}

impl Motion {
    /// Complex amplitude of the fluid's required normal velocity `w = (d/dt + U d/ds) y` at
    /// arc length `s` (the small-amplitude wave, after the start).
    fn normal_velocity(&self, s: f64, speed: f64) -> Complex64 {
        let (w, k, l) = (self.omega(), self.wavenumber(), self.length_m());
        let a = self.tip_amplitude_m * (s / l) * (s / l);
        let da = 2.0 * self.tip_amplitude_m * s / (l * l);
        let i = Complex64::i();
        (i * w * a + speed * (da - i * k * a)) * Complex64::from_polar(1.0, -k * s)
    }

    /// The dual cell `[lo, hi]` of node `i` (midpoints between nodes; the ends at the ends).
    fn cell(&self, i: usize) -> (f64, f64) {
        let n = self.arc_m.len();
        let lo = if i == 0 {
            self.arc_m[0]
        } else {
            0.5 * (self.arc_m[i - 1] + self.arc_m[i])
        };
        let hi = if i + 1 == n {
            self.arc_m[n - 1]
        } else {
            0.5 * (self.arc_m[i] + self.arc_m[i + 1])
        };
        (lo, hi)
    }

    /// The body height at arc length `s`: the nearest node's (the nodes' dual cells, as the
    /// reduced-order model integrates them).
    fn height_at(&self, s: f64) -> f64 {
        (0..self.arc_m.len())
            .find(|&i| s <= self.cell(i).1)
            .map_or(0.0, |i| self.heights_m[i])
    }

    /// `int_s^L h ds'` [m^2].
    fn height_integral_from(&self, s: f64) -> f64 {
        (0..self.arc_m.len())
            .map(|i| {
                let (lo, hi) = self.cell(i);
                self.heights_m[i] * (hi - lo.max(s)).max(0.0)
            })
            .sum()
    }

    /// The two linear theories at free stream `speed` [m/s] in water of `density`.
    ///
    /// Strip (Lighthill 1960, small-amplitude elongated-body theory): lateral force per
    /// length `f = -(d/dt + U d/ds)(m_a w)`, integrated over the nodes' dual cells:
    /// `F = -i omega sum m_a w ds - U (m_a w)(L)` (nothing at the clamped head, where y and
    /// y' vanish).
    ///
    /// Plate (2D unsteady thin-aerofoil theory of a waving plate, Wu 1961, J. Fluid Mech.
    /// 10:321, solved numerically): a flat plate of chord L in the mid-plane, bound vortex
    /// sheet `gamma` with `(1/2 pi) int gamma(xi) / (x - xi) dxi + (wake) = w(x)`; the
    /// pressure jump `rho (i omega int_0^x gamma + U gamma)`, weighted by the local height:
    /// `F = -rho sum Gamma_j (i omega H(x_j) + U h(x_j))`, `H(x) = int_x^L h`. At `U > 0`:
    /// 400 lumped vortices at the panels' quarter points, collocation at the three-quarter
    /// points (the Kutta condition at the trailing edge), the wake a vortex sheet
    /// `-(i omega / U) Gamma_b exp(-i omega (x - L) / U)` (Kelvin's theorem) over
    /// `max(60 U / f, 20 L)`; it reproduces Theodorsen's heaving-plate lift to 1 %. At
    /// `U = 0` there is no wake and no circulation: Gauss-Chebyshev quadrature of the
    /// singular integral equation (Erdogan & Gupta 1972, Q. Appl. Math. 29:525) with zero
    /// total circulation (the non-circulatory solution, exact for a heaving plate:
    /// `rho pi (L/2)^2`).
    #[must_use]
    pub fn linear_theory(&self, speed: f64, density: f64) -> LinearTheory {
        let i = Complex64::i();
        let w = self.omega();
        let l = self.length_m();
        let n = self.arc_m.len();
        let mut strip = Complex64::new(0.0, 0.0);
        for j in 0..n {
            let (lo, hi) = self.cell(j);
            let m = strip_added_mass(density, self.heights_m[j]);
            strip -= i * w * m * self.normal_velocity(self.arc_m[j], speed) * (hi - lo);
        }
        strip -= speed
            * strip_added_mass(density, self.heights_m[n - 1])
            * self.normal_velocity(l, speed);
        let plate = plate_force(
            l,
            w,
            speed,
            density,
            &|x| self.normal_velocity(x, speed),
            &|x| self.height_at(x),
            &|x| self.height_integral_from(x),
        );
        LinearTheory { strip, plate }
    }
}

/// A speed in cm/s as the paper writes it (0, 5.10, 13.6, 22.7, 32.6).
fn speed_label(speed_m_s: f64) -> String {
    let cm = speed_m_s * 100.0;
    if cm == 0.0 {
        "0".into()
    } else if cm < 10.0 {
        format!("{cm:.2}")
    } else {
        format!("{cm:.1}")
    }
}

/// Relative tolerance of the lattice's small-amplitude lateral force against the plate
/// theory at cell `dx_m`: `0.1 + 15 dx / L` (measured +28 % at 4 mm, +17 % at 2 mm cells,
/// first order in dx from above: the diffuse interface adds about two cells to the chord and
/// the smeared boundary layer its viscous added mass).
fn plate_tolerance(dx_m: f64, length_m: f64) -> f64 {
    0.1 + 15.0 * dx_m / length_m
}

const WHAT: &str = "prescribed travelling wave y = A_tip (s/L)^2 sin(omega t - k s) on the default \
     fish midline (A_tip 40 mm, f 1.2 Hz, wavelength 1.5 L, 1 ms body steps), the reduced-order \
     model (rom: elongated-body theory + resistive drag, no body-carried added mass, no inflow \
     turbulence) against the lattice tank (lbm: 2D mid-plane, Smagorinsky BGK, forces strip-scaled \
     by the local height, added-mass stabilisation off)";

/// The cross-check cases: a small-amplitude wave in still water against each model's linear
/// theory, the robot's wave at each tank speed (both models, their differences), and the
/// straight body's drag at the top speed.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let backend = match Backend::for_cases(options, SUITE, &["rom-cross-check"]) {
        Ok(b) => b,
        Err(failed) => return failed,
    };
    let motion = match Motion::default_fish() {
        Ok(m) => m,
        Err(e) => {
            return vec![Case::failed(
                SUITE,
                "rom-cross-check",
                "default fish body",
                1.0,
                "-",
                &e,
            )];
        }
    };
    let setup = if options.quick { quick() } else { full() };
    let placement = &backend.single;
    let rho = Water::default().density_kg_m3;
    let grid = format!(
        "{} cells across 0.6 m (dx = {:.1} mm), {:.1} m test section, {} start-up + {} measured periods, {} backend",
        setup.cells_across,
        600.0 / setup.cells_across as f64,
        setup.length_m,
        setup.startup_periods,
        setup.measured_periods,
        backend.name()
    );
    let mut out = Vec::new();
    small_amplitude_cases(&motion, &setup, placement, &grid, &mut out);
    speed_cases(&motion, &setup, placement, &grid, rho, &mut out);
    straight_body_cases(&motion, &setup, placement, &grid, rho, &mut out);
    out
}

/// Still water, tip amplitude 4 mm: each model against its own linear theory.
fn small_amplitude_cases(
    motion: &Motion,
    setup: &Setup,
    placement: &Placement,
    grid: &str,
    out: &mut Vec<Case>,
) {
    let case = "rom-cross-check-small-amplitude";
    let small = Motion {
        tip_amplitude_m: 0.004,
        ..motion.clone()
    };
    let theory = small.linear_theory(0.0, Water::default().density_kg_m3);
    let m = match run(&small, 0.0, setup, placement) {
        Ok(m) => m,
        Err(e) => {
            out.push(Case::failed(
                SUITE,
                case,
                "rom_lateral_force_over_linear_strip_theory",
                1.0,
                "1",
                &e.to_string(),
            ));
            return;
        }
    };
    let s1 = format!(
        "Lighthill 1960 (J. Fluid Mech. 9:305) small-amplitude elongated-body theory, lateral force \
         -d/dt sum m_a w ds with m_a = rho pi h^2 / 4 ({:.4} N here), on the {WHAT} at A_tip = 4 mm \
         (KC = 2 pi A_tip / h = 0.4) in still water: the large-amplitude and drag terms are O(A/L) \
         below it (measured -1.3 %); tolerance 5 %",
        theory.strip.norm()
    );
    out.push(
        CaseBuilder {
            suite: SUITE,
            case,
            source: &s1,
        }
        .relative(
            "rom_lateral_force_over_linear_strip_theory",
            1.0,
            m.rom.lateral_amplitude_n / theory.strip.norm(),
            0.05,
            "1",
        ),
    );
    let tol = plate_tolerance(m.dx_m, small.length_m());
    let s2 = format!(
        "2D potential flow of the infinitely tall waving plate (non-circulatory at U = 0, zero total \
         circulation; Gauss-Chebyshev solution of the singular integral equation, exact for the \
         heaving plate rho pi (L/2)^2), strip-scaled by the local height: {:.4} N, {:.2} times the \
         slender strip's; same wave at A_tip = 4 mm in still water, {grid}. The diffuse interface \
         over-predicts at first order in dx (measured +28 % at 4 mm, +17 % at 2 mm cells): tolerance \
         0.1 + 15 dx / L = {:.0} %",
        theory.plate.norm(),
        theory.ratio(),
        100.0 * tol
    );
    let b = CaseBuilder {
        suite: SUITE,
        case,
        source: &s2,
    };
    out.push(b.relative(
        "lbm_lateral_force_over_linear_plate_theory",
        1.0,
        m.lbm.lateral_amplitude_n / theory.plate.norm(),
        tol,
        "1",
    ));
    let s3 = format!(
        "phase of the plate theory's lateral force against the strip theory's, arg(F_plate / \
         F_strip) = {:.1} deg (the plate's added mass weights the body's middle more than the tail), \
         against the measured LBM - ROM phase at A_tip = 4 mm in still water (measured 4-6 deg \
         below it at 4 and 2 mm cells); tolerance 15 deg",
        theory.phase_rad().to_degrees()
    );
    out.push(phase_case(case, &theory, &m, 15.0, &s3));
}

/// The LBM − ROM phase of the lateral force's fundamental against the linear theories'
/// `arg(F_plate / F_strip)`, within `tolerance_deg`.
fn phase_case(
    case: &str,
    theory: &LinearTheory,
    m: &Measurement,
    tolerance_deg: f64,
    source: &str,
) -> Case {
    Case::new(
        SUITE,
        case,
        "lateral_force_phase_lbm_minus_rom_deg",
        theory.phase_rad().to_degrees(),
        wrap(m.lbm.lateral_phase_rad - m.rom.lateral_phase_rad).to_degrees(),
        tolerance_deg,
        "deg",
        Comparison::Absolute,
        source,
    )
}

/// The robot's wave at each tank speed.
fn speed_cases(
    motion: &Motion,
    setup: &Setup,
    placement: &Placement,
    grid: &str,
    rho: f64,
    out: &mut Vec<Case>,
) {
    let mut previous: Option<Measurement> = None;
    let mut still_water_thrust: Option<f64> = None;
    for &speed in &SPEEDS_M_S {
        let case = format!("rom-cross-check-{}cm_s", speed_label(speed));
        let case = case.as_str();
        let theory = motion.linear_theory(speed, rho);
        let m = match run(motion, speed, setup, placement) {
            Ok(m) => m,
            Err(e) => {
                out.push(Case::failed(
                    SUITE,
                    case,
                    "lbm_thrust_n",
                    0.0,
                    "N",
                    &e.to_string(),
                ));
                previous = None;
                continue;
            }
        };
        // thrust of each model: positive in still water, falling with the speed
        for (name, model, prev) in [
            ("rom", m.rom, previous.map(|p| p.rom.thrust_n)),
            ("lbm", m.lbm, previous.map(|p| p.lbm.thrust_n)),
        ] {
            let quantity = format!("{name}_thrust_n");
            if speed == 0.0 {
                let src = format!(
                    "a backward travelling wave in still water pushes water backwards: Lighthill's mean \
                     thrust (m_a/2) <(dy/dt)^2> at the tail is positive, and no drag opposes it at \
                     U = 0; {WHAT}; {grid}"
                );
                out.push(Case::new(
                    SUITE,
                    case,
                    &quantity,
                    0.0,
                    model.thrust_n,
                    0.0,
                    "N",
                    Comparison::AtLeast,
                    &src,
                ));
            } else if let Some(p) = prev {
                let src = format!(
                    "the mean thrust falls with the speed: elongated-body theory's T(0) - T(U) grows \
                     as U^2 (Lighthill 1960) and the drag grows with U; bound: the same model's thrust \
                     at the next lower tank speed; {WHAT}; {grid}"
                );
                out.push(Case::new(
                    SUITE,
                    case,
                    &quantity,
                    p,
                    model.thrust_n,
                    0.0,
                    "N",
                    Comparison::AtMost,
                    &src,
                ));
            }
        }
        if speed == 0.0 {
            still_water_thrust = Some(m.rom.thrust_n);
        }
        if let Some(t0) = still_water_thrust {
            let src = format!(
                "the lattice tank's mean thrust minus the reduced-order model's, within the fast \
                 model's still-water thrust ({t0:.4} N): measured +0.009, +0.004, -0.001, -0.019, -0.058 N at 4 mm \
                 cells and +0.034, +0.031, +0.019, +0.004, -0.031 N at 2 mm cells from 0 to 32.6 cm/s, \
                 the LBM's still-water thrust rising with resolution \
                 (2D vortex shedding, 0.108/0.133/0.152 N at 4/2/1 mm) and its drag at the top speeds \
                 above Blasius (the straight body's drag is 3-5 times Blasius' laminar friction at \
                 2-4 mm cells, first order in dx); {WHAT}; {grid}"
            );
            out.push(Case::new(
                SUITE,
                case,
                "thrust_difference_lbm_minus_rom_n",
                0.0,
                m.lbm.thrust_n - m.rom.thrust_n,
                t0.abs(),
                "N",
                Comparison::Absolute,
                &src,
            ));
        }
        // lateral force of each model against its own linear theory
        let large = "at A_tip = 40 mm (A/L = 0.17, tail slope up to 0.8) the linear theory \
             over-predicts: the section's normal turns away from y (cos^2 of the tail angle = 0.6 on \
             the lateral momentum) and the nonlinear terms take their share; measured 0.52-0.68 \
             of it (rom) and 0.51-0.78 (lbm, 1-4 mm cells); tolerance 60 %";
        let src = format!(
            "small-amplitude elongated-body theory F = -i omega sum m_a w ds - U (m_a w)(L), \
             m_a = rho pi h^2 / 4, w = (d/dt + U d/ds) y: {:.4} N; {large}; {WHAT}",
            theory.strip.norm()
        );
        out.push(Case::new(
            SUITE,
            case,
            "rom_lateral_force_amplitude_n",
            theory.strip.norm(),
            m.rom.lateral_amplitude_n,
            0.6,
            "N",
            Comparison::Relative,
            &src,
        ));
        let src = format!(
            "2D unsteady thin-aerofoil theory of the waving plate (Wu 1961, J. Fluid Mech. 10:321; \
             non-circulatory at U = 0), strip-scaled by the local height: {:.4} N; {large}; {WHAT}; \
             {grid}",
            theory.plate.norm()
        );
        out.push(Case::new(
            SUITE,
            case,
            "lbm_lateral_force_amplitude_n",
            theory.plate.norm(),
            m.lbm.lateral_amplitude_n,
            0.6,
            "N",
            Comparison::Relative,
            &src,
        ));
        let src = format!(
            "the strip assumption's two limits: the lattice's mid-plane is the infinitely tall plate \
             (h >> L), the reduced-order model the slender body (h << L); their linear theories' \
             ratio {:.2} at this speed (3.78 in still water, rising with U because the slender body's \
             tail sheds the lateral momentum U (m_a w)(L)); the 3D body (h/L = 0.3) lies between, \
             near the slender limit (Brennen 1982: a rectangular plate of aspect 3.4 has 0.85 of the \
             strip added mass, notes/fsi.md 5.3). Measured 0.75-1.45 times the ratio (1-4 mm cells; \
             the large-amplitude factors of the two differ); tolerance 60 %; {WHAT}; {grid}",
            theory.ratio()
        );
        out.push(Case::new(
            SUITE,
            case,
            "lateral_force_amplitude_ratio_lbm_over_rom",
            theory.ratio(),
            m.lbm.lateral_amplitude_n / m.rom.lateral_amplitude_n,
            0.6,
            "1",
            Comparison::Relative,
            &src,
        ));
        let src = format!(
            "phase of the lateral force's fundamental, LBM minus ROM, against the linear theories' \
             arg(F_plate / F_strip) = {:.1} deg at this speed; the ROM leads the tip's displacement \
             by {:.0} deg, the LBM by {:.0} deg. The 2D plate sheds vortices at large amplitude, \
             which adds a drag-like lag that grows as the grid is refined (measured -42 to +18 deg from \
             the linear value at 1-4 mm cells); tolerance 45 deg; {WHAT}; {grid}",
            theory.phase_rad().to_degrees(),
            m.rom.lateral_phase_rad.to_degrees(),
            m.lbm.lateral_phase_rad.to_degrees()
        );
        out.push(phase_case(case, &theory, &m, 45.0, &src));
        let src = format!(
            "Newton's third law between the markers' force on the body and the force the lattice \
             received, per lattice step, over the whole run (CouplingReport::momentum_balance_error; \
             rounding: measured below 1e-13); {grid}"
        );
        out.push(Case::new(
            SUITE,
            case,
            "lbm_momentum_balance_error",
            1e-9,
            m.momentum_balance_error,
            0.0,
            "1",
            Comparison::AtMost,
            &src,
        ));
        let src = format!(
            "largest no-slip error of the tank's markers over the measured periods, relative to the \
             body's fastest point (3 conjugate-residual forcing iterations, Peskin's 4-point kernel; \
             measured about 2 %); bound 5 %; {grid}"
        );
        out.push(Case::new(
            SUITE,
            case,
            "lbm_no_slip_error",
            0.05,
            m.no_slip_error,
            0.0,
            "1",
            Comparison::AtMost,
            &src,
        ));
        previous = Some(m);
    }
}

/// The straight body at rest in the top speed's stream: the drag both models give it.
fn straight_body_cases(
    motion: &Motion,
    setup: &Setup,
    placement: &Placement,
    grid: &str,
    rho: f64,
    out: &mut Vec<Case>,
) {
    let speed = SPEEDS_M_S[SPEEDS_M_S.len() - 1];
    let case = format!("rom-cross-check-straight-body-{}cm_s", speed_label(speed));
    let case = case.as_str();
    let straight = Motion {
        tip_amplitude_m: 0.0,
        ..motion.clone()
    };
    // Blasius' laminar friction on both sides, strip-wise: rho C_f U^2 int h ds
    let nu = Water::default().kinematic_viscosity_m2_s;
    let cf = 1.328 / (speed * motion.length_m() / nu).sqrt();
    let wetted: f64 = (0..motion.arc_m.len())
        .map(|i| {
            let (lo, hi) = motion.cell(i);
            motion.heights_m[i] * (hi - lo)
        })
        .sum();
    let blasius = rho * cf * speed * speed * wetted;
    let m = match run(&straight, speed, setup, placement) {
        Ok(m) => m,
        Err(e) => {
            out.push(Case::failed(
                SUITE,
                case,
                "lbm_drag_over_blasius",
                1.0,
                "1",
                &e.to_string(),
            ));
            return;
        }
    };
    let src = format!(
        "Blasius' laminar flat-plate friction on both sides, C_f = 1.328 / sqrt(Re_L) at Re_L = \
         {:.2e}: {blasius:.5} N on the straight body at rest (the reduced-order model's resistive \
         friction by construction)",
        speed * motion.length_m() / nu
    );
    out.push(Case::new(
        SUITE,
        case,
        "rom_drag_over_blasius",
        1.0,
        -m.rom.thrust_n / blasius,
        1e-6,
        "1",
        Comparison::Relative,
        &src,
    ));
    let bound = 1.0 + 300.0 * m.dx_m / motion.length_m();
    let src = format!(
        "the lattice tank's drag on the straight body against Blasius' laminar friction \
         ({blasius:.5} N): the immersed boundary's diffuse interface (Peskin's 4-point kernel, two \
         cells either side) and the unresolved boundary layer over-predict the skin friction at \
         first order in dx (measured 5.0 at 4 mm, 3.0 at 2 mm cells); bound 1 + 300 dx / L = \
         {bound:.1}. The flapping body's thrust deficit against the ROM at this speed carries this \
         excess; {grid}"
    );
    out.push(Case::new(
        SUITE,
        case,
        "lbm_drag_over_blasius",
        bound,
        -m.lbm.thrust_n / blasius,
        0.0,
        "1",
        Comparison::AtMost,
        &src,
    ));
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;

    #[test]
    fn the_motion_is_inextensible_and_its_velocity_is_the_derivative() {
        let m = Motion::default_fish().unwrap();
        assert_eq!(m.arc_m.len(), m.heights_m.len());
        let (mut x, mut v) = (Vec::new(), Vec::new());
        let (mut xm, mut vm) = (Vec::new(), Vec::new());
        let (mut xp, mut vp) = (Vec::new(), Vec::new());
        let h = 1e-6;
        for t in [0.1, 0.5, 0.9, 1.3, 2.0] {
            m.state(t, &mut x, &mut v);
            m.state(t - h, &mut xm, &mut vm);
            m.state(t + h, &mut xp, &mut vp);
            for i in 1..x.len() {
                let d = [x[i][0] - x[i - 1][0], x[i][1] - x[i - 1][1]];
                let ds = m.arc_m[i] - m.arc_m[i - 1];
                assert!((d[0].hypot(d[1]) - ds).abs() < 1e-12);
            }
            for i in 0..x.len() {
                for c in 0..2 {
                    let fd = (xp[i][c] - xm[i][c]) / (2.0 * h);
                    assert!((fd - v[i][c]).abs() < 1e-6, "{t} {i} {c}: {fd} {}", v[i][c]);
                }
            }
        }
        m.state(3.0, &mut x, &mut v);
        let tip = x.last().unwrap()[1];
        let expected = m.tip_amplitude_m * (m.omega() * 3.0 + m.tip_phase_rad()).sin();
        assert!((tip - expected).abs() < 1e-12);
    }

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

    #[test]
    fn the_plate_theory_gives_the_heaving_plate() {
        let (b, w) = (0.115, 7.54);
        let heave = |_: f64| Complex64::new(0.0, w);
        let one = |_: f64| 1.0;
        let from = |x: f64| 2.0 * b - x;
        // still water: the added mass rho pi b^2
        let f = plate_force(2.0 * b, w, 0.0, 1000.0, &heave, &one, &from);
        let exact = -1000.0 * PI * b * b * Complex64::new(0.0, w) * Complex64::new(0.0, w);
        assert!((f - exact).norm() < 1e-9 * exact.norm(), "{f} {exact}");
        // Theodorsen: F = -rho pi b^2 dw/dt - 2 pi rho U b C(k) w at k = omega b / U = 8.671,
        // C(k) = H1(k) / (H1(k) + i H0(k)) (Hankel functions of the second kind, scipy):
        // 2354.236 - 272.854 i for w = i omega, rho = 1000, U = 0.1
        let f = plate_force(2.0 * b, w, 0.1, 1000.0, &heave, &one, &from);
        let theodorsen = Complex64::new(2354.236, -272.854);
        assert!((f - theodorsen).norm() < 0.01 * theodorsen.norm(), "{f}");
    }

    #[test]
    fn the_linear_theories_of_the_fish_wave() {
        let m = Motion::default_fish().unwrap();
        let still = m.linear_theory(0.0, 998.0);
        // the still-water ratio and phase of the two limits (scripted in numpy, 1e-3)
        assert!((still.ratio() - 3.785).abs() < 0.01, "{}", still.ratio());
        assert!((still.phase_rad().to_degrees() - 11.0).abs() < 0.5);
        let top = m.linear_theory(0.326, 998.0);
        assert!((top.ratio() - 5.15).abs() < 0.05, "{}", top.ratio());
        assert!(top.strip.norm() < still.strip.norm());
    }

    #[test]
    #[ignore = "runs the case group (QUICK=0 for the full one) and prints it"]
    fn print_cases() {
        let quick = std::env::var("QUICK").map_or(true, |q| q != "0");
        let clock = Instant::now();
        let cases = cases(SuiteOptions { quick, gpu: false });
        for c in &cases {
            println!(
                "{} {:<48} {:>12.5} {:>12.5} {:>9.3} {:?} {}",
                c.case, c.quantity, c.reference, c.measured, c.tolerance, c.comparison, c.pass
            );
        }
        println!("{:.1} s", clock.elapsed().as_secs_f64());
    }

    #[test]
    #[ignore = "prints the measurements (cargo test --release ... -- --ignored --nocapture)"]
    fn print_measurements() {
        let mut m = Motion::default_fish().unwrap();
        if let Ok(a) = std::env::var("AMP") {
            m.tip_amplitude_m = a.parse().unwrap();
        }
        let mut setup = match std::env::var("SETUP").as_deref() {
            Ok("full") => full(),
            _ => quick(),
        };
        if let Ok(c) = std::env::var("CELLS") {
            setup.cells_across = c.parse().unwrap();
        }
        if let Ok(p) = std::env::var("PERIODS") {
            setup.measured_periods = p.parse().unwrap();
        }
        let speeds: Vec<f64> = std::env::var("SPEEDS").map_or(SPEEDS_M_S.to_vec(), |s| {
            s.split(',').map(|v| v.parse().unwrap()).collect()
        });
        for u in speeds {
            let r = run(&m, u, &setup, &Backend::cpu().single).unwrap();
            let t = m.linear_theory(u, 998.0);
            println!(
                "{r:#?}\n{t:?} ratio {} phase {}",
                t.ratio(),
                t.phase_rad().to_degrees()
            );
        }
    }
}
