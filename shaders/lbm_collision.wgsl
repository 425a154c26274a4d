// The collision operators of fsi/src/lbm/collision.rs, in the same arithmetic order (they agree
// with the CPU kernels to f32 rounding; compared in fsi/tests/lbm_gpu.rs). OPERATOR and FORCED
// are specialisation constants: 0 BGK, 1 TRT, 2 Smagorinsky-BGK, 3 recursive-regularised BGK,
// 4 regularised + Smagorinsky, 5 TRT towards He & Luo's incompressible equilibrium. Guo forcing
// with the uniform force density (P.fx, P.fy) when FORCED.

const OP_BGK: u32 = 0u;
const OP_TRT: u32 = 1u;
const OP_SMAGORINSKY: u32 = 2u;
const OP_REGULARIZED: u32 = 3u;
const OP_REGULARIZED_SMAGORINSKY: u32 = 4u;
const OP_INCOMPRESSIBLE_TRT: u32 = 5u;

// pair sums: (s13, s24, s57, s68), (diag, rho, jx, jy)
struct PairSums {
    s13: f32,
    s24: f32,
    s57: f32,
    s68: f32,
    diag: f32,
    rho: f32,
    jx: f32,
    jy: f32,
}

fn pair_sums(f: array<f32, 9>) -> PairSums {
    let s13 = f[1] + f[3];
    let d13 = f[1] - f[3];
    let s24 = f[2] + f[4];
    let d24 = f[2] - f[4];
    let s57 = f[5] + f[7];
    let d57 = f[5] - f[7];
    let s68 = f[6] + f[8];
    let d68 = f[6] - f[8];
    let diag = s57 + s68;
    return PairSums(s13, s24, s57, s68, diag, f[0] + ((s13 + s24) + diag), d13 + (d57 - d68),
        d24 + (d57 + d68));
}

// BGK relaxation by opposite pairs with rate omega (`relax_pairs`).
fn relax_pair(f: ptr<function, array<f32, 9>>, i: u32, o: u32, a: f32, gw: f32, base: f32,
    keep: f32, cu: f32, cu2: f32, cf: f32, m3uf: f32) {
    let sym = base + 4.5 * cu2;
    let anti = 3.0 * cu;
    if (FORCED) {
        let ssym = gw * (9.0 * cu * cf + m3uf);
        let santi = gw * (3.0 * cf);
        (*f)[i] = keep * (*f)[i] + a * (sym + anti) + (ssym + santi);
        (*f)[o] = keep * (*f)[o] + a * (sym - anti) + (ssym - santi);
    } else {
        (*f)[i] = keep * (*f)[i] + a * (sym + anti);
        (*f)[o] = keep * (*f)[o] + a * (sym - anti);
    }
}

fn relax_pairs(f: ptr<function, array<f32, 9>>, rho: f32, ux: f32, uy: f32, omega: f32) {
    let uxx = ux * ux;
    let uyy = uy * uy;
    let base = 1.0 - 1.5 * (uxx + uyy);
    let keep = 1.0 - omega;
    let orho = omega * rho;
    let a0 = orho * W0;
    let a1 = orho * W1;
    let a2 = orho * W5;
    let factor = 1.0 - 0.5 * omega;
    let g0 = factor * W0;
    let g1 = factor * W1;
    let g2 = factor * W5;
    let m3uf = -(3.0 * (ux * P.fx + uy * P.fy));
    if (FORCED) {
        (*f)[0] = keep * (*f)[0] + a0 * base + g0 * m3uf;
    } else {
        (*f)[0] = keep * (*f)[0] + a0 * base;
    }
    relax_pair(f, 1u, 3u, a1, g1, base, keep, ux, uxx, P.fx, m3uf);
    relax_pair(f, 2u, 4u, a1, g1, base, keep, uy, uyy, P.fy, m3uf);
    let upv = ux + uy;
    let umv = uy - ux;
    relax_pair(f, 5u, 7u, a2, g2, base, keep, upv, upv * upv, P.fx + P.fy, m3uf);
    relax_pair(f, 6u, 8u, a2, g2, base, keep, umv, umv * umv, P.fy - P.fx, m3uf);
}

