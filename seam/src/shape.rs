//! The body's cross-sections as a flow model that resolves them sees them (the 3D tank): thin
//! sheets and elliptic hulls per element.

use serde::{Deserialize, Serialize};

/// One element's cross-section as a 3D flow model sees it, metres, in the element's frame
/// (lateral along `d1`, vertical along `d2`, [`crate::ElementFrame`]): what the midline and its
/// heights do not say about the body's shape.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ElementSection {
    /// Thin sheets in the plane of the tangent and `d2` (the backbone foil, the fin's lobes):
    /// vertical intervals `[z_low, z_high]` from the midline along `d2` [m].
    pub sheets: Vec<[f64; 2]>,
    /// An elliptic hull around the midline, `[half_width, half_height]` along `d1` and `d2` [m]
    /// (the chambers, the cuffs); `None` where the element is only sheets.
    pub hull: Option<[f64; 2]>,
}

impl ElementSection {
    /// The sheets' parts outside the hull (`[z_low, z_high]`, each flagged at its low and high
    /// end: `true` where the end is a free edge, `false` where it meets the hull).
    #[must_use]
    pub fn exposed_sheets(&self) -> Vec<([f64; 2], [bool; 2])> {
        let hh = self.hull.map_or(0.0, |h| h[1]);
        let mut out = Vec::new();
        for &[lo, hi] in &self.sheets {
            if hh <= 0.0 {
                out.push(([lo, hi], [true, true]));
                continue;
            }
            if lo < -hh {
                out.push(([lo, hi.min(-hh)], [true, hi <= -hh]));
            }
            if hi > hh {
                out.push(([lo.max(hh), hi], [lo >= hh, true]));
            }
        }
        out.retain(|([lo, hi], _)| hi > lo);
        out
    }
}
