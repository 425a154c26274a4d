//! The recording of one trial: every signal at its own rate, in one MCAP file.
//!
//! | topic | fields | rate |
//! | --- | --- | --- |
//! | `/controller` | envelope, reference, error, F, command, PID and learning terms | `outputs.signal_rate_hz` (at most the control rate) |
//! | `/sensor/bend` | held sample, true angle over the sensor span | the sensor's update rate |
//! | `/pneumatics` | chamber and tank gauge pressures, active moment, the four valve states | `outputs.signal_rate_hz` |
//! | `/sensor/force_torque` | F/T wrench (sensor frame) | the F/T rate, at most `outputs.signal_rate_hz` |
//! | `/body/scene` | the rod midline (foxglove.SceneUpdate) | `outputs.scene_rate_hz` |
//! | `/flow/grid` | the resolved flow field (foxglove.Grid: vorticity_1_s, ux_m_s, uy_m_s, pressure_pa per cell, FLOAT32) | `outputs.snapshot_rate_hz`, only with a flow model that has a field |
//! | `/flow/snapshot` | the frame index of each grid (`{"t", "frame"}`), to find it in the `.npy` stacks | with `/flow/grid` |
//!
//! The grid lies in the frame of `/body/scene` (`tank`: x downstream from the mast's head
//! clamp, y lateral), its pose at the corner of cell (0, 0) that the flow model reports
//! ([`FieldGrid::origin_m`]). Beside `<trial>.mcap` the same frames go to
//! `<trial>_t.npy` (`<f8`, `(frames,)`, the flow model's times [s]) and one
//! `<trial>_<field>.npy` per field (`<f4`, `(frames, ny, nx)`, x fastest), as the channel
//! study writes them ([`super::snapshots`]). Frames stream to disk as they come (one frame in
//! memory); the channels and the `.npy` files appear with the first frame, so a trial in a
//! flow without a field (the reduced-order model) records neither.

use super::mcap_file::{ChannelId, McapRecorder, Polyline, RecordError};
use super::snapshots::{SnapshotGrid, SnapshotSeries};
use flowtank_cosim::{Stage, Tick};
use flowtank_seam::{FieldFrame, FieldGrid};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The fields of `/flow/grid` and of the trial's `.npy` stacks, in this order.
pub const FLOW_FIELDS: [&str; 4] = ["vorticity_1_s", "ux_m_s", "uy_m_s", "pressure_pa"];

/// The channels of a frame in the order of [`FLOW_FIELDS`], or the first one it lacks.
fn flow_fields(frame: &FieldFrame) -> Result<[&[f32]; 4], &'static str> {
    let get = |name| frame.channel(name).ok_or(name);
    Ok([
        get(FLOW_FIELDS[0])?,
        get(FLOW_FIELDS[1])?,
        get(FLOW_FIELDS[2])?,
        get(FLOW_FIELDS[3])?,
    ])
}

/// The recorded grid of a frame: one plane (a 3D frame is refused with the reason).
fn plane_grid(grid: &FieldGrid) -> Result<SnapshotGrid, String> {
    let [nx, ny, nz] = grid.cells;
    if nz != 1 {
        return Err(format!(
            "a flow field of {nx} x {ny} x {nz} cells: the trial recording holds one plane"
        ));
    }
    Ok(SnapshotGrid {
        nx,
        ny,
        dx_m: grid.spacing_m,
        origin_m: [grid.origin_m[0], grid.origin_m[1]],
    })
}

/// Writes one trial.
pub struct TrialRecorder {
    file: McapRecorder,
    controller: ChannelId,
    bend: ChannelId,
    pneumatics: ChannelId,
    force_torque: ChannelId,
    scene: ChannelId,
    scene_period_s: f64,
    next_scene_s: f64,
    signal_period_s: f64,
    next_signal_s: f64,
    last_bend_sample_s: f64,
    last_ft_sample_s: f64,
    /// Where the `.npy` stacks go and their file-name stem (the MCAP file's).
    npy_dir: PathBuf,
    npy_stem: String,
    snapshot_rate_hz: f64,
    /// Index of the next flow frame on the clock `k / snapshot_rate_hz`.
    next_snapshot: u64,
    /// Created with the first flow frame.
    flow: Option<SnapshotSeries>,
}

