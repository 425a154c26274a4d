//! The checks of the 3D tank's channel-flow study ([`Study::Channel3`]: `flow.lbm.depth_m`
//! with a `[flow.lbm.obstacle]`): its backend (the CPU), its snapshot planes and rates, and
//! every speed's tank built once, each refusal placed at its scenario key.

use flowtank_fsi::lbm::{BackendChoice, Placement};
use flowtank_fsi::lbm3d::{ChannelFlow3, DEFAULT_MEMORY_LIMIT_BYTES, Lbm3Error};

use super::checked::{CheckedScenario, LatticeBackend, Study, host_available_bytes, lbm_key};
use super::plant::speed_m_s;
use super::{LoadedScenario, ScenarioError};

/// The 3D outputs' keys: only with the 3D tank, rates finite and non-negative.
pub(super) fn check_3d_outputs(
    scenario: &LoadedScenario,
    study: Study,
) -> Result<(), ScenarioError> {
    let o = &scenario.scenario.outputs;
    if study != Study::Channel3 {
        for (key, set) in [
            ("outputs.planes_z_m", !o.planes_z_m.is_empty()),
            ("outputs.planes_y_m", !o.planes_y_m.is_empty()),
            ("outputs.volume_rate_hz", o.volume_rate_hz != 0.0),
        ] {
            if set {
                return Err(scenario.error_at(
                    key,
                    "belongs to the 3D tank's channel-flow study (flow.lbm.depth_m with a \
                     [flow.lbm.obstacle])",
                ));
            }
        }
        return Ok(());
    }
    let rate = o.volume_rate_hz;
    if !(rate.is_finite() && rate >= 0.0) {
        return Err(scenario.error_at(
            "outputs.volume_rate_hz",
            format!("{rate} Hz: the whole-field snapshot rate must be >= 0 (0: none)"),
        ));
    }
    let rate = o.snapshot_rate_hz;
    if !(rate.is_finite() && rate >= 0.0) {
        return Err(scenario.error_at(
            "outputs.snapshot_rate_hz",
            format!("{rate} Hz: the snapshot rate must be >= 0 (0: no snapshots)"),
        ));
    }
    Ok(())
}

/// The 3D tank runs on the CPU: `gpu` is refused (its open ends, obstacles and layers are
/// not on the device yet), `auto` picks the CPU.
pub(super) fn lattice_backend_3d(
    scenario: &LoadedScenario,
    backend: Option<BackendChoice>,
) -> Result<LatticeBackend, ScenarioError> {
    let params = &scenario.scenario.flow.lbm;
    let choice = backend.unwrap_or(params.backend);
    if choice == BackendChoice::Gpu {
        return Err(scenario.error_at(
            "flow.lbm.backend",
            "the 3D tank runs on the CPU (`cpu` or `auto`): its open ends, obstacle and \
             absorbing layers are not on the GPU yet",
        ));
    }
    Ok(LatticeBackend {
        placement: Placement::Cpu(params.precision),
        description: format!(
            "cpu ({}, 3D D3Q19)",
            format!("{:?}", params.precision).to_lowercase()
        ),
        adapter: None,
    })
}

/// The scenario key of a 3D tank set-up error.
fn lbm3_key(e: &Lbm3Error) -> String {
    match e {
        Lbm3Error::Units(inner) => lbm_key(inner),
        Lbm3Error::InvalidParameter { name, .. } => match *name {
            "sponge.strength" => "flow.lbm.sponge_strength".to_owned(),
            "sponge width (cells)" => "flow.lbm.sponge_m".to_owned(),
            "inlet.u" => "flow.lbm.lattice_velocity".to_owned(),
            n if n.starts_with("turbulence.") => "flow.lbm.turbulence".to_owned(),
            n if n.starts_with("obstacle.") => format!("flow.lbm.{n}"),
            n @ ("depth_m" | "floor" | "surface" | "operator" | "turbulence" | "outlet"
            | "precision" | "duration_s" | "ramp_s" | "sponge_m") => format!("flow.lbm.{n}"),
            _ => "flow.lbm".to_owned(),
        },
        Lbm3Error::Resolution { .. } => "flow.lbm.depth_m".to_owned(),
        Lbm3Error::Tau { .. } | Lbm3Error::TooLarge { .. } | Lbm3Error::SizeOverflow { .. } => {
            "flow.lbm.cells_across".to_owned()
        }
        _ => "flow.lbm".to_owned(),
    }
}

