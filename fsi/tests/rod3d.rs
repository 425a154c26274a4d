//! A rod as an immersed surface in the 3D tank (issues 19 and 20): the loads it hands the rod
//! against what the lattice received (Newton's third law for the force and for the moment
//! about any point, exact with the 4-point kernel's moment conditions), the surface's motion
//! with the elements' frames and spin, the sheets' areas, and the refusals.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use flowtank_fsi::coupling::rod3d::{ElementSection, Immersed3Params, ImmersedRod3, LatticeFrame3};
use flowtank_fsi::flow::{BodyView, ElementFrame};
use flowtank_fsi::ibm::IbmError;
use flowtank_fsi::lbm3d::{AxisBoundary, Lbm3, Operator3, Walls3};

const PERIODIC: Walls3 = Walls3 {
    x: AxisBoundary::Periodic,
    y: AxisBoundary::Periodic,
    z: AxisBoundary::Periodic,
};

const FRAME: LatticeFrame3 = LatticeFrame3 {
    origin_m: [-0.02, -0.07, -0.07],
    dx_m: 0.005,
    dt_s: 1e-3,
    density_kg_m3: 1000.0,
};

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The frame of an element along the chord `x1 - x0`, twisted by `theta` about it.
fn twisted_frame(x0: [f64; 3], x1: [f64; 3], theta: f64, spin: [f64; 3]) -> ElementFrame {
    let c: [f64; 3] = core::array::from_fn(|i| x1[i] - x0[i]);
    let d3 = c.map(|v| v / norm(c));
    let up = [0.0, 0.0, 1.0];
    let d2: [f64; 3] = core::array::from_fn(|i| up[i] - d3[2] * d3[i]);
    let d2 = d2.map(|v| v / norm(d2));
    let d1 = cross(d2, d3);
    let (s, co) = theta.sin_cos();
    ElementFrame {
        directors: [
            core::array::from_fn(|i| co * d1[i] + s * d2[i]),
            core::array::from_fn(|i| -s * d1[i] + co * d2[i]),
            d3,
        ],
        angular_velocity_rad_s: spin,
    }
}

/// A bent, twisted, moving rod of four elements with a hull and sheets (one forked).
struct Body {
    positions: Vec<[f64; 3]>,
    velocities: Vec<[f64; 3]>,
    heights: Vec<f64>,
    frames: Vec<ElementFrame>,
    sections: Vec<ElementSection>,
}

fn body() -> Body {
    let positions: Vec<[f64; 3]> = (0..5)
        .map(|i| {
            let x = 0.025 * i as f64;
            [x, 0.1 * x * x, 0.002 * i as f64]
        })
        .collect();
    let velocities: Vec<[f64; 3]> = (0..5)
        .map(|i| [0.001 * i as f64, 0.02 + 0.01 * i as f64, -0.003 * i as f64])
        .collect();
    let frames = (0..4)
        .map(|k| {
            twisted_frame(
                positions[k],
                positions[k + 1],
                0.1 * k as f64,
                [0.5 * k as f64, -0.2, 0.3],
            )
        })
        .collect();
    let sections = vec![
        ElementSection {
            sheets: vec![[-0.03, 0.03]],
            hull: Some([0.008, 0.012]),
        },
        ElementSection {
            sheets: vec![[-0.02, 0.035]],
            hull: None,
        },
        ElementSection {
            sheets: vec![[-0.02, 0.035]],
            hull: None,
        },
        ElementSection {
            sheets: vec![[-0.03, -0.01], [0.005, 0.04]],
            hull: None,
        },
    ];
    Body {
        positions,
        velocities,
        heights: vec![0.06; 5],
        frames,
        sections,
    }
}

impl Body {
    fn view(&self) -> BodyView<'_> {
        BodyView {
            time_s: 0.0,
            positions_m: &self.positions,
            velocities_m_s: &self.velocities,
            heights_m: &self.heights,
            frames: Some(&self.frames),
        }
    }
}

