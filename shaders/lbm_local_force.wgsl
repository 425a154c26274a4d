// Cells with a local force density (fsi/src/lbm/cpu.rs `Lbm::set_local_forces`): after the bulk
// step each is recomputed from the same pulled populations and collided with Guo forcing under
// its total force, uniform plus local (this pipeline is always built with FORCED). A boundary
// cell's force is handed to the boundary kernel instead, which recomputes that cell with its own
// rules (as `Domain::apply` does on the CPU).

@compute @workgroup_size(64, 1, 1)
fn local_force(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>) {
    let k = linear_index(gid, groups);
    if (k >= P.n_local) {
        return;
    }
    let e = local_forces[P.n_boundary + k];
    let boundary = bitcast<u32>(e.w);
    if (boundary != NOT_BOUNDARY) {
        local_forces[boundary] = vec4<f32>(e.y, e.z, 0.0, 0.0);
        return;
    }
    let cell = bitcast<u32>(e.x);
    let x = cell % P.nx;
    let y = cell / P.nx;
    FX = P.fx + e.y;
    FY = P.fy + e.z;
    var f: array<f32, 9>;
    for (var i = 0u; i < 9u; i++) {
        f[i] = pull(i, x, y);
    }
    collide(&f);
    dst_store(cell, f);
}
