// Cells inside obstacles are reset to rest (f_i = w_i, g_i = 0) after every step, as on the CPU.

@compute @workgroup_size(64, 1, 1)
fn reset_solid(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>) {
    let k = linear_index(gid, groups);
    if (k >= P.n_solid) {
        return;
    }
    dst_store(solid_cells[k], array<f32, 9>());
}
