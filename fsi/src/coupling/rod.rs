//! A rod (the fish's body, a Turek–Hron beam) as an immersed body in the lattice plane.
//!
//! **Markers.** The rod's nodes, projected on the lattice plane (x-y), define a polyline: the
//! midline for a thin body, or the section's contour (lower face, tip, upper face) for a thick
//! one. Markers are resampled along it about one cell apart, their count fixed when the
//! coupling is built (the rod is nearly inextensible), and each marker is anchored between two
//! polyline points with weights `(1 - t, t)`. Its velocity is the same interpolation of the
//! points' velocities; its force goes back to the two points with the same weights (the adjoint
//! map), so the total force the nodes receive is exactly the markers' total.
//!
//! **Strip assumption (quasi-3D mid-plane model).** The lattice resolves the flow in the tank's
//! horizontal mid-plane, as if the body were infinitely tall. The hydrodynamic force per unit
//! length the rod receives is the lattice's force per unit length and unit depth times the local
//! body height `h(s)` (foil height, fin height): each horizontal slice of the body is taken to
//! see the mid-plane's flow. That ignores the flow around the body's top and bottom edges
//! (tip vortices, the vertical pressure relief), which lowers the real loads relative to the
//! 2D ones: the lateral force of a flapping plate of aspect ratio h/L ~ 0.6 (the fin) is a
//! fraction of the 2D strip value, and the 2D wake's vortices do not break down as a 3D wake's
//! do. The strip model is exact for a body much taller than its length (h/L >> 1); for the
//! fish it is a mid-plane reference, not a prediction of the 3D loads.
//!
//! **Thick sections.** A contour's point lies at `x_i + d n_i` (offset `d` along the node
//! normal `n_i`); its velocity is `v_i + d dn_i/dt`. A force there gives the node the force and
//! the couple `d n_i x F` (split between the node's elements), so angular momentum goes back
//! too.

use serde::{Deserialize, Serialize};

use super::immersed::{CouplingError, ImmersedBody, ImmersedScratch, step_with_body_in};
use crate::flow::{BodyView, Loads, Vec3};
use crate::ibm::{DeltaKernel, ForcingScheme, IbmError, Markers};
use crate::lbm::LatticeSolver;
use crate::profile::{self, Part};

/// How the body's cross-section appears in the lattice plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Section {
    /// Markers on the midline (a thin foil or plate: thickness below about two cells).
    Midline,
    /// Markers on the contour of a section of uniform `thickness_m` (lower face, tip, upper
    /// face; the root is attached to a clamp or obstacle and left open), each face retracted
    /// into the section by `retraction_cells` cells.
    ///
    /// The retraction (Breugem, J. Comput. Phys. 231, 2012, 4469-4498: 0.3 cells) offsets the
    /// diffuse interface, whose effective surface lies about 0.3-0.4 cells outside the markers
    /// (this project's oscillating cylinder: added mass +11.9 % at 30 cells per diameter without
    /// it). On the Turek-Hron bar at 30 cells it decides whether the wake sheds: a rigid bar
    /// in the CFD3 flow gives a lift amplitude of 341 N/m over 4-8 s retracted by 0.3 cells and
    /// 33 unretracted, and FSI3's u_y amplitude is 33.8e-3 against 32.2e-3 (reference 34.38e-3;
    /// docs/validation/turek-hron.md §5). The tip face is not retracted.
    Contour {
        /// Thickness across the midline [m].
        thickness_m: f64,
        /// How far each face's markers sit inside the section [cells].
        #[serde(default = "default_retraction_cells")]
        retraction_cells: f64,
    },
}

/// Breugem's (2012) retraction of surface markers into the body [cells].
pub const DEFAULT_RETRACTION_CELLS: f64 = 0.3;

fn default_retraction_cells() -> f64 {
    DEFAULT_RETRACTION_CELLS
}

impl Section {
    /// A contour of `thickness_m` with the default retraction.
    #[must_use]
    pub const fn contour(thickness_m: f64) -> Self {
        Self::Contour {
            thickness_m,
            retraction_cells: DEFAULT_RETRACTION_CELLS,
        }
    }
}

/// The delta function, as a scenario names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelChoice {
    /// Roma, Peskin & Berger's 3-point kernel.
    Peskin3,
    /// Peskin's 4-point kernel.
    #[default]
    Peskin4,
}

