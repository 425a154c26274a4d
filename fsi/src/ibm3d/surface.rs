//! Markers on an immersed surface: positions, velocities and the area each stands for
//! (lattice units). A thin sheet (a fin, a plate) is one layer of markers; spreading a marker's
//! force per unit area `F_k` over its patch `dA_k` gives the fluid `F_k dA_k`.
//!
//! Markers about one cell apart (spacing 0.5 to 1 cell) keep the sheet closed to the fluid at
//! the 4-point kernel's width, as along the 2D midline ([`crate::ibm::Markers`]).

use crate::ibm::IbmError;
use crate::ibm::markers::check_marker_velocities;

/// The most markers one surface may carry (a 2 mm-cell fish and fin need a few thousand).
pub const MAX_SURFACE_MARKERS: usize = 1 << 22;

/// Markers with their area weights and velocities.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    positions: Vec<[f64; 3]>,
    velocities: Vec<[f64; 3]>,
    areas: Vec<f64>,
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn check_spacing(spacing: f64) -> Result<(), IbmError> {
    if spacing.is_finite() && spacing > 0.0 {
        Ok(())
    } else {
        Err(IbmError::InvalidParameter {
            name: "marker spacing",
            value: spacing,
            expected: "positive and finite (about one lattice cell)",
        })
    }
}

/// The number of markers `n` along a length `len` at about `spacing`, at least 1, bounded.
fn count_along(len: f64, spacing: f64) -> Result<usize, IbmError> {
    let n = (len / spacing).ceil().max(1.0);
    if n.is_finite() && n <= MAX_SURFACE_MARKERS as f64 {
        Ok(n as usize)
    } else {
        Err(IbmError::TooManyMarkers {
            length: len,
            spacing,
            count: n,
            max: MAX_SURFACE_MARKERS,
        })
    }
}

impl Surface {
    /// Markers at `positions`, each standing for `areas[k]`, at rest.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] for slices of different lengths;
    /// [`IbmError::InvalidParameter`] for a non-finite position or an area that is not
    /// positive and finite; [`IbmError::TooManyMarkers`] above [`MAX_SURFACE_MARKERS`].
    pub fn new(positions: Vec<[f64; 3]>, areas: Vec<f64>) -> Result<Self, IbmError> {
        if areas.len() != positions.len() {
            return Err(IbmError::LengthMismatch {
                what: "marker areas",
                expected: positions.len(),
                actual: areas.len(),
            });
        }
        if positions.len() > MAX_SURFACE_MARKERS {
            return Err(IbmError::TooManyMarkers {
                length: f64::NAN,
                spacing: f64::NAN,
                count: positions.len() as f64,
                max: MAX_SURFACE_MARKERS,
            });
        }
        if let Some(bad) = positions.iter().flatten().find(|v| !v.is_finite()) {
            return Err(IbmError::InvalidParameter {
                name: "marker position",
                value: *bad,
                expected: "finite (lattice units)",
            });
        }
        if let Some(&bad) = areas.iter().find(|a| !(a.is_finite() && **a > 0.0)) {
            return Err(IbmError::InvalidParameter {
                name: "marker area",
                value: bad,
                expected: "positive and finite (lattice units)",
            });
        }
        let velocities = vec![[0.0; 3]; positions.len()];
        Ok(Self {
            positions,
            velocities,
            areas,
        })
    }

    /// A flat rectangle centred at `centre` spanned by the half-edges `half_u` and `half_v`
    /// (perpendicular vectors, lattice units): the midpoints of `n_u x n_v` equal patches,
    /// `n = ceil(edge / spacing)`, so the areas add up to the rectangle's exactly.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for a non-positive spacing, a zero or non-finite
    /// half-edge, or half-edges that are not perpendicular; as [`Surface::new`].
    pub fn rectangle(
        centre: [f64; 3],
        half_u: [f64; 3],
        half_v: [f64; 3],
        spacing: f64,
    ) -> Result<Self, IbmError> {
        check_spacing(spacing)?;
        let (lu, lv) = (2.0 * norm(half_u), 2.0 * norm(half_v));
        for (name, l) in [("rectangle half_u", lu), ("rectangle half_v", lv)] {
            if !(l.is_finite() && l > 0.0) {
                return Err(IbmError::InvalidParameter {
                    name,
                    value: l / 2.0,
                    expected: "a non-zero finite half-edge (lattice units)",
                });
            }
        }
        let dot = (0..3).map(|a| half_u[a] * half_v[a]).sum::<f64>();
        if dot.abs() > 1e-9 * lu * lv {
            return Err(IbmError::InvalidParameter {
                name: "rectangle half_u . half_v",
                value: dot,
                expected: "0 (perpendicular half-edges)",
            });
        }
        let (nu, nv) = (count_along(lu, spacing)?, count_along(lv, spacing)?);
        let total = nu
            .checked_mul(nv)
            .filter(|&n| n <= MAX_SURFACE_MARKERS)
            .ok_or(IbmError::TooManyMarkers {
                length: lu.max(lv),
                spacing,
                count: nu as f64 * nv as f64,
                max: MAX_SURFACE_MARKERS,
            })?;
        let mut positions = Vec::with_capacity(total);
        for j in 0..nv {
            let t = (j as f64 + 0.5) / nv as f64 * 2.0 - 1.0;
            for i in 0..nu {
                let s = (i as f64 + 0.5) / nu as f64 * 2.0 - 1.0;
                positions.push(core::array::from_fn(|a| {
                    centre[a] + s * half_u[a] + t * half_v[a]
                }));
            }
        }
        let area = lu * lv / total as f64;
        Self::new(positions, vec![area; total])
    }

