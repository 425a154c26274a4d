//! The campaign's journal: every finished trial's result, each in its own file written
//! atomically (a temporary name, synced, renamed) the moment the trial ends, beside the
//! scenario as it was run. A run killed at any point keeps every trial that finished before;
//! `flowtank run --resume DIR` reads the journal back and runs only the trials it lacks, with
//! the same seeds, so the outputs equal an uninterrupted run's.
//!
//! Layout: `DIR/journal/scenario.toml` (the scenario's text) and
//! `DIR/journal/trial-NNNNNN.json` (one [`TrialResult`], its per-sample window errors and
//! figure series included, f64 written in the shortest form that reads back exactly).

use super::results::FigureSeries;
use super::{TrialResult, TrialSpec};
use crate::analysis::bumps::BumpMetrics;
use crate::analysis::strouhal::SwimMetrics;
use crate::analysis::wake::WakeMetrics;
use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Folder of the journal inside a run's output folder.
pub const JOURNAL_DIR: &str = "journal";
/// The scenario as run, inside the journal.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// Why the journal could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    #[error("cannot write the journal file {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot read the journal {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("the journal file {path} is not a trial's result: {detail}")]
    Malformed { path: PathBuf, detail: String },
}

/// One journal file: a [`TrialResult`] with everything the report needs.
#[derive(Debug, Serialize, Deserialize)]
struct Entry {
    spec: TrialSpec,
    status: String,
    failure: Option<String>,
    /// None for a failed trial (no warm-up length).
    warmup_s: Option<f64>,
    warmup_steady: bool,
    rmse_rad: Option<f64>,
    /// Absent from the journals of earlier versions, which then read back without it.
    #[serde(default)]
    swim: SwimMetrics,
    /// Absent from the journals of earlier versions, which then read back without it.
    #[serde(default)]
    bumps: BumpMetrics,
    #[serde(default)]
    wake: WakeMetrics,
    #[serde(default)]
    recording_error: Option<String>,
    window_errors_rad: Vec<f64>,
    series_time_s: Vec<f64>,
    series_bending_angle_rad: Vec<f64>,
    series_envelope_rad: Vec<f64>,
    series_reference_rad: Vec<f64>,
}

impl Entry {
    fn of(r: &TrialResult) -> Self {
        Self {
            spec: r.spec.clone(),
            status: r.status.to_owned(),
            failure: r.failure.clone(),
            warmup_s: r.warmup_s.is_finite().then_some(r.warmup_s),
            warmup_steady: r.warmup_steady,
            rmse_rad: r.rmse_rad,
            swim: r.swim.clone(),
            bumps: r.bumps.clone(),
            wake: r.wake.clone(),
            recording_error: r.recording_error.clone(),
            window_errors_rad: r.window_errors_rad.clone(),
            series_time_s: r.series.time_s.clone(),
            series_bending_angle_rad: r.series.bending_angle_rad.clone(),
            series_envelope_rad: r.series.envelope_rad.clone(),
            series_reference_rad: r.series.reference_rad.clone(),
        }
    }

    fn into_result(self) -> Result<TrialResult, String> {
        let status = match self.status.as_str() {
            "completed" => "completed",
            "failed" => "failed",
            "cancelled" => "cancelled",
            other => return Err(format!("unknown status `{other}`")),
        };
        Ok(TrialResult {
            spec: self.spec,
            status,
            failure: self.failure,
            warmup_s: self.warmup_s.unwrap_or(f64::NAN),
            warmup_steady: self.warmup_steady,
            rmse_rad: self.rmse_rad,
            swim: self.swim,
            bumps: self.bumps,
            wake: self.wake,
            recording_error: self.recording_error,
            window_errors_rad: self.window_errors_rad,
            series: FigureSeries {
                time_s: self.series_time_s,
                bending_angle_rad: self.series_bending_angle_rad,
                envelope_rad: self.series_envelope_rad,
                reference_rad: self.series_reference_rad,
            },
        })
    }
}

/// The journal of one run's output folder.
#[derive(Debug, Clone)]
pub struct Journal {
    dir: PathBuf,
}

impl Journal {
    /// The journal inside `out_dir` (nothing is written yet).
    #[must_use]
    pub fn in_folder(out_dir: &Path) -> Self {
        Self {
            dir: out_dir.join(JOURNAL_DIR),
        }
    }

