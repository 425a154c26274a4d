//! Field snapshots of a 2D flow (velocity, vorticity, ...) on a regular grid, written twice:
//! as `foxglove.Grid` messages in an MCAP file, to scrub through the wake in Foxglove's 3D
//! panel, and as one `.npy` stack per field, for analysis with NumPy.
//!
//! | file | content |
//! | --- | --- |
//! | `<dir>/<name>.mcap` | `/flow/grid` (`foxglove.Grid`, the fields interleaved per cell as FLOAT32), `/flow/snapshot` (JSON `{"t", "frame"}`, to seek by frame index) |
//! | `<dir>/<name>_<field>.npy` | `<f4`, shape `(frames, ny, nx)`, x fastest |
//! | `<dir>/<name>_t.npy` | `<f8`, shape `(frames,)`, the frame times [s] |
//!
//! The writer only receives plain slices; solvers never touch files. Dropping it without
//! [`SnapshotWriter::finish`] still leaves readable files (the `.npy` headers are rewritten
//! after every frame, and the MCAP writer closes its file when dropped); `finish` reports
//! the errors that dropping swallows.
//!
//! [`SnapshotSeries`] is the same series written into an MCAP file that someone else owns:
//! the trial recordings ([`super::trial::TrialRecorder`]) put `/flow/grid` and
//! `/flow/snapshot` beside the body's channels and the `.npy` stacks beside the MCAP file.
//! Frames stream to disk as they come: a series holds one frame's bytes at a time.

use super::mcap_file::{ChannelId, GridFrame, McapRecorder, RecordError};
use super::npy::{NpyDtype, NpyStackWriter};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Topic of the `foxglove.Grid` messages.
pub const GRID_TOPIC: &str = "/flow/grid";
/// Topic of the JSON frame index (`t`, `frame`).
pub const SNAPSHOT_TOPIC: &str = "/flow/snapshot";
/// Frame id of the grids: the tank frame of the trial recordings, so the wake lines up with
/// the body midline.
pub const SNAPSHOT_FRAME_ID: &str = "tank";

/// A regular grid of square cells in the tank's x-y plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SnapshotGrid {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Cell size [m].
    pub dx_m: f64,
    /// Corner of cell (0, 0) in the tank frame [m] (not its centre).
    pub origin_m: [f64; 2],
}

/// Where a grid's plane lies in the tank frame: the corner of its cell (0, 0) and its
/// rotation from the x-y plane (the 3D tank's x-y planes at a height, x-z planes along the
/// flow). The grid's own origin ([`SnapshotGrid::origin_m`]) is taken within this plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPose {
    /// Offset of the plane [m] (added to the grid's origin).
    pub offset_m: [f64; 3],
    /// Unit quaternion `[x, y, z, w]`.
    pub orientation_xyzw: [f64; 4],
}

impl GridPose {
    /// The tank's x-y plane (the 2D snapshots).
    pub const XY: Self = Self {
        offset_m: [0.0; 3],
        orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
    };

    /// The x-y plane at height `z_m`.
    #[must_use]
    pub const fn xy_at(z_m: f64) -> Self {
        Self {
            offset_m: [0.0, 0.0, z_m],
            orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
        }
    }

    /// The x-z plane at `y_m` (the grid's rows go up: a quarter turn about x).
    #[must_use]
    pub const fn xz_at(y_m: f64) -> Self {
        Self {
            offset_m: [0.0, y_m, 0.0],
            orientation_xyzw: [
                core::f64::consts::FRAC_1_SQRT_2,
                0.0,
                0.0,
                core::f64::consts::FRAC_1_SQRT_2,
            ],
        }
    }
}

/// The `.npy` files of a snapshot series.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SnapshotStackFiles {
    pub frames: usize,
    /// The frame times.
    pub times: PathBuf,
    /// One stack per field, in the order the fields were given.
    pub fields: Vec<PathBuf>,
}

/// The files of a finished snapshot series.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SnapshotFiles {
    pub frames: usize,
    pub mcap: PathBuf,
    /// The frame times.
    pub times: PathBuf,
    /// One stack per field, in the order the fields were given.
    pub fields: Vec<PathBuf>,
}

