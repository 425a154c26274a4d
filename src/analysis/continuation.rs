//! The U continuation's diagram: per speed step the body's mean deflection, the mean envelope,
//! the tail's peak-to-peak amplitude, the flapping frequency and the bump (the envelope's
//! dominant slow oscillation), each with a standard error from within its dwell; then, for
//! each speed visited in both sweep directions, the difference up minus down and whether it
//! exceeds what the noise allows (a branch change: hysteresis).
//!
//! Cycles are the intervals between upward crossings of the tail's mean over the dwell (a
//! Schmitt trigger at a tenth of the half range, as [`super::strouhal`] counts them), so that
//! every quantity is taken over whole flapping cycles: a partial cycle would add the flapping
//! itself (+-0.6 rad of bending) to a mean. The standard errors are batch means: the cycles
//! are split into [`BLOCKS`] consecutive blocks (fewer, of at least [`MIN_CYCLES_PER_BLOCK`]
//! cycles each, in a short dwell), the quantity taken per block, and SE = sd(blocks) / sqrt(B).
//! That assumes blocks longer than the signal's correlation time; a slow bump of a period
//! close to the block's makes the SE low.
//!
//! The bump: the envelope's residual (minus its mean in open loop, which has no reference;
//! minus the reference in closed loop), its Welch PSD ([`super::bumps::welch_psd`]) with the
//! segment min(20 s, dwell) (the bin spacing, 1 / segment, is reported), and the power and
//! dominant frequency in 0.1-0.6 Hz ([`super::bumps::band_summary`], the frequency the main
//! lobe's centroid over the band's bins). One dwell gives one estimate of these, so their
//! errors come from the PSD's own statistics instead of blocks.
//!
//! The hysteresis threshold, per quantity, is Bonferroni over the speeds compared (a
//! family-wise false-alarm rate of [`FAMILY_ALPHA`] per quantity): a two-sided Welch t-test on
//! the block means (the Welch-Satterthwaite degrees of freedom), a normal test on the band
//! power, and one bin of the PSD for the bump frequency, compared only where both steps hold a
//! line above the band's floor. Nothing here is fitted to a run.

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal, StudentsT};

use super::AnalysisError;
use super::bumps::spectrum::{DEFAULT_RESOLUTION_HZ, lobe_centroid};
use super::bumps::{DEFAULT_BAND_HZ, Psd, WelchOptions, band_summary, welch_psd};

/// Blocks of the batch-means standard error.
pub const BLOCKS: usize = 5;
/// Fewest whole cycles in a block (a short dwell has fewer blocks; below two, no SE).
pub const MIN_CYCLES_PER_BLOCK: usize = 2;
/// Fewer whole cycles than this in a dwell give no cycle quantities.
pub const MIN_CYCLES: usize = 2;
/// Family-wise false-alarm rate of the branch-change flags, per quantity.
pub const FAMILY_ALPHA: f64 = 0.05;
/// |rho_m|^2 of two bins m apart in a periodic-Hann periodogram of white noise: the window's
/// squared transform, (1, 2/3, 1/6) at m = 0, 1, 2 and zero beyond.
const HANN_BIN_CORRELATION: [f64; 3] = [1.0, 4.0 / 9.0, 1.0 / 36.0];

/// Which sweep a step belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    Up,
    Down,
}

impl Direction {
    pub fn name(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// One speed step's dwell, one sample per control tick (uniform in time).
#[derive(Debug, Clone, Copy)]
pub struct StepSignals<'a> {
    pub direction: Direction,
    pub flow_speed_m_s: f64,
    pub time_s: &'a [f64],
    /// The body's bending angle over the sensor's span [rad].
    pub bending_angle_rad: &'a [f64],
    pub envelope_rad: &'a [f64],
    /// The reference (closed loop); `None` in open loop.
    pub reference_rad: Option<&'a [f64]>,
    /// Lateral position of the tail [m].
    pub tail_lateral_m: &'a [f64],
}

/// A value with its batch-means standard error (`None` with fewer than two blocks).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Estimate {
    pub value: Option<f64>,
    pub standard_error: Option<f64>,
    /// Blocks behind the standard error.
    pub blocks: usize,
}

