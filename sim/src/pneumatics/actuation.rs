//! Chamber pressures to the active lateral bending moment on the actuated section.
//!
//! Each chamber is bonded to one face of the backbone foil; its pressure pushes on the cavity
//! end walls and ribs and elongates that face, a couple about the foil's neutral axis. Lumped:
//!
//! ```text
//! M_active = k_m de + k_2 de |de|,   de = e(p_left) - e(p_right)
//! e(p) = p - clamp(p, 0, p_0)        (a dead zone [0, p_0] of each chamber's gauge pressure)
//! k_m = A_cavity * d * eta
//! ```
//!
//! The threshold p_0 (default 0: the moment is linear in the differential) is the gauge
//! pressure a chamber needs before it bends the body: the walls' pre-strain and the cavity's
//! inflation take the first part of the pressure. The measured static-water trial says it is
//! not small: its envelope grows 1.29 rad per bar of drive on a line that crosses zero near
//! 0.37 bar (docs/signal-chain.md §5).
//!
//! (gauge pressures), with `A_cavity` the cavity cross-section, `d` the lever arm from the foil
//! midplane to the cavity centroid (half the foil + the inner wall + half the cavity
//! thickness), and `eta` an efficiency for the work the elastomer walls absorb. Default
//! geometry: A = 16 mm x 6 mm = 9.6e-5 m^2, d = 0.26 + 1.0 + 3.0 mm = 4.26e-3 m, eta = 0.6,
//! so k_m = 2.45e-7 N m/Pa: 1 bar of differential gives M = 0.0245 N m. eta is set so that the
//! body in still water (reduced-order flow, strip added mass) reaches the measured static-water
//! envelope: ~0.6 rad at a regulator command of ~0.8 (`shared/data/static-water-pid.csv`; with
//! eta = 0.15 the simulated envelope was 0.17 rad at that command, 0.42 with 0.45, 0.76 with
//! 0.75). In air the same moment bends the free body much further: the water's added mass
//! (36 times the body's own) dominates the dynamics at 1.2 Hz. `k_m`, `k_2` and the stiffening
//! are what calibration fits.
//!
//! Sign: positive moment bends towards positive sensor angle; the left chamber pressurised
//! gives a positive moment (the convention of `flowtank_controller::valves`).
//!
//! Co-contraction: with both chambers pressurised the moments cancel but the pressurised
//! elastomer stiffens the section; optionally `Delta EI = k_s (p_left^+ + p_right^+)`.

use serde::{Deserialize, Serialize};

use crate::SimError;

/// k_m = A d eta [N m/Pa] from the chamber geometry.
pub fn moment_gain_from_geometry(cavity_area_m2: f64, lever_arm_m: f64, efficiency: f64) -> f64 {
    cavity_area_m2 * lever_arm_m * efficiency
}

/// Default cavity cross-section [m^2] (16 mm x 6 mm).
pub const DEFAULT_CAVITY_AREA_M2: f64 = 16.0e-3 * 6.0e-3;
/// Default lever arm [m]: half the 0.52 mm foil + 1 mm wall + half the 6 mm cavity.
pub const DEFAULT_LEVER_ARM_M: f64 = 0.26e-3 + 1.0e-3 + 3.0e-3;
/// Default efficiency (fraction of the pressure couple not taken up by the walls).
pub const DEFAULT_EFFICIENCY: f64 = 0.6;

/// The pressure-to-moment map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActuationParams {
    /// k_m [N m/Pa] (default from the geometry above, 2.45e-7).
    pub moment_gain_n_m_per_pa: f64,
    /// k_2 [N m/Pa^2] (quadratic term of the differential; default 0).
    pub quadratic_moment_gain_n_m_per_pa2: f64,
    /// k_s [N m^2/Pa]: added flexural stiffness per pascal of chamber gauge pressure (default
    /// 0; ~1e-9 would stiffen the section by 10 % per bar).
    pub stiffening_n_m2_per_pa: f64,
    /// p_0 [Pa gauge]: each chamber's pressure below which it bends nothing (default 0).
    pub threshold_gauge_pa: f64,
}

impl Default for ActuationParams {
    fn default() -> Self {
        Self {
            moment_gain_n_m_per_pa: moment_gain_from_geometry(
                DEFAULT_CAVITY_AREA_M2,
                DEFAULT_LEVER_ARM_M,
                DEFAULT_EFFICIENCY,
            ),
            quadratic_moment_gain_n_m_per_pa2: 0.0,
            stiffening_n_m2_per_pa: 0.0,
            threshold_gauge_pa: 0.0,
        }
    }
}

