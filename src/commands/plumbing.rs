//! What several commands share: where outputs go, the Ctrl-C flag, the worker count, the
//! progress bars' look.

use indicatif::ProgressStyle;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// `--out`, or `out/<scenario name>`.
pub fn output_dir(out: Option<&Path>, name: &str) -> PathBuf {
    out.map_or_else(|| PathBuf::from("out").join(name), Path::to_path_buf)
}

/// Proves that `dir` can be created and written (a probe file created and removed), so that
/// an output location that cannot take the results is refused before any work is done. What
/// the proof created is removed again: a run refused later (a bad recording, say) leaves no
/// empty folder behind.
pub fn writable_dir(dir: &Path) -> anyhow::Result<()> {
    use anyhow::Context;
    // the folders this proof creates, deepest last
    let mut created: Vec<&Path> = dir.ancestors().take_while(|p| !p.exists()).collect();
    created.reverse();
    let result = std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))
        .and_then(|()| {
            let probe = dir.join(format!(".flowtank-write-probe-{}", std::process::id()));
            std::fs::write(&probe, b"")
                .with_context(|| format!("the output folder {} is not writable", dir.display()))?;
            let _ = std::fs::remove_file(&probe);
            Ok(())
        });
    for folder in created.iter().rev() {
        let _ = std::fs::remove_dir(folder);
    }
    result
}

/// A flag that Ctrl-C sets, so that runs can close their files and report what they have.
pub fn cancel_on_ctrl_c() -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    // A second handler cannot be installed (e.g. in tests); Ctrl-C then stops the process.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    cancel
}

/// `--threads`, or every core; at least one.
pub fn requested_threads(threads: Option<usize>) -> usize {
    threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1)
}

/// A progress bar's style from `template` (the default bar should the template not parse).
pub fn bar_style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}

/// The bytes free to an unprivileged writer on the file system of `dir` (or of its nearest
/// existing folder above it, for a folder not yet created); None where it cannot be asked.
pub fn free_bytes(dir: &Path) -> Option<u64> {
    let existing = dir.ancestors().find(|p| p.exists())?;
    let stat = nix::sys::statvfs::statvfs(existing).ok()?;
    // fsblkcnt_t and c_ulong are not 64 bits on every target
    #[allow(clippy::useless_conversion)]
    u64::from(stat.blocks_available()).checked_mul(u64::from(stat.fragment_size()))
}
