// The fused bulk step (fsi/src/lbm/kernel.rs): every cell pulls its nine populations from the
// source lattice (periodic in x; walls in y by the WALLS rule), collides them and writes the
// destination lattice. One invocation per cell, rows of 64-wide workgroups (coalesced).

@compute @workgroup_size(64, 1, 1)
fn stream_collide(@builtin(global_invocation_id) gid: vec3<u32>) {
    let x = gid.x;
    let y = gid.y;
    if (x >= P.nx || y >= P.ny) {
        return;
    }
    FX = P.fx;
    FY = P.fy;
    var f: array<f32, 9>;
    f[0] = pull(0u, x, y);
    f[1] = pull(1u, x, y);
    f[2] = pull(2u, x, y);
    f[3] = pull(3u, x, y);
    f[4] = pull(4u, x, y);
    f[5] = pull(5u, x, y);
    f[6] = pull(6u, x, y);
    f[7] = pull(7u, x, y);
    f[8] = pull(8u, x, y);
    collide(&f);
    dst_store(y * P.nx + x, f);
}
