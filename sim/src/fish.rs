//! The body of the paper's soft robotic fish as a Cosserat rod (the speed benchmark is in `crate::bench`).
//!
//! Layout from the clamp (mast) to the tail, rest arc length s:
//! front cuff (ABS, rigid, clamped to the mast) | active section (backbone foil + two Dragon
//! Skin 20 chambers, 10 cm) | tail cuff (TPU A95) | caudal fin (TPU A95 plate). The paper gives
//! the foil (0.52 mm, E = 1240 MPa, EI = 9.9e-4 N m²), the 10 cm x 2 cm chambers, the 13 cm fin
//! extension and the overall length ≈ 0.23 m; every other number below is a documented
//! default that a scenario can override and a calibration can fit.
//!
//! Axes: the rod leaves the clamp along world +x, d1 = +y is lateral (the swimming direction
//! of the tail), d2 = +z is vertical (the foil's width), gravity is −z.

use serde::{Deserialize, Serialize};

use crate::SimError;
use crate::rod::section::positive;
use crate::rod::{Clamp, Material, Rod, RodLayout, RodParams, RodSegment, SectionProperties};

/// Segment names used in the layout (and by [`Rod::segment_span_m`]).
pub const FRONT_CUFF: &str = "front_cuff";
pub const ACTIVE: &str = "active";
pub const TAIL_CUFF: &str = "tail_cuff";
pub const FIN: &str = "fin";

