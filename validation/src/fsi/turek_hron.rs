//! Turek & Hron's FSI2 and FSI3: an elastic bar clamped behind the Schäfer-Turek cylinder,
//! flapping in the cylinder's wake (S. Turek, J. Hron, "Proposal for numerical benchmarking
//! of fluid-structure interaction between an elastic object and laminar incompressible flow",
//! in Bungartz & Schäfer (eds.), Fluid-Structure Interaction, LNCSE 53, Springer 2006,
//! pp. 371-385; notes/fsi.md section 2).
//!
//! Geometry: the channel [0, 2.5] x [0, 0.41] m, the cylinder of radius 0.05 m at (0.2, 0.2),
//! the bar of thickness h = 0.02 m from the circle (x = 0.2 + sqrt(0.05^2 - 0.01^2) = 0.24899)
//! to x = 0.6 (free length 0.35101 m), point A = (0.6, 0.2) its tip's centre. Parabolic inflow
//! of mean speed U_bar, rho_f = 1000, nu_f = 1e-3. FSI2: rho_s = 1e4, mu_s = 0.5e6, U_bar = 1
//! (Re 100); FSI3: rho_s = 1e3, mu_s = 2e6, U_bar = 2 (Re 200); nu_s = 0.4. Reported as T&H
//! do: mean = (max + min) / 2 and amplitude = (max - min) / 2 over the last periods of
//! u_y(A), the frequency from the upward crossings of u_y(A) through its mean.
//!
//! **Model** (docs/validation/turek-hron.md §2). The lattice of the Schäfer-Turek cases
//! ([`CylinderChannel`]: D2Q9 incompressible TRT, the parabolic velocity inlet, the convective
//! outlet, Bouzidi bounce-back on the cylinder). The bar is a Cosserat rod per unit depth
//! (plane strain, `E' = E / (1 - nu^2)`, `EI = E' h^3 / 12`, shear `5/6 mu h`, clamped at its
//! root along +x), kept in the x-y plane ([`planar`]), immersed through its contour (markers on
//! both faces, retracted 0.3 cells into the bar as Breugem 2012 does, and on the tip;
//! multi-direct forcing, Peskin's 4-point kernel), closed up to the cylinder. Each rod step
//! runs 2 lattice steps with the markers carried along the nodes' velocities and gives the rod
//! their mean force and couple (explicit, staggered coupling). The fluid inside the contour
//! moves with the bar, so the markers' force includes its inertia: the bar's hydrodynamic
//! force is `F_IB + rho_f h a` per length (Uhlmann 2005; h the bar's thickness), `a` over the
//! last rod step, and the rod receives that. Drag and lift are the cylinder's momentum-exchange
//! force plus the bar's (plus what the bar's kernels put into the cylinder), in N per metre of
//! depth.
//!
//! **Why so** (each choice measured on these cases; the figures, the attempts and what they
//! gave are in docs/validation/turek-hron.md):
//! - the markers reach the cylinder, the part of a kernel inside it putting its force into the
//!   cylinder: dropping them leaves a slot through the root that stops the shedding (§4);
//! - the contour is retracted 0.3 cells: the diffuse interface's surface lies 0.3-0.4 cells
//!   outside the markers, and an unretracted bar is hydrodynamically a cell thicker and
//!   hardly sheds (§5, §7);
//! - the bar receives the markers' couples, their forces sitting on the faces (§6);
//! - the inflow starts at full speed, and FSI3's light bar is held straight for 0.3 s (§9);
//! - the incompressible TRT: the compressible one's rigid-bar drag is +16 % (§10);
//! - the rod is projected on the plane every step: a 0.2 Hz twist mode grows from round-off
//!   (§11);
//! - contour, not midline, markers: a plate of ~2 cells is too thin a bar (§12);
//! - multi-direct forcing and no added-mass correction: conjugate residuals make FSI3 diverge
//!   at release (§13);
//! - rod implicitness 0.7 damps the stiff axial modes that the lagged forcing grows (§14);
//! - FSI3 only at 30 cells per diameter, the one resolution found stable (§15, §16).
//!
//! Measured: quick and full suites, FSI2 and FSI3, all five quantities within the benchmark's
//! 10 % (docs/validation/turek-hron.md §3).

