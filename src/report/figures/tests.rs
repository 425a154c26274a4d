//! The figures as the report uses them: synthetic trials in the paper's conditions drawn to
//! PNG and SVG, and every input problem an error naming the trial and field.

use super::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const SPEEDS_M_S: [f64; 5] = [0.0, 0.051, 0.136, 0.227, 0.326];
const CONTROLLERS: [&str; 2] = ["PID", "PID-LRLES"];

/// A synthetic trial: the paper's reference, an envelope with a flow-dependent delay and
/// deficit (PID) or a decaying learning transient (PID-LRLES), small body-fluid bumps,
/// and the angle = envelope * sin(2 pi 1.2 t), sampled at `rate_hz` over [0, 30] s.
fn synthetic_series(speed: f64, controller: &str, trial: usize, rate_hz: f64) -> TrialSeries {
    let n = (30.0 * rate_hz).round() as usize + 1;
    let u = speed / 0.326;
    let phase = 0.7 * trial as f64;
    let lrles = controller == "PID-LRLES";
    let mut s = TrialSeries {
        flow_speed_m_s: speed,
        controller: controller.to_string(),
        trial,
        time_s: Vec::with_capacity(n),
        bending_angle_rad: Vec::with_capacity(n),
        envelope_rad: Vec::with_capacity(n),
        reference_rad: Vec::with_capacity(n),
    };
    for i in 0..n {
        let t = i as f64 / rate_hz;
        let reference = 0.6 + 0.15 * (2.0 * PI * t / 30.0).sin();
        let bumps = (0.002 + 0.006 * u) * (2.0 * PI * 0.37 * t + phase).sin();
        let envelope = if lrles {
            reference + bumps + 0.03 * (-t / 3.0).exp() + 0.004 * (2.0 * PI * 0.1 * t).sin()
        } else {
            let delay = 0.8 + 1.5 * u;
            let deficit = 0.02 + 0.02 * u;
            0.6 + (0.15 - deficit) * (2.0 * PI * (t - delay) / 30.0).sin() - 0.5 * deficit + bumps
        };
        s.time_s.push(t);
        s.reference_rad.push(reference);
        s.envelope_rad.push(envelope);
        s.bending_angle_rad
            .push(envelope * (2.0 * PI * 1.2 * t).sin());
    }
    s
}

fn synthetic_data(rate_hz: f64) -> Vec<TrialSeries> {
    let mut out = Vec::new();
    for &v in &SPEEDS_M_S {
        for c in CONTROLLERS {
            for trial in 0..2 {
                out.push(synthetic_series(v, c, trial, rate_hz));
            }
        }
    }
    out
}

fn statistic_of(s: &TrialSeries) -> TrialStatistic {
    let errors_rad: Vec<f64> = s
        .time_s
        .iter()
        .zip(s.envelope_rad.iter().zip(&s.reference_rad))
        .filter(|(t, _)| (10.0..=30.0).contains(*t))
        .map(|(_, (q, r))| q - r)
        .collect();
    let rmse_rad = (errors_rad.iter().map(|e| e * e).sum::<f64>() / errors_rad.len() as f64).sqrt();
    TrialStatistic {
        flow_speed_m_s: s.flow_speed_m_s,
        controller: s.controller.clone(),
        trial: s.trial,
        rmse_rad,
        errors_rad,
    }
}

/// A fresh folder for one test's figures: `$FLOWTANK_FIGURE_DIR/<name>` (kept) when that
/// variable is set, else a temporary one (removed by the caller).
fn figure_dir(name: &str) -> (PathBuf, bool) {
    match std::env::var_os("FLOWTANK_FIGURE_DIR") {
        Some(d) => (PathBuf::from(d).join(name), true),
        None => (
            std::env::temp_dir().join(format!("flowtank-report-{}-{name}", std::process::id())),
            false,
        ),
    }
}

/// Width and height from a PNG's signature and IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert!(
        bytes.len() > 33,
        "{} is too short for a PNG",
        path.display()
    );
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} has no PNG signature",
        path.display()
    );
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    assert!(bytes.windows(4).any(|w| w == b"IDAT"));
    assert_eq!(&bytes[bytes.len() - 8..bytes.len() - 4], b"IEND");
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