/// Every parameter of the fish body, SI units, with the source of each default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FishBodyParams {
    /// Number of rod elements over the whole body.
    pub elements: usize,

    /// Backbone foil thickness (paper: 0.52 mm shim stock).
    pub foil_thickness_m: f64,
    /// Backbone foil Young's modulus (paper: 1240 MPa).
    pub foil_youngs_modulus_pa: f64,
    /// Backbone foil flexural stiffness (paper: 9.9e-4 N m²); with E and t it fixes the foil
    /// width w = 12 EI / (E t³) = 68.1 mm (the body height).
    pub foil_flexural_stiffness_n_m2: f64,
    /// Foil density: polyester (PET) shim stock, 1380 kg/m³ (typical PET datasheet value,
    /// as in docs/rod.md §2).
    pub foil_density_kg_m3: f64,
    /// Foil Poisson ratio: PET ≈ 0.38.
    pub foil_poisson_ratio: f64,

    /// Active section length (paper: the 10 cm actuators).
    pub active_length_m: f64,
    /// Chamber height along the body's vertical (paper: 2 cm).
    pub chamber_height_m: f64,
    /// Chamber outer depth normal to the foil (lateral), per side: 6 mm, a reasoned value for
    /// a cast 2 cm-high chamber (not given in the paper).
    pub chamber_depth_m: f64,
    /// Chamber wall thickness: 1.5 mm, typical for cast Dragon Skin actuators (reasoned).
    pub chamber_wall_m: f64,
    /// Dragon Skin 20 small-strain modulus: Smooth-On gives a 100 % modulus of 0.34 MPa; for a
    /// neo-Hookean solid σ(λ=2) = G(λ − λ⁻²) = 1.75 G ⇒ G = 0.194 MPa, E = 3G = 0.58 MPa.
    pub silicone_youngs_modulus_pa: f64,
    /// Dragon Skin 20 density: specific gravity 1.08 (Smooth-On technical bulletin).
    pub silicone_density_kg_m3: f64,
    /// Nearly incompressible elastomer (must stay below 0.5): 0.49.
    pub silicone_poisson_ratio: f64,

    /// Front cuff length along the body: 10 mm (reasoned; the sensor end rests on it).
    pub front_cuff_length_m: f64,
    /// Front cuff lateral thickness: 12 mm solid ABS block (reasoned).
    pub front_cuff_thickness_m: f64,
    /// ABS Young's modulus: 2.0 GPa (typical FDM ABS datasheets 1.8–2.3 GPa).
    pub abs_youngs_modulus_pa: f64,
    /// ABS density: 1040 kg/m³ (solid; infill would lower it, calibrate with the cuff mass).
    pub abs_density_kg_m3: f64,
    /// ABS Poisson ratio: 0.35.
    pub abs_poisson_ratio: f64,

    /// Tail cuff length: 20 mm (reasoned), holds the foil end and the fin root.
    pub tail_cuff_length_m: f64,
    /// Tail cuff lateral thickness: 8 mm (reasoned).
    pub tail_cuff_thickness_m: f64,
    /// Caudal fin length beyond the tail cuff: 0.10 m, so the body is 0.01 + 0.10 + 0.02 +
    /// 0.10 = 0.23 m, the paper's overall length (the paper's 13 cm fin extension is counted
    /// from the end of the actuators and includes the tail cuff and the fin root).
    pub fin_length_m: f64,
    /// Fin plate thickness: 1.5 mm printed TPU (reasoned; fit to the fin's bending test).
    pub fin_thickness_m: f64,
    /// Mean fin height (span) of the truncated fin: 60 mm (reasoned from the photos in
    /// Sprumont et al. 2024; a heterocercal fin would enter through the loads).
    pub fin_height_m: f64,
    /// TPU A95 Young's modulus: 26 MPa (Ultimaker TPU 95A technical data sheet).
    pub tpu_youngs_modulus_pa: f64,
    /// TPU A95 density: 1220 kg/m³ (same data sheet).
    pub tpu_density_kg_m3: f64,
    /// TPU Poisson ratio: 0.45.
    pub tpu_poisson_ratio: f64,

    /// Density of water (tank at ~20 °C): 998 kg/m³.
    pub water_density_kg_m3: f64,
    /// Gravitational acceleration (−z): 9.81 m/s².
    pub gravity_m_s2: f64,
    /// Kelvin–Voigt damping time: 5 ms, i.e. a damping ratio ζ = ωτ/2 ≈ 0.03 for a 2 Hz
    /// bending mode, typical of silicone/TPU structures; to be fitted to a ring-down.
    pub damping_time_s: f64,
    /// Body (rod) time step: 2 ms. The controller and the pneumatics still run at 1 ms; the rod
    /// steps every second tick under the mean chamber moment (`cosim::PlantSchedule`). Against
    /// a 0.25 ms reference over 5 s of flapping in the reduced-order flow, the bending angle's
    /// RMS error is 0.25 % at 0.5 ms, 0.75 % at 1 ms, 1.2 % at 2 ms and 2.1 % at 4 ms of its RMS
    /// value, while the body runs ~31x real time at 1 ms and ~55x at 2 ms on one core; set
    /// 1e-3 or less where that last percent matters more than speed.
    pub time_step_s: f64,
    /// Implicitness α: 0.55 adds a little numerical dissipation to the stiff stretch/shear
    /// modes (their amplification factor tends to −(1−α)/α = −0.82 instead of −1) at a cost
    /// of ~(α − ½) ω Δt ≈ 6e-4 extra damping ratio on the 2 Hz mode.
    pub implicitness: f64,
    /// Newton tolerance: corrections below 1e-6 × body length (0.23 µm) and 1e-6 rad, three
    /// orders of magnitude below the time-discretisation error of the bending angle at the
    /// default step (~3e-3 rad) and far below what the bend sensor resolves.
    pub newton_tolerance: f64,
    /// Carry the strip added mass of the surrounding water (rho pi h^2 / 4 per unit length,
    /// Lighthill's m_a for local height h) as body inertia, so that a reduced-order flow model
    /// couples it implicitly. The co-simulation sets this when the flow model asks for it; the
    /// added mass of a body 36 times heavier in water than in air cannot be coupled explicitly.
    /// The entrained water has no weight (its buoyancy is added with it) and no stiffness.
    pub hydrodynamic_added_mass: bool,
    /// Multiple of the strip added mass the body carries when `hydrodynamic_added_mass` is
    /// set: 1 for the reduced-order model (its reactive force is Lighthill's with that mass);
    /// the lattice-Boltzmann coupling sets its `flow.immersed.added_mass_factor` here (the
    /// body's share of the explicit coupling's stabilisation, `fsi::coupling::rod`).
    pub hydrodynamic_added_mass_factor: f64,
    /// The caudal fin's planform for a flow model that resolves the body's surface (the 3D
    /// tank, issue 20): its lobes must fit the fin's length along the body
    /// ([`crate::fish_sections`]). `None`: a rectangular fin of `fin_height_m` centred on the
    /// axis. The 2D tank's strips and the reduced-order flow see `fin_height_m` either way.
    pub fin_planform: Option<crate::fin_planform::FinPlanform>,
    /// Thickness of water the body's sheets carry in pitch when `hydrodynamic_added_mass` is
    /// set [m]: a diffuse immersed boundary drags the water within its kernel's width along a
    /// sheet moving in its own plane, so a tall sheet pitching about the lateral axis turns
    /// about `rho e h^3 / 12` per length of water, tens of times its own inertia (the 3D tank
    /// sets `e` to its kernel's width, 4 cells; a fin whose lobe reaches 8 cm below the axis
    /// diverged axially within 30 ms without it). 0: none (every other flow model).
    pub hydrodynamic_pitch_entrainment_m: f64,
}

