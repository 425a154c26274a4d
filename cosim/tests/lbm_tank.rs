//! The fish in the lattice-Boltzmann tank (issue 7): short trials on the CPU path, with and
//! without the added-mass stabilisation of the explicit coupling.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common;

use flowtank_cosim::{NoObserver, Trial, TrialError, TrialOutcome, WarmupParams};
use flowtank_fsi::Water;
use flowtank_fsi::coupling::{LbmTank, TankParams};
use flowtank_fsi::lbm::{ChannelFlowParams, Placement, Precision};
use flowtank_sim::plant::{FishPlant, FishPlantParams};
use std::time::Instant;

/// A 0.8 x 0.4 m section at 4 mm cells (200 x 100), the head 0.2 m behind the inlet.
fn small_tank() -> ChannelFlowParams {
    ChannelFlowParams {
        length_m: 0.8,
        width_m: 0.4,
        cells_across: 100,
        sponge_m: [0.03, 0.1],
        ..ChannelFlowParams::default()
    }
}

fn trial(speed_m_s: f64, stabilised: bool) -> Result<TrialOutcome, TrialError> {
    let controller = common::paper_controller("paper-pid-lrles");
    let tank_params = TankParams {
        mount_m: Some([0.2, 0.2]),
        added_mass_stabilisation: stabilised,
        ..TankParams::default()
    };
    let mut params = FishPlantParams::default();
    params.body.time_step_s = 1e-3;
    params.body.hydrodynamic_added_mass = stabilised;
    params.body.hydrodynamic_added_mass_factor = tank_params.added_mass_factor;
    let plant = FishPlant::new(&params).unwrap();
    let tank = LbmTank::new(
        &Placement::Cpu(Precision::F32),
        &small_tank(),
        tank_params,
        speed_m_s,
        Water::default(),
        params.body.time_step_s,
    )
    .unwrap();
    assert_eq!(tank.lattice_steps_per_body_step(), 2);
    let mut t = Trial {
        controller,
        plant,
        flow: Box::new(tank),
        warmup: WarmupParams {
            min_s: 0.5,
            max_s: 1.0,
            ..WarmupParams::default()
        },
        closed_loop_s: 1.0,
        command_replay: None,
    };
    t.run(&mut NoObserver)
}

#[test]
fn the_stabilised_coupling_flaps_the_fish_in_the_flow() {
    let start = Instant::now();
    let out = trial(0.136, true).unwrap();
    let peak = out
        .record
        .bending_angle_rad
        .iter()
        .fold(0.0f64, |a, b| a.max(b.abs()));
    println!(
        "warm-up {:.2} s, peak bending angle {peak:.3} rad, wall {:.1} s",
        out.warmup_s,
        start.elapsed().as_secs_f64()
    );
    assert!(out.completed);
    assert_eq!(out.record.time_s.len(), 1000);
    // the chambers bend the body to the envelope's order (0.6 rad offset, 0.15 amplitude)
    assert!((0.2..1.5).contains(&peak), "peak bending angle {peak} rad");
}

#[test]
fn without_the_stabilisation_the_light_body_diverges_with_a_named_cause() {
    // the fish is ~36 times heavier in water than in air: the staggered coupling of its bare
    // mass amplifies the lattice's reaction (measured: diverges within ~20 ms)
    match trial(0.0, false) {
        Err(TrialError::Diverged { time_s, cause, .. }) => {
            println!("diverged at {time_s} s: {cause}");
            assert!(time_s < 0.5, "diverged only at {time_s} s");
        }
        other => panic!("expected the unstabilised coupling to diverge, got {other:?}"),
    }
}
