// Moments at a list of cells (fsi/src/lbm/moments.rs `MomentRule::cell`, what `Lbm::macroscopic`
// reports there): what the immersed boundary reads every step, so only the cells under the
// markers' kernels leave the device instead of the whole lattice. Each entry of the list is a
// cell (x + y nx) and how its populations stream: the bulk pull rule, the nine rules of boundary
// cell k (`boundary_streamed` of lbm_boundary_rules.wgsl, the function the boundary pass calls,
// here for the step about to be taken: inflow at slot P.slot, the outlet memory of the last
// step), or inside an obstacle. Out: the density deviation d = rho - 1 (rho = 1 + d is formed
// in f64 on the host, so the f32 result resolves d, not 1) and the Guo velocity with half the
// uniform force, u = (j + F/2) / rho (rho_0 = 1 for the incompressible equilibrium), from the
// shifted populations g = f - w. The local forces' half is added on the host
// (`Lbm::add_local_half_force_at`, as for `macroscopic`).

const GATHER_BULK: u32 = 0xffffffffu;
const GATHER_SOLID: u32 = 0xfffffffeu;

struct GatherList {
    n: u32,
    pad: u32,
    // (cell, boundary cell index k | GATHER_BULK | GATHER_SOLID)
    entries: array<vec2<u32>>,
}

@group(3) @binding(0) var<storage, read> gather_list: GatherList;
// (d, ux, uy) per entry
@group(3) @binding(1) var<storage, read_write> gathered: array<f32>;

@compute @workgroup_size(64, 1, 1)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>) {
    let k = linear_index(gid, groups);
    if (k >= gather_list.n) {
        return;
    }
    let e = gather_list.entries[k];
    if (e.y == GATHER_SOLID) {
        // inside an obstacle: at rest (rho = 1, u = 0)
        gathered[3u * k] = 0.0;
        gathered[3u * k + 1u] = 0.0;
        gathered[3u * k + 2u] = 0.0;
        return;
    }
    let x = e.x % P.nx;
    let y = e.x / P.nx;
    var g: array<f32, 9>;
    if (e.y == GATHER_BULK) {
        for (var i = 0u; i < 9u; i++) {
            g[i] = pull(i, x, y);
        }
    } else {
        g = boundary_streamed(e.y, e.x, x, y);
    }
    let s = pair_sums(g);
    let m = select(1.0 + s.d, 1.0, P.incompressible != 0u);
    gathered[3u * k] = s.d;
    gathered[3u * k + 1u] = (s.jx + 0.5 * P.fx) / m;
    gathered[3u * k + 2u] = (s.jy + 0.5 * P.fy) / m;
}
