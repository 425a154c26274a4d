// D2Q9 lattice, per-step parameters and the auxiliary buffers shared by every lattice-Boltzmann
// kernel (the GPU twin of fsi/src/lbm/{lattice,boundaries}.rs). Not a kernel: the Rust side
// prepends the specialisation constants (OPERATOR, FORCED, WALLS) and appends a storage
// snippet, the collision and one kernel file (fsi/src/lbm/gpu/shaders.rs).
//
// Ordering as on the CPU: 0 rest; 1..4 E, N, W, S; 5..8 NE, NW, SW, SE.

var<private> CX: array<i32, 9> = array<i32, 9>(0, 1, 0, -1, 0, 1, -1, -1, 1);
var<private> CY: array<i32, 9> = array<i32, 9>(0, 0, 1, 0, -1, 1, 1, -1, -1);
var<private> OPP: array<u32, 9> = array<u32, 9>(0u, 3u, 4u, 1u, 2u, 7u, 8u, 5u, 6u);
var<private> MIRROR_Y: array<u32, 9> = array<u32, 9>(0u, 1u, 4u, 3u, 2u, 8u, 7u, 6u, 5u);
var<private> W: array<f32, 9> = array<f32, 9>(
    0.44444445, 0.11111111, 0.11111111, 0.11111111, 0.11111111,
    0.027777778, 0.027777778, 0.027777778, 0.027777778);
const W0: f32 = 0.44444445;
const W1: f32 = 0.11111111;
const W5: f32 = 0.027777778;

// walls in y (WALLS): Boundaries::{Periodic, ChannelWalls, FreeSlipWalls}
const WALLS_PERIODIC: u32 = 0u;
const WALLS_NO_SLIP: u32 = 1u;
const WALLS_FREE_SLIP: u32 = 2u;

// One step's parameters (a 256-byte slot of a uniform buffer, bound with a dynamic offset).
struct Params {
    nx: u32,
    ny: u32,
    // slot of this step in the batch (row block of `inflow`)
    slot: u32,
    // slot of this step in the force ring
    ring_slot: u32,
    n_boundary: u32,
    n_sponge: u32,
    n_solid: u32,
    n_obstacles: u32,
    n_local: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
    omega_plus: f32,
    omega_minus: f32,
    factor_plus: f32,
    factor_minus: f32,
    fx: f32,
    fy: f32,
    tau: f32,
    tau_sq: f32,
    // 18 sqrt(2) C_s^2
    eddy: f32,
    // convective outlet speed
    outlet_lambda: f32,
    // 0: pressure (anti-bounce-back), 1: convective
    outlet: u32,
    // momentum rho_0 u (He & Luo) rather than rho u
    incompressible: u32,
}

@group(1) @binding(0) var<uniform> P: Params;

// One population rule of a boundary cell (fsi/src/lbm/domain/rules.rs `Rule`): kind 0 pull from
// (plane, cell); 1 interpolated bounce-back a f*_opp(here) + b f*_plane(cell) + c f*_i(here) on
// a link of `obstacle`; 2 inlet; 3 outlet.
struct Rule {
    kind: u32,
    plane: u32,
    cell: u32,
    obstacle: u32,
    a: f32,
    b: f32,
    c: f32,
    pad: u32,
}

// the cell index (x + y nx) of each boundary cell, and its nine rules
@group(2) @binding(0) var<storage, read> boundary_cells: array<u32>;
@group(2) @binding(1) var<storage, read> rules: array<Rule>;
// inflow velocity at batch slot s (block of 2 ny + 1): of row y at [s (2 ny + 1) + y], at the
// edge e between rows e - 1 and e (where a diagonal link crosses the inlet plane) at
// [s (2 ny + 1) + ny + e]
@group(2) @binding(2) var<storage, read> inflow: array<vec2<f32>>;
// momentum exchanged on each link of each boundary cell (9 per cell), minus its rest part 2 w_i c_i
@group(2) @binding(3) var<storage, read_write> link_force: array<vec2<f32>>;
// convective outlet: the incoming (shifted) populations (3, 6, 7) of the last column, per row
@group(2) @binding(4) var<storage, read_write> outlet_memory: array<f32>;
// obstacle forces, ring of steps: forces[ring_slot * n_obstacles + k]
@group(2) @binding(5) var<storage, read_write> forces: array<vec2<f32>>;
// (cell, row, sigma bits, unused) of each absorbing-layer cell
@group(2) @binding(6) var<storage, read> sponge_cells: array<vec4<u32>>;
// cells inside obstacles (reset to rest every step); flags[0] != 0: a non-finite population
@group(2) @binding(7) var<storage, read> solid_cells: array<u32>;
@group(2) @binding(8) var<storage, read_write> flags: array<atomic<u32>>;
// local force densities (the immersed boundary's). The first n_boundary entries are the boundary
// cells' (f_x, f_y, 0, 0), written by the local_force kernel and cleared by the boundary kernel
// after use; the list follows them: (cell bits, f_x, f_y, boundary index bits or NOT_BOUNDARY)
@group(2) @binding(9) var<storage, read_write> local_forces: array<vec4<f32>>;
const NOT_BOUNDARY: u32 = 0xffffffffu;

// Where the bulk pulls population i of a cell in row y from: (plane, row, dx), as
// `Boundaries::source` (half-way bounce-back at no-slip walls, mirrored at free-slip walls).
fn source(i: u32, y: u32) -> vec3<i32> {
    let from_row = i32(y) - CY[i];
    if (from_row >= 0 && from_row < i32(P.ny)) {
        return vec3<i32>(i32(i), from_row, -CX[i]);
    }
    if (WALLS == WALLS_PERIODIC) {
        let r = select(from_row - i32(P.ny), from_row + i32(P.ny), from_row < 0);
        return vec3<i32>(i32(i), r, -CX[i]);
    }
    if (WALLS == WALLS_NO_SLIP) {
        return vec3<i32>(i32(OPP[i]), i32(y), 0);
    }
    return vec3<i32>(i32(MIRROR_Y[i]), i32(y), -CX[i]);
}

// x + dx wrapped into 0..nx (|dx| <= 1)
fn wrap_x(x: u32, dx: i32) -> u32 {
    let s = i32(x) + dx;
    let n = i32(P.nx);
    return u32(select(select(s, s - n, s >= n), s + n, s < 0));
}

// The streamed (shifted) population i of cell (x, y) under the bulk rule.
fn pull(i: u32, x: u32, y: u32) -> f32 {
    let s = source(i, y);
    return src_load(u32(s.x), u32(s.y) * P.nx + wrap_x(x, s.z));
}

// Start of this step's inflow block.
fn inflow_base() -> u32 {
    return P.slot * (2u * P.ny + 1u);
}

// Index of a linear invocation in a (possibly 2D) grid of 64-wide workgroups.
fn linear_index(gid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return gid.x + gid.y * groups.x * 64u;
}
