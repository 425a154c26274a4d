//! The fish as one plant block of the co-simulation (Drake's "plant"): regulator command and
//! valve pattern in; bend-sensor sample, F/T reading and the body's state out.
//!
//! One plant step of the body's time step, in this order:
//! 1. the pneumatics advance under the command and valves held over the step;
//! 2. the chambers' net moment becomes the active moment of the active section;
//! 3. the rod advances under that moment, gravity, buoyancy and the hydrodynamic loads that the
//!    flow model wrote into `body_mut().rod_mut().loads_mut()` before the step;
//! 4. the rod's load on the clamp is applied to the head cuff on the mast (rapier), the cuff
//!    advances, and the F/T sensor reads the transmitted wrench;
//! 5. the bend sensor samples the angle between the tangents at the front and tail cuffs.

use flowtank_controller::block::SensorSample;
use flowtank_controller::valves::ValvePattern;
use serde::{Deserialize, Serialize};

use crate::SimError;
use crate::fish::{FIN, FishBody, FishBodyParams};
use crate::pneumatics::{PneumaticParams, PneumaticSystem, Side};
use crate::rigid::{RigidMount, RigidMountParams, Wrench};
use crate::sensor::{
    BendSensor, BendSensorParams, ForceTorqueSensor, ForceTorqueSensorParams, WrenchSample,
};

/// Everything that defines the plant (a scenario's `[body]`, `[pneumatics]`, `[sensors]` and
/// `[mount]` tables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct FishPlantParams {
    pub body: FishBodyParams,
    pub pneumatics: PneumaticParams,
    pub bend_sensor: BendSensorParams,
    pub force_torque_sensor: ForceTorqueSensorParams,
    pub mount: RigidMountParams,
}

/// What the plant shows after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutputs {
    /// Time at the end of the step [s].
    pub time_s: f64,
    /// The bend sensor's held sample (what the controller reads).
    pub bend_sample: SensorSample,
    /// The true bending angle over the sensor's span [rad].
    pub true_bending_angle_rad: f64,
    /// The F/T sensor's held reading.
    pub wrench: WrenchSample,
    /// Chamber gauge pressures [Pa] (left, right).
    pub chamber_gauge_pa: [f64; 2],
    /// Supply tank gauge pressure [Pa].
    pub tank_gauge_pa: f64,
    /// Net active moment of the chambers [N m].
    pub active_moment_n_m: f64,
    /// Newton iterations of the rod step.
    pub newton_iterations: usize,
}

/// Body, pneumatics, sensors and mount.
#[derive(Debug)]
pub struct FishPlant {
    body: FishBody,
    pneumatics: PneumaticSystem,
    bend_sensor: BendSensor,
    force_torque: ForceTorqueSensor,
    mount: RigidMount,
    node_heights_m: Vec<f64>,
    outputs: PlantOutputs,
    /// Integral of the chamber moment since the last body step [N m s], and its span [s].
    moment_impulse_n_m_s: f64,
    moment_span_s: f64,
}

impl FishPlant {
    /// Assembles the plant at rest (straight body, chambers at atmosphere).
    pub fn new(params: &FishPlantParams) -> Result<Self, SimError> {
        let body = FishBody::new(params.body.clone())?;
        let pneumatics = PneumaticSystem::new(params.pneumatics)?;
        let mut bend_sensor = BendSensor::new(params.bend_sensor)?;
        let mut force_torque = ForceTorqueSensor::new(params.force_torque_sensor)?;
        let mount = RigidMount::new(params.mount)?;
        let fin_start = body
            .rod()
            .segment_span_m(FIN)
            .map_or(f64::INFINITY, |(s0, _)| s0);
        let width = params.body.foil_width_m();
        // the fin's strips: its height, or with a planform the strip whose added mass the
        // body carries for it
        let fin_strip_height_m = params.body.fin_entrained_water().strip_height_m;
        let node_heights_m = (0..=body.rod().element_count())
            .map(|i| {
                if body.rod().node_arc_length_m(i) > fin_start + 1e-12 {
                    fin_strip_height_m
                } else {
                    width
                }
            })
            .collect();
        let bend_sample = bend_sensor.update(0.0, body.bend_sensor_angle_rad()?)?;
        let wrench = force_torque.update(
            0.0,
            mount.mast_wrench().force_n,
            mount.mast_wrench().torque_n_m,
        )?;
        let outputs = PlantOutputs {
            time_s: 0.0,
            bend_sample,
            true_bending_angle_rad: body.bend_sensor_angle_rad()?,
            wrench,
            chamber_gauge_pa: [0.0; 2],
            tank_gauge_pa: pneumatics.tank_gauge_pa(),
            active_moment_n_m: 0.0,
            newton_iterations: 0,
        };
        Ok(Self {
            body,
            pneumatics,
            bend_sensor,
            force_torque,
            mount,
            node_heights_m,
            outputs,
            moment_impulse_n_m_s: 0.0,
            moment_span_s: 0.0,
        })
    }

