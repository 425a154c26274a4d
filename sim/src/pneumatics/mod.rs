//! Pneumatic actuation of the two chambers: regulator -> supply tank -> supply valves ->
//! chambers -> exhaust valves -> atmosphere, and the chamber pressures' bending moment.
//!
//! ```text
//!   command u ──> [regulator: map + lag, output conductance] ──> tank ──┬─ supply valve L ─> chamber L ─ exhaust valve L ─> atm
//!                                                                       └─ supply valve R ─> chamber R ─ exhaust valve R ─> atm
//! ```
//!
//! One module per concept: [`regulator`] (ITV0050 class), [`orifice`] (ISO 6358-1 flow),
//! [`valve`] (SYJ7320 class with switching delay), [`chamber`] (compliant polytropic volume),
//! [`supply_tank`], [`actuation`] (pressures to moment), `network` (the implicit update).
//!
//! Units: SI inside. Pressures named `_pa` are absolute unless the name says `gauge`
//! (gauge = absolute - atmospheric). Bar only appears in documentation (1 bar = 1e5 Pa).
//!
//! Stepping: [`PneumaticSystem::step`] takes the regulator command and the valve pattern of
//! the controller at the start of the step, splits the step at valve switching events and at
//! `max_substep_s`, and advances the gas by backward Euler (stable at 0.1 ms and 1 ms steps
//! although the orifice time constants are below a millisecond).

pub mod actuation;
pub mod chamber;
pub(crate) mod network;
pub mod orifice;
pub mod regulator;
pub mod supply_tank;
pub mod valve;

use flowtank_controller::valves::ValvePattern;
use serde::{Deserialize, Serialize};

use crate::SimError;
pub use actuation::ActuationParams;
pub use chamber::ChamberParams;
use network::{Link, Port};
pub use orifice::{OrificeFlow, OrificeParams};
pub use regulator::{PressureDisturbanceParams, Regulator, RegulatorParams};
pub use supply_tank::SupplyTankParams;
pub use valve::{SolenoidValve, SolenoidValveParams};

/// Standard atmospheric pressure [Pa].
pub const STANDARD_ATMOSPHERE_PA: f64 = 101_325.0;
/// Specific gas constant of dry air [J/(kg K)].
pub const AIR_GAS_CONSTANT_J_KG_K: f64 = 287.05;

/// The gas model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GasParams {
    /// Gas (and supply) temperature [K]. Default 293.15 K (20 degC, the ISO 6358 reference).
    pub temperature_k: f64,
    /// Polytropic index n: 1 = isothermal (default: small thin-walled wet chambers exchange
    /// heat quickly), 1.4 = adiabatic; 1.2 is a common compromise for fast charging.
    pub polytropic_index: f64,
    /// Specific gas constant R [J/(kg K)]. Default dry air, 287.05.
    pub gas_constant_j_kg_k: f64,
}

impl Default for GasParams {
    fn default() -> Self {
        Self {
            temperature_k: orifice::ISO_REFERENCE_TEMPERATURE_K,
            polytropic_index: 1.0,
            gas_constant_j_kg_k: AIR_GAS_CONSTANT_J_KG_K,
        }
    }
}

impl GasParams {
    /// Checks T > 0, 1 <= n <= 1.4 (the physical range from isothermal to adiabatic air), R > 0.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let name = |field: &str| format!("{prefix}.{field}");
        if !(self.temperature_k.is_finite() && self.temperature_k > 0.0) {
            return Err(SimError::invalid(
                &name("temperature_k"),
                self.temperature_k,
                "> 0 K",
            ));
        }
        if !(self.polytropic_index.is_finite() && (1.0..=1.4).contains(&self.polytropic_index)) {
            return Err(SimError::invalid(
                &name("polytropic_index"),
                self.polytropic_index,
                "in [1, 1.4] (isothermal to adiabatic air)",
            ));
        }
        if !(self.gas_constant_j_kg_k.is_finite() && self.gas_constant_j_kg_k > 0.0) {
            return Err(SimError::invalid(
                &name("gas_constant_j_kg_k"),
                self.gas_constant_j_kg_k,
                "> 0 J/(kg K)",
            ));
        }
        Ok(())
    }
}

