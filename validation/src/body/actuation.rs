//! Actuation and sensing cases of the `body` suite: the pneumatic chain (regulator, orifice,
//! chamber, tank), the bend sensor and the F/T sensor on the rigid mount. Every reference is
//! computed here, independently of the code under test, from the formula its source names.

use flowtank_controller::valves::ValvePattern;
use flowtank_sim::pneumatics::orifice::{ISO_REFERENCE_DENSITY_KG_M3, ISO_REFERENCE_TEMPERATURE_K};
use flowtank_sim::pneumatics::{
    OrificeParams, PneumaticParams, PneumaticSystem, Regulator, RegulatorParams, Side,
};
use flowtank_sim::rigid::{CarriageParams, RigidMount, RigidMountParams};
use flowtank_sim::sensor::{
    BendSensor, BendSensorParams, ForceTorqueSensor, ForceTorqueSensorParams,
    integrated_bend_angle_rad,
};

use crate::{Case, CaseBuilder, SuiteOptions};

const SUITE: &str = "body";

/// Actuation and sensing cases.
pub fn cases(options: SuiteOptions) -> Vec<Case> {
    let mut cases = Vec::new();
    cases.extend(chamber_step_response(options));
    cases.extend(tank_linearised_time_constant());
    cases.extend(regulator_lag());
    cases.extend(orifice_flow());
    cases.extend(bend_sensor_rate());
    cases.extend(bend_sensor_curvature_integral());
    cases.extend(ft_static_wrench());
    cases.extend(carriage_static_deflection());
    cases
}

/// Time at which `samples` (time, value) first reaches `level`, by linear interpolation.
fn crossing_time(samples: &[(f64, f64)], level: f64) -> Option<f64> {
    samples.windows(2).find_map(|w| {
        let ((t0, y0), (t1, y1)) = (w[0], w[1]);
        (y0 < level && y1 >= level).then(|| t0 + (level - y0) / (y1 - y0) * (t1 - t0))
    })
}

fn valves(left_supply: bool) -> ValvePattern {
    ValvePattern {
        left_supply_open: left_supply,
        left_exhaust_open: false,
        right_supply_open: false,
        right_exhaust_open: true,
    }
}