fn check_svg(path: &Path, size: (u32, u32), texts: &[&str]) {
    let svg = std::fs::read_to_string(path).unwrap();
    assert!(
        svg.trim_start().starts_with("<svg"),
        "{}",
        &svg[..svg.len().min(200)]
    );
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains(&format!("width=\"{}\" height=\"{}\"", size.0, size.1)));
    assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
    for t in texts {
        assert!(svg.contains(t), "{} lacks the text {t:?}", path.display());
    }
}

#[test]
fn tracking_and_error_figures_are_written() {
    let series = synthetic_data(1000.0);
    let stats: Vec<TrialStatistic> = series.iter().map(statistic_of).collect();
    let (dir, keep) = figure_dir("figures");
    let files = tracking_figure(&series, &dir.join("dynamic_flow_tracking")).unwrap();
    assert_eq!(
        files,
        vec![
            dir.join("dynamic_flow_tracking.png"),
            dir.join("dynamic_flow_tracking.svg")
        ]
    );
    assert_eq!(tracking_figure_size(5, 2), (1600, 2000));
    assert_eq!(png_size(&files[0]), (1600, 2000));
    check_svg(
        &files[1],
        (1600, 2000),
        &[
            "time [s]",
            "bending angle [rad]",
            "PID-LRLES, U = 5.10 cm/s",
            "PID, U = 0 cm/s",
            "U = 13.6 cm/s",
            "U = 22.7 cm/s",
            "U = 32.6 cm/s",
            "reference q*",
            "envelope q",
        ],
    );

    let files = error_statistics_figure(&stats, &dir.join("error_statistics")).unwrap();
    assert_eq!(
        files,
        vec![
            dir.join("error_statistics.png"),
            dir.join("error_statistics.svg")
        ]
    );
    let size = error_statistics_figure_size(5);
    assert_eq!(png_size(&files[0]), size);
    check_svg(
        &files[1],
        size,
        &[
            "flow speed U [cm/s]",
            "tracking error e = q - q* [rad]",
            "per-trial RMSE [rad]",
            "PID-LRLES (n = 10)",
            "PID (n = 10)",
            "5.10",
            "32.6",
            "median",
        ],
    );
    if !keep {
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn a_stem_with_a_dot_keeps_it_and_missing_cells_are_drawn_empty() {
    // only PID at the top speed, a single trial (no spread) for PID-LRLES at 0
    let mut series = vec![synthetic_series(0.326, "PID", 3, 100.0)];
    series.push(synthetic_series(0.0, "PID-LRLES", 1, 100.0));
    let mut stats: Vec<TrialStatistic> = series.iter().map(statistic_of).collect();
    stats[1].errors_rad = vec![0.001; 5];
    let (dir, keep) = figure_dir("sparse");
    let files = tracking_figure(&series, &dir.join("run.v2")).unwrap();
    assert_eq!(files[0], dir.join("run.v2.png"));
    assert_eq!(png_size(&files[0]), tracking_figure_size(2, 2));
    check_svg(&files[1], tracking_figure_size(2, 2), &["no trial"]);
    let files = error_statistics_figure(&stats, &dir.join("run.v2-errors")).unwrap();
    assert_eq!(png_size(&files[0]), error_statistics_figure_size(2));
    if !keep {
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn text_is_rendered_with_the_embedded_font() {
    // no system font is involved: plotters is built without `ttf`, so glyphs can only come
    // from the DejaVu Sans registered by the figure code
    figures_font_check();
}

fn figures_font_check() {
    use plotters::prelude::*;
    let (dir, keep) = figure_dir("font");
    // draw a figure first so that the font is registered
    let series = vec![synthetic_series(0.0, "PID", 0, 50.0)];
    tracking_figure(&series, &dir.join("f")).unwrap();
    let (w, h) = (400u32, 100u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.draw(&Text::new(
            "time [s]",
            (10, 30),
            ("sans-serif", 40).into_font(),
        ))
        .unwrap();
        root.present().unwrap();
    }
    let dark = buf.chunks(3).filter(|p| p[0] < 128).count();
    assert!(
        dark > 200,
        "only {dark} dark pixels: the text was not rendered"
    );
    if !keep {
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

fn input_problem(r: Result<Vec<PathBuf>, FigureError>) -> InputError {
    match r {
        Err(FigureError::Input { problem, .. }) => problem,
        other => panic!("expected an input error, got {other:?}"),
    }
}

#[test]
fn bad_series_are_errors_naming_the_problem() {
    let (dir, _) = figure_dir("bad-series");
    let stem = dir.join("tracking");
    let err = tracking_figure(&[], &stem).unwrap_err();
    assert!(err.to_string().contains("no trial series given"), "{err}");
    assert!(err.to_string().contains("tracking"), "{err}");

    let good = synthetic_series(0.051, "PID", 1, 50.0);
    let mut s = good.clone();
    s.envelope_rad[5] = f64::NAN;
    let p = input_problem(tracking_figure(&[s], &stem));
    assert_eq!(
        p.to_string(),
        "PID at 0.051 m/s, trial 1: envelope_rad[5] is not finite (NaN)"
    );

    let mut s = good.clone();
    s.reference_rad.pop();
    let p = input_problem(tracking_figure(&[s], &stem));
    assert!(
        matches!(
            p,
            InputError::LengthMismatch {
                field: "reference_rad",
                ..
            }
        ),
        "{p}"
    );
    assert!(
        p.to_string()
            .contains("reference_rad has 1500 samples but time_s has 1501"),
        "{p}"
    );

    let mut s = good.clone();
    s.time_s[10] = s.time_s[9];
    let p = input_problem(tracking_figure(&[s], &stem));
    assert!(
        matches!(p, InputError::TimeNotIncreasing { index: 10, .. }),
        "{p}"
    );

    let mut s = good.clone();
    s.time_s.clear();
    s.bending_angle_rad.clear();
    let p = input_problem(tracking_figure(&[s], &stem));
    assert!(
        matches!(
            p,
            InputError::EmptyField {
                field: "time_s",
                ..
            }
        ),
        "{p}"
    );

    let mut s = good.clone();
    s.flow_speed_m_s = f64::INFINITY;
    assert!(matches!(
        input_problem(tracking_figure(&[s], &stem)),
        InputError::NotFinite { .. }
    ));
    let mut s = good.clone();
    s.controller = " ".to_string();
    assert!(matches!(
        input_problem(tracking_figure(&[s], &stem)),
        InputError::EmptyController { .. }
    ));
    let many: Vec<TrialSeries> = (0..41)
        .map(|k| synthetic_series(0.01 * k as f64, "PID", 0, 2.0))
        .collect();
    let p = input_problem(tracking_figure(&many, &stem));
    assert_eq!(
        p.to_string(),
        "41 flow speeds exceed the 40 one figure can show"
    );
    let p = input_problem(tracking_figure(&[good.clone(), good.clone()], &stem));
    assert_eq!(p.to_string(), "PID at 0.051 m/s, trial 1 is given twice");
    assert!(!dir.exists(), "nothing is written for bad input");
}

#[test]
fn bad_statistics_are_errors_naming_the_problem() {
    let (dir, _) = figure_dir("bad-stats");
    let stem = dir.join("errors");
    let err = error_statistics_figure(&[], &stem).unwrap_err();
    assert!(
        err.to_string().contains("no trial statistics given"),
        "{err}"
    );

    let good = statistic_of(&synthetic_series(0.136, "PID-LRLES", 0, 50.0));
    let mut s = good.clone();
    s.errors_rad[3] = f64::NEG_INFINITY;
    let p = input_problem(error_statistics_figure(&[s], &stem));
    assert_eq!(
        p.to_string(),
        "PID-LRLES at 0.136 m/s, trial 0: errors_rad[3] is not finite (-inf)"
    );
    let mut s = good.clone();
    s.rmse_rad = f64::NAN;
    assert!(matches!(
        input_problem(error_statistics_figure(&[s], &stem)),
        InputError::NotFinite { .. }
    ));
    let mut s = good.clone();
    s.rmse_rad = -0.1;
    assert!(matches!(
        input_problem(error_statistics_figure(&[s], &stem)),
        InputError::Negative {
            field: "rmse_rad",
            ..
        }
    ));
    let mut s = good.clone();
    s.errors_rad.clear();
    assert!(matches!(
        input_problem(error_statistics_figure(&[s], &stem)),
        InputError::EmptyField {
            field: "errors_rad",
            ..
        }
    ));
    let mut s = good.clone();
    s.flow_speed_m_s = -1.0;
    assert!(matches!(
        input_problem(error_statistics_figure(&[s], &stem)),
        InputError::Negative {
            field: "flow_speed_m_s",
            ..
        }
    ));
    assert!(!dir.exists(), "nothing is written for bad input");
}

#[test]
fn an_unwritable_path_is_an_error_naming_the_file() {
    let (dir, _) = figure_dir("unwritable");
    std::fs::create_dir_all(&dir).unwrap();
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, b"not a folder").unwrap();
    let series = vec![synthetic_series(0.0, "PID", 0, 20.0)];
    let err = tracking_figure(&series, &blocker.join("sub").join("fig")).unwrap_err();
    assert!(matches!(err, FigureError::Io { .. }), "{err}");
    assert!(err.to_string().contains("a-file/sub/fig.png"), "{err}");
    // a folder where the PNG should go: the drawn file cannot take its name, and the
    // temporary one it was drawn into is removed
    std::fs::create_dir_all(dir.join("taken.png")).unwrap();
    let err = tracking_figure(&series, &dir.join("taken")).unwrap_err();
    assert!(matches!(err, FigureError::Io { .. }), "{err}");
    assert!(err.to_string().contains("taken.png"), "{err}");
    assert!(!dir.join("taken.partial.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn flow_speeds_are_labelled_as_in_the_paper() {
    let labels: Vec<String> = SPEEDS_M_S
        .iter()
        .map(|&v| format_flow_speed_cm_s(v))
        .collect();
    assert_eq!(labels, ["0", "5.10", "13.6", "22.7", "32.6"]);
    assert_eq!(format_flow_speed_cm_s(1.5), "150");
}

#[test]
fn controllers_keep_their_colours() {
    let both = vec!["PID".to_string(), "PID-LRLES".to_string()];
    let swapped = vec!["PID-LRLES".to_string(), "PID".to_string()];
    assert_eq!(
        controller_color("PID", &both),
        controller_color("PID", &swapped)
    );
    assert_ne!(
        controller_color("PID", &both),
        controller_color("PID-LRLES", &both)
    );
    let more = vec!["PID".to_string(), "A".to_string(), "B".to_string()];
    assert_ne!(controller_color("A", &more), controller_color("B", &more));
}

fn strouhal_points() -> Vec<StrouhalPoint> {
    let mut out = Vec::new();
    for &v in &SPEEDS_M_S {
        for c in CONTROLLERS {
            for trial in 0..3 {
                // f A_tail / U for 1.2 Hz and a 5 cm excursion; nothing at U = 0
                let strouhal = if v > 0.0 {
                    1.2 * (0.05 + 0.001 * trial as f64) / v
                } else {
                    0.0
                };
                out.push(StrouhalPoint {
                    flow_speed_m_s: v,
                    controller: c.to_string(),
                    trial,
                    strouhal,
                });
            }
        }
    }
    out
}

#[test]
fn the_strouhal_figure_is_written_without_still_water() {
    let (dir, keep) = figure_dir("strouhal");
    let files = strouhal_figure(&strouhal_points(), &dir.join("strouhal")).unwrap();
    assert_eq!(
        files,
        vec![dir.join("strouhal.png"), dir.join("strouhal.svg")]
    );
    assert_eq!(png_size(&files[0]), STROUHAL_FIGURE_SIZE_PX);
    check_svg(
        &files[1],
        STROUHAL_FIGURE_SIZE_PX,
        &[
            "flow speed U [cm/s]",
            "St = f A_tail / U",
            "efficient band, St 0.2–0.4",
            "PID, each trial",
            "PID-LRLES, condition mean",
        ],
    );
    if !keep {
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn bad_strouhal_numbers_are_errors_naming_the_problem() {
    let (dir, _) = figure_dir("bad-strouhal");
    let stem = dir.join("strouhal");
    let still: Vec<StrouhalPoint> = strouhal_points()
        .into_iter()
        .filter(|p| p.flow_speed_m_s == 0.0)
        .collect();
    assert!(matches!(
        input_problem(strouhal_figure(&still, &stem)),
        InputError::Empty { .. }
    ));
    let mut p = strouhal_points();
    p[7].strouhal = f64::NAN;
    assert!(matches!(
        input_problem(strouhal_figure(&p, &stem)),
        InputError::NotFinite { .. }
    ));
    let mut p = strouhal_points();
    p[7].strouhal = -0.3;
    assert!(matches!(
        input_problem(strouhal_figure(&p, &stem)),
        InputError::Negative {
            field: "strouhal",
            ..
        }
    ));
    let mut p = strouhal_points();
    p[8].trial = p[7].trial;
    assert!(matches!(
        input_problem(strouhal_figure(&p, &stem)),
        InputError::Duplicate { .. }
    ));
    assert!(!dir.exists(), "nothing is written for bad input");
}