/// Everything that defines the pneumatic system (a scenario's `[pneumatics]` table).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PneumaticParams {
    /// Ambient (exhaust) pressure [Pa absolute].
    pub atmospheric_pressure_pa: f64,
    /// Gas model.
    pub gas: GasParams,
    /// Pressure regulator.
    pub regulator: RegulatorParams,
    /// Intermediate supply tank.
    pub supply_tank: SupplyTankParams,
    /// Both chambers.
    pub chamber: ChamberParams,
    /// Tank -> chamber valves (both sides).
    pub supply_valve: SolenoidValveParams,
    /// Chamber -> atmosphere valves (both sides).
    pub exhaust_valve: SolenoidValveParams,
    /// Pressures to bending moment.
    pub actuation: ActuationParams,
    /// Longest internal implicit step [s] (accuracy, not stability). Default 0.25 ms.
    pub max_substep_s: f64,
}

impl Default for PneumaticParams {
    fn default() -> Self {
        Self {
            atmospheric_pressure_pa: STANDARD_ATMOSPHERE_PA,
            gas: GasParams::default(),
            regulator: RegulatorParams::default(),
            supply_tank: SupplyTankParams::default(),
            chamber: ChamberParams::default(),
            supply_valve: SolenoidValveParams::default(),
            exhaust_valve: SolenoidValveParams::default(),
            actuation: ActuationParams::default(),
            max_substep_s: 2.5e-4,
        }
    }
}

impl PneumaticParams {
    /// Checks every field; the error names the scenario key (`pneumatics.<table>.<field>`).
    pub fn validate(&self) -> Result<(), SimError> {
        let p_atm = self.atmospheric_pressure_pa;
        if !(p_atm.is_finite() && p_atm > 0.0) {
            return Err(SimError::invalid(
                "pneumatics.atmospheric_pressure_pa",
                p_atm,
                "> 0 Pa",
            ));
        }
        self.gas.validate("pneumatics.gas")?;
        self.regulator.validate("pneumatics.regulator")?;
        self.supply_tank.validate("pneumatics.supply_tank")?;
        self.chamber.validate("pneumatics.chamber", p_atm)?;
        self.supply_valve.validate("pneumatics.supply_valve")?;
        self.exhaust_valve.validate("pneumatics.exhaust_valve")?;
        self.actuation.validate("pneumatics.actuation")?;
        if !(self.max_substep_s.is_finite() && self.max_substep_s > 0.0) {
            return Err(SimError::invalid(
                "pneumatics.max_substep_s",
                self.max_substep_s,
                "> 0 s",
            ));
        }
        Ok(())
    }
}

/// Which chamber.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Pressurising it bends towards positive sensor angle.
    Left,
    /// Pressurising it bends towards negative sensor angle.
    Right,
}

/// A snapshot for recording.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PneumaticState {
    pub time_s: f64,
    pub regulator_set_gauge_pa: f64,
    pub regulator_output_gauge_pa: f64,
    pub tank_gauge_pa: f64,
    pub left_gauge_pa: f64,
    pub right_gauge_pa: f64,
    /// Actual (delayed) valve states.
    pub valves: [bool; 4],
    pub active_moment_n_m: f64,
}

/// Node numbers in the gas network.
const TANK: usize = 0;
const LEFT: usize = 1;
const RIGHT: usize = 2;
/// Valve numbers: the fields of [`ValvePattern`] in order.
const LEFT_SUPPLY: usize = 0;
const LEFT_EXHAUST: usize = 1;
const RIGHT_SUPPLY: usize = 2;
const RIGHT_EXHAUST: usize = 3;

