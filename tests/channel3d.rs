//! End-to-end: `flowtank run` on a 3D tank scenario (`flow.lbm.depth_m` with an obstacle)
//! writes forces whose coefficients are their forces over `rho U^2 A / 2`, snapshot planes
//! that are the layers and rows of the whole-field snapshots, `.vti` files that the Python
//! `vtk` reader (not flowtank's) reads back to the same values, a `.pvd` collection listing
//! them at their times, and `foxglove.Grid` planes placed where they lie in the tank; 3D keys
//! where they do not belong are refused by key before anything runs.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common {
    pub mod python;
}

use foxglove::messages::Grid;
use std::path::{Path, PathBuf};
use std::process::Command;

const SCENARIO: &str = r#"name = "tank3d-test"
[flow]
model = "lbm"
speeds_cm_s = [1.0]
[flow.lbm]
length_m = 0.12
width_m = 0.06
depth_m = 0.04
cells_across = 12
lattice_velocity = 0.02
velocity_scale_m_s = 0.01
operator = "regularized-bgk"
precision = "f32"
duration_s = 10.0
sponge_m = [0.01, 0.02]
backend = "cpu"
[flow.lbm.obstacle]
shape = "sphere"
center_m = [0.05, 0.03, 0.02]
diameter_m = 0.015
[outputs]
snapshot_rate_hz = 1.0
volume_rate_hz = 0.2
planes_z_m = [0.02]
planes_y_m = [0.03]
[flow.water]           # a viscous liquid: Re = U d / nu = 1.5, a steady drag
density_kg_m3 = 998.0
kinematic_viscosity_m2_s = 1.0e-4
"#;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "flowtank-channel3d-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(text: &str, dir: &Path) -> std::process::Output {
    let scenario = dir.join("tank3d.toml");
    std::fs::write(&scenario, text).unwrap();
    Command::new(env!("CARGO_BIN_EXE_flowtank"))
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap()
}

/// Checks with numpy and vtk: every `.vti` of the `.pvd` (at its time) equals its frame of
/// the volume stacks, and the planes equal the volume's layer 4 (z = 20 mm at 5 mm cells) and
/// row 6 (y = 30 mm). Prints "ok" and the frame count.
const CROSS_CHECK: &str = r#"
import sys, os, xml.etree.ElementTree as ET
import numpy as np, vtk
from vtk.util.numpy_support import vtk_to_numpy
rec = sys.argv[1]
stem = os.path.join(rec, "channel-1.0cm_s")
pvd = ET.parse(stem + ".pvd").getroot()
sets = pvd.find("Collection").findall("DataSet")
times = np.load(stem + "-volume_t.npy")
fields = ["ux_m_s", "uy_m_s", "uz_m_s", "pressure_pa", "vorticity_x_1_s", "vorticity_y_1_s",
          "vorticity_z_1_s", "q_criterion_1_s2"]
vol = {f: np.load(stem + "-volume_" + f + ".npy") for f in fields}
assert len(sets) == len(times) == vol["ux_m_s"].shape[0], (len(sets), times.shape)
for k, d in enumerate(sets):
    assert float(d.get("timestep")) == times[k], (d.get("timestep"), times[k])
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(os.path.join(rec, d.get("file")))
    r.Update()
    img = r.GetOutput()
    nz, ny, nx = vol["ux_m_s"].shape[1:]
    assert img.GetDimensions() == (nx, ny, nz), img.GetDimensions()
    assert np.allclose(img.GetSpacing(), (0.005,) * 3) and np.allclose(img.GetOrigin(), (0.0025,) * 3)
    pd = img.GetPointData()
    u = vtk_to_numpy(pd.GetArray("velocity_m_s"))
    w = vtk_to_numpy(pd.GetArray("vorticity_1_s"))
    p = vtk_to_numpy(pd.GetArray("pressure_pa"))
    q = vtk_to_numpy(pd.GetArray("q_criterion_1_s2"))
    got = [u[:, 0], u[:, 1], u[:, 2], p, w[:, 0], w[:, 1], w[:, 2], q]
    for f, g in zip(fields, got):
        assert np.array_equal(g.reshape(nz, ny, nx), vol[f][k]), (k, f)
for f in fields:
    xy = np.load(stem + "-xy-z20mm_" + f + ".npy")
    xz = np.load(stem + "-xz-y30mm_" + f + ".npy")
    # the volume's frames at 0, 5, 10 s are the planes' frames 0, 5, 10
    for k in range(len(times)):
        assert np.array_equal(xy[5 * k], vol[f][k][4]), (f, k)
        assert np.array_equal(xz[5 * k], vol[f][k][:, 6, :]), (f, k)
    assert abs(vol["ux_m_s"][-1]).max() > 0.005
print("ok", len(sets))
"#;