use super::SUITE;
use crate::lbm::Backend;
use crate::lbm::schafer_turek::{CENTER_M, CylinderChannel, DIAMETER_M};
use crate::{Case, CaseBuilder, SuiteOptions};
use flowtank_fsi::BodyView;
use flowtank_fsi::coupling::SchemeChoice;
use flowtank_fsi::coupling::rod::{
    AddedMassCorrection, ImmersedParams, ImmersedRod, LatticeFrame, Section,
};
use flowtank_fsi::lbm::{Operator, Outlet, Placement};
use flowtank_sim::rod::{
    Clamp, Quat, Rod, RodLayout, RodParams, RodSegment, RodState, SectionProperties,
};
use std::time::Instant;

/// Channel length [m].
pub const LENGTH_M: f64 = 2.5;
/// Fluid density [kg/m^3].
pub const FLUID_DENSITY_KG_M3: f64 = 1000.0;
/// Kinematic viscosity [m^2/s].
pub const VISCOSITY_M2_S: f64 = 1e-3;
/// The bar's thickness [m].
pub const THICKNESS_M: f64 = 0.02;
/// Point A at rest: the tip's centre [m].
pub const POINT_A_M: [f64; 2] = [0.6, 0.2];
/// The solid's Poisson ratio.
pub const POISSON: f64 = 0.4;
/// T&H's inflow ramp `(1 - cos(pi t / 2)) / 2` [s] ([`Setup::ramp_s`]; the cases start at
/// full speed instead, docs/validation/turek-hron.md §9).
pub const RAMP_S: f64 = 2.0;

/// Where the bar leaves the cylinder, `0.2 + sqrt(0.05^2 - 0.01^2)` [m].
#[must_use]
pub fn root_x_m() -> f64 {
    let r = 0.5 * DIAMETER_M;
    let half = 0.5 * THICKNESS_M;
    CENTER_M[0] + (r * r - half * half).sqrt()
}

/// The bar's free length [m].
#[must_use]
pub fn bar_length_m() -> f64 {
    POINT_A_M[0] - root_x_m()
}

/// Which benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Benchmark {
    /// beta = 10, Re = 100.
    Fsi2,
    /// beta = 1, Re = 200.
    Fsi3,
}

/// The published values (notes/fsi.md 2.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Mean of u_x(A) [m].
    pub ux_mean_m: f64,
    /// Amplitude of u_y(A) [m].
    pub uy_amplitude_m: f64,
    /// Frequency of u_y(A) [Hz].
    pub uy_frequency_hz: f64,
    /// Mean drag [N/m].
    pub drag_mean_n: f64,
    /// Amplitude of the lift [N/m].
    pub lift_amplitude_n: f64,
}

impl Benchmark {
    /// Solid density [kg/m^3].
    #[must_use]
    pub const fn solid_density_kg_m3(self) -> f64 {
        match self {
            Self::Fsi2 => 1e4,
            Self::Fsi3 => 1e3,
        }
    }

    /// Shear modulus [Pa].
    #[must_use]
    pub const fn shear_modulus_pa(self) -> f64 {
        match self {
            Self::Fsi2 => 0.5e6,
            Self::Fsi3 => 2.0e6,
        }
    }

    /// Mean inflow speed U_bar [m/s].
    #[must_use]
    pub const fn mean_velocity_m_s(self) -> f64 {
        match self {
            Self::Fsi2 => 1.0,
            Self::Fsi3 => 2.0,
        }
    }

    /// Reynolds number `U_bar D / nu_f`.
    #[must_use]
    pub fn reynolds(self) -> f64 {
        self.mean_velocity_m_s() * DIAMETER_M / VISCOSITY_M2_S
    }

