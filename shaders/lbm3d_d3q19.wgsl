// The D3Q19 stream-collide step on the device (the GPU twin of fsi/src/lbm3d/{kernel,
// boundaries, collision}.rs, its oracle): every cell pulls its nineteen populations from the
// source lattice through the walls' rules, collides them and writes the destination lattice.
// One invocation per cell, rows of 64-wide workgroups (coalesced along x).
//
// The Rust side (fsi/src/lbm3d/gpu/shader.rs) prepends the lattice tables C, OPP, MIRROR
// (generated from fsi/src/lbm3d/lattice.rs, so the two cannot disagree), the specialisation
// constants OPERATOR (0 BGK, 1 TRT, 2 recursive-regularised BGK, 3 the same with the
// Smagorinsky eddy viscosity) and FORCED, and load / store calling the storage's functions
// (load_f32 / store_f32 below, or those of lbm3d_storage_f16.wgsl, appended for f16).
//
// Storage: one buffer per lattice of u32 words, word plane k at [k * stride, k * stride +
// nx ny nz), cell index (z ny + y) nx + x, as Populations3 on the host. f32: plane i holds the
// bits of f_i; f16: ten planes of packed, shifted halves (lbm3d_storage_f16.wgsl). Either way
// the collision sees f_i in f32.

