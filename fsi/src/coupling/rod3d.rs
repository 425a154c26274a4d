//! A rod (the fish's body and caudal fin) as an immersed surface in the D3Q19 tank (issues 19
//! and 20): the 3D sibling of [`super::rod`], without its strip assumption.
//!
//! **Surface.** Each element carries its cross-section as the tank sees it
//! ([`ElementSection`]): thin sheets in the plane of the tangent and the vertical director (the
//! backbone foil, the fin's lobes: one layer of markers) and an elliptic hull around the midline
//! (the chambers, the cuffs: a ring of markers). Markers lie in rows about one cell apart along
//! the element's chord; a row at the fraction `a` of the chord (`-1/2..1/2` from its midpoint)
//! sits at `x_c(a) + y d1 + z d2`, with `x_c(a)` on the chord between the element's nodes and
//! `d1`, `d2` the element's lateral and vertical directors, so bending, twist and a section's
//! size move the surface. A marker moves with its section as a rigid cross-section does,
//! `v = v_c(a) + omega x (y d1 + z d2)`, `v_c(a)` the nodes' velocities interpolated as the
//! position is. The sheets' parts inside the hull are left out (the hull closes them) and
//! their free top and bottom edges are drawn in by `edge_inset_cells`: the diffuse interface
//! makes a sheet act about 2.3-2.6 cells larger at a free edge (docs/ibm3d.md §3).
//!
//! **Loads.** A marker's force `F` goes to the element's nodes with the weights of its row,
//! `(1/2 - a, 1/2 + a)`, and the element receives the couple `(y d1 + z d2) x F`: the nodes'
//! forces and the couples give the rod exactly the markers' total force and their total moment
//! about any point (the split's own moment about the chord's midpoint is `a (x1 - x0) x F`,
//! the part of the marker's lever arm along the chord). A sheet above the axis pushed sideways
//! twists the body through the tangent component of that couple: the torsion an asymmetric fin
//! puts into the body.
//!
//! **Interval.** As in 2D, the markers are placed once per body step from the body's state
//! and carried along their velocities over the interval's lattice steps; the loads are the
//! interval's mean, so the body receives the impulse the fluid gave up.
//!
//! Lattice units inside ([`crate::ibm3d`], [`crate::lbm3d`]), SI units at the interface.

use serde::{Deserialize, Serialize};

use super::immersed3::{CouplingError3, ImmersedSurface, step_with_surface};
use super::rod::KernelChoice;
pub use crate::flow::ElementSection;
use crate::flow::{BodyView, Loads, Vec3};
use crate::ibm::IbmError;
use crate::ibm3d::Surface;
use crate::ibm3d::surface::MAX_SURFACE_MARKERS;
use crate::ibm3d::swept::ellipse_ring;
use crate::lbm::storage::Real;
use crate::lbm3d::Lbm3;

/// The calibrated draw-in of a sheet's free edge [cells]: the 2D plate's added mass is the
/// exact potential-flow value within 0.2 % at 8 cells per half-width with it at the fish
/// tank's relaxation time 0.5001 (2.6 cells at 0.502; docs/ibm3d.md §3).
pub const DEFAULT_EDGE_INSET_CELLS: f64 = 2.3;

/// `[flow.immersed]` of the 3D tank: how the body's surface is forced.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Immersed3Params {
    /// Delta function.
    pub kernel: KernelChoice,
    /// Multi-direct forcing iterations per lattice step.
    pub iterations: usize,
    /// The forcing's relaxation (1: Wang, Fan & Luo's scheme).
    pub relaxation: f64,
    /// Marker spacing in cells (about 1).
    pub marker_spacing_cells: f64,
    /// How far a sheet's free top and bottom edges are drawn in [cells]
    /// ([`DEFAULT_EDGE_INSET_CELLS`]; 0 places the markers on the true edge).
    pub edge_inset_cells: f64,
}

