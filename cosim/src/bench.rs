//! Speed benchmark of the body (`flowtank bench body`): the plant stepped by the loop's
//! schedule in the reduced-order flow, without a controller.

use std::time::Instant;

use flowtank_controller::valves::ValveRhythm;
use serde::{Deserialize, Serialize};

use crate::schedule::PlantSchedule;
use flowtank_fsi::Water;
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_sim::SimError;
use flowtank_sim::plant::{FishPlant, FishPlantParams};

/// Result of [`bench_body`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyBenchResult {
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
    pub steps_per_s: f64,
    pub dt_s: f64,
    pub elements: usize,
    /// Mean Newton iterations per rod step.
    pub newton_iterations_per_step: f64,
    /// Peak |bending angle| over the sensor span [rad].
    pub peak_bending_angle_rad: f64,
    /// Peak chamber gauge pressure [Pa].
    pub peak_chamber_gauge_pa: f64,
    pub sim_seconds: f64,
    pub wall_seconds: f64,
}

/// Regulator command of the benchmark (fraction of full scale).
pub const BENCH_COMMAND: f64 = 0.8;

/// The paper's plant (default [`FishPlantParams`]: 50 elements, the paper's stiffness, clamped,
/// gravity and buoyancy, Kelvin-Voigt damping, both chambers) with the valves cycling at
/// 1.2 Hz (duty 0.55, 5 % co-contraction) under a constant regulator command, in still water
/// (the reduced-order flow, whose strip added mass the body carries: in air the calibrated
/// chamber moment folds the free body far beyond its working range), one thread, timed with
/// `Instant`. The flow model's share of the time is a few percent.
pub fn bench_body(sim_seconds: f64) -> Result<BodyBenchResult, SimError> {
    if !(sim_seconds.is_finite() && sim_seconds > 0.0) {
        return Err(SimError::invalid("sim_seconds", sim_seconds, "> 0 s"));
    }
    let mut params = FishPlantParams::default();
    params.body.hydrodynamic_added_mass = true;
    let mut plant = FishPlant::new(&params)?;
    let rom = RomParams {
        added_mass_in_body: true,
        ..RomParams::default()
    };
    let mut flow = ReducedOrderFlow::new(rom, Water::default(), 0.0, 0)
        .map_err(|e| SimError::invalid("bench flow", 0.0, &e.to_string()))?;
    // The controller's 1 kHz pattern: the valves are read every millisecond.
    let control_dt = 1e-3;
    let mut schedule = PlantSchedule::new(control_dt, &plant)
        .map_err(|e| SimError::invalid("body.time_step_s", plant.time_step_s(), &e.to_string()))?;
    let rhythm = ValveRhythm::paper();
    let dt = plant.time_step_s();
    let ticks = (sim_seconds / control_dt).ceil() as usize;
    let (mut iterations, mut body_steps, mut peak_angle, mut peak_pressure) =
        (0usize, 0usize, 0.0f64, 0.0f64);
    let mut last_body_time = 0.0;
    let start = Instant::now();
    for k in 0..ticks {
        let t = k as f64 * control_dt;
        schedule
            .advance_tick(&mut plant, &mut flow, BENCH_COMMAND, rhythm.pattern_at(t))
            .map_err(|(time_s, cause)| SimError::Diverged { time_s, cause })?;
        let out = plant.outputs();
        if out.time_s > last_body_time {
            last_body_time = out.time_s;
            body_steps += 1;
            iterations += out.newton_iterations;
        }
        peak_angle = peak_angle.max(out.true_bending_angle_rad.abs());
        peak_pressure = peak_pressure
            .max(out.chamber_gauge_pa[0])
            .max(out.chamber_gauge_pa[1]);
    }
    let wall = start.elapsed().as_secs_f64().max(1e-9);
    let simulated = ticks as f64 * control_dt;
    Ok(BodyBenchResult {
        realtime_factor: simulated / wall,
        steps_per_s: body_steps as f64 / wall,
        dt_s: dt,
        elements: plant.body().rod().element_count(),
        newton_iterations_per_step: iterations as f64 / body_steps.max(1) as f64,
        peak_bending_angle_rad: peak_angle,
        peak_chamber_gauge_pa: peak_pressure,
        sim_seconds: simulated,
        wall_seconds: wall,
    })
}