impl Default for FishBodyParams {
    fn default() -> Self {
        FishBodyParams {
            elements: 50,
            foil_thickness_m: 0.52e-3,
            foil_youngs_modulus_pa: 1.24e9,
            foil_flexural_stiffness_n_m2: 9.9e-4,
            foil_density_kg_m3: 1380.0,
            foil_poisson_ratio: 0.38,
            active_length_m: 0.10,
            chamber_height_m: 0.02,
            chamber_depth_m: 0.006,
            chamber_wall_m: 0.0015,
            silicone_youngs_modulus_pa: 0.58e6,
            silicone_density_kg_m3: 1080.0,
            silicone_poisson_ratio: 0.49,
            front_cuff_length_m: 0.01,
            front_cuff_thickness_m: 0.012,
            abs_youngs_modulus_pa: 2.0e9,
            abs_density_kg_m3: 1040.0,
            abs_poisson_ratio: 0.35,
            tail_cuff_length_m: 0.02,
            tail_cuff_thickness_m: 0.008,
            fin_length_m: 0.10,
            fin_thickness_m: 1.5e-3,
            fin_height_m: 0.06,
            tpu_youngs_modulus_pa: 26e6,
            tpu_density_kg_m3: 1220.0,
            tpu_poisson_ratio: 0.45,
            water_density_kg_m3: 998.0,
            gravity_m_s2: 9.81,
            damping_time_s: 5e-3,
            time_step_s: 2e-3,
            implicitness: 0.55,
            newton_tolerance: 1e-6,
            hydrodynamic_added_mass: false,
            hydrodynamic_added_mass_factor: 1.0,
            fin_planform: None,
            hydrodynamic_pitch_entrainment_m: 0.0,
        }
    }
}

impl FishBodyParams {
    /// Foil width implied by the paper's EI, E and t [m].
    pub fn foil_width_m(&self) -> f64 {
        12.0 * self.foil_flexural_stiffness_n_m2
            / (self.foil_youngs_modulus_pa * self.foil_thickness_m.powi(3))
    }

