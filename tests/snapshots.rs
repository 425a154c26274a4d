#![allow(clippy::unwrap_used)]
//! Field snapshots: a Lamb–Oseen vortex sampled on a grid goes through `SnapshotWriter` and is
//! read back from the `.npy` stacks (Rust and Python NumPy) and from the MCAP file (the `mcap`
//! crate with `prost`, and Python `mcap` with a small protobuf decoder).

use flowtank::record::{RecordError, SnapshotFiles, SnapshotGrid, SnapshotWriter};
use foxglove::messages::Grid;
use foxglove::messages::packed_element_field::NumericType;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const FIELDS: [&str; 3] = ["ux_m_s", "uy_m_s", "vorticity_1_s"];
const GRID: SnapshotGrid = SnapshotGrid {
    nx: 48,
    ny: 32,
    dx_m: 1e-3,
    origin_m: [-0.024, -0.016],
};
const FRAME_PERIOD_S: f64 = 0.25;
const FRAMES: usize = 4;

fn temp_dir(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("flowtank-snapshots-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Lamb–Oseen vortex of circulation 2e-4 m²/s in water, core radius 3 mm at t = 0, centred on
/// (2 mm, -1 mm): the fields `FIELDS` on the cell centres, row-major with x fastest.
fn lamb_oseen(time_s: f64) -> [Vec<f32>; 3] {
    let (gamma, nu, r0) = (2e-4, 1e-6, 3e-3);
    let rc2 = r0 * r0 + 4.0 * nu * time_s;
    let (mut ux, mut uy, mut w) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..GRID.ny {
        for i in 0..GRID.nx {
            let x = GRID.origin_m[0] + (i as f64 + 0.5) * GRID.dx_m - 2e-3;
            let y = GRID.origin_m[1] + (j as f64 + 0.5) * GRID.dx_m + 1e-3;
            let r2 = x * x + y * y;
            // u_theta / r, finite at the centre
            let u_over_r = if r2 > 0.0 {
                gamma / (2.0 * std::f64::consts::PI * r2) * (1.0 - (-r2 / rc2).exp())
            } else {
                gamma / (2.0 * std::f64::consts::PI * rc2)
            };
            ux.push((-u_over_r * y) as f32);
            uy.push((u_over_r * x) as f32);
            w.push((gamma / (std::f64::consts::PI * rc2) * (-r2 / rc2).exp()) as f32);
        }
    }
    [ux, uy, w]
}

fn frame_time(k: usize) -> f64 {
    k as f64 * FRAME_PERIOD_S
}

fn write_vortex(dir: &Path, frames: usize) -> SnapshotWriter {
    let mut w = SnapshotWriter::create(dir, "wake", GRID, &FIELDS).unwrap();
    assert_eq!(w.field_names(), FIELDS);
    for k in 0..frames {
        let [ux, uy, vort] = lamb_oseen(frame_time(k));
        assert_eq!(w.write(frame_time(k), &[&ux, &uy, &vort]).unwrap(), k);
    }
    assert_eq!(w.frames(), frames);
    w
}

/// A minimal `.npy` reader: (descr, shape, data bytes), checking the format 1.0 preamble.
fn read_npy(path: &Path) -> (String, Vec<usize>, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "{}", path.display());
    let end = 10 + usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    assert_eq!(end % 64, 0);
    assert_eq!(bytes[end - 1], b'\n');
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

fn check_npy_stacks(files: &SnapshotFiles, frames: usize) {
    let (descr, shape, data) = read_npy(&files.times);
    assert_eq!((descr.as_str(), shape), ("<f8", vec![frames]));
    let times: Vec<f64> = data
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    assert_eq!(times, (0..frames).map(frame_time).collect::<Vec<_>>());
    for (f, path) in files.fields.iter().enumerate() {
        let (descr, shape, data) = read_npy(path);
        assert_eq!(descr, "<f4");
        assert_eq!(shape, vec![frames, GRID.ny, GRID.nx]);
        let values = f32s(&data);
        assert_eq!(values.len(), frames * GRID.ny * GRID.nx);
        for (k, frame) in values.chunks_exact(GRID.ny * GRID.nx).enumerate() {
            assert!(
                frame == lamb_oseen(frame_time(k))[f].as_slice(),
                "{} frame {k}",
                path.display()
            );
        }
    }
}

/// Reads the MCAP file with the `mcap` crate and decodes the grids with `prost`.
fn check_mcap(path: &Path, frames: usize) {
    let bytes = std::fs::read(path).unwrap();
    let mut grids = 0;
    let mut index = 0;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        match m.channel.topic.as_str() {
            "/flow/grid" => {
                assert_eq!(
                    (schema.name.as_str(), schema.encoding.as_str()),
                    ("foxglove.Grid", "protobuf")
                );
                assert_eq!(m.channel.message_encoding, "protobuf");
                let k = grids;
                grids += 1;
                assert_eq!(m.log_time, (frame_time(k) * 1e9).round() as u64);
                let g = <Grid as prost::Message>::decode(m.data.as_ref()).unwrap();
                assert_eq!(g.frame_id, "tank");
                assert_eq!(g.column_count as usize, GRID.nx);
                assert_eq!(g.cell_stride, 12);
                assert_eq!(g.row_stride as usize, 12 * GRID.nx);
                assert_eq!(g.data.len(), 12 * GRID.nx * GRID.ny);
                let size = g.cell_size.unwrap();
                assert_eq!((size.x, size.y), (GRID.dx_m, GRID.dx_m));
                let p = g.pose.unwrap().position.unwrap();
                assert_eq!([p.x, p.y, p.z], [GRID.origin_m[0], GRID.origin_m[1], 0.0]);
                let names: Vec<_> = g.fields.iter().map(|f| f.name.as_str()).collect();
                assert_eq!(names, FIELDS);
                for (n, f) in g.fields.iter().enumerate() {
                    assert_eq!(f.offset as usize, 4 * n);
                    assert_eq!(f.r#type, NumericType::Float32 as i32);
                }
                let expected = lamb_oseen(frame_time(k));
                let cells = f32s(&g.data);
                for (c, cell) in cells.chunks_exact(3).enumerate() {
                    for f in 0..3 {
                        assert_eq!(cell[f], expected[f][c], "frame {k} cell {c} field {f}");
                    }
                }
            }
            "/flow/snapshot" => {
                assert_eq!(schema.encoding, "jsonschema");
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                assert_eq!(v["frame"].as_f64().unwrap(), index as f64);
                assert_eq!(v["t"].as_f64().unwrap(), frame_time(index));
                index += 1;
            }
            topic => panic!("unexpected topic {topic}"),
        }
    }
    assert_eq!((grids, index), (frames, frames));
}

/// Whether the Python checks must run: CI installs numpy and mcap and sets
/// FLOWTANK_REQUIRE_PYTHON_MCAP=1 (as for tests/run.rs); elsewhere a missing package skips.
fn python_available() -> bool {
    let required = std::env::var("FLOWTANK_REQUIRE_PYTHON_MCAP").is_ok_and(|v| v == "1");
    let probe = Command::new("python3")
        .args(["-c", "import numpy, mcap.reader"])
        .output();
    match probe {
        Ok(o) if o.status.success() => true,
        Ok(o) if !required => {
            eprintln!(
                "skipping the Python numpy/mcap checks: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            false
        }
        Err(e) if !required => {
            eprintln!("skipping the Python numpy/mcap checks: {e}");
            false
        }
        Ok(o) => panic!(
            "python numpy/mcap required: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => panic!("python3 required: {e}"),
    }
}

/// Loads every `.npy` with `numpy.load` and reads the MCAP file with Python `mcap`, decoding
/// the Grid messages by hand (no protobuf package needed) and comparing them with the stacks.
const PYTHON_CHECK: &str = r#"
import json, struct, sys
import numpy as np
from mcap.reader import make_reader

mcap_path, times_path, field_paths = sys.argv[1], sys.argv[2], sys.argv[3:]

def varint(b, i):
    v = s = 0
    while True:
        c = b[i]; i += 1
        v |= (c & 0x7F) << s; s += 7
        if c < 0x80:
            return v, i

def proto(b):
    out, i = {}, 0
    while i < len(b):
        key, i = varint(b, i)
        num, wire = key >> 3, key & 7
        if wire == 0:
            v, i = varint(b, i)
        elif wire == 1:
            v = b[i:i + 8]; i += 8
        elif wire == 5:
            v = struct.unpack_from("<I", b, i)[0]; i += 4
        elif wire == 2:
            n, i = varint(b, i); v = b[i:i + n]; i += n
        else:
            raise ValueError(f"wire type {wire}")
        out.setdefault(num, []).append(v)
    return out

times = np.load(times_path)
stacks = [np.load(p) for p in field_paths]
result = {
    "times": {"dtype": times.dtype.str, "shape": list(times.shape), "values": times.tolist()},
    "fields": [{"dtype": a.dtype.str, "shape": list(a.shape), "c_order": bool(a.flags.c_contiguous),
                "values": a.ravel().tolist()} for a in stacks],
    "schemas": {}, "counts": {}, "grids": [], "index": [],
}
with open(mcap_path, "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
        result["schemas"][channel.topic] = [schema.name, schema.encoding, channel.message_encoding]
        result["counts"][channel.topic] = result["counts"].get(channel.topic, 0) + 1
        if channel.topic == "/flow/snapshot":
            result["index"].append(json.loads(message.data))
        elif schema.name == "foxglove.Grid":
            g = proto(message.data)
            fields = [proto(f) for f in g.get(8, [])]
            names = [f[1][0].decode() for f in fields]
            offsets = [f.get(2, [0])[0] for f in fields]
            types = [f.get(3, [0])[0] for f in fields]
            nx, row_stride, cell_stride = g[4][0], g[6][0], g[7][0]
            data = g[9][0]
            ny = len(data) // row_stride
            k = len(result["grids"])
            cells = np.frombuffer(data, "<f4").reshape(ny, nx, len(fields))
            max_diff = max(float(np.abs(cells[:, :, n] - stacks[n][k]).max()) for n in range(len(fields)))
            result["grids"].append({"column_count": nx, "row_stride": row_stride,
                "cell_stride": cell_stride, "data_len": len(data), "names": names,
                "offsets": offsets, "types": types, "log_time": message.log_time,
                "max_diff_to_npy": max_diff})
print(json.dumps(result))
"#;

fn python_check(files: &SnapshotFiles, frames: usize) {
    if !python_available() {
        return;
    }
    let mut args = vec![
        "-c".to_owned(),
        PYTHON_CHECK.to_owned(),
        files.mcap.display().to_string(),
        files.times.display().to_string(),
    ];
    args.extend(files.fields.iter().map(|p| p.display().to_string()));
    let out = Command::new("python3").args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "python check failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["times"]["dtype"], "<f8");
    assert_eq!(v["times"]["shape"], serde_json::json!([frames]));
    for k in 0..frames {
        assert_eq!(v["times"]["values"][k].as_f64().unwrap(), frame_time(k));
    }
    let (ny, nx) = (GRID.ny, GRID.nx);
    for (f, stack) in v["fields"].as_array().unwrap().iter().enumerate() {
        assert_eq!(stack["dtype"], "<f4");
        assert_eq!(stack["shape"], serde_json::json!([frames, ny, nx]));
        assert_eq!(stack["c_order"], true);
        let values = stack["values"].as_array().unwrap();
        assert_eq!(values.len(), frames * ny * nx);
        for k in 0..frames {
            let expected = &lamb_oseen(frame_time(k))[f];
            for (c, e) in expected.iter().enumerate() {
                // Python floats hold the f32 exactly.
                let got = values[k * ny * nx + c].as_f64().unwrap() as f32;
                assert_eq!(got, *e, "{} frame {k} cell {c}", FIELDS[f]);
            }
        }
    }
    assert_eq!(
        v["schemas"]["/flow/grid"],
        serde_json::json!(["foxglove.Grid", "protobuf", "protobuf"])
    );
    assert_eq!(v["schemas"]["/flow/snapshot"][1], "jsonschema");
    assert_eq!(v["counts"]["/flow/grid"], frames);
    assert_eq!(v["counts"]["/flow/snapshot"], frames);
    let grids = v["grids"].as_array().unwrap();
    assert_eq!(grids.len(), frames);
    for (k, g) in grids.iter().enumerate() {
        assert_eq!(g["column_count"], nx);
        assert_eq!(g["cell_stride"], 12);
        assert_eq!(g["row_stride"], 12 * nx);
        assert_eq!(g["data_len"], 12 * nx * ny);
        assert_eq!(g["names"], serde_json::json!(FIELDS));
        assert_eq!(g["offsets"], serde_json::json!([0, 4, 8]));
        assert_eq!(g["types"], serde_json::json!([7, 7, 7])); // FLOAT32
        assert_eq!(
            g["log_time"].as_u64().unwrap(),
            (frame_time(k) * 1e9).round() as u64
        );
        assert_eq!(g["max_diff_to_npy"].as_f64().unwrap(), 0.0);
        assert_eq!(v["index"][k]["frame"].as_f64().unwrap(), k as f64);
    }
}

#[test]
fn a_vortex_reads_back_from_npy_and_mcap() {
    let dir = temp_dir("vortex");
    let files = write_vortex(&dir, FRAMES).finish().unwrap();
    assert_eq!(files.frames, FRAMES);
    assert_eq!(files.mcap, dir.join("wake.mcap"));
    assert_eq!(files.times, dir.join("wake_t.npy"));
    assert_eq!(
        files.fields,
        FIELDS
            .iter()
            .map(|f| dir.join(format!("wake_{f}.npy")))
            .collect::<Vec<_>>()
    );
    assert_eq!(files.paths().len(), 2 + FIELDS.len());
    assert!(files.paths().iter().all(|p| p.is_file()));
    // The vortex diffuses: its peak vorticity falls from frame to frame.
    let (_, _, data) = read_npy(&files.fields[2]);
    let peaks: Vec<f32> = f32s(&data)
        .chunks_exact(GRID.nx * GRID.ny)
        .map(|f| f.iter().copied().fold(0.0, f32::max))
        .collect();
    assert!(peaks.windows(2).all(|p| p[1] < p[0]), "{peaks:?}");
    check_npy_stacks(&files, FRAMES);
    check_mcap(&files.mcap, FRAMES);
    python_check(&files, FRAMES);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dropping_without_finish_leaves_readable_files() {
    let dir = temp_dir("dropped");
    let writer = write_vortex(&dir, 2);
    drop(writer);
    let files = SnapshotFiles {
        frames: 2,
        mcap: dir.join("wake.mcap"),
        times: dir.join("wake_t.npy"),
        fields: FIELDS
            .iter()
            .map(|f| dir.join(format!("wake_{f}.npy")))
            .collect(),
    };
    check_npy_stacks(&files, 2);
    check_mcap(&files.mcap, 2);
    python_check(&files, 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_frames_are_errors_that_write_nothing() {
    let dir = temp_dir("bad");
    let mut w = SnapshotWriter::create(&dir, "wake", GRID, &FIELDS).unwrap();
    let [ux, uy, vort] = lamb_oseen(0.0);
    let short = &vort[1..];
    let content = |r: Result<usize, RecordError>| matches!(r, Err(RecordError::Content { .. }));
    assert!(content(w.write(0.0, &[&ux, &uy, short])));
    assert!(content(w.write(0.0, &[&ux, &uy])));
    assert!(content(w.write(0.0, &[&ux, &uy, &vort, &vort])));
    assert!(content(w.write(f64::NAN, &[&ux, &uy, &vort])));
    assert!(content(w.write(-1.0, &[&ux, &uy, &vort])));
    assert_eq!(w.frames(), 0);
    assert_eq!(w.write(0.0, &[&ux, &uy, &vort]).unwrap(), 0);
    let files = w.finish().unwrap();
    assert_eq!(files.frames, 1);
    check_npy_stacks(&files, 1);
    check_mcap(&files.mcap, 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_names_and_grids_are_refused() {
    let dir = temp_dir("names");
    let create = |name: &str, grid: SnapshotGrid, fields: &[&str]| {
        SnapshotWriter::create(&dir, name, grid, fields).map(|_| ())
    };
    assert!(create("wake", GRID, &FIELDS).is_ok());
    assert!(create("../wake", GRID, &FIELDS).is_err());
    assert!(create("", GRID, &FIELDS).is_err());
    assert!(create("wake", GRID, &[]).is_err());
    assert!(
        create("wake", GRID, &["t"]).is_err(),
        "clashes with the times"
    );
    assert!(create("wake", GRID, &["ux", "ux"]).is_err());
    assert!(create("wake", GRID, &["u x"]).is_err());
    for grid in [
        SnapshotGrid { nx: 0, ..GRID },
        SnapshotGrid { dx_m: 0.0, ..GRID },
        SnapshotGrid {
            origin_m: [f64::NAN, 0.0],
            ..GRID
        },
        SnapshotGrid {
            nx: 1 << 20,
            ny: 1 << 20,
            ..GRID
        },
    ] {
        assert!(create("wake", grid, &FIELDS).is_err(), "{grid:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The grid channel of `McapRecorder` on its own: wrong sizes are errors.
#[test]
fn a_grid_frame_of_the_wrong_size_is_an_error() {
    use flowtank::record::{GridFrame, McapRecorder};
    let dir = temp_dir("grid");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("grid.mcap");
    let mut r = McapRecorder::create(&path).unwrap();
    let channel = r.add_grid_channel("/flow/grid").unwrap();
    let values = [0.5f32; 6];
    fn frame<'a>(fields: &'a [(&'a str, &'a [f32])]) -> GridFrame<'a> {
        GridFrame {
            time_s: 0.0,
            frame_id: "tank",
            column_count: 3,
            row_count: 2,
            cell_size_m: [0.01, 0.01],
            origin_m: [0.0; 3],
            orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
            fields,
        }
    }
    let (short, full) = ([("a", &values[..5])], [("a", &values[..])]);
    assert!(r.write_grid(channel, &frame(&short)).is_err());
    assert!(r.write_grid(channel, &frame(&[])).is_err());
    r.write_grid(channel, &frame(&full)).unwrap();
    r.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let counts = mcap::MessageStream::new(&bytes)
        .unwrap()
        .fold(BTreeMap::new(), |mut c, m| {
            *c.entry(m.unwrap().channel.topic.clone()).or_insert(0) += 1;
            c
        });
    assert_eq!(counts, BTreeMap::from([("/flow/grid".to_owned(), 1)]));
    let _ = std::fs::remove_dir_all(&dir);
}