impl CheckedScenario {
    /// The 3D tank at `flow_speed_m_s`, its lattices within the host's available memory.
    ///
    /// # Errors
    /// The tank's refusal, placed at its scenario key.
    pub fn channel3(&self, flow_speed_m_s: f64) -> Result<ChannelFlow3, ScenarioError> {
        let s = self.scenario();
        let limit = host_available_bytes().unwrap_or(DEFAULT_MEMORY_LIMIT_BYTES);
        ChannelFlow3::new(&s.flow.lbm, flow_speed_m_s, s.flow.water, limit)
            .map_err(|e| self.error_at(&lbm3_key(&e), e.to_string()))
    }

    /// Every speed's tank built once, and the snapshot planes inside the water.
    pub(super) fn check_channel3(&self) -> Result<(), ScenarioError> {
        let s = self.scenario();
        for &v in &s.flow.speeds_cm_s {
            let flow = self.channel3(speed_m_s(v))?;
            for (key, values, depth) in [
                ("outputs.planes_z_m", &s.outputs.planes_z_m, true),
                ("outputs.planes_y_m", &s.outputs.planes_y_m, false),
            ] {
                for (k, &m) in values.iter().enumerate() {
                    let inside = if depth {
                        flow.layer_of(m).is_some()
                    } else {
                        flow.row_of(m).is_some()
                    };
                    if !inside {
                        return Err(self.error_at(
                            key,
                            format!(
                                "plane {k} at {m} m lies outside the water ({} from {}: 0 to \
                                 {} m)",
                                if depth { "heights" } else { "distances" },
                                if depth {
                                    "the floor"
                                } else {
                                    "the lower side wall"
                                },
                                if depth {
                                    flow.depth_m()
                                } else {
                                    s.flow.lbm.width_m
                                }
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The 3D tank's snapshot planes: `(name, plane)` for each x-y plane of
    /// `outputs.planes_z_m` (mid-depth when empty) and each x-z plane of
    /// `outputs.planes_y_m` (through the obstacle's centre when empty).
    #[must_use]
    pub fn planes3(&self, flow: &ChannelFlow3) -> Vec<(String, flowtank_fsi::lbm3d::Plane3)> {
        use flowtank_fsi::lbm3d::Plane3;
        let o = &self.scenario().outputs;
        let mid_depth = [0.5 * flow.depth_m()];
        let through = [flow
            .obstacle()
            .map_or(0.5 * flow.params().width_m, |b| b.centre_m[1])];
        let zs: &[f64] = if o.planes_z_m.is_empty() {
            &mid_depth
        } else {
            &o.planes_z_m
        };
        let ys: &[f64] = if o.planes_y_m.is_empty() {
            &through
        } else {
            &o.planes_y_m
        };
        let mm = |m: f64| format!("{:.0}mm", m * 1e3);
        let mut planes: Vec<(String, Plane3)> = zs
            .iter()
            .filter_map(|&z| {
                flow.layer_of(z)
                    .map(|i| (format!("xy-z{}", mm(z)), Plane3::Xy { z: i }))
            })
            .collect();
        planes.extend(ys.iter().filter_map(|&y| {
            flow.row_of(y)
                .map(|i| (format!("xz-y{}", mm(y)), Plane3::Xz { y: i }))
        }));
        planes
    }
}
