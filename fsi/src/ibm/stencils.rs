//! The packed stencils of a set of markers, shared by the 2D and the 3D transfer operators:
//! each marker's kept (cell, weight) pairs, the cells stored as indices into the ascending list
//! of distinct cells the markers touch, so that the forcing works on that compact set.

/// Up to `MAX` stencil slots per marker.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Stencils<const MAX: usize> {
    /// Distinct grid cells (linear indices) any marker touches, ascending.
    cells: Vec<usize>,
    /// Per marker: the number of stencil entries kept.
    counts: Vec<u8>,
    /// Per marker, `MAX` slots: index into `cells` and weight.
    slots: Vec<(u32, f64)>,
}

impl<const MAX: usize> Stencils<MAX> {
    /// Packs `raw` (every marker's kept (cell, weight) pairs, marker after marker, `counts[k]`
    /// of them for marker `k`); `None` when the distinct cells do not fit 32-bit indices.
    pub(crate) fn pack(raw: &[(usize, f64)], counts: Vec<u8>) -> Option<Self> {
        // the distinct cells ascending and each one's position among them, through a dense
        // map over the range of touched cells (linear in that range; a sort of the pairs cost
        // a fifth of a 3D coupled step: the fish's sheet touches 70 000 pairs at 4 mm)
        let (lo, hi) = raw
            .iter()
            .fold((usize::MAX, 0), |(lo, hi), &(c, _)| (lo.min(c), hi.max(c)));
        let span = if raw.is_empty() { 0 } else { hi - lo + 1 };
        let mut local = vec![u32::MAX; span];
        for &(c, _) in raw {
            local[c - lo] = 0;
        }
        let mut cells = Vec::new();
        for (offset, slot) in local.iter_mut().enumerate() {
            if *slot != u32::MAX {
                *slot = u32::try_from(cells.len()).ok()?;
                cells.push(lo + offset);
            }
        }
        let mut slots = vec![(0_u32, 0.0); counts.len() * MAX];
        let mut next = raw.iter();
        for (k, &count) in counts.iter().enumerate() {
            for slot in &mut slots[k * MAX..k * MAX + usize::from(count)] {
                if let Some(&(cell, w)) = next.next() {
                    *slot = (local[cell - lo], w);
                }
            }
        }
        Some(Self {
            cells,
            counts,
            slots,
        })
    }

    /// Number of markers.
    pub(crate) fn len(&self) -> usize {
        self.counts.len()
    }

    /// The distinct cells, ascending.
    pub(crate) fn cells(&self) -> &[usize] {
        &self.cells
    }

    /// The kept stencil of marker `k`: (index into [`Self::cells`], weight).
    pub(crate) fn stencil(&self, k: usize) -> impl Iterator<Item = &(u32, f64)> {
        let count = self.counts.get(k).map_or(0, |&c| usize::from(c));
        self.slots.iter().skip(k * MAX).take(count)
    }
}
