//! The `controller` suite: Padé approximants, the modal LRLES realisation, gain mapping and
//! the closed-loop behaviour of PID and PID-LRLES at 1 kHz.
//!
//! References: the closed forms of eq. 5-8; the high-precision (mpmath, 60 digits) poles and the
//! golden step/sine vectors of docs/controller.md §5 and §8 (computed independently in
//! Python with scipy's dlsim on the structured form and cross-checked to 1e-8).

pub mod plants;

use crate::{Case, CaseBuilder, SuiteOptions};
use core::f64::consts::{FRAC_PI_2, TAU};
use flowtank_controller::build::{LoopSettings, build_tracking};
use flowtank_controller::lrles::LrlesParams;
use flowtank_controller::lrles::design::LrlesDesign;
use flowtank_controller::pade::{pade_coefficients, pade_delay};
use flowtank_controller::pid::{EFormGains, FFormGains};
use flowtank_controller::presets::{PresetGains, preset};
use flowtank_controller::reference::EnvelopeReference;
use flowtank_controller::report::frequency_response_error;
use flowtank_controller::saturation::CommandLimits;
use flowtank_controller::tracking::LearningSign;
use flowtank_controller::{Complex64, ControllerError};
use plants::{FirstOrderPlant, LoopResult, PeriodicDisturbance, SecondOrderPlant, run_loop};

const SUITE: &str = "controller";
const DT_S: f64 = 1e-3;
const PERIOD_S: f64 = 30.0;

/// All controller cases.
pub fn cases(_options: SuiteOptions) -> Vec<Case> {
    let mut out = Vec::new();
    out.extend(pade_cases());
    out.extend(gain_mapping_cases());
    match LrlesDesign::new(&LrlesParams::paper(PERIOD_S)) {
        Ok(design) => out.extend(paper_design_cases(&design)),
        Err(e) => out.push(Case::failed(
            SUITE,
            "lrles-paper-design",
            "lc_states",
            21.0,
            "1",
            &e.to_string(),
        )),
    }
    out.extend(rejection_cases());
    out.extend(closed_loop_cases());
    out
}

fn pade_cases() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "pade-coefficients",
        source: "eq. 6 closed form: P_7 = 1 + x/2 + 3x^2/26 + 5x^3/312 + 5x^4/3432 + x^5/11440 + x^6/308880 + x^7/17297280; m = 1: (1 - x/2)/(1 + x/2)",
    };
    let exact = [
        1.0,
        1.0 / 2.0,
        3.0 / 26.0,
        5.0 / 312.0,
        5.0 / 3432.0,
        1.0 / 11440.0,
        1.0 / 308880.0,
        1.0 / 17297280.0,
    ];
    let worst = pade_coefficients(7)
        .iter()
        .zip(exact)
        .map(|(c, e)| ((c - e) / e).abs())
        .fold(0.0, f64::max);
    let m1 = pade_coefficients(1);
    let mut bilinear_error: f64 = 0.0;
    for x in [0.05, 0.5, 2.0, 7.0] {
        let (r, _) = pade_delay(&m1, Complex64::new(x, 0.0));
        bilinear_error = bilinear_error.max((r.re - (1.0 - x / 2.0) / (1.0 + x / 2.0)).abs());
    }
    let c7 = pade_coefficients(7);
    let mut allpass: f64 = 0.0;
    for k in 0..=600 {
        let x = 1e-3 * 10f64.powf(k as f64 / 100.0);
        allpass = allpass.max((pade_delay(&c7, Complex64::new(0.0, x)).0.norm() - 1.0).abs());
    }
    let phase_error =
        |x: f64| (pade_delay(&c7, Complex64::new(0.0, x)).0 * Complex64::new(0.0, x).exp()).arg();
    let phase = CaseBuilder {
        suite: SUITE,
        case: "pade-phase",
        source: "docs/controller.md §6 (mpmath): arg(Pade_7(j x) e^{j x}) = 1.05e-4 rad at x = 2 pi (delay T at w0), 3.10 rad at x = 6 pi (delay 3T)",
    };
    vec![
        b.at_most("max_rel_coefficient_error_m7", 1e-15, worst, "1"),
        b.at_most("max_abs_error_m1_vs_bilinear", 1e-15, bilinear_error, "1"),
        CaseBuilder {
            case: "pade-allpass",
            source: "|e^{-jx}| = 1; P_m(-jx) = conj(P_m(jx))",
            ..b
        }
        .at_most("max_abs_magnitude_error", 1e-13, allpass, "1"),
        phase.absolute(
            "phase_error_delay_1t_at_w0",
            1.05e-4,
            phase_error(TAU),
            5e-7,
            "rad",
        ),
        phase.absolute(
            "phase_error_delay_3t_at_w0",
            3.10,
            phase_error(3.0 * TAU),
            5e-3,
            "rad",
        ),
    ]
}