    /// Starts the journal: creates its folder and writes the scenario's text. A new run
    /// (`resuming` false) first removes the trials an earlier run left there, so that no
    /// stale result is ever mixed into this one's.
    ///
    /// # Errors
    /// The folder or a file cannot be written or removed.
    pub fn start(&self, scenario_text: &str, resuming: bool) -> Result<(), JournalError> {
        let write_err = |source| JournalError::Write {
            path: self.dir.clone(),
            source,
        };
        std::fs::create_dir_all(&self.dir).map_err(write_err)?;
        if !resuming {
            for entry in std::fs::read_dir(&self.dir).map_err(write_err)? {
                let path = entry.map_err(write_err)?.path();
                if path
                    .file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("trial-"))
                {
                    std::fs::remove_file(&path).map_err(write_err)?;
                }
            }
        }
        let path = self.dir.join(SCENARIO_FILE);
        write_atomically(&path, scenario_text.as_bytes())
            .map_err(|source| JournalError::Write { path, source })
    }

    /// Records a finished trial (cancelled ones are not kept: a resume runs them again).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn record(&self, result: &TrialResult) -> Result<(), JournalError> {
        if result.status == "cancelled" {
            return Ok(());
        }
        let path = self
            .dir
            .join(format!("trial-{:06}.json", result.spec.index));
        // serde_json writes every finite f64 in the shortest form that reads back exactly
        let text = serde_json::to_vec(&Entry::of(result)).map_err(|e| JournalError::Write {
            path: path.clone(),
            source: std::io::Error::other(e),
        })?;
        write_atomically(&path, &text).map_err(|source| JournalError::Write { path, source })
    }

    /// Where the journal keeps the scenario.
    #[must_use]
    pub fn scenario_path(&self) -> PathBuf {
        self.dir.join(SCENARIO_FILE)
    }

    /// The scenario's text as run.
    ///
    /// # Errors
    /// No journal in the folder.
    pub fn scenario_text(&self) -> Result<String, JournalError> {
        let path = self.dir.join(SCENARIO_FILE);
        std::fs::read_to_string(&path).map_err(|source| JournalError::Read { path, source })
    }

    /// Every trial the journal holds, by index.
    ///
    /// # Errors
    /// The folder cannot be read, or a file is not a trial's result.
    pub fn results(&self) -> Result<Vec<TrialResult>, JournalError> {
        let read_err = |source| JournalError::Read {
            path: self.dir.clone(),
            source,
        };
        let mut out = Vec::new();
        for entry in std::fs::read_dir(&self.dir).map_err(read_err)? {
            let path = entry.map_err(read_err)?.path();
            let is_trial = path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("trial-") && n.ends_with(".json"));
            if !is_trial {
                continue;
            }
            let bytes = std::fs::read(&path).map_err(|source| JournalError::Read {
                path: path.clone(),
                source,
            })?;
            let result = serde_json::from_slice::<Entry>(&bytes)
                .map_err(|e| e.to_string())
                .and_then(Entry::into_result)
                .map_err(|detail| JournalError::Malformed {
                    path: path.clone(),
                    detail,
                })?;
            out.push(result);
        }
        out.sort_by_key(|r| r.spec.index);
        Ok(out)
    }
}