fn collide_bgk(f: ptr<function, array<f32, 9>>) {
    let p = pair_sums(*f);
    let inv = 1.0 / p.rho;
    var ux = p.jx * inv;
    var uy = p.jy * inv;
    if (FORCED) {
        ux = (p.jx + 0.5 * P.fx) * inv;
        uy = (p.jy + 0.5 * P.fy) * inv;
    }
    relax_pairs(f, p.rho, ux, uy, P.omega_plus);
}

// TRT (Ginzburg), towards the weakly compressible or He & Luo's incompressible equilibrium.
fn collide_trt(f: ptr<function, array<f32, 9>>, incompressible: bool) {
    let g = *f;
    let rho = g[0] + g[1] + g[2] + g[3] + g[4] + g[5] + g[6] + g[7] + g[8];
    var jx = g[1] - g[3] + g[5] - g[6] - g[7] + g[8];
    var jy = g[2] - g[4] + g[5] + g[6] - g[7] - g[8];
    if (FORCED) {
        jx += 0.5 * P.fx;
        jy += 0.5 * P.fy;
    }
    var ux = jx;
    var uy = jy;
    if (!incompressible) {
        let inv = 1.0 / rho;
        ux = jx * inv;
        uy = jy * inv;
    }
    let usq = 1.5 * (ux * ux + uy * uy);
    let uf = ux * P.fx + uy * P.fy;
    var feq0 = W0 * rho * (1.0 - usq);
    if (incompressible) {
        feq0 = W0 * (rho - usq);
    }
    (*f)[0] = g[0] - P.omega_plus * (g[0] - feq0);
    if (FORCED) {
        (*f)[0] += P.factor_plus * W0 * (-(3.0 * uf));
    }
    for (var k = 0u; k < 4u; k++) {
        // i in 1, 2, 5, 6
        let i = select(k + 1u, k + 3u, k >= 2u);
        let o = OPP[i];
        let cu = f32(CX[i]) * ux + f32(CY[i]) * uy;
        let cf = f32(CX[i]) * P.fx + f32(CY[i]) * P.fy;
        let fp = 0.5 * (g[i] + g[o]);
        let fm = 0.5 * (g[i] - g[o]);
        var eqp = W[i] * rho * (1.0 + 4.5 * cu * cu - usq);
        var eqm = W[i] * rho * 3.0 * cu;
        if (incompressible) {
            eqp = W[i] * (rho + 4.5 * cu * cu - usq);
            eqm = W[i] * 3.0 * cu;
        }
        let dp = P.omega_plus * (fp - eqp);
        let dm = P.omega_minus * (fm - eqm);
        var out_i = g[i] - dp - dm;
        var out_o = g[o] - dp + dm;
        if (FORCED) {
            let sp = P.factor_plus * W[i] * (3.0 * 3.0 * cu * cf - 3.0 * uf);
            let sm = P.factor_minus * W[i] * 3.0 * cf;
            out_i += sp + sm;
            out_o += sp - sm;
        }
        (*f)[i] = out_i;
        (*f)[o] = out_o;
    }
}

// Density, 1/rho, rho u (Guo: j + F/2), u, force-corrected Pi_neq (xx, yy, xy) and the
// source's (u F + F u)/2 (`cell_moments`).
struct CellMoments {
    rho: f32,
    inv_rho: f32,
    rux: f32,
    ruy: f32,
    ux: f32,
    uy: f32,
    q: vec3<f32>,
    s: vec3<f32>,
}

fn cell_moments(f: array<f32, 9>) -> CellMoments {
    let p = pair_sums(f);
    let inv_rho = 1.0 / p.rho;
    var rux = p.jx;
    var ruy = p.jy;
    if (FORCED) {
        rux = p.jx + 0.5 * P.fx;
        ruy = p.jy + 0.5 * P.fy;
    }
    let ux = rux * inv_rho;
    let uy = ruy * inv_rho;
    let pxx = p.s13 + p.diag;
    let pyy = p.s24 + p.diag;
    let pxy = p.s57 - p.s68;
    let third_rho = 0.33333334 * p.rho;
    var q = vec3<f32>(pxx - third_rho - rux * ux, pyy - third_rho - ruy * uy, pxy - rux * uy);
    var s = vec3<f32>(0.0);
    if (FORCED) {
        s = vec3<f32>(ux * P.fx, uy * P.fy, 0.5 * (ux * P.fy + uy * P.fx));
        q = q + s;
    }
    return CellMoments(p.rho, inv_rho, rux, ruy, ux, uy, q, s);
}