/// The envelope's slow oscillation in one dwell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bump {
    /// The power-weighted centroid of the main lobe (+-2 bins) of the band's highest bin, over
    /// the band's bins only [Hz].
    pub frequency_hz: f64,
    /// The residual's power in the band [rad^2].
    pub band_power_rad2: f64,
    /// Its standard error from the PSD's equivalent degrees of freedom [rad^2].
    pub band_power_standard_error_rad2: f64,
    /// Bin spacing of the PSD, 1 / segment [Hz].
    pub resolution_hz: f64,
    pub segments: usize,
    /// Whether the highest bin lies inside the band (not at an edge, where a red floor peaks)
    /// and stands above the band's mean density by the chi-square quantile at
    /// [`FAMILY_ALPHA`] over the band's bins: a line, not the floor's largest bin.
    pub line_resolved: bool,
}

/// The diagram's quantities at one speed step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepSummary {
    /// Position in the run.
    pub step: usize,
    pub direction: Direction,
    pub flow_speed_m_s: f64,
    pub dwell_s: f64,
    pub flapping_cycles: usize,
    /// Time mean of the bending angle over whole cycles [rad].
    pub mean_deflection_rad: Estimate,
    pub mean_envelope_rad: Estimate,
    /// Mean over whole cycles of the tail's (max - min) lateral position [m].
    pub tail_amplitude_m: Estimate,
    pub flapping_frequency_hz: Estimate,
    pub bump: Option<Bump>,
    /// Why something is missing.
    pub notes: Vec<String>,
}

/// The quantities of one speed step's dwell.
///
/// # Errors
/// Signals of different lengths, fewer than two samples, a sample that is not finite.
pub fn summarise_step(step: usize, s: &StepSignals<'_>) -> Result<StepSummary, AnalysisError> {
    const WHAT: &str = "continuation step";
    let n = s.time_s.len();
    let lengths = [
        s.bending_angle_rad.len(),
        s.envelope_rad.len(),
        s.tail_lateral_m.len(),
        s.reference_rad.map_or(n, <[f64]>::len),
    ];
    if let Some(&len) = lengths.iter().find(|&&len| len != n) {
        return Err(AnalysisError::LengthMismatch {
            what: WHAT,
            left: n,
            right: len,
        });
    }
    if n < 2 {
        return Err(AnalysisError::Empty {
            what: WHAT,
            detail: format!(" at {} m/s: fewer than two samples", s.flow_speed_m_s),
        });
    }
    let all = [
        s.time_s,
        s.bending_angle_rad,
        s.envelope_rad,
        s.tail_lateral_m,
    ];
    for v in all.into_iter().chain(s.reference_rad).flatten() {
        if !v.is_finite() {
            return Err(AnalysisError::NotFinite {
                what: WHAT,
                value: *v,
            });
        }
    }
    let dwell_s = s.time_s[n - 1] - s.time_s[0];
    let cycles = cycles(s.time_s, s.tail_lateral_m);
    let mut notes = Vec::new();
    let mut summary = StepSummary {
        step,
        direction: s.direction,
        flow_speed_m_s: s.flow_speed_m_s,
        dwell_s,
        flapping_cycles: cycles.len(),
        mean_deflection_rad: Estimate::default(),
        mean_envelope_rad: Estimate::default(),
        tail_amplitude_m: Estimate::default(),
        flapping_frequency_hz: Estimate::default(),
        bump: None,
        notes: Vec::new(),
    };
    if cycles.len() >= MIN_CYCLES {
        let per_cycle: Vec<CycleValues> = cycles
            .iter()
            .map(|c| {
                CycleValues::of(
                    c,
                    s.time_s,
                    s.bending_angle_rad,
                    s.envelope_rad,
                    s.tail_lateral_m,
                )
            })
            .collect();
        summary.mean_deflection_rad = estimate(&per_cycle, |c| c.deflection_integral, true);
        summary.mean_envelope_rad = estimate(&per_cycle, |c| c.envelope_integral, true);
        summary.tail_amplitude_m = estimate(&per_cycle, |c| c.tail_peak_to_peak_m, false);
        summary.flapping_frequency_hz = frequency_estimate(&per_cycle);
        if summary.mean_deflection_rad.blocks < 2 {
            notes.push(format!(
                "{} whole cycles: fewer than two blocks of {MIN_CYCLES_PER_BLOCK}, no standard \
                 error",
                cycles.len()
            ));
        }
    } else {
        notes.push(format!(
            "{} whole flapping cycle(s) in the dwell, fewer than {MIN_CYCLES}: the means are \
             over the whole dwell, the amplitude and frequency missing",
            cycles.len()
        ));
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        summary.mean_deflection_rad.value = Some(mean(s.bending_angle_rad));
        summary.mean_envelope_rad.value = Some(mean(s.envelope_rad));
    }
    match bump(s, dwell_s) {
        Ok(b) => summary.bump = Some(b),
        Err(why) => notes.push(why),
    }
    summary.notes = notes;
    Ok(summary)
}