/// Left chamber filled from a (very large) tank at 2.5 bar: the 63 % rise time of the chamber
/// gauge pressure from the implicit update against an RK4 integration (1e-7 s steps; the full
/// suite 2e-8 s) of the same
/// ODE, dp/dt = n R T q_m(p_s, p) / (V(p) + n c p), with the ISO 6358 elliptic law written out
/// here (no laminar band: the crossing lies at p/p_s ~ 0.74).
fn chamber_step_response(options: SuiteOptions) -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "chamber-step-response",
        source: "RK4 (dt = 1e-7 s, full suite 2e-8 s) of the chamber ODE dp/dt = nRT q_m/(V + n c p) with ISO 6358-1 q_m = C p1 rho0 sqrt(T0/T1) sqrt(1 - ((r - b)/(1 - b))^2)",
    };
    let mut params = PneumaticParams::default();
    params.supply_tank.volume_m3 = 1.0;
    params.regulator.initial_command = 1.0;
    params.supply_valve.opening_delay_s = 0.0;
    let p_atm = params.atmospheric_pressure_pa;
    let p_source = p_atm + params.regulator.set_pressure_gauge_pa(1.0);
    let level_gauge_pa = (1.0 - (-1.0f64).exp()) * (p_source - p_atm);

    // The reference, written independently of flowtank_sim's orifice and chamber code.
    let reference = {
        let gas = params.gas;
        let (n, rt) = (
            gas.polytropic_index,
            gas.gas_constant_j_kg_k * gas.temperature_k,
        );
        let ch = params.chamber;
        let v0 = ch.cavity_volume_m3 + ch.dead_volume_m3;
        let c_wall = ch.compliance_m3_per_pa;
        let o = params.supply_valve.orifice;
        let flow = |p: f64| {
            let r = p / p_source;
            let bcrit = o.critical_pressure_ratio;
            let phi = if r <= bcrit {
                1.0
            } else {
                (1.0 - ((r - bcrit) / (1.0 - bcrit)).powi(2))
                    .max(0.0)
                    .sqrt()
            };
            o.sonic_conductance_m3_per_s_pa
                * p_source
                * ISO_REFERENCE_DENSITY_KG_M3
                * (ISO_REFERENCE_TEMPERATURE_K / gas.temperature_k).sqrt()
                * phi
        };
        let rhs = |p: f64| {
            let v = v0 + c_wall * (p - p_atm);
            n * rt * flow(p) / (v + n * c_wall * p)
        };
        let h = if options.quick { 1e-7 } else { 2e-8 };
        let (mut t, mut p) = (0.0f64, p_atm);
        let mut crossing = f64::NAN;
        while t < 0.1 {
            let k1 = rhs(p);
            let k2 = rhs(p + 0.5 * h * k1);
            let k3 = rhs(p + 0.5 * h * k2);
            let k4 = rhs(p + h * k3);
            let p_next = p + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            if p - p_atm < level_gauge_pa && p_next - p_atm >= level_gauge_pa {
                crossing = t + (level_gauge_pa - (p - p_atm)) / (p_next - p) * h;
                break;
            }
            p = p_next;
            t += h;
        }
        crossing
    };

    let measure = |dt: f64| -> Result<(f64, f64), String> {
        let mut sys = PneumaticSystem::new(PneumaticParams {
            max_substep_s: dt,
            ..params
        })
        .map_err(|e| e.to_string())?;
        let mut samples = vec![(0.0, sys.chamber_gauge_pa(Side::Left))];
        let steps = (0.08 / dt).round() as usize;
        for _ in 0..steps {
            sys.step(dt, 1.0, valves(true)).map_err(|e| e.to_string())?;
            samples.push((sys.time_s(), sys.chamber_gauge_pa(Side::Left)));
        }
        let t63 = crossing_time(&samples, level_gauge_pa).ok_or("no 63 % crossing")?;
        Ok((
            t63,
            (sys.chamber_pressure_pa(Side::Left) - sys.tank_pressure_pa()).abs(),
        ))
    };
    let mut out = Vec::new();
    // The chamber's update is first order in its step: the error is judged by a step study
    // (0.4, 0.2, 0.1 ms; Celik et al. 2008), not a band. The extrapolated rise time must meet
    // the RK4 reference within the finest step's GCI (RK4 at 1e-7 s errs by O(h^4) of it:
    // nothing at this scale), the observed order must be the update's first within half an
    // order, and the controller's 1 ms step must err by at most what that first-order error
    // grows to at 1 ms: |t(1 ms) - t_ext| <= |t(0.1 ms) - t_ext| (1 ms / 0.1 ms)^p (1 + GCI).
    let steps_s = [1e-4, 2e-4, 4e-4];
    let runs: Result<Vec<(f64, f64)>, String> = steps_s.iter().map(|&dt| measure(dt)).collect();
    let coarse = measure(1e-3);
    match (runs, coarse) {
        (Ok(runs), Ok((t_1ms, residual))) => {
            let t = [runs[0].0, runs[1].0, runs[2].0];
            match crate::convergence::three_grids(steps_s, t) {
                Some(g) => {
                    out.push(b.relative(
                        "t63 extrapolated from 0.1/0.2/0.4 ms steps",
                        reference,
                        g.extrapolated,
                        g.gci_fine,
                        "s",
                    ));
                    out.push(b.absolute(
                        "t63 observed order in the step",
                        1.0,
                        g.observed_order,
                        0.5,
                        "1",
                    ));
                    let fine_error = (t[0] - g.extrapolated).abs();
                    let bound = fine_error
                        * (1e-3 / steps_s[0]).powf(g.observed_order)
                        * (1.0 + g.gci_fine);
                    out.push(b.at_most(
                        "|t63 at 1 ms steps - extrapolated|",
                        bound,
                        (t_1ms - g.extrapolated).abs(),
                        "s",
                    ));
                }
                None => out.push(Case::failed(
                    SUITE,
                    b.case,
                    "t63 extrapolated from 0.1/0.2/0.4 ms steps",
                    reference,
                    "s",
                    &format!("the rise times {t:?} s at 0.1/0.2/0.4 ms do not converge"),
                )),
            }
            out.push(b.at_most(
                "|p_chamber - p_tank| after 80 ms at 1 ms steps",
                1.0,
                residual,
                "Pa",
            ));
        }
        (Err(why), _) | (_, Err(why)) => out.push(Case::failed(
            SUITE,
            b.case,
            "t63 extrapolated from 0.1/0.2/0.4 ms steps",
            reference,
            "s",
            &why,
        )),
    }
    out
}

