// The collision operators of fsi/src/lbm/collision/, on the shifted populations
// g_i = f_i - w_i ("DDF shifting": Lehmann, Krause, Amati, Sega, Harting & Gekle, PRE 106,
// 015308, 2022; the CPU path stores f_i). Every GPU kernel works with g: the density deviation
// d = sum g_i (rho = 1 + d) and the momentum j = sum c_i g_i are sums of small numbers, and the
// equilibria are written as w_i [d (1 + X_i) + X_i], X_i = 3 c.u + 9/2 (c.u)^2 - 3/2 u^2, so f32
// resolves the deviations from rest (~3 w u) to 1e-7 of themselves instead of 1e-7 of w_i: at
// u ~ 1e-3 the CPU's f32 path loses a relative 1e-5 per step, this one 1e-7 (its round-off is
// below the CPU's, see fsi/tests/lbm_gpu_*.rs). Algebraically each operator is the CPU's
// (substitute f = g + w); they are compared in fsi/tests/lbm_gpu_kernels.rs.
//
// OPERATOR and FORCED are specialisation constants: 0 BGK, 1 TRT, 2 Smagorinsky-BGK,
// 3 recursive-regularised BGK, 4 regularised + Smagorinsky, 5 TRT towards He & Luo's
// incompressible equilibrium. Guo forcing with the uniform force density (FX, FY).

var<private> FX: f32;
var<private> FY: f32;

const OP_BGK: u32 = 0u;
const OP_TRT: u32 = 1u;
const OP_SMAGORINSKY: u32 = 2u;
const OP_REGULARIZED: u32 = 3u;
const OP_REGULARIZED_SMAGORINSKY: u32 = 4u;
const OP_INCOMPRESSIBLE_TRT: u32 = 5u;

// The odd (momentum-carrying) equilibrium weights 3 w_i, chosen so that 2 A1 + 4 A5 = 1 holds
// exactly in f32: A1 = f32(1/3), A5 = (1 - 2 A1) / 4 (both exact binary fractions). With
// 3 f32(1/9) and 3 f32(1/36) the equilibrium's momentum is j (1 + 1.3e-8): a systematic gain
// every step, measured as a Taylor-Green amplitude drifting by +0.9e-8 (BGK) to +2.2e-8 (TRT)
// per step at N = 128 against the f64 CPU run.
const A1: f32 = 0.33333334;
const A5: f32 = 0.083333328;
var<private> A: array<f32, 9> = array<f32, 9>(0.0, A1, A1, A1, A1, A5, A5, A5, A5);

// sums of the opposite pairs of g, the density deviation d and the momentum j
struct PairSums {
    s13: f32,
    s24: f32,
    s57: f32,
    s68: f32,
    diag: f32,
    d: f32,
    jx: f32,
    jy: f32,
}

fn pair_sums(g: array<f32, 9>) -> PairSums {
    let s13 = g[1] + g[3];
    let d13 = g[1] - g[3];
    let s24 = g[2] + g[4];
    let d24 = g[2] - g[4];
    let s57 = g[5] + g[7];
    let d57 = g[5] - g[7];
    let s68 = g[6] + g[8];
    let d68 = g[6] - g[8];
    let diag = s57 + s68;
    return PairSums(s13, s24, s57, s68, diag, g[0] + ((s13 + s24) + diag), d13 + (d57 - d68),
        d24 + (d57 + d68));
}

// Shifted second-order equilibrium at density 1 + d: w_i [d (1 + X_i) + X_i].
fn equilibrium_shifted(d: f32, ux: f32, uy: f32) -> array<f32, 9> {
    let usq = 1.5 * (ux * ux + uy * uy);
    var geq: array<f32, 9>;
    for (var i = 0u; i < 9u; i++) {
        let cu = 3.0 * (f32(CX[i]) * ux + f32(CY[i]) * uy);
        let x = cu + 0.5 * cu * cu - usq;
        geq[i] = W[i] * (d * (1.0 + x) + x);
    }
    return geq;
}

// BGK relaxation of one opposite pair (`relax_pairs`): g <- g - omega (g - g_eq) + S.
fn relax_pair(g: ptr<function, array<f32, 9>>, i: u32, o: u32, w: f32, a: f32, factor: f32,
    omega: f32, d: f32, usq: f32, cu: f32, cf: f32, m3uf: f32) {
    let e2 = 4.5 * cu * cu - usq;
    // w_i [e2 + d (1 + e2)] +- 3 w_i c.u (1 + d)
    let even = w * (e2 + d * (1.0 + e2));
    let odd = a * cu * (1.0 + d);
    let eq_i = even + odd;
    let eq_o = even - odd;
    var s_i = 0.0;
    var s_o = 0.0;
    if (FORCED) {
        let ssym = factor * w * (9.0 * cu * cf + m3uf);
        let santi = factor * a * cf;
        s_i = ssym + santi;
        s_o = ssym - santi;
    }
    // g - omega (g - g_eq): the non-equilibrium part, which carries the stress, is formed
    // first; (1 - omega) g + omega g_eq rounds it to ulp(g) ~ 1e-3 of itself (measured: the f32
    // Poiseuille profile off by 7.7e-5 of u_c that way, 1.2e-6 like f64 this way)
    (*g)[i] = (*g)[i] - omega * ((*g)[i] - eq_i) + s_i;
    (*g)[o] = (*g)[o] - omega * ((*g)[o] - eq_o) + s_o;
}

