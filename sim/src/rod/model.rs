//! The rod: discretised rest data (per element and per Voronoi region), state, loads and the
//! actuation hooks. Construction discretises a [`RodLayout`] into `elements` equal elements.

// Index loops over 3- and 6-component blocks read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use super::blocktri::{BlockTridiagonal, Vec6};
use super::math::{Mat3, Quat, Vec3, ZERO3, add, scale};
use super::params::{Clamp, RodLayout, RodParams};
use super::section::SectionProperties;
use super::state::RodState;
use crate::SimError;
use flowtank_seam::Loads;

/// A force and a moment (world components) [N], [N m].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Wrench {
    pub force_n: Vec3,
    pub moment_n_m: Vec3,
}

/// Per-element properties after discretisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ElementData {
    pub rest_length_m: f64,
    /// S = (κGA, κGA, EA) [N] (series average of the segments the element spans).
    pub shear_stiffness_n: Vec3,
    /// B of the element [N m²].
    pub bending_stiffness_n_m2: Vec3,
    /// J = ρ I l̂ [kg m²] (material, diagonal).
    pub rotary_inertia_kg_m2: Vec3,
    pub mass_kg: f64,
    /// Volume of water displaced by the element [m³] (hydrostatic buoyancy).
    pub displaced_volume_m3: f64,
    /// Net weight (gravity minus hydrostatic buoyancy) of the element [N] (world).
    pub net_weight_n: Vec3,
    /// Index of the segment containing the element midpoint.
    pub segment: usize,
}

/// Per-Voronoi-region data: region j couples element j−1 (the clamp frame when j = 0) and j.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct VoronoiData {
    pub rest_length_m: f64,
    /// B = (EI1, EI2, GJ) [N m²], series (harmonic) average of the two half elements.
    pub bending_stiffness_n_m2: Vec3,
}

/// Scratch memory of the solvers (no allocation per step).
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub positions: Vec<Vec3>,
    pub orientations: Vec<Quat>,
    pub rotations: Vec<Mat3>,
    pub node_force: Vec<Vec3>,
    pub element_torque: Vec<Vec3>,
    /// Orientation matrices, shear strains and relative rotations at the start of a step.
    pub rotations_start: Vec<Mat3>,
    pub shear_start: Vec<Vec3>,
    pub psi_start: Vec<Vec3>,
    pub step_translation: Vec<Vec3>,
    pub step_rotation: Vec<Vec3>,
    pub rhs: Vec<Vec6>,
    /// Active couple per Voronoi region (see [`Rod::voronoi_active_couple`]).
    pub active_couple: Vec<Vec3>,
    pub jacobian: BlockTridiagonal,
    /// Size of the last completed step, when the increments in `step_translation` /
    /// `step_rotation` belong to it (enables the extrapolating predictor).
    pub previous_step_s: Option<f64>,
    /// Couple [N m] (clamp material frame) that the rod's first Voronoi spring exerts on the clamp.
    pub clamp_couple_material: Vec3,
}

/// A discrete Cosserat rod clamped at node 0, free at node n.
#[derive(Debug, Clone)]
pub struct Rod {
    pub(crate) layout: RodLayout,
    pub(crate) params: RodParams,
    pub(crate) elements: Vec<ElementData>,
    pub(crate) voronoi: Vec<VoronoiData>,
    pub(crate) node_mass_kg: Vec<f64>,
    /// Rest shear/stretch σ̂ per element (material).
    pub(crate) rest_shear: Vec<Vec3>,
    /// Rest curvature κ̂ per Voronoi region [1/m] (material).
    pub(crate) rest_curvature: Vec<Vec3>,
    /// Active internal couple per element [N m] (material), see [`Rod::set_active_moment`].
    pub(crate) active_moment: Vec<Vec3>,
    pub(crate) state: RodState,
    pub(crate) loads: Loads,
    pub(crate) time_s: f64,
    pub(crate) clamp_reaction: Wrench,
    pub(crate) last_newton_iterations: usize,
    pub(crate) ws: Workspace,
}

