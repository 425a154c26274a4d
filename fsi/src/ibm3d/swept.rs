//! A body's surface swept along its deforming midline (issue 20's body in the 3D tank): the
//! rod's cross-sections, each an ellipse of the local half-width and half-height in the plane
//! of the section's frame, joined between consecutive sections. The markers lie on the
//! midpoint section of each segment, spaced about `spacing` around its perimeter; each stands
//! for its arc of the perimeter times the segment's length, and moves with the section as a
//! rigid cross-section does, `v = v_c + omega x (X - c)` (the rod's section kinematics).
//!
//! Lattice units. The section frame's columns are the tangent (along the midline), the lateral
//! axis (the half-width's direction) and the vertical axis (the half-height's).

use super::Surface;
use crate::ibm::IbmError;

/// One cross-section of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodySection {
    /// Centre on the midline.
    pub centre: [f64; 3],
    /// The section's frame: `[tangent, lateral, vertical]`, unit and orthogonal.
    pub frame: [[f64; 3]; 3],
    /// Half-width along the lateral axis.
    pub half_width: f64,
    /// Half-height along the vertical axis.
    pub half_height: f64,
    /// Velocity of the centre.
    pub velocity: [f64; 3],
    /// Angular velocity of the section.
    pub angular_velocity: [f64; 3],
}

fn mix(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    core::array::from_fn(|k| (1.0 - t) * a[k] + t * b[k])
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn check(k: usize, s: &BodySection) -> Result<(), IbmError> {
    let values = s
        .centre
        .iter()
        .chain(s.frame.iter().flatten())
        .chain(&s.velocity)
        .chain(&s.angular_velocity);
    if let Some(bad) = values.clone().find(|v| !v.is_finite()) {
        return Err(IbmError::InvalidParameter {
            name: "section",
            value: *bad,
            expected: "finite centre, frame and velocities (lattice units)",
        });
    }
    for (name, v) in [
        ("section half_width", s.half_width),
        ("section half_height", s.half_height),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(IbmError::InvalidParameter {
                name,
                value: v,
                expected: "positive (lattice units)",
            });
        }
    }
    let [t, n, b] = s.frame;
    let dots = [
        (0..3).map(|i| t[i] * n[i]).sum::<f64>(),
        (0..3).map(|i| t[i] * b[i]).sum::<f64>(),
        (0..3).map(|i| n[i] * b[i]).sum::<f64>(),
    ];
    let units = [norm(t) - 1.0, norm(n) - 1.0, norm(b) - 1.0];
    if dots.iter().chain(&units).any(|v| v.abs() > 1e-9) {
        return Err(IbmError::InvalidParameter {
            name: "section frame",
            value: k as f64,
            expected: "orthonormal columns [tangent, lateral, vertical] (value: the section's \
                       index)",
        });
    }
    Ok(())
}

/// The perimeter of an ellipse of semi-axes `a`, `b` (Ramanujan's second approximation,
/// relative error below 4e-5 even for a flat ellipse).
#[must_use]
pub fn ellipse_perimeter(a: f64, b: f64) -> f64 {
    let h = ((a - b) / (a + b)).powi(2);
    core::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()))
}

