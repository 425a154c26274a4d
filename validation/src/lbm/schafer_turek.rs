//! Schäfer & Turek's laminar flow around a cylinder (Schäfer, Turek, Durst, Krause &
//! Rannacher, "Benchmark computations of laminar flow around a cylinder", Notes Numer. Fluid
//! Mech. 52, 547-566, 1996): a channel 2.2 x 0.41 m, a cylinder of diameter D = 0.1 m centred at
//! (0.2, 0.2) m, parabolic inflow with centreline speed U_m, nu = 1e-3 m^2/s, rho = 1 kg/m^3.
//! 2D-1: U_m = 0.3 m/s (Re = U_mean D / nu = 20, steady); 2D-2: U_m = 1.5 m/s (Re = 100,
//! periodic vortex shedding). Coefficients use U_mean = 2 U_m / 3:
//! `c_D = 2 F_x / (rho U_mean^2 D)`, `c_L = 2 F_y / (rho U_mean^2 D)`, `St = D f / U_mean`,
//! and `delta_p = p(0.15, 0.2) - p(0.25, 0.2)` in Pa.
//!
//! Set-up here: D2Q9, incompressible TRT (He & Luo 1997) with Lambda = 1/4, the parabolic
//! velocity inlet (moving-wall bounce-back with the wall velocity where each link crosses the
//! inlet), the anti-bounce-back pressure outlet (2D-1) or the convective outlet (2D-2),
//! half-way bounce-back channel walls, Bouzidi interpolated bounce-back on the cylinder and
//! momentum-exchange forces (see `flowtank_fsi::lbm::domain`). The figures measured while the
//! set-ups were chosen are in docs/validation/schafer-turek.md.

use flowtank_fsi::lbm::domain::WallRule;
use flowtank_fsi::lbm::{
    Channel, Fields, Inlet, LatticeSolver, LbmError, Operator, Outlet, Placement, Profile, Shape,
    boundaries::Boundaries, lattice,
};

/// Channel length [m].
pub const LENGTH_M: f64 = 2.2;
/// Channel height [m].
pub const HEIGHT_M: f64 = 0.41;
/// Cylinder diameter [m].
pub const DIAMETER_M: f64 = 0.1;
/// Cylinder centre [m].
pub const CENTER_M: [f64; 2] = [0.2, 0.2];
/// Kinematic viscosity [m^2/s].
pub const VISCOSITY_M2_S: f64 = 1e-3;

/// The benchmark's channel (height [`HEIGHT_M`], the cylinder of [`DIAMETER_M`] at
/// [`CENTER_M`]) at some length and resolution: half-way bounce-back side walls, the parabolic
/// velocity inlet, Bouzidi bounce-back on the cylinder (the channel's only obstacle). Shared
/// with the Turek-Hron FSI cases (`crate::fsi::turek_hron`), whose channel is 2.5 m long.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderChannel {
    /// Channel length [m].
    pub length_m: f64,
    /// Lattice spacing [m].
    pub dx_m: f64,
    /// Centreline inflow speed in lattice units.
    pub max_velocity_lattice: f64,
    /// Steps of the inlet's ramp `(1 - cos(pi t / T)) / 2` (0: full speed from the start).
    pub ramp_steps: u64,
    /// The collision operator.
    pub operator: Operator,
    /// The outflow condition.
    pub outlet: Outlet,
}

impl CylinderChannel {
    /// Builds the lattice: initialised with the inflow parabola everywhere (the cylinder at
    /// rest) without a ramp, so that the start-up transient is short; at rest with one.
    ///
    /// # Errors
    /// The solver's set-up checks.
    pub fn build(&self, placement: &Placement) -> Result<Box<dyn LatticeSolver>, LbmError> {
        let dx = self.dx_m;
        let nx = (self.length_m / dx).round() as usize;
        let ny = (HEIGHT_M / dx).round() as usize;
        let profile = Profile::Parabolic {
            max_velocity: self.max_velocity_lattice,
        };
        let channel = Channel {
            walls: Boundaries::ChannelWalls,
            inlet: Some(Inlet {
                profile,
                ramp_steps: self.ramp_steps,
                turbulence: None,
            }),
            outlet: self.outlet,
            sponge: None,
            wall_rule: WallRule::Bouzidi,
            obstacles: vec![Shape::Circle {
                center: [CENTER_M[0] / dx, CENTER_M[1] / dx],
                radius: 0.5 * DIAMETER_M / dx,
            }],
        };
        let mut lbm = placement.channel(nx, ny, self.operator, channel, [0.0, 0.0])?;
        let h = ny as f64;
        let start = if self.ramp_steps == 0 { 1.0 } else { 0.0 };
        lbm.init_populations(&|_, y| {
            lattice::equilibrium(1.0, start * profile.at(y as f64 + 0.5, h), 0.0)
        })?;
        Ok(lbm)
    }
}