    /// A flat quadrilateral with corners `corners` in order around it (lattice units; planar,
    /// convex): the bilinear map of the unit square onto it, split into `n_u x n_v` patches
    /// (`n` from the longer of each pair of opposite edges over `spacing`), each marker at its
    /// patch's midpoint with the area `|r_u x r_v| du dv` there. For a planar quadrilateral
    /// `|r_u x r_v|` is linear in `u` and `v`, so the midpoint areas add up to the
    /// quadrilateral's exactly (a fin lobe's trapezoid, [`Surface::rectangle`]'s rectangles).
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for a non-positive spacing or a non-finite or degenerate
    /// quadrilateral; as [`Surface::new`].
    pub fn quadrilateral(corners: [[f64; 3]; 4], spacing: f64) -> Result<Self, IbmError> {
        check_spacing(spacing)?;
        if let Some(bad) = corners.iter().flatten().find(|v| !v.is_finite()) {
            return Err(IbmError::InvalidParameter {
                name: "quadrilateral corner",
                value: *bad,
                expected: "finite (lattice units)",
            });
        }
        let edge =
            |a: usize, b: usize| norm(core::array::from_fn(|k| corners[b][k] - corners[a][k]));
        let nu = count_along(edge(0, 1).max(edge(3, 2)), spacing)?;
        let nv = count_along(edge(1, 2).max(edge(0, 3)), spacing)?;
        let total = nu
            .checked_mul(nv)
            .filter(|&n| n <= MAX_SURFACE_MARKERS)
            .ok_or(IbmError::TooManyMarkers {
                length: edge(0, 1).max(edge(1, 2)),
                spacing,
                count: nu as f64 * nv as f64,
                max: MAX_SURFACE_MARKERS,
            })?;
        let [p0, p1, p2, p3] = corners;
        // r(u, v) = (1-u)(1-v) p0 + u (1-v) p1 + u v p2 + (1-u) v p3
        let at = |u: f64, v: f64| -> [f64; 3] {
            core::array::from_fn(|k| {
                (1.0 - u) * (1.0 - v) * p0[k]
                    + u * (1.0 - v) * p1[k]
                    + u * v * p2[k]
                    + (1.0 - u) * v * p3[k]
            })
        };
        let jacobian = |u: f64, v: f64| {
            let ru: [f64; 3] =
                core::array::from_fn(|k| (1.0 - v) * (p1[k] - p0[k]) + v * (p2[k] - p3[k]));
            let rv: [f64; 3] =
                core::array::from_fn(|k| (1.0 - u) * (p3[k] - p0[k]) + u * (p2[k] - p1[k]));
            [
                ru[1] * rv[2] - ru[2] * rv[1],
                ru[2] * rv[0] - ru[0] * rv[2],
                ru[0] * rv[1] - ru[1] * rv[0],
            ]
        };
        // the orientation the whole quadrilateral must keep (a fold or a bow-tie flips it)
        let d02: [f64; 3] = core::array::from_fn(|k| p2[k] - p0[k]);
        let d13: [f64; 3] = core::array::from_fn(|k| p3[k] - p1[k]);
        let normal = [
            d02[1] * d13[2] - d02[2] * d13[1],
            d02[2] * d13[0] - d02[0] * d13[2],
            d02[0] * d13[1] - d02[1] * d13[0],
        ];
        let (du, dv) = (1.0 / nu as f64, 1.0 / nv as f64);
        let mut positions = Vec::with_capacity(total);
        let mut areas = Vec::with_capacity(total);
        for j in 0..nv {
            let v = (j as f64 + 0.5) * dv;
            for i in 0..nu {
                let u = (i as f64 + 0.5) * du;
                let j = jacobian(u, v);
                let same_side = (0..3).map(|k| j[k] * normal[k]).sum::<f64>() > 0.0;
                positions.push(at(u, v));
                areas.push(if same_side { norm(j) * du * dv } else { 0.0 });
            }
        }
        if areas.iter().any(|a| a.is_nan() || *a <= 0.0) {
            return Err(IbmError::InvalidParameter {
                name: "quadrilateral area",
                value: areas.iter().sum(),
                expected: "a convex, non-degenerate quadrilateral (corners in order around it)",
            });
        }
        Self::new(positions, areas)
    }