/// The pneumatic system's state and its stepping.
#[derive(Debug, Clone)]
pub struct PneumaticSystem {
    params: PneumaticParams,
    time_s: f64,
    regulator: Regulator,
    valves: [SolenoidValve; 4],
    /// Absolute pressures of tank, left, right [Pa].
    pressures_pa: [f64; 3],
    /// Gas masses of tank, left, right [kg] (integrated flows).
    masses_kg: [f64; 3],
    /// Net mass delivered by the regulator since the start [kg].
    supplied_mass_kg: f64,
    /// Mass vented through the exhaust valves since the start [kg].
    vented_mass_kg: f64,
}

impl PneumaticSystem {
    /// A system at rest: tank at the set pressure of `regulator.initial_command`, chambers
    /// vented to atmosphere, all valves closed, time 0.
    pub fn new(params: PneumaticParams) -> Result<Self, SimError> {
        params.validate()?;
        let regulator = Regulator::new(params.regulator)?;
        let p_atm = params.atmospheric_pressure_pa;
        let pressures_pa = [p_atm + regulator.output_gauge_pa(), p_atm, p_atm];
        let rt = params.gas.gas_constant_j_kg_k * params.gas.temperature_k;
        let volumes = [
            params.supply_tank.volume_m3,
            params.chamber.volume_m3(pressures_pa[LEFT], p_atm),
            params.chamber.volume_m3(pressures_pa[RIGHT], p_atm),
        ];
        let masses_kg = [0, 1, 2].map(|i| pressures_pa[i] * volumes[i] / rt);
        let valves = [
            SolenoidValve::new(params.supply_valve),
            SolenoidValve::new(params.exhaust_valve),
            SolenoidValve::new(params.supply_valve),
            SolenoidValve::new(params.exhaust_valve),
        ];
        Ok(Self {
            params,
            time_s: 0.0,
            regulator,
            valves,
            pressures_pa,
            masses_kg,
            supplied_mass_kg: 0.0,
            vented_mass_kg: 0.0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PneumaticParams {
        &self.params
    }

    /// Advances by `dt_s` with the regulator `command` and the commanded `valves` held over
    /// the step (both applied at the step's start; valves switch after their delays).
    pub fn step(&mut self, dt_s: f64, command: f64, valves: ValvePattern) -> Result<(), SimError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(SimError::invalid(
                "pneumatics.dt_s",
                dt_s,
                "finite and > 0 s",
            ));
        }
        self.regulator.set_command(command)?;
        let t0 = self.time_s;
        let t_end = t0 + dt_s;
        let commanded = [
            valves.left_supply_open,
            valves.left_exhaust_open,
            valves.right_supply_open,
            valves.right_exhaust_open,
        ];
        for (valve, open) in self.valves.iter_mut().zip(commanded) {
            valve.command(t0, open);
        }
        let mut t = t0;
        // Sub-intervals end at switching events, so each implicit step sees fixed valves.
        let min_interval = 1e-12 * dt_s.max(1.0);
        while t_end - t > min_interval {
            for valve in &mut self.valves {
                valve.advance_to(t);
            }
            let mut t_next = t_end.min(t + self.params.max_substep_s);
            for valve in &self.valves {
                if let Some(ts) = valve.next_switch_time_s()
                    && ts > t
                    && ts < t_next
                {
                    t_next = ts;
                }
            }
            self.advance_gas(t, t_next - t)?;
            t = t_next;
        }
        for valve in &mut self.valves {
            valve.advance_to(t_end);
        }
        self.time_s = t_end;
        Ok(())
    }

    /// One implicit update of the gas over `h` with the current valve states.
    fn advance_gas(&mut self, t: f64, h: f64) -> Result<(), SimError> {
        self.regulator.advance(h);
        let p_atm = self.params.atmospheric_pressure_pa;
        let storages = [
            self.params.supply_tank.storage(p_atm),
            self.params.chamber.storage(p_atm),
            self.params.chamber.storage(p_atm),
        ];
        // Link 0 is always the regulator; the rest are the open valves.
        let mut links = vec![Link {
            a: Port::Fixed(p_atm + self.regulator.output_gauge_pa()),
            b: Port::Volume(TANK),
            orifice: self.params.regulator.output,
        }];
        let mut link_valve = vec![None];
        let ends = [
            (Port::Volume(TANK), Port::Volume(LEFT)),
            (Port::Volume(LEFT), Port::Fixed(p_atm)),
            (Port::Volume(TANK), Port::Volume(RIGHT)),
            (Port::Volume(RIGHT), Port::Fixed(p_atm)),
        ];
        for (k, valve) in self.valves.iter().enumerate() {
            if valve.is_open() {
                links.push(Link {
                    a: ends[k].0,
                    b: ends[k].1,
                    orifice: valve.params().orifice,
                });
                link_valve.push(Some(k));
            }
        }
        let mut p = self.pressures_pa;
        let moved = network::step(&storages, &links, &self.params.gas, &mut p, h).map_err(|e| {
            SimError::Diverged {
                time_s: t,
                cause: e.cause,
            }
        })?;
        if !p.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(SimError::Diverged {
                time_s: t + h,
                cause: format!("non-physical pneumatic pressures {p:?} Pa"),
            });
        }
        self.pressures_pa = p;
        for (link, (mass, valve)) in links.iter().zip(moved.iter().zip(&link_valve)) {
            if let Port::Volume(i) = link.a {
                self.masses_kg[i] -= mass;
            }
            if let Port::Volume(j) = link.b {
                self.masses_kg[j] += mass;
            }
            match valve {
                None => self.supplied_mass_kg += mass,
                Some(LEFT_EXHAUST | RIGHT_EXHAUST) => self.vented_mass_kg += mass,
                Some(_) => {}
            }
        }
        Ok(())
    }