fn gain_mapping_cases() -> Vec<Case> {
    let b = CaseBuilder {
        suite: SUITE,
        case: "gain-mapping",
        source: "eq. 5: Kp = kp gamma + ki, Ki = ki gamma, Kd = kp, and its inverse",
    };
    let f = FFormGains {
        kp: 0.01,
        ki: 0.3,
        gamma: 4.0,
    };
    let e = f.to_e_form();
    let forward = (e.kp - 0.34)
        .abs()
        .max((e.ki - 1.2).abs())
        .max((e.kd - 0.01).abs());
    let back = e
        .to_f_forms()
        .map(|fs| {
            let g = fs[0];
            ((g.kp - f.kp).abs() / f.kp)
                .max((g.ki - f.ki).abs() / f.ki)
                .max((g.gamma - f.gamma).abs() / f.gamma)
        })
        .unwrap_or(f64::INFINITY);
    let pid = EFormGains {
        kp: 3.0,
        ki: 0.28,
        kd: 0.15,
    };
    let round_trip = pid
        .to_f_forms()
        .map(|fs| {
            fs.iter()
                .map(|g| {
                    let a = g.to_e_form();
                    ((a.kp - 3.0).abs() / 3.0)
                        .max((a.ki - 0.28).abs() / 0.28)
                        .max((a.kd - 0.15).abs() / 0.15)
                })
                .fold(0.0, f64::max)
        })
        .unwrap_or(f64::INFINITY);
    vec![
        b.at_most("lrles_f_to_e_abs_error", 1e-15, forward, "1"),
        b.at_most("lrles_e_to_f_rel_error", 1e-12, back, "1"),
        b.at_most("pid_e_to_f_to_e_rel_error", 1e-12, round_trip, "1"),
    ]
}

fn paper_design_cases(design: &LrlesDesign) -> Vec<Case> {
    let params = &design.params;
    let b = CaseBuilder {
        suite: SUITE,
        case: "lrles-paper-design",
        source: "eq. 8 with Table 2; poles from mpmath at 60 digits (docs/controller.md §5); DC gain mu b/(1-beta); Tustin map of the slowest pole",
    };
    let mut out = vec![
        b.absolute("lc_states", 21.0, design.poles.len() as f64, 0.0, "1"),
        b.relative(
            "q_pi_max_real_root",
            -1.5215791001195066e-4,
            design.max_real_root(),
            1e-9,
            "rad/s",
        ),
    ];
    match design.realise(DT_S) {
        Ok(mut filter) => {
            let slowest = -1.5215791001195066e-4 * DT_S / 2.0;
            out.push(b.absolute(
                "discrete_pole_radius",
                (1.0 + slowest) / (1.0 - slowest),
                filter.pole_radius(),
                1e-13,
                "1",
            ));
            // At z = 1 the slowest mode's 1/(1 - lambda) amplifies the round-off of lambda
            // (1 - lambda = 1.5e-7) by ~1e7, hence 1e-8 rather than machine precision.
            let dc = filter.frequency_response(0.0);
            out.push(b.relative(
                "lc_dc_gain",
                params.ideal_harmonic_gain(),
                dc.norm(),
                1e-8,
                "1",
            ));
            let w0 = TAU / PERIOD_S;
            out.push(
                CaseBuilder {
                    source: "docs/controller.md §6: |LC(j w0)| = 1.076 for the paper's design",
                    ..b
                }
                .relative(
                    "lc_gain_at_w0",
                    1.076,
                    filter.frequency_response(w0).norm(),
                    1e-3,
                    "1",
                ),
            );
            match frequency_response_error(design, DT_S) {
                Ok(err) => out.push(
                    CaseBuilder { source: "issue 2: discrete response equal to LC(jw) = -mu b/(1 - beta P(jw)) within 1e-5 over 1e-4..10 rad/s", ..b }
                        .at_most("frequency_response_max_rel_error", 1e-5, err, "1"),
                ),
                Err(e) => out.push(Case::failed(SUITE, "lrles-paper-design", "frequency_response_max_rel_error", 1e-5, "1", &e.to_string())),
            }
            let golden = CaseBuilder {
                suite: SUITE,
                case: "lrles-golden-step",
                source: "docs/controller.md §8: unit step through modal-Tustin LC, cross-checked against the structured form with scipy dlsim to 1.1e-8",
            };
            let mut step_values = Vec::new();
            for k in 0..=120_000usize {
                let y = filter.step(1.0);
                if [0, 1000, 30_000, 120_000].contains(&k) {
                    step_values.push(y);
                }
            }
            for (k, (reference, measured)) in [0usize, 1000, 30_000, 120_000].iter().zip(
                [-0.5475241128, -1.0206432034, -1.3753944967, -2.6811339076]
                    .iter()
                    .zip(step_values),
            ) {
                out.push(golden.absolute(&format!("xi_{k}"), *reference, measured, 3e-8, "1"));
            }
            filter.reset();
            let sine = CaseBuilder {
                case: "lrles-golden-sine",
                source: "docs/controller.md §8: F_k = sin(w0 k dt) through modal-Tustin LC",
                ..golden
            };
            let mut sine_values = Vec::new();
            for k in 0..=120_000usize {
                let y = filter.step((w0 * k as f64 * DT_S).sin());
                if k == 1000 || k == 120_000 {
                    sine_values.push(y);
                }
            }
            out.push(sine.absolute("xi_1000", -0.16699564798, sine_values[0], 3e-8, "1"));
            out.push(sine.absolute("xi_120000", -0.19626835662, sine_values[1], 3e-8, "1"));
        }
        Err(e) => out.push(Case::failed(
            SUITE,
            "lrles-paper-design",
            "discrete_pole_radius",
            1.0,
            "1",
            &e.to_string(),
        )),
    }
    out
}