    /// Checks every field; the error names the field.
    pub fn validate(&self) -> Result<(), SimError> {
        let positives = [
            ("foil_thickness_m", self.foil_thickness_m),
            ("foil_youngs_modulus_pa", self.foil_youngs_modulus_pa),
            (
                "foil_flexural_stiffness_n_m2",
                self.foil_flexural_stiffness_n_m2,
            ),
            ("foil_density_kg_m3", self.foil_density_kg_m3),
            ("active_length_m", self.active_length_m),
            ("chamber_height_m", self.chamber_height_m),
            ("chamber_depth_m", self.chamber_depth_m),
            ("chamber_wall_m", self.chamber_wall_m),
            (
                "silicone_youngs_modulus_pa",
                self.silicone_youngs_modulus_pa,
            ),
            ("silicone_density_kg_m3", self.silicone_density_kg_m3),
            ("front_cuff_length_m", self.front_cuff_length_m),
            ("front_cuff_thickness_m", self.front_cuff_thickness_m),
            ("abs_youngs_modulus_pa", self.abs_youngs_modulus_pa),
            ("abs_density_kg_m3", self.abs_density_kg_m3),
            ("tail_cuff_length_m", self.tail_cuff_length_m),
            ("tail_cuff_thickness_m", self.tail_cuff_thickness_m),
            ("fin_length_m", self.fin_length_m),
            ("fin_thickness_m", self.fin_thickness_m),
            ("fin_height_m", self.fin_height_m),
            ("tpu_youngs_modulus_pa", self.tpu_youngs_modulus_pa),
            ("tpu_density_kg_m3", self.tpu_density_kg_m3),
            ("time_step_s", self.time_step_s),
            ("newton_tolerance", self.newton_tolerance),
            (
                "hydrodynamic_added_mass_factor",
                self.hydrodynamic_added_mass_factor,
            ),
        ];
        for (name, v) in positives {
            positive(name, v)?;
        }
        for (name, v) in [
            ("foil_poisson_ratio", self.foil_poisson_ratio),
            ("silicone_poisson_ratio", self.silicone_poisson_ratio),
            ("abs_poisson_ratio", self.abs_poisson_ratio),
            ("tpu_poisson_ratio", self.tpu_poisson_ratio),
        ] {
            if !(v.is_finite() && v > -1.0 && v < 0.5) {
                return Err(SimError::invalid(name, v, "in (-1, 0.5)"));
            }
        }
        for (name, v) in [
            ("water_density_kg_m3", self.water_density_kg_m3),
            ("gravity_m_s2", self.gravity_m_s2),
            ("damping_time_s", self.damping_time_s),
            (
                "hydrodynamic_pitch_entrainment_m",
                self.hydrodynamic_pitch_entrainment_m,
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::invalid(name, v, "finite and >= 0"));
            }
        }
        if 2.0 * self.chamber_wall_m >= self.chamber_depth_m.min(self.chamber_height_m) {
            return Err(SimError::invalid(
                "chamber_wall_m",
                self.chamber_wall_m,
                "less than half the chamber depth and height",
            ));
        }
        if self.chamber_height_m > self.foil_width_m() {
            return Err(SimError::invalid(
                "chamber_height_m",
                self.chamber_height_m,
                "at most the foil width 12 EI / (E t³)",
            ));
        }
        if self.elements < 4 {
            return Err(SimError::invalid(
                "elements",
                self.elements as f64,
                "at least 4",
            ));
        }
        if !(self.implicitness.is_finite() && (0.5..=1.0).contains(&self.implicitness)) {
            return Err(SimError::invalid(
                "implicitness",
                self.implicitness,
                "in [0.5, 1]",
            ));
        }
        Ok(())
    }

    /// Sections of the four segments (front cuff, active, tail cuff, fin).
    pub fn sections(&self) -> [SectionProperties; 4] {
        let foil_mat = Material {
            youngs_modulus_pa: self.foil_youngs_modulus_pa,
            poisson_ratio: self.foil_poisson_ratio,
            density_kg_m3: self.foil_density_kg_m3,
        };
        let silicone = Material {
            youngs_modulus_pa: self.silicone_youngs_modulus_pa,
            poisson_ratio: self.silicone_poisson_ratio,
            density_kg_m3: self.silicone_density_kg_m3,
        };
        let abs = Material {
            youngs_modulus_pa: self.abs_youngs_modulus_pa,
            poisson_ratio: self.abs_poisson_ratio,
            density_kg_m3: self.abs_density_kg_m3,
        };
        let tpu = Material {
            youngs_modulus_pa: self.tpu_youngs_modulus_pa,
            poisson_ratio: self.tpu_poisson_ratio,
            density_kg_m3: self.tpu_density_kg_m3,
        };
        let w = self.foil_width_m();
        let t = self.foil_thickness_m;
        let foil = SectionProperties::rectangle(&foil_mat, t, w, 0.0);
        // Two chambers bonded on either face of the foil: hollow boxes centred at ±(t + depth)/2.
        let offset = 0.5 * (t + self.chamber_depth_m);
        let chamber = |sign: f64| {
            SectionProperties::hollow_box(
                &silicone,
                self.chamber_depth_m,
                self.chamber_height_m,
                self.chamber_wall_m,
                sign * offset,
            )
        };
        let active = foil.plus(&chamber(1.0)).plus(&chamber(-1.0));
        // Cuffs: solid blocks as tall as the foil, the foil running through them.
        let front = SectionProperties::rectangle(&abs, self.front_cuff_thickness_m, w, 0.0);
        let tail = SectionProperties::rectangle(&tpu, self.tail_cuff_thickness_m, w, 0.0);
        let fin = SectionProperties::rectangle(&tpu, self.fin_thickness_m, self.fin_height_m, 0.0);
        if self.hydrodynamic_added_mass {
            let water = |height: f64| self.entrained_water_section(height);
            [
                front.plus(&water(w)),
                active.plus(&water(w)),
                tail.plus(&water(w)),
                fin.plus(&self.fin_water()),
            ]
        } else {
            [front, active, tail, fin]
        }
    }

    /// The water a flat strip of height `height_m` entrains when it moves broadside: mass
    /// m_a = rho pi h^2 / 4 per unit length (the added mass of a flat plate, Lighthill 1960),
    /// rotary inertia rho pi h^4 / 128 about the tangent (the plate's added moment of inertia in
    /// roll, Newman 1977 Table 4.2), `rho e h^3 / 12` in pitch for the entrainment thickness `e`
    /// ([`Self::hydrodynamic_pitch_entrainment_m`]), none in yaw, no stiffness, and a displaced
    /// volume m_a / rho so that its weight and buoyancy cancel. The rod's mass is isotropic, so
    /// this inertia also acts along the tangent and the vertical, where the clamped,
    /// inextensible, vertically stiff body barely moves.
    pub fn entrained_water_section(&self, height_m: f64) -> SectionProperties {
        let rho = self.water_density_kg_m3;
        let mass = rho * std::f64::consts::PI * height_m * height_m / 4.0
            * self.hydrodynamic_added_mass_factor;
        SectionProperties {
            mass_per_length_kg_m: mass,
            displaced_area_m2: mass / rho,
            mass_moment_per_length_kg_m: [
                rho * self.hydrodynamic_pitch_entrainment_m * height_m.powi(3) / 12.0,
                0.0,
                rho * std::f64::consts::PI * height_m.powi(4) / 128.0,
            ],
            bending_stiffness_n_m2: [0.0; 3],
            shear_stiffness_n: [0.0; 3],
        }
    }

    /// The fin's entrained water as a section: [`Self::entrained_water_section`] of the
    /// fin's strip height, with the roll inertia of its planform where it has one
    /// ([`Self::fin_entrained_water`]).
    fn fin_water(&self) -> SectionProperties {
        let fin = self.fin_entrained_water();
        let mut s = self.entrained_water_section(fin.strip_height_m);
        s.mass_moment_per_length_kg_m[0] = fin.pitch_inertia_kg_m;
        s.mass_moment_per_length_kg_m[2] = fin.roll_inertia_kg_m;
        s
    }

    /// The rod layout of the body, clamped at the front cuff (the mast).
    pub fn layout(&self) -> Result<RodLayout, SimError> {
        self.validate()?;
        let [front, active, tail, fin] = self.sections();
        Ok(RodLayout {
            segments: vec![
                RodSegment {
                    name: FRONT_CUFF.into(),
                    length_m: self.front_cuff_length_m,
                    section: front,
                },
                RodSegment {
                    name: ACTIVE.into(),
                    length_m: self.active_length_m,
                    section: active,
                },
                RodSegment {
                    name: TAIL_CUFF.into(),
                    length_m: self.tail_cuff_length_m,
                    section: tail,
                },
                RodSegment {
                    name: FIN.into(),
                    length_m: self.fin_length_m,
                    section: fin,
                },
            ],
            elements: self.elements,
            clamp: Clamp::default(),
        })
    }

    /// Environment and integrator settings of the body rod.
    pub fn rod_params(&self) -> RodParams {
        RodParams {
            gravity_m_s2: [0.0, 0.0, -self.gravity_m_s2],
            fluid_density_kg_m3: self.water_density_kg_m3,
            damping_time_s: self.damping_time_s,
            time_step_s: self.time_step_s,
            implicitness: self.implicitness,
            newton_tolerance: self.newton_tolerance,
            newton_max_iterations: 25,
        }
    }
}