#[test]
fn the_loads_give_the_rod_minus_the_fluids_force_and_moment_about_any_point() {
    let b = body();
    let mut rod = ImmersedRod3::new(b.sections.clone(), Immersed3Params::default(), FRAME).unwrap();
    let mut lbm =
        Lbm3::<f64>::new(32, 28, 28, Operator3::Bgk { tau: 0.8 }, PERIODIC, [0.0; 3]).unwrap();
    let report = rod.advance(&mut lbm, &b.view(), 1).unwrap();
    assert!(report.markers > 100, "{} markers", report.markers);
    // what the fluid received this step, in newtons, at the cells' centres
    let scale = FRAME.density_kg_m3 * FRAME.dx_m.powi(4) / (FRAME.dt_s * FRAME.dt_s);
    let [nx, ny, _] = lbm.dims();
    let centre = |c: usize| -> [f64; 3] {
        let idx = [c % nx, (c / nx) % ny, c / (nx * ny)];
        core::array::from_fn(|i| FRAME.origin_m[i] + (idx[i] as f64 + 0.5) * FRAME.dx_m)
    };
    let point = [0.3, -0.2, 0.1];
    let (mut f_fluid, mut m_fluid) = ([0.0; 3], [0.0; 3]);
    for &(c, f) in lbm.local_forces() {
        let f = f.map(|v| v * scale);
        let r: [f64; 3] = core::array::from_fn(|i| centre(c)[i] - point[i]);
        let m = cross(r, f);
        for i in 0..3 {
            f_fluid[i] += f[i];
            m_fluid[i] += m[i];
        }
    }
    let loads = rod.loads();
    let (mut f_rod, mut m_rod) = ([0.0; 3], [0.0; 3]);
    for (x, f) in b.positions.iter().zip(&loads.force_n) {
        let r: [f64; 3] = core::array::from_fn(|i| x[i] - point[i]);
        let m = cross(r, *f);
        for i in 0..3 {
            f_rod[i] += f[i];
            m_rod[i] += m[i];
        }
    }
    for c in &loads.couple_n_m {
        for i in 0..3 {
            m_rod[i] += c[i];
        }
    }
    // spreading conserves force and torque exactly (the kernel's zeroth and first moments):
    // the bounds are the round-off of a few thousand terms
    let (fs, ms) = (norm(f_fluid), norm(m_fluid));
    assert!(fs > 0.0 && ms > 0.0);
    for i in 0..3 {
        assert!(
            (f_rod[i] + f_fluid[i]).abs() < 1e-11 * fs,
            "force {i}: rod {} fluid {}",
            f_rod[i],
            f_fluid[i]
        );
        assert!(
            (m_rod[i] + m_fluid[i]).abs() < 1e-10 * ms,
            "moment {i}: rod {} fluid {}",
            m_rod[i],
            m_fluid[i]
        );
    }
    assert!(report.momentum_balance_error < 1e-12);
    for (reported, summed) in report.force_n.iter().zip(f_rod) {
        assert!((reported - summed).abs() < 1e-12 * fs);
    }
}

