//! The disk a run's flow-field snapshots will take, checked against the room the output folder
//! has before anything runs (a 600 x 300 lattice at 1 kHz for a 60 s trial writes 173 GB).
//!
//! The estimate counts only the `.npy` stacks, whose size is exact (16 bytes a cell a frame:
//! four float32 fields, [`OutputSpec::snapshot_rate_hz`](super::OutputSpec)); the MCAP files
//! (compressed, of unknown ratio) are not counted, so the check never refuses a run that fits.

use super::ScenarioError;
use super::checked::{CheckedScenario, Study};
use super::plant::FlowModelKind;

/// Bytes a snapshot frame takes per cell in the `.npy` stacks (four float32 fields).
pub const SNAPSHOT_BYTES_PER_CELL: u64 = 16;

/// What the snapshots of a run need.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SnapshotVolume {
    /// Runs that write snapshots (trials, or the channel study's speeds).
    pub runs: u64,
    /// Frames per run.
    pub frames_per_run: u64,
    /// Lattice cells per frame.
    pub cells: u64,
    /// Bytes of all of them; None beyond a 64-bit count.
    pub bytes: Option<u64>,
}

impl CheckedScenario {
    /// The snapshots this scenario will write (None: it writes none).
    #[must_use]
    pub fn snapshot_volume(&self) -> Option<SnapshotVolume> {
        let s = self.scenario();
        let rate = s.outputs.snapshot_rate_hz;
        if s.flow.model != FlowModelKind::Lbm || !s.outputs.mcap || rate <= 0.0 {
            return None;
        }
        let (runs, duration_s) = match self.study {
            Study::Trials => (
                (s.flow.speeds_cm_s.len() as u64)
                    .checked_mul(s.protocol.trials_per_condition as u64)?
                    .checked_mul(self.controllers.len() as u64)?,
                s.protocol.warmup.max_s + s.protocol.closed_loop_s,
            ),
            Study::Channel => (s.flow.speeds_cm_s.len() as u64, s.flow.lbm.duration_s),
            Study::Channel3 => return self.snapshot_volume_3d(),
        };
        let frames = (duration_s * rate).floor() + 1.0;
        let lbm = &s.flow.lbm;
        let along = (lbm.length_m * lbm.cells_across as f64 / lbm.width_m).round();
        if !(frames.is_finite() && along.is_finite() && frames < 1e18 && along < 1e18) {
            return None;
        }
        let (frames_per_run, along) = (frames as u64, along as u64);
        let cells = along.checked_mul(lbm.cells_across as u64)?;
        let bytes = runs
            .checked_mul(frames_per_run)
            .and_then(|n| n.checked_mul(cells))
            .and_then(|n| n.checked_mul(SNAPSHOT_BYTES_PER_CELL));
        Some(SnapshotVolume {
            runs,
            frames_per_run,
            cells,
            bytes,
        })
    }

    /// The 3D tank's snapshots: its planes (eight float32 fields, 32 bytes a cell) at
    /// `snapshot_rate_hz` and its whole fields at `volume_rate_hz` (32 bytes a cell in the
    /// `.npy` stacks and as many in the `.vti` files), expressed in 16-byte cells per frame.
    fn snapshot_volume_3d(&self) -> Option<SnapshotVolume> {
        let s = self.scenario();
        let lbm = &s.flow.lbm;
        let o = &s.outputs;
        let cells_of = |m: f64| {
            let n = (m * lbm.cells_across as f64 / lbm.width_m).round();
            (0.0..1e12).contains(&n).then_some(n as u64)
        };
        let (nx, ny, nz) = (
            cells_of(lbm.length_m)?,
            lbm.cells_across as u64,
            cells_of(lbm.depth_m?)?,
        );
        let frames = |rate: f64| {
            let f = (lbm.duration_s * rate).floor() + 1.0;
            (rate > 0.0 && f.is_finite() && f < 1e15).then_some(f as u64)
        };
        let plane_frames = if o.mcap {
            frames(o.snapshot_rate_hz)
        } else {
            None
        }
        .unwrap_or(0);
        let volume_frames = frames(o.volume_rate_hz).unwrap_or(0);
        if plane_frames + volume_frames == 0 {
            return None;
        }
        let xy = o.planes_z_m.len().max(1) as u64;
        let xz = o.planes_y_m.len().max(1) as u64;
        let plane_cells = nx
            .checked_mul(ny)?
            .checked_mul(xy)?
            .checked_add(nx.checked_mul(nz)?.checked_mul(xz)?)?;
        let volume_cells = nx.checked_mul(ny)?.checked_mul(nz)?;
        // 16-byte units: a plane cell is two (32 bytes), a volume cell four (npy and vti)
        let per_run = plane_frames
            .checked_mul(plane_cells)?
            .checked_mul(2)?
            .checked_add(volume_frames.checked_mul(volume_cells)?.checked_mul(4)?)?;
        let runs = s.flow.speeds_cm_s.len() as u64;
        let frames_per_run = plane_frames + volume_frames;
        Some(SnapshotVolume {
            runs,
            frames_per_run,
            cells: per_run / frames_per_run,
            bytes: runs
                .checked_mul(per_run)
                .and_then(|n| n.checked_mul(SNAPSHOT_BYTES_PER_CELL)),
        })
    }

