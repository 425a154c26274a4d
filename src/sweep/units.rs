//! A sweep's folder: the plan, the scenario as written, one result folder per unit.
//!
//! ```text
//! DIR/plan.json                the manifest (plan.rs)
//! DIR/scenario.toml            the scenario as written: every unit's text is rebuilt from it
//! DIR/units/00007/             a finished (or failed) unit: `flowtank run`'s outputs and unit.json
//! DIR/units/.00007.partial-PID a unit being run (never read as a result)
//! ```
//!
//! A unit's folder appears in one rename when its run has ended, so a killed job loses only
//! the unit it was running, and a unit counts as done only if its `unit.json` carries the
//! plan's hash for it (a folder from another plan or flowtank version is run again).

use super::axes::Axes;
use super::plan::{Plan, resolve_point, unit_hash};
use crate::scenario::LoadedScenario;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What `unit.json` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitRecord {
    pub index: usize,
    pub hash: String,
    /// `finished` or `failed`.
    pub status: String,
    /// Why the unit failed (its run's error).
    pub error: Option<String>,
    /// Trials whose own status is `failed` (a diverged trial is a result, not a failed unit).
    pub failed_trials: usize,
    pub wall_s: f64,
    /// The host that ran it (`HOSTNAME`, or `SLURMD_NODENAME` under SLURM).
    pub host: Option<String>,
}

/// Where a unit stands.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitState {
    Finished(UnitRecord),
    Failed(UnitRecord),
    /// Never run, killed, or run under another plan.
    Missing,
}

/// A sweep's folder with its plan.
#[derive(Debug, Clone)]
pub struct SweepDir {
    pub dir: PathBuf,
    pub plan: Plan,
    /// The scenario as written (`scenario.toml`).
    pub scenario: LoadedScenario,
}

/// Zero-padded unit folder name.
#[must_use]
pub fn unit_name(index: usize) -> String {
    format!("{index:05}")
}

