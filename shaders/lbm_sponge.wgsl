// Absorbing layers (fsi/src/lbm/domain/sponge.rs `relax`): the destination populations of each
// layer cell relax towards the equilibrium of the inflow state of its row,
// f <- f + sigma (f_eq - f) (the same for the shifted g = f - w).

@compute @workgroup_size(64, 1, 1)
fn sponge(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>) {
    let k = linear_index(gid, groups);
    if (k >= P.n_sponge) {
        return;
    }
    let e = sponge_cells[k];
    let sigma = bitcast<f32>(e.z);
    let u = inflow[inflow_base() + e.y];
    let feq = equilibrium_shifted(0.0, u.x, u.y);
    var f: array<f32, 9>;
    for (var i = 0u; i < 9u; i++) {
        let v = dst_load(i, e.x);
        f[i] = v + sigma * (feq[i] - v);
    }
    dst_store(e.x, f);
}
