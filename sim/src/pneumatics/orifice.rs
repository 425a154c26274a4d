//! Compressible flow through a pneumatic component by the ISO 6358-1 sonic-conductance model.
//!
//! ISO 6358-1:2013 (and its predecessor ISO 6358:1989, JIS B 8390) characterises a valve by its
//! sonic conductance `C` [m^3/(s Pa)], its critical pressure ratio `b` and its subsonic index
//! `m` (0.5 in the classic "elliptic" form that SMC catalogues use). With upstream absolute
//! pressure `p1`, downstream `p2`, upstream temperature `T1`, and the ISO 8778 reference
//! atmosphere (`T0` = 293.15 K, `rho0` = 1.185 kg/m^3):
//!
//! ```text
//! q_m = C p1 rho0 sqrt(T0 / T1) * phi(r),   r = p2 / p1
//! phi(r) = 1                                  for r <= b        (choked, sonic)
//! phi(r) = [1 - ((r - b) / (1 - b))^2]^m      for b < r <= 1    (subsonic)
//! ```
//!
//! `phi` is C1 at `r = b` (value 1, slope 0) but its slope is infinite at `r = 1` for `m < 1`,
//! which would give the implicit chamber update a singular Jacobian at equal pressures. As
//! ISO 6358-1:2013 does for its laminar region near equal pressures, the flow is taken linear
//! in the pressure difference for `r > r_lam` (default 0.999): `phi` there is the chord from
//! `(r_lam, phi(r_lam))` to `(1, 0)`, so `q_m = g (p1 - p2)` with a finite conductance `g`.
//! The flow is continuous everywhere and its derivative is finite and continuous at `r = 1`
//! (the same from both flow directions).

use serde::{Deserialize, Serialize};

use crate::SimError;

/// ISO 8778 standard reference atmosphere temperature `T0` [K] (20 degC).
pub const ISO_REFERENCE_TEMPERATURE_K: f64 = 293.15;
/// ISO 8778 standard reference atmosphere density `rho0` [kg/m^3] (20 degC, 100 kPa, 65 % RH).
pub const ISO_REFERENCE_DENSITY_KG_M3: f64 = 1.185;

/// Flow characteristics of one pneumatic component (ISO 6358-1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OrificeParams {
    /// Sonic conductance C [m^3/(s Pa)]; 1 dm^3/(s bar) = 1e-8 m^3/(s Pa).
    pub sonic_conductance_m3_per_s_pa: f64,
    /// Critical pressure ratio b: the flow is choked for p2/p1 <= b.
    pub critical_pressure_ratio: f64,
    /// Subsonic index m (0.5 = the elliptic law of ISO 6358:1989 and SMC catalogues).
    pub subsonic_index: f64,
    /// Pressure ratio above which the flow is linearised (laminar band), in (b, 1).
    pub laminar_pressure_ratio: f64,
}

impl Default for OrificeParams {
    /// An SMC SYJ7000-class 3-port solenoid valve: catalogue sonic conductance of the order of
    /// 0.9-1.5 dm^3/(s bar) with b ~ 0.2-0.4; we take C = 1.0 dm^3/(s bar) (a little below the
    /// bare valve, for the fittings and the short tube to the chamber) and b = 0.3.
    fn default() -> Self {
        Self {
            sonic_conductance_m3_per_s_pa: 1.0e-8,
            critical_pressure_ratio: 0.3,
            subsonic_index: 0.5,
            laminar_pressure_ratio: 0.999,
        }
    }
}

/// Mass flow through an orifice and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OrificeFlow {
    /// Mass flow from port a to port b [kg/s] (negative when it runs from b to a).
    pub mass_flow_kg_s: f64,
    /// d q / d p_a [kg/(s Pa)].
    pub d_flow_d_pa: f64,
    /// d q / d p_b [kg/(s Pa)].
    pub d_flow_d_pb: f64,
}

impl OrificeParams {
    /// A component of sonic conductance `c` [m^3/(s Pa)] and critical ratio `b`, with the
    /// elliptic subsonic law and the default laminar band.
    pub fn new(sonic_conductance_m3_per_s_pa: f64, critical_pressure_ratio: f64) -> Self {
        Self {
            sonic_conductance_m3_per_s_pa,
            critical_pressure_ratio,
            ..Self::default()
        }
    }

