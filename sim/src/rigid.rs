//! The rigid parts on the mast: the frontal head cuff, an optional sprung carriage, and the
//! mast attachment where the six-axis F/T sensor sits.
//!
//! Frames. The mount frame `M` is the rapier world frame: origin at the F/T sensor's origin on
//! the fixed mast, `x` along the fish from head to tail (downstream), `y` lateral, `z` up.
//! The sensor frame `S` shares the origin and is rotated by `sensor_orientation_rpy_rad`
//! (roll-pitch-yaw, intrinsic X-Y-Z) from `M`.
//!
//! Mechanics. Everything that hangs below the sensor (the cuff, the rigid mast stub down to it
//! and, when enabled, the carriage) moves as one rigid body in a rapier world: fixed when the
//! carriage is disabled, otherwise free to surge (`x`) and sway (`y`) on linear springs with
//! dampers (rapier joint motors, `MotorModel::ForceBased`, which rapier solves implicitly), with
//! heave and all rotations locked. The rod applies a force and couple at the body attachment
//! point of the cuff each step.
//!
//! The F/T reading is computed by Newton-Euler on the hanging subtree, not from rapier's
//! solver impulses (which are an undocumented internal; see docs/rigid-bodies.md §1 and §2, the way
//! MuJoCo's force/torque sensors and Drake's reaction-force port do it): the wrench the
//! subtree exerts on the mast, about the sensor origin,
//!
//! ```text
//! F_mast = F_body + m g - m a
//! T_mast = T_body + r_att x F_body + r_com x (m g - m a)      (rotations locked: no I alpha)
//! ```
//!
//! with `a` the subtree's acceleration over the last step (velocity change / dt).

use rapier3d_f64::glamx::glam::{DQuat, DVec3, EulerRot};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::SimError;

/// The sprung carriage that lets the head surge and sway.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CarriageParams {
    /// Disabled: the head is fixed to the mast (the paper's set-up).
    pub enabled: bool,
    /// Surge (x) spring stiffness [N/m]. Default 200 N/m: 0.1 N of thrust deflects 0.5 mm,
    /// and with the default masses the natural frequency (4.8 Hz) sits well above 1.2 Hz.
    pub surge_stiffness_n_per_m: f64,
    /// Sway (y) spring stiffness [N/m]. Default 200 N/m.
    pub sway_stiffness_n_per_m: f64,
    /// Surge damping [N s/m]. Default 2.5 (damping ratio ~0.2).
    pub surge_damping_n_s_per_m: f64,
    /// Sway damping [N s/m]. Default 2.5.
    pub sway_damping_n_s_per_m: f64,
    /// Moving mass of the carriage, lumped at the cuff's centre of mass [kg]. Default 0.2 kg.
    pub moving_mass_kg: f64,
}

impl Default for CarriageParams {
    fn default() -> Self {
        Self {
            enabled: false,
            surge_stiffness_n_per_m: 200.0,
            sway_stiffness_n_per_m: 200.0,
            surge_damping_n_s_per_m: 2.5,
            sway_damping_n_s_per_m: 2.5,
            moving_mass_kg: 0.2,
        }
    }
}

/// The head cuff, its attachment points and the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RigidMountParams {
    /// Mass of the ABS frontal cuff [kg]. Default 0.02 kg (~20 cm^3 of ABS at 1.04 g/cm^3).
    /// Buoyancy and the mast's own drag belong to the flow model's loads.
    pub cuff_mass_kg: f64,
    /// Cuff centre of mass in the mount frame at rest [m]. Default 15 cm below the sensor.
    pub cuff_com_m: [f64; 3],
    /// Where the rod's base is attached to the cuff, mount frame at rest [m]. Default 2 cm
    /// behind the cuff's centre of mass.
    pub body_attachment_m: [f64; 3],
    /// Orientation of the sensor frame relative to the mount frame, roll-pitch-yaw [rad].
    pub sensor_orientation_rpy_rad: [f64; 3],
    /// Gravity in the mount frame [m/s^2].
    pub gravity_m_s2: [f64; 3],
    /// The optional carriage.
    pub carriage: CarriageParams,
}

impl Default for RigidMountParams {
    fn default() -> Self {
        Self {
            cuff_mass_kg: 0.02,
            cuff_com_m: [0.0, 0.0, -0.15],
            body_attachment_m: [0.02, 0.0, -0.15],
            sensor_orientation_rpy_rad: [0.0; 3],
            gravity_m_s2: [0.0, 0.0, -9.81],
            carriage: CarriageParams::default(),
        }
    }
}

fn check(name: &str, value: f64, ok: bool, expected: &str) -> Result<(), SimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::invalid(name, value, expected))
    }
}

