//! The fish in the lattice-Boltzmann tank: a [`FlowModel`] whose flow is the tank's mid-plane
//! channel ([`ChannelFlow`], `[flow.lbm]`) with the body's midline immersed in it
//! ([`ImmersedRod`], `[flow.immersed]`).
//!
//! **Sub-cycling.** The controller ticks at 1 kHz; the body steps at its own `dt_b` (a whole
//! fraction or multiple of the tick: the co-simulation loop's `PlantSchedule`); the lattice's
//! step follows from the Mach constraint, `dt_L <= lattice_velocity dx / U_scale`. The lattice
//! step is then tied to the body step: `n = max(2, ceil(dt_b / dt_L))` lattice steps per body
//! step with `dt_L = dt_b / n` (the lattice velocity is lowered to match, which only lowers the
//! Mach number; the lattice units are decided here, once, and handed to the channel); the body
//! step is at most 1 ms ([`MAX_BODY_STEP_S`]). Each body step the flow reads the body at the
//! interval's start, runs its lattice steps with the markers carried along their velocities,
//! and hands the body the mean loads over the interval, held over the same interval: the
//! impulse the body receives is the one the fluid gave up (explicit, staggered coupling; the
//! balance is checked each lattice step, [`CouplingReport::momentum_balance_error`]).
//!
//! **Frame.** The body frame has its origin at the head clamp on the mast, x downstream, y
//! lateral; `mount_m` places that point in the channel (from the inlet, from the lower side
//! wall). The lattice resolves the horizontal mid-plane; the strip assumption of
//! [`super::rod`] turns its 2D force into the body's force per length.

use serde::{Deserialize, Serialize};

use super::immersed::CouplingError;
use super::rod::{
    AddedMassCorrection, CouplingReport, ImmersedParams, ImmersedRod, LatticeFrame, Section,
    strip_added_mass_kg_m,
};
use crate::flow::{BodyView, FieldFrame, FlowError, FlowModel, Loads, check_body};
use crate::fluid::Water;
use crate::ibm::IbmError;
use crate::lbm::units::PhysicalChannel;
use crate::lbm::{ChannelFlow, ChannelFlowParams, FlowSnapshot, LatticeUnits, LbmError, Placement};
use crate::profile::{self, Part};

/// `[flow.immersed]`: the body in the lattice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TankParams {
    /// Where the head clamp sits in the channel: distance from the inlet and from the lower
    /// side wall [m]. Default: 0.3 m behind the inlet, centred across.
    pub mount_m: Option<[f64; 2]>,
    /// Lattice steps between divergence checks (a full pass over the lattice each).
    pub check_every_steps: u64,
    /// Stabilise the explicit coupling of a body much lighter than the water it moves: the
    /// body carries the strip added mass `rho pi h^2 / 4` per length as inertia (the
    /// campaign sets the body's `hydrodynamic_added_mass`), and the flow hands it the
    /// lattice's force plus `m_a (a . n) n`, with `a` the node's acceleration over the last
    /// body step. Only the difference between the lattice's own added-mass reaction and the
    /// strip estimate is then explicit (the fish is ~36 times heavier in water than in air;
    /// without this the staggered coupling diverges within tens of milliseconds).
    pub added_mass_stabilisation: bool,
    /// The modelled added mass as a multiple of the strip value (the body must carry the
    /// same: `body.hydrodynamic_added_mass_factor`, set by the campaign). Measured on the
    /// fish at 32.6 cm/s, 4 mm cells, 1 ms body step (`cosim/tests/lbm_tank.rs`): 1 diverges
    /// after 1.1 s, 2 runs 4 s, 4 diverges after 0.5 s.
    pub added_mass_factor: f64,
    /// Forcing: kernel, iterations, scheme, marker spacing.
    pub forcing: ImmersedParams,
    /// The 3D tank only: the head clamp's height above the floor [m] (default: mid-depth).
    pub mount_height_m: Option<f64>,
    /// The 3D tank only: the share of the body's carried rotary inertia the flow gives back
    /// ([`super::tank3d::Tank3Params::rotary_correction`], default 1/2).
    pub rotary_correction: f64,
    /// The 3D tank only: how far a sheet's free top and bottom edges are drawn in [cells]
    /// ([`super::rod3d::DEFAULT_EDGE_INSET_CELLS`], calibrated on a plate's added mass).
    pub edge_inset_cells: f64,
    /// The 3D tank only: the mast that holds the head clamp, a vertical cylinder of this
    /// diameter [m] from the clamp up through the surface just upstream of it
    /// ([`super::tank3d::Tank3Params::mast_diameter_m`]); None: no mast.
    pub mast_diameter_m: Option<f64>,
}