    /// Where the reference values come from.
    #[must_use]
    pub const fn source(self) -> &'static str {
        match self {
            Self::Fsi2 => {
                "Turek & Hron 2006 (LNCSE 53, 371-385) FSI2: -14.58e-3 +- 12.44e-3 [3.8], \
                 1.23e-3 +- 80.6e-3 [2.0], drag 208.83 +- 73.75, lift 0.88 +- 234.2, as quoted \
                 by pyfsi/CoCoNuT evaluate_benchmark.py and the NREL PVade docs (notes/fsi.md 2.3)"
            }
            Self::Fsi3 => {
                "Turek & Hron 2006 (LNCSE 53, 371-385) FSI3: -2.69e-3 +- 2.53e-3 [10.9], \
                 1.48e-3 +- 34.38e-3 [5.3], drag 457.3 +- 22.66, lift 2.22 +- 149.78, as quoted \
                 by the solids4foam HronTurekFsi3 tutorial (notes/fsi.md 2.3)"
            }
        }
    }

    /// The reference values.
    #[must_use]
    pub const fn reference(self) -> Reference {
        match self {
            Self::Fsi2 => Reference {
                ux_mean_m: -14.58e-3,
                uy_amplitude_m: 80.6e-3,
                uy_frequency_hz: 2.0,
                drag_mean_n: 208.83,
                lift_amplitude_n: 234.2,
            },
            Self::Fsi3 => Reference {
                ux_mean_m: -2.69e-3,
                uy_amplitude_m: 34.38e-3,
                uy_frequency_hz: 5.3,
                drag_mean_n: 457.3,
                lift_amplitude_n: 149.78,
            },
        }
    }

    /// The bar's section per unit depth (plane strain, as `body::rod`'s CSM cases), with
    /// `added_mass_kg_m` per length added to its translational inertia.
    #[must_use]
    pub fn section(self, added_mass_kg_m: f64) -> SectionProperties {
        let (h, rho, nu) = (THICKNESS_M, self.solid_density_kg_m3(), POISSON);
        let mu = self.shear_modulus_pa();
        let e = 2.0 * mu * (1.0 + nu);
        let e_ps = e / (1.0 - nu * nu);
        let i = h.powi(3) / 12.0;
        let k = 5.0 / 6.0;
        SectionProperties {
            mass_per_length_kg_m: rho * h + added_mass_kg_m,
            displaced_area_m2: h,
            mass_moment_per_length_kg_m: [rho * h / 12.0, rho * i, rho * (i + h / 12.0)],
            bending_stiffness_n_m2: [e_ps * h / 12.0, e_ps * i, mu * h.powi(3) / 3.0],
            shear_stiffness_n: [k * mu * h, k * mu * h, e_ps * h],
        }
    }
}

/// A set-up of the coupled run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// FSI2 or FSI3.
    pub benchmark: Benchmark,
    /// Cells across the cylinder's diameter.
    pub cells_per_diameter: usize,
    /// Mean inflow speed in lattice units (sets the time step and the Mach number).
    pub mean_velocity_lattice: f64,
    /// Magic parameter of the incompressible TRT operator.
    pub trt_magic: f64,
    /// Rod elements.
    pub elements: usize,
    /// Lattice steps per rod step (at least 2).
    pub lattice_steps_per_rod_step: u64,
    /// Modelled added mass per length of bar (per metre of depth) [kg/m]; 0: none.
    pub added_mass_kg_m: f64,
    /// Marker section.
    pub section: Section,
    /// Physical time simulated [s].
    pub duration_s: f64,
    /// Rod implicitness (0.5: implicit midpoint).
    pub implicitness: f64,
    /// The inflow's ramp [s] (0: the developed parabola from the start).
    pub ramp_s: f64,
    /// The outflow condition.
    pub outlet: Outlet,
    /// The bar is held straight (not stepped) for this long [s] while the flow starts.
    pub hold_s: f64,
    /// Whether the force gets `m_a (a . n) n` (false: `m_a` is extra inertia only).
    pub correct_added_mass: bool,
    /// How the markers are forced.
    pub forcing: ImmersedParams,
}