/// A lattice set-up of the benchmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Cells across the cylinder's diameter.
    pub cells_per_diameter: usize,
    /// Centreline inflow speed in lattice units (sets the Mach number and the time step).
    pub max_velocity_lattice: f64,
    /// Magic parameter of the incompressible TRT operator (`None`: plain BGK, for comparison).
    pub trt_magic: Option<f64>,
    /// Reynolds number (20 or 100).
    pub reynolds: f64,
    /// The outflow condition at x = 2.2 m.
    pub outlet: Outlet,
}

impl Setup {
    /// Lattice spacing [m].
    #[must_use]
    pub fn dx_m(&self) -> f64 {
        DIAMETER_M / self.cells_per_diameter as f64
    }

    fn mean_velocity_lattice(&self) -> f64 {
        2.0 / 3.0 * self.max_velocity_lattice
    }

    fn diameter_lattice(&self) -> f64 {
        self.cells_per_diameter as f64
    }

    /// The collision operator.
    #[must_use]
    pub fn operator(&self) -> Operator {
        let nu = self.mean_velocity_lattice() * self.diameter_lattice() / self.reynolds;
        let tau = 3.0 * nu + 0.5;
        match self.trt_magic {
            None => Operator::Bgk { tau },
            // He & Luo's incompressible equilibrium: with the weakly compressible one the
            // velocity-inlet/pressure-outlet channel's Ma^2 density gradient raises c_D by ~4 %
            // at u_max = 0.1 (docs/validation/schafer-turek.md §2)
            Some(magic) => Operator::IncompressibleTrt { tau, magic },
        }
    }

    /// Physical seconds per step (the benchmark's U_mean = 2 U_m / 3 maps to the lattice's).
    #[must_use]
    pub fn dt_s(&self) -> f64 {
        let u_mean_m_s = self.reynolds * VISCOSITY_M2_S / DIAMETER_M;
        self.dx_m() * self.mean_velocity_lattice() / u_mean_m_s
    }

    /// Builds the lattice, initialised with the inflow parabola everywhere (the cylinder at
    /// rest), so that the start-up transient is short.
    ///
    /// # Errors
    /// The solver's set-up checks.
    pub fn build(&self, placement: &Placement) -> Result<Box<dyn LatticeSolver>, LbmError> {
        CylinderChannel {
            length_m: LENGTH_M,
            dx_m: self.dx_m(),
            max_velocity_lattice: self.max_velocity_lattice,
            ramp_steps: 0,
            operator: self.operator(),
            outlet: self.outlet,
        }
        .build(placement)
    }

    /// `(c_D, c_L)` from the lattice force on the cylinder.
    #[must_use]
    pub fn coefficients(&self, force: [f64; 2]) -> (f64, f64) {
        let u = self.mean_velocity_lattice();
        let norm = 0.5 * u * u * self.diameter_lattice();
        (force[0] / norm, force[1] / norm)
    }

