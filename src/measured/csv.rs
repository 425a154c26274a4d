//! The recording's CSV: four `(sample index, value)` column pairs under one header line.

use super::{RecordedSample, RecordedTrial};

/// The columns, in the file's order: a sample index and a value per signal.
pub const COLUMNS: [&str; 8] = [
    "controller (index)",
    "controller",
    "envelope (index)",
    "envelope [rad]",
    "reference (index)",
    "reference [rad]",
    "error (index)",
    "error [rad]",
];

/// Sample rate of the lab's logs [Hz] (the real-time loop's).
pub const SAMPLE_RATE_HZ: f64 = 1000.0;

/// Fewest rows a trial may have (1 s at 1 kHz).
pub const MIN_ROWS: usize = 1000;

/// Largest magnitude of a logged angle (envelope, reference, error) [rad]: a full turn. A
/// bending angle beyond it is not a measurement of this fish.
pub const MAX_ANGLE_RAD: f64 = std::f64::consts::TAU;
/// Largest magnitude of a logged command: the regulator's command is of order 1 (the drive
/// range is [0.71, 2.0]); a hundred is a corrupted log, not a command.
pub const MAX_COMMAND: f64 = 100.0;

/// The logged error must equal reference - envelope to the log's rounding (5 decimals), or
/// the columns are not what they claim to be.
const ERROR_COLUMN_TOLERANCE_RAD: f64 = 2e-5;

/// What is wrong with a recording.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordingError {
    #[error("cannot read the recording {origin}: {cause}")]
    Read { origin: String, cause: String },
    #[error("{origin}:{line}:{column}: {message}")]
    At {
        origin: String,
        /// 1-based line of the file.
        line: usize,
        /// 1-based column (a comma-separated field).
        column: usize,
        message: String,
    },
    #[error("{origin}: {message}")]
    Events { origin: String, message: String },
}