/// A 100 Pa set-point step on the regulator (no lag) with the valves closed: inside the laminar
/// band the tank is an RC circuit, tau = (V / (n R T)) / g with
/// g = C rho0 sqrt(T0/T) phi(r_lam) / (1 - r_lam).
fn tank_linearised_time_constant() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "tank-linearised-time-constant",
        source: "hand linearisation: tau = V/(nRT) (1 - r_lam) / (C rho0 sqrt(T0/T) sqrt(1 - ((r_lam - b)/(1 - b))^2)), ISO 6358-1 with its laminar band",
    };
    let mut params = PneumaticParams::default();
    params.regulator.time_constant_s = 0.0;
    params.regulator.initial_command = 0.8;
    let full_scale = params.regulator.command_full_scale_gauge_pa;
    let step_pa = 100.0;
    let command = 0.8 + step_pa / full_scale;
    let reference = {
        let o = params.regulator.output;
        let gas = params.gas;
        let r_lam = o.laminar_pressure_ratio;
        let bcrit = o.critical_pressure_ratio;
        let phi = (1.0 - ((r_lam - bcrit) / (1.0 - bcrit)).powi(2)).sqrt();
        let g = o.sonic_conductance_m3_per_s_pa
            * ISO_REFERENCE_DENSITY_KG_M3
            * (ISO_REFERENCE_TEMPERATURE_K / gas.temperature_k).sqrt()
            * phi
            / (1.0 - r_lam);
        let capacitance = params.supply_tank.volume_m3
            / (gas.polytropic_index * gas.gas_constant_j_kg_k * gas.temperature_k);
        capacitance / g
    };
    let closed = ValvePattern::default();
    let run = || -> Result<f64, String> {
        let mut sys = PneumaticSystem::new(params).map_err(|e| e.to_string())?;
        let p0 = sys.tank_gauge_pa();
        let dt = reference / 200.0;
        let mut samples = vec![(0.0, 0.0)];
        for _ in 0..400 {
            sys.step(dt, command, closed).map_err(|e| e.to_string())?;
            samples.push((sys.time_s(), sys.tank_gauge_pa() - p0));
        }
        crossing_time(&samples, (1.0 - (-1.0f64).exp()) * step_pa)
            .ok_or_else(|| "no crossing".to_owned())
    };
    match run() {
        Ok(t63) => vec![b.relative("tank time constant", reference, t63, 0.01, "s")],
        Err(why) => vec![Case::failed(
            SUITE,
            b.case,
            "tank time constant",
            reference,
            "s",
            &why,
        )],
    }
}

/// Regulator output after a full-range command step: 63.2 % of the step at t = tau.
fn regulator_lag() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "regulator-first-order-lag",
        source: "first-order lag: p(t) = p1 + (p0 - p1) exp(-t/tau), 63.2 % at t = tau",
    };
    let params = RegulatorParams::default();
    let tau = params.time_constant_s;
    let run = || -> Result<f64, String> {
        let mut reg = Regulator::new(params).map_err(|e| e.to_string())?;
        let p0 = reg.output_gauge_pa();
        reg.set_command(1.0).map_err(|e| e.to_string())?;
        let p1 = reg.set_pressure_gauge_pa();
        let dt = 1e-4;
        let mut samples = vec![(0.0, 0.0)];
        for k in 1..=1000 {
            reg.advance(dt);
            samples.push((k as f64 * dt, (reg.output_gauge_pa() - p0) / (p1 - p0)));
        }
        crossing_time(&samples, 1.0 - (-1.0f64).exp()).ok_or_else(|| "no crossing".to_owned())
    };
    match run() {
        Ok(t63) => vec![b.relative("63 % time", tau, t63, 0.01, "s")],
        Err(why) => vec![Case::failed(SUITE, b.case, "63 % time", tau, "s", &why)],
    }
}

/// Choked and subsonic mass flow of the valve model.
fn orifice_flow() -> Vec<Case> {
    let choked = CaseBuilder {
        suite: SUITE,
        case: "orifice-choked-flow",
        source: "ISO 6358-1: q_m = C p1 rho0 sqrt(T0/T1) for p2/p1 <= b (rho0 = 1.185 kg/m^3, T0 = 293.15 K)",
    };
    let subsonic = CaseBuilder {
        suite: SUITE,
        case: "orifice-subsonic-flow",
        source: "SMC solenoid-valve catalogue worked example (ISO 6358 / JIS B 8390): C = 2 dm^3/(s bar), b = 0.3, P1 = 0.4 MPa, P2 = 0.3 MPa (gauge, atm 0.1 MPa), 20 degC -> 600 x 0.7 = 420 dm^3/min (ANR)",
    };
    let valve = OrificeParams::default();
    let (p1, p2) = (4.0e5, 1.01325e5);
    let mut out = Vec::new();
    for t_up in [293.15, 333.15] {
        let reference =
            valve.sonic_conductance_m3_per_s_pa * p1 * 1.185 * (293.15f64 / t_up).sqrt();
        let measured = valve.mass_flow(p1, p2, t_up).mass_flow_kg_s;
        out.push(choked.relative(
            &format!("q_m at p1 = 4 bar abs, p2 = 1 atm, T1 = {t_up} K"),
            reference,
            measured,
            1e-12,
            "kg/s",
        ));
    }
    let catalogue = OrificeParams::new(2.0e-8, 0.3);
    let q = catalogue.mass_flow(0.5e6, 0.4e6, 293.15).mass_flow_kg_s;
    let dm3_per_min_anr = q / 1.185 * 60_000.0;
    out.push(subsonic.relative(
        "volumetric flow (ANR)",
        420.0,
        dm3_per_min_anr,
        0.01,
        "dm^3/min",
    ));
    out
}

