//! The 3D lattice's `.vti` and `.pvd` output read back by a reader that is not flowtank's:
//! the Python `vtk` package (required in CI with `FLOWTANK_REQUIRE_PYTHON_VTK=1`).
#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::lbm3d::reference::TaylorGreen3;
use flowtank_fsi::lbm3d::vti::{
    Encoding, Field, FieldData, ImageGeometry, ValueType, VtiOptions, write_flow_vti, write_pvd,
    write_vti,
};
use flowtank_fsi::lbm3d::{Lbm3, Operator3, Walls3};
use std::path::{Path, PathBuf};
use std::process::Command;

// ---------------------------------------------------------------------------------------------
// .vti read back by Python

/// Whether `python3 -c "import vtk"` works; panics when it does not and
/// `FLOWTANK_REQUIRE_PYTHON_VTK=1` (meshio has no ImageData reader, so only `vtk` reads
/// `.vti` files back).
fn python_vtk() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import vtk"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var("FLOWTANK_REQUIRE_PYTHON_VTK").as_deref() != Ok("1"),
            "FLOWTANK_REQUIRE_PYTHON_VTK=1 but `python3 -c \"import vtk\"` fails"
        );
        eprintln!("skipping the .vti read-back: the Python vtk package is not importable");
    }
    ok
}

/// Reads `path` with `vtkXMLImageDataReader` and prints the dimensions, origin, spacing and,
/// for each array of point then cell data, `name components v0 v1 ...` (repr: exact).
const READ_VTI: &str = r#"
import sys, vtk
r = vtk.vtkXMLImageDataReader()
r.SetFileName(sys.argv[1])
r.Update()
if r.GetErrorCode() != 0:
    sys.exit("vtk reader error %d" % r.GetErrorCode())
img = r.GetOutput()
print("dims", *img.GetDimensions())
print("origin", *map(repr, img.GetOrigin()))
print("spacing", *map(repr, img.GetSpacing()))
p = img.GetPoint(img.GetNumberOfPoints() - 1)
print("last_point", *map(repr, p))
for kind, data in (("point", img.GetPointData()), ("cell", img.GetCellData())):
    for k in range(data.GetNumberOfArrays()):
        a = data.GetArray(k)
        n = a.GetNumberOfTuples() * a.GetNumberOfComponents()
        print(kind, a.GetName(), a.GetNumberOfComponents(), *(repr(a.GetValue(i)) for i in range(n)))
"#;

fn read_back(path: &Path) -> Vec<Vec<String>> {
    let out = Command::new("python3")
        .args(["-c", READ_VTI])
        .arg(path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python vtk failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(str::to_owned).collect())
        .collect()
}

fn temp_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("flowtank-lbm3d-{}-{name}", std::process::id()))
}

/// The line `kind name ...` of a read-back, as (components, values).
fn array<'a>(lines: &'a [Vec<String>], kind: &str, name: &str) -> (usize, Vec<f64>) {
    let l: &'a Vec<String> = lines
        .iter()
        .find(|l| l.len() > 2 && l[0] == kind && l[1] == name)
        .unwrap_or_else(|| panic!("no {kind} array {name} in {lines:?}"));
    (
        l[2].parse().unwrap(),
        l[3..].iter().map(|v| v.parse().unwrap()).collect(),
    )
}