    /// `p(0.15, 0.2) - p(0.25, 0.2)` [Pa]: the two points lie on the cylinder's surface, so the
    /// pressure there is extrapolated from the fluid side along the centre line (quadratic
    /// through the three nearest fluid cell centres, each interpolated linearly between the
    /// two rows around y = 0.2); `p = c_s^2 rho` in lattice units scaled by `(dx/dt)^2`
    /// (rho = 1 kg/m^3).
    #[must_use]
    pub fn pressure_difference_pa(&self, f: &Fields) -> f64 {
        let dx = self.dx_m();
        let yl = CENTER_M[1] / dx - 0.5;
        let j = yl.floor() as usize;
        let ty = yl - j as f64;
        let rho = |i: usize| (1.0 - ty) * f.rho[j * f.nx + i] + ty * f.rho[(j + 1) * f.nx + i];
        let surface = |x_m: f64, upstream: bool| {
            let xs = x_m / dx; // lattice coordinate of the surface point
            // nearest fluid cell centre on the chosen side, then two more away from the body
            let first = if upstream {
                (xs - 0.5).floor() as i64
            } else {
                (xs - 0.5).ceil() as i64
            };
            let step = if upstream { -1 } else { 1 };
            let pts: Vec<(f64, f64)> = (0..3)
                .map(|k| {
                    let i = (first + step * k) as usize;
                    (i as f64 + 0.5, rho(i))
                })
                .collect();
            lagrange(&pts, xs)
        };
        let d_rho = surface(CENTER_M[0] - 0.5 * DIAMETER_M, true)
            - surface(CENTER_M[0] + 0.5 * DIAMETER_M, false);
        let scale = dx / self.dt_s();
        lattice::CS2 * d_rho * scale * scale
    }
}

impl Setup {
    /// Mean density of the fluid cells within one diameter of the cylinder's centre.
    #[must_use]
    pub fn density_near(&self, f: &Fields) -> f64 {
        let dx = self.dx_m();
        let (cx, cy) = (CENTER_M[0] / dx, CENTER_M[1] / dx);
        let (r0, r1) = (0.5 * self.diameter_lattice(), self.diameter_lattice());
        let (mut sum, mut n) = (0.0, 0.0);
        for y in 0..f.ny {
            for x in 0..f.nx {
                let r = (x as f64 + 0.5 - cx).hypot(y as f64 + 0.5 - cy);
                if r > r0 && r <= r1 {
                    sum += f.rho[y * f.nx + x];
                    n += 1.0;
                }
            }
        }
        sum / n
    }
}

/// The Lagrange polynomial through `pts` evaluated at `x`.
fn lagrange(pts: &[(f64, f64)], x: f64) -> f64 {
    pts.iter()
        .enumerate()
        .map(|(k, &(xk, yk))| {
            let w: f64 = pts
                .iter()
                .enumerate()
                .filter(|&(m, _)| m != k)
                .map(|(_, &(xm, _))| (x - xm) / (xk - xm))
                .product();
            w * yk
        })
        .sum()
}

/// Steady result of 2D-1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steady {
    /// Drag coefficient.
    pub c_d: f64,
    /// Lift coefficient.
    pub c_l: f64,
    /// Pressure difference [Pa].
    pub delta_p_pa: f64,
    /// Steps taken.
    pub steps: u64,
    /// Relative change of c_D over the last check interval.
    pub residual: f64,
    /// Mean density of the fluid within one diameter of the cylinder's centre.
    pub rho_near: f64,
}

/// Runs 2D-1 to a steady state: until c_D changes by less than `tolerance` (relative) over
/// one convective time D / U_mean, or `max_steps`.
///
/// # Errors
/// The solver's set-up checks; a diverged run.
pub fn run_steady(
    placement: &Placement,
    setup: &Setup,
    tolerance: f64,
    max_steps: u64,
) -> Result<Steady, LbmError> {
    let mut lbm = setup.build(placement)?;
    let interval = (setup.diameter_lattice() / setup.mean_velocity_lattice()).ceil() as u64;
    let mut last = f64::NAN;
    let mut residual = f64::INFINITY;
    while lbm.steps() < max_steps {
        lbm.run(interval)?;
        if !lbm.is_finite()? {
            return Err(diverged(lbm.steps()));
        }
        let (c_d, _) = setup.coefficients(first(&lbm.obstacle_forces()?));
        residual = ((c_d - last) / c_d).abs();
        last = c_d;
        if residual < tolerance {
            break;
        }
    }
    let (c_d, c_l) = setup.coefficients(first(&lbm.obstacle_forces()?));
    let fields = lbm.macroscopic()?;
    Ok(Steady {
        rho_near: setup.density_near(&fields),
        c_d,
        c_l,
        delta_p_pa: setup.pressure_difference_pa(&fields),
        steps: lbm.steps(),
        residual,
    })
}