    /// A flat disk of `radius` centred at `centre` with unit-free `normal`: rings of equal
    /// width `radius / n` (`n = ceil(radius / spacing)`), each split into patches about
    /// `spacing` long, every marker at its patch's centroid radius; the areas add up to
    /// `pi radius^2` exactly.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for a non-positive spacing or radius or a zero normal;
    /// as [`Surface::new`].
    pub fn disk(
        centre: [f64; 3],
        normal: [f64; 3],
        radius: f64,
        spacing: f64,
    ) -> Result<Self, IbmError> {
        check_spacing(spacing)?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(IbmError::InvalidParameter {
                name: "disk radius",
                value: radius,
                expected: "positive and finite (lattice units)",
            });
        }
        let n_len = norm(normal);
        if !(n_len.is_finite() && n_len > 0.0) {
            return Err(IbmError::InvalidParameter {
                name: "disk normal",
                value: n_len,
                expected: "a non-zero finite vector",
            });
        }
        let n = normal.map(|v| v / n_len);
        // two unit vectors spanning the disk's plane
        let helper = if n[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let e1 = cross(n, helper);
        let l1 = norm(e1);
        let e1 = e1.map(|v| v / l1);
        let e2 = cross(n, e1);
        let rings = count_along(radius, spacing)?;
        let width = radius / rings as f64;
        let (mut positions, mut areas) = (Vec::new(), Vec::new());
        for j in 0..rings {
            let (r0, r1) = (j as f64 * width, (j + 1) as f64 * width);
            let ring_area = core::f64::consts::PI * (r1 * r1 - r0 * r0);
            // the centroid radius of an annular sector of small angle
            let rc = 2.0 / 3.0 * (r1 * r1 * r1 - r0 * r0 * r0) / (r1 * r1 - r0 * r0);
            let patches = count_along(core::f64::consts::TAU * rc, spacing)?;
            if positions.len() + patches > MAX_SURFACE_MARKERS {
                return Err(IbmError::TooManyMarkers {
                    length: radius,
                    spacing,
                    count: (positions.len() + patches) as f64,
                    max: MAX_SURFACE_MARKERS,
                });
            }
            for k in 0..patches {
                let phi =
                    core::f64::consts::TAU * (k as f64 + 0.5 * (j % 2) as f64) / patches as f64;
                let (s, c) = phi.sin_cos();
                positions.push(core::array::from_fn(|a| {
                    centre[a] + rc * (c * e1[a] + s * e2[a])
                }));
                areas.push(ring_area / patches as f64);
            }
        }
        Self::new(positions, areas)
    }

    /// Number of markers.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no markers.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Marker positions (lattice units).
    #[must_use]
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// Marker velocities (lattice units).
    #[must_use]
    pub fn velocities(&self) -> &[[f64; 3]] {
        &self.velocities
    }

    /// The area each marker stands for.
    #[must_use]
    pub fn areas(&self) -> &[f64] {
        &self.areas
    }

    /// The total area.
    #[must_use]
    pub fn area(&self) -> f64 {
        self.areas.iter().sum()
    }

    /// The surface moved rigidly by `offset` (lattice units), every marker at `velocity`.
    ///
    /// # Errors
    /// [`IbmError::InvalidParameter`] for a non-finite offset or velocity.
    pub fn translated(&self, offset: [f64; 3], velocity: [f64; 3]) -> Result<Self, IbmError> {
        if let Some(bad) = offset.iter().chain(&velocity).find(|v| !v.is_finite()) {
            return Err(IbmError::InvalidParameter {
                name: "rigid motion",
                value: *bad,
                expected: "a finite offset and velocity (lattice units)",
            });
        }
        Ok(Self {
            positions: self
                .positions
                .iter()
                .map(|p| core::array::from_fn(|a| p[a] + offset[a]))
                .collect(),
            velocities: vec![velocity; self.len()],
            areas: self.areas.clone(),
        })
    }

    /// Sets every marker's velocity.
    ///
    /// # Errors
    /// [`IbmError::LengthMismatch`] for a slice of the wrong length;
    /// [`IbmError::InvalidParameter`] for a non-finite component.
    pub fn set_velocities(&mut self, velocities: &[[f64; 3]]) -> Result<(), IbmError> {
        check_marker_velocities(velocities, self.len())?;
        self.velocities.copy_from_slice(velocities);
        Ok(())
    }
}
