// f16 population storage (pack2x16float) of the shifted populations g_i = f_i - w_i that every
// GPU kernel works with (lbm_collision.wgsl), so that the 11-bit mantissa resolves the deviation
// from rest rather than w_i itself ("DDF shifting", Lehmann, Krause, Amati, Sega, Harting &
// Gekle, PRE 106, 015308, 2022).
// Opposite pairs share a 32-bit word of the same cell (1|3, 2|4, 5|7, 6|8, 0|unused): each
// invocation writes only its own cell's words, so no two invocations write one word; the pull
// reads use one half of a word whose other half a neighbour reads (the same cache line).
// 20 bytes per cell and lattice instead of 36.

@group(0) @binding(0) var<storage, read> src0: array<u32>;
@group(0) @binding(1) var<storage, read> src1: array<u32>;
@group(0) @binding(2) var<storage, read> src2: array<u32>;
@group(0) @binding(3) var<storage, read> src3: array<u32>;
@group(0) @binding(4) var<storage, read> src4: array<u32>;
@group(0) @binding(9) var<storage, read_write> dst0: array<u32>;
@group(0) @binding(10) var<storage, read_write> dst1: array<u32>;
@group(0) @binding(11) var<storage, read_write> dst2: array<u32>;
@group(0) @binding(12) var<storage, read_write> dst3: array<u32>;
@group(0) @binding(13) var<storage, read_write> dst4: array<u32>;

fn src_load(i: u32, c: u32) -> f32 {
    switch i {
        case 0u: { return unpack2x16float(src4[c]).x; }
        case 1u: { return unpack2x16float(src0[c]).x; }
        case 3u: { return unpack2x16float(src0[c]).y; }
        case 2u: { return unpack2x16float(src1[c]).x; }
        case 4u: { return unpack2x16float(src1[c]).y; }
        case 5u: { return unpack2x16float(src2[c]).x; }
        case 7u: { return unpack2x16float(src2[c]).y; }
        case 6u: { return unpack2x16float(src3[c]).x; }
        default: { return unpack2x16float(src3[c]).y; }
    }
}

fn dst_load(i: u32, c: u32) -> f32 {
    switch i {
        case 0u: { return unpack2x16float(dst4[c]).x; }
        case 1u: { return unpack2x16float(dst0[c]).x; }
        case 3u: { return unpack2x16float(dst0[c]).y; }
        case 2u: { return unpack2x16float(dst1[c]).x; }
        case 4u: { return unpack2x16float(dst1[c]).y; }
        case 5u: { return unpack2x16float(dst2[c]).x; }
        case 7u: { return unpack2x16float(dst2[c]).y; }
        case 6u: { return unpack2x16float(dst3[c]).x; }
        default: { return unpack2x16float(dst3[c]).y; }
    }
}

fn dst_store(c: u32, f: array<f32, 9>) {
    dst0[c] = pack2x16float(vec2<f32>(f[1], f[3]));
    dst1[c] = pack2x16float(vec2<f32>(f[2], f[4]));
    dst2[c] = pack2x16float(vec2<f32>(f[5], f[7]));
    dst3[c] = pack2x16float(vec2<f32>(f[6], f[8]));
    dst4[c] = pack2x16float(vec2<f32>(f[0], 0.0));
}