impl Default for Immersed3Params {
    fn default() -> Self {
        Self {
            kernel: KernelChoice::Peskin4,
            iterations: 3,
            relaxation: 1.0,
            marker_spacing_cells: 1.0,
            edge_inset_cells: DEFAULT_EDGE_INSET_CELLS,
        }
    }
}

impl Immersed3Params {
    /// Checks the ranges, naming the key.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`].
    pub fn validate(&self) -> Result<(), IbmError> {
        let checks = [
            (
                "flow.immersed.iterations",
                self.iterations as f64,
                (1..=crate::ibm::MAX_ITERATIONS).contains(&self.iterations),
                "between 1 and 10000 (3 is usual)",
            ),
            (
                "flow.immersed.relaxation",
                self.relaxation,
                self.relaxation.is_finite() && self.relaxation > 0.0 && self.relaxation < 2.0,
                "in (0, 2) (1 is Wang, Fan & Luo's scheme)",
            ),
            (
                "flow.immersed.marker_spacing_cells",
                self.marker_spacing_cells,
                self.marker_spacing_cells.is_finite()
                    && (0.3..=3.0).contains(&self.marker_spacing_cells),
                "between 0.3 and 3 cells (about 1)",
            ),
            (
                "flow.immersed.edge_inset_cells",
                self.edge_inset_cells,
                self.edge_inset_cells.is_finite() && (0.0..=5.0).contains(&self.edge_inset_cells),
                "between 0 and 5 cells (2.3 at tau 0.5001, 2.6 at 0.502)",
            ),
        ];
        for (name, value, ok, expected) in checks {
            if !ok {
                return Err(IbmError::InvalidParameter {
                    name,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }
}

/// Where the 3D lattice lies in the body's frame, and its units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeFrame3 {
    /// Position of cell (0, 0, 0)'s lower corner in the body frame [m].
    pub origin_m: Vec3,
    /// Cell size [m].
    pub dx_m: f64,
    /// Lattice time step [s].
    pub dt_s: f64,
    /// Fluid density [kg/m^3].
    pub density_kg_m3: f64,
}

impl LatticeFrame3 {
    /// A lattice force to newtons: `rho dx^4 / dt^2`.
    fn force_scale(&self) -> f64 {
        self.density_kg_m3 * self.dx_m.powi(4) / (self.dt_s * self.dt_s)
    }
}

/// What one coupled interval reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling3Report {
    /// Lattice steps taken.
    pub lattice_steps: u64,
    /// Markers forced (those in an obstacle's cells are left out).
    pub markers: usize,
    /// Largest no-slip error over the interval's steps, relative to the larger of the body's
    /// fastest marker and the flow's speed ([`ImmersedRod3::set_reference_speed`], at least
    /// the lattice velocity 1e-3) [-].
    pub no_slip_error: f64,
    /// The markers' total force against the force the lattice and its obstacles received,
    /// relative to the larger, worst step [-] (spreading conserves the total; a kernel cut
    /// by a closed wall does not).
    pub momentum_balance_error: f64,
    /// Mean hydrodynamic force on the body over the interval [N].
    pub force_n: Vec3,
    /// Mean part of the spread force that fell into fixed obstacles' cells [N].
    pub absorbed_n: Vec3,
}

/// One marker's place on the rod.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Owner {
    element: usize,
    /// Fraction along the chord from its midpoint, `-1/2..1/2`.
    along: f64,
    /// Lever arm from the chord, `y d1 + z d2` [m].
    arm_m: Vec3,
}

/// The markers of one body step, SI units.
struct Placement {
    positions_m: Vec<Vec3>,
    velocities_m_s: Vec<Vec3>,
    areas_m2: Vec<f64>,
    owners: Vec<Owner>,
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn lerp(a: Vec3, b: Vec3, t: f64) -> Vec3 {
    core::array::from_fn(|i| (1.0 - t) * a[i] + t * b[i])
}

/// The directors and spin of element `k` from the midline alone: `d3` along the chord, `d2`
/// the world's vertical made normal to it, no twist rate.
fn midline_frame(
    x0: Vec3,
    x1: Vec3,
    v0: Vec3,
    v1: Vec3,
    k: usize,
) -> Result<([Vec3; 3], Vec3), IbmError> {
    let chord: Vec3 = core::array::from_fn(|i| x1[i] - x0[i]);
    let len = norm(chord);
    let d3 = chord.map(|v| v / len);
    let up = [0.0, 0.0, 1.0];
    let d2: Vec3 = core::array::from_fn(|i| up[i] - d3[2] * d3[i]);
    let n2 = norm(d2);
    if n2.is_nan() || n2 <= 1e-6 {
        return Err(IbmError::InvalidParameter {
            name: "body element",
            value: k as f64,
            expected: "not vertical when the body gives no frames (value: the element's index)",
        });
    }
    let d2 = d2.map(|v| v / n2);
    let d1 = cross(d2, d3);
    let rate: Vec3 = core::array::from_fn(|i| (v1[i] - v0[i]) / len);
    Ok(([d1, d2, d3], cross(d3, rate)))
}

/// `ceil(ratio)`, at least 1, as a count no larger than [`MAX_SURFACE_MARKERS`] (`length` and
/// `spacing` name it in the error).
fn bounded_count(ratio: f64, length: f64, spacing: f64) -> Result<usize, IbmError> {
    let n = ratio.ceil().max(1.0);
    if n.is_finite() && n <= MAX_SURFACE_MARKERS as f64 {
        Ok(n as usize)
    } else {
        Err(IbmError::TooManyMarkers {
            length,
            spacing,
            count: n,
            max: MAX_SURFACE_MARKERS,
        })
    }
}

/// A rod immersed in the 3D tank.
#[derive(Debug, Clone)]
pub struct ImmersedRod3 {
    sections: Vec<ElementSection>,
    params: Immersed3Params,
    frame: LatticeFrame3,
    loads: Loads,
    /// The flow's speed the no-slip error is measured against (lattice units).
    reference_speed: f64,
}

impl ImmersedRod3 {
    /// A rod whose elements have `sections` (one per element), forced by `params`, in a lattice
    /// placed by `frame`.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for bad parameters, no element, a non-finite or
    /// inverted sheet, a non-positive hull axis, a cell size, time step or density that is
    /// not positive.
    pub fn new(
        sections: Vec<ElementSection>,
        params: Immersed3Params,
        frame: LatticeFrame3,
    ) -> Result<Self, IbmError> {
        params.validate()?;
        if sections.is_empty() {
            return Err(IbmError::InvalidParameter {
                name: "body sections",
                value: 0.0,
                expected: "one per element, at least one",
            });
        }
        for (k, s) in sections.iter().enumerate() {
            let sheets_ok = s
                .sheets
                .iter()
                .all(|[lo, hi]| lo.is_finite() && hi.is_finite() && hi > lo);
            let hull_ok = s
                .hull
                .is_none_or(|h| h.iter().all(|v| v.is_finite() && *v > 0.0));
            if !(sheets_ok && hull_ok) {
                return Err(IbmError::InvalidParameter {
                    name: "body section",
                    value: k as f64,
                    expected: "finite sheets with z_low < z_high and a hull of positive half-axes \
                               (value: the element's index)",
                });
            }
        }
        for (name, v) in [
            ("flow.dx_m", frame.dx_m),
            ("flow.dt_s", frame.dt_s),
            ("fluid.density_kg_m3", frame.density_kg_m3),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(IbmError::InvalidParameter {
                    name,
                    value: v,
                    expected: "positive and finite",
                });
            }
        }
        if frame.origin_m.iter().any(|v| !v.is_finite()) {
            return Err(IbmError::InvalidParameter {
                name: "flow.origin_m",
                value: frame
                    .origin_m
                    .iter()
                    .copied()
                    .find(|v| !v.is_finite())
                    .unwrap_or(0.0),
                expected: "finite",
            });
        }
        let loads = Loads::zeros(sections.len());
        Ok(Self {
            sections,
            params,
            frame,
            loads,
            reference_speed: 1e-3,
        })
    }

