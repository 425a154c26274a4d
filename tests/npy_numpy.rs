//! flowtank's `.npy` reader against NumPy's writer: every layout NumPy writes for float arrays
//! (versions 1.0, 2.0 and 3.0, float32 and float64, both byte orders, C and Fortran order,
//! 0-d to 4-d, empty) reads back as the values NumPy prints.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank::record::read_npy;
use std::process::Command;

const WRITE: &str = r#"
import json, sys, numpy as np
from numpy.lib import format as fmt
out = sys.argv[1]
rng = np.random.default_rng(7)
cases = []
def save(name, a, version=None):
    path = f"{out}/{name}.npy"
    if version is None:
        np.save(path, a)
    else:
        with open(path, "wb") as f:
            fmt.write_array(f, a, version=version)
    # the values as NumPy sees them, in C order, as raw little-endian float64
    np.ascontiguousarray(a).astype("<f8").ravel(order="C").tofile(f"{out}/{name}.f64")
    cases.append({"name": name, "shape": list(a.shape)})
save("f4_c", rng.standard_normal((3, 4)).astype("<f4"))
save("f8_c", rng.standard_normal((2, 3, 5)))
save("f8_fortran", np.asfortranarray(rng.standard_normal((4, 3))))
save("f4_fortran_3d", np.asfortranarray(rng.standard_normal((2, 3, 4)).astype("<f4")))
save("f8_big_endian", rng.standard_normal((5,)).astype(">f8"))
save("f4_big_endian", rng.standard_normal((2, 2)).astype(">f4"))
save("f8_v2", rng.standard_normal((3, 2)), version=(2, 0))
save("f4_v3", rng.standard_normal((2, 2, 2, 2)).astype("<f4"), version=(3, 0))
save("scalar", np.array(2.5))
save("empty", np.zeros((0, 3)))
print(json.dumps(cases))
"#;

#[test]
fn numpys_float_files_read_back_as_numpy_sees_them() {
    let dir = std::env::temp_dir().join(format!("flowtank-npy-numpy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new("python3")
        .args(["-c", WRITE, dir.to_str().unwrap()])
        .output();
    let required = std::env::var("FLOWTANK_REQUIRE_PYTHON_MCAP").is_ok_and(|v| v == "1");
    let out = match out {
        Ok(o) if o.status.success() => o,
        other => {
            assert!(!required, "numpy is required here: {other:?}");
            eprintln!("skipping: python3 with numpy is not available");
            return;
        }
    };
    let cases: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for case in cases.as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let a = read_npy(&dir.join(format!("{name}.npy"))).unwrap();
        let shape: Vec<usize> = case["shape"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as usize)
            .collect();
        assert_eq!(a.shape, shape, "{name}");
        let expected: Vec<f64> = std::fs::read(dir.join(format!("{name}.f64")))
            .unwrap()
            .chunks_exact(8)
            .map(|w| f64::from_le_bytes(w.try_into().unwrap()))
            .collect();
        assert_eq!(a.values.len(), expected.len(), "{name}");
        for (i, e) in expected.iter().enumerate() {
            // the values pass through float64 exactly (float32 widens without rounding)
            assert_eq!(a.values.get(i), Some(*e), "{name}[{i}]");
        }
        assert_eq!(a.trailing_bytes, 0, "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