impl Setup {
    /// Lattice spacing [m].
    #[must_use]
    pub fn dx_m(&self) -> f64 {
        DIAMETER_M / self.cells_per_diameter as f64
    }

    /// Lattice time step [s].
    #[must_use]
    pub fn dt_s(&self) -> f64 {
        self.dx_m() * self.mean_velocity_lattice / self.benchmark.mean_velocity_m_s()
    }

    /// The collision operator (`tau = 1/2 + 3 u D / Re`).
    #[must_use]
    pub fn operator(&self) -> Operator {
        let nu =
            self.mean_velocity_lattice * self.cells_per_diameter as f64 / self.benchmark.reynolds();
        Operator::IncompressibleTrt {
            tau: 0.5 + 3.0 * nu,
            magic: self.trt_magic,
        }
    }

    /// The fluid a contour section encloses, per length [kg/m]: it moves with the bar, so
    /// the markers' force includes its inertia, which [`simulate`] adds back (0 for the
    /// midline).
    #[must_use]
    pub fn enclosed_fluid_kg_m(&self) -> f64 {
        match self.section {
            Section::Midline => 0.0,
            // the physical section: the retracted markers' diffuse surface lies about on it
            // (docs/validation/turek-hron.md §5)
            Section::Contour { thickness_m, .. } => FLUID_DENSITY_KG_M3 * thickness_m,
        }
    }

    /// The lattice set-up.
    #[must_use]
    pub fn channel(&self) -> CylinderChannel {
        CylinderChannel {
            length_m: LENGTH_M,
            dx_m: self.dx_m(),
            max_velocity_lattice: 1.5 * self.mean_velocity_lattice,
            ramp_steps: (self.ramp_s / self.dt_s()).round() as u64,
            operator: self.operator(),
            outlet: self.outlet,
        }
    }

    /// The bar, straight and at rest.
    ///
    /// # Errors
    /// The rod's set-up checks.
    pub fn rod(&self) -> Result<Rod, String> {
        let layout = RodLayout {
            segments: vec![RodSegment {
                name: "bar".into(),
                length_m: bar_length_m(),
                section: self.benchmark.section(self.added_mass_kg_m),
            }],
            elements: self.elements,
            clamp: Clamp {
                position_m: [root_x_m(), POINT_A_M[1], 0.0],
                ..Clamp::default()
            },
        };
        let params = RodParams {
            gravity_m_s2: [0.0; 3],
            fluid_density_kg_m3: 0.0,
            time_step_s: self.dt_s() * self.lattice_steps_per_rod_step as f64,
            implicitness: self.implicitness,
            ..RodParams::default()
        };
        Rod::new(layout, params).map_err(|e| format!("rod: {e}"))
    }
}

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

impl Setup {
    /// A one-line summary for case sources.
    #[must_use]
    pub fn describe(&self) -> String {
        let section = match self.section {
            Section::Midline => "midline markers".to_owned(),
            Section::Contour {
                thickness_m,
                retraction_cells,
            } => format!(
                "contour markers (h = {thickness_m} m, retracted by {retraction_cells} cells)"
            ),
        };
        let scheme = match self.forcing.scheme {
            SchemeChoice::MultiDirect => "multi-direct",
            SchemeChoice::ConjugateResidual => "conjugate-residual",
        };
        format!(
            "D = {} cells, u_mean = {} (lattice), {} rod elements (implicitness {}), {} \
             lattice steps per rod step, {section}, {scheme} forcing, m_a = {} kg/m, bar held \
             {} s, {} s simulated",
            self.cells_per_diameter,
            self.mean_velocity_lattice,
            self.elements,
            self.implicitness,
            self.lattice_steps_per_rod_step,
            self.added_mass_kg_m,
            self.hold_s,
            self.duration_s
        )
    }
}

/// One rod step's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub time_s: f64,
    /// Displacement of point A [m].
    pub displacement_m: [f64; 2],
    /// Drag and lift (cylinder plus bar) [N/m].
    pub force_n: [f64; 2],
    /// The bar's part of them [N/m].
    pub bar_n: [f64; 2],
}

