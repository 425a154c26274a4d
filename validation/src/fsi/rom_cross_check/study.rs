//! The cross-check as a study: both models on the prescribed motion at chosen speeds, grid,
//! periods and amplitude, each speed a row with the linear theories beside it, and no pass or
//! fail. It is how the figures the case sources quote (resolution and amplitude dependence)
//! are measured again after a change to either model (docs/validation/rom-cross-check.md §6).

use super::SPEEDS_M_S;
use super::kinematics::Motion;
use super::measurement::{Setup, full, quick, run, wrap};
use flowtank_fsi::Water;
use flowtank_fsi::lbm::Placement;
use serde::Serialize;
use std::fmt::Write;

/// What a study runs: the cases' motion at `tip_amplitude_m` on `setup` at each speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// Tip half-amplitude [m] (the cases: 0.04, and 0.004 for the small-amplitude one).
    pub tip_amplitude_m: f64,
    /// Grid, test-section length and periods.
    pub setup: Setup,
    /// Free-stream speeds [m/s].
    pub speeds_m_s: Vec<f64>,
}

impl Study {
    /// The cases' study: the robot's amplitude (40 mm) at the five tank speeds on the quick
    /// (150 cells across, 2 + 2 periods) or the full (300 cells, 2 + 4 periods) grid.
    #[must_use]
    pub fn new(quick_grid: bool) -> Self {
        Self {
            tip_amplitude_m: 0.04,
            setup: if quick_grid { quick() } else { full() },
            speeds_m_s: SPEEDS_M_S.to_vec(),
        }
    }

    /// Checks what a caller may have set.
    ///
    /// # Errors
    /// The offending field, named, with its value.
    pub fn check(&self) -> Result<(), String> {
        if !(self.tip_amplitude_m.is_finite() && self.tip_amplitude_m >= 0.0) {
            return Err(format!(
                "tip_amplitude_m = {}: a finite amplitude >= 0",
                self.tip_amplitude_m
            ));
        }
        if self.speeds_m_s.is_empty() {
            return Err("speeds_m_s: at least one speed".to_owned());
        }
        if let Some(u) = self
            .speeds_m_s
            .iter()
            .find(|u| !(u.is_finite() && **u >= 0.0))
        {
            return Err(format!("speeds_m_s: {u} is not a finite speed >= 0"));
        }
        if self.setup.cells_across == 0 {
            return Err("cells_across = 0: at least one cell".to_owned());
        }
        if self.setup.measured_periods == 0 {
            return Err("measured_periods = 0: at least one period to fit".to_owned());
        }
        if !(self.setup.length_m.is_finite() && self.setup.length_m > 0.0) {
            return Err(format!(
                "length_m = {}: a finite test-section length > 0",
                self.setup.length_m
            ));
        }
        Ok(())
    }
}

/// One speed of a study: both models' forces and the linear theories at that speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StudyRow {
    /// Free stream [m/s].
    pub speed_m_s: f64,
    /// Tip half-amplitude [m].
    pub tip_amplitude_m: f64,
    /// Lattice cell [m].
    pub dx_m: f64,
    /// Mean thrust of the reduced-order model [N].
    pub rom_thrust_n: f64,
    /// Mean thrust of the lattice tank [N].
    pub lbm_thrust_n: f64,
    /// Amplitude of the fundamental of the ROM's lateral force [N].
    pub rom_lateral_amplitude_n: f64,
    /// The same of the lattice tank [N].
    pub lbm_lateral_amplitude_n: f64,
    /// RMS of the ROM's lateral force about its mean [N].
    pub rom_lateral_rms_n: f64,
    /// The same of the lattice tank [N].
    pub lbm_lateral_rms_n: f64,
    /// Mean lateral force, reduced-order model [N].
    pub rom_lateral_mean_n: f64,
    /// Mean lateral force, lattice tank [N] (a deflected wake: the 2D symmetry breaking).
    pub lbm_lateral_mean_n: f64,
    /// Phase of the ROM's lateral fundamental minus the tip displacement's [deg].
    pub rom_lateral_phase_deg: f64,
    /// The same of the lattice tank [deg].
    pub lbm_lateral_phase_deg: f64,
    /// Strip (elongated-body) theory's lateral amplitude [N].
    pub strip_theory_n: f64,
    /// Plate theory's lateral amplitude [N].
    pub plate_theory_n: f64,
    /// Lateral amplitude ratio LBM / ROM.
    pub amplitude_ratio_lbm_over_rom: f64,
    /// The theories' ratio plate / strip.
    pub theory_ratio: f64,
    /// Lateral phase LBM minus ROM [deg].
    pub phase_lbm_minus_rom_deg: f64,
    /// The theories' phase, arg(plate / strip) [deg].
    pub theory_phase_deg: f64,
    /// Worst relative no-slip error of the tank's markers over the measured periods.
    pub no_slip_error: f64,
    /// Worst momentum-balance error of the tank's coupling over the run.
    pub momentum_balance_error: f64,
    /// Lattice steps per body step.
    pub lattice_steps_per_body_step: u64,
    /// Wall time of the lattice tank [s].
    pub lbm_wall_s: f64,
    /// Wall time of the reduced-order model [s].
    pub rom_wall_s: f64,
}