impl SnapshotFiles {
    /// Every path written: the MCAP file, the times, then the fields.
    pub fn paths(&self) -> Vec<&Path> {
        let mut paths = vec![self.mcap.as_path(), self.times.as_path()];
        paths.extend(self.fields.iter().map(PathBuf::as_path));
        paths
    }
}

/// Names end up in file names: keep them to portable characters.
fn portable(name: &str, extra: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || extra.contains(c))
}

/// Checks a series' name, fields and grid (`dir` names the place in errors).
fn check_series(
    dir: &Path,
    name: &str,
    grid: SnapshotGrid,
    fields: &[&str],
) -> Result<(), RecordError> {
    let content = |detail: String| RecordError::Content {
        path: dir.to_owned(),
        detail,
    };
    if !portable(name, "-.") {
        return Err(content(format!(
            "snapshot run name {name:?}: use letters, digits, '_', '-' or '.'"
        )));
    }
    if fields.is_empty() {
        return Err(content("snapshots without fields".into()));
    }
    let mut seen = BTreeSet::new();
    for f in fields {
        if !portable(f, "") || *f == "t" || !seen.insert(*f) {
            return Err(content(format!(
                "snapshot field {f:?}: use distinct names of letters, digits and '_', not \"t\""
            )));
        }
    }
    let SnapshotGrid {
        nx,
        ny,
        dx_m,
        origin_m,
    } = grid;
    if nx == 0 || ny == 0 || !(dx_m.is_finite() && dx_m > 0.0) {
        return Err(content(format!(
            "snapshot grid of {nx} x {ny} cells of {dx_m} m"
        )));
    }
    // The Grid message's strides are u32: refuse here what write_grid would refuse later.
    let bytes = nx
        .checked_mul(ny)
        .and_then(|n| n.checked_mul(4 * fields.len()));
    if bytes.is_none_or(|b| u32::try_from(b).is_err()) {
        return Err(content(format!(
            "snapshot grid of {nx} x {ny} cells x {} fields exceeds 4 GiB a frame",
            fields.len()
        )));
    }
    if !origin_m.iter().all(|v| v.is_finite()) {
        return Err(content(format!("snapshot grid origin {origin_m:?}")));
    }
    Ok(())
}

/// A series of field snapshots in an MCAP file owned by the caller (its `/flow/grid` and
/// `/flow/snapshot` channels and its `snapshot_grid` metadata record) and in `.npy` stacks of
/// its own. Every method that writes takes that same MCAP file.
pub struct SnapshotSeries {
    dir: PathBuf,
    grid: SnapshotGrid,
    pose: GridPose,
    names: Vec<String>,
    grid_channel: ChannelId,
    index_channel: ChannelId,
    times: NpyStackWriter,
    stacks: Vec<NpyStackWriter>,
    files: SnapshotStackFiles,
}

impl SnapshotSeries {
    /// Adds the channels to `mcap` and creates `<dir>/<name>_t.npy` and one
    /// `<dir>/<name>_<field>.npy` per field (`dir` must exist). Names as for
    /// [`SnapshotWriter::create`].
    pub fn create(
        mcap: &mut McapRecorder,
        dir: &Path,
        name: &str,
        grid: SnapshotGrid,
        fields: &[&str],
    ) -> Result<Self, RecordError> {
        Self::create_in_plane(mcap, dir, name, grid, GridPose::XY, fields)
    }