fn flag(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

impl TrialRecorder {
    /// Creates the file and its channels; `metadata` goes into an MCAP metadata record.
    /// `snapshot_rate_hz` is the rate of the flow-field frames (0 or below: none); their
    /// channels and `.npy` files (named after `path`, beside it) appear with the first frame.
    pub fn create(
        path: &Path,
        signal_rate_hz: f64,
        scene_rate_hz: f64,
        snapshot_rate_hz: f64,
        metadata: BTreeMap<String, String>,
    ) -> Result<Self, RecordError> {
        let mut file = McapRecorder::create(path)?;
        let controller = file.add_signal_channel(
            "/controller",
            &[
                "closed_loop",
                "envelope_rad",
                "reference_rad",
                "error_rad",
                "feedback",
                "command",
                "pid_term",
                "learning_term",
            ],
        )?;
        let bend = file.add_signal_channel("/sensor/bend", &["angle_rad", "true_angle_rad"])?;
        let pneumatics = file.add_signal_channel(
            "/pneumatics",
            &[
                "left_gauge_pa",
                "right_gauge_pa",
                "tank_gauge_pa",
                "active_moment_n_m",
                "left_supply_open",
                "left_exhaust_open",
                "right_supply_open",
                "right_exhaust_open",
            ],
        )?;
        let force_torque = file.add_signal_channel(
            "/sensor/force_torque",
            &[
                "force_x_n",
                "force_y_n",
                "force_z_n",
                "torque_x_n_m",
                "torque_y_n_m",
                "torque_z_n_m",
            ],
        )?;
        let scene = file.add_scene_channel("/body/scene")?;
        file.write_metadata("trial", metadata)?;
        Ok(Self {
            file,
            controller,
            bend,
            pneumatics,
            force_torque,
            scene,
            // A rate of 0 (or below) records no scene; the campaign refuses it before this.
            scene_period_s: if scene_rate_hz > 0.0 {
                1.0 / scene_rate_hz
            } else {
                f64::INFINITY
            },
            next_scene_s: 0.0,
            // Likewise 0 records no signals; a rate above the control rate keeps every tick.
            signal_period_s: if signal_rate_hz > 0.0 {
                1.0 / signal_rate_hz
            } else {
                f64::INFINITY
            },
            next_signal_s: 0.0,
            last_bend_sample_s: f64::NEG_INFINITY,
            last_ft_sample_s: f64::NEG_INFINITY,
            npy_dir: path.parent().map_or_else(PathBuf::new, Path::to_path_buf),
            npy_stem: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            snapshot_rate_hz: if snapshot_rate_hz.is_finite() {
                snapshot_rate_hz
            } else {
                0.0
            },
            next_snapshot: 0,
            flow: None,
        })
    }

    /// Whether the flow field after the tick that starts at `time_s` is due (on the clock
    /// `k / outputs.snapshot_rate_hz`, the first at 0).
    pub fn wants_flow_field(&self, time_s: f64) -> bool {
        // A millionth of a frame of slack: tick times are k dt_c, rounded.
        self.snapshot_rate_hz > 0.0
            && time_s * self.snapshot_rate_hz + 1e-6 >= self.next_snapshot as f64
    }

    /// Records the flow field after the tick that started at `time_s`, stamped with the flow
    /// model's time `frame.time_s`. The first frame fixes the grid; a later frame on another
    /// grid, a frame without one of [`FLOW_FIELDS`] or of more than one plane is an error that
    /// writes nothing.
    pub fn record_flow_field(
        &mut self,
        time_s: f64,
        frame: &FieldFrame,
    ) -> Result<(), RecordError> {
        let content = |detail: String| RecordError::Content {
            path: self.npy_dir.join(&self.npy_stem),
            detail,
        };
        let grid = plane_grid(&frame.grid).map_err(content)?;
        let fields = flow_fields(frame).map_err(|name| {
            content(format!(
                "the flow field has no `{name}` channel (it has {:?})",
                frame.channel_names().collect::<Vec<_>>()
            ))
        })?;
        let series = match &mut self.flow {
            Some(series) => {
                if series.grid() != grid {
                    return Err(RecordError::Content {
                        path: self.npy_dir.join(&self.npy_stem),
                        detail: format!(
                            "the flow grid changed from {:?} to {grid:?} within the trial",
                            series.grid()
                        ),
                    });
                }
                series
            }
            None => self.flow.insert(SnapshotSeries::create(
                &mut self.file,
                &self.npy_dir,
                &self.npy_stem,
                grid,
                &FLOW_FIELDS,
            )?),
        };
        series.write(&mut self.file, frame.time_s, &fields)?;
        // The next frame on the clock after this tick (a rate above the control rate keeps
        // every tick).
        self.next_snapshot = (time_s * self.snapshot_rate_hz + 1e-6).floor().max(0.0) as u64 + 1;
        Ok(())
    }

    /// Flow-field frames recorded so far.
    pub fn flow_frames(&self) -> usize {
        self.flow.as_ref().map_or(0, SnapshotSeries::frames)
    }

    /// Records one controller tick.
    pub fn record(&mut self, tick: &Tick<'_>) -> Result<(), RecordError> {
        let t = tick.time_s;
        let c = tick.controller;
        let p = tick.plant;
        if p.bend_sample.sample_time_s > self.last_bend_sample_s {
            self.last_bend_sample_s = p.bend_sample.sample_time_s;
            self.file.write_signals(
                self.bend,
                p.bend_sample.sample_time_s,
                &[p.bend_sample.angle_rad, p.true_bending_angle_rad],
            )?;
        }
        // Small tolerance so that a rate equal to the control rate keeps every tick.
        if t + 1e-9 >= self.next_signal_s {
            self.next_signal_s += self.signal_period_s;
            let s = &c.tracking.signals;
            self.file.write_signals(
                self.controller,
                t,
                &[
                    flag(tick.stage == Stage::ClosedLoop),
                    c.envelope_rad,
                    s.reference_rad,
                    s.error_rad,
                    s.feedback,
                    c.command,
                    c.tracking.pid_term,
                    c.tracking.learning_term,
                ],
            )?;
            let v = c.valves;
            self.file.write_signals(
                self.pneumatics,
                t,
                &[
                    p.chamber_gauge_pa[0],
                    p.chamber_gauge_pa[1],
                    p.tank_gauge_pa,
                    p.active_moment_n_m,
                    flag(v.left_supply_open),
                    flag(v.left_exhaust_open),
                    flag(v.right_supply_open),
                    flag(v.right_exhaust_open),
                ],
            )?;
            if p.wrench.sample_time_s > self.last_ft_sample_s {
                self.last_ft_sample_s = p.wrench.sample_time_s;
                let (f, m) = (p.wrench.force_n, p.wrench.torque_n_m);
                self.file.write_signals(
                    self.force_torque,
                    p.wrench.sample_time_s,
                    &[f[0], f[1], f[2], m[0], m[1], m[2]],
                )?;
            }
        }
        if t >= self.next_scene_s {
            self.next_scene_s += self.scene_period_s;
            self.file.write_polyline(
                self.scene,
                t,
                &Polyline {
                    frame: "tank",
                    id: "midline",
                    points_m: tick.midline_m,
                    thickness_m: 0.004,
                    rgba: [0.95, 0.45, 0.1, 1.0],
                },
            )?;
        }
        Ok(())
    }

    /// Closes the file and the `.npy` stacks (all of them even if one fails; the first error
    /// is returned). Dropping the recorder instead also leaves readable files.
    pub fn finish(self) -> Result<(), RecordError> {
        let stacks = self.flow.map(SnapshotSeries::finish).transpose();
        let file = self.file.finish();
        stacks?;
        file
    }

    /// Gives up the recording after a failed write (a full disk): the MCAP file is removed
    /// (see [`McapRecorder::discard`]); the `.npy` stacks are closed, each holding the frames
    /// written whole before the failure (their header counts only those). Returns the
    /// recording's path, for the message that says it was not kept.
    pub fn discard(self) -> PathBuf {
        let path = self.file.path().to_owned();
        if let Some(flow) = self.flow {
            let _ = flow.finish();
        }
        self.file.discard();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flowtank_seam::FieldChannel;

    fn frame(cells: [usize; 3], names: &[&'static str]) -> FieldFrame {
        let n = cells.iter().product();
        FieldFrame {
            time_s: 0.0,
            grid: FieldGrid {
                cells,
                spacing_m: 1e-3,
                origin_m: [0.0; 3],
            },
            channels: names
                .iter()
                .enumerate()
                .map(|(k, &name)| FieldChannel {
                    name,
                    values: vec![k as f32; n],
                })
                .collect(),
        }
    }

    #[test]
    fn the_recorded_fields_are_picked_by_name_in_the_recording_order() {
        let f = frame(
            [2, 2, 1],
            &["pressure_pa", "ux_m_s", "uy_m_s", "vorticity_1_s"],
        );
        let fields = flow_fields(&f).unwrap();
        // FLOW_FIELDS: vorticity, ux, uy, pressure
        let first: Vec<f32> = fields.iter().map(|c| c[0]).collect();
        assert_eq!(first, [3.0, 1.0, 2.0, 0.0]);
        assert_eq!(
            flow_fields(&frame([2, 2, 1], &["ux_m_s"])),
            Err("vorticity_1_s")
        );
    }

    #[test]
    fn a_field_of_more_than_one_plane_is_refused_with_its_shape() {
        let grid = frame([4, 3, 2], &[]).grid;
        let e = plane_grid(&grid).unwrap_err();
        assert!(e.contains("4 x 3 x 2"), "{e}");
        let plane = plane_grid(&frame([4, 3, 1], &[]).grid).unwrap();
        assert_eq!((plane.nx, plane.ny), (4, 3));
    }
}
