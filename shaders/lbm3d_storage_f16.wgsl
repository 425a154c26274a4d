// f16 population storage of the D3Q19 device lattice, appended to lbm3d_d3q19.wgsl for
// DeviceStorage3::F16 (fsi/src/lbm3d/gpu/storage.rs is its host side). pack2x16float and
// unpack2x16float need naga's SHADER_FLOAT16_IN_FLOAT32 capability, which wgpu grants on the
// Vulkan, Metal and DX12 adapters this crate enables.
//
// What is stored: 2^15 (f_i - w_i) as IEEE half, packed with WGSL's core pack2x16float /
// unpack2x16float (no shader-f16 extension). The shift ("DDF shifting", Lehmann et al.,
// Phys. Rev. E 106, 015308, 2022) lets the 11 significant bits resolve the deviation from
// rest rather than w_i itself; the scale (their FP16S) keeps the small shifted populations of
// a slow flow out of f16's subnormal range (normal down to 2^-29, range |g| < 1.999). A value
// outside that range packs to an indeterminate half (WGSL spec, pack2x16float): a diverged
// state, which the f32 path would show as non-finite.
//
// Layout: ten word planes; plane 0 holds the rest population in its low half (the high half
// unused), plane k (1..=9) the opposite pair (2k - 1, 2k) in (low, high). Each invocation
// writes only its own cell's words, so no two invocations write one word; a pull reads one
// half of a word whose other half a neighbour reads. The collision stays in f32.

const F16_SCALE: f32 = 32768.0;
const F16_UNSCALE: f32 = 3.0517578e-5;

fn storage_weight(i: u32) -> f32 {
    if (i == 0u) {
        return W0;
    }
    return select(W_DIAG, W_AXIS, i < 7u);
}

// f_i = 2^-15 h + w_i of the half of word plane (i + 1) / 2 that holds population i
fn load_f16(plane: u32, cell: u32) -> f32 {
    let pair = unpack2x16float(src[((plane + 1u) / 2u) * P.stride + cell]);
    let high = plane != 0u && (plane & 1u) == 0u;
    return select(pair.x, pair.y, high) * F16_UNSCALE + storage_weight(plane);
}

fn store_f16(cell: u32, f: ptr<function, array<f32, 19>>) {
    dst[cell] = pack2x16float(vec2<f32>(((*f)[0] - W0) * F16_SCALE, 0.0));
    for (var k = 1u; k < 10u; k++) {
        let w = select(W_DIAG, W_AXIS, k < 4u);
        dst[k * P.stride + cell] = pack2x16float(vec2<f32>(
            ((*f)[2u * k - 1u] - w) * F16_SCALE,
            ((*f)[2u * k] - w) * F16_SCALE));
    }
}