impl Default for TankParams {
    fn default() -> Self {
        Self {
            mount_m: None,
            check_every_steps: 500,
            added_mass_stabilisation: true,
            added_mass_factor: 2.0,
            forcing: ImmersedParams::default(),
            mount_height_m: None,
            rotary_correction: 0.5,
            edge_inset_cells: super::rod3d::DEFAULT_EDGE_INSET_CELLS,
            mast_diameter_m: None,
        }
    }
}

/// Lattice steps per body step `n` and the lattice step `dt_b / n` for body step `body_dt_s`
/// and the Mach-limited lattice step `max_lattice_dt_s`: at least
/// [`MIN_LATTICE_STEPS_PER_BODY_STEP`].
#[must_use]
pub fn sub_cycle(body_dt_s: f64, max_lattice_dt_s: f64) -> (u64, f64) {
    let n = (body_dt_s / max_lattice_dt_s - 1e-9)
        .ceil()
        .max(MIN_LATTICE_STEPS_PER_BODY_STEP as f64) as u64;
    (n, body_dt_s / n as f64)
}

/// Refuses a body step the explicit coupling cannot take (at most [`MAX_BODY_STEP_S`]).
///
/// # Errors
/// [`FlowError::InvalidParameter`] naming `body.time_step_s`.
pub(super) fn check_body_step(body_dt_s: f64) -> Result<(), FlowError> {
    if body_dt_s.is_finite() && body_dt_s > 0.0 && body_dt_s <= MAX_BODY_STEP_S * (1.0 + 1e-9) {
        Ok(())
    } else {
        Err(FlowError::InvalidParameter {
            name: "body.time_step_s",
            value: body_dt_s,
            expected: "> 0 and at most 1e-3 s with the lattice-Boltzmann flow (the explicit \
                       coupling of the light body diverges at longer steps)",
        })
    }
}

/// Refuses an added-mass factor outside (0, 10] and a divergence check every 0 steps
/// (`default` says the tank's default factor).
///
/// # Errors
/// [`FlowError::InvalidParameter`] naming the key.
pub(super) fn check_stabilisation(
    added_mass_factor: f64,
    check_every_steps: u64,
    default: &'static str,
) -> Result<(), FlowError> {
    let k = added_mass_factor;
    if !(k.is_finite() && k > 0.0 && k <= 10.0) {
        return Err(FlowError::InvalidParameter {
            name: "flow.immersed.added_mass_factor",
            value: k,
            expected: default,
        });
    }
    if check_every_steps == 0 {
        return Err(FlowError::InvalidParameter {
            name: "flow.immersed.check_every_steps",
            value: 0.0,
            expected: ">= 1",
        });
    }
    Ok(())
}

/// The physical channel of a coupled tank at `flow_speed_m_s` with its lattice step tied to
/// the body step `body_dt_s` ([`sub_cycle`]: the lattice velocity lowered so that `dt_L =
/// dt_b / n`), and `n`: the one decision of the lattice units, shared by the 2D and the 3D tank.
///
/// # Errors
/// [`FlowError::InvalidParameter`] naming `cells_across` or `velocity_scale_m_s`.
pub(super) fn coupled_channel(
    channel: &ChannelFlowParams,
    flow_speed_m_s: f64,
    water: Water,
    body_dt_s: f64,
) -> Result<(u64, PhysicalChannel), FlowError> {
    let cells = channel.cells_across as f64;
    if !(cells >= 1.0 && channel.width_m > 0.0) {
        return Err(FlowError::InvalidParameter {
            name: "flow.lbm.cells_across",
            value: cells,
            expected: ">= 1 (with width_m > 0)",
        });
    }
    let mut physical = channel.physical_channel(flow_speed_m_s, water);
    let dx = channel.width_m / cells;
    let scale = physical.velocity_m_s;
    if !(scale > 0.0 && channel.lattice_velocity > 0.0) {
        return Err(FlowError::InvalidParameter {
            name: "flow.lbm.velocity_scale_m_s",
            value: channel.velocity_scale_m_s,
            expected: "> 0 (with lattice_velocity > 0)",
        });
    }
    let (n, dt) = sub_cycle(body_dt_s, channel.lattice_velocity * dx / scale);
    physical.lattice_velocity = scale * dt / dx;
    Ok((n, physical))
}