impl ActuationParams {
    /// Checks finite gains, k_s >= 0.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let name = |field: &str| format!("{prefix}.{field}");
        if !self.moment_gain_n_m_per_pa.is_finite() {
            return Err(SimError::invalid(
                &name("moment_gain_n_m_per_pa"),
                self.moment_gain_n_m_per_pa,
                "finite",
            ));
        }
        if !self.quadratic_moment_gain_n_m_per_pa2.is_finite() {
            return Err(SimError::invalid(
                &name("quadratic_moment_gain_n_m_per_pa2"),
                self.quadratic_moment_gain_n_m_per_pa2,
                "finite",
            ));
        }
        if !(self.threshold_gauge_pa.is_finite() && self.threshold_gauge_pa >= 0.0) {
            return Err(SimError::invalid(
                &name("threshold_gauge_pa"),
                self.threshold_gauge_pa,
                ">= 0 Pa",
            ));
        }
        if !(self.stiffening_n_m2_per_pa.is_finite() && self.stiffening_n_m2_per_pa >= 0.0) {
            return Err(SimError::invalid(
                &name("stiffening_n_m2_per_pa"),
                self.stiffening_n_m2_per_pa,
                ">= 0 N m^2/Pa",
            ));
        }
        Ok(())
    }

    /// M_active [N m] from the two gauge pressures [Pa].
    pub fn moment_n_m(&self, left_gauge_pa: f64, right_gauge_pa: f64) -> f64 {
        let dp = self.effective_pa(left_gauge_pa) - self.effective_pa(right_gauge_pa);
        self.moment_gain_n_m_per_pa * dp + self.quadratic_moment_gain_n_m_per_pa2 * dp * dp.abs()
    }

    /// e(p) = p - clamp(p, 0, p_0): the part of a chamber's gauge pressure that bends the
    /// body (exactly p when p_0 = 0).
    fn effective_pa(&self, gauge_pa: f64) -> f64 {
        gauge_pa - gauge_pa.clamp(0.0, self.threshold_gauge_pa)
    }

    /// Added flexural stiffness [N m^2] from the two gauge pressures [Pa].
    pub fn stiffening_n_m2(&self, left_gauge_pa: f64, right_gauge_pa: f64) -> f64 {
        self.stiffening_n_m2_per_pa * (left_gauge_pa.max(0.0) + right_gauge_pa.max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_gain_is_area_times_lever_arm_times_efficiency() {
        let a = ActuationParams::default();
        let expected = 16.0e-3 * 6.0e-3 * (0.26e-3 + 1.0e-3 + 3.0e-3) * 0.6;
        assert!((a.moment_gain_n_m_per_pa - expected).abs() < 1e-20);
        // Linear in the differential when k_2 = 0.
        assert!((a.moment_n_m(2.0e5, 0.5e5) - expected * 1.5e5).abs() < 1e-15);
    }

    #[test]
    fn below_the_threshold_a_chamber_bends_nothing_and_above_it_only_its_excess_counts() {
        let a = ActuationParams {
            threshold_gauge_pa: 0.4e5,
            ..ActuationParams::default()
        };
        let k = a.moment_gain_n_m_per_pa;
        assert_eq!(a.moment_n_m(0.3e5, 0.0), 0.0);
        assert!((a.moment_n_m(1.0e5, 0.0) - k * 0.6e5).abs() < 1e-15);
        // the antagonist under its threshold takes nothing off; over it, its excess does
        assert!((a.moment_n_m(1.0e5, 0.3e5) - k * 0.6e5).abs() < 1e-15);
        assert!((a.moment_n_m(1.0e5, 0.5e5) - k * 0.5e5).abs() < 1e-15);
        // continuous at the threshold, odd in the two chambers
        assert!(a.moment_n_m(0.4e5 + 1.0, 0.0).abs() < 1e-6);
        assert_eq!(a.moment_n_m(0.0, 1.0e5), -a.moment_n_m(1.0e5, 0.0));
        let bad = ActuationParams {
            threshold_gauge_pa: -1.0,
            ..ActuationParams::default()
        };
        assert!(bad.validate("pneumatics.actuation").is_err());
    }

    #[test]
    fn co_contraction_cancels_the_moment_and_adds_stiffness() {
        let a = ActuationParams {
            stiffening_n_m2_per_pa: 1e-9,
            ..ActuationParams::default()
        };
        assert_eq!(a.moment_n_m(1.5e5, 1.5e5), 0.0);
        assert!((a.stiffening_n_m2(1.5e5, 1.5e5) - 3e-4).abs() < 1e-15);
        assert!(a.moment_n_m(1.0e5, 0.0) > 0.0);
        assert!(a.moment_n_m(0.0, 1.0e5) < 0.0);
    }
}