impl RigidMountParams {
    /// Checks every field (`rigid.<field>`).
    pub fn validate(&self) -> Result<(), SimError> {
        check(
            "rigid.cuff_mass_kg",
            self.cuff_mass_kg,
            self.cuff_mass_kg > 0.0,
            "> 0 kg",
        )?;
        for (field, v) in [
            ("cuff_com_m", self.cuff_com_m),
            ("body_attachment_m", self.body_attachment_m),
            (
                "sensor_orientation_rpy_rad",
                self.sensor_orientation_rpy_rad,
            ),
            ("gravity_m_s2", self.gravity_m_s2),
        ] {
            for x in v {
                check(&format!("rigid.{field}"), x, true, "finite")?;
            }
        }
        let c = &self.carriage;
        for (field, v) in [
            ("surge_stiffness_n_per_m", c.surge_stiffness_n_per_m),
            ("sway_stiffness_n_per_m", c.sway_stiffness_n_per_m),
        ] {
            check(&format!("rigid.carriage.{field}"), v, v > 0.0, "> 0 N/m")?;
        }
        for (field, v) in [
            ("surge_damping_n_s_per_m", c.surge_damping_n_s_per_m),
            ("sway_damping_n_s_per_m", c.sway_damping_n_s_per_m),
        ] {
            check(
                &format!("rigid.carriage.{field}"),
                v,
                v >= 0.0,
                ">= 0 N s/m",
            )?;
        }
        check(
            "rigid.carriage.moving_mass_kg",
            c.moving_mass_kg,
            c.moving_mass_kg >= 0.0,
            ">= 0 kg",
        )
    }
}

/// A force and a couple [N], [N m].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Wrench {
    pub force_n: [f64; 3],
    pub torque_n_m: [f64; 3],
}

/// Where the head is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeadPose {
    /// Body attachment point in the mount frame [m].
    pub attachment_position_m: [f64; 3],
    /// Orientation of the cuff (quaternion x, y, z, w).
    pub rotation_xyzw: [f64; 4],
    /// Velocity of the cuff [m/s].
    pub linear_velocity_m_s: [f64; 3],
    /// Angular velocity of the cuff [rad/s].
    pub angular_velocity_rad_s: [f64; 3],
}

fn vec3(v: [f64; 3]) -> DVec3 {
    DVec3::new(v[0], v[1], v[2])
}

fn array(v: DVec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The cuff (+ carriage) in its rapier world.
pub struct RigidMount {
    params: RigidMountParams,
    world: PhysicsWorld,
    head: RigidBodyHandle,
    /// Moving mass below the sensor [kg].
    subtree_mass_kg: f64,
    /// Attachment point relative to the centre of mass (body frame) [m].
    attachment_from_com_m: DVec3,
    sensor_rotation: DQuat,
    body_force_n: DVec3,
    body_torque_n_m: DVec3,
    acceleration_m_s2: DVec3,
    time_s: f64,
}

impl std::fmt::Debug for RigidMount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RigidMount")
            .field("params", &self.params)
            .field("time_s", &self.time_s)
            .field("head_pose", &self.head_pose())
            .finish_non_exhaustive()
    }
}

