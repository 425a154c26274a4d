//! The fish in the 3D lattice-Boltzmann tank (issue 20): the rod's surface (foil, chambers,
//! cuffs, fin) in a D3Q19 tank through the co-simulation's loads, on the CPU path.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_controller::valves::ValveRhythm;
use flowtank_cosim::apply_flow_loads;
use flowtank_fsi::coupling::{LbmTank3, Tank3Params, TankBody3};
use flowtank_fsi::lbm::channel_flow::{OperatorChoice, WallChoice};
use flowtank_fsi::lbm::{ChannelFlowParams, Precision};
use flowtank_fsi::{FlowError, Water};
use flowtank_seam::Loads;
use flowtank_sim::fin_planform::FinPlanform;
use flowtank_sim::plant::{FishPlant, FishPlantParams};

/// A 0.6 x 0.3 x 0.2 m tank at 6 mm cells (100 x 50 x 33).
fn tank() -> ChannelFlowParams {
    ChannelFlowParams {
        length_m: 0.6,
        width_m: 0.3,
        cells_across: 50,
        depth_m: Some(0.2),
        operator: OperatorChoice::RegularizedSmagorinskyBgk,
        sponge_m: [0.03, 0.1],
        ..ChannelFlowParams::default()
    }
}

fn plant(tank_params: &Tank3Params, dx_m: f64) -> FishPlant {
    let mut params = FishPlantParams::default();
    params.body.time_step_s = 1e-3;
    params.body.hydrodynamic_added_mass = tank_params.added_mass_stabilisation;
    params.body.hydrodynamic_added_mass_factor = tank_params.added_mass_factor;
    params.body.hydrodynamic_pitch_entrainment_m = 4.0 * dx_m;
    FishPlant::new(&params).unwrap()
}

/// The 3D tank of `channel` for `plant`'s body (its sections and carried rotary inertia), still
/// water, 1 ms body steps.
fn tank_for(
    plant: &FishPlant,
    channel: &ChannelFlowParams,
    tank_params: Tank3Params,
) -> Result<LbmTank3, FlowError> {
    tank_in_stream(plant, channel, tank_params, 0.0)
}

/// The same in a stream of `speed_m_s`.
fn tank_in_stream(
    plant: &FishPlant,
    channel: &ChannelFlowParams,
    tank_params: Tank3Params,
    speed_m_s: f64,
) -> Result<LbmTank3, FlowError> {
    let body = plant.body();
    LbmTank3::new(
        channel,
        tank_params,
        TankBody3 {
            sections: body.element_sections().unwrap(),
            rotary_added_inertia_kg_m: body.rotary_added_inertia_kg_m(),
        },
        speed_m_s,
        Water::default(),
        1e-3,
        1 << 30,
    )
}

#[test]
fn the_flapping_fish_in_the_3d_tank_gets_back_the_impulse_the_water_gave_up() {
    let tank_params = Tank3Params {
        mount_m: Some([0.2, 0.15, 0.1]),
        ..Tank3Params::default()
    };
    let mut plant = plant(&tank_params, 0.006);
    let mut flow = tank_for(&plant, &tank(), tank_params).unwrap();
    assert_eq!(flow.channel_flow().dims(), [100, 50, 33]);
    let rhythm = ValveRhythm::paper();
    let mut loads = Loads::zeros(plant.body().rod().element_count());
    let mut peak_force = 0.0_f64;
    for k in 0..150 {
        let t = k as f64 * 1e-3;
        plant
            .step_pneumatics(1e-3, 1.0, rhythm.pattern_at(t))
            .unwrap();
        apply_flow_loads(&mut plant, &mut flow, t, &mut loads).unwrap();
        plant.step_body().unwrap();
        let report = flow.last_report().unwrap();
        peak_force = peak_force.max(report.force_n.iter().map(|f| f.abs()).fold(0.0, f64::max));
        // Newton's third law between the markers and the lattice, every lattice step: spreading
        // conserves the total force; only round-off of a few thousand terms remains (the body
        // keeps clear of the closed walls, which would cut its kernels)
        assert!(
            report.momentum_balance_error < 1e-10,
            "step {k}: momentum balance {:e}",
            report.momentum_balance_error
        );
    }
    // the chambers have started to bend the body against the water
    assert!(peak_force > 1e-3, "peak hydrodynamic force {peak_force} N");
    assert!(plant.body().rod().tip_displacement_m()[1].abs() > 1e-4);
}

