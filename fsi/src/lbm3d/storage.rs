//! Structure-of-arrays population storage for D3Q19, generic over the floating-point type
//! ([`Real`], shared with the 2D lattice).
//!
//! Layout: nineteen planes, plane `i` holds `f_i` for every cell, `x` fastest, then `y`, then
//! `z`: `data[i * stride + (z * ny + y) * nx + x]`. The plane stride is `nx * ny * nz` plus a
//! pad of three cache lines ([`PLANE_PAD_BYTES`]), for the reason the 2D storage gives
//! (docs/lbm.md §3): with power-of-two lattices (32³, 64³, 128³) the 38 concurrent streams of
//! the kernel would otherwise fall onto the same cache sets.
//!
//! Allocation is fallible: the size is computed with checked arithmetic and the buffer with
//! [`Vec::try_reserve_exact`], so an impossible lattice is an error naming its size and the
//! bytes it needs, never an allocation abort.

use super::Lbm3Error;
use super::lattice::Q;
pub use crate::lbm::storage::PLANE_PAD_BYTES;
use crate::lbm::storage::Real;

/// One lattice worth of D3Q19 populations (the kernel reads one and writes another).
#[derive(Debug, Clone)]
pub struct Populations3<T> {
    nx: usize,
    ny: usize,
    nz: usize,
    stride: usize,
    data: Vec<T>,
}

/// The plane stride and total element count of an `nx` x `ny` x `nz` lattice of `T`, or
/// `None` when `nx * ny * nz * 19` (with the pads) overflows `usize`.
fn layout<T>(nx: usize, ny: usize, nz: usize) -> Option<(usize, usize)> {
    let pad = PLANE_PAD_BYTES / core::mem::size_of::<T>();
    let stride = nx.checked_mul(ny)?.checked_mul(nz)?.checked_add(pad)?;
    let len = stride.checked_mul(Q)?;
    // a `Vec` may hold at most isize::MAX bytes
    let bytes = len.checked_mul(core::mem::size_of::<T>())?;
    isize::try_from(bytes).ok()?;
    Some((stride, len))
}

/// Bytes that one [`Populations3`] of `T` for an `nx` x `ny` x `nz` lattice occupies, or
/// `None` when the size overflows.
#[must_use]
pub fn populations_bytes<T>(nx: usize, ny: usize, nz: usize) -> Option<u128> {
    layout::<T>(nx, ny, nz).map(|(_, len)| len as u128 * core::mem::size_of::<T>() as u128)
}

impl<T: Real> Populations3<T> {
    /// Zero-filled populations for an `nx` x `ny` x `nz` lattice.
    ///
    /// # Errors
    /// [`Lbm3Error::SizeOverflow`] when the element count overflows; [`Lbm3Error::Allocation`]
    /// when the allocator refuses the buffer.
    pub fn new(nx: usize, ny: usize, nz: usize) -> Result<Self, Lbm3Error> {
        let (stride, len) =
            layout::<T>(nx, ny, nz).ok_or(Lbm3Error::SizeOverflow { nx, ny, nz })?;
        let mut data = Vec::new();
        data.try_reserve_exact(len)
            .map_err(|e| Lbm3Error::Allocation {
                nx,
                ny,
                nz,
                bytes: len as u128 * core::mem::size_of::<T>() as u128,
                cause: e.to_string(),
            })?;
        data.resize(len, T::ZERO);
        Ok(Self {
            nx,
            ny,
            nz,
            stride,
            data,
        })
    }

    /// Cells along x.
    #[must_use]
    pub const fn nx(&self) -> usize {
        self.nx
    }

    /// Cells along y.
    #[must_use]
    pub const fn ny(&self) -> usize {
        self.ny
    }

    /// Cells along z.
    #[must_use]
    pub const fn nz(&self) -> usize {
        self.nz
    }

    /// `[nx, ny, nz]`.
    #[must_use]
    pub const fn dims(&self) -> [usize; 3] {
        [self.nx, self.ny, self.nz]
    }

    /// Number of cells.
    #[must_use]
    pub const fn cells(&self) -> usize {
        self.nx * self.ny * self.nz
    }