struct Params3 {
    nx: u32,
    ny: u32,
    nz: u32,
    stride: u32,
    // per axis (x, y, z, -): 1 periodic, 0 walls
    periodic: vec4<u32>,
    // per axis, the wall below the first layer / above the last: 0 no-slip, 1 free-slip
    low: vec4<u32>,
    high: vec4<u32>,
    // BGK and regularised: omega; TRT: omega+, omega-
    omega: f32,
    omega_plus: f32,
    omega_minus: f32,
    pad: f32,
    // the uniform Guo force density (lattice units)
    force: vec4<f32>,
    // Smagorinsky: tau, tau^2, 18 sqrt(2) C_s^2
    les: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> src: array<u32>;
@group(0) @binding(1) var<storage, read_write> dst: array<u32>;
@group(0) @binding(2) var<uniform> P: Params3;

const W0: f32 = 0.33333334;
const W_AXIS: f32 = 0.055555556;
const W_DIAG: f32 = 0.027777778;
const NO_SLIP: u32 = 0u;
// the host's constants rounded to f32 (collision/common.rs Consts3)
const THIRD: f32 = 0.33333334;
const SIXTH: f32 = 0.16666667;
const TWELFTH: f32 = 0.083333336;

// Where population i of cell r comes from (Walls3::source): per axis, inside, wrapped
// (periodic) or across a wall; any no-slip wall crossed bounces the population back from the
// cell itself, free-slip walls mirror it (the wall-normal coordinate stays the cell's).
// Returns (plane, cell).
fn source(i: u32, r: vec3<i32>) -> vec2<u32> {
    let n = vec3<i32>(i32(P.nx), i32(P.ny), i32(P.nz));
    let c = C[i];
    var cell = r;
    var plane = i;
    var bounced = false;
    var mirrored = vec3<bool>(false, false, false);
    for (var a = 0; a < 3; a++) {
        let pos = r[a] - c[a];
        if (pos >= 0 && pos < n[a]) {
            cell[a] = pos;
        } else if (P.periodic[a] == 1u) {
            cell[a] = select(0, n[a] - 1, pos < 0);
        } else {
            let wall = select(P.high[a], P.low[a], pos < 0);
            if (wall == NO_SLIP) {
                bounced = true;
            } else {
                mirrored[a] = true;
            }
        }
    }
    if (bounced) {
        return vec2<u32>(OPP[i], u32((r.z * n.y + r.y) * n.x + r.x));
    }
    for (var a = 0; a < 3; a++) {
        if (mirrored[a]) {
            plane = MIRROR[a][plane];
            cell[a] = r[a];
        }
    }
    return vec2<u32>(plane, u32((cell.z * n.y + cell.y) * n.x + cell.x));
}

// f32 storage: f_i of the source lattice at (plane, cell), and the nineteen post-collision
// populations of `cell` into the destination lattice (the composition's load / store call
// these or the f16 ones of lbm3d_storage_f16.wgsl)
fn load_f32(plane: u32, cell: u32) -> f32 {
    return bitcast<f32>(src[plane * P.stride + cell]);
}

fn store_f32(cell: u32, f: ptr<function, array<f32, 19>>) {
    for (var i = 0u; i < 19u; i++) {
        dst[i * P.stride + cell] = bitcast<u32>((*f)[i]);
    }
}

// c . v of the representatives of the nine opposite pairs (1, 2), (3, 4), ..., (17, 18):
// x, y, z, x + y, x - y, x + z, x - z, y + z, y - z (collision/common.rs pair_dots)
fn pair_dots(v: vec3<f32>) -> array<f32, 9> {
    return array<f32, 9>(v.x, v.y, v.z, v.x + v.y, v.x - v.y, v.x + v.z, v.x - v.z,
        v.y + v.z, v.y - v.z);
}

fn pair_weight(p: u32) -> f32 {
    return select(W_DIAG, W_AXIS, p < 3u);
}

struct Moments {
    s: array<f32, 9>,
    rho: f32,
    j: vec3<f32>,
}

// pair sums and differences, density and momentum (collision/common.rs pair_sums, the same
// association)
fn pair_sums(f: ptr<function, array<f32, 19>>) -> Moments {
    var s: array<f32, 9>;
    var d: array<f32, 9>;
    for (var p = 0u; p < 9u; p++) {
        s[p] = (*f)[2u * p + 1u] + (*f)[2u * p + 2u];
        d[p] = (*f)[2u * p + 1u] - (*f)[2u * p + 2u];
    }
    let rho = (*f)[0] + (((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + (s[7] + s[8]))));
    let j = vec3<f32>(
        d[0] + (d[3] + d[4]) + (d[5] + d[6]),
        d[1] + (d[3] - d[4]) + (d[7] + d[8]),
        d[2] + (d[5] - d[6]) + (d[7] - d[8]));
    return Moments(s, rho, j);
}

fn velocity(m: Moments) -> vec3<f32> {
    let inv = 1.0 / m.rho;
    if (FORCED) {
        let h = 0.5 * P.force.xyz;
        return vec3<f32>((m.j.x + h.x) * inv, (m.j.y + h.y) * inv, (m.j.z + h.z) * inv);
    }
    return vec3<f32>(m.j.x * inv, m.j.y * inv, m.j.z * inv);
}

// BGK with Guo forcing by opposite pairs (collision/bgk.rs)
fn collide_bgk(f: ptr<function, array<f32, 19>>) {
    let m = pair_sums(f);
    let rho = m.rho;
    let u = velocity(m);
    let F = P.force.xyz;
    let omega = P.omega;
    let base = 1.0 - 1.5 * (u.x * u.x + u.y * u.y + u.z * u.z);
    let keep = 1.0 - omega;
    let orho = omega * rho;
    let factor = 1.0 - 0.5 * omega;
    let m3uf = -(3.0 * (u.x * F.x + u.y * F.y + u.z * F.z));
    if (FORCED) {
        (*f)[0] = keep * (*f)[0] + orho * W0 * base + factor * W0 * m3uf;
    } else {
        (*f)[0] = keep * (*f)[0] + orho * W0 * base;
    }
    let cu = pair_dots(u);
    let cf = pair_dots(F);
    for (var p = 0u; p < 9u; p++) {
        let i = 2u * p + 1u;
        let o = i + 1u;
        let w = pair_weight(p);
        let a = orho * w;
        let sym = base + 4.5 * cu[p] * cu[p];
        let anti = 3.0 * cu[p];
        if (FORCED) {
            let gw = factor * w;
            let ssym = gw * (9.0 * cu[p] * cf[p] + m3uf);
            let santi = gw * (3.0 * cf[p]);
            (*f)[i] = keep * (*f)[i] + a * (sym + anti) + (ssym + santi);
            (*f)[o] = keep * (*f)[o] + a * (sym - anti) + (ssym - santi);
        } else {
            (*f)[i] = keep * (*f)[i] + a * (sym + anti);
            (*f)[o] = keep * (*f)[o] + a * (sym - anti);
        }
    }
}

// TRT with Guo forcing split into even and odd parts (collision/trt.rs)
fn collide_trt(f: ptr<function, array<f32, 19>>) {
    let m = pair_sums(f);
    let rho = m.rho;
    let u = velocity(m);
    let F = P.force.xyz;
    let op = P.omega_plus;
    let om = P.omega_minus;
    let factor_plus = 1.0 - 0.5 * op;
    let factor_minus = 1.0 - 0.5 * om;
    let usq = 1.5 * (u.x * u.x + u.y * u.y + u.z * u.z);
    let uf = u.x * F.x + u.y * F.y + u.z * F.z;
    let feq0 = W0 * rho * (1.0 - usq);
    (*f)[0] = (*f)[0] - op * ((*f)[0] - feq0);
    if (FORCED) {
        (*f)[0] += factor_plus * W0 * (-(3.0 * uf));
    }
    let cu = pair_dots(u);
    let cf = pair_dots(F);
    for (var p = 0u; p < 9u; p++) {
        let i = 2u * p + 1u;
        let o = i + 1u;
        let w = pair_weight(p);
        let fp = 0.5 * ((*f)[i] + (*f)[o]);
        let fm = 0.5 * ((*f)[i] - (*f)[o]);
        let eqp = w * rho * (1.0 + 4.5 * cu[p] * cu[p] - usq);
        let eqm = w * rho * 3.0 * cu[p];
        let dp = op * (fp - eqp);
        let dm = om * (fm - eqm);
        var fi = (*f)[i] - dp - dm;
        var fo = (*f)[o] - dp + dm;
        if (FORCED) {
            let sp = factor_plus * w * (9.0 * cu[p] * cf[p] - 3.0 * uf);
            let sm = factor_minus * w * 3.0 * cf[p];
            fi += sp + sm;
            fo += sp - sm;
        }
        (*f)[i] = fi;
        (*f)[o] = fo;
    }
}

// The recursive-regularised BGK with Guo forcing (collision/regularized.rs): the second-order
// non-equilibrium moment relaxed, the third-order ones rebuilt by the recursion, the rest
// discarded.
fn collide_regularized(f: ptr<function, array<f32, 19>>) {
    let m = pair_sums(f);
    let rho = m.rho;
    let inv_rho = 1.0 / rho;
    var ru = m.j;
    if (FORCED) {
        ru = m.j + 0.5 * P.force.xyz;
    }
    let ux = ru.x * inv_rho;
    let uy = ru.y * inv_rho;
    let uz = ru.z * inv_rho;
    let s = m.s;
    let pxx = s[0] + (s[3] + s[4]) + (s[5] + s[6]);
    let pyy = s[1] + (s[3] + s[4]) + (s[7] + s[8]);
    let pzz = s[2] + (s[5] + s[6]) + (s[7] + s[8]);
    let pxy = s[3] - s[4];
    let pxz = s[5] - s[6];
    let pyz = s[7] - s[8];
    let third_rho = THIRD * rho;
    let rxx = ru.x * ux;
    let ryy = ru.y * uy;
    let rzz = ru.z * uz;
    let rxy = ru.x * uy;
    let rxz = ru.x * uz;
    let ryz = ru.y * uz;
    var q = array<f32, 6>(pxx - third_rho - rxx, pyy - third_rho - ryy, pzz - third_rho - rzz,
        pxy - rxy, pxz - rxz, pyz - ryz);
    var sf = array<f32, 6>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    if (FORCED) {
        let F = P.force.xyz;
        sf = array<f32, 6>(ux * F.x, uy * F.y, uz * F.z, 0.5 * (ux * F.y + uy * F.x),
            0.5 * (ux * F.z + uz * F.x), 0.5 * (uy * F.z + uz * F.y));
        for (var c = 0; c < 6; c++) {
            q[c] = q[c] + sf[c];
        }
    }
    var omega = P.omega;
    if (OPERATOR == 3u) {
        // 1/tau_eff = 2 / (tau + sqrt(tau^2 + eddy |q| / rho)) (collision/regularized.rs Les3)
        let q2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2]
            + 2.0 * (q[3] * q[3] + q[4] * q[4] + q[5] * q[5]);
        omega = 2.0 / (P.les.x + sqrt(P.les.y + P.les.z * sqrt(q2) * inv_rho));
    }
    let keep = 1.0 - omega;
    let axx = rxx + keep * q[0] + sf[0];
    let ayy = ryy + keep * q[1] + sf[1];
    let azz = rzz + keep * q[2] + sf[2];
    let axy = rxy + keep * q[3] + sf[3];
    let axz = rxz + keep * q[4] + sf[4];
    let ayz = ryz + keep * q[5] + sf[5];
    let bxyy = rxy * uy + keep * (2.0 * uy * q[3] + ux * q[1]);
    let bxzz = rxz * uz + keep * (2.0 * uz * q[4] + ux * q[2]);
    let bxxy = rxx * uy + keep * (2.0 * ux * q[3] + uy * q[0]);
    let byzz = ryz * uz + keep * (2.0 * uz * q[5] + uy * q[2]);
    let bxxz = rxx * uz + keep * (2.0 * ux * q[4] + uz * q[0]);
    let byyz = ryy * uz + keep * (2.0 * uy * q[5] + uz * q[1]);
    var j = ru;
    if (FORCED) {
        j = ru + 0.5 * P.force.xyz;
    }
    let t3 = THIRD * (axx + ayy + azz);
    (*f)[0] = W0 * rho - 1.5 * t3;
    let r_axis = W_AXIS * rho;
    let r_diag = W_DIAG * rho;
    var sym: array<f32, 9>;
    var anti: array<f32, 9>;
    sym[0] = r_axis + 0.25 * (axx - t3);
    anti[0] = SIXTH * j.x - 0.5 * (bxyy + bxzz);
    sym[1] = r_axis + 0.25 * (ayy - t3);
    anti[1] = SIXTH * j.y - 0.5 * (bxxy + byzz);
    sym[2] = r_axis + 0.25 * (azz - t3);
    anti[2] = SIXTH * j.z - 0.5 * (bxxz + byyz);
    let dxy = r_diag + 0.125 * (axx + ayy - t3);
    let exy = 0.25 * axy;
    sym[3] = dxy + exy;
    anti[3] = TWELFTH * (j.x + j.y) + 0.25 * (bxxy + bxyy);
    sym[4] = dxy - exy;
    anti[4] = TWELFTH * (j.x - j.y) + 0.25 * (bxyy - bxxy);
    let dxz = r_diag + 0.125 * (axx + azz - t3);
    let exz = 0.25 * axz;
    sym[5] = dxz + exz;
    anti[5] = TWELFTH * (j.x + j.z) + 0.25 * (bxxz + bxzz);
    sym[6] = dxz - exz;
    anti[6] = TWELFTH * (j.x - j.z) + 0.25 * (bxzz - bxxz);
    let dyz = r_diag + 0.125 * (ayy + azz - t3);
    let eyz = 0.25 * ayz;
    sym[7] = dyz + eyz;
    anti[7] = TWELFTH * (j.y + j.z) + 0.25 * (byyz + byzz);
    sym[8] = dyz - eyz;
    anti[8] = TWELFTH * (j.y - j.z) + 0.25 * (byzz - byyz);
    for (var p = 0u; p < 9u; p++) {
        (*f)[2u * p + 1u] = sym[p] + anti[p];
        (*f)[2u * p + 2u] = sym[p] - anti[p];
    }
}

@compute @workgroup_size(64, 1, 1)
fn stream_collide(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= P.nx || gid.y >= P.ny || gid.z >= P.nz) {
        return;
    }
    let r = vec3<i32>(i32(gid.x), i32(gid.y), i32(gid.z));
    var f: array<f32, 19>;
    for (var i = 0u; i < 19u; i++) {
        f[i] = load(source(i, r));
    }
    if (OPERATOR == 0u) {
        collide_bgk(&f);
    } else if (OPERATOR == 1u) {
        collide_trt(&f);
    } else {
        collide_regularized(&f);
    }
    store((gid.z * P.ny + gid.y) * P.nx + gid.x, &f);
}