#[test]
fn the_3d_tank_refuses_bad_settings_by_key() {
    let tank_params = Tank3Params::default();
    let p = plant(&tank_params, 0.006);
    let sections = p.body().element_sections().unwrap();
    let rotary = p.body().rotary_added_inertia_kg_m();
    let build = |channel: ChannelFlowParams, tank: Tank3Params, dt: f64| {
        LbmTank3::new(
            &channel,
            tank,
            TankBody3 {
                sections: sections.clone(),
                rotary_added_inertia_kg_m: rotary.clone(),
            },
            0.0,
            Water::default(),
            dt,
            1 << 30,
        )
    };
    let key = |r: Result<LbmTank3, FlowError>| match r {
        Err(FlowError::InvalidParameter { name, .. }) => name,
        other => panic!("expected a refusal by key, got {other:?}"),
    };
    assert_eq!(key(build(tank(), tank_params, 2e-3)), "body.time_step_s");
    let outside = Tank3Params {
        mount_m: Some([0.2, 0.15, 0.25]),
        ..tank_params
    };
    assert_eq!(
        key(build(tank(), outside, 1e-3)),
        "flow.immersed.mount_m[2]"
    );
    let flat = ChannelFlowParams {
        depth_m: None,
        ..tank()
    };
    assert_eq!(key(build(flat, tank_params, 1e-3)), "depth_m");
    let factor = Tank3Params {
        added_mass_factor: 0.0,
        ..tank_params
    };
    assert_eq!(
        key(build(tank(), factor, 1e-3)),
        "flow.immersed.added_mass_factor"
    );
    // a tank too large for its memory limit is refused before anything is allocated
    let huge = tank_for(
        &p,
        &ChannelFlowParams {
            cells_across: 2000,
            ..tank()
        },
        tank_params,
    );
    assert!(matches!(huge, Err(FlowError::Setup(_))), "{huge:?}");
}

/// The twist from head to tip and the tail's lateral velocity after `steps` body steps of the
/// fish with the AR 2 preset fin of asymmetry `eps`, in a tank mirror-symmetric about the
/// body's horizontal plane (free-slip floor and lid 99 mm away each, no gravity), f64.
fn twist_after(eps: f64, steps: usize) -> (f64, f64) {
    let tank_params = Tank3Params {
        mount_m: Some([0.2, 0.15, 0.099]),
        ..Tank3Params::default()
    };
    let fin = FinPlanform::preset(2.0, eps, 0.006).unwrap();
    let mut params = FishPlantParams::default();
    params.body.time_step_s = 1e-3;
    params.body.gravity_m_s2 = 0.0;
    params.body.hydrodynamic_added_mass = true;
    params.body.hydrodynamic_added_mass_factor = tank_params.added_mass_factor;
    params.body.hydrodynamic_pitch_entrainment_m = 4.0 * 0.006;
    params.body.fin_length_m = fin.length_m();
    params.body.fin_planform = Some(fin);
    let mut plant = FishPlant::new(&params).unwrap();
    let channel = ChannelFlowParams {
        depth_m: Some(0.198),
        floor: WallChoice::FreeSlip,
        precision: Precision::F64,
        ..tank()
    };
    let mut flow = tank_for(&plant, &channel, tank_params).unwrap();
    let rhythm = ValveRhythm::paper();
    let mut loads = Loads::zeros(plant.body().rod().element_count());
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        plant
            .step_pneumatics(1e-3, 1.0, rhythm.pattern_at(t))
            .unwrap();
        apply_flow_loads(&mut plant, &mut flow, t, &mut loads).unwrap();
        plant.step_body().unwrap();
    }
    let rod = plant.body().rod();
    let twist = rod.integrated_curvature(0.0, rod.length_m()).unwrap()[2];
    let tip_velocity = rod.state().velocities_m_s.last().unwrap()[1];
    (twist, tip_velocity)
}

