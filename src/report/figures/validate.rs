//! Validation of figure input, before anything is laid out or written: every problem is an
//! [`InputError`] naming the trial and the field.

use super::order::speed_key;
use super::{InputError, TrialSeries, TrialStatistic, describe_trial};

/// At most this many flow speeds (rows, violin groups) per figure.
const MAX_SPEEDS: usize = 40;
/// At most this many controllers (columns, violins per group) per figure.
const MAX_CONTROLLERS: usize = 8;

/// One trial's series: named, at a finite non-negative speed, non-empty, equally long,
/// finite, its time strictly increasing.
pub(super) fn validate_series(s: &TrialSeries) -> Result<(), InputError> {
    let item = describe_trial(&s.controller, s.flow_speed_m_s, s.trial);
    check_identity(&item, &s.controller, s.flow_speed_m_s)?;
    let n = s.time_s.len();
    if n == 0 {
        return Err(InputError::EmptyField {
            item,
            field: "time_s",
        });
    }
    for (field, values) in [
        ("bending_angle_rad", &s.bending_angle_rad),
        ("envelope_rad", &s.envelope_rad),
        ("reference_rad", &s.reference_rad),
    ] {
        if values.len() != n {
            return Err(InputError::LengthMismatch {
                item,
                field,
                len: values.len(),
                expected: n,
            });
        }
    }
    for (field, values) in [
        ("time_s", &s.time_s),
        ("bending_angle_rad", &s.bending_angle_rad),
        ("envelope_rad", &s.envelope_rad),
        ("reference_rad", &s.reference_rad),
    ] {
        check_finite(&item, field, values)?;
    }
    if let Some((i, w)) = s.time_s.windows(2).enumerate().find(|(_, w)| w[1] <= w[0]) {
        return Err(InputError::TimeNotIncreasing {
            item,
            index: i + 1,
            previous: w[0],
            value: w[1],
        });
    }
    Ok(())
}

/// One trial's statistic: named, at a finite non-negative speed, a finite non-negative RMSE
/// and finite, non-empty errors.
pub(super) fn validate_statistic(s: &TrialStatistic) -> Result<(), InputError> {
    let item = describe_trial(&s.controller, s.flow_speed_m_s, s.trial);
    check_identity(&item, &s.controller, s.flow_speed_m_s)?;
    check_scalar(&item, "rmse_rad", s.rmse_rad)?;
    if s.errors_rad.is_empty() {
        return Err(InputError::EmptyField {
            item,
            field: "errors_rad",
        });
    }
    check_finite(&item, "errors_rad", &s.errors_rad)
}

/// One trial's Strouhal number: named, at a finite non-negative speed, finite and
/// non-negative.
pub(super) fn validate_strouhal(
    controller: &str,
    flow_speed_m_s: f64,
    trial: usize,
    strouhal: f64,
) -> Result<(), InputError> {
    let item = describe_trial(controller, flow_speed_m_s, trial);
    check_identity(&item, controller, flow_speed_m_s)?;
    check_scalar(&item, "strouhal", strouhal)
}

pub(super) fn check_counts(speeds: usize, controllers: usize) -> Result<(), InputError> {
    for (what, count, max) in [
        ("flow speeds", speeds, MAX_SPEEDS),
        ("controllers", controllers, MAX_CONTROLLERS),
    ] {
        if count > max {
            return Err(InputError::TooMany { what, count, max });
        }
    }
    Ok(())
}

fn check_finite(item: &str, field: &str, values: &[f64]) -> Result<(), InputError> {
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((i, &value)) => Err(InputError::NotFinite {
            item: item.to_string(),
            field: format!("{field}[{i}]"),
            value,
        }),
        None => Ok(()),
    }
}

fn check_scalar(item: &str, field: &'static str, value: f64) -> Result<(), InputError> {
    if !value.is_finite() {
        return Err(InputError::NotFinite {
            item: item.to_string(),
            field: field.to_string(),
            value,
        });
    }
    if value < 0.0 {
        return Err(InputError::Negative {
            item: item.to_string(),
            field,
            value,
        });
    }
    Ok(())
}

fn check_identity(item: &str, controller: &str, flow_speed_m_s: f64) -> Result<(), InputError> {
    check_scalar(item, "flow_speed_m_s", flow_speed_m_s)?;
    if controller.trim().is_empty() {
        return Err(InputError::EmptyController {
            item: item.to_string(),
        });
    }
    Ok(())
}

pub(super) fn check_unique<'a>(
    ids: impl Iterator<Item = (&'a str, f64, usize)>,
) -> Result<(), InputError> {
    let mut seen: Vec<(&str, i64, usize)> = Vec::new();
    for (c, v, t) in ids {
        let key = (c, speed_key(v), t);
        if seen.contains(&key) {
            return Err(InputError::Duplicate {
                item: describe_trial(c, v, t),
            });
        }
        seen.push(key);
    }
    Ok(())
}
