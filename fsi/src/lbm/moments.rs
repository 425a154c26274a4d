//! The moments of a lattice state: [`Fields`] (density and the Guo velocity of every cell) and
//! the one per-cell moment code (`MomentRule`) that both the full read-out (`fields_of`) and
//! the read-out at a list of cells (`moments_at`) use, on the CPU lattice and on the GPU path's
//! downloaded state.

use super::boundaries::Boundaries;
use super::collision::Operator;
use super::domain::Domain;
use super::kernel;
use super::lattice::{CX, CY, Q};
use super::storage::{Populations, Real};

/// Macroscopic fields, row-major (`x` fastest), lattice units.
#[derive(Debug, Clone, PartialEq)]
pub struct Fields {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Density.
    pub rho: Vec<f64>,
    /// Velocity x (Guo: including half the force).
    pub ux: Vec<f64>,
    /// Velocity y.
    pub uy: Vec<f64>,
}

/// How the moments of a state are read ([`fields_of`], [`moments_at`]): the channel (its rules
/// where it has them), the bulk walls, the operator, the uniform force, the step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MomentRule<'a> {
    pub domain: Option<&'a Domain>,
    pub boundaries: Boundaries,
    pub operator: Operator,
    pub force: [f64; 2],
    pub steps: u64,
}

impl MomentRule<'_> {
    /// `[rho, ux, uy]` of cell (`x`, `y`) of `f`: the streamed populations (through the
    /// channel's rules where it has them), their density and the Guo velocity with half the
    /// uniform force; inside an obstacle at rest (`[1, 0, 0]`).
    #[inline]
    fn cell<T: Real>(
        &self,
        f: &Populations<T>,
        planes: &[&[T]; Q],
        x: usize,
        y: usize,
    ) -> [f64; 3] {
        let (nx, ny) = (f.nx(), f.ny());
        let g: [f64; Q] = match self.domain {
            None => kernel::gather(planes, nx, ny, self.boundaries, x, y).map(T::to_f64),
            Some(d) => match d.gather_cell(f, x, y, self.steps) {
                Some(g) => g,
                // inside an obstacle: at rest
                None => return [1.0, 0.0, 0.0],
            },
        };
        let (mut rho, mut jx, mut jy) = (0.0, 0.0, 0.0);
        for i in 0..Q {
            let v = g[i];
            rho += v;
            jx += v * f64::from(CX[i]);
            jy += v * f64::from(CY[i]);
        }
        // the incompressible equilibrium carries momentum rho_0 u, rho_0 = 1
        let m = if self.operator.is_incompressible() {
            1.0
        } else {
            rho
        };
        [
            rho,
            (jx + 0.5 * self.force[0]) / m,
            (jy + 0.5 * self.force[1]) / m,
        ]
    }
}

/// Density and velocity (the Guo velocity) of the state `f` after `steps` steps: the streamed
/// populations of every cell, through the channel's rules where it has them
/// ([`Lbm::macroscopic`](super::Lbm::macroscopic); also the GPU path's, from its downloaded
/// state in f64).
pub(crate) fn fields_of<T: Real>(f: &Populations<T>, rule: MomentRule<'_>) -> Fields {
    let (nx, ny) = (f.nx(), f.ny());
    let planes = f.planes();
    let mut out = Fields {
        nx,
        ny,
        rho: vec![0.0; nx * ny],
        ux: vec![0.0; nx * ny],
        uy: vec![0.0; nx * ny],
    };
    for y in 0..ny {
        for x in 0..nx {
            let [rho, ux, uy] = rule.cell(f, &planes, x, y);
            let c = y * nx + x;
            out.rho[c] = rho;
            out.ux[c] = ux;
            out.uy[c] = uy;
        }
    }
    out
}

/// `[rho, ux, uy]` of `f` at each of `cells` (row-major indices, all `< nx * ny`), the same
/// numbers as [`fields_of`] (the one per-cell moment code).
pub(crate) fn moments_at<T: Real>(
    f: &Populations<T>,
    rule: MomentRule<'_>,
    cells: &[usize],
) -> Vec<[f64; 3]> {
    let nx = f.nx();
    let planes = f.planes();
    cells
        .iter()
        .map(|&c| rule.cell(f, &planes, c % nx, c / nx))
        .collect()
}

/// The Guo velocity's `F/2` of a local force density `f` at a cell of density `rho`, added to
/// the uniform force's ([`Lbm::add_local_half_force`](super::Lbm::add_local_half_force),
/// [`Lbm::macroscopic_at`](super::Lbm::macroscopic_at)).
#[inline]
pub(crate) fn add_half_force(m: &mut [f64; 3], f: [f64; 2], incompressible: bool) {
    let rho = if incompressible { 1.0 } else { m[0] };
    m[1] += 0.5 * f[0] / rho;
    m[2] += 0.5 * f[1] / rho;
}
