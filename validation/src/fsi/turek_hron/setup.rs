//! A set-up of the coupled run: resolution, lattice operator, rod, markers and forcing, and
//! how it builds the lattice and the bar.

use super::benchmark::Benchmark;
use super::{FLUID_DENSITY_KG_M3, LENGTH_M, POINT_A_M, bar_length_m, root_x_m};
use crate::lbm::schafer_turek::{CylinderChannel, DIAMETER_M};
use flowtank_fsi::coupling::SchemeChoice;
use flowtank_fsi::coupling::rod::{ImmersedParams, Section};
use flowtank_fsi::lbm::{Operator, Outlet};
use flowtank_sim::rod::{Clamp, Rod, RodLayout, RodParams, RodSegment};

/// How the lattice and the bar meet in each rod step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coupling {
    /// Once: the lattice with the bar as it is at the step's start, then the rod with the
    /// lattice's force (explicit, staggered).
    Staggered,
    /// Repeated from the step's start until the bar's end-of-step nodes agree with those the
    /// lattice moved the markers to: a Dirichlet-Neumann fixed point with Aitken's dynamic
    /// relaxation (Küttler & Wall 2008, Comput. Mech. 43:61, eqs. 43-44), the implicit
    /// coupling that a bar as light as the fluid needs (docs/validation/turek-hron.md §17).
    SubIterated {
        /// Converged when the nodes' residual is at most this fraction of their step.
        tolerance: f64,
        /// At most this many lattice passes per rod step (the last iterate is kept).
        max_iterations: usize,
    },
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
    /// How the lattice and the bar meet in a rod step.
    pub coupling: Coupling,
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
    /// the markers' force includes its inertia, which [`simulate`](super::simulate) adds back
    /// (0 for the midline).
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
        let coupling = match self.coupling {
            Coupling::Staggered => "staggered coupling".to_owned(),
            Coupling::SubIterated {
                tolerance,
                max_iterations,
            } => format!(
                "sub-iterated coupling (Aitken, residual {tolerance} of the step, at most \
                 {max_iterations} passes)"
            ),
        };
        format!(
            "D = {} cells, u_mean = {} (lattice), {} rod elements (implicitness {}), {} \
             lattice steps per rod step, {coupling}, {section}, {scheme} forcing, m_a = {} \
             kg/m, bar held {} s, {} s simulated",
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