    /// Distance between two planes, in elements (the cell count plus the pad: not a power of
    /// two for power-of-two lattices).
    #[must_use]
    pub const fn plane_stride(&self) -> usize {
        self.stride
    }

    /// Bytes actually allocated for these populations (the pads and any allocator slack
    /// included).
    #[must_use]
    pub fn allocated_bytes(&self) -> usize {
        self.data.capacity() * core::mem::size_of::<T>()
    }

    /// Allocated bytes per cell of one lattice: `19 * size_of::<T>()` plus the pads' share
    /// (76.0 for f32, 152.0 for f64 up to the pads).
    #[must_use]
    pub fn bytes_per_cell(&self) -> f64 {
        self.allocated_bytes() as f64 / self.cells() as f64
    }

    /// Linear cell index of (`x`, `y`, `z`) within a plane.
    #[must_use]
    #[inline]
    pub const fn index(&self, x: usize, y: usize, z: usize) -> usize {
        (z * self.ny + y) * self.nx + x
    }

    /// The nineteen planes, each `nx * ny * nz` long.
    #[must_use]
    pub fn planes(&self) -> [&[T]; Q] {
        let n = self.cells();
        let mut it = self.data.chunks_exact(self.stride);
        core::array::from_fn(|_| it.next().map(|p| &p[..n]).unwrap_or_default())
    }

    /// The nineteen planes, mutable.
    pub fn planes_mut(&mut self) -> [&mut [T]; Q] {
        let n = self.cells();
        let mut it = self.data.chunks_exact_mut(self.stride);
        core::array::from_fn(|_| it.next().map(|p| &mut p[..n]).unwrap_or_default())
    }

    /// The whole buffer, planes and pads (the device path uploads and downloads it as is).
    #[must_use]
    pub(crate) fn data(&self) -> &[T] {
        &self.data
    }

    /// The whole buffer, mutable.
    pub(crate) fn data_mut(&mut self) -> &mut [T] {
        &mut self.data
    }

    /// `f_i` at linear cell index `cell`.
    #[must_use]
    #[inline]
    pub fn get(&self, i: usize, cell: usize) -> T {
        self.data[i * self.stride + cell]
    }

    /// Sets `f_i` at linear cell index `cell`.
    #[inline]
    pub fn set(&mut self, i: usize, cell: usize, v: T) {
        self.data[i * self.stride + cell] = v;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn plane_stride_is_padded_and_aligned() {
        let p = Populations3::<f32>::new(64, 64, 64).unwrap();
        assert_eq!(p.plane_stride(), 64 * 64 * 64 + 48);
        assert!(!p.plane_stride().is_power_of_two());
        assert_eq!(
            p.plane_stride() * 4 % 64,
            0,
            "planes stay cache-line aligned"
        );
        let d = Populations3::<f64>::new(32, 32, 32).unwrap();
        assert_eq!(d.plane_stride(), 32 * 32 * 32 + 24);
    }

    #[test]
    fn bytes_per_cell_is_the_real_footprint() {
        let p = Populations3::<f32>::new(16, 16, 16).unwrap();
        let nominal = 19.0 * 4.0;
        let pads = 19.0 * PLANE_PAD_BYTES as f64 / 4096.0;
        assert!(p.bytes_per_cell() >= nominal + pads - 1e-12);
        assert_eq!(
            populations_bytes::<f32>(16, 16, 16),
            Some((19 * (4096 + 48) * 4) as u128)
        );
    }

    #[test]
    fn planes_and_index_agree() {
        let mut p = Populations3::<f64>::new(3, 4, 5).unwrap();
        let c = p.index(2, 3, 4);
        assert_eq!(c, 3 * 4 * 5 - 1);
        p.set(7, c, 1.5);
        assert_eq!(p.planes()[7][c], 1.5);
        assert_eq!(p.get(7, c), 1.5);
        assert!(p.planes().iter().all(|pl| pl.len() == 60));
    }

    #[test]
    fn overflowing_sizes_are_refused_by_name() {
        let e = Populations3::<f32>::new(usize::MAX / 2, 4, 4).unwrap_err();
        assert!(matches!(e, Lbm3Error::SizeOverflow { .. }), "{e}");
        assert!(populations_bytes::<f64>(1 << 30, 1 << 30, 1 << 30).is_none());
    }
}
