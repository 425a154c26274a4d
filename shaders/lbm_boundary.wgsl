// The boundary pass (fsi/src/lbm/domain/pass.rs `Domain::apply`): after the bulk step, every cell
// next to an inlet, outlet or obstacle is recomputed from the source lattice with its nine
// precomputed rules (moving-wall inlet, anti-bounce-back or convective outlet, Bouzidi / central
// linear interpolated bounce-back), collided with the same operator and written over the bulk
// result (under the uniform force plus the cell's local force, which the local_force kernel left
// in the first n_boundary entries of local_forces and this kernel clears). The rules themselves are `boundary_streamed` of lbm_boundary_rules.wgsl (shared with
// the moments read-out, lbm_gather.wgsl). The momentum exchanged on every cut link (Mei et al.
// 2002) is stored per link, minus its rest part 2 w_i c_i (summed exactly on the host), for the
// device reduction (lbm_force_reduce.wgsl).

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
    let local = local_forces[k];
    local_forces[k] = vec4<f32>(0.0);
    FX = P.fx + local.x;
    FY = P.fy + local.y;
    var f = boundary_streamed(k, here, x, y);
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