    /// The flow's speed [m/s] the no-slip error is relative to, when the body is slower (a
    /// fish held in a stream: its head barely moves while the water passes it at `U`).
    pub fn set_reference_speed(&mut self, speed_m_s: f64) {
        let lattice = speed_m_s * self.frame.dt_s / self.frame.dx_m;
        self.reference_speed = if lattice.is_finite() {
            lattice.max(1e-3)
        } else {
            1e-3
        };
    }

    /// The mean loads of the last interval (force per node, couple per element, world) [N],
    /// [N m].
    #[must_use]
    pub const fn loads(&self) -> &Loads {
        &self.loads
    }

    /// The lattice's placement and units.
    #[must_use]
    pub const fn frame(&self) -> &LatticeFrame3 {
        &self.frame
    }

    /// The elements' sections.
    #[must_use]
    pub fn sections(&self) -> &[ElementSection] {
        &self.sections
    }

    /// The body's surface as `body` shows it, in lattice units (what the tank forces), for
    /// inspection and recording.
    ///
    /// # Errors
    /// As [`Self::advance`].
    pub fn surface(&self, body: &BodyView<'_>) -> Result<Surface, IbmError> {
        let p = self.place(body)?;
        self.lattice_surface(&p, 0.0, &vec![true; p.owners.len()])
    }

