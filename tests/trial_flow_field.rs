#![allow(clippy::unwrap_used)] // tests may panic on what they check
//! Trial recordings with a resolved flow: a stand-in flow model whose field is a Lamb–Oseen
//! vortex (16 x 8 cells, diffusing on the model's clock) drives a short trial recorded by
//! `TrialRecorder`; the `/flow/grid` frames (MCAP, read back with the `mcap` crate and
//! `prost`, and with Python `mcap` where present) and the `.npy` stacks beside the recording
//! hold that field at the requested rate, in the frame of the body's scene. A trial in the
//! reduced-order flow records neither.

use flowtank::record::{FLOW_FIELDS, RecordError, TrialRecorder};
use flowtank_controller::block::EnvelopeController;
use flowtank_controller::build::{LoopSettings, build_tracking};
use flowtank_controller::presets::preset;
use flowtank_controller::reference::EnvelopeReference;
use flowtank_controller::valves::ValveRhythm;
use flowtank_cosim::{Observer, Tick, Trial, TrialError, TrialOutcome, WarmupParams};
use flowtank_fsi::Water;
use flowtank_fsi::flow::{BodyView, FieldFrame, FlowError, FlowModel, Loads};
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_seam::{FieldChannel, FieldGrid};
use flowtank_sim::plant::{FishPlant, FishPlantParams};
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{Grid, SceneUpdate};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const NX: usize = 16;
const NY: usize = 8;
const DX_M: f64 = 2.5e-3;
/// Cell (0, 0)'s corner in the body frame: the lattice starts 1 cm upstream of the head clamp
/// and spans y in [-1 cm, 1 cm].
const ORIGIN_M: [f64; 2] = [-0.01, -0.01];
const SNAPSHOT_RATE_HZ: f64 = 20.0;
const WARMUP_S: f64 = 0.5;
const CLOSED_LOOP_S: f64 = 1.0;

/// Lamb–Oseen vortex of circulation 2e-4 m²/s in water, core radius 4 mm at t = 0, centred
/// 2 cm behind the head clamp: (vorticity, ux, uy, pressure) on the cell centres, row-major
/// with x fastest. The pressure is the vortex's, -rho/2 (u_theta)^2 to first order, enough to
/// tell the field from the others.
fn lamb_oseen(time_s: f64) -> [Vec<f32>; 4] {
    let (gamma, nu, r0, rho) = (2e-4, 1e-6, 4e-3, 998.0);
    let rc2 = r0 * r0 + 4.0 * nu * time_s;
    let mut f: [Vec<f32>; 4] = Default::default();
    for j in 0..NY {
        for i in 0..NX {
            let x = ORIGIN_M[0] + (i as f64 + 0.5) * DX_M - 0.02;
            let y = ORIGIN_M[1] + (j as f64 + 0.5) * DX_M;
            let r2 = x * x + y * y;
            let u_over_r = if r2 > 0.0 {
                gamma / (2.0 * std::f64::consts::PI * r2) * (1.0 - (-r2 / rc2).exp())
            } else {
                gamma / (2.0 * std::f64::consts::PI * rc2)
            };
            f[0].push((gamma / (std::f64::consts::PI * rc2) * (-r2 / rc2).exp()) as f32);
            f[1].push((-u_over_r * y) as f32);
            f[2].push((u_over_r * x) as f32);
            f[3].push((-0.5 * rho * u_over_r * u_over_r * r2) as f32);
        }
    }
    f
}

/// No loads (the body in air) and the vortex on the model's clock; `fail_on` makes that
/// read of the field fail (a device error).
struct VortexFlow {
    time_s: f64,
    reads: usize,
    fail_on: Option<usize>,
}

impl VortexFlow {
    fn new(fail_on: Option<usize>) -> Self {
        Self {
            time_s: 0.0,
            reads: 0,
            fail_on,
        }
    }
}

