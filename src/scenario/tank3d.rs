//! The 3D tank from a scenario: the checks of its channel-flow study ([`Study::Channel3`]:
//! `flow.lbm.depth_m` with a `[flow.lbm.obstacle]`): its backend (the CPU), its snapshot
//! planes and rates, and every speed's tank built once, each refusal placed at its scenario
//! key; and the fish's trials in it (`flow.lbm.depth_m` without an obstacle,
//! [`CheckedScenario::tank3`]).

use flowtank_fsi::FlowError;
use flowtank_fsi::coupling::{Immersed3Params, LbmTank3, Tank3Params, TankBody3};
use flowtank_fsi::lbm::{BackendChoice, Placement};
use flowtank_fsi::lbm3d::{ChannelFlow3, DEFAULT_MEMORY_LIMIT_BYTES, Lbm3Error};
use flowtank_sim::fish::FishBody;

use super::checked::{CheckedScenario, LatticeBackend, Study, host_available_bytes, lbm_key};
use super::plant::FlowModelKind;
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
    /// Whether the trials run the fish in the 3D tank (`flow.model = "lbm"` with
    /// `flow.lbm.depth_m` and no obstacle).
    #[must_use]
    pub fn is_fish_3d(&self) -> bool {
        let s = self.scenario();
        self.study == Study::Trials
            && s.flow.model == FlowModelKind::Lbm
            && s.flow.lbm.depth_m.is_some()
    }

    /// `[flow.immersed]`'s 3D keys (`mount_height_m`, `rotary_correction`,
    /// `edge_inset_cells`) act only in the 3D tank's fish trials: elsewhere in a lattice a
    /// value other than the default is refused by key.
    pub(super) fn check_3d_immersed_keys(&self) -> Result<(), ScenarioError> {
        let s = self.scenario();
        if s.flow.model != FlowModelKind::Lbm || self.is_fish_3d() {
            return Ok(());
        }
        let (i, d) = (
            &s.flow.immersed,
            flowtank_fsi::coupling::TankParams::default(),
        );
        for (key, set) in [
            ("flow.immersed.mount_height_m", i.mount_height_m.is_some()),
            ("flow.immersed.mast_diameter_m", i.mast_diameter_m.is_some()),
            (
                "flow.immersed.rotary_correction",
                i.rotary_correction != d.rotary_correction,
            ),
            (
                "flow.immersed.edge_inset_cells",
                i.edge_inset_cells != d.edge_inset_cells,
            ),
        ] {
            if set {
                return Err(self.error_at(
                    key,
                    "acts only on the fish in the 3D tank (flow.lbm.depth_m without an \
                     obstacle): the 2D tank's body is its midline",
                ));
            }
        }
        Ok(())
    }

    /// A fin planform acts only where the flow resolves the body's surface (the 3D tank) and
    /// must fit the fin's length along the body.
    pub(super) fn check_fin_planform(&self) -> Result<(), ScenarioError> {
        let s = self.scenario();
        let Some(fin) = &s.body.fin_planform else {
            return Ok(());
        };
        if !self.is_fish_3d() {
            return Err(self.error_at(
                "body.fin_planform",
                "a fin planform acts only in the 3D tank (flow.model = \"lbm\" with \
                 flow.lbm.depth_m): the reduced-order flow and the 2D tank see the fin as \
                 body.fin_height_m",
            ));
        }
        if fin.length_m() > s.body.fin_length_m * (1.0 + 1e-9) {
            return Err(self.error_at(
                "body.fin_planform",
                format!(
                    "the planform (AR {:.3}, eps {:+.3}) reaches {:.4} m behind its root \
                     chord's leading edge, beyond the fin's body.fin_length_m = {} m: lengthen \
                     the fin or choose a higher aspect ratio",
                    fin.aspect_ratio(),
                    fin.asymmetry(),
                    fin.length_m(),
                    s.body.fin_length_m
                ),
            ));
        }
        Ok(())
    }

    /// The fish's 3D tank at `flow_speed_m_s` (`flow.lbm.depth_m` without an obstacle): the
    /// body's sections and carried rotary inertia from `[body]`, `[flow.immersed]`'s keys where
    /// they mean the same (the head clamp's `mount_m` across the tank, at mid-depth; the
    /// kernel, iterations and marker spacing; the 3D forcing is Wang, Fan & Luo's
    /// multi-direct scheme whatever `forcing.scheme` says), its lattices within the host's
    /// available memory.
    ///
    /// # Errors
    /// The tank's or the body's refusal.
    pub fn tank3(&self, flow_speed_m_s: f64) -> Result<LbmTank3, FlowError> {
        let s = self.scenario();
        let body = FishBody::new(self.plant_params(0, 0, 0).body)
            .map_err(|e| FlowError::BadBody(e.to_string()))?;
        let sections = body
            .element_sections()
            .map_err(|e| FlowError::BadBody(e.to_string()))?;
        let immersed = s.flow.immersed;
        let lbm = &s.flow.lbm;
        let depth_m = lbm.depth_m.unwrap_or(f64::NAN);
        // the straight body at rest must lie in the water: from the head clamp along the flow,
        // its sheets and hulls above and below it
        let (low, high) = sections.iter().fold((0.0_f64, 0.0_f64), |(lo, hi), c| {
            let hull = c.hull.map_or(0.0, |h| h[1]);
            c.sheets
                .iter()
                .fold((lo.min(-hull), hi.max(hull)), |(a, b), z| {
                    (a.min(z[0]), b.max(z[1]))
                })
        });
        let [x, y] = immersed
            .mount_m
            .unwrap_or([0.3_f64.min(0.5 * lbm.length_m), 0.5 * lbm.width_m]);
        let z = immersed.mount_height_m.unwrap_or(0.5 * depth_m);
        if immersed.mount_height_m.is_some() && !(z + low > 0.0 && z + high < depth_m) {
            return Err(FlowError::InvalidParameter {
                name: "flow.immersed.mount_height_m",
                value: z,
                expected: "a head clamp high enough above the floor and deep enough below the \
                           surface for the straight body's sections (the fin's lobes \
                           included) to lie in the water",
            });
        }
        let fits = x + body.rod().length_m() < lbm.length_m
            && y > 0.0
            && y < lbm.width_m
            && z + low > 0.0
            && z + high < depth_m;
        if !fits {
            return Err(FlowError::InvalidParameter {
                name: "flow.immersed.mount_m",
                value: x,
                expected: "a head clamp that keeps the straight body inside the tank: its \
                           length behind the clamp within flow.lbm.length_m, its sections' \
                           height about mid-depth within flow.lbm.depth_m",
            });
        }
        let tank = Tank3Params {
            mount_m: Some([x, y, z]),
            check_every_steps: immersed.check_every_steps,
            added_mass_stabilisation: immersed.added_mass_stabilisation,
            added_mass_factor: immersed.added_mass_factor,
            forcing: Immersed3Params {
                kernel: immersed.forcing.kernel,
                iterations: immersed.forcing.iterations,
                marker_spacing_cells: immersed.forcing.marker_spacing_cells,
                edge_inset_cells: immersed.edge_inset_cells,
                ..Immersed3Params::default()
            },
            rotary_correction: immersed.rotary_correction,
            mast_diameter_m: immersed.mast_diameter_m,
        };
        let limit = host_available_bytes().unwrap_or(DEFAULT_MEMORY_LIMIT_BYTES);
        LbmTank3::new(
            lbm,
            tank,
            TankBody3 {
                sections,
                rotary_added_inertia_kg_m: body.rotary_added_inertia_kg_m(),
            },
            flow_speed_m_s,
            s.flow.water,
            s.body.time_step_s,
            limit,
        )
    }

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