/// The bend sensor read by a 1 kHz loop for 2 s: new samples at 100 Hz, each held 10 ticks.
fn bend_sensor_rate() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "bend-sensor-update-rate",
        source: "data/static-water-pid.csv: the measured envelope changes every ~10 samples of the 1 kHz loop (a ~100 Hz sensor)",
    };
    let run = || -> Result<(f64, f64), String> {
        let mut s = BendSensor::new(BendSensorParams::default()).map_err(|e| e.to_string())?;
        let mut last = f64::NAN;
        let mut new_samples = 0usize;
        let ticks = 2000;
        for k in 0..ticks {
            let t = k as f64 * 1e-3;
            let out = s
                .update(t, (2.0 * std::f64::consts::PI * 1.2 * t).sin())
                .map_err(|e| e.to_string())?;
            if out.sample_time_s != last {
                new_samples += 1;
                last = out.sample_time_s;
            }
        }
        Ok((new_samples as f64 / 2.0, ticks as f64 / new_samples as f64))
    };
    match run() {
        Ok((rate, hold)) => vec![
            b.relative("new-sample rate", 100.0, rate, 1e-9, "Hz"),
            b.relative("loop ticks per held sample", 10.0, hold, 1e-9, "ticks"),
        ],
        Err(why) => vec![Case::failed(
            SUITE,
            b.case,
            "new-sample rate",
            100.0,
            "Hz",
            &why,
        )],
    }
}

/// An analytic curvature field on the 10 cm active length, kappa(s) = k0 + k1 sin(pi s / L):
/// the angle between the end tangents is k0 L + 2 k1 L / pi. The rod-based version (the rod's
/// own curvature and end tangents) belongs with the rod's cases.
fn bend_sensor_curvature_integral() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "bend-sensor-curvature-integral",
        source: "closed form: theta(L) - theta(0) = int_0^L kappa ds = k0 L + 2 k1 L / pi",
    };
    let (length, k0, k1) = (0.1, 2.0, 5.0);
    let reference = k0 * length + 2.0 * k1 * length / std::f64::consts::PI;
    let n = 50;
    let ds = vec![length / n as f64; n];
    let kappa: Vec<f64> = (0..n)
        .map(|i| {
            let s = (i as f64 + 0.5) * length / n as f64;
            k0 + k1 * (std::f64::consts::PI * s / length).sin()
        })
        .collect();
    let run = || -> Result<(f64, f64), String> {
        let theta = integrated_bend_angle_rad(&kappa, &ds).map_err(|e| e.to_string())?;
        let mut sensor = BendSensor::new(BendSensorParams::default()).map_err(|e| e.to_string())?;
        let out = sensor.update(0.0, theta).map_err(|e| e.to_string())?;
        Ok((theta, out.angle_rad))
    };
    match run() {
        Ok((theta, reported)) => vec![
            b.relative(
                "integral of curvature (50 segments)",
                reference,
                theta,
                1e-3,
                "rad",
            ),
            b.relative("sensor output", reference, reported, 1e-3, "rad"),
        ],
        Err(why) => vec![Case::failed(
            SUITE,
            b.case,
            "sensor output",
            reference,
            "rad",
            &why,
        )],
    }
}