impl FlowModel for VortexFlow {
    fn name(&self) -> &'static str {
        "vortex"
    }
    fn free_stream_m_s(&self) -> f64 {
        0.0
    }
    fn compute_loads(&mut self, body: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError> {
        self.time_s = body.time_s;
        loads.clear();
        Ok(())
    }
    fn reset(&mut self) {
        self.time_s = 0.0;
        self.reads = 0;
    }
    fn flow_field(&mut self) -> Result<Option<FieldFrame>, FlowError> {
        self.reads += 1;
        if self.fail_on == Some(self.reads) {
            return Err(FlowError::Diverged {
                time_s: self.time_s,
                cause: "device lost while downloading the populations".into(),
            });
        }
        let [vorticity_1_s, ux_m_s, uy_m_s, pressure_pa] = lamb_oseen(self.time_s);
        // the channels in another order than the recording's: the recorder picks them by name
        let channel = |name, values| FieldChannel { name, values };
        Ok(Some(FieldFrame {
            time_s: self.time_s,
            grid: FieldGrid {
                cells: [NX, NY, 1],
                spacing_m: DX_M,
                origin_m: [ORIGIN_M[0], ORIGIN_M[1], 0.0],
            },
            channels: vec![
                channel("ux_m_s", ux_m_s),
                channel("uy_m_s", uy_m_s),
                channel("vorticity_1_s", vorticity_1_s),
                channel("pressure_pa", pressure_pa),
            ],
        }))
    }
}

fn trial(flow: Box<dyn FlowModel + Send>, added_mass_in_body: bool) -> Trial {
    let gains = preset("paper-pid").unwrap().gains;
    let tracking = build_tracking(
        &gains,
        EnvelopeReference::paper_flow_study(),
        LoopSettings::default(),
    )
    .unwrap();
    let controller = EnvelopeController::new(tracking, ValveRhythm::paper()).unwrap();
    let mut params = FishPlantParams::default();
    params.body.hydrodynamic_added_mass = added_mass_in_body;
    Trial {
        controller,
        plant: FishPlant::new(&params).unwrap(),
        flow,
        warmup: WarmupParams {
            min_s: WARMUP_S,
            max_s: WARMUP_S,
            ..WarmupParams::default()
        },
        closed_loop_s: CLOSED_LOOP_S,
        command_replay: None,
    }
}

/// What `flowtank run`'s observer does with the recorder: forward ticks and fields, stop
/// recording at the first error.
struct Recording {
    recorder: Option<TrialRecorder>,
    error: Option<RecordError>,
}

impl Recording {
    fn keep(&mut self, r: Result<(), RecordError>) {
        if let Err(e) = r {
            self.error = Some(e);
            self.recorder = None;
        }
    }
}

impl Observer for Recording {
    fn tick(&mut self, tick: &Tick<'_>) {
        if let Some(r) = &mut self.recorder {
            let result = r.record(tick);
            self.keep(result);
        }
    }
    fn wants_flow_field(&self, time_s: f64) -> bool {
        self.recorder
            .as_ref()
            .is_some_and(|r| r.wants_flow_field(time_s))
    }
    fn flow_field(&mut self, time_s: f64, snapshot: &FieldFrame) {
        if let Some(r) = &mut self.recorder {
            let result = r.record_flow_field(time_s, snapshot);
            self.keep(result);
        }
    }
}