/// Runs `study` on `placement`, one row per speed in order.
///
/// # Errors
/// [`Study::check`]'s message, the default fish's set-up, or a model's error (set-up or
/// divergence) naming the speed.
pub fn run_study(study: &Study, placement: &Placement) -> Result<Vec<StudyRow>, String> {
    study.check()?;
    let motion = Motion {
        tip_amplitude_m: study.tip_amplitude_m,
        ..Motion::default_fish()?
    };
    let rho = Water::default().density_kg_m3;
    study
        .speeds_m_s
        .iter()
        .map(|&speed| {
            let m = run(&motion, speed, &study.setup, placement)
                .map_err(|e| format!("rom cross-check study at {speed} m/s: {e}"))?;
            let t = motion.linear_theory(speed, rho);
            Ok(StudyRow {
                speed_m_s: speed,
                tip_amplitude_m: motion.tip_amplitude_m,
                dx_m: m.dx_m,
                rom_thrust_n: m.rom.thrust_n,
                lbm_thrust_n: m.lbm.thrust_n,
                rom_lateral_amplitude_n: m.rom.lateral_amplitude_n,
                lbm_lateral_amplitude_n: m.lbm.lateral_amplitude_n,
                rom_lateral_rms_n: m.rom.lateral_rms_n,
                lbm_lateral_rms_n: m.lbm.lateral_rms_n,
                rom_lateral_mean_n: m.rom.lateral_mean_n,
                lbm_lateral_mean_n: m.lbm.lateral_mean_n,
                rom_lateral_phase_deg: m.rom.lateral_phase_rad.to_degrees(),
                lbm_lateral_phase_deg: m.lbm.lateral_phase_rad.to_degrees(),
                strip_theory_n: t.strip.norm(),
                plate_theory_n: t.plate.norm(),
                amplitude_ratio_lbm_over_rom: m.lbm.lateral_amplitude_n / m.rom.lateral_amplitude_n,
                theory_ratio: t.ratio(),
                phase_lbm_minus_rom_deg: wrap(m.lbm.lateral_phase_rad - m.rom.lateral_phase_rad)
                    .to_degrees(),
                theory_phase_deg: t.phase_rad().to_degrees(),
                no_slip_error: m.no_slip_error,
                momentum_balance_error: m.momentum_balance_error,
                lattice_steps_per_body_step: m.lattice_steps_per_body_step,
                lbm_wall_s: m.wall_s[0],
                rom_wall_s: m.wall_s[1],
            })
        })
        .collect()
}

/// The rows as a text table: one line per speed, the ROM and LBM figures side by side with
/// the theories'.
#[must_use]
pub fn study_table(rows: &[StudyRow]) -> String {
    let mut out = format!(
        "{:>7} {:>6} {:>6} | {:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} | {:>7} {:>7} | {:>6} {:>6} | {:>7} {:>7} | {:>8} {:>8}\n",
        "U cm/s",
        "A mm",
        "dx mm",
        "T rom N",
        "T lbm N",
        "Fy rom",
        "strip",
        "Fy lbm",
        "plate",
        "<Fy>rom",
        "<Fy>lbm",
        "ratio",
        "theory",
        "dphi",
        "theory",
        "no-slip",
        "wall s"
    );
    for r in rows {
        // infallible: writing to a String
        let _ = writeln!(
            out,
            "{:>7.2} {:>6.1} {:>6.2} | {:>8.4} {:>8.4} | {:>8.4} {:>8.4} {:>8.4} {:>8.4} | {:>7.4} {:>7.4} | {:>6.2} {:>6.2} | {:>7.1} {:>7.1} | {:>8.2e} {:>8.1}",
            100.0 * r.speed_m_s,
            1e3 * r.tip_amplitude_m,
            1e3 * r.dx_m,
            r.rom_thrust_n,
            r.lbm_thrust_n,
            r.rom_lateral_amplitude_n,
            r.strip_theory_n,
            r.lbm_lateral_amplitude_n,
            r.plate_theory_n,
            r.rom_lateral_mean_n,
            r.lbm_lateral_mean_n,
            r.amplitude_ratio_lbm_over_rom,
            r.theory_ratio,
            r.phase_lbm_minus_rom_deg,
            r.theory_phase_deg,
            r.no_slip_error,
            r.lbm_wall_s + r.rom_wall_s
        );
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;
    use crate::lbm::Backend;

    #[test]
    fn the_study_names_the_field_it_refuses() {
        let good = Study::new(true);
        assert_eq!(good.check(), Ok(()));
        let mut s = good.clone();
        s.speeds_m_s = vec![0.1, f64::NAN];
        assert!(s.check().unwrap_err().contains("speeds_m_s"));
        let mut s = good.clone();
        s.setup.measured_periods = 0;
        assert!(s.check().unwrap_err().contains("measured_periods"));
        let mut s = good.clone();
        s.tip_amplitude_m = -1.0;
        assert!(s.check().unwrap_err().contains("tip_amplitude_m"));
        let mut s = good;
        s.speeds_m_s.clear();
        assert!(
            run_study(&s, &Backend::cpu().single)
                .unwrap_err()
                .contains("speeds_m_s")
        );
    }

    #[test]
    fn a_coarse_study_gives_one_row_per_speed_with_its_theory() {
        let study = Study {
            setup: Setup {
                cells_across: 40,
                length_m: 0.6,
                startup_periods: 1,
                measured_periods: 1,
            },
            speeds_m_s: vec![0.0, 0.1],
            ..Study::new(true)
        };
        let rows = run_study(&study, &Backend::cpu().single).unwrap();
        assert_eq!(rows.len(), 2);
        let motion = Motion::default_fish().unwrap();
        for (r, u) in rows.iter().zip([0.0, 0.1]) {
            assert_eq!(r.speed_m_s, u);
            let t = motion.linear_theory(u, Water::default().density_kg_m3);
            assert_eq!(r.theory_ratio, t.ratio());
            assert!(r.rom_lateral_amplitude_n > 0.0 && r.lbm_lateral_amplitude_n > 0.0);
        }
        let table = study_table(&rows);
        println!("{table}");
        assert_eq!(table.lines().count(), 3, "{table}");
    }
}