fn relax_pairs(g: ptr<function, array<f32, 9>>, d: f32, ux: f32, uy: f32, omega: f32) {
    let usq = 1.5 * (ux * ux + uy * uy);
    let factor = 1.0 - 0.5 * omega;
    let m3uf = -(3.0 * (ux * FX + uy * FY));
    var s0 = 0.0;
    if (FORCED) {
        s0 = factor * W0 * m3uf;
    }
    (*g)[0] = (*g)[0] - omega * ((*g)[0] - W0 * (d * (1.0 - usq) - usq)) + s0;
    relax_pair(g, 1u, 3u, W1, A1, factor, omega, d, usq, ux, FX, m3uf);
    relax_pair(g, 2u, 4u, W1, A1, factor, omega, d, usq, uy, FY, m3uf);
    relax_pair(g, 5u, 7u, W5, A5, factor, omega, d, usq, ux + uy, FX + FY, m3uf);
    relax_pair(g, 6u, 8u, W5, A5, factor, omega, d, usq, uy - ux, FY - FX, m3uf);
}

// j / (1 + d) as j - j d / (1 + d): the division's rounding (up to a few ulps on GPUs, the same
// sign in every cell where rho ~ 1, so it accumulates like a force) then only touches the small
// correction. A plain j / rho measured a relative 3e-5 drift of the Taylor-Green decay at
// N = 128 on lavapipe.
fn over_rho(j: f32, d: f32, d_over_rho: f32) -> f32 {
    return j - j * d_over_rho;
}

fn collide_bgk(g: ptr<function, array<f32, 9>>) {
    let p = pair_sums(*g);
    let r = p.d / (1.0 + p.d);
    var jx = p.jx;
    var jy = p.jy;
    if (FORCED) {
        jx = p.jx + 0.5 * FX;
        jy = p.jy + 0.5 * FY;
    }
    relax_pairs(g, p.d, over_rho(jx, p.d, r), over_rho(jy, p.d, r), P.omega_plus);
}

// TRT (Ginzburg), towards the weakly compressible or He & Luo's incompressible equilibrium.
fn collide_trt(g: ptr<function, array<f32, 9>>, incompressible: bool) {
    let h = *g;
    let p = pair_sums(h);
    let d = p.d;
    let rho = 1.0 + d;
    var jx = p.jx;
    var jy = p.jy;
    if (FORCED) {
        jx += 0.5 * FX;
        jy += 0.5 * FY;
    }
    var ux = jx;
    var uy = jy;
    if (!incompressible) {
        let r = d / rho;
        ux = over_rho(jx, d, r);
        uy = over_rho(jy, d, r);
    }
    let usq = 1.5 * (ux * ux + uy * uy);
    let uf = ux * FX + uy * FY;
    // f_eq,0 - w_0: w_0 (rho (1 - 3/2 u^2) - 1), incompressible w_0 (d - 3/2 u^2)
    var geq0 = W0 * (d * (1.0 - usq) - usq);
    if (incompressible) {
        geq0 = W0 * (d - usq);
    }
    (*g)[0] = h[0] - P.omega_plus * (h[0] - geq0);
    if (FORCED) {
        (*g)[0] += P.factor_plus * W0 * (-(3.0 * uf));
    }
    for (var k = 0u; k < 4u; k++) {
        // i in 1, 2, 5, 6
        let i = select(k + 1u, k + 3u, k >= 2u);
        let o = OPP[i];
        let cu = f32(CX[i]) * ux + f32(CY[i]) * uy;
        let cf = f32(CX[i]) * FX + f32(CY[i]) * FY;
        let gp = 0.5 * (h[i] + h[o]);
        let gm = 0.5 * (h[i] - h[o]);
        let e2 = 4.5 * cu * cu - usq;
        // even part of the equilibrium minus w_i, odd part
        var eqp = W[i] * (d * (1.0 + e2) + e2);
        var eqm = A[i] * rho * cu;
        if (incompressible) {
            eqp = W[i] * (d + e2);
            eqm = A[i] * cu;
        }
        let dp = P.omega_plus * (gp - eqp);
        let dm = P.omega_minus * (gm - eqm);
        var out_i = h[i] - dp - dm;
        var out_o = h[o] - dp + dm;
        if (FORCED) {
            let sp = P.factor_plus * W[i] * (9.0 * cu * cf - 3.0 * uf);
            let sm = P.factor_minus * A[i] * cf;
            out_i += sp + sm;
            out_o += sp - sm;
        }
        (*g)[i] = out_i;
        (*g)[o] = out_o;
    }
}