/// The cylinder's force (the channel's only obstacle).
fn first(forces: &[[f64; 2]]) -> [f64; 2] {
    forces.first().copied().unwrap_or([f64::NAN; 2])
}

fn diverged(step: u64) -> LbmError {
    LbmError::InvalidParameter {
        name: "schafer-turek run",
        value: step as f64,
        expected: "a finite solution (the run diverged at this step)",
    }
}

/// Periodic result of 2D-2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodic {
    /// Largest drag coefficient over the last periods.
    pub c_d_max: f64,
    /// Largest lift coefficient over the last periods.
    pub c_l_max: f64,
    /// Strouhal number from the lift period.
    pub st: f64,
    /// Steps taken.
    pub steps: u64,
    /// Lift periods measured.
    pub periods: usize,
}

/// Runs 2D-2 for `duration_s` physical seconds and measures the last `periods` lift periods
/// (the first shedding builds up from the channel's slight asymmetry, 0.2 vs 0.205 m).
///
/// # Errors
/// The solver's set-up checks; a diverged run; no periodic shedding found.
pub fn run_periodic(
    placement: &Placement,
    setup: &Setup,
    duration_s: f64,
    periods: usize,
) -> Result<Periodic, LbmError> {
    let mut lbm = setup.build(placement)?;
    let steps = (duration_s / setup.dt_s()).round() as u64;
    let mut history: Vec<(f64, f64)> = Vec::with_capacity(steps as usize);
    while lbm.steps() < steps {
        // the two-step mean, as the channel studies use (identical here to 1e-5: at tau = 0.54
        // there is no period-2 oscillation to remove)
        let block = 1000.min(steps - lbm.steps());
        for f in lbm.run_recording_forces(block)? {
            history.push(setup.coefficients(first(&f)));
        }
        if !lbm.is_finite()? {
            return Err(diverged(lbm.steps()));
        }
    }
    // upward zero crossings of c_L - mean, linearly interpolated (in steps)
    let tail = &history[history.len() / 2..];
    let mean = tail.iter().map(|h| h.1).sum::<f64>() / tail.len() as f64;
    let mut crossings = Vec::new();
    for (k, w) in history.windows(2).enumerate() {
        let (a, b) = (w[0].1 - mean, w[1].1 - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push(k as f64 + a / (a - b));
        }
    }
    if crossings.len() < periods + 2 {
        return Err(LbmError::InvalidParameter {
            name: "schafer-turek-2d-2 duration",
            value: duration_s,
            expected: "long enough for the vortex street to develop (no periodic lift found)",
        });
    }
    let last = &crossings[crossings.len() - 1 - periods..];
    let period_steps = (last[periods] - last[0]) / periods as f64;
    let from = last[0].floor() as usize;
    let window = &history[from..];
    let c_d_max = window.iter().map(|h| h.0).fold(f64::NEG_INFINITY, f64::max);
    let c_l_max = window.iter().map(|h| h.1).fold(f64::NEG_INFINITY, f64::max);
    let st = setup.diameter_lattice() / (period_steps * setup.mean_velocity_lattice());
    Ok(Periodic {
        c_d_max,
        c_l_max,
        st,
        steps: lbm.steps(),
        periods,
    })
}

/// Published intervals (Schäfer & Turek 1996, Table 3 and 4: the bounds that the best
/// solutions of the study fall in): `(quantity, lower, upper)`.
pub const BOUNDS_2D_1: [(&str, f64, f64); 3] = [
    ("c_d", 5.57, 5.59),
    ("c_l", 0.0104, 0.0110),
    ("delta_p", 0.1172, 0.1176),
];
/// 2D-2 intervals.
pub const BOUNDS_2D_2: [(&str, f64, f64); 3] = [
    ("c_d_max", 3.22, 3.24),
    ("c_l_max", 0.99, 1.01),
    ("st", 0.295, 0.305),
];

const SOURCE: &str = "Schäfer, Turek et al., Notes Numer. Fluid Mech. 52, 547-566 (1996): the \
     published interval of the benchmark (reference = its centre, tolerance = half its width)";