/// A crossing between samples `k` and `k + 1` at time `t`.
#[derive(Debug, Clone, Copy)]
struct Crossing {
    k: usize,
    t: f64,
}

/// One whole cycle, from one upward crossing to the next.
#[derive(Debug, Clone, Copy)]
struct Cycle {
    start: Crossing,
    end: Crossing,
}

/// Upward crossings of the tail's mean, each armed by a dip below it by the hysteresis (the
/// Strouhal metrics' detector), and the cycles between them.
fn cycles(t: &[f64], y: &[f64]) -> Vec<Cycle> {
    let crossings: Vec<Crossing> = super::strouhal::upward_crossings_between(t, y)
        .into_iter()
        .map(|(k, t)| Crossing { k, t })
        .collect();
    crossings
        .windows(2)
        .map(|w| Cycle {
            start: w[0],
            end: w[1],
        })
        .collect()
}

/// The integral over `[start.t, end.t]` of the piecewise-linear interpolant of `v`.
fn integral(t: &[f64], v: &[f64], c: &Cycle) -> f64 {
    let at = |k: usize, s: f64| v[k] + (v[k + 1] - v[k]) * (s - t[k]) / (t[k + 1] - t[k]);
    let (a, b) = (c.start, c.end);
    let mut sum = 0.5 * (t[a.k + 1] - a.t) * (at(a.k, a.t) + v[a.k + 1]);
    for k in a.k + 1..b.k {
        sum += 0.5 * (t[k + 1] - t[k]) * (v[k] + v[k + 1]);
    }
    sum + 0.5 * (b.t - t[b.k]) * (v[b.k] + at(b.k, b.t))
}

/// What one cycle contributes.
#[derive(Debug, Clone, Copy)]
struct CycleValues {
    duration_s: f64,
    deflection_integral: f64,
    envelope_integral: f64,
    tail_peak_to_peak_m: f64,
}

impl CycleValues {
    fn of(c: &Cycle, t: &[f64], angle: &[f64], envelope: &[f64], tail: &[f64]) -> Self {
        let inside = &tail[c.start.k + 1..=c.end.k];
        let (lo, hi) = inside
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        Self {
            duration_s: c.end.t - c.start.t,
            deflection_integral: integral(t, angle, c),
            envelope_integral: integral(t, envelope, c),
            tail_peak_to_peak_m: hi - lo,
        }
    }
}