/// Direct forcing leaves a period-2 oscillation in the lattice's force: Guo's scheme brings
/// the fluid at the markers to the body's velocity at the half step, so the fluid leaves the
/// step ahead of the body and the next step's force comes back with the opposite sign. A body
/// stepped once per lattice step sees that oscillation and, being much lighter than the water
/// it moves, amplifies it (measured: the fish in still water diverges within 0.1 s at 1 lattice
/// step per body step, and runs at 2; `cosim/tests/lbm_tank.rs`). Two or more lattice steps per
/// body step average it out.
pub const MIN_LATTICE_STEPS_PER_BODY_STEP: u64 = 2;

/// The longest body step the coupling accepts [s]: the strip added-mass correction uses the
/// acceleration of the previous body step, a lag of one step. At 2 ms the fish's coupled
/// bending modes (near 80 Hz) grow and it diverges after 0.66 s in still water; at 1 ms it runs
/// (`cosim/tests/lbm_tank.rs`).
pub const MAX_BODY_STEP_S: f64 = 1e-3;

/// The lattice-Boltzmann tank as a flow model.
///
/// It keeps [`FlowModel::set_free_stream_m_s`]'s refusal: its inlet velocity and turbulence,
/// start field and outlet sponge are set up for one speed, and a step in the inlet speed would
/// send a pressure wave through the weakly compressible lattice: a speed change mid-run needs
/// a ramp of the inflow that the lattice case does not have yet.
pub struct LbmTank {
    placement: Placement,
    channel: ChannelFlowParams,
    /// The lattice units, decided once from the body step ([`sub_cycle`]).
    units: LatticeUnits,
    tank: TankParams,
    water: Water,
    flow_speed_m_s: f64,
    lattice_steps_per_body_step: u64,
    mount_m: [f64; 2],
    flow: ChannelFlow,
    rod: Option<ImmersedRod>,
    held: HeldLoads,
    report: Option<CouplingReport>,
    pending: Option<FlowError>,
}

/// What a coupled tank keeps from one body step to the next, the 2D and the 3D tank alike:
/// the loads of the last interval, held over the body step; the lattice steps since the last
/// divergence check; the worst no-slip and momentum-balance errors since the reset; the strip
/// added-mass stabilisation's memory.
#[derive(Debug, Clone, Default)]
pub(super) struct HeldLoads {
    held: Loads,
    since_check: u64,
    worst_no_slip: f64,
    worst_balance: f64,
    added_mass: AddedMassCorrection,
}

impl HeldLoads {
    /// Keeps an interval's `loads` of `steps` lattice steps and its errors; true when the
    /// lattice is due its divergence check (every `check_every_steps`).
    pub(super) fn keep(
        &mut self,
        loads: &Loads,
        no_slip_error: f64,
        momentum_balance_error: f64,
        steps: u64,
        check_every_steps: u64,
    ) -> bool {
        self.worst_no_slip = self.worst_no_slip.max(no_slip_error);
        self.worst_balance = self.worst_balance.max(momentum_balance_error);
        self.held.copy_from(loads);
        self.since_check += steps;
        let due = self.since_check >= check_every_steps;
        if due {
            self.since_check = 0;
        }
        due
    }

    /// Hands the held loads to the body (`loads`, of the body's size) with, where
    /// `stabilisation` gives the added-mass factor, the strip added-mass term
    /// [`AddedMassCorrection`] at `density_kg_m3` on the body's heights.
    ///
    /// # Errors
    /// [`FlowError::BadBody`] for a body of another size than the coupling was built for.
    pub(super) fn hand_over(
        &mut self,
        body: &BodyView<'_>,
        loads: &mut Loads,
        stabilisation: Option<f64>,
        density_kg_m3: f64,
    ) -> Result<(), FlowError> {
        if self.held.nodes() != loads.nodes() {
            return Err(FlowError::BadBody(format!(
                "{} nodes now, {} when the coupling was built",
                loads.nodes(),
                self.held.nodes()
            )));
        }
        loads.copy_from(&self.held);
        if let Some(k) = stabilisation {
            let heights = body.heights_m;
            self.added_mass.apply(
                body,
                &|i| k * strip_added_mass_kg_m(density_kg_m3, heights[i]),
                &mut loads.force_n,
            );
        }
        Ok(())
    }

