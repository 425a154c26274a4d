//! The fuzzing corpora (fuzz/corpus/, kept by `cargo +nightly fuzz run`, minimised with
//! `-merge=1`) replayed through the same calls as the fuzz targets on the stable toolchain:
//! every input that once found a crash, and every input that reached new code, still gives
//! an error or a result and never a panic.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm::BackendChoice;
use std::path::{Path, PathBuf};

fn corpus(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no corpus in {}", dir.display());
    files
}

#[test]
fn every_scenario_in_the_corpus_is_checked_or_refused_without_a_panic() {
    for path in corpus("scenario") {
        let bytes = std::fs::read(&path).unwrap();
        if let Ok(text) = std::str::from_utf8(&bytes)
            && let Ok(loaded) =
                flowtank::scenario::LoadedScenario::from_text("fuzz.toml".into(), text.into())
        {
            let _ = loaded.check(Some(BackendChoice::Cpu));
        }
    }
}

#[test]
fn every_recording_in_the_corpus_is_read_or_refused_without_a_panic() {
    for path in corpus("recording_csv") {
        let bytes = std::fs::read(&path).unwrap();
        if let Ok(text) = std::str::from_utf8(&bytes)
            && let Ok(trial) = flowtank::measured::RecordedTrial::from_text("fuzz.csv", text)
        {
            let _ = trial.events();
        }
    }
}

#[test]
fn every_npy_file_in_the_corpus_is_read_or_refused_without_a_panic() {
    for path in corpus("npy") {
        let bytes = std::fs::read(&path).unwrap();
        let _ = flowtank::record::parse_npy("fuzz.npy", &bytes);
    }
}