    fn check_body(&self, body: &BodyView<'_>) -> Result<(), IbmError> {
        let nodes = self.sections.len() + 1;
        for (what, len) in [
            ("rod node positions", body.positions_m.len()),
            ("rod node velocities", body.velocities_m_s.len()),
        ] {
            if len != nodes {
                return Err(IbmError::LengthMismatch {
                    what,
                    expected: nodes,
                    actual: len,
                });
            }
        }
        if let Some(f) = body.frames
            && f.len() != self.sections.len()
        {
            return Err(IbmError::LengthMismatch {
                what: "rod element frames",
                expected: self.sections.len(),
                actual: f.len(),
            });
        }
        let values = body.positions_m.iter().chain(body.velocities_m_s).flatten();
        if let Some(bad) = values.copied().find(|v| !v.is_finite()) {
            return Err(IbmError::InvalidParameter {
                name: "rod state",
                value: bad,
                expected: "finite node positions and velocities",
            });
        }
        Ok(())
    }

    /// The markers of every element at the body's state.
    fn place(&self, body: &BodyView<'_>) -> Result<Placement, IbmError> {
        self.check_body(body)?;
        let dx = self.frame.dx_m;
        let spacing_m = self.params.marker_spacing_cells * dx;
        let inset_m = self.params.edge_inset_cells * dx;
        let mut p = Placement {
            positions_m: Vec::new(),
            velocities_m_s: Vec::new(),
            areas_m2: Vec::new(),
            owners: Vec::new(),
        };
        for (k, section) in self.sections.iter().enumerate() {
            let (x0, x1) = (body.positions_m[k], body.positions_m[k + 1]);
            let (v0, v1) = (body.velocities_m_s[k], body.velocities_m_s[k + 1]);
            let chord = norm(core::array::from_fn(|i| x1[i] - x0[i]));
            if chord.is_nan() || chord <= 0.0 {
                return Err(IbmError::InvalidParameter {
                    name: "body element length",
                    value: k as f64,
                    expected: "nodes apart (value: the element's index)",
                });
            }
            let (directors, omega) = match body.frames {
                Some(f) => (f[k].directors, f[k].angular_velocity_rad_s),
                None => midline_frame(x0, x1, v0, v1, k)?,
            };
            let [d1, d2, _] = directors;
            // the section's points (y, z) and the area each stands for per unit chord
            let mut points: Vec<([f64; 2], f64)> = Vec::new();
            for ([lo, hi], free) in section.exposed_sheets() {
                let span = hi - lo;
                let (mut a, mut b) = (lo, hi);
                let draw = |end_free: bool| if end_free { inset_m } else { 0.0 };
                if span > draw(free[0]) + draw(free[1]) {
                    a += draw(free[0]);
                    b -= draw(free[1]);
                } else {
                    // narrower than its insets: one row at its middle
                    a = 0.5 * (lo + hi);
                    b = a;
                }
                let n = bounded_count((b - a) / spacing_m, b - a, spacing_m)?;
                let dz = (b - a) / n as f64;
                let patch = if b > a { dz } else { span };
                points.extend((0..n).map(|j| ([0.0, a + (j as f64 + 0.5) * dz], patch)));
            }
            if let Some([hw, hh]) = section.hull {
                points.extend(ellipse_ring(hw, hh, spacing_m)?);
            }
            let rows = bounded_count(chord / spacing_m, chord, spacing_m)?;
            // the element's markers, counted before any is placed
            let total = rows
                .checked_mul(points.len())
                .and_then(|m| m.checked_add(p.positions_m.len()))
                .filter(|&m| m <= MAX_SURFACE_MARKERS);
            if total.is_none() {
                return Err(IbmError::TooManyMarkers {
                    length: chord,
                    spacing: spacing_m,
                    count: rows as f64 * points.len() as f64,
                    max: MAX_SURFACE_MARKERS,
                });
            }
            for r in 0..rows {
                let t = (r as f64 + 0.5) / rows as f64;
                let base = lerp(x0, x1, t);
                let vbase = lerp(v0, v1, t);
                for &([y, z], patch) in &points {
                    let arm: Vec3 = core::array::from_fn(|i| y * d1[i] + z * d2[i]);
                    let spin = cross(omega, arm);
                    p.positions_m
                        .push(core::array::from_fn(|i| base[i] + arm[i]));
                    p.velocities_m_s
                        .push(core::array::from_fn(|i| vbase[i] + spin[i]));
                    p.areas_m2.push(patch * chord / rows as f64);
                    p.owners.push(Owner {
                        element: k,
                        along: t - 0.5,
                        arm_m: arm,
                    });
                }
            }
        }
        Ok(p)
    }