    /// Checks C >= 0, 0 <= b < r_lam < 1, 0 < m <= 1. `prefix` names the scenario table.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let name = |field: &str| format!("{prefix}.{field}");
        let c = self.sonic_conductance_m3_per_s_pa;
        if !(c.is_finite() && c >= 0.0) {
            return Err(SimError::invalid(
                &name("sonic_conductance_m3_per_s_pa"),
                c,
                "finite and >= 0 m^3/(s Pa) (1 dm^3/(s bar) = 1e-8)",
            ));
        }
        let b = self.critical_pressure_ratio;
        if !(b.is_finite() && (0.0..1.0).contains(&b)) {
            return Err(SimError::invalid(
                &name("critical_pressure_ratio"),
                b,
                "in [0, 1)",
            ));
        }
        let m = self.subsonic_index;
        if !(m.is_finite() && m > 0.0 && m <= 1.0) {
            return Err(SimError::invalid(&name("subsonic_index"), m, "in (0, 1]"));
        }
        let r = self.laminar_pressure_ratio;
        if !(r.is_finite() && r > b && r < 1.0) {
            return Err(SimError::invalid(
                &name("laminar_pressure_ratio"),
                r,
                "in (critical_pressure_ratio, 1)",
            ));
        }
        Ok(())
    }

    /// The ISO 6358 flow function phi(r) (without the laminar band) and d phi / d r.
    fn iso_phi(&self, r: f64) -> (f64, f64) {
        let b = self.critical_pressure_ratio;
        if r <= b {
            return (1.0, 0.0);
        }
        let x = (r - b) / (1.0 - b);
        let base = (1.0 - x * x).max(0.0);
        if base <= 0.0 {
            return (0.0, 0.0);
        }
        let m = self.subsonic_index;
        let phi = base.powf(m);
        let dphi = m * phi / base * (-2.0 * x / (1.0 - b));
        (phi, dphi)
    }

    /// phi(r) with the laminar linearisation for r > r_lam, and its slope, for 0 <= r <= 1.
    pub fn flow_function(&self, pressure_ratio: f64) -> (f64, f64) {
        let r_lam = self.laminar_pressure_ratio;
        if pressure_ratio <= r_lam {
            self.iso_phi(pressure_ratio)
        } else {
            let (phi_lam, _) = self.iso_phi(r_lam);
            let slope = -phi_lam / (1.0 - r_lam);
            (phi_lam + slope * (pressure_ratio - r_lam), slope)
        }
    }

    /// Conductance of the laminar band [kg/(s Pa)]: q_m = g (p1 - p2) near equal pressures,
    /// g = C rho0 sqrt(T0/T) phi(r_lam) / (1 - r_lam).
    pub fn laminar_conductance_kg_s_pa(&self, temperature_k: f64) -> f64 {
        let (phi_lam, _) = self.iso_phi(self.laminar_pressure_ratio);
        self.flow_coefficient(temperature_k) * phi_lam / (1.0 - self.laminar_pressure_ratio)
    }

    /// C rho0 sqrt(T0 / T1) [kg/(s Pa)]: the choked mass flow per pascal of upstream pressure.
    pub fn flow_coefficient(&self, upstream_temperature_k: f64) -> f64 {
        self.sonic_conductance_m3_per_s_pa
            * ISO_REFERENCE_DENSITY_KG_M3
            * (ISO_REFERENCE_TEMPERATURE_K / upstream_temperature_k).sqrt()
    }

    /// Signed mass flow from port a (absolute pressure `pa_pa`) to port b (`pb_pa`) at gas
    /// temperature `temperature_k`, with its derivatives. Zero at equal pressures.
    pub fn mass_flow(&self, pa_pa: f64, pb_pa: f64, temperature_k: f64) -> OrificeFlow {
        let k = self.flow_coefficient(temperature_k);
        if k == 0.0 || (pa_pa <= 0.0 && pb_pa <= 0.0) {
            return OrificeFlow::default();
        }
        if pa_pa >= pb_pa {
            let r = (pb_pa / pa_pa).max(0.0);
            let (phi, dphi) = self.flow_function(r);
            // q = k pa phi(pb/pa): dq/dpa = k (phi - r phi'), dq/dpb = k phi'.
            OrificeFlow {
                mass_flow_kg_s: k * pa_pa * phi,
                d_flow_d_pa: k * (phi - r * dphi),
                d_flow_d_pb: k * dphi,
            }
        } else {
            let r = (pa_pa / pb_pa).max(0.0);
            let (phi, dphi) = self.flow_function(r);
            OrificeFlow {
                mass_flow_kg_s: -k * pb_pa * phi,
                d_flow_d_pa: -k * dphi,
                d_flow_d_pb: -k * (phi - r * dphi),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = ISO_REFERENCE_TEMPERATURE_K;

    #[test]
    fn choked_flow_is_c_p1_rho0_and_independent_of_downstream_pressure() {
        let o = OrificeParams::new(1.2e-8, 0.3);
        let p1 = 5.0e5;
        let expected = 1.2e-8 * p1 * ISO_REFERENCE_DENSITY_KG_M3;
        for p2 in [0.0, 0.5e5, 1.0e5, 1.49e5] {
            let q = o.mass_flow(p1, p2, T);
            assert!((q.mass_flow_kg_s - expected).abs() <= 1e-12 * expected);
            assert_eq!(q.d_flow_d_pb, 0.0);
        }
    }

    #[test]
    fn choked_and_subsonic_branches_meet_with_equal_value_and_slope_at_b() {
        let o = OrificeParams::new(1.0e-8, 0.35);
        let eps = 1e-9;
        let (below, s_below) = o.flow_function(0.35 - eps);
        let (above, s_above) = o.flow_function(0.35 + eps);
        assert!((below - above).abs() < 1e-12);
        assert!(s_below.abs() < 1e-6 && s_above.abs() < 1e-6);
    }

    #[test]
    fn smc_catalogue_example_gives_420_litres_per_minute() {
        // SMC "Solenoid valves flow characteristics" worked example: C = 2 dm^3/(s bar),
        // b = 0.3, P1 = 0.4 MPa(G), P2 = 0.3 MPa(G), 20 degC -> 600 x 0.7 = 420 dm^3/min (ANR).
        // The catalogue takes 0.1 MPa for the atmosphere.
        let o = OrificeParams::new(2.0e-8, 0.3);
        let q = o.mass_flow(0.5e6, 0.4e6, T);
        let dm3_per_min = q.mass_flow_kg_s / ISO_REFERENCE_DENSITY_KG_M3 * 60_000.0;
        assert!((dm3_per_min - 420.0).abs() < 1.0, "{dm3_per_min}");
    }

    #[test]
    fn flow_is_antisymmetric_continuous_and_has_finite_slope_at_equal_pressures() {
        let o = OrificeParams::default();
        let p = 3.0e5;
        let fwd = o.mass_flow(p + 1.0, p, T);
        let back = o.mass_flow(p, p + 1.0, T);
        assert!((fwd.mass_flow_kg_s + back.mass_flow_kg_s).abs() < 1e-15);
        let at = o.mass_flow(p, p, T);
        assert_eq!(at.mass_flow_kg_s, 0.0);
        assert!(at.d_flow_d_pa.is_finite() && at.d_flow_d_pa > 0.0);
        // Laminar: q = g dp, the same conductance from either side.
        let g = o.laminar_conductance_kg_s_pa(T);
        assert!((fwd.mass_flow_kg_s - g).abs() < 1e-6 * g);
        assert!((at.d_flow_d_pa - g).abs() < 1e-9 * g);
        assert!((at.d_flow_d_pb + g).abs() < 1e-9 * g);
        // Continuity at the band edge.
        let r_lam = o.laminar_pressure_ratio;
        let (inside, _) = o.flow_function(r_lam + 1e-12);
        let (outside, _) = o.flow_function(r_lam - 1e-12);
        assert!((inside - outside).abs() < 1e-8);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let o = OrificeParams::default();
        for (pa, pb) in [
            (4.0e5, 1.2e5),
            (3.0e5, 2.5e5),
            (1.0e5, 3.3e5),
            (2.0e5, 1.9999e5),
        ] {
            let q = o.mass_flow(pa, pb, T);
            let h = 1e-3;
            let dqa = (o.mass_flow(pa + h, pb, T).mass_flow_kg_s
                - o.mass_flow(pa - h, pb, T).mass_flow_kg_s)
                / (2.0 * h);
            let dqb = (o.mass_flow(pa, pb + h, T).mass_flow_kg_s
                - o.mass_flow(pa, pb - h, T).mass_flow_kg_s)
                / (2.0 * h);
            let scale = q.d_flow_d_pa.abs().max(q.d_flow_d_pb.abs());
            assert!((dqa - q.d_flow_d_pa).abs() < 1e-5 * scale, "{pa} {pb}");
            assert!((dqb - q.d_flow_d_pb).abs() < 1e-5 * scale, "{pa} {pb}");
        }
    }

    #[test]
    fn invalid_critical_ratio_is_named() {
        let o = OrificeParams {
            critical_pressure_ratio: 1.2,
            ..OrificeParams::default()
        };
        let e = o
            .validate("valves.supply")
            .expect_err("b > 1 must be rejected");
        assert!(
            e.to_string()
                .contains("valves.supply.critical_pressure_ratio")
        );
    }
}