impl RigidMount {
    /// Builds the world: a fixed mast body at the sensor origin and the head body, fixed or on
    /// the sprung carriage.
    pub fn new(params: RigidMountParams) -> Result<Self, SimError> {
        params.validate()?;
        let mut world = PhysicsWorld::new();
        world.gravity = vec3(params.gravity_m_s2);
        let com = vec3(params.cuff_com_m);
        let carriage = params.carriage;
        let subtree_mass_kg = if carriage.enabled {
            params.cuff_mass_kg + carriage.moving_mass_kg
        } else {
            params.cuff_mass_kg
        };
        // Rotations are locked, so the inertia only needs to be positive.
        let inertia = DVec3::splat(1e-6);
        let head_body = if carriage.enabled {
            RigidBodyBuilder::dynamic()
                .translation(com)
                .enabled_translations(true, true, false)
                .lock_rotations()
                .additional_mass_properties(MassProperties::new(
                    DVec3::ZERO,
                    subtree_mass_kg,
                    inertia,
                ))
                .can_sleep(false)
        } else {
            RigidBodyBuilder::fixed().translation(com)
        };
        let head = world.bodies.insert(head_body);
        if carriage.enabled {
            let mast = world.bodies.insert(RigidBodyBuilder::fixed());
            let springs = GenericJointBuilder::new(JointAxesMask::empty())
                .local_anchor1(com)
                .local_anchor2(DVec3::ZERO)
                .motor_model(JointAxis::LinX, MotorModel::ForceBased)
                .motor_model(JointAxis::LinY, MotorModel::ForceBased)
                .motor_position(
                    JointAxis::LinX,
                    0.0,
                    carriage.surge_stiffness_n_per_m,
                    carriage.surge_damping_n_s_per_m,
                )
                .motor_position(
                    JointAxis::LinY,
                    0.0,
                    carriage.sway_stiffness_n_per_m,
                    carriage.sway_damping_n_s_per_m,
                )
                .build();
            world.impulse_joints.insert(mast, head, springs, true);
        }
        let [roll, pitch, yaw] = params.sensor_orientation_rpy_rad;
        Ok(Self {
            params,
            world,
            head,
            subtree_mass_kg,
            attachment_from_com_m: vec3(params.body_attachment_m) - com,
            sensor_rotation: DQuat::from_euler(EulerRot::XYZ, roll, pitch, yaw),
            body_force_n: DVec3::ZERO,
            body_torque_n_m: DVec3::ZERO,
            acceleration_m_s2: DVec3::ZERO,
            time_s: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RigidMountParams {
        &self.params
    }

    /// Simulated time [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Sets the force [N] and couple [N m] that the body applies to the cuff at the body
    /// attachment point, in the mount frame; held until the next call.
    pub fn apply_body_wrench(
        &mut self,
        force_n: [f64; 3],
        torque_n_m: [f64; 3],
    ) -> Result<(), SimError> {
        if !(force_n.iter().chain(&torque_n_m).all(|x| x.is_finite())) {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                cause: format!(
                    "non-finite body wrench {force_n:?} N, {torque_n_m:?} N m on the cuff"
                ),
            });
        }
        self.body_force_n = vec3(force_n);
        self.body_torque_n_m = vec3(torque_n_m);
        Ok(())
    }

    /// Advances the rapier world by `dt_s` under gravity, the springs and the body wrench.
    pub fn step(&mut self, dt_s: f64) -> Result<(), SimError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(SimError::invalid("rigid.dt_s", dt_s, "finite and > 0 s"));
        }
        let (force, torque) = (self.body_force_n, self.body_torque_n_m);
        let attachment_local = self.attachment_from_com_m;
        let Some(body) = self.world.bodies.get_mut(self.head) else {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                cause: "the head cuff left the rapier world".to_owned(),
            });
        };
        let v0 = body.linvel();
        if body.is_dynamic() {
            body.reset_forces(true);
            body.reset_torques(true);
            let point = body.position().transform_point(attachment_local);
            body.add_force_at_point(force, point, true);
            body.add_torque(torque, true);
        }
        self.world.integration_parameters.dt = dt_s;
        self.world.step();
        let v1 = self
            .world
            .bodies
            .get(self.head)
            .map_or(DVec3::ZERO, |b| b.linvel());
        self.acceleration_m_s2 = (v1 - v0) / dt_s;
        self.time_s += dt_s;
        let pose = self.head_pose();
        if !pose
            .attachment_position_m
            .iter()
            .chain(&pose.linear_velocity_m_s)
            .all(|x| x.is_finite())
        {
            return Err(SimError::Diverged {
                time_s: self.time_s,
                cause: "non-finite head cuff state".to_owned(),
            });
        }
        Ok(())
    }

    /// Pose and velocity of the cuff.
    pub fn head_pose(&self) -> HeadPose {
        match self.world.bodies.get(self.head) {
            Some(b) => {
                let pose = b.position();
                let q = pose.rotation;
                HeadPose {
                    attachment_position_m: array(pose.transform_point(self.attachment_from_com_m)),
                    rotation_xyzw: [q.x, q.y, q.z, q.w],
                    linear_velocity_m_s: array(b.linvel()),
                    angular_velocity_rad_s: array(b.angvel()),
                }
            }
            None => HeadPose {
                attachment_position_m: self.params.body_attachment_m,
                rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
                linear_velocity_m_s: [0.0; 3],
                angular_velocity_rad_s: [0.0; 3],
            },
        }
    }

    /// Displacement of the cuff from its rest position [m] (zero without the carriage).
    pub fn head_displacement_m(&self) -> [f64; 3] {
        let pose = self.head_pose();
        array(vec3(pose.attachment_position_m) - vec3(self.params.body_attachment_m))
    }

    /// `force_n`, `torque_n_m` given in the sensor frame `S` (a reading of the F/T sensor),
    /// expressed in the mount frame `M`: the inverse of the rotation [`Self::mast_wrench`]
    /// applies. Both frames share the origin, so the torque stays about the sensor origin.
    pub fn sensor_to_mount_frame(&self, force_n: [f64; 3], torque_n_m: [f64; 3]) -> Wrench {
        Wrench {
            force_n: array(self.sensor_rotation * vec3(force_n)),
            torque_n_m: array(self.sensor_rotation * vec3(torque_n_m)),
        }
    }

    /// The wrench the hanging subtree (cuff + carriage) exerts on the mast, about the sensor
    /// origin, in the sensor frame: what the F/T sensor measures (before its own sampling).
    pub fn mast_wrench(&self) -> Wrench {
        let (com, attachment) = match self.world.bodies.get(self.head) {
            Some(b) => {
                let pose = b.position();
                (
                    pose.translation,
                    pose.transform_point(self.attachment_from_com_m),
                )
            }
            None => (
                vec3(self.params.cuff_com_m),
                vec3(self.params.body_attachment_m),
            ),
        };
        let gravity = vec3(self.params.gravity_m_s2);
        let inertial = self.subtree_mass_kg * (gravity - self.acceleration_m_s2);
        let force = self.body_force_n + inertial;
        let torque =
            self.body_torque_n_m + attachment.cross(self.body_force_n) + com.cross(inertial);
        let to_sensor = self.sensor_rotation.inverse();
        Wrench {
            force_n: array(to_sensor * force),
            torque_n_m: array(to_sensor * torque),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn fixed_mount_reports_force_plus_weight_and_r_cross_f() {
        let params = RigidMountParams {
            cuff_mass_kg: 0.02,
            cuff_com_m: [0.01, 0.0, -0.15],
            body_attachment_m: [0.02, 0.0, -0.15],
            ..RigidMountParams::default()
        };
        let mut m = RigidMount::new(params).expect("valid");
        m.apply_body_wrench([0.0, 0.1, 0.0], [0.0, 0.0, 1e-3])
            .expect("finite");
        m.step(1e-3).expect("step");
        let w = m.mast_wrench();
        // F = (0, 0.1, 0) + 0.02 (0, 0, -9.81) = (0, 0.1, -0.1962).
        assert!(close(w.force_n, [0.0, 0.1, -0.1962], 1e-12), "{w:?}");
        // r_att x F = (0.02, 0, -0.15) x (0, 0.1, 0) = (0.015, 0, 0.002);
        // r_com x m g = (0.01, 0, -0.15) x (0, 0, -0.1962) = (0, 0.001962, 0); plus (0, 0, 1e-3).
        assert!(
            close(w.torque_n_m, [0.015, 0.001962, 0.003], 1e-12),
            "{w:?}"
        );
        assert!(close(m.head_displacement_m(), [0.0; 3], 0.0));
    }

    #[test]
    fn rotated_sensor_frame_expresses_the_wrench_in_its_own_axes() {
        let params = RigidMountParams {
            sensor_orientation_rpy_rad: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            gravity_m_s2: [0.0; 3],
            ..RigidMountParams::default()
        };
        let mut m = RigidMount::new(params).expect("valid");
        m.apply_body_wrench([1.0, 0.0, 0.0], [0.0; 3])
            .expect("finite");
        m.step(1e-3).expect("step");
        // Sensor x = mount y, sensor y = -mount x: a mount +x force reads as sensor -y.
        let w = m.mast_wrench();
        assert!(close(w.force_n, [0.0, -1.0, 0.0], 1e-12), "{w:?}");
        // and rotating the reading back gives the mount-frame force
        let back = m.sensor_to_mount_frame(w.force_n, w.torque_n_m);
        assert!(close(back.force_n, [1.0, 0.0, 0.0], 1e-12), "{back:?}");
    }

    #[test]
    fn carriage_deflects_by_force_over_stiffness_and_transmits_the_load() {
        let params = RigidMountParams {
            carriage: CarriageParams {
                enabled: true,
                surge_stiffness_n_per_m: 200.0,
                sway_stiffness_n_per_m: 400.0,
                ..CarriageParams::default()
            },
            ..RigidMountParams::default()
        };
        let mut m = RigidMount::new(params).expect("valid");
        m.apply_body_wrench([0.1, -0.05, 0.0], [0.0; 3])
            .expect("finite");
        for _ in 0..4000 {
            m.step(1e-3).expect("step");
        }
        let d = m.head_displacement_m();
        assert!((d[0] - 0.1 / 200.0).abs() < 1e-3 * 0.1 / 200.0, "{d:?}");
        assert!((d[1] + 0.05 / 400.0).abs() < 1e-3 * 0.05 / 400.0, "{d:?}");
        assert!(d[2].abs() < 1e-12);
        let w = m.mast_wrench();
        let weight = 0.22 * 9.81;
        assert!(close(w.force_n, [0.1, -0.05, -weight], 1e-6), "{w:?}");
    }
}