fn temp_dir(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("flowtank-trial-flow-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `trial` recorded into `<dir>/trial.mcap`; returns the outcome and the file.
fn record(mut trial: Trial, dir: &Path) -> (Result<TrialOutcome, TrialError>, PathBuf, Recording) {
    let path = dir.join("trial.mcap");
    let recorder = TrialRecorder::create(
        &path,
        100.0,
        10.0,
        SNAPSHOT_RATE_HZ,
        BTreeMap::from([("test".to_owned(), "flow field".to_owned())]),
    )
    .unwrap();
    let mut obs = Recording {
        recorder: Some(recorder),
        error: None,
    };
    let outcome = trial.run(&mut obs);
    (outcome, path, obs)
}

fn finish(obs: Recording) {
    assert!(obs.error.is_none(), "{:?}", obs.error);
    obs.recorder.unwrap().finish().unwrap();
}

/// A minimal `.npy` reader: (descr, shape, data bytes).
fn read_npy(path: &Path) -> (String, Vec<usize>, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "{}", path.display());
    let end = 10 + usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let header = std::str::from_utf8(&bytes[10..end]).unwrap();
    assert!(header.contains("'fortran_order': False"), "{header}");
    let after = |key: &str| &header[header.find(key).unwrap() + key.len()..];
    let descr = after("'descr': '").split('\'').next().unwrap().to_owned();
    let shape = after("'shape': (")
        .split(')')
        .next()
        .unwrap()
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    (descr, shape, bytes[end..].to_vec())
}

fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

/// The times stack `<dir>/trial_t.npy`.
fn npy_times(dir: &Path) -> Vec<f64> {
    let (descr, shape, data) = read_npy(&dir.join("trial_t.npy"));
    assert_eq!(descr, "<f8");
    let times: Vec<f64> = data
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    assert_eq!(shape, vec![times.len()]);
    times
}

/// What a recording holds: every `/flow/grid` message (log time, decoded grid), the message
/// count per topic and the frame ids of `/body/scene`.
struct ReadBack {
    grids: Vec<(u64, Grid)>,
    counts: BTreeMap<String, usize>,
    scene_frames: Vec<String>,
}

fn read_grids(path: &Path) -> ReadBack {
    let bytes = std::fs::read(path).unwrap();
    let mut grids = Vec::new();
    let mut counts = BTreeMap::new();
    let mut scene_frames = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
        match m.channel.topic.as_str() {
            "/flow/grid" => {
                let schema = m.channel.schema.as_ref().unwrap();
                assert_eq!(
                    (schema.name.as_str(), schema.encoding.as_str()),
                    ("foxglove.Grid", "protobuf")
                );
                let g = <Grid as prost::Message>::decode(m.data.as_ref()).unwrap();
                grids.push((m.log_time, g));
            }
            "/body/scene" => {
                let u = <SceneUpdate as prost::Message>::decode(m.data.as_ref()).unwrap();
                scene_frames.push(u.entities[0].frame_id.clone());
            }
            _ => {}
        }
    }
    ReadBack {
        grids,
        counts,
        scene_frames,
    }
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// The grids hold the vortex at the times of the `.npy` stack, on the body's frame.
fn check_grids(grids: &[(u64, Grid)], times: &[f64], scene_frames: &[String]) {
    assert_eq!(grids.len(), times.len());
    assert!(!scene_frames.is_empty());
    for (k, ((log_time, g), t)) in grids.iter().zip(times).enumerate() {
        assert_eq!(*log_time, nanos(*t), "frame {k}");
        // the same world frame as the body midline, placed at the lattice's corner
        assert!(
            scene_frames.iter().all(|f| *f == g.frame_id),
            "{}",
            g.frame_id
        );
        let p = g.pose.as_ref().unwrap().position.unwrap();
        assert_eq!([p.x, p.y, p.z], [ORIGIN_M[0], ORIGIN_M[1], 0.0]);
        let q = g.pose.as_ref().unwrap().orientation.unwrap();
        assert_eq!([q.x, q.y, q.z, q.w], [0.0, 0.0, 0.0, 1.0]);
        let size = g.cell_size.unwrap();
        assert_eq!((size.x, size.y), (DX_M, DX_M));
        assert_eq!(g.column_count as usize, NX);
        assert_eq!((g.cell_stride, g.row_stride as usize), (16, 16 * NX));
        assert_eq!(g.data.len(), 16 * NX * NY);
        let names: Vec<_> = g.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, FLOW_FIELDS);
        assert_eq!(names, ["vorticity_1_s", "ux_m_s", "uy_m_s", "pressure_pa"]);
        for (n, f) in g.fields.iter().enumerate() {
            assert_eq!(f.offset as usize, 4 * n);
            assert_eq!(f.r#type, NumericType::Float32 as i32);
        }
        let expected = lamb_oseen(*t);
        let cells = f32s(&g.data);
        for (c, cell) in cells.chunks_exact(4).enumerate() {
            for f in 0..4 {
                assert_eq!(cell[f], expected[f][c], "frame {k} cell {c} {}", names[f]);
            }
        }
    }
}

/// Each field's stack: `<f4`, (frames, ny, nx), the vortex at the frame times.
fn check_stacks(dir: &Path, times: &[f64]) {
    for (f, name) in FLOW_FIELDS.iter().enumerate() {
        let (descr, shape, data) = read_npy(&dir.join(format!("trial_{name}.npy")));
        assert_eq!(descr, "<f4");
        assert_eq!(shape, vec![times.len(), NY, NX], "{name}");
        let values = f32s(&data);
        for (k, frame) in values.chunks_exact(NX * NY).enumerate() {
            assert!(
                frame == lamb_oseen(times[k])[f].as_slice(),
                "{name} frame {k}"
            );
        }
    }
}

/// Python `mcap` and `numpy` where installed (CI sets FLOWTANK_REQUIRE_PYTHON_MCAP=1 and
/// then requires them): the topics' counts and the stacks' shapes.
fn python_check(dir: &Path, frames: usize) {
    let script = r#"
import json, sys
import numpy as np
from mcap.reader import make_reader
counts = {}
with open(sys.argv[1] + "/trial.mcap", "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
shapes = {n: list(np.load(sys.argv[1] + "/trial_" + n + ".npy").shape) for n in sys.argv[2:]}
print(json.dumps({"counts": counts, "shapes": shapes}))
"#;
    let mut args = vec!["-c", script, dir.to_str().unwrap(), "t"];
    args.extend(FLOW_FIELDS);
    let required = std::env::var("FLOWTANK_REQUIRE_PYTHON_MCAP").is_ok_and(|v| v == "1");
    let out = match Command::new("python3").args(&args).output() {
        Ok(o) if o.status.success() => o,
        Ok(o) if !required => {
            eprintln!(
                "skipping the Python mcap check: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            return;
        }
        Err(e) if !required => {
            eprintln!("skipping the Python mcap check: {e}");
            return;
        }
        Ok(o) => panic!("python mcap failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => panic!("python3 not found: {e}"),
    };
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["counts"]["/flow/grid"], frames, "{v}");
    assert_eq!(v["counts"]["/flow/snapshot"], frames, "{v}");
    assert_eq!(v["shapes"]["t"], serde_json::json!([frames]));
    for name in FLOW_FIELDS {
        assert_eq!(v["shapes"][name], serde_json::json!([frames, NY, NX]));
    }
}

#[test]
fn a_trial_with_a_resolved_flow_records_the_field_at_the_snapshot_rate() {
    let dir = temp_dir("vortex");
    let (outcome, path, obs) = record(trial(Box::new(VortexFlow::new(None)), false), &dir);
    let outcome = outcome.unwrap();
    assert!(outcome.completed);
    let recorded = obs.recorder.as_ref().unwrap().flow_frames();
    finish(obs);
    let duration_s = outcome.warmup_s + CLOSED_LOOP_S;
    let ReadBack {
        grids,
        counts,
        scene_frames,
    } = read_grids(&path);
    let expected = duration_s * SNAPSHOT_RATE_HZ;
    let frames = grids.len();
    assert!(
        (frames as f64 - expected).abs() <= 1.0,
        "{frames} frames over {duration_s} s at {SNAPSHOT_RATE_HZ} Hz"
    );
    assert_eq!(recorded, frames);
    assert_eq!(counts["/flow/snapshot"], frames);
    // on the clock k / rate: the model's times lag the tick by less than a body step
    let times = npy_times(&dir);
    for (k, t) in times.iter().enumerate() {
        let on_clock = k as f64 / SNAPSHOT_RATE_HZ;
        assert!(
            (t - on_clock).abs() <= 2e-3 + 1e-12,
            "frame {k} at {t} s, due at {on_clock} s"
        );
    }
    check_grids(&grids, &times, &scene_frames);
    check_stacks(&dir, &times);
    // the vortex diffuses on the model's clock: its peak falls from frame to frame
    let peaks: Vec<f32> = times
        .iter()
        .map(|t| lamb_oseen(*t)[0].iter().copied().fold(0.0, f32::max))
        .collect();
    assert!(peaks.windows(2).all(|p| p[1] < p[0]));
    python_check(&dir, frames);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_field_that_cannot_be_read_ends_the_trial_and_keeps_the_frames_before() {
    let dir = temp_dir("failing");
    let (outcome, path, obs) = record(trial(Box::new(VortexFlow::new(Some(6))), false), &dir);
    let err = outcome.unwrap_err();
    match &err {
        TrialError::Diverged {
            time_s,
            stage,
            cause,
        } => {
            // the sixth read was due at 5 / 20 Hz = 0.25 s, in the warm-up
            assert!((time_s - 0.251).abs() < 1e-9, "{err}");
            assert_eq!(*stage, "open-loop warm-up");
            assert!(cause.contains("vortex flow field"), "{cause}");
            assert!(cause.contains("device lost"), "{cause}");
        }
        other => panic!("expected a divergence, got {other}"),
    }
    // the recorder still closes its file with everything recorded before the failure
    finish(obs);
    let ReadBack {
        grids,
        counts,
        scene_frames,
    } = read_grids(&path);
    assert_eq!(grids.len(), 5);
    assert!(counts["/controller"] > 0 && counts["/body/scene"] > 0);
    let times = npy_times(&dir);
    check_grids(&grids, &times, &scene_frames);
    check_stacks(&dir, &times);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_trial_in_the_reduced_order_flow_records_no_field() {
    let dir = temp_dir("rom");
    let rom = RomParams {
        added_mass_in_body: true,
        ..RomParams::default()
    };
    let flow = ReducedOrderFlow::new(rom, Water::default(), 0.136, 3).unwrap();
    let (outcome, path, obs) = record(trial(Box::new(flow), true), &dir);
    assert!(outcome.unwrap().completed);
    assert_eq!(obs.recorder.as_ref().unwrap().flow_frames(), 0);
    finish(obs);
    // no channel at all (not an empty one), no metadata of a grid, no .npy beside the MCAP
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<_> = summary.channels.values().map(|c| c.topic.clone()).collect();
    assert!(topics.iter().any(|t| t == "/body/scene"), "{topics:?}");
    assert!(!topics.iter().any(|t| t.starts_with("/flow")), "{topics:?}");
    let files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(files, ["trial.mcap"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_snapshot_rate_of_zero_records_no_field() {
    let dir = temp_dir("zero");
    let path = dir.join("trial.mcap");
    let recorder = TrialRecorder::create(&path, 100.0, 10.0, 0.0, BTreeMap::new()).unwrap();
    assert!(!recorder.wants_flow_field(0.0));
    let mut obs = Recording {
        recorder: Some(recorder),
        error: None,
    };
    let mut t = trial(Box::new(VortexFlow::new(None)), false);
    t.closed_loop_s = 0.2;
    assert!(t.run(&mut obs).unwrap().completed);
    finish(obs);
    let ReadBack { grids, counts, .. } = read_grids(&path);
    assert!(grids.is_empty() && !counts.contains_key("/flow/snapshot"));
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(files.len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_negative_snapshot_rate_is_refused_with_its_key() {
    use flowtank::campaign::Campaign;
    use flowtank::scenario::LoadedScenario;
    let text = |rate: &str| {
        format!(
            "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n[flow]\nspeeds_cm_s = [0.0]\n\
             [outputs]\nsnapshot_rate_hz = {rate}\n"
        )
    };
    let load = |rate: &str| LoadedScenario::from_text("<test>".into(), text(rate)).unwrap();
    assert!(Campaign::new(load("0.0")).is_ok(), "0 Hz: no snapshots");
    let err = Campaign::new(load("-5.0")).unwrap_err();
    assert_eq!(
        err.key.as_deref(),
        Some("outputs.snapshot_rate_hz"),
        "{err}"
    );
    assert!(err.to_string().contains(">= 0"), "{err}");
}
