// Divergence check on the device: flags[0] becomes non-zero when any population of the source
// lattice is infinite or NaN (exponent bits all set; a bit test, which fast-math compilers
// cannot fold away as they may `x != x`).

@compute @workgroup_size(64, 1, 1)
fn check_finite(@builtin(global_invocation_id) gid: vec3<u32>) {
    let x = gid.x;
    let y = gid.y;
    if (x >= P.nx || y >= P.ny) {
        return;
    }
    let c = y * P.nx + x;
    var bad = 0u;
    for (var i = 0u; i < 9u; i++) {
        let bits = bitcast<u32>(src_load(i, c));
        bad = bad | u32((bits & 0x7f800000u) == 0x7f800000u);
    }
    if (bad != 0u) {
        atomicOr(&flags[0], 1u);
    }
}
