// The boundary pass (fsi/src/lbm/domain.rs `Domain::apply`): after the bulk step, every cell
// next to an inlet, outlet or obstacle is recomputed from the source lattice with its nine
// precomputed rules (moving-wall inlet, anti-bounce-back or convective outlet, Bouzidi / central
// linear interpolated bounce-back), collided with the same operator and written over the bulk
// result. The momentum exchanged on every cut link (Mei et al. 2002) is stored per link, minus
// its rest part 2 w_i c_i (summed exactly on the host), for the device reduction
// (lbm_force_reduce.wgsl). Every rule is written for the shifted populations g = f - w: the
// interpolations have coefficients summing to one between populations of equal weight, so they
// read the same; the inlet adds 6 w rho c.u to g_opp; the anti-bounce-back outlet gives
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

@compute @workgroup_size(64, 1, 1)
fn boundary(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>) {
    let k = linear_index(gid, groups);
    if (k >= P.n_boundary) {
        return;
    }
    let here = boundary_cells[k];
    let x = here % P.nx;
    let y = here / P.nx;
    FX = P.fx;
    FY = P.fy;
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
            // convective: f_i(N, t+1) = (f_i(N, t) + U f_i(N-1, t+1)) / (1 + U)
            let s = source(i, y);
            let nb = src_load(u32(s.x), u32(s.y) * P.nx + wrap_x(x - 1u, s.z));
            let lambda = P.outlet_lambda;
            f[i] = (outlet_memory[y * 3u + outlet_slot(i)] + lambda * nb) / (1.0 + lambda);
        }
    }
    for (var i = 0u; i < 9u; i++) {
        let r = rules[k * 9u + i];
        var m = vec2<f32>(0.0);
        if (r.kind == 1u) {
            // the fluid gains c_i (f_i + f*_opp): the obstacle the opposite; g carries no rest part
            let dev = src_load(OPP[i], here) + f[i];
            m = -vec2<f32>(f32(CX[i]), f32(CY[i])) * dev;
        } else if (r.kind == 3u && (i == 3u || i == 6u || i == 7u)) {
            outlet_memory[y * 3u + outlet_slot(i)] = f[i];
        }
        link_force[k * 9u + i] = m;
    }
    collide(&f);
    dst_store(here, f);
}
