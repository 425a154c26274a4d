//! The recording of one trial: every signal at its own rate, in one MCAP file.
//!
//! | topic | fields | rate |
//! | --- | --- | --- |
//! | `/controller` | envelope, reference, error, F, command, PID and learning terms | `outputs.signal_rate_hz` (at most the control rate) |
//! | `/sensor/bend` | held sample, true angle over the sensor span | the sensor's update rate |
//! | `/pneumatics` | chamber and tank gauge pressures, active moment, the four valve states | `outputs.signal_rate_hz` |
//! | `/sensor/force_torque` | F/T wrench (sensor frame) | the F/T rate, at most `outputs.signal_rate_hz` |
//! | `/body/scene` | the rod midline (foxglove.SceneUpdate) | `outputs.scene_rate_hz` |

use super::mcap_file::{ChannelId, McapRecorder, Polyline, RecordError};
use flowtank_sim::cosim::{Stage, Tick};
use std::collections::BTreeMap;
use std::path::Path;

/// Writes one trial.
pub struct TrialRecorder {
    file: McapRecorder,
    controller: ChannelId,
    bend: ChannelId,
    pneumatics: ChannelId,
    force_torque: ChannelId,
    scene: ChannelId,
    scene_period_s: f64,
    next_scene_s: f64,
    signal_period_s: f64,
    next_signal_s: f64,
    last_bend_sample_s: f64,
    last_ft_sample_s: f64,
}

fn flag(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

impl TrialRecorder {
    /// Creates the file and its channels; `metadata` goes into an MCAP metadata record.
    pub fn create(
        path: &Path,
        signal_rate_hz: f64,
        scene_rate_hz: f64,
        metadata: BTreeMap<String, String>,
    ) -> Result<Self, RecordError> {
        let mut file = McapRecorder::create(path)?;
        let controller = file.add_signal_channel(
            "/controller",
            &[
                "closed_loop",
                "envelope_rad",
                "reference_rad",
                "error_rad",
                "feedback",
                "command",
                "pid_term",
                "learning_term",
            ],
        )?;
        let bend = file.add_signal_channel("/sensor/bend", &["angle_rad", "true_angle_rad"])?;
        let pneumatics = file.add_signal_channel(
            "/pneumatics",
            &[
                "left_gauge_pa",
                "right_gauge_pa",
                "tank_gauge_pa",
                "active_moment_n_m",
                "left_supply_open",
                "left_exhaust_open",
                "right_supply_open",
                "right_exhaust_open",
            ],
        )?;
        let force_torque = file.add_signal_channel(
            "/sensor/force_torque",
            &[
                "force_x_n",
                "force_y_n",
                "force_z_n",
                "torque_x_n_m",
                "torque_y_n_m",
                "torque_z_n_m",
            ],
        )?;
        let scene = file.add_scene_channel("/body/scene")?;
        file.write_metadata("trial", metadata)?;
        Ok(Self {
            file,
            controller,
            bend,
            pneumatics,
            force_torque,
            scene,
            // A rate of 0 (or below) records no scene; the campaign refuses it before this.
            scene_period_s: if scene_rate_hz > 0.0 {
                1.0 / scene_rate_hz
            } else {
                f64::INFINITY
            },
            next_scene_s: 0.0,
            // Likewise 0 records no signals; a rate above the control rate keeps every tick.
            signal_period_s: if signal_rate_hz > 0.0 {
                1.0 / signal_rate_hz
            } else {
                f64::INFINITY
            },
            next_signal_s: 0.0,
            last_bend_sample_s: f64::NEG_INFINITY,
            last_ft_sample_s: f64::NEG_INFINITY,
        })
    }

    /// Records one controller tick.
    pub fn record(&mut self, tick: &Tick<'_>) -> Result<(), RecordError> {
        let t = tick.time_s;
        let c = tick.controller;
        let p = tick.plant;
        if p.bend_sample.sample_time_s > self.last_bend_sample_s {
            self.last_bend_sample_s = p.bend_sample.sample_time_s;
            self.file.write_signals(
                self.bend,
                p.bend_sample.sample_time_s,
                &[p.bend_sample.angle_rad, p.true_bending_angle_rad],
            )?;
        }
        // Small tolerance so that a rate equal to the control rate keeps every tick.
        if t + 1e-9 >= self.next_signal_s {
            self.next_signal_s += self.signal_period_s;
            let s = &c.tracking.signals;
            self.file.write_signals(
                self.controller,
                t,
                &[
                    flag(tick.stage == Stage::ClosedLoop),
                    c.envelope_rad,
                    s.reference_rad,
                    s.error_rad,
                    s.feedback,
                    c.command,
                    c.tracking.pid_term,
                    c.tracking.learning_term,
                ],
            )?;
            let v = c.valves;
            self.file.write_signals(
                self.pneumatics,
                t,
                &[
                    p.chamber_gauge_pa[0],
                    p.chamber_gauge_pa[1],
                    p.tank_gauge_pa,
                    p.active_moment_n_m,
                    flag(v.left_supply_open),
                    flag(v.left_exhaust_open),
                    flag(v.right_supply_open),
                    flag(v.right_exhaust_open),
                ],
            )?;
            if p.wrench.sample_time_s > self.last_ft_sample_s {
                self.last_ft_sample_s = p.wrench.sample_time_s;
                let (f, m) = (p.wrench.force_n, p.wrench.torque_n_m);
                self.file.write_signals(
                    self.force_torque,
                    p.wrench.sample_time_s,
                    &[f[0], f[1], f[2], m[0], m[1], m[2]],
                )?;
            }
        }
        if t >= self.next_scene_s {
            self.next_scene_s += self.scene_period_s;
            self.file.write_polyline(
                self.scene,
                t,
                &Polyline {
                    frame: "tank",
                    id: "midline",
                    points_m: tick.midline_m,
                    thickness_m: 0.004,
                    rgba: [0.95, 0.45, 0.1, 1.0],
                },
            )?;
        }
        Ok(())
    }

    /// Closes the file.
    pub fn finish(self) -> Result<(), RecordError> {
        self.file.finish()
    }
}
