//! Lagrangian markers along the body's midline: position and velocity (lattice units) and the
//! arc length `ds` each one stands for, the quadrature weight of the curve integrals
//! `integral F(s) delta(x - X(s)) ds` of spreading.

use super::IbmError;

/// The most markers one curve may have (a bound against a spacing given in the wrong units:
/// 4 Mi markers at one cell apart is a body 4 million cells long).
pub const MAX_MARKERS: usize = 1 << 22;

/// Markers along an open curve, resampled at a uniform arc-length spacing.
///
/// The curve of arc length `L` is cut into `n` equal elements of length `ds = L / n`; each
/// marker sits at the arc-length centre of its element (the midpoint rule, which integrates the
/// total length exactly). The curve's two tips lie `ds / 2` beyond the end markers, inside the
/// kernel's reach.
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    positions: Vec<[f64; 2]>,
    velocities: Vec<[f64; 2]>,
    arc_length: Vec<f64>,
    anchors: Vec<(usize, f64)>,
    spacing: f64,
    length: f64,
}

impl Markers {
    /// Markers about `target_spacing` apart in arc length along the polyline `midline`
    /// (lattice units; about one cell is the usual choice: closer markers make the forcing
    /// system ill-conditioned, wider ones let fluid leak between them). The actual spacing,
    /// `L / round(L / target_spacing)` (at least one marker), is [`Markers::spacing`]. The
    /// markers start at rest.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for a spacing that is not positive and finite,
    /// [`IbmError::NonFinitePoint`], [`IbmError::DegenerateCurve`], [`IbmError::TooManyMarkers`].
    pub fn from_polyline(midline: &[[f64; 2]], target_spacing: f64) -> Result<Self, IbmError> {
        if !(target_spacing.is_finite() && target_spacing > 0.0) {
            return Err(IbmError::InvalidParameter {
                name: "target_spacing",
                value: target_spacing,
                expected: "positive and finite (lattice cells, about 1)",
            });
        }
        let length = polyline_length(midline)?;
        let count = (length / target_spacing).round().max(1.0);
        // length and spacing are positive and finite, so count is not NaN (it may be infinite)
        if count > MAX_MARKERS as f64 {
            return Err(IbmError::TooManyMarkers {
                length,
                spacing: target_spacing,
                count,
                max: MAX_MARKERS,
            });
        }
        Self::from_polyline_count(midline, count as usize)
    }

