//! Parameters of a rod: its piecewise-uniform layout (segments), the environment (gravity,
//! buoyancy), internal damping and the implicit integrator settings. All serde, SI units.

use serde::{Deserialize, Serialize};

use super::math::{Quat, Vec3};
use super::section::{SectionProperties, positive};
use crate::SimError;

/// A stretch of rod with uniform cross-section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RodSegment {
    /// Name used in error messages and for locating sections (e.g. "active").
    pub name: String,
    pub length_m: f64,
    pub section: SectionProperties,
}

/// Where and how the rod is clamped, and its straight rest shape: the rod leaves the clamp
/// point along the clamp's d3 with directors equal to the clamp frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Clamp {
    pub position_m: Vec3,
    pub orientation: Quat,
}

impl Default for Clamp {
    /// At the origin, rod along world +x, d1 = +y (lateral), d2 = +z (vertical, up).
    fn default() -> Self {
        Clamp {
            position_m: [0.0; 3],
            orientation: Quat::from_directors([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        }
    }
}

/// The discretised geometry: segments from the clamp (s = 0) to the free end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RodLayout {
    pub segments: Vec<RodSegment>,
    /// Number of elements (uniform rest length); the rod has `elements + 1` nodes.
    pub elements: usize,
    pub clamp: Clamp,
}

impl RodLayout {
    pub fn length_m(&self) -> f64 {
        self.segments.iter().map(|s| s.length_m).sum()
    }

    pub fn validate(&self) -> Result<(), SimError> {
        if self.elements < 2 {
            return Err(SimError::invalid(
                "elements",
                self.elements as f64,
                "at least 2",
            ));
        }
        if self.segments.is_empty() {
            return Err(SimError::invalid("segments", 0.0, "at least one segment"));
        }
        for s in &self.segments {
            positive(&format!("{}.length_m", s.name), s.length_m)?;
            s.section.validate(&s.name)?;
        }
        let q = self.clamp.orientation;
        if !(q.norm().is_finite() && (q.norm() - 1.0).abs() < 1e-6) {
            return Err(SimError::invalid(
                "clamp.orientation",
                q.norm(),
                "a unit quaternion",
            ));
        }
        if !self.clamp.position_m.iter().all(|x| x.is_finite()) {
            return Err(SimError::invalid("clamp.position_m", f64::NAN, "finite"));
        }
        Ok(())
    }
}

/// Environment, damping and integrator settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RodParams {
    /// Gravitational acceleration (world) [m/s²].
    pub gravity_m_s2: Vec3,
    /// Density of the surrounding fluid for hydrostatic buoyancy [kg/m³] (0 in air/vacuum).
    pub fluid_density_kg_m3: f64,
    /// Kelvin–Voigt damping time τ_d [s]: internal stresses are S(ε + τ_d ε̇) on every strain
    /// (shear, stretch, bending, twist), so a mode of angular frequency ω decays with damping
    /// ratio ζ = ω τ_d / 2 (stiffer, faster modes are damped more, as in a viscoelastic solid).
    pub damping_time_s: f64,
    /// Time step of [`super::Rod::step`] [s].
    pub time_step_s: f64,
    /// α of the one-parameter implicit scheme: forces are evaluated at x_n + α Δx.
    /// 0.5 is the implicit midpoint rule (second order, no numerical dissipation: what the
    /// energy test needs); up to 1.0 (backward Euler, first order, L-stable) damps the stiff
    /// shear/stretch waves numerically.
    pub implicitness: f64,
    /// Newton convergence: max |correction| below `newton_tolerance` × rod length for positions
    /// and below `newton_tolerance` rad for rotations.
    pub newton_tolerance: f64,
    pub newton_max_iterations: usize,
}

impl Default for RodParams {
    fn default() -> Self {
        RodParams {
            gravity_m_s2: [0.0, 0.0, -9.81],
            fluid_density_kg_m3: 0.0,
            damping_time_s: 0.0,
            time_step_s: 1e-3,
            implicitness: 0.5,
            newton_tolerance: 1e-9,
            newton_max_iterations: 25,
        }
    }
}

impl RodParams {
    pub fn validate(&self) -> Result<(), SimError> {
        if !self.gravity_m_s2.iter().all(|g| g.is_finite()) {
            return Err(SimError::invalid("gravity_m_s2", f64::NAN, "finite"));
        }
        let rho = self.fluid_density_kg_m3;
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(SimError::invalid(
                "fluid_density_kg_m3",
                rho,
                "finite and >= 0",
            ));
        }
        let tau = self.damping_time_s;
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(SimError::invalid("damping_time_s", tau, "finite and >= 0"));
        }
        positive("time_step_s", self.time_step_s)?;
        let a = self.implicitness;
        if !(a.is_finite() && (0.5..=1.0).contains(&a)) {
            return Err(SimError::invalid("implicitness", a, "in [0.5, 1]"));
        }
        positive("newton_tolerance", self.newton_tolerance)?;
        if self.newton_max_iterations == 0 {
            return Err(SimError::invalid(
                "newton_max_iterations",
                0.0,
                "at least 1",
            ));
        }
        Ok(())
    }
}