impl Rod {
    /// Discretises `layout` and places the rod straight, at rest, along the clamp's d3.
    pub fn new(layout: RodLayout, params: RodParams) -> Result<Rod, SimError> {
        layout.validate()?;
        params.validate()?;
        let n = layout.elements;
        let total = layout.length_m();
        let dl = total / n as f64;
        // Segment boundaries in arc length.
        let mut bounds = Vec::with_capacity(layout.segments.len() + 1);
        bounds.push(0.0);
        for s in &layout.segments {
            let last = bounds.last().copied().unwrap_or(0.0);
            bounds.push(last + s.length_m);
        }
        let mut elements = Vec::with_capacity(n);
        for k in 0..n {
            let (s0, s1) = (k as f64 * dl, (k + 1) as f64 * dl);
            let mid = 0.5 * (s0 + s1);
            // Mass-like quantities average arithmetically over the overlap; stiffnesses add
            // in series (compliances average), the exact rule for springs in series.
            let mut mass = SectionProperties::EMPTY;
            let mut compliance_b = ZERO3;
            let mut compliance_s = ZERO3;
            let mut segment = 0;
            for (i, seg) in layout.segments.iter().enumerate() {
                let overlap = (s1.min(bounds[i + 1]) - s0.max(bounds[i])).max(0.0);
                if mid >= bounds[i] && mid <= bounds[i + 1] {
                    segment = i;
                }
                if overlap <= 0.0 {
                    continue;
                }
                let w = overlap / dl;
                let sec = &seg.section;
                mass.mass_per_length_kg_m += w * sec.mass_per_length_kg_m;
                mass.displaced_area_m2 += w * sec.displaced_area_m2;
                for a in 0..3 {
                    mass.mass_moment_per_length_kg_m[a] += w * sec.mass_moment_per_length_kg_m[a];
                    compliance_b[a] += w / sec.bending_stiffness_n_m2[a];
                    compliance_s[a] += w / sec.shear_stiffness_n[a];
                }
            }
            let b = [
                1.0 / compliance_b[0],
                1.0 / compliance_b[1],
                1.0 / compliance_b[2],
            ];
            let s = [
                1.0 / compliance_s[0],
                1.0 / compliance_s[1],
                1.0 / compliance_s[2],
            ];
            let mass_kg = mass.mass_per_length_kg_m * dl;
            let displaced_volume_m3 = mass.displaced_area_m2 * dl;
            let net = mass_kg - params.fluid_density_kg_m3 * displaced_volume_m3;
            elements.push(ElementData {
                displaced_volume_m3,
                rest_length_m: dl,
                shear_stiffness_n: s,
                bending_stiffness_n_m2: b,
                rotary_inertia_kg_m2: scale(mass.mass_moment_per_length_kg_m, dl),
                mass_kg,
                net_weight_n: scale(params.gravity_m_s2, net),
                segment,
            });
        }
        let mut voronoi = Vec::with_capacity(n);
        for j in 0..n {
            let e = &elements[j];
            let vd = if j == 0 {
                VoronoiData {
                    rest_length_m: 0.5 * e.rest_length_m,
                    bending_stiffness_n_m2: e.bending_stiffness_n_m2,
                }
            } else {
                let p = &elements[j - 1];
                let d = 0.5 * (p.rest_length_m + e.rest_length_m);
                let b = std::array::from_fn(|a| {
                    d / (0.5 * p.rest_length_m / p.bending_stiffness_n_m2[a]
                        + 0.5 * e.rest_length_m / e.bending_stiffness_n_m2[a])
                });
                VoronoiData {
                    rest_length_m: d,
                    bending_stiffness_n_m2: b,
                }
            };
            voronoi.push(vd);
        }
        let mut node_mass_kg = vec![0.0; n + 1];
        for (k, e) in elements.iter().enumerate() {
            node_mass_kg[k] += 0.5 * e.mass_kg;
            node_mass_kg[k + 1] += 0.5 * e.mass_kg;
        }
        let state = straight_state(&layout.clamp, n, dl);
        let ws = Workspace {
            positions: state.positions_m.clone(),
            orientations: state.orientations.clone(),
            rotations: vec![[[0.0; 3]; 3]; n],
            node_force: vec![ZERO3; n + 1],
            element_torque: vec![ZERO3; n],
            rotations_start: vec![[[0.0; 3]; 3]; n],
            shear_start: vec![ZERO3; n],
            psi_start: vec![ZERO3; n],
            step_translation: vec![ZERO3; n + 1],
            step_rotation: vec![ZERO3; n],
            rhs: vec![[0.0; 6]; n],
            active_couple: vec![ZERO3; n],
            jacobian: BlockTridiagonal::zeros(n),
            clamp_couple_material: ZERO3,
            previous_step_s: None,
        };
        Ok(Rod {
            layout,
            params,
            elements,
            voronoi,
            node_mass_kg,
            rest_shear: vec![ZERO3; n],
            rest_curvature: vec![ZERO3; n],
            active_moment: vec![ZERO3; n],
            state,
            loads: Loads::zeros(n),
            time_s: 0.0,
            clamp_reaction: Wrench::default(),
            last_newton_iterations: 0,
            ws,
        })
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.elements.len()
    }

    /// Bending/twist stiffness B = (EI1, EI2, GJ) of element `k` [N m²].
    pub fn element_bending_stiffness_n_m2(&self, k: usize) -> Option<Vec3> {
        self.elements.get(k).map(|e| e.bending_stiffness_n_m2)
    }