/// Consecutive blocks of the cycles: min(BLOCKS, cycles / MIN_CYCLES_PER_BLOCK) of them, the
/// first ones a cycle longer where the cycles do not divide evenly.
fn blocks(cycles: &[CycleValues]) -> Vec<&[CycleValues]> {
    let count = BLOCKS.min(cycles.len() / MIN_CYCLES_PER_BLOCK).max(1);
    let (base, extra) = (cycles.len() / count, cycles.len() % count);
    let mut out = Vec::with_capacity(count);
    let mut start = 0;
    for b in 0..count {
        let len = base + usize::from(b < extra);
        out.push(&cycles[start..start + len]);
        start += len;
    }
    out
}

/// The value over all cycles and its batch-means SE: a time mean of an integral (`time_mean`)
/// or a plain mean over cycles of a per-cycle value.
fn estimate(
    cycles: &[CycleValues],
    value: impl Fn(&CycleValues) -> f64,
    time_mean: bool,
) -> Estimate {
    let of = |cs: &[CycleValues]| {
        let sum: f64 = cs.iter().map(&value).sum();
        if time_mean {
            sum / cs.iter().map(|c| c.duration_s).sum::<f64>()
        } else {
            sum / cs.len() as f64
        }
    };
    with_blocks(of(cycles), blocks(cycles).into_iter().map(of).collect())
}

fn frequency_estimate(cycles: &[CycleValues]) -> Estimate {
    let of = |cs: &[CycleValues]| cs.len() as f64 / cs.iter().map(|c| c.duration_s).sum::<f64>();
    with_blocks(of(cycles), blocks(cycles).into_iter().map(of).collect())
}

fn with_blocks(value: f64, block_values: Vec<f64>) -> Estimate {
    let b = block_values.len();
    let standard_error = (b >= 2).then(|| {
        let mean = block_values.iter().sum::<f64>() / b as f64;
        let var = block_values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (b - 1) as f64;
        (var / b as f64).sqrt()
    });
    Estimate {
        value: Some(value),
        standard_error,
        blocks: if b >= 2 { b } else { 0 },
    }
}

/// The bump of one dwell, or why there is none.
fn bump(s: &StepSignals<'_>, dwell_s: f64) -> Result<Bump, String> {
    let n = s.envelope_rad.len();
    let sample_rate_hz = (n - 1) as f64 / dwell_s;
    let mean = s.envelope_rad.iter().sum::<f64>() / n as f64;
    let residual: Vec<f64> = match s.reference_rad {
        Some(r) => s.envelope_rad.iter().zip(r).map(|(e, r)| e - r).collect(),
        None => s.envelope_rad.iter().map(|e| e - mean).collect(),
    };
    // the default 20 s segment, or the whole dwell where it is shorter
    let default_len = (sample_rate_hz / DEFAULT_RESOLUTION_HZ - 1e-9).ceil() as usize;
    let len = default_len.min(n);
    let options = WelchOptions {
        resolution_hz: sample_rate_hz / len as f64,
    };
    let (lo, hi) = DEFAULT_BAND_HZ;
    let none = |e: &dyn std::fmt::Display| format!("no bump estimate: {e}");
    let psd = welch_psd(&residual, sample_rate_hz, &options).map_err(|e| none(&e))?;
    let band = band_summary(&psd, lo, hi).map_err(|e| none(&e))?;
    let bins = psd.bins_in(lo, hi).map_err(|e| none(&e))?;
    let peak = (band.peak_bin_hz / psd.df_hz).round() as usize;
    // the lobe's centroid over the band's own bins: a red floor peaking at the band's edge
    // would otherwise pull it out of the band
    let frequency_hz = lobe_centroid(&psd, peak, |k| {
        if bins.contains(&k) {
            psd.density[k]
        } else {
            0.0
        }
    });
    let interior = peak > *bins.start() && peak < *bins.end();
    let density = &psd.density[bins];
    Ok(Bump {
        frequency_hz,
        band_power_rad2: band.power,
        band_power_standard_error_rad2: band_power_standard_error(&psd, density),
        resolution_hz: psd.df_hz,
        segments: psd.segments,
        line_resolved: interior && line_resolved(&psd, density),
    })
}

