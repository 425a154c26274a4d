//! The dip statistic of `analysis::bumps::dip` against another code: the Python `diptest`
//! package (Urlus' port of Maechler's C translation of AS 217), on the same samples.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common {
    pub mod python;
}
use std::f64::consts::TAU;
use std::io::Write;
use std::process::{Command, Stdio};

use flowtank::analysis::bumps::dip_statistic;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Whether the diptest cross-check runs (CI installs it and sets FLOWTANK_REQUIRE_PYTHON_DIPTEST=1).
fn diptest_available() -> bool {
    common::python::module_available("diptest", "FLOWTANK_REQUIRE_PYTHON_DIPTEST")
}

fn normal(rng: &mut ChaCha8Rng, mean: f64, sd: f64) -> f64 {
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
    mean + sd * (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// Samples that exercise the algorithm's paths: unimodal and bimodal, small and large, an
/// unequal mixture, heavy tails, ties (values rounded to a coarse grid), a point mass.
fn samples() -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut out = Vec::new();
    for n in [5usize, 12, 50, 200, 1000] {
        out.push((0..n).map(|_| normal(&mut rng, 0.0, 1.0)).collect());
        out.push(
            (0..n)
                .map(|i| normal(&mut rng, if i % 2 == 0 { -1.5 } else { 1.5 }, 1.0))
                .collect(),
        );
    }
    out.push(
        (0..300)
            .map(|i| normal(&mut rng, if i % 5 == 0 { 3.0 } else { 0.0 }, 0.7))
            .collect(),
    );
    out.push(
        (0..400)
            .map(|_| {
                let u: f64 = rng.random::<f64>() - 0.5;
                (std::f64::consts::PI * u).tan()
            })
            .collect(),
    );
    out.push(
        (0..500)
            .map(|i| {
                (normal(&mut rng, if i % 3 == 0 { 2.0 } else { 0.0 }, 1.0) * 4.0).round() / 4.0
            })
            .collect(),
    );
    out.push((0..40).map(|i| if i < 25 { 1.0 } else { 2.0 }).collect());
    out.push((0..64).map(|i| i as f64).collect());
    out
}

/// The dip of each sample from `diptest.dipstat` (with `allow_zero=False`, the floor of
/// 1/(2n) that R's `dip` and this crate use). Both run the same algorithm in float64 on the
/// same sorted values, so they agree to rounding: 1e-12 relative.
#[test]
fn the_dip_agrees_with_pythons_diptest() {
    if !diptest_available() {
        return;
    }
    let samples = samples();
    let input: String = samples
        .iter()
        .map(|s| {
            s.iter()
                .map(|v| format!("{v:e}"))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect();
    let script = "import sys, numpy, diptest\n\
                  for line in sys.stdin:\n    \
                  x = numpy.array(line.split(), dtype=float)\n    \
                  print(repr(float(diptest.dipstat(x, allow_zero=False))))\n";
    let mut child = Command::new("python3")
        .args(["-c", script])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: Vec<f64> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect();
    assert_eq!(theirs.len(), samples.len());
    for (s, t) in samples.iter().zip(&theirs) {
        let ours = dip_statistic(s).unwrap();
        assert!(
            (ours - t).abs() <= 1e-12 * t,
            "n = {}: ours {ours}, diptest {t}",
            s.len()
        );
    }
}