fn rejection_cases() -> Vec<Case> {
    let base = LrlesParams::paper(PERIOD_S);
    let designs = [
        LrlesParams {
            cycle_weights: vec![0.3, 0.2, 0.4],
            ..base.clone()
        },
        LrlesParams {
            cycle_weights: vec![0.6, -0.1, 0.5],
            ..base.clone()
        },
        LrlesParams {
            pade_order: 8,
            ..base.clone()
        },
        LrlesParams {
            filter_beta: 1.2,
            ..base.clone()
        },
        LrlesParams {
            filter_beta: 1.0,
            ..base.clone()
        },
    ];
    let rejected = designs
        .iter()
        .filter(|p| {
            matches!(
                LrlesDesign::new(p),
                Err(ControllerError::WeightSum { .. }
                    | ControllerError::NonPositiveWeight { .. }
                    | ControllerError::EvenPadeOrderWithoutFilter { .. }
                    | ControllerError::OutOfRange {
                        name: "filter_beta",
                        ..
                    }
                    | ControllerError::UnstableLearningFilter { .. })
            )
        })
        .count();
    vec![
        CaseBuilder {
            suite: SUITE,
            case: "lrles-invalid-designs",
            source: "eq. 7-8 admissibility: sum alpha_i = 1, alpha_i > 0, odd m when alpha = 0, beta in (0, 1], q_pi Hurwitz (beta = 1 puts a root at s = 0)",
        }
        .absolute("rejected_designs", designs.len() as f64, rejected as f64, 0.0, "1"),
    ]
}

fn sign_reference() -> EnvelopeReference {
    EnvelopeReference {
        offset_rad: 0.6,
        amplitude_rad: 0.3,
        period_s: PERIOD_S,
        phase_rad: -FRAC_PI_2,
    }
}

fn linear_settings(sign: LearningSign) -> LoopSettings {
    LoopSettings {
        limits: CommandLimits::unlimited(),
        learning_sign: sign,
        ..LoopSettings::default()
    }
}

fn run(
    gains: &PresetGains,
    sign: LearningSign,
    second_order: bool,
    periods: usize,
) -> Result<LoopResult, ControllerError> {
    let mut controller = build_tracking(gains, sign_reference(), linear_settings(sign))?;
    let disturbance = PeriodicDisturbance::sign_study(PERIOD_S);
    Ok(if second_order {
        run_loop(
            &mut controller,
            &mut SecondOrderPlant::sign_study(),
            &disturbance,
            periods,
        )
    } else {
        run_loop(
            &mut controller,
            &mut FirstOrderPlant::sign_study(),
            &disturbance,
            periods,
        )
    })
}

