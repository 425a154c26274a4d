//! Speed benchmark of the body (`flowtank bench body`).

use std::time::Instant;

use flowtank_controller::valves::ValveRhythm;
use serde::{Deserialize, Serialize};

use crate::SimError;
use crate::plant::{FishPlant, FishPlantParams};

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
pub const BENCH_COMMAND: f64 = 0.6;

/// The paper's plant (default [`FishPlantParams`]: 50 elements, the paper's stiffness, clamped,
/// gravity and buoyancy, Kelvin-Voigt damping, both chambers) with the valves cycling at
/// 1.2 Hz (duty 0.55, 5 % co-contraction) under a constant regulator command, no flow model,
/// one thread, timed with `Instant`.
pub fn bench_body(sim_seconds: f64) -> Result<BodyBenchResult, SimError> {
    if !(sim_seconds.is_finite() && sim_seconds > 0.0) {
        return Err(SimError::invalid("sim_seconds", sim_seconds, "> 0 s"));
    }
    let mut plant = FishPlant::new(&FishPlantParams::default())?;
    let rhythm = ValveRhythm::paper();
    let dt = plant.time_step_s();
    let steps = (sim_seconds / dt).ceil() as usize;
    let (mut iterations, mut peak_angle, mut peak_pressure) = (0usize, 0.0f64, 0.0f64);
    let start = Instant::now();
    for k in 0..steps {
        let out = plant.step(BENCH_COMMAND, rhythm.pattern_at(k as f64 * dt))?;
        iterations += out.newton_iterations;
        peak_angle = peak_angle.max(out.true_bending_angle_rad.abs());
        peak_pressure = peak_pressure
            .max(out.chamber_gauge_pa[0])
            .max(out.chamber_gauge_pa[1]);
    }
    let wall = start.elapsed().as_secs_f64().max(1e-9);
    let simulated = steps as f64 * dt;
    Ok(BodyBenchResult {
        realtime_factor: simulated / wall,
        steps_per_s: steps as f64 / wall,
        dt_s: dt,
        elements: plant.body().rod().element_count(),
        newton_iterations_per_step: iterations as f64 / steps.max(1) as f64,
        peak_bending_angle_rad: peak_angle,
        peak_chamber_gauge_pa: peak_pressure,
        sim_seconds: simulated,
        wall_seconds: wall,
    })
}