#[test]
fn the_surface_moves_with_the_elements_frame_and_spin() {
    let (x0, x1) = ([0.0, 0.0, 0.0], [0.04, 0.0, 0.0]);
    let theta: f64 = 0.4;
    let omega = 3.0;
    let positions = vec![x0, x1];
    let v = [0.0, 0.05, 0.0];
    let velocities = vec![v, v];
    let heights = vec![0.06; 2];
    let frames = vec![twisted_frame(x0, x1, theta, [omega, 0.0, 0.0])];
    let view = BodyView {
        time_s: 0.0,
        positions_m: &positions,
        velocities_m_s: &velocities,
        heights_m: &heights,
        frames: Some(&frames),
    };
    let h = 0.03;
    let sheet_only = |inset: f64, hull: Option<[f64; 2]>| {
        let params = Immersed3Params {
            edge_inset_cells: inset,
            ..Immersed3Params::default()
        };
        let sections = vec![ElementSection {
            sheets: vec![[-h, h]],
            hull,
        }];
        ImmersedRod3::new(sections, params, FRAME)
            .unwrap()
            .surface(&view)
            .unwrap()
    };
    let dx = FRAME.dx_m;
    let [d1, d2, _] = frames[0].directors;
    let s = sheet_only(0.0, None);
    // the sheet lies in the plane of the chord and d2, moves as the rigid section
    for (p, u) in s.positions().iter().zip(s.velocities()) {
        let x: [f64; 3] = core::array::from_fn(|i| FRAME.origin_m[i] + p[i] * dx);
        assert!(dot([x[0], x[1], x[2]], d1).abs() < 1e-15);
        let arm = [0.0, x[1], x[2]];
        let want: [f64; 3] = core::array::from_fn(|i| v[i] + cross([omega, 0.0, 0.0], arm)[i]);
        for i in 0..3 {
            assert!((u[i] * dx / FRAME.dt_s - want[i]).abs() < 1e-14);
        }
    }
    // its area: the chord times the span, exactly (lattice units)
    let area = |s: &flowtank_fsi::ibm3d::Surface| s.area() * dx * dx;
    assert!((area(&s) - 0.04 * 2.0 * h).abs() < 1e-15);
    // drawn in by the inset at both free edges
    let inset = sheet_only(2.3, None);
    assert!((area(&inset) - 0.04 * (2.0 * h - 2.0 * 2.3 * dx)).abs() < 1e-15);
    // a hull takes over the sheet's middle: no sheet marker inside it, the inset only at the
    // free ends
    let hull = [0.006, 0.01];
    let with_hull = sheet_only(2.3, Some(hull));
    let ring = 2.0 * std::f64::consts::PI * hull[0].max(hull[1]);
    assert!(
        area(&with_hull) < 0.04 * (2.0 * (h - 0.01) - 2.0 * 2.3 * dx) + 0.04 * ring,
        "{} vs {}",
        area(&with_hull),
        0.04 * (2.0 * (h - 0.01) - 2.0 * 2.3 * dx) + 0.04 * ring
    );
    let sheet_markers = with_hull.positions().iter().filter(|p| {
        let x: [f64; 3] = core::array::from_fn(|i| FRAME.origin_m[i] + p[i] * dx);
        dot(x, d1).abs() < 1e-12 && dot(x, d2).abs() > hull[1] + 1e-12
    });
    let expected_sheet = 0.04 * 2.0 * (h - 0.01 - 2.3 * dx);
    let sheet_area: f64 = with_hull
        .positions()
        .iter()
        .zip(with_hull.areas())
        .filter(|(p, _)| {
            let x: [f64; 3] = core::array::from_fn(|i| FRAME.origin_m[i] + p[i] * dx);
            dot(x, d1).abs() < 1e-12 && dot(x, d2).abs() > hull[1] + 1e-12
        })
        .map(|(_, a)| a * dx * dx)
        .sum();
    assert!(sheet_markers.count() > 0);
    assert!(
        (sheet_area - expected_sheet).abs() < 1e-15,
        "{sheet_area} vs {expected_sheet}"
    );
}