    /// As [`Self::create`], the grid lying in the plane `pose`.
    pub fn create_in_plane(
        mcap: &mut McapRecorder,
        dir: &Path,
        name: &str,
        grid: SnapshotGrid,
        pose: GridPose,
        fields: &[&str],
    ) -> Result<Self, RecordError> {
        check_series(dir, name, grid, fields)?;
        if !pose
            .offset_m
            .iter()
            .chain(&pose.orientation_xyzw)
            .all(|v| v.is_finite())
        {
            return Err(RecordError::Content {
                path: dir.to_owned(),
                detail: format!("snapshot plane {pose:?}"),
            });
        }
        let files = SnapshotStackFiles {
            frames: 0,
            times: dir.join(format!("{name}_t.npy")),
            fields: fields
                .iter()
                .map(|f| dir.join(format!("{name}_{f}.npy")))
                .collect(),
        };
        let grid_channel = mcap.add_grid_channel(GRID_TOPIC)?;
        let index_channel = mcap.add_signal_channel(SNAPSHOT_TOPIC, &["frame"])?;
        mcap.write_metadata(
            "snapshot_grid",
            BTreeMap::from([
                ("nx".into(), grid.nx.to_string()),
                ("ny".into(), grid.ny.to_string()),
                ("dx_m".into(), grid.dx_m.to_string()),
                ("origin_x_m".into(), grid.origin_m[0].to_string()),
                ("origin_y_m".into(), grid.origin_m[1].to_string()),
                ("frame_id".into(), SNAPSHOT_FRAME_ID.into()),
                ("plane_offset_m".into(), format!("{:?}", pose.offset_m)),
                (
                    "plane_orientation_xyzw".into(),
                    format!("{:?}", pose.orientation_xyzw),
                ),
                ("fields".into(), fields.join(",")),
                ("npy_stem".into(), name.to_owned()),
            ]),
        )?;
        let times = NpyStackWriter::create(&files.times, &[], NpyDtype::F64)?;
        let stacks = files
            .fields
            .iter()
            .map(|p| NpyStackWriter::create(p, &[grid.ny, grid.nx], NpyDtype::F32))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            dir: dir.to_owned(),
            grid,
            pose,
            names: fields.iter().map(|f| (*f).to_owned()).collect(),
            grid_channel,
            index_channel,
            times,
            stacks,
            files,
        })
    }

    /// The corner of cell (0, 0) in the tank frame: the plane's offset plus the grid's origin
    /// turned into the plane.
    fn origin_in_tank(&self) -> [f64; 3] {
        let [ox, oy] = self.grid.origin_m;
        let [qx, qy, qz, qw] = self.pose.orientation_xyzw;
        // v' = v + 2 w (q x v) + 2 q x (q x v), v = (ox, oy, 0)
        let q = [qx, qy, qz];
        let v = [ox, oy, 0.0];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let t = cross(q, v).map(|c| 2.0 * c);
        let u = cross(q, t);
        core::array::from_fn(|k| self.pose.offset_m[k] + v[k] + qw * t[k] + u[k])
    }

    /// The grid every frame is on.
    pub fn grid(&self) -> SnapshotGrid {
        self.grid
    }

    /// The field names, in the order [`SnapshotSeries::write`] takes them.
    pub fn field_names(&self) -> &[String] {
        &self.names
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.files.frames
    }

    /// Writes one frame at `time_s` into the stacks and into `mcap` (the file given to
    /// [`SnapshotSeries::create`]): `fields` in the order of the names, each `nx * ny`
    /// values, row-major with x fastest. Sizes are checked before anything is written, so a
    /// bad frame is an error that leaves the files as they were. Returns the frame's index.
    pub fn write(
        &mut self,
        mcap: &mut McapRecorder,
        time_s: f64,
        fields: &[&[f32]],
    ) -> Result<usize, RecordError> {
        let content = |detail: String| RecordError::Content {
            path: self.dir.clone(),
            detail,
        };
        if !(time_s.is_finite() && time_s >= 0.0) {
            return Err(content(format!("snapshot time {time_s} s")));
        }
        if fields.len() != self.names.len() {
            return Err(content(format!(
                "{} snapshot fields for {} names",
                fields.len(),
                self.names.len()
            )));
        }
        let cells = self.grid.nx * self.grid.ny;
        for (name, values) in self.names.iter().zip(fields) {
            if values.len() != cells {
                return Err(content(format!(
                    "snapshot field {name}: {} values for {} x {} cells",
                    values.len(),
                    self.grid.nx,
                    self.grid.ny
                )));
            }
        }
        for (stack, values) in self.stacks.iter_mut().zip(fields) {
            stack.append(values)?;
        }
        let named: Vec<(&str, &[f32])> = self
            .names
            .iter()
            .map(String::as_str)
            .zip(fields.iter().copied())
            .collect();
        let index = self.files.frames;
        mcap.write_grid(
            self.grid_channel,
            &GridFrame {
                time_s,
                frame_id: SNAPSHOT_FRAME_ID,
                column_count: self.grid.nx,
                row_count: self.grid.ny,
                cell_size_m: [self.grid.dx_m; 2],
                origin_m: self.origin_in_tank(),
                orientation_xyzw: self.pose.orientation_xyzw,
                fields: &named,
            },
        )?;
        mcap.write_signals(self.index_channel, time_s, &[index as f64])?;
        // Last, so that the times' count is that of the complete frames.
        self.times.append_f64(&[time_s])?;
        self.files.frames += 1;
        Ok(index)
    }

    /// Closes the `.npy` files (not the MCAP file) and returns their paths. All are closed even
    /// if one fails; the first error is returned.
    pub fn finish(self) -> Result<SnapshotStackFiles, RecordError> {
        let mut first_error = None;
        for stack in self.stacks {
            if let Err(e) = stack.finish() {
                first_error.get_or_insert(e);
            }
        }
        if let Err(e) = self.times.finish() {
            first_error.get_or_insert(e);
        }
        match first_error {
            Some(e) => Err(e),
            None => Ok(self.files),
        }
    }
}