    /// Simulated time [s].
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The regulator (set-point and lagged output).
    pub fn regulator(&self) -> &Regulator {
        &self.regulator
    }

    /// Tank pressure [Pa absolute].
    pub fn tank_pressure_pa(&self) -> f64 {
        self.pressures_pa[TANK]
    }

    /// Tank pressure [Pa gauge].
    pub fn tank_gauge_pa(&self) -> f64 {
        self.pressures_pa[TANK] - self.params.atmospheric_pressure_pa
    }

    /// Chamber pressure [Pa absolute].
    pub fn chamber_pressure_pa(&self, side: Side) -> f64 {
        match side {
            Side::Left => self.pressures_pa[LEFT],
            Side::Right => self.pressures_pa[RIGHT],
        }
    }

    /// Chamber pressure [Pa gauge].
    pub fn chamber_gauge_pa(&self, side: Side) -> f64 {
        self.chamber_pressure_pa(side) - self.params.atmospheric_pressure_pa
    }

    /// Chamber volume [m^3] at its current pressure.
    pub fn chamber_volume_m3(&self, side: Side) -> f64 {
        self.params.chamber.volume_m3(
            self.chamber_pressure_pa(side),
            self.params.atmospheric_pressure_pa,
        )
    }

    /// Whether a valve is actually open now (after its delay).
    pub fn valve_open(&self, side: Side, supply: bool) -> bool {
        let k = match (side, supply) {
            (Side::Left, true) => LEFT_SUPPLY,
            (Side::Left, false) => LEFT_EXHAUST,
            (Side::Right, true) => RIGHT_SUPPLY,
            (Side::Right, false) => RIGHT_EXHAUST,
        };
        self.valves[k].is_open()
    }

    /// Active lateral bending moment on the actuated section [N m] (positive: towards
    /// positive sensor angle; left chamber pressurised -> positive).
    pub fn active_moment_n_m(&self) -> f64 {
        self.params.actuation.moment_n_m(
            self.chamber_gauge_pa(Side::Left),
            self.chamber_gauge_pa(Side::Right),
        )
    }

    /// Pressure-dependent added flexural stiffness of the actuated section [N m^2].
    pub fn active_stiffening_n_m2(&self) -> f64 {
        self.params.actuation.stiffening_n_m2(
            self.chamber_gauge_pa(Side::Left),
            self.chamber_gauge_pa(Side::Right),
        )
    }