impl SweepDir {
    /// Writes a new sweep folder (`plan.json`, `scenario.toml`, `units/`) for `plan` of
    /// `scenario`; a folder holding another plan is refused, the same plan kept (its finished
    /// units with it).
    ///
    /// # Errors
    /// A message for a folder that cannot be written or that holds another sweep's plan.
    pub fn create(dir: &Path, plan: Plan, scenario: LoadedScenario) -> Result<Self, String> {
        let plan_path = dir.join("plan.json");
        if plan_path.exists() {
            let old = Self::open(dir)?;
            if old.plan != plan {
                return Err(format!(
                    "{} holds the plan of another sweep (or of another flowtank version): \
                     plan into a new folder",
                    dir.display()
                ));
            }
            return Ok(old);
        }
        std::fs::create_dir_all(dir.join("units"))
            .map_err(|e| format!("cannot create {}: {e}", dir.join("units").display()))?;
        write_atomically(&dir.join("scenario.toml"), scenario.text.as_bytes())?;
        // compact: a plan of 10,000 units stays about a megabyte
        let json = serde_json::to_vec(&plan).map_err(|e| e.to_string())?;
        write_atomically(&plan_path, &json)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            plan,
            scenario,
        })
    }

    /// Opens a sweep folder written by [`Self::create`].
    ///
    /// # Errors
    /// A message for a folder without a readable plan or scenario, or a scenario that no
    /// longer matches the plan's hash of it.
    pub fn open(dir: &Path) -> Result<Self, String> {
        let plan_path = dir.join("plan.json");
        let bytes = std::fs::read(&plan_path).map_err(|e| {
            format!(
                "cannot read {} (`flowtank sweep plan SCENARIO --out DIR` writes it): {e}",
                plan_path.display()
            )
        })?;
        let plan: Plan = serde_json::from_slice(&bytes)
            .map_err(|e| format!("{} is not a sweep plan: {e}", plan_path.display()))?;
        if plan.format != super::plan::PLAN_FORMAT {
            return Err(format!(
                "{} has plan format {}, this flowtank reads {}",
                plan_path.display(),
                plan.format,
                super::plan::PLAN_FORMAT
            ));
        }
        let scenario =
            LoadedScenario::from_file(&dir.join("scenario.toml")).map_err(|e| e.to_string())?;
        if super::plan::sha256_hex(scenario.text.as_bytes()) != plan.scenario_sha256 {
            return Err(format!(
                "{} was changed after planning: plan again",
                dir.join("scenario.toml").display()
            ));
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            plan,
            scenario,
        })
    }

    /// The folder of unit `index`'s result.
    #[must_use]
    pub fn unit_dir(&self, index: usize) -> PathBuf {
        self.dir.join("units").join(unit_name(index))
    }

    /// Unit `index`'s resolved scenario text, checked against the plan's hash.
    ///
    /// # Errors
    /// A message for an index outside the plan, a point that no longer resolves, or a hash
    /// that differs from the plan's (another flowtank version).
    pub fn unit_text(&self, index: usize) -> Result<String, String> {
        let unit = self.plan.units.get(index).ok_or(format!(
            "unit {index} is not in the plan (units 0 to {})",
            self.plan.units.len().saturating_sub(1)
        ))?;
        let axes = Axes::from_text(&self.scenario.text).map_err(|e| e.message)?;
        let base: toml::Table = toml::from_str(&self.scenario.text).map_err(|e| e.to_string())?;
        let resolved =
            resolve_point(&self.scenario, &base, &axes, index, None).map_err(|e| e.to_string())?;
        if unit_hash(&resolved.text) != unit.hash {
            return Err(format!(
                "unit {index} resolves to another scenario than the plan's (planned by flowtank \
                 {}, this is {}): plan again",
                self.plan.flowtank_version,
                env!("CARGO_PKG_VERSION")
            ));
        }
        Ok(resolved.text)
    }

    /// Where unit `index` stands.
    #[must_use]
    pub fn state(&self, index: usize) -> UnitState {
        let Some(unit) = self.plan.units.get(index) else {
            return UnitState::Missing;
        };
        let record = std::fs::read(self.unit_dir(index).join("unit.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<UnitRecord>(&b).ok());
        match record {
            Some(r) if r.hash == unit.hash && r.index == index => {
                if r.status == "finished" {
                    UnitState::Finished(r)
                } else {
                    UnitState::Failed(r)
                }
            }
            _ => UnitState::Missing,
        }
    }

    /// A fresh folder to run unit `index` in (removed first if a killed run left it).
    ///
    /// # Errors
    /// A message if it cannot be made.
    pub fn partial_dir(&self, index: usize) -> Result<PathBuf, String> {
        let dir = self.dir.join("units").join(format!(
            ".{}.partial-{}-{}",
            unit_name(index),
            host_name(),
            std::process::id()
        ));
        if dir.exists() {
            std::fs::remove_dir_all(&dir)
                .map_err(|e| format!("cannot remove {}: {e}", dir.display()))?;
        }
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        Ok(dir)
    }

    /// Ends unit `index`'s run in `partial`: writes `record` into it and renames it to the
    /// unit's folder, replacing an older result.
    ///
    /// # Errors
    /// A message if the record cannot be written or the folder renamed (the partial folder is
    /// left for the next run to remove).
    pub fn finish(&self, index: usize, partial: &Path, record: &UnitRecord) -> Result<(), String> {
        let json = serde_json::to_vec_pretty(record).map_err(|e| e.to_string())?;
        write_atomically(&partial.join("unit.json"), &json)?;
        let target = self.unit_dir(index);
        if target.exists() {
            // an older (failed, or other-plan) result: moved aside, then removed
            let aside = self.dir.join("units").join(format!(
                ".{}.old-{}-{}",
                unit_name(index),
                host_name(),
                std::process::id()
            ));
            std::fs::rename(&target, &aside)
                .map_err(|e| format!("cannot move {} aside: {e}", target.display()))?;
            let _ = std::fs::remove_dir_all(&aside);
        }
        std::fs::rename(partial, &target).map_err(|e| {
            format!(
                "cannot rename {} to {}: {e}",
                partial.display(),
                target.display()
            )
        })
    }

    /// Removes the folders that killed runs on this host left (`.NNNNN.partial-HOST-PID`,
    /// `.NNNNN.old-HOST-PID`) whose process is gone; returns how many. Another host's are
    /// left alone: on a shared filesystem its job may still be running.
    #[must_use]
    pub fn remove_stale_partials(&self) -> usize {
        let Ok(entries) = std::fs::read_dir(self.dir.join("units")) else {
            return 0;
        };
        let mut removed = 0;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let here = format!("-{}-", host_name());
            let pid = name
                .rsplit_once(&here)
                .filter(|(head, _)| head.ends_with(".partial") || head.ends_with(".old"))
                .and_then(|(_, p)| p.parse::<u32>().ok());
            if let Some(pid) = pid
                && name.starts_with('.')
                && !Path::new(&format!("/proc/{pid}")).exists()
                && std::fs::remove_dir_all(entry.path()).is_ok()
            {
                removed += 1;
            }
        }
        removed
    }
}

/// This machine's host name (`unknown` where it cannot be read).
#[must_use]
pub fn host_name() -> String {
    // '-' separates the name from the pid in the partial folders' names
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().replace(['/', '-', '.'], "_"))
        .ok()
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// Writes `bytes` to `path` through a temporary file and a rename.
///
/// # Errors
/// A message naming the file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write {}: {e}", path.display())
    })
}