/// Writes a series of field snapshots into an MCAP file of its own (see the module
/// documentation for the files).
pub struct SnapshotWriter {
    mcap: McapRecorder,
    mcap_path: PathBuf,
    series: SnapshotSeries,
}

impl SnapshotWriter {
    /// Creates `dir` if needed and the files of run `name` for `fields` (e.g. `["ux_m_s",
    /// "uy_m_s", "vorticity_1_s"]`): letters, digits and `_`, distinct, and not `t` (the
    /// times' file).
    pub fn create(
        dir: &Path,
        name: &str,
        grid: SnapshotGrid,
        fields: &[&str],
    ) -> Result<Self, RecordError> {
        Self::create_in_plane(dir, name, grid, GridPose::XY, fields)
    }

    /// As [`Self::create`], the grid lying in the plane `pose` (the 3D tank's planes).
    pub fn create_in_plane(
        dir: &Path,
        name: &str,
        grid: SnapshotGrid,
        pose: GridPose,
        fields: &[&str],
    ) -> Result<Self, RecordError> {
        // Everything is checked before the first file is created.
        check_series(dir, name, grid, fields)?;
        std::fs::create_dir_all(dir).map_err(|source| RecordError::Io {
            path: dir.to_owned(),
            source,
        })?;
        let mcap_path = dir.join(format!("{name}.mcap"));
        let mut mcap = McapRecorder::create(&mcap_path)?;
        let series = SnapshotSeries::create_in_plane(&mut mcap, dir, name, grid, pose, fields)?;
        Ok(Self {
            mcap,
            mcap_path,
            series,
        })
    }

    /// The field names, in the order [`SnapshotWriter::write`] takes them.
    pub fn field_names(&self) -> &[String] {
        self.series.field_names()
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.series.frames()
    }

    /// Writes one frame at `time_s`: `fields` in the order of the names, each `nx * ny` values,
    /// row-major with x fastest. Sizes are checked before anything is written, so a bad frame
    /// is an error that leaves the files as they were. Returns the frame's index.
    pub fn write(&mut self, time_s: f64, fields: &[&[f32]]) -> Result<usize, RecordError> {
        self.series.write(&mut self.mcap, time_s, fields)
    }

    /// Closes every file and returns their paths. All files are closed even if one fails;
    /// the first error is returned.
    pub fn finish(self) -> Result<SnapshotFiles, RecordError> {
        let stacks = self.series.finish();
        let mcap = self.mcap.finish();
        let stacks = stacks?;
        mcap?;
        Ok(SnapshotFiles {
            frames: stacks.frames,
            mcap: self.mcap_path,
            times: stacks.times,
            fields: stacks.fields,
        })
    }
}
