//! An MCAP recorder with simulation-time stamps, one channel per signal group, each written at
//! its own rate (crate `mcap` for the container, `foxglove`'s well-known protobuf messages for
//! the 3D scene).
//!
//! Scalar groups are JSON messages `{"t": seconds, "<field>": value, ...}` with a `jsonschema`
//! schema, so Foxglove's Plot panel reads `/topic.field` directly and the Python `mcap` package
//! decodes them without protobuf support.

use foxglove::Encode;
use foxglove::messages::{
    Color, Grid, LinePrimitive, PackedElementField, Point3, Pose, Quaternion, SceneEntity,
    SceneUpdate, Vector2, Vector3,
};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A channel of a recorder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelId {
    id: u16,
    fields: usize,
}

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write the recording {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("MCAP error in {path}: {source}")]
    Mcap {
        path: PathBuf,
        source: mcap::McapError,
    },
    #[error("recording {path}: {detail}")]
    Content { path: PathBuf, detail: String },
}

impl RecordError {
    /// The MCAP writer's error, an I/O one (a full disk) said as the OS says it.
    fn from_mcap(path: &Path, source: mcap::McapError) -> Self {
        match source {
            mcap::McapError::Io(source) => Self::Io {
                path: path.to_owned(),
                source,
            },
            source => Self::Mcap {
                path: path.to_owned(),
                source,
            },
        }
    }
}

/// A line strip to draw in Foxglove's 3D panel.
#[derive(Debug, Clone, Copy)]
pub struct Polyline<'a> {
    /// Frame id the points are expressed in.
    pub frame: &'a str,
    /// Entity id (the same id replaces the previous drawing).
    pub id: &'a str,
    pub points_m: &'a [[f64; 3]],
    pub thickness_m: f64,
    pub rgba: [f64; 4],
}

/// One 2D field snapshot for a `foxglove.Grid` channel: the 3D panel colours the cells by a
/// chosen field.
#[derive(Debug, Clone, Copy)]
pub struct GridFrame<'a> {
    pub time_s: f64,
    /// Frame id the grid is placed in.
    pub frame_id: &'a str,
    /// Cells along x (nx).
    pub column_count: usize,
    /// Cells along y (ny).
    pub row_count: usize,
    /// Cell size along x and y [m].
    pub cell_size_m: [f64; 2],
    /// Corner of cell (0, 0) in `frame_id` [m].
    pub origin_m: [f64; 3],
    /// Rotation of the grid's plane from `frame_id`'s x-y plane, a unit quaternion `[x, y, z,
    /// w]` (`[0, 0, 0, 1]`: the x-y plane; a quarter turn about x: the x-z plane).
    pub orientation_xyzw: [f64; 4],
    /// Named fields, each `column_count * row_count` values, row-major with x fastest; they are
    /// interleaved per cell as FLOAT32 in the message.
    pub fields: &'a [(&'a str, &'a [f32])],
}

/// Writes one MCAP file.
pub struct McapRecorder {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    sequences: BTreeMap<u16, u32>,
    scene_schema: Option<u16>,
    field_names: BTreeMap<u16, Vec<String>>,
    grid_schema: Option<u16>,
    grid_channels: BTreeSet<u16>,
    /// Declared after `writer`, so it drops after it: see [`RenameOnDrop`].
    closing: RenameOnDrop,
}

/// A recorder dropped without [`McapRecorder::finish`] (a failed trial, an error path) is
/// still closed by the writer's own drop, summary included; this then gives it its final
/// name. Only a killed process leaves a `.partial` file.
struct RenameOnDrop {
    partial: PathBuf,
    path: PathBuf,
    armed: bool,
}

impl Drop for RenameOnDrop {
    fn drop(&mut self) {
        if self.armed {
            let _ = std::fs::rename(&self.partial, &self.path);
        }
    }
}