fn preset_gains(name: &str) -> PresetGains {
    preset(name)
        .map(|p| p.gains)
        .unwrap_or(PresetGains::Pid(EFormGains {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
        }))
}

/// The messages of the runs that failed, for a failed case's source.
fn joined_errors(errors: [Option<ControllerError>; 3]) -> String {
    errors
        .into_iter()
        .flatten()
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join("; ")
}

/// The closed-loop runs take well under a second even in full, so quick mode runs them too.
fn closed_loop_cases() -> Vec<Case> {
    let periods = 20;
    let paper = preset_gains("paper-pid-lrles");
    let pi_only = match &paper {
        PresetGains::PidLrles { feedback, .. } => PresetGains::Pid(feedback.to_e_form()),
        other => other.clone(),
    };
    let mut out = Vec::new();
    for (second_order, plant) in [(false, "first-order"), (true, "second-order")] {
        let case = format!("sign-{plant}-plant");
        let source = "docs/controller.md §2: eq. 9 as printed makes the learning term positive feedback (diverges in 0.16-7.3 s); with xi = LC F added the loop converges and does at least as well as PI(F) alone";
        let b = CaseBuilder {
            suite: SUITE,
            case: &case,
            source,
        };
        let printed = run(&paper, LearningSign::AsPrinted, second_order, 2);
        let corrected = run(&paper, LearningSign::Corrected, second_order, periods);
        let pi = run(&pi_only, LearningSign::Corrected, second_order, periods);
        match (printed, corrected, pi) {
            (Ok(printed), Ok(corrected), Ok(pi)) => {
                out.push(b.at_most(
                    "printed_sign_divergence_time_s",
                    10.0,
                    printed.divergence_time_s.unwrap_or(f64::INFINITY),
                    "s",
                ));
                out.push(b.at_most(
                    "corrected_sign_divergence_count",
                    0.0,
                    f64::from(u8::from(corrected.divergence_time_s.is_some())),
                    "1",
                ));
                out.push(b.at_most(
                    "corrected_rmse_last_period_rad_vs_pi_f_alone",
                    pi.last_rmse_rad(),
                    corrected.last_rmse_rad(),
                    "rad",
                ));
            }
            (p, c, i) => {
                let why = joined_errors([p.err(), c.err(), i.err()]);
                out.push(Case::failed(
                    SUITE,
                    &case,
                    "printed_sign_divergence_time_s",
                    10.0,
                    "s",
                    &why,
                ));
            }
        }
    }
    // Both controllers on the first-order plant, and a design that learns the fundamental.
    let b = CaseBuilder {
        suite: SUITE,
        case: "closed-loop-comparison",
        source: "docs/controller.md §9: PID-LRLES below the PID baseline; p = 3, m = 15 restores the learning gain at w0 and lowers the error several-fold over 10 periods",
    };
    let learn_periods = 10;
    let pid = run(
        &preset_gains("paper-pid"),
        LearningSign::Corrected,
        false,
        learn_periods,
    );
    let lrles = run(&paper, LearningSign::Corrected, false, learn_periods);
    let learner = run(
        &preset_gains("lrles-p3-m15"),
        LearningSign::Corrected,
        false,
        learn_periods,
    );
    match (pid, lrles, learner) {
        (Ok(pid), Ok(lrles), Ok(learner)) => {
            out.push(b.at_most(
                "paper_lrles_rmse_vs_pid_rmse",
                pid.last_rmse_rad(),
                lrles.last_rmse_rad(),
                "rad",
            ));
            out.push(b.at_most(
                "m15_rmse_vs_half_paper_lrles_rmse",
                0.5 * lrles.last_rmse_rad(),
                learner.last_rmse_rad(),
                "rad",
            ));
            out.push(b.at_most(
                "m15_last_over_second_period_rmse",
                0.5 * learner.rmse_per_period_rad.get(1).copied().unwrap_or(0.0),
                learner.last_rmse_rad(),
                "rad",
            ));
        }
        (p, l, m) => {
            let why = joined_errors([p.err(), l.err(), m.err()]);
            out.push(Case::failed(
                SUITE,
                "closed-loop-comparison",
                "paper_lrles_rmse_vs_pid_rmse",
                0.0,
                "rad",
                &why,
            ));
        }
    }
    out
}