// Density deviation, 1/rho, rho u (Guo: j + F/2), u, force-corrected Pi_neq (xx, yy, xy) and
// the source's (u F + F u)/2 (`cell_moments`). With g: sum c_x^2 f = sum c_x^2 g + 1/3, so
// Pi_neq,xx = sum c_x^2 g - d/3 - rho u_x u_x.
struct CellMoments {
    d: f32,
    rho: f32,
    inv_rho: f32,
    rux: f32,
    ruy: f32,
    ux: f32,
    uy: f32,
    q: vec3<f32>,
    s: vec3<f32>,
}

fn cell_moments(g: array<f32, 9>) -> CellMoments {
    let p = pair_sums(g);
    let rho = 1.0 + p.d;
    let inv_rho = 1.0 / rho;
    var rux = p.jx;
    var ruy = p.jy;
    if (FORCED) {
        rux = p.jx + 0.5 * FX;
        ruy = p.jy + 0.5 * FY;
    }
    let r = p.d * inv_rho;
    let ux = over_rho(rux, p.d, r);
    let uy = over_rho(ruy, p.d, r);
    let third_d = 0.33333334 * p.d;
    var q = vec3<f32>(
        (p.s13 + p.diag) - third_d - rux * ux,
        (p.s24 + p.diag) - third_d - ruy * uy,
        (p.s57 - p.s68) - rux * uy);
    var s = vec3<f32>(0.0);
    if (FORCED) {
        s = vec3<f32>(ux * FX, uy * FY, 0.5 * (ux * FY + uy * FX));
        q = q + s;
    }
    return CellMoments(p.d, rho, inv_rho, rux, ruy, ux, uy, q, s);
}

// Smagorinsky rate 1/tau_eff = 2 / (tau + sqrt(tau^2 + 18 sqrt2 C_s^2 |Pi_neq| / rho)).
fn smagorinsky_omega(q: vec3<f32>, inv_rho: f32) -> f32 {
    let q2 = q.x * q.x + q.y * q.y + 2.0 * (q.z * q.z);
    let s = P.tau_sq + P.eddy * sqrt(q2) * inv_rho;
    return 2.0 / (P.tau + sqrt(s));
}

// Recursive-regularised collision from the Hermite coefficients (`regularized_collide`); the
// rest weights leave as w_i rho - w_i = w_i d.
fn regularized_collide(g: ptr<function, array<f32, 9>>, m: CellMoments, omega: f32) {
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
        jx = m.rux + 0.5 * FX;
        jy = m.ruy + 0.5 * FY;
    }
    let third = A1;
    let a = third * axx;
    let b = third * ayy;
    let t = a + b;
    (*g)[0] = W0 * m.d - 2.0 * t;
    let r1 = W1 * m.d;
    let jx3 = A1 * jx;
    let jy3 = A1 * jy;
    let hxxy = 0.5 * bxxy;
    let hxyy = 0.5 * bxyy;
    var sym = r1 + a - 0.5 * b;
    var anti = jx3 - hxyy;
    (*g)[1] = sym + anti;
    (*g)[3] = sym - anti;
    sym = r1 + b - 0.5 * a;
    anti = jy3 - hxxy;
    (*g)[2] = sym + anti;
    (*g)[4] = sym - anti;
    let dd = W5 * m.d + 0.25 * t;
    let e = 0.25 * axy;
    sym = dd + e;
    // momentum exactly j: 2 A1 + 4 A5 = 1
    anti = A5 * (jx + jy) + 0.5 * (hxxy + hxyy);
    (*g)[5] = sym + anti;
    (*g)[7] = sym - anti;
    sym = dd - e;
    anti = A5 * (jy - jx) + 0.5 * (hxxy - hxyy);
    (*g)[6] = sym + anti;
    (*g)[8] = sym - anti;
}

// The operator of this pipeline (`with_collider`).
fn collide(g: ptr<function, array<f32, 9>>) {
    if (OPERATOR == OP_BGK) {
        collide_bgk(g);
    } else if (OPERATOR == OP_TRT) {
        collide_trt(g, false);
    } else if (OPERATOR == OP_INCOMPRESSIBLE_TRT) {
        collide_trt(g, true);
    } else if (OPERATOR == OP_SMAGORINSKY) {
        let m = cell_moments(*g);
        relax_pairs(g, m.d, m.ux, m.uy, smagorinsky_omega(m.q, m.inv_rho));
    } else if (OPERATOR == OP_REGULARIZED) {
        let m = cell_moments(*g);
        regularized_collide(g, m, P.omega_plus);
    } else {
        let m = cell_moments(*g);
        regularized_collide(g, m, smagorinsky_omega(m.q, m.inv_rho));
    }
}