    /// Mass of element `k` [kg] and the water volume it displaces [m³].
    pub fn element_mass_and_volume(&self, k: usize) -> Option<(f64, f64)> {
        self.elements
            .get(k)
            .map(|e| (e.mass_kg, e.displaced_volume_m3))
    }

    /// Total rest length [m].
    pub fn length_m(&self) -> f64 {
        self.elements.iter().map(|e| e.rest_length_m).sum()
    }

    /// Rest length of an element [m].
    pub fn element_length_m(&self) -> f64 {
        self.elements.first().map_or(0.0, |e| e.rest_length_m)
    }

    pub fn layout(&self) -> &RodLayout {
        &self.layout
    }

    pub fn params(&self) -> &RodParams {
        &self.params
    }

    /// Changes environment/integrator settings (validated). Masses and weights are rebuilt
    /// when gravity or fluid density change.
    pub fn set_params(&mut self, params: RodParams) -> Result<(), SimError> {
        params.validate()?;
        self.params = params;
        for e in &mut self.elements {
            let net = e.mass_kg - params.fluid_density_kg_m3 * e.displaced_volume_m3;
            e.net_weight_n = scale(params.gravity_m_s2, net);
        }
        Ok(())
    }

    pub fn state(&self) -> &RodState {
        &self.state
    }

    /// Replaces the state (e.g. a restart or a prescribed initial shape). Node 0 must stay at
    /// the clamp: it is reset there.
    pub fn set_state(&mut self, state: RodState) -> Result<(), SimError> {
        let n = self.element_count();
        if state.positions_m.len() != n + 1
            || state.velocities_m_s.len() != n + 1
            || state.orientations.len() != n
            || state.angular_velocities_rad_s.len() != n
        {
            return Err(SimError::invalid(
                "state (lengths)",
                state.positions_m.len() as f64,
                "n + 1 nodes and n elements",
            ));
        }
        if !state.is_finite() {
            return Err(SimError::invalid("state", f64::NAN, "finite"));
        }
        self.state = state;
        self.ws.previous_step_s = None;
        self.state.positions_m[0] = self.layout.clamp.position_m;
        self.state.velocities_m_s[0] = ZERO3;
        for q in &mut self.state.orientations {
            *q = q.normalized();
        }
        Ok(())
    }

    /// Simulated time [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The external loads the rod applies during its next step (read-only view).
    pub fn loads(&self) -> &Loads {
        &self.loads
    }

    /// The load hook: a flow model fills these world-frame nodal forces and element couples
    /// before each step.
    pub fn loads_mut(&mut self) -> &mut Loads {
        &mut self.loads
    }

    /// Lumped node masses [kg] (node 0 is carried by the clamp).
    pub fn node_masses_kg(&self) -> &[f64] {
        &self.node_mass_kg
    }

    /// Arc length of node `i` in the rest configuration [m].
    pub fn node_arc_length_m(&self, i: usize) -> f64 {
        i as f64 * self.element_length_m()
    }

    /// Index range of the elements whose midpoint lies in the segment named `name`.
    pub fn segment_elements(&self, name: &str) -> Option<std::ops::Range<usize>> {
        let idx = self.layout.segments.iter().position(|s| s.name == name)?;
        let first = self.elements.iter().position(|e| e.segment == idx)?;
        let count = self.elements.iter().filter(|e| e.segment == idx).count();
        Some(first..first + count)
    }

    /// Rest-arc-length interval [s0, s1] of the segment named `name` [m].
    pub fn segment_span_m(&self, name: &str) -> Option<(f64, f64)> {
        let mut s = 0.0;
        for seg in &self.layout.segments {
            if seg.name == name {
                return Some((s, s + seg.length_m));
            }
            s += seg.length_m;
        }
        None
    }

    /// Sets the active internal couple of element `k` [N m] (material components): the
    /// constitutive couple becomes m = B(κ − κ̂) − m_active, so in the absence of loads the
    /// element bends to κ = κ̂ + B⁻¹ m_active (an actuator bonded along the element, e.g. a
    /// pressurised chamber, acts as a distributed internal moment; equal and opposite
    /// couples at the ends of an actuated span, like PyElastica's MuscleTorques).
    pub fn set_active_moment(
        &mut self,
        element: usize,
        moment_material_n_m: Vec3,
    ) -> Result<(), SimError> {
        let n = self.element_count();
        if element >= n {
            return Err(SimError::invalid(
                "active moment element",
                element as f64,
                "< number of elements",
            ));
        }
        if !moment_material_n_m.iter().all(|m| m.is_finite()) {
            return Err(SimError::invalid("active moment", f64::NAN, "finite"));
        }
        self.active_moment[element] = moment_material_n_m;
        Ok(())
    }