/// The assembled fish body: the rod plus the actuated span.
#[derive(Debug, Clone)]
pub struct FishBody {
    params: FishBodyParams,
    rod: Rod,
    /// Fraction of each element inside the active section (0..1).
    active_fraction: Vec<f64>,
    active_moment_n_m: f64,
}

impl FishBody {
    /// Builds the body (straight, at rest, clamped at the front cuff).
    pub fn new(params: FishBodyParams) -> Result<FishBody, SimError> {
        let rod = Rod::new(params.layout()?, params.rod_params())?;
        let (a0, a1) = (
            params.front_cuff_length_m,
            params.front_cuff_length_m + params.active_length_m,
        );
        let dl = rod.element_length_m();
        let active_fraction = (0..rod.element_count())
            .map(|k| {
                let (s0, s1) = (k as f64 * dl, (k + 1) as f64 * dl);
                ((s1.min(a1) - s0.max(a0)).max(0.0) / dl).min(1.0)
            })
            .collect();
        Ok(FishBody {
            params,
            rod,
            active_fraction,
            active_moment_n_m: 0.0,
        })
    }

    pub fn params(&self) -> &FishBodyParams {
        &self.params
    }

    pub fn rod(&self) -> &Rod {
        &self.rod
    }

    /// The rod, e.g. to fill its loads ([`Rod::loads_mut`]) from a flow model.
    pub fn rod_mut(&mut self) -> &mut Rod {
        &mut self.rod
    }