fn nanos(time_s: f64) -> u64 {
    (time_s.max(0.0) * 1e9).round() as u64
}

impl McapRecorder {
    /// Starts the recording `path`. It is written under the temporary name
    /// [`partial_path`]`(path)` and takes its own name only when [`Self::finish`] has written
    /// the summary and the file is on disk: a run killed mid-trial never leaves a file under
    /// the final name that a reader cannot open, only a `.partial` one.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let partial = partial_path(path);
        let file = File::create(&partial).map_err(|source| RecordError::Io {
            path: partial.clone(),
            source,
        })?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(BufWriter::new(file))
            .map_err(|source| {
                let _ = std::fs::remove_file(&partial);
                RecordError::from_mcap(path, source)
            })?;
        Ok(Self {
            path: path.to_owned(),
            writer,
            sequences: BTreeMap::new(),
            scene_schema: None,
            field_names: BTreeMap::new(),
            grid_schema: None,
            grid_channels: BTreeSet::new(),
            closing: RenameOnDrop {
                partial,
                path: path.to_owned(),
                armed: true,
            },
        })
    }

    fn mcap_err(&self) -> impl Fn(mcap::McapError) -> RecordError + '_ {
        move |source| RecordError::from_mcap(&self.path, source)
    }

    /// A channel of scalar `fields` on `topic` (e.g. "/controller", ["envelope_rad", ...]).
    pub fn add_signal_channel(
        &mut self,
        topic: &str,
        fields: &[&str],
    ) -> Result<ChannelId, RecordError> {
        let mut properties = serde_json::Map::new();
        properties.insert(
            "t".into(),
            serde_json::json!({"type": "number", "description": "simulation time [s]"}),
        );
        for f in fields {
            properties.insert((*f).into(), serde_json::json!({"type": "number"}));
        }
        let schema = serde_json::json!({"type": "object", "properties": properties});
        let name = format!("flowtank{}", topic.replace('/', "."));
        let schema_id = self
            .writer
            .add_schema(&name, "jsonschema", schema.to_string().as_bytes())
            .map_err(self.mcap_err())?;
        let id = self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(self.mcap_err())?;
        self.field_names
            .insert(id, fields.iter().map(|f| (*f).to_owned()).collect());
        Ok(ChannelId {
            id,
            fields: fields.len(),
        })
    }

    fn write_raw(&mut self, channel: u16, time_s: f64, data: &[u8]) -> Result<(), RecordError> {
        let sequence = self.sequences.entry(channel).or_insert(0);
        *sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: *sequence,
            log_time: nanos(time_s),
            publish_time: nanos(time_s),
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(self.mcap_err())
    }

    /// One sample of a signal channel; `values` in the order of its fields, written in single
    /// precision (the time stamp in double). Non-finite values are written as null (JSON has
    /// no NaN).
    pub fn write_signals(
        &mut self,
        channel: ChannelId,
        time_s: f64,
        values: &[f64],
    ) -> Result<(), RecordError> {
        if values.len() != channel.fields {
            return Err(RecordError::Content {
                path: self.path.clone(),
                detail: format!(
                    "{} values for a channel of {} fields",
                    values.len(),
                    channel.fields
                ),
            });
        }
        // Written by hand: the field names are identifiers of ours (no escaping needed), and
        // f32's shortest representation keeps the files at half the size of f64's.
        let mut text = String::with_capacity(24 + 24 * values.len());
        let _ = write!(text, "{{\"t\":{time_s}");
        if let Some(names) = self.field_names.get(&channel.id) {
            for (name, v) in names.iter().zip(values) {
                if v.is_finite() {
                    let _ = write!(text, ",\"{name}\":{}", *v as f32);
                } else {
                    let _ = write!(text, ",\"{name}\":null");
                }
            }
        }
        text.push('}');
        let bytes = text.into_bytes();
        self.write_raw(channel.id, time_s, &bytes)
    }

    /// A `foxglove.SceneUpdate` channel on `topic`.
    pub fn add_scene_channel(&mut self, topic: &str) -> Result<ChannelId, RecordError> {
        let schema_id = match self.scene_schema {
            Some(id) => id,
            None => {
                let schema = SceneUpdate::get_schema().ok_or_else(|| RecordError::Content {
                    path: self.path.clone(),
                    detail: "foxglove.SceneUpdate schema unavailable".into(),
                })?;
                let id = self
                    .writer
                    .add_schema(&schema.name, &schema.encoding, &schema.data)
                    .map_err(self.mcap_err())?;
                self.scene_schema = Some(id);
                id
            }
        };
        let id = self
            .writer
            .add_channel(
                schema_id,
                topic,
                &SceneUpdate::get_message_encoding(),
                &BTreeMap::new(),
            )
            .map_err(self.mcap_err())?;
        Ok(ChannelId { id, fields: 0 })
    }

    /// A line strip (e.g. the body midline) as one scene entity.
    pub fn write_polyline(
        &mut self,
        channel: ChannelId,
        time_s: f64,
        line: &Polyline<'_>,
    ) -> Result<(), RecordError> {
        let Polyline {
            frame,
            id,
            points_m,
            thickness_m,
            rgba,
        } = *line;
        let ns = nanos(time_s);
        let timestamp = foxglove::messages::Timestamp::new(
            (ns / 1_000_000_000) as u32,
            (ns % 1_000_000_000) as u32,
        );
        let line = LinePrimitive {
            r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                }),
                orientation: Some(Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                }),
            }),
            thickness: thickness_m,
            scale_invariant: false,
            points: points_m
                .iter()
                .map(|p| Point3 {
                    x: p[0],
                    y: p[1],
                    z: p[2],
                })
                .collect(),
            color: Some(Color {
                r: rgba[0],
                g: rgba[1],
                b: rgba[2],
                a: rgba[3],
            }),
            colors: Vec::new(),
            indices: Vec::new(),
        };
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                timestamp: Some(timestamp),
                frame_id: frame.to_owned(),
                id: id.to_owned(),
                lifetime: None,
                frame_locked: false,
                metadata: Vec::new(),
                arrows: Vec::new(),
                cubes: Vec::new(),
                spheres: Vec::new(),
                cylinders: Vec::new(),
                lines: vec![line],
                triangles: Vec::new(),
                texts: Vec::new(),
                models: Vec::new(),
            }],
        };
        let mut buf = Vec::new();
        update.encode(&mut buf).map_err(|e| RecordError::Content {
            path: self.path.clone(),
            detail: format!("encoding SceneUpdate: {e}"),
        })?;
        self.write_raw(channel.id, time_s, &buf)
    }

    /// A `foxglove.Grid` channel on `topic` (e.g. "/flow/grid").
    pub fn add_grid_channel(&mut self, topic: &str) -> Result<ChannelId, RecordError> {
        let schema_id = match self.grid_schema {
            Some(id) => id,
            None => {
                let schema = Grid::get_schema().ok_or_else(|| RecordError::Content {
                    path: self.path.clone(),
                    detail: "foxglove.Grid schema unavailable".into(),
                })?;
                let id = self
                    .writer
                    .add_schema(&schema.name, &schema.encoding, &schema.data)
                    .map_err(self.mcap_err())?;
                self.grid_schema = Some(id);
                id
            }
        };
        let id = self
            .writer
            .add_channel(
                schema_id,
                topic,
                &Grid::get_message_encoding(),
                &BTreeMap::new(),
            )
            .map_err(self.mcap_err())?;
        self.grid_channels.insert(id);
        Ok(ChannelId { id, fields: 0 })
    }

    /// One grid snapshot. Sizes are checked before anything is written, so a bad frame is an
    /// error that leaves the file as it was.
    pub fn write_grid(
        &mut self,
        channel: ChannelId,
        frame: &GridFrame<'_>,
    ) -> Result<(), RecordError> {
        let content = |detail: String| RecordError::Content {
            path: self.path.clone(),
            detail,
        };
        if !self.grid_channels.contains(&channel.id) {
            return Err(content(format!(
                "channel {} is not a grid channel",
                channel.id
            )));
        }
        let (nx, ny) = (frame.column_count, frame.row_count);
        let cells = nx
            .checked_mul(ny)
            .filter(|&n| n > 0)
            .ok_or_else(|| content(format!("a grid of {nx} x {ny} cells")))?;
        if frame.fields.is_empty() {
            return Err(content("a grid frame without fields".into()));
        }
        for (name, values) in frame.fields {
            if values.len() != cells {
                return Err(content(format!(
                    "grid field {name}: {} values for {nx} x {ny} cells",
                    values.len()
                )));
            }
        }
        // Strides are u32 in the message.
        let strides = u32::try_from(4 * frame.fields.len()).ok().and_then(|cell| {
            let row = cell.checked_mul(u32::try_from(nx).ok()?)?;
            row.checked_mul(u32::try_from(ny).ok()?)?;
            Some((cell, row))
        });
        let Some((cell_stride, row_stride)) = strides else {
            return Err(content(format!(
                "a grid of {nx} x {ny} cells x {} fields exceeds 4 GiB",
                frame.fields.len()
            )));
        };
        let mut data = Vec::with_capacity(cells * 4 * frame.fields.len());
        for c in 0..cells {
            for (_, values) in frame.fields {
                data.extend_from_slice(&values[c].to_le_bytes());
            }
        }
        let ns = nanos(frame.time_s);
        let grid = Grid {
            timestamp: Some(foxglove::messages::Timestamp::new(
                (ns / 1_000_000_000) as u32,
                (ns % 1_000_000_000) as u32,
            )),
            frame_id: frame.frame_id.to_owned(),
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: frame.origin_m[0],
                    y: frame.origin_m[1],
                    z: frame.origin_m[2],
                }),
                orientation: Some(Quaternion {
                    x: frame.orientation_xyzw[0],
                    y: frame.orientation_xyzw[1],
                    z: frame.orientation_xyzw[2],
                    w: frame.orientation_xyzw[3],
                }),
            }),
            // Checked above: nx fits in u32.
            column_count: u32::try_from(nx).unwrap_or(u32::MAX),
            cell_size: Some(Vector2 {
                x: frame.cell_size_m[0],
                y: frame.cell_size_m[1],
            }),
            row_stride,
            cell_stride,
            fields: (0u32..)
                .zip(frame.fields)
                .map(|(k, (name, _))| PackedElementField {
                    name: (*name).to_owned(),
                    offset: 4 * k,
                    r#type: foxglove::messages::packed_element_field::NumericType::Float32 as i32,
                })
                .collect(),
            data: data.into(),
        };
        let mut buf = Vec::with_capacity(grid.data.len() + 256);
        grid.encode(&mut buf).map_err(|e| RecordError::Content {
            path: self.path.clone(),
            detail: format!("encoding Grid: {e}"),
        })?;
        self.write_raw(channel.id, frame.time_s, &buf)
    }

    /// A metadata record (scenario, seeds, versions).
    pub fn write_metadata(
        &mut self,
        name: &str,
        entries: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        self.writer
            .write_metadata(&mcap::records::Metadata {
                name: name.to_owned(),
                metadata: entries,
            })
            .map_err(self.mcap_err())
    }

    /// Writes the summary and closes the file. If that fails (a full disk), the partial file
    /// is removed rather than given the final name: a reader could not open it.
    pub fn finish(mut self) -> Result<(), RecordError> {
        self.closing.armed = false;
        let partial = partial_path(&self.path);
        let path = self.path.clone();
        let io = |at: &Path| {
            let at = at.to_owned();
            move |source| RecordError::Io { path: at, source }
        };
        let closed = self
            .writer
            .finish()
            .map_err(|source| RecordError::from_mcap(&path, source))
            .and_then(|_| {
                let file = self
                    .writer
                    .into_inner()
                    .into_inner()
                    .map_err(|e| io(&partial)(e.into_error()))?;
                file.sync_all().map_err(io(&partial))?;
                std::fs::rename(&partial, &path).map_err(io(&path))
            });
        if closed.is_err() {
            let _ = std::fs::remove_file(&partial);
        }
        closed
    }

    /// Gives up a recording after a failed write: its partial file is removed (what it holds
    /// after the failure cannot be trusted), and nothing takes the final name.
    pub fn discard(mut self) {
        self.closing.armed = false;
        let _ = std::fs::remove_file(partial_path(&self.path));
    }

    /// The recording's final name.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Where a recording is written until it is finished: `<path>.partial`.