/// SE of sum_k S_k df over the band's bins for a Gaussian residual: each bin's variance is
/// S_k^2 (2 / nu) and two bins m apart covary by S_j S_k |rho_m|^2 (2 / nu), with nu the
/// Welch estimate's equivalent degrees of freedom (Percival & Walden 1993, §6.17); the PSD
/// itself stands in for the true S.
fn band_power_standard_error(psd: &Psd, density: &[f64]) -> f64 {
    let mut var = 0.0;
    for (j, sj) in density.iter().enumerate() {
        for (k, sk) in density.iter().enumerate() {
            if let Some(rho2) = HANN_BIN_CORRELATION.get(j.abs_diff(k)) {
                var += sj * sk * rho2;
            }
        }
    }
    (var * 2.0 / psd.dof_white).sqrt() * psd.df_hz
}

/// Whether the band's highest bin exceeds its mean density by the chi-square quantile
/// chi2_nu(1 - alpha / M) / nu (Bonferroni over the band's M bins).
fn line_resolved(psd: &Psd, density: &[f64]) -> bool {
    let m = density.len();
    let mean = density.iter().sum::<f64>() / m as f64;
    let peak = density.iter().copied().fold(0.0, f64::max);
    let Ok(chi) = ChiSquared::new(psd.dof_white) else {
        return false;
    };
    upper_quantile(&chi, FAMILY_ALPHA / m as f64)
        .is_some_and(|q| mean > 0.0 && peak > mean * q / psd.dof_white)
}