    /// The worst no-slip (relative) and momentum-balance errors since the reset.
    pub(super) const fn worst_errors(&self) -> (f64, f64) {
        (self.worst_no_slip, self.worst_balance)
    }
}

impl std::fmt::Debug for LbmTank {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LbmTank")
            .field("flow", &self.flow)
            .field(
                "lattice_steps_per_body_step",
                &self.lattice_steps_per_body_step,
            )
            .field("mount_m", &self.mount_m)
            .finish_non_exhaustive()
    }
}

fn lattice_error(time_s: f64, e: LbmError) -> FlowError {
    match e {
        LbmError::InvalidParameter {
            name,
            value,
            expected,
        } => FlowError::InvalidParameter {
            name,
            value,
            expected,
        },
        other => FlowError::Diverged {
            time_s,
            cause: other.to_string(),
        },
    }
}

impl LbmTank {
    /// The tank of `channel` at `flow_speed_m_s` on `placement`, for a body stepping at
    /// `body_dt_s`.
    ///
    /// # Errors
    /// [`FlowError::InvalidParameter`] naming the key (`flow.lbm.*`, `flow.immersed.*`), the
    /// lattice's unit checks, device errors.
    pub fn new(
        placement: &Placement,
        channel: &ChannelFlowParams,
        tank: TankParams,
        flow_speed_m_s: f64,
        water: Water,
        body_dt_s: f64,
    ) -> Result<Self, FlowError> {
        let bad =
            |name: &'static str, value: f64, expected: &'static str| FlowError::InvalidParameter {
                name,
                value,
                expected,
            };
        check_body_step(body_dt_s)?;
        tank.forcing.validate().map_err(|e| match e {
            IbmError::InvalidParameter {
                name,
                value,
                expected,
            } => bad(name, value, expected),
            other => FlowError::BadBody(other.to_string()),
        })?;
        check_stabilisation(
            tank.added_mass_factor,
            tank.check_every_steps,
            "in (0, 10] (2 is the default)",
        )?;
        let (lattice_steps_per_body_step, physical) =
            coupled_channel(channel, flow_speed_m_s, water, body_dt_s)?;
        let mount_m = tank
            .mount_m
            .unwrap_or([0.3_f64.min(0.5 * channel.length_m), 0.5 * channel.width_m]);
        for (i, (&m, extent)) in mount_m
            .iter()
            .zip([channel.length_m, channel.width_m])
            .enumerate()
        {
            if !(m.is_finite() && m > 0.0 && m < extent) {
                return Err(bad(
                    if i == 0 {
                        "flow.immersed.mount_m[0]"
                    } else {
                        "flow.immersed.mount_m[1]"
                    },
                    m,
                    "inside the channel (0 < x < flow.lbm.length_m, 0 < y < flow.lbm.width_m)",
                ));
            }
        }
        let units = physical
            .lattice_units(channel.operator_kind())
            .map_err(|e| lattice_error(0.0, e))?;
        let flow = ChannelFlow::with_units(placement, channel, units, flow_speed_m_s, water)
            .map_err(|e| lattice_error(0.0, e))?;
        Ok(Self {
            placement: placement.clone(),
            channel: channel.clone(),
            units,
            tank,
            water,
            flow_speed_m_s,
            lattice_steps_per_body_step,
            mount_m,
            flow,
            rod: None,
            held: HeldLoads::default(),
            report: None,
            pending: None,
        })
    }

    /// The lattice units (after the sub-cycling adjustment of the time step).
    #[must_use]
    pub const fn units(&self) -> &LatticeUnits {
        self.flow.units()
    }

    /// Lattice steps per body step.
    #[must_use]
    pub const fn lattice_steps_per_body_step(&self) -> u64 {
        self.lattice_steps_per_body_step
    }

    /// Which backend runs the lattice.
    #[must_use]
    pub fn backend(&self) -> String {
        self.flow.backend()
    }