/// A coupled run's history.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// One sample per rod step.
    pub samples: Vec<Sample>,
    /// Lattice steps taken.
    pub lattice_steps: u64,
    /// Largest no-slip error of the bar's markers (relative to the bar's fastest point).
    pub worst_no_slip: f64,
    /// Largest momentum-balance error between the markers and the lattice.
    pub worst_balance: f64,
    /// Markers forced (the last interval).
    pub markers: usize,
    /// Wall-clock time of the run [s].
    pub wall_s: f64,
}

/// The benchmark's quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Mean and amplitude of u_x(A) [m].
    pub ux_m: [f64; 2],
    /// Mean and amplitude of u_y(A) [m].
    pub uy_m: [f64; 2],
    /// Frequency of u_y(A) [Hz].
    pub uy_frequency_hz: f64,
    /// Mean and amplitude of the drag [N/m].
    pub drag_n: [f64; 2],
    /// Mean and amplitude of the lift [N/m].
    pub lift_n: [f64; 2],
    /// Periods measured.
    pub periods: usize,
}

impl History {
    /// Mean and amplitude over the last `periods` periods of u_y(A) (whole periods between its
    /// upward crossings through the mean of the run's second half).
    ///
    /// # Errors
    /// Fewer than `periods + 1` crossings (no periodic flapping).
    pub fn measure(&self, periods: usize) -> Result<Measured, String> {
        let s = &self.samples;
        let tail = &s[s.len() / 2..];
        let mean = tail.iter().map(|p| p.displacement_m[1]).sum::<f64>() / tail.len().max(1) as f64;
        let mut crossings = Vec::new();
        for (k, w) in s.windows(2).enumerate() {
            let (a, b) = (w[0].displacement_m[1] - mean, w[1].displacement_m[1] - mean);
            if a < 0.0 && b >= 0.0 {
                let f = a / (a - b);
                crossings.push((k, w[0].time_s + f * (w[1].time_s - w[0].time_s)));
            }
        }
        if periods == 0 || crossings.len() < periods + 1 {
            return Err(format!(
                "no periodic flapping: {} upward crossings of u_y(A) in {:.2} s (need {})",
                crossings.len(),
                s.last().map_or(0.0, |p| p.time_s),
                periods + 1
            ));
        }
        let last = &crossings[crossings.len() - 1 - periods..];
        let frequency = periods as f64 / (last[periods].1 - last[0].1);
        let window = &s[last[0].0..=last[periods].0];
        let stats = |f: &dyn Fn(&Sample) -> f64| {
            let (lo, hi) = window
                .iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            [0.5 * (hi + lo), 0.5 * (hi - lo)]
        };
        Ok(Measured {
            ux_m: stats(&|p| p.displacement_m[0]),
            uy_m: stats(&|p| p.displacement_m[1]),
            uy_frequency_hz: frequency,
            drag_n: stats(&|p| p.force_n[0]),
            lift_n: stats(&|p| p.force_n[1]),
            periods,
        })
    }
}