/// A known force and couple at the body attachment of the fixed cuff: the mast wrench is the
/// force plus the cuff's weight, and the couple plus r x F plus r_com x m g, all about the sensor.
fn ft_static_wrench() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "ft-static-wrench",
        source: "statics by hand: F = F_b + m g, T = T_b + r_att x F_b + r_com x m g about the sensor origin",
    };
    let params = RigidMountParams {
        cuff_mass_kg: 0.03,
        cuff_com_m: [0.01, 0.005, -0.15],
        body_attachment_m: [0.03, 0.0, -0.14],
        ..RigidMountParams::default()
    };
    let (f, t) = ([0.05, 0.2, -0.02], [0.001, -0.002, 0.004]);
    // By hand: weight (0, 0, -0.2943) N at (0.01, 0.005, -0.15) m.
    let w = -0.03 * 9.81;
    let force_ref = [f[0], f[1], f[2] + w];
    let (ra, rc) = (params.body_attachment_m, params.cuff_com_m);
    let torque_ref = [
        t[0] + (ra[1] * f[2] - ra[2] * f[1]) + rc[1] * w,
        t[1] + (ra[2] * f[0] - ra[0] * f[2]) - rc[0] * w,
        t[2] + (ra[0] * f[1] - ra[1] * f[0]),
    ];
    let run = || -> Result<_, String> {
        let mut mount = RigidMount::new(params).map_err(|e| e.to_string())?;
        mount.apply_body_wrench(f, t).map_err(|e| e.to_string())?;
        mount.step(1e-3).map_err(|e| e.to_string())?;
        let wrench = mount.mast_wrench();
        let mut ft = ForceTorqueSensor::new(ForceTorqueSensorParams::default())
            .map_err(|e| e.to_string())?;
        let reading = ft
            .update(mount.time_s(), wrench.force_n, wrench.torque_n_m)
            .map_err(|e| e.to_string())?;
        Ok((wrench, reading))
    };
    let axes = ["x", "y", "z"];
    match run() {
        Ok((wrench, reading)) => {
            let mut out = Vec::new();
            let fres = ForceTorqueSensorParams::default().force_resolution_n;
            let tres = ForceTorqueSensorParams::default().torque_resolution_n_m;
            for i in 0..3 {
                out.push(b.absolute(
                    &format!("F{} transmitted", axes[i]),
                    force_ref[i],
                    wrench.force_n[i],
                    1e-12,
                    "N",
                ));
                out.push(b.absolute(
                    &format!("T{} transmitted", axes[i]),
                    torque_ref[i],
                    wrench.torque_n_m[i],
                    1e-12,
                    "N m",
                ));
                out.push(b.absolute(
                    &format!("F{} read (Nano17 resolution)", axes[i]),
                    force_ref[i],
                    reading.force_n[i],
                    0.5 * fres + 1e-12,
                    "N",
                ));
                out.push(b.absolute(
                    &format!("T{} read (Nano17 resolution)", axes[i]),
                    torque_ref[i],
                    reading.torque_n_m[i],
                    0.5 * tres + 1e-12,
                    "N m",
                ));
            }
            out
        }
        Err(why) => vec![Case::failed(
            SUITE,
            b.case,
            "Fx transmitted",
            force_ref[0],
            "N",
            &why,
        )],
    }
}

/// With the sprung carriage, a steady force deflects the head by F/k in surge and sway and the
/// full load (plus the weight of cuff and carriage) reaches the mast.
fn carriage_static_deflection() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "carriage-static-deflection",
        source: "Hooke's law: x = F/k per axis at static equilibrium",
    };
    let (kx, ky) = (200.0, 350.0);
    let params = RigidMountParams {
        carriage: CarriageParams {
            enabled: true,
            surge_stiffness_n_per_m: kx,
            sway_stiffness_n_per_m: ky,
            ..CarriageParams::default()
        },
        ..RigidMountParams::default()
    };
    let (fx, fy) = (0.08, -0.03);
    let run = || -> Result<_, String> {
        let mut mount = RigidMount::new(params).map_err(|e| e.to_string())?;
        mount
            .apply_body_wrench([fx, fy, 0.0], [0.0; 3])
            .map_err(|e| e.to_string())?;
        for _ in 0..3000 {
            mount.step(1e-3).map_err(|e| e.to_string())?;
        }
        Ok((mount.head_displacement_m(), mount.mast_wrench()))
    };
    match run() {
        Ok((d, w)) => vec![
            b.relative("surge deflection", fx / kx, d[0], 1e-3, "m"),
            b.relative("sway deflection", fy / ky, d[1], 1e-3, "m"),
            b.absolute("Fx at the mast", fx, w.force_n[0], 1e-6, "N"),
        ],
        Err(why) => vec![Case::failed(
            SUITE,
            b.case,
            "surge deflection",
            fx / kx,
            "m",
            &why,
        )],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_actuation_case_passes_in_the_quick_suite() {
        let cases = cases(SuiteOptions {
            quick: true,
            gpu: false,
        });
        assert!(cases.len() >= 20);
        for c in &cases {
            assert!(
                c.pass,
                "{} / {}: measured {} vs reference {} ({})",
                c.case, c.quantity, c.measured, c.reference, c.source
            );
        }
    }
}