    /// The last coupled interval's report.
    #[must_use]
    pub const fn last_report(&self) -> Option<CouplingReport> {
        self.report
    }

    /// The largest no-slip error (relative) and momentum-balance error since the last reset.
    #[must_use]
    pub const fn worst_errors(&self) -> (f64, f64) {
        self.held.worst_errors()
    }

    /// The head clamp's position in the channel [m].
    #[must_use]
    pub const fn mount_m(&self) -> [f64; 2] {
        self.mount_m
    }

    /// The channel flow (time, forces, snapshots).
    pub fn channel_flow(&mut self) -> &mut ChannelFlow {
        &mut self.flow
    }

    fn frame(&self) -> LatticeFrame {
        let u = self.flow.units();
        LatticeFrame {
            origin_m: [-self.mount_m[0], -self.mount_m[1]],
            dx_m: u.dx_m,
            dt_s: u.dt_s,
            density_kg_m3: self.water.density_kg_m3,
        }
    }

    /// A fresh lattice at the start state (an error is kept for the next call).
    fn rebuild(&mut self) {
        match ChannelFlow::with_units(
            &self.placement,
            &self.channel,
            self.units,
            self.flow_speed_m_s,
            self.water,
        ) {
            Ok(flow) => self.flow = flow,
            Err(e) => self.pending = Some(lattice_error(0.0, e)),
        }
    }

    fn coupling_error(&self, time_s: f64, e: CouplingError) -> FlowError {
        match e {
            CouplingError::Lattice(e) => lattice_error(time_s, e),
            CouplingError::Ibm(_) => FlowError::BadBody(format!(
                "at t = {time_s:.4} s the immersed body could not be forced: {e} (is the \
                     body inside the channel? see flow.immersed.mount_m and flow.lbm.length_m/width_m)"
            )),
        }
    }
}