/// Runs the coupled bar for `setup.duration_s`.
///
/// # Errors
/// The lattice's or the rod's set-up checks, a marker outside the lattice, a diverged lattice
/// or rod (the message names the time).
pub fn simulate(placement: &Placement, setup: &Setup) -> Result<History, String> {
    let started = Instant::now();
    let n = setup.lattice_steps_per_rod_step;
    if n < 2 {
        return Err(format!(
            "lattice steps per rod step = {n}: at least 2 (direct forcing's period-2 oscillation)"
        ));
    }
    let mut lattice = setup
        .channel()
        .build(placement)
        .map_err(|e| format!("lattice: {e}"))?;
    let mut rod = setup.rod()?;
    let nodes = rod.element_count() + 1;
    let (dx, dt) = (setup.dx_m(), setup.dt_s());
    let frame = LatticeFrame {
        origin_m: [0.0, 0.0],
        dx_m: dx,
        dt_s: dt,
        density_kg_m3: FLUID_DENSITY_KG_M3,
    };
    let mut immersed = ImmersedRod::new(nodes, setup.section, setup.forcing, frame)
        .map_err(|e| format!("immersed bar: {e}"))?;
    let mut correction = AddedMassCorrection::default();
    let heights = vec![1.0; nodes];
    let scale = FLUID_DENSITY_KG_M3 * dx * dx * dx / (dt * dt);
    let dt_b = dt * n as f64;
    let rod_steps = (setup.duration_s / dt_b).round() as usize;
    let check_every = (2000 / n).max(1) as usize;
    let mut history = History {
        samples: Vec::with_capacity(rod_steps),
        lattice_steps: 0,
        worst_no_slip: 0.0,
        worst_balance: 0.0,
        markers: 0,
        wall_s: 0.0,
    };
    let m_a = setup.added_mass_kg_m;
    let m_enc = setup.enclosed_fluid_kg_m();
    let element = rod.element_length_m();
    let share = |i: usize| {
        if i == 0 || i + 1 == nodes {
            0.5 * element
        } else {
            element
        }
    };
    let mut previous: Option<Vec<[f64; 3]>> = None;
    let mut forces = vec![[0.0; 3]; nodes];
    for step in 0..rod_steps {
        let t = rod.time_s();
        let state = rod.state();
        let view = BodyView {
            time_s: t,
            positions_m: &state.positions_m,
            velocities_m_s: &state.velocities_m_s,
            heights_m: &heights,
        };
        let report = immersed
            .advance(lattice.as_mut(), &view, n)
            .map_err(|e| format!("coupling at t = {t:.4} s: {e}"))?;
        forces.copy_from_slice(&immersed.loads().force_n);
        if m_a > 0.0 && setup.correct_added_mass {
            correction.apply(&view, &|_| m_a, &mut forces);
        }
        // the enclosed fluid's inertia, which the markers' force includes (they brought it
        // from the last interval's velocity to this one's): F_hydro = F_IB + m_enc a, Uhlmann
        // 2005 eq. 32, with `a` over the last rod step (the same lag as the markers' force)
        let mut enclosed = [0.0; 2];
        if let Some(v0) = &previous
            && m_enc > 0.0
        {
            for (i, (v, v0)) in state.velocities_m_s.iter().zip(v0).enumerate() {
                let m = m_enc * share(i);
                for c in 0..2 {
                    let df = m * (v[c] - v0[c]) / dt_b;
                    enclosed[c] += df;
                    forces[i][c] += df;
                }
            }
        }
        previous = Some(state.velocities_m_s.clone());
        if t + 0.5 * dt_b < setup.hold_s {
            // held straight while the flow starts: unloaded, it stays at rest
            rod.loads_mut().clear();
        } else {
            // the markers' whole wrench: their forces sit on the faces, so their tangential
            // parts also turn the sections (the enclosed fluid's rotary inertia, as small as
            // the bar's own, is left in it)
            let loads = rod.loads_mut();
            loads.force_n.copy_from_slice(&forces);
            loads
                .couple_n_m
                .copy_from_slice(&immersed.loads().couple_n_m);
        }
        rod.step()
            .map_err(|e| format!("rod at t = {t:.4} s: {e}"))?;
        if let Some(flat) = planar(rod.state()) {
            rod.set_state(flat)
                .map_err(|e| format!("rod at t = {t:.4} s: {e}"))?;
        }
        history.worst_no_slip = history.worst_no_slip.max(report.no_slip_error);
        history.worst_balance = history.worst_balance.max(report.momentum_balance_error);
        history.markers = report.markers;
        let cylinder = lattice
            .mean_obstacle_forces()
            .map_err(|e| format!("lattice at t = {t:.4} s: {e}"))?
            .first()
            .copied()
            .unwrap_or([0.0; 2]);
        // what the bar's markers put into the cylinder is internal to the benchmark's body
        // (cylinder and bar): the force on it is the cylinder's exchange, the bar's and that
        let bar = [
            report.force_per_depth_n_m[0] + enclosed[0] + report.absorbed_per_depth_n_m[0],
            report.force_per_depth_n_m[1] + enclosed[1] + report.absorbed_per_depth_n_m[1],
        ];
        let tip = rod.tip_position_m();
        let sample = Sample {
            time_s: rod.time_s(),
            displacement_m: [tip[0] - POINT_A_M[0], tip[1] - POINT_A_M[1]],
            force_n: [cylinder[0] * scale + bar[0], cylinder[1] * scale + bar[1]],
            bar_n: bar,
        };
        let sane = sample
            .displacement_m
            .iter()
            .all(|u| u.is_finite() && u.abs() < 0.5)
            && sample.force_n.iter().all(|f| f.is_finite());
        if !sane {
            return Err(format!(
                "diverged at t = {:.4} s (tip displacement {:?} m, force {:?} N/m)",
                sample.time_s, sample.displacement_m, sample.force_n
            ));
        }
        history.samples.push(sample);
        if (step + 1) % check_every == 0
            && !lattice
                .is_finite()
                .map_err(|e| format!("lattice at t = {t:.4} s: {e}"))?
        {
            return Err(format!("the lattice diverged by t = {:.4} s", rod.time_s()));
        }
    }
    history.lattice_steps = lattice.steps();
    history.wall_s = started.elapsed().as_secs_f64();
    Ok(history)
}