    /// The body (rod state, sensor span).
    pub fn body(&self) -> &FishBody {
        &self.body
    }

    /// The body, for the flow model to write its loads before a step.
    pub fn body_mut(&mut self) -> &mut FishBody {
        &mut self.body
    }

    /// The pneumatic system.
    pub fn pneumatics(&self) -> &PneumaticSystem {
        &self.pneumatics
    }

    /// Local body height (z span) at each rod node [m]: the foil width along the cuffs and the
    /// active section, the fin height along the fin (what the flow model's strips see).
    pub fn node_heights_m(&self) -> &[f64] {
        &self.node_heights_m
    }

    /// The body's time step [s].
    pub fn time_step_s(&self) -> f64 {
        self.body.params().time_step_s
    }

    /// Outputs after the last step.
    pub fn outputs(&self) -> PlantOutputs {
        self.outputs
    }

    /// The F/T sensor's held reading ([`PlantOutputs::wrench`], sensor frame) expressed in the
    /// mount frame (`x` downstream, `y` lateral, `z` up; torque about the sensor origin): the
    /// axes in which thrust and the pitch and yaw torques are defined.
    pub fn held_wrench_in_mount_frame(&self) -> Wrench {
        let w = self.outputs.wrench;
        self.mount.sensor_to_mount_frame(w.force_n, w.torque_n_m)
    }

    /// Advances the pneumatics by `dt_s` under the held `command` (regulator units) and
    /// `valves`, accumulating the chambers' moment for the next body step.
    pub fn step_pneumatics(
        &mut self,
        dt_s: f64,
        command: f64,
        valves: ValvePattern,
    ) -> Result<(), SimError> {
        self.pneumatics.step(dt_s, command, valves)?;
        let moment = self.pneumatics.active_moment_n_m();
        self.moment_impulse_n_m_s += moment * dt_s;
        self.moment_span_s += dt_s;
        self.outputs.chamber_gauge_pa = [
            self.pneumatics.chamber_gauge_pa(Side::Left),
            self.pneumatics.chamber_gauge_pa(Side::Right),
        ];
        self.outputs.tank_gauge_pa = self.pneumatics.tank_gauge_pa();
        self.outputs.active_moment_n_m = moment;
        Ok(())
    }

    /// Advances the rod by its time step under the mean chamber moment since the last body
    /// step (so a body step spanning several pneumatic steps sees the moment's average, and
    /// no impulse is lost), then the mount and the sensors.
    pub fn step_body(&mut self) -> Result<PlantOutputs, SimError> {
        let dt = self.time_step_s();
        let moment = if self.moment_span_s > 0.0 {
            self.moment_impulse_n_m_s / self.moment_span_s
        } else {
            self.pneumatics.active_moment_n_m()
        };
        self.moment_impulse_n_m_s = 0.0;
        self.moment_span_s = 0.0;
        self.body.set_active_moment(moment)?;
        self.body.step()?;
        let time_s = self.body.rod().time_s();
        let load = self.body.rod().mast_load();
        self.mount
            .apply_body_wrench(load.force_n, load.moment_n_m)?;
        self.mount.step(dt)?;
        let mast = self.mount.mast_wrench();
        let wrench = self
            .force_torque
            .update(time_s, mast.force_n, mast.torque_n_m)?;
        let angle = self.body.bend_sensor_angle_rad()?;
        let bend_sample = self.bend_sensor.update(time_s, angle)?;
        self.outputs.time_s = time_s;
        self.outputs.bend_sample = bend_sample;
        self.outputs.true_bending_angle_rad = angle;
        self.outputs.wrench = wrench;
        self.outputs.newton_iterations = self.body.rod().last_newton_iterations();
        Ok(self.outputs)
    }

    /// One body step with the pneumatics stepped alongside at the same step.
    pub fn step(&mut self, command: f64, valves: ValvePattern) -> Result<PlantOutputs, SimError> {
        self.step_pneumatics(self.time_step_s(), command, valves)?;
        self.step_body()
    }
}
