//! The errors of the immersed-boundary module: each names the offending input and its cause.

/// What can go wrong when building markers, transfer operators or the forcing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IbmError {
    /// A midline point (lattice units) with a NaN or infinite coordinate.
    #[error(
        "midline point {index} = ({x}, {y}) is not finite: every point of the body's midline \
         must have finite lattice coordinates"
    )]
    NonFinitePoint { index: usize, x: f64, y: f64 },
    /// A midline of zero arc length (fewer than two points, or all points coincide).
    #[error(
        "the midline ({points} points) has zero arc length: an immersed boundary needs at least \
         two distinct points"
    )]
    DegenerateCurve { points: usize },
    /// A parameter outside its range.
    #[error(
        "immersed-boundary parameter `{name}` = {value} is out of range: it must be {expected}"
    )]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// A field or per-marker slice of the wrong length.
    #[error("`{what}` has {actual} entries, expected {expected}")]
    LengthMismatch {
        what: &'static str,
        expected: usize,
        actual: usize,
    },
    /// A marker outside the fluid along a closed (non-periodic) direction: usually a body
    /// given in metres instead of lattice units, or placed outside the channel.
    #[error(
        "marker {index} at ({x}, {y}) (lattice units) lies outside the fluid of the {nx} x {ny} \
         grid: along a closed direction it must lie within [0, n]"
    )]
    MarkerOutsideGrid {
        index: usize,
        x: f64,
        y: f64,
        nx: usize,
        ny: usize,
    },
    /// A surface marker outside the fluid along a closed axis of the 3D box.
    #[error(
        "surface marker {index} at {position:?} (lattice units) lies outside the fluid of the \
         {dims:?} box: along a closed axis it must lie within [0, n]"
    )]
    MarkerOutsideGrid3 {
        index: usize,
        position: [f64; 3],
        dims: [usize; 3],
    },
    /// Resampling would create more markers than [`super::MAX_MARKERS`].
    #[error(
        "resampling the midline (arc length {length}) at spacing {spacing} would need {count} \
         markers, more than {max}: raise the spacing (about one lattice cell)"
    )]
    TooManyMarkers {
        length: f64,
        spacing: f64,
        count: f64,
        max: usize,
    },
}
