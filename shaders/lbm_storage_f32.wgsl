// f32 storage of the shifted populations g_i = f_i - w_i (see lbm_collision.wgsl): one binding per plane (a 2048 x 2048 lattice is 16 MiB per plane,
// 144 MiB in all, more than one 128 MiB binding of lavapipe), source lattice read-only,
// destination read-write (two-lattice pull, as fsi/src/lbm/storage.rs).

@group(0) @binding(0) var<storage, read> src0: array<f32>;
@group(0) @binding(1) var<storage, read> src1: array<f32>;
@group(0) @binding(2) var<storage, read> src2: array<f32>;
@group(0) @binding(3) var<storage, read> src3: array<f32>;
@group(0) @binding(4) var<storage, read> src4: array<f32>;
@group(0) @binding(5) var<storage, read> src5: array<f32>;
@group(0) @binding(6) var<storage, read> src6: array<f32>;
@group(0) @binding(7) var<storage, read> src7: array<f32>;
@group(0) @binding(8) var<storage, read> src8: array<f32>;
@group(0) @binding(9) var<storage, read_write> dst0: array<f32>;
@group(0) @binding(10) var<storage, read_write> dst1: array<f32>;
@group(0) @binding(11) var<storage, read_write> dst2: array<f32>;
@group(0) @binding(12) var<storage, read_write> dst3: array<f32>;
@group(0) @binding(13) var<storage, read_write> dst4: array<f32>;
@group(0) @binding(14) var<storage, read_write> dst5: array<f32>;
@group(0) @binding(15) var<storage, read_write> dst6: array<f32>;
@group(0) @binding(16) var<storage, read_write> dst7: array<f32>;
@group(0) @binding(17) var<storage, read_write> dst8: array<f32>;

fn src_load(i: u32, c: u32) -> f32 {
    switch i {
        case 0u: { return src0[c]; }
        case 1u: { return src1[c]; }
        case 2u: { return src2[c]; }
        case 3u: { return src3[c]; }
        case 4u: { return src4[c]; }
        case 5u: { return src5[c]; }
        case 6u: { return src6[c]; }
        case 7u: { return src7[c]; }
        default: { return src8[c]; }
    }
}

fn dst_load(i: u32, c: u32) -> f32 {
    switch i {
        case 0u: { return dst0[c]; }
        case 1u: { return dst1[c]; }
        case 2u: { return dst2[c]; }
        case 3u: { return dst3[c]; }
        case 4u: { return dst4[c]; }
        case 5u: { return dst5[c]; }
        case 6u: { return dst6[c]; }
        case 7u: { return dst7[c]; }
        default: { return dst8[c]; }
    }
}

fn dst_store(c: u32, f: array<f32, 9>) {
    dst0[c] = f[0];
    dst1[c] = f[1];
    dst2[c] = f[2];
    dst3[c] = f[3];
    dst4[c] = f[4];
    dst5[c] = f[5];
    dst6[c] = f[6];
    dst7[c] = f[7];
    dst8[c] = f[8];
}
