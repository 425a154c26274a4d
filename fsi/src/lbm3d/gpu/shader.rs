//! The WGSL of the device lattice: `shaders/lbm3d_d3q19.wgsl` with the lattice tables written
//! from [`crate::lbm3d::lattice`], the operator, forcing and storage as specialisation
//! constants and the f16 storage functions appended, and the parameter block the kernel reads.

use super::DeviceStorage3;
use crate::lbm3d::lattice::{C, MIRROR, OPP};
use crate::lbm3d::{AxisBoundary, Operator3, Wall, Walls3};

/// The kernel file.
pub const SHADER: &str = include_str!("../../../../shaders/lbm3d_d3q19.wgsl");

/// The f16 storage functions (`load_f16`, `store_f16`), appended to an f16 composition (WGSL
/// has no includes); the f32 ones are in [`SHADER`].
pub const STORAGE_F16: &str = include_str!("../../../../shaders/lbm3d_storage_f16.wgsl");

/// Bytes of the parameter block (`Params3` in the shader).
pub(super) const PARAMS_BYTES: usize = 112;

/// The shader with its tables and specialisation constants: `C`, `OPP` and `MIRROR` written
/// from [`crate::lbm3d::lattice`], `OPERATOR` (0 BGK, 1 TRT, 2 regularised, 3 regularised
/// Smagorinsky) and `FORCED`, the kernel's `load` / `store` bound to the storage's functions,
/// and for f16 [`STORAGE_F16`] appended (only an f16 kernel needs the `pack2x16float`
/// capability).
#[must_use]
pub fn compose(operator: Operator3, forced: bool, storage: DeviceStorage3) -> String {
    let (name, snippet) = match storage {
        DeviceStorage3::F32 => ("f32", ""),
        DeviceStorage3::F16 => ("f16", STORAGE_F16),
    };
    let glue = format!(
        "fn load(s: vec2<u32>) -> f32 {{ return load_{name}(s.x, s.y); }}\n\
         fn store(cell: u32, f: ptr<function, array<f32, 19>>) {{ store_{name}(cell, f); }}\n"
    );
    let code = match operator {
        Operator3::Bgk { .. } => 0,
        Operator3::Trt { .. } => 1,
        Operator3::RegularizedBgk { .. } => 2,
        Operator3::RegularizedSmagorinskyBgk { .. } => 3,
    };
    let list = |v: &[String]| v.join(", ");
    let c = list(
        &C.iter()
            .map(|c| format!("vec3<i32>({}, {}, {})", c[0], c[1], c[2]))
            .collect::<Vec<_>>(),
    );
    let opp = list(&OPP.iter().map(|o| format!("{o}u")).collect::<Vec<_>>());
    let mirror = list(
        &MIRROR
            .iter()
            .map(|m| {
                format!(
                    "array<u32, 19>({})",
                    list(&m.iter().map(|o| format!("{o}u")).collect::<Vec<_>>())
                )
            })
            .collect::<Vec<_>>(),
    );
    format!(
        "const OPERATOR: u32 = {code}u;\nconst FORCED: bool = {forced};\n{glue}\
         var<private> C: array<vec3<i32>, 19> = array<vec3<i32>, 19>({c});\n\
         var<private> OPP: array<u32, 19> = array<u32, 19>({opp});\n\
         var<private> MIRROR: array<array<u32, 19>, 3> = array<array<u32, 19>, 3>({mirror});\n\
         {SHADER}\n{snippet}"
    )
}

/// The parameter block of a lattice, as the shader's `Params3` lays it out.
pub(super) fn params(
    dims: [usize; 3],
    stride: usize,
    operator: Operator3,
    walls: Walls3,
    force: [f64; 3],
) -> [u32; 28] {
    let mut p = [0_u32; 28];
    for (a, n) in dims.iter().enumerate() {
        p[a] = *n as u32;
    }
    p[3] = stride as u32;
    for (a, axis) in walls.axes().iter().enumerate() {
        let code = |w: Wall| u32::from(w == Wall::FreeSlip);
        match *axis {
            AxisBoundary::Periodic => p[4 + a] = 1,
            AxisBoundary::Walls { low, high } => {
                p[8 + a] = code(low);
                p[12 + a] = code(high);
            }
        }
    }
    let (omega_plus, omega_minus) = operator.omegas();
    p[16] = (1.0 / operator.tau()).to_bits_f32();
    p[17] = omega_plus.to_bits_f32();
    p[18] = omega_minus.to_bits_f32();
    for (a, f) in force.iter().enumerate() {
        p[20 + a] = f.to_bits_f32();
    }
    if let Operator3::RegularizedSmagorinskyBgk {
        tau,
        smagorinsky_constant: c,
    } = operator
    {
        p[24] = tau.to_bits_f32();
        p[25] = (tau * tau).to_bits_f32();
        p[26] = (18.0 * core::f64::consts::SQRT_2 * c * c).to_bits_f32();
    }
    p
}

/// f64 to the bits of the nearest f32.
trait ToBitsF32 {
    fn to_bits_f32(self) -> u32;
}

impl ToBitsF32 for f64 {
    fn to_bits_f32(self) -> u32 {
        (self as f32).to_bits()
    }
}