/// One case of the suite: a name, its set-up and how many flapping periods it measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// Case name.
    pub name: &'static str,
    /// The coupled run.
    pub setup: Setup,
    /// Periods of u_y(A) measured at the end.
    pub periods: usize,
}

/// The quantities and their units, in the order of [`quantities`].
pub const QUANTITIES: [(&str, &str); 5] = [
    ("uy_amplitude_m", "m"),
    ("uy_frequency_hz", "Hz"),
    ("ux_mean_m", "m"),
    ("drag_mean_n", "N/m"),
    ("lift_amplitude_n", "N/m"),
];

/// `(reference, measured)` of each of [`QUANTITIES`].
#[must_use]
pub fn quantities(reference: &Reference, m: &Measured) -> [(f64, f64); 5] {
    [
        (reference.uy_amplitude_m, m.uy_m[1]),
        (reference.uy_frequency_hz, m.uy_frequency_hz),
        (reference.ux_mean_m, m.ux_m[0]),
        (reference.drag_mean_n, m.drag_n[0]),
        (reference.lift_amplitude_n, m.lift_n[1]),
    ]
}

/// Relative tolerance of every quantity (notes/fsi.md 2.4: Cosserat rod + IB-LBM, 10 %).
pub const TOLERANCE: f64 = 0.10;

/// FSI2 at `cells` per diameter for `duration_s`: the contour section, multi-direct
/// forcing, no added mass (rho_s h = 200 kg/m per metre of depth).
#[must_use]
pub fn fsi2(cells: usize, elements: usize, duration_s: f64) -> Setup {
    Setup {
        benchmark: Benchmark::Fsi2,
        cells_per_diameter: cells,
        mean_velocity_lattice: 0.04,
        trt_magic: 0.25,
        elements,
        lattice_steps_per_rod_step: 2,
        added_mass_kg_m: 0.0,
        section: Section::contour(THICKNESS_M),
        duration_s,
        implicitness: 0.7,
        ramp_s: 0.0,
        outlet: Outlet::Convective,
        hold_s: 0.0,
        correct_added_mass: true,
        forcing: ImmersedParams {
            scheme: SchemeChoice::MultiDirect,
            ..ImmersedParams::default()
        },
    }
}

/// FSI3 at 30 cells per diameter (the only resolution found stable,
/// docs/validation/turek-hron.md §15) for `duration_s`, the bar held for the first 0.3 s
/// (released into the impulsive start it diverges, §9).
#[must_use]
pub fn fsi3(duration_s: f64) -> Setup {
    Setup {
        benchmark: Benchmark::Fsi3,
        hold_s: 0.3,
        ..fsi2(30, 30, duration_s)
    }
}