    /// Lateral bending stiffness of the active section (foil + chambers) [N m²].
    pub fn active_lateral_stiffness_n_m2(&self) -> f64 {
        self.params.sections()[1].bending_stiffness_n_m2[1]
    }

    /// Active moment that bends the unloaded active section statically by `angle_rad`
    /// (M = θ EI / L) [N m].
    pub fn moment_for_bending_angle_n_m(&self, angle_rad: f64) -> f64 {
        angle_rad * self.active_lateral_stiffness_n_m2() / self.params.active_length_m
    }

    /// Sets the net active lateral bending moment of the chambers [N m] (positive bends the
    /// tail toward +y). The chamber-pressure model maps the two chamber pressures to this
    /// moment; it is distributed uniformly over the active section.
    pub fn set_active_moment(&mut self, moment_n_m: f64) -> Result<(), SimError> {
        if !moment_n_m.is_finite() {
            return Err(SimError::invalid("active moment", moment_n_m, "finite"));
        }
        self.active_moment_n_m = moment_n_m;
        // An element only partly inside the active span gets the moment that produces the
        // same free rotation as its active part would: f l̂ M / EI_active = l̂ m_k / B_k. (A plain
        // f M would lose a factor of f on the stiffer mixed elements at the span ends.)
        let ei_active = self.active_lateral_stiffness_n_m2();
        for k in 0..self.active_fraction.len() {
            let f = self.active_fraction[k];
            let b_k = self
                .rod
                .element_bending_stiffness_n_m2(k)
                .map_or(ei_active, |b| b[1]);
            self.rod
                .set_active_lateral_moment(k, f * moment_n_m * b_k / ei_active)?;
        }
        Ok(())
    }

    pub fn active_moment_n_m(&self) -> f64 {
        self.active_moment_n_m
    }

    /// Arc lengths of the bend sensor's two ends: the middles of the front and tail cuffs
    /// (the paper's sensor "rests above the front and tail cuffs") [m].
    pub fn bend_sensor_span_m(&self) -> (f64, f64) {
        let p = &self.params;
        (
            0.5 * p.front_cuff_length_m,
            p.front_cuff_length_m + p.active_length_m + 0.5 * p.tail_cuff_length_m,
        )
    }

    /// Signed lateral bending angle over the bend sensor's span [rad].
    pub fn bend_sensor_angle_rad(&self) -> Result<f64, SimError> {
        let (s0, s1) = self.bend_sensor_span_m();
        self.rod.lateral_bending_angle_rad(s0, s1)
    }

    /// One body step of `time_step_s`.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.rod.step()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Square-wave valve command (+1 / −1 at `frequency_hz`) through a first-order chamber fill lag
    /// of time constant `fill_time_s`: the shape of the moment the alternating valves produce,
    /// until the pneumatic model drives the moment.
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct SquareWaveActuation {
        amplitude_n_m: f64,
        frequency_hz: f64,
        fill_time_s: f64,
        level: f64,
    }

    impl SquareWaveActuation {
        fn new(amplitude_n_m: f64, frequency_hz: f64, fill_time_s: f64) -> Self {
            SquareWaveActuation {
                amplitude_n_m,
                frequency_hz,
                fill_time_s,
                level: 0.0,
            }
        }