    /// Exactly `count` markers along `midline` (for a body whose marker count must stay fixed
    /// while it deforms).
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for `count` 0 or above [`MAX_MARKERS`],
    /// [`IbmError::NonFinitePoint`], [`IbmError::DegenerateCurve`].
    pub fn from_polyline_count(midline: &[[f64; 2]], count: usize) -> Result<Self, IbmError> {
        if count == 0 || count > MAX_MARKERS {
            return Err(IbmError::InvalidParameter {
                name: "count",
                value: count as f64,
                expected: "between 1 and MAX_MARKERS",
            });
        }
        let length = polyline_length(midline)?;
        let spacing = length / count as f64;
        let mut positions = Vec::with_capacity(count);
        let mut arc_length = Vec::with_capacity(count);
        let mut anchors = Vec::with_capacity(count);
        // walk the segments once: `start` is the arc length at the start of segment `seg`
        let (mut seg, mut start) = (0, 0.0);
        for k in 0..count {
            let s = (k as f64 + 0.5) * spacing;
            let mut seg_len = distance(midline[seg], midline[seg + 1]);
            while s > start + seg_len && seg + 2 < midline.len() {
                start += seg_len;
                seg += 1;
                seg_len = distance(midline[seg], midline[seg + 1]);
            }
            // seg_len > 0 here: s lies strictly inside (0, L), so the walk stops on a segment
            // that reaches past s; the clamp guards against rounding in the last one
            let t = if seg_len > 0.0 {
                ((s - start) / seg_len).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (a, b) = (midline[seg], midline[seg + 1]);
            positions.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            arc_length.push(s);
            anchors.push((seg, t));
        }
        Ok(Self {
            velocities: vec![[0.0; 2]; count],
            positions,
            arc_length,
            anchors,
            spacing,
            length,
        })
    }

    /// Number of markers.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no markers (never, for markers built from a curve).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Positions (lattice units).
    #[must_use]
    pub fn positions(&self) -> &[[f64; 2]] {
        &self.positions
    }

    /// Velocities (lattice units, cells per step): the body's velocity at the markers, the
    /// target of the no-slip forcing.
    #[must_use]
    pub fn velocities(&self) -> &[[f64; 2]] {
        &self.velocities
    }

    /// Arc length of each marker from the first midline point (lattice units), to map marker
    /// quantities back onto the body.
    #[must_use]
    pub fn arc_length(&self) -> &[f64] {
        &self.arc_length
    }

    /// The arc length each marker stands for (its quadrature weight `ds`); the same for all.
    #[must_use]
    pub fn ds(&self) -> f64 {
        self.spacing
    }

    /// The actual marker spacing in arc length (lattice units), `L / n`.
    #[must_use]
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Arc length of the whole curve (lattice units).
    #[must_use]
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Where each marker sits on the polyline it was resampled from: `(segment, t)`, the
    /// marker lying at `(1 - t) P[segment] + t P[segment + 1]`. A quantity given at the
    /// polyline's points (a velocity) interpolates to the markers with these weights, and a
    /// marker's force goes back to the points with the same weights (the adjoint map, which
    /// conserves the total force).
    #[must_use]
    pub fn anchors(&self) -> &[(usize, f64)] {
        &self.anchors
    }

    /// Keeps the markers whose `keep` entry is true (e.g. those whose kernel lies in forcible
    /// fluid), with their spacing and anchors.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] unless there is one flag per marker.
    pub fn retain(&mut self, keep: &[bool]) -> Result<(), IbmError> {
        if keep.len() != self.len() {
            return Err(IbmError::LengthMismatch {
                what: "marker flags",
                expected: self.len(),
                actual: keep.len(),
            });
        }
        fn pick<T>(v: &mut Vec<T>, keep: &[bool]) {
            let mut flags = keep.iter();
            v.retain(|_| flags.next().copied().unwrap_or(false));
        }
        pick(&mut self.positions, keep);
        pick(&mut self.velocities, keep);
        pick(&mut self.arc_length, keep);
        pick(&mut self.anchors, keep);
        Ok(())
    }

    /// Sets every marker's velocity.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] unless there is one velocity per marker,
    /// [`IbmError::InvalidParameter`] for a non-finite one.
    pub fn set_velocities(&mut self, velocities: &[[f64; 2]]) -> Result<(), IbmError> {
        check_marker_velocities(velocities, self.len())?;
        self.velocities.copy_from_slice(velocities);
        Ok(())
    }

    /// Sets the same velocity on every marker (a rigid translation).
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for a non-finite velocity.
    pub fn set_uniform_velocity(&mut self, velocity: [f64; 2]) -> Result<(), IbmError> {
        let all = vec![velocity; self.len()];
        self.set_velocities(&all)
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// Arc length of a polyline, after checking that its points are finite and that it has some.
fn polyline_length(midline: &[[f64; 2]]) -> Result<f64, IbmError> {
    if let Some((index, p)) = midline
        .iter()
        .enumerate()
        .find(|(_, p)| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(IbmError::NonFinitePoint {
            index,
            x: p[0],
            y: p[1],
        });
    }
    let length: f64 = midline.windows(2).map(|w| distance(w[0], w[1])).sum();
    // finite points can still overflow the sum (coordinates near f64::MAX)
    if midline.len() < 2 || !(length > 0.0 && length.is_finite()) {
        return Err(IbmError::DegenerateCurve {
            points: midline.len(),
        });
    }
    Ok(length)
}

/// The checks of a marker velocity slice, shared by the 2D markers and the 3D surface: one
/// velocity per marker (`markers` of them), every component finite.
pub(crate) fn check_marker_velocities<const D: usize>(
    velocities: &[[f64; D]],
    markers: usize,
) -> Result<(), IbmError> {
    if velocities.len() != markers {
        return Err(IbmError::LengthMismatch {
            what: "marker velocities",
            expected: markers,
            actual: velocities.len(),
        });
    }
    if let Some(bad) = velocities.iter().flatten().find(|v| !v.is_finite()) {
        return Err(IbmError::InvalidParameter {
            name: "marker velocity",
            value: *bad,
            expected: "finite (lattice units)",
        });
    }
    Ok(())
}