#[must_use]
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unfinished_recording_never_holds_the_final_name() {
        let path =
            std::env::temp_dir().join(format!("flowtank-partial-test-{}.mcap", std::process::id()));
        let _ = std::fs::remove_file(&path);
        let mut r = McapRecorder::create(&path).unwrap();
        let c = r.add_signal_channel("/controller", &["command"]).unwrap();
        r.write_signals(c, 0.0, &[0.8]).unwrap();
        // as a run killed here leaves it: only the partial file exists
        assert!(!path.exists());
        assert!(partial_path(&path).exists());
        r.finish().unwrap();
        assert!(path.exists() && !partial_path(&path).exists());
        let bytes = std::fs::read(&path).unwrap();
        let n = mcap::MessageStream::new(&bytes).unwrap().count();
        assert_eq!(n, 1);
        let _ = std::fs::remove_file(&path);
        // a recorder dropped without finishing (an error path) is closed by the drop and
        // named then; only a killed process leaves the partial file
        let mut r = McapRecorder::create(&path).unwrap();
        let c = r.add_signal_channel("/controller", &["command"]).unwrap();
        r.write_signals(c, 0.0, &[0.8]).unwrap();
        drop(r);
        assert!(path.exists() && !partial_path(&path).exists());
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(mcap::MessageStream::new(&bytes).unwrap().count(), 1);
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn a_recording_that_cannot_be_written_leaves_nothing_under_its_name() {
        // /dev/full refuses every write with ENOSPC, as a full disk does
        let path =
            std::env::temp_dir().join(format!("flowtank-full-test-{}.mcap", std::process::id()));
        let _ = std::fs::remove_file(&path);
        std::os::unix::fs::symlink("/dev/full", partial_path(&path)).unwrap();
        // whichever write reaches the disk first fails; the recorder is given up there
        let attempt = || -> RecordError {
            let mut r = match McapRecorder::create(&path) {
                Ok(r) => r,
                Err(e) => return e,
            };
            let written = r
                .add_signal_channel("/controller", &["command"])
                .and_then(|c| r.write_signals(c, 0.0, &[0.8]));
            match written {
                Err(e) => {
                    r.discard();
                    e
                }
                Ok(()) => r.finish().unwrap_err(),
            }
        };
        let e = attempt();
        // said as the OS says it, once
        let text = e.to_string();
        assert!(matches!(e, RecordError::Io { .. }), "{text}");
        assert_eq!(text.matches("No space left on device").count(), 1, "{text}");
        assert!(!path.exists());
        assert!(std::fs::symlink_metadata(partial_path(&path)).is_err());
    }

    #[test]
    fn a_recording_reads_back_with_its_channels_and_messages() {
        let path =
            std::env::temp_dir().join(format!("flowtank-record-test-{}.mcap", std::process::id()));
        let mut r = McapRecorder::create(&path).unwrap();
        let signals = r
            .add_signal_channel("/controller", &["envelope_rad", "command"])
            .unwrap();
        let scene = r.add_scene_channel("/body/scene").unwrap();
        for k in 0..100 {
            let t = k as f64 * 1e-3;
            r.write_signals(signals, t, &[0.6 + t, f64::NAN]).unwrap();
            if k % 10 == 0 {
                r.write_polyline(
                    scene,
                    t,
                    &Polyline {
                        frame: "tank",
                        id: "midline",
                        points_m: &[[0.0, 0.0, 0.0], [0.1, 0.01 * t, 0.0]],
                        thickness_m: 0.004,
                        rgba: [1.0, 0.5, 0.0, 1.0],
                    },
                )
                .unwrap();
            }
        }
        r.write_metadata("scenario", BTreeMap::from([("name".into(), "test".into())]))
            .unwrap();
        r.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        let mut counts = BTreeMap::new();
        let mut last_envelope = 0.0;
        for message in mcap::MessageStream::new(&bytes).unwrap() {
            let m = message.unwrap();
            *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
            if m.channel.topic == "/controller" {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                last_envelope = v["envelope_rad"].as_f64().unwrap();
                assert!(v["command"].is_null());
            } else {
                let u = <SceneUpdate as prost::Message>::decode(m.data.as_ref()).unwrap();
                assert_eq!(u.entities[0].lines[0].points.len(), 2);
            }
        }
        assert_eq!(counts["/controller"], 100);
        assert_eq!(counts["/body/scene"], 10);
        assert!((last_envelope - 0.699).abs() < 1e-7); // single precision in the file
    }

    #[test]
    fn a_grid_packs_its_fields_per_cell_and_checks_sizes() {
        let path =
            std::env::temp_dir().join(format!("flowtank-grid-test-{}.mcap", std::process::id()));
        let mut r = McapRecorder::create(&path).unwrap();
        let grid = r.add_grid_channel("/flow/grid").unwrap();
        let signals = r.add_signal_channel("/flow/snapshot", &["frame"]).unwrap();
        let (a, b) = ([1.0f32, 2.0, 3.0, 4.0, 5.0, 6.0], [-1.0f32; 6]);
        let mut frame = GridFrame {
            time_s: 1.25,
            frame_id: "tank",
            column_count: 3,
            row_count: 2,
            cell_size_m: [0.01, 0.02],
            origin_m: [-0.5, 0.25, 0.0],
            orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
            fields: &[("a", &a), ("b", &b)],
        };
        r.write_grid(grid, &frame).unwrap();
        let short = [("a", &a[..]), ("b", &b[..5])];
        frame.fields = &short;
        assert!(matches!(
            r.write_grid(grid, &frame),
            Err(RecordError::Content { .. })
        ));
        frame.fields = &[];
        assert!(r.write_grid(grid, &frame).is_err());
        let one = [("a", &a[..])];
        frame.fields = &one;
        assert!(r.write_grid(signals, &frame).is_err(), "not a grid channel");
        r.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        let messages: Vec<_> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .collect();
        assert_eq!(messages.len(), 1);
        let m = &messages[0];
        assert_eq!(m.channel.schema.as_ref().unwrap().name, "foxglove.Grid");
        assert_eq!(m.log_time, 1_250_000_000);
        let g = <Grid as prost::Message>::decode(m.data.as_ref()).unwrap();
        assert_eq!((g.column_count, g.cell_stride, g.row_stride), (3, 8, 24));
        assert_eq!(g.fields[1].name, "b");
        assert_eq!(g.fields[1].offset, 4);
        assert_eq!(g.data.len(), 48);
        // Cell (x = 1, y = 1): field a at row 1 * 24 + column 1 * 8.
        assert_eq!(&g.data[32..36], &5.0f32.to_le_bytes());
        assert_eq!(&g.data[36..40], &(-1.0f32).to_le_bytes());
        assert_eq!(g.pose.unwrap().position.unwrap().x, -0.5);
    }
}