impl FlowModel for LbmTank {
    fn name(&self) -> &'static str {
        "lbm"
    }

    fn free_stream_m_s(&self) -> f64 {
        self.flow_speed_m_s
    }

    fn compute_loads(&mut self, body: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError> {
        if let Some(e) = self.pending.take() {
            return Err(e);
        }
        check_body(body, loads)?;
        if self.rod.is_none() {
            let rod = ImmersedRod::new(
                body.positions_m.len(),
                Section::Midline,
                self.tank.forcing,
                self.frame(),
            )
            .map_err(|e| self.coupling_error(body.time_s, e))?;
            self.rod = Some(rod);
        }
        let steps = self.lattice_steps_per_body_step;
        {
            let Some(rod) = self.rod.as_mut() else {
                return Err(FlowError::BadBody("the immersed rod is missing".into()));
            };
            let result = rod.advance(self.flow.lattice_mut(), body, steps);
            let report = match result {
                Ok(r) => r,
                Err(e) => return Err(self.coupling_error(body.time_s, e)),
            };
            self.report = Some(report);
            let due = self.held.keep(
                rod.loads(),
                report.no_slip_error,
                report.momentum_balance_error,
                steps,
                self.tank.check_every_steps,
            );
            if due {
                let _t = profile::span(Part::FiniteCheck);
                self.flow
                    .check_finite()
                    .map_err(|e| lattice_error(body.time_s, e))?;
            }
        }
        let stabilisation = self
            .tank
            .added_mass_stabilisation
            .then_some(self.tank.added_mass_factor);
        self.held
            .hand_over(body, loads, stabilisation, self.water.density_kg_m3)?;
        Ok(())
    }

    fn reset(&mut self) {
        // a tank that has not stepped yet is already at its start (the trial resets its flow
        // right after assembly): rebuild the lattice only when it has run
        if self.flow.steps() > 0 {
            self.rebuild();
        }
        self.rod = None;
        self.held = HeldLoads::default();
        self.report = None;
    }

    fn flow_field(&mut self) -> Result<Option<FieldFrame>, FlowError> {
        let time_s = self.flow.time_s();
        let origin_m = [-self.mount_m[0], -self.mount_m[1]];
        self.flow
            .snapshot()
            .map(|s| Some(FlowSnapshot { origin_m, ..s }.into()))
            .map_err(|e| lattice_error(time_s, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::Vec3;
    use crate::lbm::Precision;

    #[test]
    fn the_lattice_step_divides_the_body_step() {
        // 2 mm cells, lattice velocity 0.05 at 0.326 m/s: dt_L <= 3.07e-4 s
        let (n, dt) = sub_cycle(1e-3, 0.05 * 2e-3 / 0.326);
        assert_eq!(n, 4);
        assert!((dt - 2.5e-4).abs() < 1e-15);
        // a lattice step longer than half the body step: still two per body step
        let (n, dt) = sub_cycle(5e-4, 6.1e-4);
        assert_eq!(n, 2);
        assert!((dt - 2.5e-4).abs() < 1e-15);
        // exactly divisible: no extra step
        assert_eq!(sub_cycle(1e-3, 2.5e-4).0, 4);
    }

    fn tank(tank: TankParams, body_dt_s: f64) -> Result<LbmTank, FlowError> {
        let channel = ChannelFlowParams {
            length_m: 0.4,
            width_m: 0.2,
            cells_across: 20,
            sponge_m: [0.02, 0.05],
            ..ChannelFlowParams::default()
        };
        LbmTank::new(
            &Placement::Cpu(Precision::F32),
            &channel,
            tank,
            0.1,
            Water::default(),
            body_dt_s,
        )
    }

    fn refused_key(r: Result<LbmTank, FlowError>) -> &'static str {
        match r {
            Err(FlowError::InvalidParameter { name, .. }) => name,
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn bad_settings_are_refused_by_key() {
        assert_eq!(
            refused_key(tank(TankParams::default(), 2e-3)),
            "body.time_step_s"
        );
        let outside = TankParams {
            mount_m: Some([0.1, 0.25]),
            ..TankParams::default()
        };
        assert_eq!(refused_key(tank(outside, 1e-3)), "flow.immersed.mount_m[1]");
        let factor = TankParams {
            added_mass_factor: -1.0,
            ..TankParams::default()
        };
        assert_eq!(
            refused_key(tank(factor, 1e-3)),
            "flow.immersed.added_mass_factor"
        );
        let mut forcing = TankParams::default();
        forcing.forcing.iterations = 0;
        assert_eq!(
            refused_key(tank(forcing, 1e-3)),
            "flow.immersed.forcing.iterations"
        );
        assert!(tank(TankParams::default(), 1e-3).is_ok());
    }

    #[test]
    fn a_body_outside_the_lattice_is_a_clear_error() {
        let mut t = tank(TankParams::default(), 1e-3).unwrap();
        // 0.5 m of body from a clamp 0.2 m behind the inlet of a 0.4 m section
        let p: Vec<Vec3> = (0..6).map(|i| [0.1 * i as f64, 0.0, 0.0]).collect();
        let v = vec![[0.0; 3]; 6];
        let h = vec![0.02; 6];
        let mut f = Loads::for_nodes(6);
        let view = BodyView {
            time_s: 0.0,
            positions_m: &p,
            velocities_m_s: &v,
            heights_m: &h,
            frames: None,
        };
        match t.compute_loads(&view, &mut f) {
            Err(FlowError::BadBody(m)) => assert!(m.contains("mount_m"), "{m}"),
            other => panic!("expected BadBody, got {other:?}"),
        }
    }

    #[test]
    fn reset_starts_the_tank_again() {
        let mut t = tank(TankParams::default(), 1e-3).unwrap();
        let p: Vec<Vec3> = (0..6).map(|i| [0.02 * i as f64, 0.0, 0.0]).collect();
        let v = vec![[0.0, 0.01, 0.0]; 6];
        let h = vec![0.02; 6];
        let mut f = Loads::for_nodes(6);
        let view = BodyView {
            time_s: 0.0,
            positions_m: &p,
            velocities_m_s: &v,
            heights_m: &h,
            frames: None,
        };
        t.compute_loads(&view, &mut f).unwrap();
        let first = f.clone();
        assert_eq!(t.channel_flow().steps(), t.lattice_steps_per_body_step());
        t.reset();
        assert_eq!(t.channel_flow().steps(), 0);
        let mut again = Loads::for_nodes(6);
        t.compute_loads(&view, &mut again).unwrap();
        // the same start gives the same first force, bit for bit
        assert_eq!(first, again);
        assert!(first.force_n.iter().any(|x| x[1] != 0.0));
    }
}
