// Obstacle forces reduced on the device: one workgroup per obstacle sums the link momenta of
// lbm_boundary.wgsl in a fixed order (strided partial sums, then a tree), so the result does
// not depend on scheduling, and writes it to this step's slot of the force ring.

const REDUCE_THREADS: u32 = 256u;
var<workgroup> partial: array<vec2<f32>, 256>;

@compute @workgroup_size(256, 1, 1)
fn reduce_forces(@builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>) {
    let obstacle = wid.x;
    var s = vec2<f32>(0.0);
    let n = P.n_boundary * 9u;
    for (var j = lid.x; j < n; j += REDUCE_THREADS) {
        let r = rules[j];
        if (r.kind == 1u && r.obstacle == obstacle) {
            s += link_force[j];
        }
    }
    partial[lid.x] = s;
    workgroupBarrier();
    for (var w = REDUCE_THREADS / 2u; w > 0u; w = w / 2u) {
        if (lid.x < w) {
            partial[lid.x] = partial[lid.x] + partial[lid.x + w];
        }
        workgroupBarrier();
    }
    if (lid.x == 0u) {
        forces[P.ring_slot * P.n_obstacles + obstacle] = partial[0];
    }
}