    /// Active lateral bending moment (about d2, the foil's soft axis) of element `k` [N m]; a
    /// positive moment turns the directors positively about d2 along the arc, so the tail moves
    /// toward +d1 (d2 × d3 = d1); [`Rod::lateral_bending_angle_rad`] has the same sign.
    pub fn set_active_lateral_moment(
        &mut self,
        element: usize,
        moment_n_m: f64,
    ) -> Result<(), SimError> {
        let mut m = self.active_moment.get(element).copied().unwrap_or(ZERO3);
        m[1] = moment_n_m;
        self.set_active_moment(element, m)
    }

    /// Active couple of Voronoi region j [N m] (material): the element active moments are
    /// turned into the free rotation they would produce over their half elements,
    /// Δψ = ½ l̂_a B_a⁻¹ m_a + ½ l̂_b B_b⁻¹ m_b, and back into a couple with the region's series
    /// stiffness, B_j Δψ / D̂_j. For uniform B this is the plain average ½(m_a + m_b); across a
    /// stiffness step it keeps the total free rotation Σ l̂_k B_k⁻¹ m_k exact.
    pub(crate) fn voronoi_active_couple(&self, j: usize) -> Vec3 {
        let half_rotation = |k: usize| {
            let e = &self.elements[k];
            let m = self.active_moment[k];
            std::array::from_fn::<f64, 3, _>(|a| {
                0.5 * e.rest_length_m * m[a] / e.bending_stiffness_n_m2[a]
            })
        };
        let mut psi = half_rotation(j);
        if j > 0 {
            psi = add(psi, half_rotation(j - 1));
        }
        let vd = &self.voronoi[j];
        std::array::from_fn(|a| vd.bending_stiffness_n_m2[a] * psi[a] / vd.rest_length_m)
    }

    /// Active moments per element [N m] (material).
    pub fn active_moments(&self) -> &[Vec3] {
        &self.active_moment
    }

    /// Sets the rest curvature κ̂ of Voronoi region j [1/m] (region j joins element j−1, or the
    /// clamp for j = 0, to element j): an alternative actuation hook.
    pub fn set_rest_curvature(
        &mut self,
        voronoi: usize,
        curvature_per_m: Vec3,
    ) -> Result<(), SimError> {
        if voronoi >= self.element_count() {
            return Err(SimError::invalid(
                "rest curvature region",
                voronoi as f64,
                "< number of elements",
            ));
        }
        if !curvature_per_m.iter().all(|m| m.is_finite()) {
            return Err(SimError::invalid("rest curvature", f64::NAN, "finite"));
        }
        self.rest_curvature[voronoi] = curvature_per_m;
        Ok(())
    }

    /// Wrench [N, N m] that the clamp exerts on the rod at the clamp point (world), from the
    /// last step or static solve. The F/T sensor on the mast reads its negative
    /// ([`Rod::mast_load`]).
    pub fn clamp_reaction(&self) -> Wrench {
        self.clamp_reaction
    }

    /// Load the rod transmits to the mast at the clamp (what an F/T sensor there measures).
    pub fn mast_load(&self) -> Wrench {
        Wrench {
            force_n: scale(self.clamp_reaction.force_n, -1.0),
            moment_n_m: scale(self.clamp_reaction.moment_n_m, -1.0),
        }
    }

    /// Newton iterations of the last step or static solve.
    pub fn last_newton_iterations(&self) -> usize {
        self.last_newton_iterations
    }

    /// Position of the free end [m] (world).
    pub fn tip_position_m(&self) -> Vec3 {
        self.state
            .positions_m
            .last()
            .copied()
            .unwrap_or(self.layout.clamp.position_m)
    }

    /// Displacement of the free end from its straight rest position [m] (world).
    pub fn tip_displacement_m(&self) -> Vec3 {
        let d3 = column(&self.layout.clamp.orientation.to_matrix(), 2);
        let rest = add(self.layout.clamp.position_m, scale(d3, self.length_m()));
        super::math::sub(self.tip_position_m(), rest)
    }

    pub(crate) fn clamp(&self) -> &Clamp {
        &self.layout.clamp
    }
}

/// Column `j` of a matrix (a director when the matrix is an orientation).
#[inline]
pub fn column(m: &Mat3, j: usize) -> Vec3 {
    [m[0][j], m[1][j], m[2][j]]
}

fn straight_state(clamp: &Clamp, n: usize, dl: f64) -> RodState {
    let d3 = column(&clamp.orientation.to_matrix(), 2);
    RodState {
        positions_m: (0..=n)
            .map(|i| add(clamp.position_m, scale(d3, i as f64 * dl)))
            .collect(),
        velocities_m_s: vec![ZERO3; n + 1],
        orientations: vec![clamp.orientation; n],
        angular_velocities_rad_s: vec![ZERO3; n],
    }
}