        /// Advances the lag over [t, t + dt] (exact for a held command) and returns the moment.
        fn advance(&mut self, t_s: f64, dt_s: f64) -> f64 {
            let phase = (t_s * self.frequency_hz).fract();
            let command = if phase < 0.5 { 1.0 } else { -1.0 };
            let decay = (-dt_s / self.fill_time_s).exp();
            self.level = command + (self.level - command) * decay;
            self.amplitude_n_m * self.level
        }
    }

    #[test]
    fn default_body_matches_the_papers_dimensions() {
        let p = FishBodyParams::default();
        let fish = FishBody::new(p.clone()).expect("valid defaults");
        assert!((fish.rod().length_m() - 0.23).abs() < 1e-12);
        assert!((p.foil_width_m() - 0.0681).abs() < 1e-4);
        assert_eq!(fish.rod().element_count(), 50);
        // The foil's lateral EI is the paper's; the chambers add to it.
        let [_, active, _, _] = p.sections();
        assert!(active.bending_stiffness_n_m2[1] > 9.9e-4);
        // The active fractions integrate to the active length.
        let total: f64 = fish.active_fraction.iter().sum::<f64>() * fish.rod().element_length_m();
        assert!((total - 0.10).abs() < 1e-12);
    }

    #[test]
    fn invalid_parameters_name_the_field() {
        let p = FishBodyParams {
            tpu_youngs_modulus_pa: -1.0,
            ..FishBodyParams::default()
        };
        match FishBody::new(p) {
            Err(SimError::InvalidParameter { name, .. }) => {
                assert_eq!(name, "tpu_youngs_modulus_pa")
            }
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
        let p = FishBodyParams {
            silicone_poisson_ratio: 0.5,
            ..FishBodyParams::default()
        };
        assert!(matches!(
            FishBody::new(p),
            Err(SimError::InvalidParameter { .. })
        ));
    }

    #[test]
    fn static_active_moment_bends_the_active_section_by_the_beam_theory_angle() {
        // No gravity or water, no damping needed: statics only.
        let p = FishBodyParams {
            gravity_m_s2: 0.0,
            water_density_kg_m3: 0.0,
            ..FishBodyParams::default()
        };
        let mut fish = FishBody::new(p.clone()).expect("valid");
        let target = 0.3;
        let m = fish.moment_for_bending_angle_n_m(target);
        fish.set_active_moment(m).expect("finite");
        fish.rod_mut().solve_static(2).expect("converges");
        // Whole body and bend-sensor span (cuff middle to cuff middle) both see the full
        // rotation θ = M L / EI of the active section.
        let angle = fish
            .rod()
            .lateral_bending_angle_rad(0.0, 0.23)
            .expect("in range");
        let sensor = fish.bend_sensor_angle_rad().expect("in range");
        eprintln!("{angle} {sensor}");
        assert!((angle - target).abs() < 0.01 * target, "{angle}");
        assert!((sensor - target).abs() < 0.01 * target, "{sensor}");
        // The free end carries no load: the clamp reaction moment is zero, the tail is straight.
        assert!(fish.rod().clamp_reaction().moment_n_m[2].abs() < 1e-9);
        let tail = fish
            .rod()
            .lateral_bending_angle_rad(0.14, 0.23)
            .expect("in range");
        assert!(tail.abs() < 1e-6);
    }

    #[test]
    fn body_steps_stably_at_one_millisecond_under_square_wave_actuation() {
        let params = FishBodyParams {
            time_step_s: 1e-3,
            ..FishBodyParams::default()
        };
        let mut fish = FishBody::new(params).expect("valid");
        let dt = fish.params().time_step_s;
        let mut drive = SquareWaveActuation::new(fish.moment_for_bending_angle_n_m(0.5), 1.2, 0.05);
        let mut peak: f64 = 0.0;
        for i in 0..1000 {
            let m = drive.advance(i as f64 * dt, dt);
            fish.set_active_moment(m).expect("finite");
            fish.step().expect("stable step");
            peak = peak.max(fish.bend_sensor_angle_rad().expect("in range").abs());
        }
        // In air (no flow model yet) the square wave rings the body up beyond the 0.5 rad static
        // amplitude; what matters here is a stable, bounded, converged response.
        assert!(peak > 0.3 && peak < 2.0, "peak bending {peak}");
        assert!(fish.rod().last_newton_iterations() <= 10);
    }
}