// Smagorinsky rate 1/tau_eff = 2 / (tau + sqrt(tau^2 + 18 sqrt2 C_s^2 |Pi_neq| / rho)).
fn smagorinsky_omega(q: vec3<f32>, inv_rho: f32) -> f32 {
    let q2 = q.x * q.x + q.y * q.y + 2.0 * (q.z * q.z);
    let s = P.tau_sq + P.eddy * sqrt(q2) * inv_rho;
    return 2.0 / (P.tau + sqrt(s));
}

// Recursive-regularised collision from the Hermite coefficients (`regularized_collide`).
fn regularized_collide(f: ptr<function, array<f32, 9>>, m: CellMoments, omega: f32) {
    let keep = 1.0 - omega;
    let ux = m.ux;
    let uy = m.uy;
    let qxx = m.q.x;
    let qyy = m.q.y;
    let qxy = m.q.z;
    let rxx = m.rux * ux;
    let ryy = m.ruy * uy;
    let rxy = m.rux * uy;
    var axx = rxx + keep * qxx;
    var ayy = ryy + keep * qyy;
    var axy = rxy + keep * qxy;
    if (FORCED) {
        axx += m.s.x;
        ayy += m.s.y;
        axy += m.s.z;
    }
    let two_qxy = 2.0 * qxy;
    let bxxy = rxx * uy + keep * (two_qxy * ux + uy * qxx);
    let bxyy = ryy * ux + keep * (two_qxy * uy + ux * qyy);
    var jx = m.rux;
    var jy = m.ruy;
    if (FORCED) {
        jx = m.rux + 0.5 * P.fx;
        jy = m.ruy + 0.5 * P.fy;
    }
    let rho = m.rho;
    let third = 0.33333334;
    let a = third * axx;
    let b = third * ayy;
    let t = a + b;
    (*f)[0] = W0 * rho - 2.0 * t;
    let r1 = W1 * rho;
    let jx3 = third * jx;
    let jy3 = third * jy;
    let hxxy = 0.5 * bxxy;
    let hxyy = 0.5 * bxyy;
    var sym = r1 + a - 0.5 * b;
    var anti = jx3 - hxyy;
    (*f)[1] = sym + anti;
    (*f)[3] = sym - anti;
    sym = r1 + b - 0.5 * a;
    anti = jy3 - hxxy;
    (*f)[2] = sym + anti;
    (*f)[4] = sym - anti;
    let d = W5 * rho + 0.25 * t;
    let e = 0.25 * axy;
    sym = d + e;
    anti = 0.25 * (jx3 + jy3) + 0.5 * (hxxy + hxyy);
    (*f)[5] = sym + anti;
    (*f)[7] = sym - anti;
    sym = d - e;
    anti = 0.25 * (jy3 - jx3) + 0.5 * (hxxy - hxyy);
    (*f)[6] = sym + anti;
    (*f)[8] = sym - anti;
}

// The operator of this pipeline (`with_collider`).
fn collide(f: ptr<function, array<f32, 9>>) {
    if (OPERATOR == OP_BGK) {
        collide_bgk(f);
    } else if (OPERATOR == OP_TRT) {
        collide_trt(f, false);
    } else if (OPERATOR == OP_INCOMPRESSIBLE_TRT) {
        collide_trt(f, true);
    } else if (OPERATOR == OP_SMAGORINSKY) {
        let m = cell_moments(*f);
        relax_pairs(f, m.rho, m.ux, m.uy, smagorinsky_omega(m.q, m.inv_rho));
    } else if (OPERATOR == OP_REGULARIZED) {
        let m = cell_moments(*f);
        regularized_collide(f, m, P.omega_plus);
    } else {
        let m = cell_moments(*f);
        regularized_collide(f, m, smagorinsky_omega(m.q, m.inv_rho));
    }
}