    /// The kept markers of `p` carried `time_s` along their velocities, in lattice units.
    fn lattice_surface(
        &self,
        p: &Placement,
        time_s: f64,
        keep: &[bool],
    ) -> Result<Surface, IbmError> {
        let f = &self.frame;
        let to_cells = |x: Vec3, v: Vec3| -> [f64; 3] {
            core::array::from_fn(|i| (x[i] + v[i] * time_s - f.origin_m[i]) / f.dx_m)
        };
        let vk = f.dt_s / f.dx_m;
        let mut positions = Vec::new();
        let mut velocities = Vec::new();
        let mut areas = Vec::new();
        for (j, &kept) in keep.iter().enumerate() {
            if kept {
                positions.push(to_cells(p.positions_m[j], p.velocities_m_s[j]));
                velocities.push(p.velocities_m_s[j].map(|v| v * vk));
                areas.push(p.areas_m2[j] / (f.dx_m * f.dx_m));
            }
        }
        let mut surface = Surface::new(positions, areas)?;
        surface.set_velocities(&velocities)?;
        Ok(surface)
    }

    /// Advances `lbm` by `steps` lattice steps with the body moving as `body` shows it at the
    /// start of the interval (markers carried along their velocities between steps), and
    /// keeps the interval's mean loads ([`Self::loads`]): applied to the body over the same
    /// interval, they give it the impulse the fluid gave up.
    ///
    /// # Errors
    /// [`CouplingError3`] from the lattice or the immersed boundary (a marker outside the box,
    /// a body view whose lengths disagree with the rod's, a non-finite state).
    pub fn advance<T: Real>(
        &mut self,
        lbm: &mut Lbm3<T>,
        body: &BodyView<'_>,
        steps: u64,
    ) -> Result<Coupling3Report, CouplingError3> {
        let placement = self.place(body)?;
        let [nx, ny, nz] = lbm.dims();
        // markers whose cell is an obstacle's (the head in the mast's cuff) are left out:
        // the obstacle holds that fluid still already
        let keep: Vec<bool> = placement
            .positions_m
            .iter()
            .map(|x| {
                let c: [f64; 3] = core::array::from_fn(|i| {
                    ((x[i] - self.frame.origin_m[i]) / self.frame.dx_m).floor()
                });
                let inside = c
                    .iter()
                    .zip([nx, ny, nz])
                    .all(|(&v, n)| v >= 0.0 && v < n as f64);
                !(inside
                    && lbm.obstacles().is_some_and(|t| {
                        t.is_solid((c[2] as usize * ny + c[1] as usize) * nx + c[0] as usize)
                    }))
            })
            .collect();
        let owners: Vec<Owner> = placement
            .owners
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(o, _)| *o)
            .collect();
        let areas_lattice: Vec<f64> = placement
            .areas_m2
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(a, _)| a / (self.frame.dx_m * self.frame.dx_m))
            .collect();
        let scale = self.frame.force_scale();
        self.loads.clear();
        let (mut worst_slip, mut worst_balance) = (0.0_f64, 0.0_f64);
        let (mut force, mut absorbed) = ([0.0; 3], [0.0; 3]);
        for k in 0..steps {
            let surface = self.lattice_surface(&placement, k as f64 * self.frame.dt_s, &keep)?;
            let fastest = surface
                .velocities()
                .iter()
                .map(|v| norm(*v))
                .fold(0.0_f64, f64::max)
                .max(self.reference_speed);
            let body_step = ImmersedSurface {
                surface,
                kernel: self.params.kernel.into(),
                iterations: self.params.iterations,
                relaxation: self.params.relaxation,
            };
            let step = step_with_surface(lbm, &body_step)?;
            worst_slip = worst_slip.max(step.no_slip_error / fastest);
            let mut markers_total = [0.0; 3];
            for ((o, f), &area) in owners.iter().zip(&step.force_per_area).zip(&areas_lattice) {
                let fm: Vec3 = f.map(|v| v * area * scale);
                let (w0, w1) = (0.5 - o.along, 0.5 + o.along);
                for i in 0..3 {
                    self.loads.force_n[o.element][i] += w0 * fm[i];
                    self.loads.force_n[o.element + 1][i] += w1 * fm[i];
                    markers_total[i] += fm[i];
                }
                let c = cross(o.arm_m, fm);
                for (a, b) in self.loads.couple_n_m[o.element].iter_mut().zip(c) {
                    *a += b;
                }
            }
            let lattice_side = step.force_on_body.map(|v| v * scale);
            let gap: Vec3 = core::array::from_fn(|i| markers_total[i] - lattice_side[i]);
            worst_balance = worst_balance.max(
                norm(gap)
                    / norm(markers_total)
                        .max(norm(lattice_side))
                        .max(f64::MIN_POSITIVE),
            );
            for i in 0..3 {
                force[i] += markers_total[i];
                absorbed[i] += step.absorbed_by_obstacles[i] * scale;
            }
        }
        let inv = if steps > 0 { 1.0 / steps as f64 } else { 0.0 };
        for v in self
            .loads
            .force_n
            .iter_mut()
            .chain(self.loads.couple_n_m.iter_mut())
        {
            *v = v.map(|c| c * inv);
        }
        Ok(Coupling3Report {
            lattice_steps: steps,
            markers: owners.len(),
            no_slip_error: worst_slip,
            momentum_balance_error: worst_balance,
            force_n: force.map(|v| v * inv),
            absorbed_n: absorbed.map(|v| v * inv),
        })
    }
}