impl From<KernelChoice> for DeltaKernel {
    fn from(k: KernelChoice) -> Self {
        match k {
            KernelChoice::Peskin3 => Self::ThreePoint,
            KernelChoice::Peskin4 => Self::FourPoint,
        }
    }
}

/// The forcing iteration, as a scenario names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SchemeChoice {
    /// Conjugate residuals on the forcing system: the no-slip error falls fastest (1e-3 of
    /// the body speed in 3 iterations on a cylinder, `fsi/tests/coupling.rs`).
    #[default]
    ConjugateResidual,
    /// Wang, Fan & Luo's multi-direct forcing (relaxation 1): about 5/8 of the error left per
    /// iteration with the 4-point kernel. More forgiving for a body as light as the fluid:
    /// Turek–Hron FSI3 diverged within 20 ms of release with conjugate residuals and runs with
    /// this (docs/validation/turek-hron.md §13); the fish needs the added-mass stabilisation
    /// with either.
    MultiDirect,
}

impl From<SchemeChoice> for ForcingScheme {
    fn from(s: SchemeChoice) -> Self {
        match s {
            SchemeChoice::ConjugateResidual => Self::ConjugateResidual,
            SchemeChoice::MultiDirect => Self::MultiDirect { relaxation: 1.0 },
        }
    }
}

/// `[flow.immersed]`: how the body is forced.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImmersedParams {
    /// Delta function.
    pub kernel: KernelChoice,
    /// Forcing iterations per lattice step.
    pub iterations: usize,
    /// Forcing iteration.
    pub scheme: SchemeChoice,
    /// Marker spacing in cells (about 1: closer makes the forcing ill-conditioned, wider lets
    /// fluid through).
    pub marker_spacing_cells: f64,
}

impl Default for ImmersedParams {
    fn default() -> Self {
        Self {
            kernel: KernelChoice::Peskin4,
            iterations: 3,
            scheme: SchemeChoice::ConjugateResidual,
            marker_spacing_cells: 1.0,
        }
    }
}

impl ImmersedParams {
    /// Checks the ranges, naming the key.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`].
    pub fn validate(&self) -> Result<(), IbmError> {
        if !(1..=crate::ibm::MAX_ITERATIONS).contains(&self.iterations) {
            return Err(IbmError::InvalidParameter {
                name: "flow.immersed.forcing.iterations",
                value: self.iterations as f64,
                expected: "between 1 and 10000 (3 is usual)",
            });
        }
        let s = self.marker_spacing_cells;
        if !(s.is_finite() && (0.3..=3.0).contains(&s)) {
            return Err(IbmError::InvalidParameter {
                name: "flow.immersed.forcing.marker_spacing_cells",
                value: s,
                expected: "between 0.3 and 3 cells (about 1)",
            });
        }
        Ok(())
    }
}

/// Where the lattice lies in the body's frame, and its units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeFrame {
    /// Position of the lattice's lower-left corner (cell (0, 0)'s corner) in the body frame [m].
    pub origin_m: [f64; 2],
    /// Cell size [m].
    pub dx_m: f64,
    /// Lattice time step [s].
    pub dt_s: f64,
    /// Fluid density [kg/m^3].
    pub density_kg_m3: f64,
}

impl LatticeFrame {
    fn position_to_lattice(&self, x: Vec3) -> [f64; 2] {
        [
            (x[0] - self.origin_m[0]) / self.dx_m,
            (x[1] - self.origin_m[1]) / self.dx_m,
        ]
    }

    fn velocity_to_lattice(&self, v: Vec3) -> [f64; 2] {
        let k = self.dt_s / self.dx_m;
        [v[0] * k, v[1] * k]
    }

    /// A lattice force per unit depth to newtons per metre of depth: `rho dx^3 / dt^2`.
    fn force_per_depth_scale(&self) -> f64 {
        self.density_kg_m3 * self.dx_m.powi(3) / (self.dt_s * self.dt_s)
    }
}

/// One point of the marker polyline: a node, offset along its normal.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ContourPoint {
    node: usize,
    offset_m: f64,
}