#[test]
fn vti_files_read_back_by_python_vtk_with_the_written_values() {
    if !python_vtk() {
        return;
    }
    let dims = [5, 4, 3];
    let n = 60;
    // values that identify their cell, x fastest: s = x + 10 y + 100 z
    let s: Vec<f64> = (0..n)
        .map(|c| (c % 5) as f64 + 10.0 * ((c / 5) % 4) as f64 + 100.0 * (c / 20) as f64 + 0.1)
        .collect();
    let vx: Vec<f64> = s.iter().map(|v| v * 1e-3).collect();
    let vy: Vec<f64> = s.iter().map(|v| -v).collect();
    let vz: Vec<f64> = s.iter().map(|v| v.sqrt()).collect();
    let fields = [
        Field {
            name: "scalar",
            data: FieldData::Scalar(&s),
        },
        Field {
            name: "vector",
            data: FieldData::Vector([&vx, &vy, &vz]),
        },
    ];
    for (k, (value_type, encoding)) in [
        (ValueType::Float64, Encoding::AppendedRaw),
        (ValueType::Float64, Encoding::InlineBase64),
        (ValueType::Float32, Encoding::AppendedRaw),
        (ValueType::Float32, Encoding::InlineBase64),
    ]
    .into_iter()
    .enumerate()
    {
        let options = VtiOptions {
            value_type,
            encoding,
        };
        for as_cells in [false, true] {
            let (geometry, points, cells): (ImageGeometry, &[Field<'_>], &[Field<'_>]) = if as_cells
            {
                (ImageGeometry::lattice_cells(dims), &[], &fields)
            } else {
                (ImageGeometry::lattice_points(dims), &fields, &[])
            };
            let path = temp_path(&format!("{k}-{as_cells}.vti"));
            let mut file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
            write_vti(&mut file, &geometry, points, cells, options).unwrap();
            drop(file);
            let lines = read_back(&path);
            std::fs::remove_file(&path).unwrap();
            let kind = if as_cells { "cell" } else { "point" };
            let expected_dims = if as_cells { "6 5 4" } else { "5 4 3" };
            assert_eq!(lines[0][1..].join(" "), expected_dims, "{options:?}");
            // the last point sits at origin + (dims - 1) spacing
            let last: Vec<f64> = lines[3][1..].iter().map(|v| v.parse().unwrap()).collect();
            let expected_last = if as_cells {
                [4.5, 3.5, 2.5]
            } else {
                [4.0, 3.0, 2.0]
            };
            assert_eq!(last, expected_last, "{options:?}");
            let round = |v: f64| match value_type {
                ValueType::Float32 => f64::from(v as f32),
                ValueType::Float64 => v,
            };
            let (nc, got) = array(&lines, kind, "scalar");
            assert_eq!(nc, 1);
            assert_eq!(
                got,
                s.iter().map(|v| round(*v)).collect::<Vec<_>>(),
                "{options:?}"
            );
            let (nc, got) = array(&lines, kind, "vector");
            assert_eq!(nc, 3);
            for c in 0..n {
                assert_eq!(
                    [got[3 * c], got[3 * c + 1], got[3 * c + 2]],
                    [round(vx[c]), round(vy[c]), round(vz[c])],
                    "{options:?} cell {c}"
                );
            }
        }
    }
}

#[test]
fn flow_vti_and_pvd_series_read_back_by_python_vtk() {
    if !python_vtk() {
        return;
    }
    let tg = TaylorGreen3 { n: 8, u0: 0.01 };
    let op = Operator3::Bgk { tau: 0.8 };
    let mut lbm = Lbm3::<f64>::new(8, 8, 8, op, Walls3::PERIODIC, [0.0; 3]).unwrap();
    lbm.init_populations(|r| tg.populations(r, op.tau()));
    let mut names = Vec::new();
    let mut last = None;
    for frame in 0..2 {
        let fields = lbm.macroscopic();
        let name = format!("{}-flow-{frame}.vti", std::process::id());
        let path = std::env::temp_dir().join(format!("flowtank-lbm3d-{name}"));
        let mut file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let options = VtiOptions {
            value_type: ValueType::Float64,
            encoding: Encoding::AppendedRaw,
        };
        write_flow_vti(&mut file, &fields, lbm.walls(), options).unwrap();
        drop(file);
        names.push((lbm.steps() as f64, format!("flowtank-lbm3d-{name}")));
        last = Some((fields, path));
        lbm.run(5);
    }
    let (fields, path) = last.unwrap();
    let lines = read_back(&path);
    let (_, rho) = array(&lines, "point", "density");
    assert_eq!(rho, fields.rho);
    let (nc, u) = array(&lines, "point", "velocity");
    assert_eq!(nc, 3);
    assert!((0..fields.cells()).all(|c| u[3 * c..3 * c + 3] == fields.velocity(c)));
    let omega = flowtank_fsi::lbm3d::fields::vorticity(&fields, lbm.walls());
    let (_, w) = array(&lines, "point", "vorticity");
    assert!((0..fields.cells()).all(|c| w[3 * c + 2] == omega[2][c]));
    let (_, q) = array(&lines, "point", "q_criterion");
    assert_eq!(
        q,
        flowtank_fsi::lbm3d::fields::q_criterion(&fields, lbm.walls())
    );
    // the collection: every listed file is where it says and reads as ImageData
    let pvd = std::env::temp_dir().join(format!("flowtank-lbm3d-{}.pvd", std::process::id()));
    let entries: Vec<(f64, &str)> = names.iter().map(|(t, n)| (*t, n.as_str())).collect();
    let mut file = std::io::BufWriter::new(std::fs::File::create(&pvd).unwrap());
    write_pvd(&mut file, &entries).unwrap();
    drop(file);
    let check = r#"
import sys, os, vtk, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.get("type") == "Collection"
for d in root.iter("DataSet"):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(os.path.join(os.path.dirname(sys.argv[1]), d.get("file")))
    r.Update()
    assert r.GetErrorCode() == 0
    print(d.get("timestep"), r.GetOutput().GetNumberOfPoints())
"#;
    let out = Command::new("python3")
        .args(["-c", check])
        .arg(&pvd)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8(out.stdout).unwrap(), "0.0 512\n5.0 512\n");
    std::fs::remove_file(&pvd).unwrap();
    for (_, n) in &names {
        std::fs::remove_file(std::env::temp_dir().join(n)).unwrap();
    }
}