    /// Gas mass in tank + chambers [kg] (integrated flows).
    pub fn gas_mass_kg(&self) -> f64 {
        self.masses_kg.iter().sum()
    }

    /// Gas mass in the tank and the two chambers [kg].
    pub fn node_masses_kg(&self) -> [f64; 3] {
        self.masses_kg
    }

    /// Net mass the regulator delivered since the start [kg].
    pub fn supplied_mass_kg(&self) -> f64 {
        self.supplied_mass_kg
    }

    /// Mass vented to atmosphere since the start [kg].
    pub fn vented_mass_kg(&self) -> f64 {
        self.vented_mass_kg
    }

    /// A snapshot for recording.
    pub fn state(&self) -> PneumaticState {
        PneumaticState {
            time_s: self.time_s,
            regulator_set_gauge_pa: self.regulator.set_pressure_gauge_pa(),
            regulator_output_gauge_pa: self.regulator.output_gauge_pa(),
            tank_gauge_pa: self.tank_gauge_pa(),
            left_gauge_pa: self.chamber_gauge_pa(Side::Left),
            right_gauge_pa: self.chamber_gauge_pa(Side::Right),
            valves: [0, 1, 2, 3].map(|k| self.valves[k].is_open()),
            active_moment_n_m: self.active_moment_n_m(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pattern(ls: bool, le: bool, rs: bool, re: bool) -> ValvePattern {
        ValvePattern {
            left_supply_open: ls,
            left_exhaust_open: le,
            right_supply_open: rs,
            right_exhaust_open: re,
        }
    }

    /// Gas mass from the pressures alone (ideal gas, isothermal): m = p V(p) / (R T).
    fn mass_from_pressures(s: &PneumaticSystem) -> f64 {
        let p = s.params();
        let rt = p.gas.gas_constant_j_kg_k * p.gas.temperature_k;
        s.tank_pressure_pa() * p.supply_tank.volume_m3 / rt
            + s.chamber_pressure_pa(Side::Left) * s.chamber_volume_m3(Side::Left) / rt
            + s.chamber_pressure_pa(Side::Right) * s.chamber_volume_m3(Side::Right) / rt
    }

    #[test]
    fn gas_mass_is_conserved_between_tank_and_chambers_with_exhausts_closed() {
        let mut params = PneumaticParams::default();
        params.regulator.initial_command = 1.0;
        let mut s = PneumaticSystem::new(params).expect("valid");
        let m0 = mass_from_pressures(&s);
        // Both supplies open, no vent; the regulator also feeds the tank: the balance is
        // m(t) - m(0) = regulator inflow, to the Newton tolerance over 8000 implicit steps.
        for k in 0..2000 {
            let v = pattern(k < 1000, false, k >= 300, false);
            s.step(1e-3, 1.0, v).expect("step");
        }
        let m1 = mass_from_pressures(&s);
        assert_eq!(s.vented_mass_kg(), 0.0);
        let imbalance = (m1 - m0 - s.supplied_mass_kg()).abs();
        assert!(
            imbalance < 1e-10 * m0,
            "imbalance {imbalance:e} kg of {m0:e}"
        );
        assert!((s.gas_mass_kg() - m1).abs() < 1e-10 * m0);
    }

    #[test]
    fn closed_exchange_between_tank_and_one_chamber_conserves_mass_exactly() {
        // Regulator conductance zero: tank + chambers form a closed system.
        let mut params = PneumaticParams::default();
        params.regulator.initial_command = 1.0;
        params.regulator.output.sonic_conductance_m3_per_s_pa = 0.0;
        let mut s = PneumaticSystem::new(params).expect("valid");
        let m0 = mass_from_pressures(&s);
        for _ in 0..500 {
            s.step(1e-3, 0.0, pattern(true, false, true, false))
                .expect("step");
        }
        let m1 = mass_from_pressures(&s);
        assert!((m1 - m0).abs() < 1e-13 * m0, "{m0:e} -> {m1:e}");
        // And the three volumes equalised.
        let pt = s.tank_pressure_pa();
        assert!((s.chamber_pressure_pa(Side::Left) - pt).abs() < 1e-3);
        assert!((s.chamber_pressure_pa(Side::Right) - pt).abs() < 1e-3);
    }

    #[test]
    fn steady_pressures_equal_the_regulator_set_point() {
        let mut s = PneumaticSystem::new(PneumaticParams::default()).expect("valid");
        for _ in 0..4000 {
            s.step(1e-3, 0.8, pattern(true, false, false, true))
                .expect("step");
        }
        let set = 2.0e5;
        assert!(
            (s.tank_gauge_pa() - set).abs() < 1.0,
            "{}",
            s.tank_gauge_pa()
        );
        assert!((s.chamber_gauge_pa(Side::Left) - set).abs() < 1.0);
        assert!(s.chamber_gauge_pa(Side::Right).abs() < 1.0);
        assert!(s.active_moment_n_m() > 0.0);
    }

    #[test]
    fn one_ms_and_tenth_ms_steps_are_stable_and_agree() {
        let run = |dt: f64, sub: f64| {
            let mut params = PneumaticParams {
                max_substep_s: sub,
                ..PneumaticParams::default()
            };
            params.regulator.initial_command = 1.0;
            let mut s = PneumaticSystem::new(params).expect("valid");
            let n = (0.2 / dt).round() as usize;
            let mut peak: f64 = 0.0;
            for k in 0..n {
                let on = (k as f64 * dt) < 0.1;
                s.step(dt, 1.0, pattern(on, !on, false, true))
                    .expect("step");
                peak = peak.max(s.chamber_gauge_pa(Side::Left));
            }
            (s.chamber_gauge_pa(Side::Left), peak, s.tank_gauge_pa())
        };
        let fine = run(1e-4, 1e-4);
        let coarse = run(1e-3, 1e-3);
        assert!(fine.1 > 2.0e5 && fine.1 <= 2.5e5 + 1.0, "{fine:?}");
        assert!(
            (coarse.1 - fine.1).abs() < 0.01 * fine.1,
            "{coarse:?} vs {fine:?}"
        );
        assert!(coarse.0.abs() < 100.0 && fine.0.abs() < 100.0);
        assert!((coarse.2 - fine.2).abs() < 0.01 * fine.2);
    }

    #[test]
    fn polytropic_chamber_fills_faster_in_pressure_and_keeps_flow_balance() {
        let fill = |n: f64| {
            let mut params = PneumaticParams::default();
            params.gas.polytropic_index = n;
            params.regulator.initial_command = 1.0;
            params.supply_valve.opening_delay_s = 0.0;
            let mut s = PneumaticSystem::new(params).expect("valid");
            for _ in 0..30 {
                s.step(1e-4, 1.0, pattern(true, false, false, false))
                    .expect("step");
            }
            let balance = s.gas_mass_kg() - s.supplied_mass_kg();
            (s.chamber_gauge_pa(Side::Left), balance)
        };
        let (iso, b_iso) = fill(1.0);
        let (adiabatic, b_ad) = fill(1.4);
        assert!(adiabatic > iso, "{adiabatic} <= {iso}");
        assert!((b_iso - b_ad).abs() < 1e-15);
    }

    #[test]
    fn invalid_parameters_are_named_and_nan_commands_rejected() {
        let mut params = PneumaticParams::default();
        params.chamber.cavity_volume_m3 = -1.0;
        let e = PneumaticSystem::new(params).expect_err("negative volume");
        assert!(
            e.to_string()
                .contains("pneumatics.chamber.cavity_volume_m3"),
            "{e}"
        );
        let mut s = PneumaticSystem::new(PneumaticParams::default()).expect("valid");
        let e = s
            .step(1e-3, f64::NAN, ValvePattern::default())
            .expect_err("NaN");
        assert!(e.to_string().contains("regulator.command"));
        assert!(s.step(0.0, 0.5, ValvePattern::default()).is_err());
    }
}