/// The cases of the full or the quick suite (the quick one: FSI2 at 20 cells per diameter,
/// FSI3 over a shorter run; both against the benchmark's 10 %).
#[must_use]
pub fn variants(quick: bool) -> Vec<Variant> {
    let (fsi2_setup, fsi3_duration_s) = if quick {
        (fsi2(20, 24, 8.0), 4.5)
    } else {
        (fsi2(30, 30, 12.0), 6.0)
    };
    vec![
        Variant {
            name: "turek-hron-fsi2",
            setup: fsi2_setup,
            periods: 2,
        },
        Variant {
            name: "turek-hron-fsi3",
            setup: fsi3(fsi3_duration_s),
            periods: 3,
        },
    ]
}

/// The Turek-Hron FSI cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let variants = variants(options.quick);
    let names: Vec<&str> = variants.iter().map(|v| v.name).collect();
    let backend = match Backend::for_cases(options, SUITE, &names) {
        Ok(b) => b,
        Err(failed) => return failed,
    };
    let mut out = Vec::new();
    for v in &variants {
        let reference = v.setup.benchmark.reference();
        let result =
            simulate(&backend.single, &v.setup).and_then(|h| h.measure(v.periods).map(|m| (h, m)));
        match result {
            Ok((h, m)) => {
                let source = format!(
                    "{}; model: {} ({} backend, {:.0} s wall, {} lattice steps)",
                    v.setup.benchmark.source(),
                    v.setup.describe(),
                    backend.name(),
                    h.wall_s,
                    h.lattice_steps
                );
                let b = CaseBuilder {
                    suite: SUITE,
                    case: v.name,
                    source: &source,
                };
                for ((q, unit), (r, x)) in QUANTITIES.iter().zip(quantities(&reference, &m)) {
                    out.push(b.relative(q, r, x, TOLERANCE, unit));
                }
            }
            Err(e) => {
                for ((q, unit), (r, _)) in QUANTITIES.iter().zip(quantities(
                    &reference,
                    &Measured {
                        ux_m: [f64::NAN; 2],
                        uy_m: [f64::NAN; 2],
                        uy_frequency_hz: f64::NAN,
                        drag_n: [f64::NAN; 2],
                        lift_n: [f64::NAN; 2],
                        periods: 0,
                    },
                )) {
                    out.push(Case::failed(SUITE, v.name, q, r, unit, &e));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bar_spans_the_benchmark_geometry() {
        assert!((root_x_m() - 0.248_989_8).abs() < 1e-7);
        assert!((bar_length_m() - 0.351_010_2).abs() < 1e-7);
    }

    #[test]
    fn measure_reads_mean_amplitude_and_frequency_over_whole_periods() {
        let (f, dt) = (2.0, 1e-3);
        let samples = (0..5000)
            .map(|k| {
                let t = k as f64 * dt;
                let w = 2.0 * std::f64::consts::PI * f * t;
                Sample {
                    time_s: t,
                    displacement_m: [-0.01 + 0.005 * (2.0 * w).cos(), 0.001 + 0.08 * w.sin()],
                    force_n: [200.0 + 70.0 * (2.0 * w).sin(), 230.0 * w.cos()],
                    bar_n: [0.0; 2],
                }
            })
            .collect();
        let h = History {
            samples,
            lattice_steps: 0,
            worst_no_slip: 0.0,
            worst_balance: 0.0,
            markers: 0,
            wall_s: 0.0,
        };
        let m = h.measure(3).unwrap();
        assert!(
            (m.uy_frequency_hz - f).abs() < 1e-6,
            "{}",
            m.uy_frequency_hz
        );
        assert!((m.uy_m[0] - 0.001).abs() < 1e-5 && (m.uy_m[1] - 0.08).abs() < 1e-5);
        assert!((m.ux_m[0] + 0.01).abs() < 1e-6 && (m.ux_m[1] - 0.005).abs() < 1e-6);
        assert!((m.drag_n[0] - 200.0).abs() < 0.01 && (m.lift_n[1] - 230.0).abs() < 0.01);
        assert!(h.measure(20).is_err());
    }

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
