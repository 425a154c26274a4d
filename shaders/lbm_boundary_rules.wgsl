// The streamed populations of a boundary cell under its nine precomputed rules
// (fsi/src/lbm/domain/pass.rs `Domain::apply`): the one implementation of the boundary-cell rules,
// shared by the boundary pass (lbm_boundary.wgsl, which collides the result) and the moments
// read-out at a list of cells (lbm_gather.wgsl, which reports its moments). Not a kernel: the
// Rust side composes it after the collision into the kernels that name it
// (fsi/src/lbm/gpu/shaders.rs). Every rule is written for the shifted populations g = f - w:
// the interpolations have coefficients summing to one between populations of equal weight, so
// they read the same; the inlet adds 6 w rho c.u to g_opp; the anti-bounce-back outlet gives
// g_i = -g_opp + 2 w (9/2 (c.u)^2 - 3/2 u^2).

// u_w = u(N) + (u(N) - u(N-1)) / 2 from the source moments of the last two columns.
fn outlet_velocity(x: u32, y: u32) -> vec2<f32> {
    var u: array<vec2<f32>, 2>;
    for (var k = 0u; k < 2u; k++) {
        let c = y * P.nx + x - k;
        var rho = 1.0;
        var jx = 0.0;
        var jy = 0.0;
        for (var i = 0u; i < 9u; i++) {
            let v = src_load(i, c);
            rho += v;
            jx += v * f32(CX[i]);
            jy += v * f32(CY[i]);
        }
        let m = select(rho, 1.0, P.incompressible != 0u);
        u[k] = vec2<f32>(jx / m, jy / m);
    }
    return 1.5 * u[0] - 0.5 * u[1];
}

// position of direction i among the outlet's incoming directions (3, 6, 7)
fn outlet_slot(i: u32) -> u32 {
    return select(select(2u, 1u, i == 6u), 0u, i == 3u);
}

// The streamed populations of boundary cell k (cell `here` = (x, y)) from the source lattice,
// before the collision: rule kind 0 pull, 1 interpolated bounce-back (Bouzidi / central
// linear), 2 moving-wall inlet (inflow at slot P.slot), 3 outlet (anti-bounce-back pressure
// outlet, or convective from the outlet memory of the last step).
fn boundary_streamed(k: u32, here: u32, x: u32, y: u32) -> array<f32, 9> {
    var f: array<f32, 9>;
    var outlet_u = vec2<f32>(0.0);
    var have_outlet_u = false;
    for (var i = 0u; i < 9u; i++) {
        let r = rules[k * 9u + i];
        if (r.kind == 0u) {
            f[i] = src_load(r.plane, r.cell);
        } else if (r.kind == 1u) {
            f[i] = r.a * src_load(OPP[i], here) + r.b * src_load(r.plane, r.cell)
                + r.c * src_load(i, here);
        } else if (r.kind == 2u) {
            var rho = 1.0;
            if (P.incompressible == 0u) {
                for (var j = 0u; j < 9u; j++) {
                    rho += src_load(j, here);
                }
            }
            // the inflow where the link crosses the inlet plane, x_f - c_i / 2 (Krüger et al.
            // 2017, sec. 5.3.3): the row's centre, or the edge below / above it for diagonals
            var at = inflow_base() + y;
            if (CY[i] == 1) {
                at = inflow_base() + P.ny + y;
            } else if (CY[i] == -1) {
                at = inflow_base() + P.ny + y + 1u;
            }
            let u = inflow[at];
            let cu = f32(CX[i]) * u.x + f32(CY[i]) * u.y;
            f[i] = src_load(OPP[i], here) + 6.0 * W[i] * rho * cu;
        } else if (P.outlet == 0u) {
            if (!have_outlet_u) {
                outlet_u = outlet_velocity(x, y);
                have_outlet_u = true;
            }
            let cu = f32(CX[i]) * outlet_u.x + f32(CY[i]) * outlet_u.y;
            let usq = outlet_u.x * outlet_u.x + outlet_u.y * outlet_u.y;
            f[i] = -src_load(OPP[i], here) + 2.0 * W[i] * (4.5 * cu * cu - 1.5 * usq);
        } else {
            // convective: f_i(N, t+1) = (f_i(N, t) + U f_i(N-1, t+1)) / (1 + U), the memory of
            // incoming 3, 6, 7 (written by the boundary pass, read before it by the read-out)
            let s = source(i, y);
            let nb = src_load(u32(s.x), u32(s.y) * P.nx + wrap_x(x - 1u, s.z));
            let lambda = P.outlet_lambda;
            f[i] = (outlet_memory[y * 3u + outlet_slot(i)] + lambda * nb) / (1.0 + lambda);
        }
    }
    return f;
}