pub(super) fn parse(origin: String, text: &str) -> Result<RecordedTrial, RecordingError> {
    let at = |line: usize, column: usize, message: String| RecordingError::At {
        origin: origin.clone(),
        line,
        column,
        message,
    };
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, h)| h).ok_or_else(|| {
        at(
            1,
            1,
            "the file is empty: a header line and rows were expected".into(),
        )
    })?;
    let names = header.split(',').count();
    if names < COLUMNS.len() {
        return Err(at(
            1,
            names,
            format!(
                "the header names {names} columns; a recording has {} ({})",
                COLUMNS.len(),
                COLUMNS.join(", ")
            ),
        ));
    }
    let mut samples = Vec::new();
    for (i, line) in lines {
        let line_no = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() > COLUMNS.len() {
            return Err(at(
                line_no,
                COLUMNS.len() + 1,
                format!(
                    "{} columns where a recording has {}: the row does not belong to this format",
                    fields.len(),
                    COLUMNS.len()
                ),
            ));
        }
        if fields.len() < COLUMNS.len() {
            return Err(at(
                line_no,
                fields.len() + 1,
                format!(
                    "{} of {} columns: `{}` is missing (a truncated row?)",
                    fields.len(),
                    COLUMNS.len(),
                    COLUMNS[fields.len()]
                ),
            ));
        }
        let mut v = [0.0; 8];
        for (c, (field, slot)) in fields.iter().zip(v.iter_mut()).enumerate() {
            let x: f64 = field.trim().parse().map_err(|_| {
                at(
                    line_no,
                    c + 1,
                    format!(
                        "`{}` is not a number (column `{}`)",
                        field.trim(),
                        COLUMNS[c]
                    ),
                )
            })?;
            if !x.is_finite() {
                return Err(at(
                    line_no,
                    c + 1,
                    format!("{x} in column `{}`: every value must be finite", COLUMNS[c]),
                ));
            }
            let limit = if c == 1 { MAX_COMMAND } else { MAX_ANGLE_RAD };
            if c % 2 == 1 && x.abs() > limit {
                return Err(at(
                    line_no,
                    c + 1,
                    format!(
                        "{x} in column `{}` is beyond {limit}: not a value this recording can hold",
                        COLUMNS[c]
                    ),
                ));
            }
            *slot = x;
        }
        let expected = samples.len() as f64;
        for c in [0, 2, 4, 6] {
            if v[c] != expected {
                return Err(at(
                    line_no,
                    c + 1,
                    format!(
                        "sample index {} where {expected} was expected (column `{}`): the rows \
                         must be consecutive 1 kHz samples from 0",
                        v[c], COLUMNS[c]
                    ),
                ));
            }
        }
        let implied = v[5] - v[3];
        if (v[7] - implied).abs() > ERROR_COLUMN_TOLERANCE_RAD {
            return Err(at(
                line_no,
                8,
                format!(
                    "the error {} is not reference - envelope = {implied:.5} (columns 4, 6, 8 \
                     must be envelope, reference, error)",
                    v[7]
                ),
            ));
        }
        samples.push(RecordedSample {
            command: v[1],
            envelope_rad: v[3],
            reference_rad: v[5],
            error_rad: v[7],
        });
    }
    if samples.len() < MIN_ROWS {
        return Err(at(
            samples.len() + 2,
            1,
            format!(
                "{} rows: a recorded trial has at least {MIN_ROWS} (1 s at 1 kHz)",
                samples.len()
            ),
        ));
    }
    Ok(RecordedTrial {
        origin,
        sample_rate_hz: SAMPLE_RATE_HZ,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = " - Controller, - Controller, - measured bending Angle, - measured bending Angle, - Bending angle reference, - Bending angle reference, - error, - error";

    /// `rows` rows of a valid recording (command 0.8, envelope 0.5, reference 0.6).
    fn text(rows: usize) -> String {
        let mut s = format!("{HEADER}\n");
        for k in 0..rows {
            s.push_str(&format!("{k},0.8,{k},0.5,{k},0.6,{k},0.1\n"));
        }
        s
    }

    #[test]
    fn extra_columns_and_values_no_recording_holds_are_refused_with_row_and_column() {
        let ok = text(1200);
        let nine = ok.replacen(
            "\n5,0.8,5,0.5,5,0.6,5,0.1\n",
            "\n5,0.8,5,0.5,5,0.6,5,0.1,7\n",
            1,
        );
        let e = parse("r.csv".into(), &nine).unwrap_err().to_string();
        assert!(e.contains("r.csv:7:9:"), "{e}");
        let huge = ok.replacen(
            "\n5,0.8,5,0.5,5,0.6,5,0.1\n",
            "\n5,0.8,5,1e308,5,0.6,5,-1e308\n",
            1,
        );
        let e = parse("r.csv".into(), &huge).unwrap_err().to_string();
        assert!(e.contains("r.csv:7:4:") && e.contains("beyond"), "{e}");
        let command = ok.replacen("\n5,0.8,", "\n5,800.0,", 1);
        let e = parse("r.csv".into(), &command).unwrap_err().to_string();
        assert!(e.contains("r.csv:7:2:"), "{e}");
    }

    fn refusal(text: &str) -> (usize, usize, String) {
        match parse("rec.csv".into(), text) {
            Err(RecordingError::At {
                line,
                column,
                message,
                ..
            }) => (line, column, message),
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn a_valid_recording_reads_at_one_kilohertz() {
        let r = parse("rec.csv".into(), &text(1500)).unwrap();
        assert_eq!(r.samples.len(), 1500);
        assert!((r.duration_s() - 1.5).abs() < 1e-12);
        assert_eq!(r.samples[7].envelope_rad, 0.5);
    }

    #[test]
    fn each_kind_of_bad_row_is_named_by_line_and_column() {
        let mut t = text(1500);
        t = t.replacen("12,0.5,12", "12,nan,12", 1);
        let (line, column, m) = refusal(&t);
        assert_eq!((line, column), (14, 4), "{m}");
        assert!(m.contains("envelope"), "{m}");
        let t = text(1500).replacen("40,0.8,40,0.5,40,0.6,40,0.1", "40,0.8,40,0.5", 1);
        let (line, column, m) = refusal(&t);
        assert_eq!((line, column), (42, 5), "{m}");
        assert!(m.contains("truncated"), "{m}");
        let t = text(1500).replacen("\n77,", "\n78,", 1);
        let (line, column, m) = refusal(&t);
        assert_eq!((line, column), (79, 1), "{m}");
        assert!(m.contains("consecutive"), "{m}");
        let t = text(1500).replacen("9,0.8,9,0.5,9,0.6,9,0.1", "9,0.8,9,0.5,9,0.6,9,0.2", 1);
        let (line, column, _) = refusal(&t);
        assert_eq!((line, column), (11, 8));
        let t = text(1500).replacen("5,0.8", "5,zero", 1);
        assert_eq!(refusal(&t).0, 7);
    }

    #[test]
    fn a_short_or_headless_file_is_refused() {
        assert!(refusal(&text(10)).2.contains("at least 1000"));
        assert_eq!(refusal("").0, 1);
        assert!(refusal("a,b,c\n").2.contains("names 3 columns"));
    }
}
