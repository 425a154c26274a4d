//! How the plant's blocks are stepped inside one control tick.
//!
//! The pneumatics always step at min(dt_b, dt_c) so that the valve pattern of every tick is
//! honoured at the controller's resolution. The rod (with the mount and the sensors) steps at
//! its own dt_b: n times per tick when dt_c = n dt_b, or once every m ticks when dt_b = m dt_c,
//! under the mean chamber moment since its last step. The flow model is evaluated at the start
//! of every rod step.

use crate::error::TrialError;
use flowtank_controller::valves::ValvePattern;
use flowtank_fsi::FlowModel;
use flowtank_fsi::profile::{self, Part};
use flowtank_seam::{BodyView, ElementFrame, Loads};
use flowtank_sim::plant::FishPlant;
use flowtank_sim::rod::math::mat_vec;
use flowtank_sim::rod::model::column;

/// The fixed multi-rate pattern of a trial.
#[derive(Debug, Clone)]
pub struct PlantSchedule {
    pneumatic_dt_s: f64,
    pneumatic_steps_per_tick: usize,
    pneumatic_steps_per_body_step: usize,
    since_body_step: usize,
    /// Scratch loads the flow model fills before each body step.
    loads: Loads,
}

fn integer_ratio(a: f64, b: f64) -> Option<usize> {
    let r = a / b;
    let n = r.round();
    (n >= 1.0 && (r - n).abs() <= 1e-9 * r).then_some(n as usize)
}

impl PlantSchedule {
    /// For control period `dt_c` and the plant's body step; one of them must be an integer
    /// multiple of the other.
    pub fn new(control_dt_s: f64, plant: &FishPlant) -> Result<Self, TrialError> {
        let body_dt_s = plant.time_step_s();
        let (pneumatic_dt_s, per_tick, per_body) = if body_dt_s <= control_dt_s {
            match integer_ratio(control_dt_s, body_dt_s) {
                Some(n) => (body_dt_s, n, 1),
                None => return Err(ratio_error(control_dt_s, body_dt_s)),
            }
        } else {
            match integer_ratio(body_dt_s, control_dt_s) {
                Some(m) => (control_dt_s, 1, m),
                None => return Err(ratio_error(control_dt_s, body_dt_s)),
            }
        };
        Ok(Self {
            pneumatic_dt_s,
            pneumatic_steps_per_tick: per_tick,
            pneumatic_steps_per_body_step: per_body,
            since_body_step: 0,
            loads: Loads::zeros(plant.body().rod().element_count()),
        })
    }

    /// Advances the plant through one control tick under the held command and valves.
    pub fn advance_tick(
        &mut self,
        plant: &mut FishPlant,
        flow: &mut dyn FlowModel,
        command: f64,
        valves: ValvePattern,
    ) -> Result<(), (f64, String)> {
        for _ in 0..self.pneumatic_steps_per_tick {
            let t = plant.pneumatics().time_s();
            {
                let _t = profile::span(Part::Pneumatics);
                plant
                    .step_pneumatics(self.pneumatic_dt_s, command, valves)
                    .map_err(|e| (t, e.to_string()))?;
            }
            self.since_body_step += 1;
            if self.since_body_step == self.pneumatic_steps_per_body_step {
                self.since_body_step = 0;
                let t_body = plant.body().rod().time_s();
                apply_flow_loads(plant, flow, t_body, &mut self.loads)
                    .map_err(|e| (t_body, e.to_string()))?;
                let _t = profile::span(Part::RodStep);
                plant.step_body().map_err(|e| (t_body, e.to_string()))?;
            }
        }
        Ok(())
    }
}

fn ratio_error(control_dt_s: f64, body_dt_s: f64) -> TrialError {
    TrialError::Setup(format!(
        "the body step body.time_step_s = {body_dt_s} s and the control period {control_dt_s} s must be integer multiples of one another"
    ))
}

/// The flow model reads the body's midline and writes its loads (force per node, couple per
/// element) into the rod's loads (`loads` is scratch space of the rod's size).
///
/// # Errors
/// The flow model's error.
pub fn apply_flow_loads(
    plant: &mut FishPlant,
    flow: &mut dyn FlowModel,
    time_s: f64,
    loads: &mut Loads,
) -> Result<(), flowtank_fsi::FlowError> {
    {
        let state = plant.body().rod().state();
        // the elements' directors and spin in world components (the rod keeps the spin in
        // the material frame, Gazzola et al. 2018 eq. 2.5): a 3D tank moves its surface with
        // them
        let frames: Vec<ElementFrame> = state
            .orientations
            .iter()
            .zip(&state.angular_velocities_rad_s)
            .map(|(q, w)| {
                let m = q.to_matrix();
                ElementFrame {
                    directors: [column(&m, 0), column(&m, 1), column(&m, 2)],
                    angular_velocity_rad_s: mat_vec(&m, *w),
                }
            })
            .collect();
        let view = BodyView {
            time_s,
            positions_m: &state.positions_m,
            velocities_m_s: &state.velocities_m_s,
            heights_m: plant.node_heights_m(),
            frames: Some(&frames),
        };
        flow.compute_loads(&view, loads)?;
    }
    plant.body_mut().rod_mut().loads_mut().copy_from(loads);
    Ok(())
}