/// The set-ups of the suite, at 60 cells per diameter (dx = D/60; 1320 x 246 cells), Lambda =
/// 1/4 (docs/validation/schafer-turek.md §2).
///
/// 2D-1 at u_max = 0.1 with the pressure outlet: steady, so only the Mach number's O(Ma^2)
/// bias matters (§3).
///
/// 2D-2 at u_max = 1/30 with the convective outlet. The anti-bounce-back outlet reflects
/// sound (p fixed) and the velocity inlet reflects it back: the channel is a quarter-wave
/// resonator with modes at (2n + 1) c_s / 4L, and the drag's oscillation at twice the shedding
/// frequency sits at `2 f / (c_s / 4L) = 61 u_max` (St 0.3, L = 22 D) of the lowest mode in
/// lattice units, independent of the resolution; u_max = 1/30 puts it at 2, between modes,
/// and keeps the peak lift's O(Ma^2) error small (the figures in §5).
#[must_use]
pub fn setups() -> (Setup, Setup) {
    (
        Setup {
            cells_per_diameter: 60,
            max_velocity_lattice: 0.1,
            trt_magic: Some(0.25),
            reynolds: 20.0,
            outlet: Outlet::Pressure,
        },
        Setup {
            cells_per_diameter: 60,
            max_velocity_lattice: 1.0 / 30.0,
            trt_magic: Some(0.25),
            reynolds: 100.0,
            outlet: Outlet::Convective,
        },
    )
}

/// The Schäfer-Turek cases. The quick suite (CI) runs 2D-1 and checks `c_d`, `c_l` and
/// `delta_p`; the full suite adds 2D-2 (10 s of physical time: at 60 cells the peaks
/// settle only after about 6.5 s, docs/validation/schafer-turek.md §6). 2D-1's c_L converges
/// since the inlet takes the wall velocity where each diagonal link crosses it (with the cell
/// centre's velocity, a spurious cross-flow of O(dx), §4).
pub fn cases(options: crate::SuiteOptions) -> Vec<crate::Case> {
    use crate::{Case, CaseBuilder};
    let (s1, s2) = setups();
    let mut out = Vec::new();
    let backend = match super::Backend::for_cases(options, "lbm", &["schafer-turek-2d-1"]) {
        Ok(b) => b,
        Err(failed) => return failed,
    };
    // f32 on either backend (on the GPU the only storage with the accuracy)
    let placement = &backend.single;
    let interval = |b: &CaseBuilder<'_>, q: &str, lo: f64, hi: f64, v: f64, unit: &str| {
        b.absolute(q, 0.5 * (lo + hi), v, 0.5 * (hi - lo), unit)
    };
    let b1 = CaseBuilder {
        suite: "lbm",
        case: "schafer-turek-2d-1",
        source: SOURCE,
    };
    // f32 storage, twice as fast, within 5e-4 of f64 (docs/validation/schafer-turek.md §3)
    match run_steady(placement, &s1, 1e-6, 2_000_000) {
        Ok(r) => {
            let [(q0, a0, b0), (q1, a1, b1_), (q2, a2, b2)] = BOUNDS_2D_1;
            out.push(interval(&b1, q0, a0, b0, r.c_d, "1"));
            out.push(interval(&b1, q1, a1, b1_, r.c_l, "1"));
            out.push(interval(&b1, q2, a2, b2, r.delta_p_pa, "Pa"));
        }
        Err(e) => out.push(Case::failed(
            "lbm",
            "schafer-turek-2d-1",
            "c_d",
            5.58,
            "1",
            &e.to_string(),
        )),
    }
    if !options.quick {
        let b2c = CaseBuilder {
            suite: "lbm",
            case: "schafer-turek-2d-2",
            source: SOURCE,
        };
        match run_periodic(placement, &s2, 10.0, 3) {
            Ok(r) => {
                let [(q0, a0, b0), (q1, a1, b1_), (q2, a2, b2)] = BOUNDS_2D_2;
                out.push(interval(&b2c, q0, a0, b0, r.c_d_max, "1"));
                out.push(interval(&b2c, q1, a1, b1_, r.c_l_max, "1"));
                out.push(interval(&b2c, q2, a2, b2, r.st, "1"));
            }
            Err(e) => out.push(Case::failed(
                "lbm",
                "schafer-turek-2d-2",
                "c_d_max",
                3.23,
                "1",
                &e.to_string(),
            )),
        }
    }
    out
}