#[test]
fn a_lopsided_fin_twists_the_body_and_its_mirror_image_twists_it_back() {
    let steps = 250;
    let (lower, v_lower) = twist_after(-0.5, steps);
    let (upper, v_upper) = twist_after(0.5, steps);
    let (even, _) = twist_after(0.0, steps);
    println!("twist after {steps} ms: eps -0.5 {lower:+.6e}, +0.5 {upper:+.6e}, 0 {even:+.3e} rad");
    // the tail swings the same way in all three (the bending is in the horizontal plane)
    assert!(v_lower * v_upper > 0.0);
    // the water pushes back on the lobes against the tail's motion: with the larger lobe below
    // the axis (eps < 0) that force, below the axis, rolls the body against the tail's
    // velocity (r x F with r = -a z, F = -f v): the twist has the opposite sign of v
    assert!(
        lower * v_lower < 0.0,
        "twist {lower} with tail velocity {v_lower}"
    );
    // the mirror image about the horizontal plane: the same twist with the opposite sign, and
    // none for the symmetric fin, to the round-off of sums taken in another order (f64, a
    // few hundred lattice steps)
    assert!(
        (lower + upper).abs() < 1e-9 * lower.abs(),
        "{lower} vs {upper}"
    );
    assert!(even.abs() < 1e-9 * lower.abs(), "symmetric fin: {even}");
}

#[test]
fn the_mast_stands_upstream_of_the_clamp_above_its_height_and_takes_the_streams_drag() {
    let tank_params = Tank3Params {
        mount_m: Some([0.2, 0.15, 0.1]),
        mast_diameter_m: Some(0.02),
        ..Tank3Params::default()
    };
    let mut plant = plant(&tank_params, 0.006);
    let mut flow = tank_in_stream(&plant, &tank(), tank_params, 0.2).unwrap();
    let rhythm = ValveRhythm::paper();
    let mut loads = Loads::zeros(plant.body().rod().element_count());
    let mut drag = Vec::new();
    for k in 0..120 {
        let t = k as f64 * 1e-3;
        plant
            .step_pneumatics(1e-3, 1.0, rhythm.pattern_at(t))
            .unwrap();
        apply_flow_loads(&mut plant, &mut flow, t, &mut loads).unwrap();
        plant.step_body().unwrap();
        let report = flow.last_report().unwrap();
        assert!(report.momentum_balance_error < 1e-10, "step {k}");
        drag.push(match flow.channel_flow().lattice_mut() {
            flowtank_fsi::lbm3d::LatticeMut3::F32(l) => l.obstacle_forces()[0][0],
            flowtank_fsi::lbm3d::LatticeMut3::F64(l) => l.obstacle_forces()[0][0],
        });
    }
    // the mast's axis 1 cm + 2 cells upstream of the clamp at x = 0.2 m: cell 30 at 6 mm
    // (x = 0.183 m) holds the mast above the clamp's height (z = 0.1 m, layer 16) and the
    // stream below it
    let volume = flow.channel_flow().volume();
    let [nx, ny, _] = volume.dims;
    let ux = |i: usize, j: usize, k: usize| volume.velocity_m_s[0][(k * ny + j) * nx + i];
    assert_eq!(ux(30, 25, 20), 0.0, "inside the mast");
    assert_eq!(ux(30, 25, 30), 0.0, "inside the mast, under the surface");
    assert!(ux(30, 25, 12) > 0.1, "below the mast: {}", ux(30, 25, 12));
    assert!(ux(30, 10, 20) > 0.1, "beside the mast: {}", ux(30, 10, 20));
    // the stream pushes the mast downstream once the impulsive start's pressure waves (the
    // first 60 ms: the lattice starts in uniform flow around a mast at rest) have passed
    let late = drag[60..].iter().sum::<f64>() / 60.0;
    assert!(late > 0.0, "mast force along the stream {late}");
    // a mast that does not fit upstream of the clamp is refused by key
    let bad = Tank3Params {
        mount_m: Some([0.02, 0.15, 0.1]),
        mast_diameter_m: Some(0.02),
        ..Tank3Params::default()
    };
    let e = tank_in_stream(&plant, &tank(), bad, 0.2).err().unwrap();
    assert!(e.to_string().contains("mast_diameter_m"), "{e}");
    // nor one that reaches through the far side wall (the tank is 0.3 m across)
    let near_wall = Tank3Params {
        mount_m: Some([0.2, 0.295, 0.1]),
        mast_diameter_m: Some(0.02),
        ..Tank3Params::default()
    };
    let e = tank_in_stream(&plant, &tank(), near_wall, 0.2)
        .err()
        .unwrap();
    assert!(e.to_string().contains("mast_diameter_m"), "{e}");
}