    /// Refuses, at `outputs.snapshot_rate_hz`, snapshots that need more than `available_bytes`
    /// (the room of the output folder's file system).
    ///
    /// # Errors
    /// The snapshots would not fit, with the bytes they need and the bytes there are.
    pub fn check_snapshot_room(&self, available_bytes: u64) -> Result<(), ScenarioError> {
        let Some(v) = self.snapshot_volume() else {
            return Ok(());
        };
        if v.bytes.is_some_and(|b| b <= available_bytes) {
            return Ok(());
        }
        let need = v.bytes.map_or_else(
            || "more bytes than a 64-bit count holds".to_owned(),
            |b| format!("{b} bytes ({:.3} GB)", b as f64 / 1e9),
        );
        Err(self.error_at(
            "outputs.snapshot_rate_hz",
            format!(
                "{} Hz of flow-field snapshots make {} runs x {} frames x {} cells, which need \
                 {need} in the .npy stacks alone, and the output folder's file system has {} \
                 bytes ({:.3} GB) free: lower the rate, shorten the run, or set it to 0 (no \
                 snapshots)",
                self.scenario().outputs.snapshot_rate_hz,
                v.runs,
                v.frames_per_run,
                v.cells,
                available_bytes,
                available_bytes as f64 / 1e9
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::LoadedScenario;

    const TANK: &str = "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n\
        [flow]\nmodel = \"lbm\"\nspeeds_cm_s = [0.0, 10.0]\n[flow.lbm]\nbackend = \"cpu\"\n\
        length_m = 1.2\nwidth_m = 0.6\ncells_across = 50\n\
        [protocol]\ntrials_per_condition = 2\nclosed_loop_s = 30.0\n\
        [protocol.warmup]\nmax_s = 5.0\n[outputs]\nsnapshot_rate_hz = RATE\n[body]\ntime_step_s = 0.001\n";

    #[test]
    fn snapshots_that_do_not_fit_the_disk_are_refused_by_key_with_the_bytes() {
        let text = TANK.replace("RATE", "10.0");
        let checked = LoadedScenario::from_text("tank.toml".into(), text)
            .unwrap()
            .check(None)
            .unwrap();
        // 2 speeds x 2 trials x 1 controller; 35 s at 10 Hz and the first frame; 100 x 50 cells
        let v = checked.snapshot_volume().unwrap();
        assert_eq!((v.runs, v.frames_per_run, v.cells), (4, 351, 5000));
        let bytes = 4 * 351 * 5000 * 16;
        assert_eq!(v.bytes, Some(bytes));
        assert!(checked.check_snapshot_room(bytes).is_ok());
        let e = checked.check_snapshot_room(bytes - 1).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("outputs.snapshot_rate_hz"), "{e}");
        assert_eq!((e.line, e.column), (18, 20), "{e}");
        assert!(e.message.contains(&format!("{bytes} bytes")), "{e}");
        // none written at rate 0
        let off = LoadedScenario::from_text("tank.toml".into(), TANK.replace("RATE", "0.0"))
            .unwrap()
            .check(None)
            .unwrap();
        assert_eq!(off.snapshot_volume(), None);
        assert!(off.check_snapshot_room(0).is_ok());
    }
}