/// The x with P(X > x) = tail, by bisection on the survival function (statrs' inverse CDFs
/// stop early in the far tail).
fn upper_quantile<D: ContinuousCDF<f64, f64>>(dist: &D, tail: f64) -> Option<f64> {
    if !(tail > 0.0 && tail < 1.0) {
        return None;
    }
    let (mut lo, mut hi) = (-1.0_f64, 1.0_f64);
    while dist.sf(lo) < tail {
        lo *= 2.0;
        if lo < -1e300 {
            return None;
        }
    }
    while dist.sf(hi) > tail {
        hi *= 2.0;
        if hi > 1e300 {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if dist.sf(mid) > tail {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Up minus down for one quantity at one speed, and whether it is a branch change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Difference {
    pub up_minus_down: f64,
    /// |up - down| beyond this is a branch change.
    pub threshold: f64,
    pub branch_change: bool,
}

/// The comparison of the two sweeps at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HysteresisRow {
    pub flow_speed_m_s: f64,
    pub up_step: usize,
    pub down_step: usize,
    pub mean_deflection_rad: Option<Difference>,
    pub mean_envelope_rad: Option<Difference>,
    pub tail_amplitude_m: Option<Difference>,
    pub flapping_frequency_hz: Option<Difference>,
    /// Compared only where both steps resolve a line; the threshold is one bin.
    pub bump_frequency_hz: Option<Difference>,
    pub bump_band_power_rad2: Option<Difference>,
    /// Any of the quantities changed branch.
    pub branch_change: bool,
}

/// The hysteresis of a continuation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Hysteresis {
    pub rows: Vec<HysteresisRow>,
    /// The family-wise false-alarm rate per quantity, and the Bonferroni tail each
    /// comparison is tested at (FAMILY_ALPHA / (2 speeds compared)).
    pub family_alpha: f64,
    pub per_comparison_tail: f64,
    /// Speeds with a branch change in any quantity.
    pub branch_changes: usize,
}

/// Pairs each up step with the down step at the same speed (to 1e-9 m/s; the first of each
/// where a speed repeats) and tests each quantity's difference.
#[must_use]
pub fn hysteresis(steps: &[StepSummary]) -> Hysteresis {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9;
    let mut pairs: Vec<(&StepSummary, &StepSummary)> = Vec::new();
    for up in steps.iter().filter(|s| s.direction == Direction::Up) {
        if pairs
            .iter()
            .any(|(u, _)| same(u.flow_speed_m_s, up.flow_speed_m_s))
        {
            continue;
        }
        if let Some(down) = steps
            .iter()
            .find(|s| s.direction == Direction::Down && same(s.flow_speed_m_s, up.flow_speed_m_s))
        {
            pairs.push((up, down));
        }
    }
    let tail = FAMILY_ALPHA / (2.0 * pairs.len().max(1) as f64);
    let rows: Vec<HysteresisRow> = pairs
        .iter()
        .map(|(u, d)| {
            let bump_frequency = match (u.bump, d.bump) {
                (Some(a), Some(b)) if a.line_resolved && b.line_resolved => Some(flag(
                    a.frequency_hz - b.frequency_hz,
                    a.resolution_hz.max(b.resolution_hz),
                )),
                _ => None,
            };
            let bump_power = match (u.bump, d.bump) {
                (Some(a), Some(b)) => normal_difference(
                    a.band_power_rad2 - b.band_power_rad2,
                    a.band_power_standard_error_rad2,
                    b.band_power_standard_error_rad2,
                    tail,
                ),
                _ => None,
            };
            let mut row = HysteresisRow {
                flow_speed_m_s: u.flow_speed_m_s,
                up_step: u.step,
                down_step: d.step,
                mean_deflection_rad: t_difference(
                    &u.mean_deflection_rad,
                    &d.mean_deflection_rad,
                    tail,
                ),
                mean_envelope_rad: t_difference(&u.mean_envelope_rad, &d.mean_envelope_rad, tail),
                tail_amplitude_m: t_difference(&u.tail_amplitude_m, &d.tail_amplitude_m, tail),
                flapping_frequency_hz: t_difference(
                    &u.flapping_frequency_hz,
                    &d.flapping_frequency_hz,
                    tail,
                ),
                bump_frequency_hz: bump_frequency,
                bump_band_power_rad2: bump_power,
                branch_change: false,
            };
            row.branch_change = [
                row.mean_deflection_rad,
                row.mean_envelope_rad,
                row.tail_amplitude_m,
                row.flapping_frequency_hz,
                row.bump_frequency_hz,
                row.bump_band_power_rad2,
            ]
            .iter()
            .flatten()
            .any(|d| d.branch_change);
            row
        })
        .collect();
    Hysteresis {
        branch_changes: rows.iter().filter(|r| r.branch_change).count(),
        rows,
        family_alpha: FAMILY_ALPHA,
        per_comparison_tail: tail,
    }
}

fn flag(up_minus_down: f64, threshold: f64) -> Difference {
    Difference {
        up_minus_down,
        threshold,
        branch_change: up_minus_down.abs() > threshold,
    }
}

/// Welch's t-test of two batch-means estimates at the two-sided tail `2 tail`.
fn t_difference(up: &Estimate, down: &Estimate, tail: f64) -> Option<Difference> {
    let (a, b) = (up.value?, down.value?);
    let (sa, sb) = (up.standard_error?, down.standard_error?);
    let var = sa * sa + sb * sb;
    if var == 0.0 {
        return Some(flag(a - b, 0.0));
    }
    let dof =
        var * var / (sa.powi(4) / (up.blocks - 1) as f64 + sb.powi(4) / (down.blocks - 1) as f64);
    let t = StudentsT::new(0.0, 1.0, dof).ok()?;
    Some(flag(a - b, upper_quantile(&t, tail)? * var.sqrt()))
}

/// A normal test of two estimates with standard errors at the two-sided tail `2 tail`.
fn normal_difference(diff: f64, sa: f64, sb: f64, tail: f64) -> Option<Difference> {
    let var = sa * sa + sb * sb;
    if var == 0.0 {
        return Some(flag(diff, 0.0));
    }
    let z = Normal::new(0.0, 1.0).ok()?;
    Some(flag(diff, upper_quantile(&z, tail)? * var.sqrt()))
}

#[cfg(test)]
mod tests;