/// Writes `bytes` to `path` through a temporary name in the same folder, synced before the
/// rename, so that `path` holds either its old content or all of the new.
///
/// # Errors
/// The temporary file cannot be written, synced or renamed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp_name = path.as_os_str().to_owned();
    tmp_name.push(".tmp");
    let tmp = PathBuf::from(tmp_name);
    let written = std::fs::File::create(&tmp).and_then(|mut file| {
        file.write_all(bytes)?;
        file.sync_all()
    });
    let renamed = written.and_then(|()| std::fs::rename(&tmp, path));
    if renamed.is_err() {
        // a full disk leaves no half-written temporary file behind
        let _ = std::fs::remove_file(&tmp);
    }
    renamed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(index: usize) -> TrialSpec {
        TrialSpec {
            index,
            condition: 0,
            flow_speed_cm_s: 0.0,
            controller: 0,
            controller_name: "PID".into(),
            repetition: index,
            start_phase_s: 0.1 * index as f64,
            sensor_seed: 11,
            force_torque_seed: 12,
            pressure_disturbance_seed: 13,
            turbulence_seed: 14,
        }
    }

    #[test]
    fn results_read_back_exactly_and_cancelled_trials_are_not_kept() {
        let dir = std::env::temp_dir().join(format!("flowtank-journal-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let j = Journal::in_folder(&dir);
        j.start("name = \"x\"\n", false).unwrap();
        let done = TrialResult {
            spec: spec(1),
            status: "completed",
            failure: None,
            warmup_s: 10.0,
            warmup_steady: true,
            rmse_rad: Some(0.1 + 0.2),
            swim: SwimMetrics {
                flapping_periods: 11,
                flapping_frequency_hz: Some(1.2 + 1e-15),
                tail_excursion_m: Some(0.1 / 3.0),
                strouhal: None,
                strouhal_note: Some("U = 0: no free stream".into()),
                mean_thrust_n: Some(-2e-300),
                yaw_torque_amplitude_n_m: Some(5e-324),
                ..SwimMetrics::default()
            },
            bumps: BumpMetrics {
                bump_harmonics: Some(3),
                bump_band_power_rad2: Some(1.0 / 7.0),
                bump_strongest_hz: Some(0.35 + 1e-16),
                bump_note: Some("the fit leaves".into()),
                ..BumpMetrics::default()
            },
            wake: WakeMetrics {
                wake_frames: Some(200),
                wake_frequencies_hz: Some(vec![1.2 + 1e-15, 2.4]),
                wake_width_m: Some(0.1 / 3.0),
                ..WakeMetrics::default()
            },
            recording_error: Some("cannot write the recording x.mcap: disk full".into()),
            window_errors_rad: vec![1.0 / 3.0, -2e-300, 5e-324],
            series: FigureSeries {
                time_s: vec![0.0, 0.01],
                bending_angle_rad: vec![0.3, std::f64::consts::PI],
                envelope_rad: vec![0.6, 0.61],
                reference_rad: vec![0.6, 0.600_000_000_000_000_1],
            },
        };
        let failed = TrialResult {
            spec: spec(0),
            status: "failed",
            failure: Some("diverged at 1.2 s".into()),
            warmup_s: f64::NAN,
            warmup_steady: false,
            rmse_rad: None,
            swim: SwimMetrics::default(),
            bumps: BumpMetrics::default(),
            wake: WakeMetrics::default(),
            recording_error: None,
            window_errors_rad: Vec::new(),
            series: FigureSeries::default(),
        };
        let cancelled = TrialResult {
            spec: spec(2),
            status: "cancelled",
            ..failed.clone()
        };
        for r in [&done, &failed, &cancelled] {
            j.record(r).unwrap();
        }
        let back = j.results().unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].spec, failed.spec);
        assert!(back[0].warmup_s.is_nan() && back[0].failure == failed.failure);
        let b = &back[1];
        assert_eq!(b.spec, done.spec);
        assert_eq!(b.rmse_rad, done.rmse_rad);
        assert_eq!(b.window_errors_rad, done.window_errors_rad);
        assert_eq!(b.series.reference_rad, done.series.reference_rad);
        assert_eq!(b.recording_error, done.recording_error);
        assert_eq!(b.swim, done.swim);
        assert_eq!(b.bumps, done.bumps);
        assert_eq!(b.wake, done.wake);
        assert_eq!(j.scenario_text().unwrap(), "name = \"x\"\n");
        // resuming keeps them; a new run in the same folder starts empty
        j.start("name = \"x\"\n", true).unwrap();
        assert_eq!(j.results().unwrap().len(), 2);
        j.start("name = \"y\"\n", false).unwrap();
        assert!(j.results().unwrap().is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_journal_entry_without_the_swimming_or_bump_metrics_still_reads() {
        // what earlier versions wrote: no `swim`, no `bumps`
        let mut v = serde_json::to_value(Entry::of(&TrialResult {
            spec: spec(3),
            status: "completed",
            failure: None,
            warmup_s: 4.0,
            warmup_steady: true,
            rmse_rad: Some(0.02),
            swim: SwimMetrics::default(),
            bumps: BumpMetrics::default(),
            wake: WakeMetrics::default(),
            recording_error: None,
            window_errors_rad: vec![0.01],
            series: FigureSeries::default(),
        }))
        .unwrap();
        v.as_object_mut().unwrap().remove("swim");
        v.as_object_mut().unwrap().remove("bumps");
        v.as_object_mut().unwrap().remove("wake");
        let r = serde_json::from_value::<Entry>(v)
            .unwrap()
            .into_result()
            .unwrap();
        assert_eq!(r.rmse_rad, Some(0.02));
        assert_eq!(r.swim, SwimMetrics::default());
        assert_eq!(r.bumps, BumpMetrics::default());
        assert_eq!(r.wake, WakeMetrics::default());
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn a_failed_atomic_write_leaves_no_temporary_file() {
        // /dev/full refuses every write with ENOSPC, as a full disk does
        let dir = std::env::temp_dir().join(format!("flowtank-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trials.csv");
        std::os::unix::fs::symlink("/dev/full", dir.join("trials.csv.tmp")).unwrap();
        let e = write_atomically(&path, b"index\n0\n").unwrap_err();
        assert_eq!(e.raw_os_error(), Some(28), "{e}"); // ENOSPC
        assert!(!path.exists());
        assert!(std::fs::symlink_metadata(dir.join("trials.csv.tmp")).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