#[test]
fn a_body_without_frames_takes_them_from_its_midline() {
    let positions = vec![[0.0, 0.0, 0.0], [0.03, 0.01, 0.0]];
    let velocities = vec![[0.0, 0.0, 0.0], [0.0, 0.02, 0.0]];
    let heights = vec![0.06; 2];
    let view = BodyView {
        time_s: 0.0,
        positions_m: &positions,
        velocities_m_s: &velocities,
        heights_m: &heights,
        frames: None,
    };
    let params = Immersed3Params {
        edge_inset_cells: 0.0,
        ..Immersed3Params::default()
    };
    let sections = vec![ElementSection {
        sheets: vec![[-0.02, 0.02]],
        hull: None,
    }];
    let rod = ImmersedRod3::new(sections, params, FRAME).unwrap();
    let s = rod.surface(&view).unwrap();
    // a horizontal chord: the sheet is vertical, its markers straight above and below it
    let chord = [0.03, 0.01, 0.0];
    for p in s.positions() {
        let x: [f64; 3] = core::array::from_fn(|i| FRAME.origin_m[i] + p[i] * FRAME.dx_m);
        assert!(cross([x[0], x[1], 0.0], chord)[2].abs() < 1e-15);
    }
    // a vertical element has no midline frame
    let upright = vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.03]];
    let err = rod
        .surface(&BodyView {
            positions_m: &upright,
            ..view
        })
        .unwrap_err();
    assert!(err.to_string().contains("body element"), "{err}");
}

#[test]
fn bad_settings_and_bodies_are_refused_by_name() {
    let section = || {
        vec![ElementSection {
            sheets: vec![[-0.02, 0.02]],
            hull: None,
        }]
    };
    for (params, key) in [
        (
            Immersed3Params {
                iterations: 0,
                ..Immersed3Params::default()
            },
            "flow.immersed.iterations",
        ),
        (
            Immersed3Params {
                relaxation: 2.5,
                ..Immersed3Params::default()
            },
            "flow.immersed.relaxation",
        ),
        (
            Immersed3Params {
                marker_spacing_cells: 0.1,
                ..Immersed3Params::default()
            },
            "flow.immersed.marker_spacing_cells",
        ),
        (
            Immersed3Params {
                edge_inset_cells: f64::NAN,
                ..Immersed3Params::default()
            },
            "flow.immersed.edge_inset_cells",
        ),
    ] {
        let err = ImmersedRod3::new(section(), params, FRAME).unwrap_err();
        assert!(err.to_string().contains(key), "{err}");
    }
    let inverted = vec![ElementSection {
        sheets: vec![[0.02, -0.02]],
        hull: None,
    }];
    let err = ImmersedRod3::new(inverted, Immersed3Params::default(), FRAME).unwrap_err();
    assert!(err.to_string().contains("body section"), "{err}");
    let err = ImmersedRod3::new(
        section(),
        Immersed3Params::default(),
        LatticeFrame3 { dx_m: 0.0, ..FRAME },
    )
    .unwrap_err();
    assert!(err.to_string().contains("flow.dx_m"), "{err}");
    // cells so small that the surface would need billions of markers: refused before any is
    // placed
    let fine = ImmersedRod3::new(
        section(),
        Immersed3Params::default(),
        LatticeFrame3 {
            dx_m: 1e-7,
            ..FRAME
        },
    )
    .unwrap();
    let positions = vec![[0.0, 0.0, 0.0], [0.04, 0.0, 0.0]];
    let still = vec![[0.0; 3]; 2];
    let tall = vec![0.04; 2];
    let err = fine
        .surface(&BodyView {
            time_s: 0.0,
            positions_m: &positions,
            velocities_m_s: &still,
            heights_m: &tall,
            frames: None,
        })
        .unwrap_err();
    assert!(matches!(err, IbmError::TooManyMarkers { .. }), "{err}");
    // a body view of the wrong size, and one with a non-finite node
    let rod = ImmersedRod3::new(section(), Immersed3Params::default(), FRAME).unwrap();
    let b = body();
    let err = rod.surface(&b.view()).unwrap_err();
    assert!(err.to_string().contains("rod node positions"), "{err}");
    let positions = vec![[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]];
    let velocities = vec![[0.0; 3]; 2];
    let heights = vec![0.06; 2];
    let err = rod
        .surface(&BodyView {
            time_s: 0.0,
            positions_m: &positions,
            velocities_m_s: &velocities,
            heights_m: &heights,
            frames: None,
        })
        .unwrap_err();
    assert!(err.to_string().contains("rod state"), "{err}");
}
