//! A speed change of the reduced-order model mid-run against a model built at the new speed.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use super::*;

const NODES: usize = 21;
const LENGTH_M: f64 = 0.2;
const HEIGHT_M: f64 = 0.03;
/// The body's angle to the stream: the normal inflow U sin(angle) is what the reactive
/// history remembers.
const ANGLE_RAD: f64 = 0.3;
const DT_S: f64 = 1e-3;

struct StaticBody {
    positions_m: Vec<Vec3>,
    velocities_m_s: Vec<Vec3>,
    heights_m: Vec<f64>,
}

impl StaticBody {
    fn tilted() -> Self {
        let (s, c) = ANGLE_RAD.sin_cos();
        Self {
            positions_m: (0..NODES)
                .map(|i| {
                    let x = LENGTH_M * i as f64 / (NODES - 1) as f64;
                    [x * c, x * s, 0.0]
                })
                .collect(),
            velocities_m_s: vec![[0.0; 3]; NODES],
            heights_m: vec![HEIGHT_M; NODES],
        }
    }

    /// The loads at step `k` (time k dt).
    fn loads(&self, rom: &mut ReducedOrderFlow, k: usize) -> Loads {
        let mut loads = Loads::for_nodes(NODES);
        let view = BodyView {
            time_s: k as f64 * DT_S,
            positions_m: &self.positions_m,
            velocities_m_s: &self.velocities_m_s,
            heights_m: &self.heights_m,
            frames: None,
        };
        rom.compute_loads(&view, &mut loads).unwrap();
        loads
    }
}

fn max_difference(a: &Loads, b: &Loads) -> f64 {
    a.force_n
        .iter()
        .flatten()
        .zip(b.force_n.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn max_force(a: &Loads) -> f64 {
    a.force_n
        .iter()
        .flatten()
        .map(|x| x.abs())
        .fold(0.0, f64::max)
}

#[test]
fn after_a_speed_change_the_loads_are_those_of_a_model_built_at_the_new_speed() {
    let (u1, u2) = (0.10, 0.25);
    let body = StaticBody::tilted();
    let mut changed = ReducedOrderFlow::new(RomParams::default(), Water::default(), u1, 3).unwrap();
    let mut fresh = ReducedOrderFlow::new(RomParams::default(), Water::default(), u2, 3).unwrap();
    for k in 0..5 {
        body.loads(&mut changed, k);
        body.loads(&mut fresh, k);
    }
    changed.set_free_stream_m_s(u2).unwrap();
    assert_eq!(changed.free_stream_m_s(), u2);
    // The first step sees the normal inflow's jump once: the added-mass impulse of the stream
    // changed at once, -m_a L (u2 - u1) sin(angle) n in all.
    let (a, b) = (body.loads(&mut changed, 5), body.loads(&mut fresh, 5));
    let added_mass_kg_m =
        Water::default().density_kg_m3 * std::f64::consts::PI * HEIGHT_M.powi(2) / 4.0;
    let normal = [-ANGLE_RAD.sin(), ANGLE_RAD.cos()];
    let expected = -added_mass_kg_m * LENGTH_M * (u2 - u1) * ANGLE_RAD.sin();
    for (axis, n) in normal.iter().enumerate() {
        let impulse: f64 = a
            .force_n
            .iter()
            .zip(&b.force_n)
            .map(|(fa, fb)| (fa[axis] - fb[axis]) * DT_S)
            .sum();
        assert!(
            (impulse - expected * n).abs() < 1e-12 * expected.abs(),
            "axis {axis}: impulse {impulse} N s, expected {} N s",
            expected * n
        );
    }
    // From the next step on the reactive history holds the new speed only, and the resistive
    // drag has no memory: the two models agree.
    for k in 6..9 {
        let (a, b) = (body.loads(&mut changed, k), body.loads(&mut fresh, k));
        assert!(
            max_difference(&a, &b) <= 1e-12 * max_force(&b),
            "step {k}: {a:?} against {b:?}"
        );
    }
}

#[test]
fn a_speed_change_draws_the_inflow_turbulence_of_the_new_speed_from_the_same_seed() {
    let params = RomParams {
        turbulence: Some(TurbulenceParams {
            intensity: 0.05,
            length_scale_m: 0.05,
        }),
        ..RomParams::default()
    };
    let (u1, u2) = (0.30, 0.12);
    let body = StaticBody::tilted();
    let mut changed = ReducedOrderFlow::new(params.clone(), Water::default(), u1, 11).unwrap();
    let mut fresh = ReducedOrderFlow::new(params, Water::default(), u2, 11).unwrap();
    for k in 0..400 {
        body.loads(&mut changed, k);
        body.loads(&mut fresh, k);
    }
    changed.set_free_stream_m_s(u2).unwrap();
    body.loads(&mut changed, 400);
    body.loads(&mut fresh, 400);
    let t = 400.0 * DT_S;
    for x in [0.0, 0.05, 0.2] {
        let (a, b) = (
            changed.inflow_at(t, [x, 0.0, 0.0]),
            fresh.inflow_at(t, [x, 0.0, 0.0]),
        );
        assert_eq!(a, b, "inflow at x = {x} m");
        assert!(a[1] != 0.0, "the turbulence is on");
    }
    let (a, b) = (body.loads(&mut changed, 401), body.loads(&mut fresh, 401));
    assert!(max_difference(&a, &b) <= 1e-12 * max_force(&b));
}

#[test]
fn a_negative_or_non_finite_speed_is_refused_and_the_speed_kept() {
    let mut rom = ReducedOrderFlow::new(RomParams::default(), Water::default(), 0.2, 1).unwrap();
    for bad in [-0.01, f64::NAN, f64::INFINITY] {
        let e = rom.set_free_stream_m_s(bad).unwrap_err();
        assert!(
            matches!(
                e,
                FlowError::InvalidParameter {
                    name: "flow.speed",
                    ..
                }
            ),
            "{e}"
        );
        assert_eq!(rom.free_stream_m_s(), 0.2);
    }
    rom.set_free_stream_m_s(0.0).unwrap();
    assert_eq!(rom.free_stream_m_s(), 0.0);
}

#[test]
fn no_flow_takes_zero_only_and_other_models_refuse_by_default() {
    let mut none = crate::flow::NoFlow;
    assert!(none.set_free_stream_m_s(0.0).is_ok());
    assert!(matches!(
        none.set_free_stream_m_s(0.1),
        Err(FlowError::InvalidParameter { .. })
    ));
    struct Fixed;
    impl FlowModel for Fixed {
        fn name(&self) -> &'static str {
            "fixed"
        }
        fn free_stream_m_s(&self) -> f64 {
            0.1
        }
        fn compute_loads(&mut self, _: &BodyView<'_>, _: &mut Loads) -> Result<(), FlowError> {
            Ok(())
        }
        fn reset(&mut self) {}
    }
    let e = Fixed.set_free_stream_m_s(0.2).unwrap_err();
    assert!(matches!(e, FlowError::FixedSpeed { model: "fixed", .. }));
    assert!(
        e.to_string()
            .contains("cannot change its speed during a run")
    );
}