/// What one coupled interval reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingReport {
    /// Lattice steps taken.
    pub lattice_steps: u64,
    /// Markers forced (those inside an obstacle are dropped).
    pub markers: usize,
    /// Largest no-slip error over the interval's steps, relative to the body's fastest
    /// point (or to the lattice velocity scale 1e-3 for a body at rest) [-].
    pub no_slip_error: f64,
    /// The body's force impulse minus the fluid's (strip-scaled), relative to the larger
    /// [-]: Newton's third law between the two, to rounding.
    pub momentum_balance_error: f64,
    /// Mean hydrodynamic force per unit depth on the body over the interval, from the
    /// lattice [N/m] (the 2D force before the strip scaling).
    pub force_per_depth_n_m: [f64; 2],
    /// Mean part of it the body put into fixed obstacles its markers' kernels reach, per
    /// unit depth [N/m] (a beam clamped to a cylinder pushes the cylinder there): the fluid
    /// received `-force_per_depth_n_m - absorbed_per_depth_n_m`.
    pub absorbed_per_depth_n_m: [f64; 2],
}

/// A rod immersed in a lattice.
#[derive(Debug, Clone)]
pub struct ImmersedRod {
    section: Section,
    params: ImmersedParams,
    frame: LatticeFrame,
    contour: Vec<ContourPoint>,
    marker_count: Option<usize>,
    scratch: ImmersedScratch,
    loads: Loads,
    step_loads: Loads,
}

fn sub2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

impl ImmersedRod {
    /// A rod of `nodes` nodes with `section`, in a lattice placed by `frame`.
    ///
    /// # Errors
    /// [`CouplingError::Ibm`] for bad forcing parameters, fewer than 2 nodes, a non-positive
    /// thickness.
    pub fn new(
        nodes: usize,
        section: Section,
        params: ImmersedParams,
        frame: LatticeFrame,
    ) -> Result<Self, CouplingError> {
        params.validate()?;
        if nodes < 2 {
            return Err(IbmError::DegenerateCurve { points: nodes }.into());
        }
        let contour: Vec<ContourPoint> = match section {
            Section::Midline => (0..nodes)
                .map(|node| ContourPoint {
                    node,
                    offset_m: 0.0,
                })
                .collect(),
            Section::Contour {
                thickness_m,
                retraction_cells,
            } => {
                if !(thickness_m.is_finite() && thickness_m > 0.0) {
                    return Err(IbmError::InvalidParameter {
                        name: "section.thickness_m",
                        value: thickness_m,
                        expected: "positive and finite",
                    }
                    .into());
                }
                let d = 0.5 * thickness_m - retraction_cells * frame.dx_m;
                if !(retraction_cells.is_finite() && retraction_cells >= 0.0 && d > 0.0) {
                    return Err(IbmError::InvalidParameter {
                        name: "section.retraction_cells",
                        value: retraction_cells,
                        expected: "at least 0 and less than half the thickness in cells \
                                   (Breugem's 0.3)",
                    }
                    .into());
                }
                (0..nodes)
                    .map(|node| ContourPoint { node, offset_m: -d })
                    .chain(
                        (0..nodes)
                            .rev()
                            .map(|node| ContourPoint { node, offset_m: d }),
                    )
                    .collect()
            }
        };
        Ok(Self {
            section,
            params,
            frame,
            contour,
            marker_count: None,
            scratch: ImmersedScratch::default(),
            loads: Loads::for_nodes(nodes),
            step_loads: Loads::for_nodes(nodes),
        })
    }

    /// The section.
    #[must_use]
    pub const fn section(&self) -> Section {
        self.section
    }

    /// The lattice's placement and units.
    #[must_use]
    pub const fn frame(&self) -> &LatticeFrame {
        &self.frame
    }

    /// The mean loads of the last [`Self::advance`].
    #[must_use]
    pub const fn loads(&self) -> &Loads {
        &self.loads
    }