#[test]
fn the_3d_tank_study_writes_forces_planes_and_volumes_that_agree_with_each_other_and_with_vtk() {
    let dir = folder("outputs");
    let out = run(SCENARIO, &dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["kind"], "lbm-channel-3d");
    let speed = &summary["speeds"][0];
    assert_eq!(speed["status"], "completed", "{speed}");
    assert_eq!(
        [&speed["nx"], &speed["ny"], &speed["nz"]],
        [
            &serde_json::json!(24),
            &serde_json::json!(12),
            &serde_json::json!(8)
        ]
    );
    // the coefficients are the forces over rho U^2 A / 2 (A = pi d^2 / 4, rho 998)
    let area = speed["frontal_area_m2"].as_f64().unwrap();
    assert!((area - std::f64::consts::FRAC_PI_4 * 0.015 * 0.015).abs() < 1e-15);
    let q = 0.5 * 998.0 * 0.01 * 0.01 * area;
    let csv = std::fs::read_to_string(dir.join("out/forces-1.0cm_s.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t_s,fx_n,fy_n,fz_n,c_d,c_l,c_z"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 100);
    for r in &rows {
        for a in 0..3 {
            assert!((r[4 + a] - r[1 + a] / q).abs() <= 1e-12 * r[4 + a].abs().max(1.0));
        }
    }
    // at Re 1.5 the sphere's drag is steady: c_D over the last fifth within 1 % of its mean
    let tail = &rows[rows.len() * 4 / 5..];
    let mean = tail.iter().map(|r| r[4]).sum::<f64>() / tail.len() as f64;
    assert!(mean > 0.0);
    assert!(
        tail.iter().all(|r| (r[4] - mean).abs() < 0.01 * mean),
        "{mean}"
    );
    // the planes in the MCAP files lie where they are in the tank
    let rec = dir.join("out/recordings");
    let grid = |name: &str| -> Grid {
        let bytes = std::fs::read(rec.join(name)).unwrap();
        let m = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .find(|m| m.channel.topic == "/flow/grid")
            .unwrap();
        <Grid as prost::Message>::decode(m.data.as_ref()).unwrap()
    };
    let xy = grid("channel-1.0cm_s-xy-z20mm.mcap");
    let pose = xy.pose.unwrap();
    let (p, o) = (pose.position.unwrap(), pose.orientation.unwrap());
    assert_eq!([p.x, p.y, p.z], [0.0, 0.0, 0.0225]);
    assert_eq!([o.x, o.y, o.z, o.w], [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(xy.column_count, 24);
    let xz = grid("channel-1.0cm_s-xz-y30mm.mcap");
    let pose = xz.pose.unwrap();
    let (p, o) = (pose.position.unwrap(), pose.orientation.unwrap());
    assert_eq!([p.x, p.y, p.z], [0.0, 0.0325, 0.0]);
    // a quarter turn about x: the grid's rows point up (z)
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert_eq!([o.x, o.y, o.z, o.w], [h, 0.0, 0.0, h]);
    assert_eq!(xz.data.len(), 24 * 8 * 8 * 4);
    if common::python::module_available("vtk", "FLOWTANK_REQUIRE_PYTHON_VTK") {
        let check = Command::new("python3")
            .args(["-c", CROSS_CHECK, rec.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            check.status.success(),
            "{}",
            String::from_utf8_lossy(&check.stderr)
        );
        assert_eq!(String::from_utf8_lossy(&check.stdout).trim(), "ok 3");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `text` and returns the error's first line, checking nothing was written.
fn refused(text: &str, name: &str) -> String {
    let dir = folder(name);
    let out = run(text, &dir);
    assert!(!out.status.success(), "{name} ran");
    assert!(!dir.join("out/summary.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn three_dimensional_keys_are_refused_where_they_do_not_belong_by_key_and_place() {
    // the fish (no obstacle) in a 3D tank too small for it: its 0.23 m body does not fit
    let fish = SCENARIO
        .replace("[flow.lbm.obstacle]\nshape = \"sphere\"\ncenter_m = [0.05, 0.03, 0.02]\ndiameter_m = 0.015\n", "")
        .replace("planes_z_m = [0.02]\nplanes_y_m = [0.03]\n", "")
        .replace("volume_rate_hz = 0.2\n", "")
        + "[[controllers]]\nname = \"PID\"\npreset = \"paper-pid\"\n";
    let e = refused(&fish, "fish");
    assert!(
        e.contains("`flow.immersed.mount_m`") && e.contains("inside the tank"),
        "{e}"
    );
    // the GPU
    let e = refused(
        &SCENARIO.replace("backend = \"cpu\"", "backend = \"gpu\""),
        "gpu",
    );
    assert!(e.contains("`flow.lbm.backend`"), "{e}");
    // a plane above the surface
    let e = refused(
        &SCENARIO.replace("planes_z_m = [0.02]", "planes_z_m = [0.05]"),
        "plane",
    );
    assert!(
        e.contains("`outputs.planes_z_m`") && e.contains("outside the water"),
        "{e}"
    );
    // a sphere sticking out of the water
    let e = refused(
        &SCENARIO.replace(
            "center_m = [0.05, 0.03, 0.02]",
            "center_m = [0.05, 0.03, 0.035]",
        ),
        "sphere",
    );
    assert!(e.contains("`flow.lbm.obstacle.center_m`"), "{e}");
    // the 2D mid-plane: a sphere, and the 3D outputs
    let flat = SCENARIO
        .replace("depth_m = 0.04\n", "")
        .replace("planes_z_m = [0.02]\nplanes_y_m = [0.03]\n", "")
        .replace("volume_rate_hz = 0.2\n", "");
    let e = refused(&flat, "flat-sphere");
    assert!(e.contains("`flow.lbm.obstacle.shape`"), "{e}");
    let flat_circle = flat
        .replace("shape = \"sphere\"", "shape = \"circle\"")
        .replace("center_m = [0.05, 0.03, 0.02]", "center_m = [0.05, 0.03]")
        .replace("[outputs]\n", "[outputs]\nplanes_z_m = [0.02]\n");
    let e = refused(&flat_circle, "flat-planes");
    assert!(e.contains("`outputs.planes_z_m`"), "{e}");
}