/// Points about `spacing` apart around an ellipse of semi-axes `a` (first coordinate) and `b`
/// (second), at least three, each with the arc of the perimeter it stands for: equal steps of
/// the angle, each point weighted by its own chord, the chords rescaled to sum to the
/// ellipse's perimeter (exact in the limit).
///
/// # Errors
/// [`IbmError::TooManyMarkers`] above [`super::surface::MAX_SURFACE_MARKERS`].
pub(crate) fn ellipse_ring(a: f64, b: f64, spacing: f64) -> Result<Vec<([f64; 2], f64)>, IbmError> {
    let perimeter = ellipse_perimeter(a, b);
    let count = (perimeter / spacing).ceil().max(3.0);
    if count.is_nan() || count > super::surface::MAX_SURFACE_MARKERS as f64 {
        return Err(IbmError::TooManyMarkers {
            length: perimeter,
            spacing,
            count,
            max: super::surface::MAX_SURFACE_MARKERS,
        });
    }
    let count = count as usize;
    let point = |phi: f64| {
        let (s, co) = phi.sin_cos();
        [a * co, b * s]
    };
    let angle = |j: f64| core::f64::consts::TAU * j / count as f64;
    let arcs: Vec<f64> = (0..count)
        .map(|j| {
            let (p, q) = (point(angle(j as f64)), point(angle(j as f64 + 1.0)));
            (q[0] - p[0]).hypot(q[1] - p[1])
        })
        .collect();
    let scale = perimeter / arcs.iter().sum::<f64>();
    Ok(arcs
        .iter()
        .enumerate()
        .map(|(j, arc)| (point(angle(j as f64 + 0.5)), arc * scale))
        .collect())
}

impl Surface {
    /// The surface swept by elliptic `sections` (at least two, in order along the midline),
    /// markers about `spacing` apart around each segment's midpoint section. The ends stay
    /// open: caps (the head on the mast's cuff, the tail into the fin) are their own surfaces.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for fewer than two sections, a non-positive spacing, a
    /// non-finite value, a non-positive half-axis, a frame that is not orthonormal, or two
    /// sections at the same place; as [`Surface::new`].
    pub fn swept(sections: &[BodySection], spacing: f64) -> Result<Self, IbmError> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(IbmError::InvalidParameter {
                name: "marker spacing",
                value: spacing,
                expected: "positive and finite (about one lattice cell)",
            });
        }
        if sections.len() < 2 {
            return Err(IbmError::InvalidParameter {
                name: "sections",
                value: sections.len() as f64,
                expected: "at least two",
            });
        }
        for (k, s) in sections.iter().enumerate() {
            check(k, s)?;
        }
        let (mut positions, mut areas, mut velocities) = (Vec::new(), Vec::new(), Vec::new());
        for (k, pair) in sections.windows(2).enumerate() {
            let (s0, s1) = (&pair[0], &pair[1]);
            let length = norm(core::array::from_fn(|i| s1.centre[i] - s0.centre[i]));
            if length.is_nan() || length <= 0.0 {
                return Err(IbmError::InvalidParameter {
                    name: "section spacing",
                    value: k as f64,
                    expected: "consecutive sections apart (value: the first one's index)",
                });
            }
            // the midpoint section: centre, half-axes and velocities averaged, the frame's
            // axes averaged and re-orthonormalised (lateral first, vertical from the cross)
            let c = mix(s0.centre, s1.centre, 0.5);
            let (a, b) = (
                0.5 * (s0.half_width + s1.half_width),
                0.5 * (s0.half_height + s1.half_height),
            );
            let t = mix(s0.frame[0], s1.frame[0], 0.5);
            let t = t.map(|v| v / norm(t));
            let n = mix(s0.frame[1], s1.frame[1], 0.5);
            let along = (0..3).map(|i| n[i] * t[i]).sum::<f64>();
            let n: [f64; 3] = core::array::from_fn(|i| n[i] - along * t[i]);
            let n = n.map(|v| v / norm(n));
            let up = cross(t, n);
            let v = mix(s0.velocity, s1.velocity, 0.5);
            let w = mix(s0.angular_velocity, s1.angular_velocity, 0.5);
            for ([y, z], arc) in ellipse_ring(a, b, spacing)? {
                let x: [f64; 3] = core::array::from_fn(|i| c[i] + y * n[i] + z * up[i]);
                let r: [f64; 3] = core::array::from_fn(|i| x[i] - c[i]);
                let spin = cross(w, r);
                positions.push(x);
                areas.push(arc * length);
                velocities.push(core::array::from_fn(|i| v[i] + spin[i]));
            }
        }
        let mut surface = Self::new(positions, areas)?;
        surface.set_velocities(&velocities)?;
        Ok(surface)
    }
}