    /// Node normals and their rates in the plane (unit normals `z x t`, averaged over the
    /// node's elements).
    fn normals(body: &BodyView<'_>) -> Vec<([f64; 2], [f64; 2])> {
        let n = body.positions_m.len();
        let element = |e: usize| {
            let (a, b) = (body.positions_m[e], body.positions_m[e + 1]);
            let (va, vb) = (body.velocities_m_s[e], body.velocities_m_s[e + 1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len = d[0].hypot(d[1]).max(f64::MIN_POSITIVE);
            let t = [d[0] / len, d[1] / len];
            let dv = [vb[0] - va[0], vb[1] - va[1]];
            let along = t[0] * dv[0] + t[1] * dv[1];
            let tdot = [(dv[0] - along * t[0]) / len, (dv[1] - along * t[1]) / len];
            ([-t[1], t[0]], [-tdot[1], tdot[0]])
        };
        (0..n)
            .map(|i| {
                let (mut nn, mut nd) = ([0.0; 2], [0.0; 2]);
                let mut k = 0.0;
                for e in [i.checked_sub(1), (i + 1 < n).then_some(i)]
                    .into_iter()
                    .flatten()
                {
                    let (a, b) = element(e);
                    nn = [nn[0] + a[0], nn[1] + a[1]];
                    nd = [nd[0] + b[0], nd[1] + b[1]];
                    k += 1.0;
                }
                let len = nn[0].hypot(nn[1]).max(f64::MIN_POSITIVE);
                ([nn[0] / len, nn[1] / len], [nd[0] / k, nd[1] / k])
            })
            .collect()
    }

    /// The polyline's points (lattice coordinates, `ahead_s` after the view's time along the
    /// points' velocities) and velocities (lattice units).
    fn polyline(
        &self,
        body: &BodyView<'_>,
        normals: &[([f64; 2], [f64; 2])],
        ahead_s: f64,
    ) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        self.contour
            .iter()
            .map(|p| {
                let x = body.positions_m[p.node];
                let v = body.velocities_m_s[p.node];
                let (n, ndot) = normals.get(p.node).copied().unwrap_or(([0.0; 2], [0.0; 2]));
                let d = p.offset_m;
                let v = [v[0] + d * ndot[0], v[1] + d * ndot[1], 0.0];
                let x = [
                    x[0] + d * n[0] + v[0] * ahead_s,
                    x[1] + d * n[1] + v[1] * ahead_s,
                    0.0,
                ];
                (
                    self.frame.position_to_lattice(x),
                    self.frame.velocity_to_lattice(v),
                )
            })
            .unzip()
    }

    /// Advances `lattice` by `steps` steps with the body moving as `body` shows it at the
    /// start of the interval (points carried along their velocities between steps), and
    /// returns the mean hydrodynamic loads over the interval: applied to the body over the
    /// same interval, they give it the impulse the fluid gave up.
    ///
    /// # Errors
    /// [`CouplingError`] from the lattice or the immersed boundary (a marker outside the
    /// lattice), or a body view whose lengths disagree with the rod's.
    pub fn advance(
        &mut self,
        lattice: &mut dyn LatticeSolver,
        body: &BodyView<'_>,
        steps: u64,
    ) -> Result<CouplingReport, CouplingError> {
        let nodes = self.loads.force_n.len();
        if body.positions_m.len() != nodes
            || body.velocities_m_s.len() != nodes
            || body.heights_m.len() != nodes
        {
            return Err(IbmError::LengthMismatch {
                what: "rod nodes",
                expected: nodes,
                actual: body.positions_m.len(),
            }
            .into());
        }
        let normals = match self.section {
            Section::Midline => Vec::new(),
            Section::Contour { .. } => Self::normals(body),
        };
        self.loads.clear();
        let scale = self.frame.force_per_depth_scale();
        let (mut worst_slip, mut worst_balance) = (0.0_f64, 0.0_f64);
        let mut force_per_depth = [0.0; 2];
        let mut absorbed = [0.0; 2];
        let mut forced = 0;
        for k in 0..steps {
            let placement = profile::span(Part::MarkerPlacement);
            let (points, point_velocities) =
                self.polyline(body, &normals, k as f64 * self.frame.dt_s);
            // the body must lie in the lattice (a periodic edge would wrap it to the far
            // side, an open one has no fluid beyond it)
            let (nx, ny) = (lattice.nx() as f64, lattice.ny() as f64);
            if let Some((index, p)) = points
                .iter()
                .enumerate()
                .find(|(_, p)| !(p[0] >= 0.0 && p[0] <= nx && p[1] >= 0.0 && p[1] <= ny))
            {
                return Err(IbmError::MarkerOutsideGrid {
                    index,
                    x: p[0],
                    y: p[1],
                    nx: lattice.nx(),
                    ny: lattice.ny(),
                }
                .into());
            }
            let count = match self.marker_count {
                Some(c) => c,
                None => {
                    let length: f64 = points
                        .windows(2)
                        .map(|w| {
                            let d = sub2(w[1], w[0]);
                            d[0].hypot(d[1])
                        })
                        .sum();
                    let c = (length / self.params.marker_spacing_cells).round().max(1.0);
                    let c = c.min(crate::ibm::MAX_MARKERS as f64) as usize;
                    self.marker_count = Some(c);
                    c
                }
            };
            let mut markers = Markers::from_polyline_count(&points, count)?;
            let keep = Self::markers_outside_obstacles(lattice, &markers);
            markers.retain(&keep)?;
            let velocities: Vec<[f64; 2]> = markers
                .anchors()
                .iter()
                .map(|&(seg, t)| {
                    let (a, b) = (point_velocities[seg], point_velocities[seg + 1]);
                    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
                })
                .collect();
            let anchors = markers.anchors().to_vec();
            let ds = markers.ds();
            forced = markers.len();
            let immersed = ImmersedBody {
                markers,
                kernel: self.params.kernel.into(),
                iterations: self.params.iterations,
                scheme: self.params.scheme.into(),
            };
            drop(placement);
            let step = step_with_body_in(lattice, &immersed, &velocities, &mut self.scratch)?;
            let _loads = profile::span(Part::LoadsToNodes);
            let fastest = velocities
                .iter()
                .map(|v| v[0].hypot(v[1]))
                .fold(0.0_f64, f64::max)
                .max(1e-3);
            worst_slip = worst_slip.max(step.no_slip_error / fastest);
            // the markers' forces to the polyline points, then to the nodes (strip-scaled)
            self.step_loads.clear();
            let mut per_depth = [0.0; 2];
            for (&(seg, t), f) in anchors.iter().zip(&step.force_per_length) {
                let f_depth = [f[0] * ds * scale, f[1] * ds * scale];
                per_depth = [per_depth[0] + f_depth[0], per_depth[1] + f_depth[1]];
                for (point, w) in [(seg, 1.0 - t), (seg + 1, t)] {
                    let p = self.contour[point];
                    let h = body.heights_m[p.node];
                    let fp = [w * f_depth[0] * h, w * f_depth[1] * h];
                    let node_force = &mut self.step_loads.force_n[p.node];
                    node_force[0] += fp[0];
                    node_force[1] += fp[1];
                    if p.offset_m != 0.0 {
                        let n = normals[p.node].0;
                        let r = [p.offset_m * n[0], p.offset_m * n[1]];
                        let couple = r[0] * fp[1] - r[1] * fp[0];
                        let elements = self.step_loads.couple_n_m.len();
                        let split: &[usize] = match (p.node.checked_sub(1), p.node < elements) {
                            (Some(a), true) => &[a, p.node],
                            (Some(a), false) => &[a, a],
                            (None, _) => &[0, 0],
                        };
                        for &e in split {
                            self.step_loads.couple_n_m[e][2] += 0.5 * couple;
                        }
                    }
                }
            }
            // Newton's third law: the markers' force on the body against the force the
            // lattice received (per unit depth); the strip scaling and the map to the nodes
            // are linear and conserve the total by construction
            let lattice_side = [step.force_on_body[0] * scale, step.force_on_body[1] * scale];
            let mag = |a: [f64; 2]| a[0].hypot(a[1]);
            let depth_gap = mag(sub2(per_depth, lattice_side))
                / mag(per_depth).max(mag(lattice_side)).max(f64::MIN_POSITIVE);
            worst_balance = worst_balance.max(depth_gap);
            for (a, b) in self.loads.force_n.iter_mut().zip(&self.step_loads.force_n) {
                a[0] += b[0];
                a[1] += b[1];
            }
            for (a, b) in self
                .loads
                .couple_n_m
                .iter_mut()
                .zip(&self.step_loads.couple_n_m)
            {
                a[2] += b[2];
            }
            force_per_depth = [
                force_per_depth[0] + per_depth[0],
                force_per_depth[1] + per_depth[1],
            ];
            absorbed = [
                absorbed[0] + step.absorbed_by_obstacles[0] * scale,
                absorbed[1] + step.absorbed_by_obstacles[1] * scale,
            ];
        }
        let inv = if steps > 0 { 1.0 / steps as f64 } else { 0.0 };
        for f in &mut self.loads.force_n {
            f[0] *= inv;
            f[1] *= inv;
        }
        for c in &mut self.loads.couple_n_m {
            c[2] *= inv;
        }
        Ok(CouplingReport {
            lattice_steps: steps,
            markers: forced,
            no_slip_error: worst_slip,
            momentum_balance_error: worst_balance,
            force_per_depth_n_m: [force_per_depth[0] * inv, force_per_depth[1] * inv],
            absorbed_per_depth_n_m: [absorbed[0] * inv, absorbed[1] * inv],
        })
    }

    /// Markers outside the lattice's obstacles. Their kernels may reach into an obstacle (the
    /// part there reads its rest and gives its force to it) and the cells next to it (the
    /// boundary pass takes their local force), so a beam stays closed up to its cylinder.
    fn markers_outside_obstacles(lattice: &dyn LatticeSolver, markers: &Markers) -> Vec<bool> {
        markers
            .positions()
            .iter()
            .map(|p| {
                let (cx, cy) = (p[0].floor(), p[1].floor());
                !(cx >= 0.0
                    && cy >= 0.0
                    && (cx as usize) < lattice.nx()
                    && (cy as usize) < lattice.ny()
                    && lattice
                        .domain()
                        .is_some_and(|d| d.is_solid(cx as usize, cy as usize)))
            })
            .collect()
    }
}

/// The added mass per unit length of a strip of height `height_m` moving broadside,
/// `rho pi h^2 / 4` (a flat plate in potential flow; Lighthill 1960) [kg/m].
#[must_use]
pub fn strip_added_mass_kg_m(density_kg_m3: f64, height_m: f64) -> f64 {
    density_kg_m3 * std::f64::consts::PI * height_m * height_m / 4.0
}

/// Stabilises the explicit coupling of a body lighter than the fluid it moves.
///
/// The body carries a modelled added mass `m_a(s)` per length as inertia, and receives the
/// lattice's force plus `m_a (a . n) n` at each node, `a` the node's acceleration over the
/// previous body step and `n` the midline normal: the lattice's own reaction to the body's
/// acceleration then replaces the modelled one, and only their difference is lagged. A
/// staggered scheme is stable while `|m_true - m_a| < m_body + m_a`, so a generous `m_a` is
/// the safe side (the cost is the lag of the difference, O(omega dt)). Without it, a body
/// lighter than its added mass diverges: the fish, 36 times heavier in water than in air,
/// within tens of milliseconds (`cosim/tests/lbm_tank.rs`).
#[derive(Debug, Clone, Default)]
pub struct AddedMassCorrection {
    previous: Option<(f64, Vec<Vec3>)>,
}

impl AddedMassCorrection {
    /// Adds `m_a (a . n) n` to `forces_n`; `mass_per_length(i)` is node `i`'s modelled added
    /// mass per length [kg/m]. The first call (no previous velocity) adds nothing.
    pub fn apply(
        &mut self,
        body: &BodyView<'_>,
        mass_per_length: &dyn Fn(usize) -> f64,
        forces_n: &mut [Vec3],
    ) {
        let n = body.positions_m.len();
        if let Some((t0, v0)) = &self.previous
            && body.time_s > *t0
            && v0.len() == n
            && forces_n.len() == n
            && n >= 2
        {
            let dt = body.time_s - t0;
            let p = body.positions_m;
            for i in 0..n {
                let (a, b) = (p[i.saturating_sub(1)], p[(i + 1).min(n - 1)]);
                let t = [b[0] - a[0], b[1] - a[1]];
                let span = t[0].hypot(t[1]);
                if span <= 0.0 {
                    continue;
                }
                // the node's share of the midline: half of each neighbouring element
                let voronoi = 0.5 * span;
                let normal = [-t[1] / span, t[0] / span];
                let mass = mass_per_length(i) * voronoi;
                let v = body.velocities_m_s[i];
                let acc = [(v[0] - v0[i][0]) / dt, (v[1] - v0[i][1]) / dt];
                let an = acc[0] * normal[0] + acc[1] * normal[1];
                forces_n[i][0] += mass * an * normal[0];
                forces_n[i][1] += mass * an * normal[1];
            }
        }
        self.previous = Some((body.time_s, body.velocities_m_s.to_vec()));
    }
}
