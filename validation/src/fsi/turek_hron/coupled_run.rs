//! The coupled run: the lattice and the immersed bar stepped together, the enclosed fluid's
//! inertia added back, the rod held, loaded and kept planar, one [`Sample`] per rod step.

use super::measurement::{History, Sample};
use super::planar::planar;
use super::setup::{Coupling, Setup};
use super::{FLUID_DENSITY_KG_M3, POINT_A_M};
use flowtank_fsi::BodyView;
use flowtank_fsi::coupling::CouplingReport;
use flowtank_fsi::coupling::rod::{AddedMassCorrection, ImmersedRod, LatticeFrame};
use flowtank_fsi::lbm::{Checkpoint, LatticeSolver, Placement};
use flowtank_sim::rod::{Rod, RodState};
use std::time::Instant;

/// Runs the coupled bar for `setup.duration_s`.
///
/// # Errors
/// The lattice's or the rod's set-up checks, a marker outside the lattice, a diverged lattice
/// or rod (the message names the time).
pub fn simulate(placement: &Placement, setup: &Setup) -> Result<History, String> {
    let started = Instant::now();
    let n = setup.lattice_steps_per_rod_step;
    if n < 2 {
        return Err(format!(
            "lattice steps per rod step = {n}: at least 2 (direct forcing's period-2 oscillation)"
        ));
    }
    let mut lattice = setup
        .channel()
        .build(placement)
        .map_err(|e| format!("lattice: {e}"))?;
    let mut rod = setup.rod()?;
    let nodes = rod.element_count() + 1;
    let (dx, dt) = (setup.dx_m(), setup.dt_s());
    let frame = LatticeFrame {
        origin_m: [0.0, 0.0],
        dx_m: dx,
        dt_s: dt,
        density_kg_m3: FLUID_DENSITY_KG_M3,
    };
    let mut immersed = ImmersedRod::new(nodes, setup.section, setup.forcing, frame)
        .map_err(|e| format!("immersed bar: {e}"))?;
    let mut correction = AddedMassCorrection::default();
    let heights = vec![1.0; nodes];
    let scale = FLUID_DENSITY_KG_M3 * dx * dx * dx / (dt * dt);
    let dt_b = dt * n as f64;
    let rod_steps = (setup.duration_s / dt_b).round() as usize;
    let check_every = (2000 / n).max(1) as usize;
    let mut history = History {
        samples: Vec::with_capacity(rod_steps),
        lattice_steps: 0,
        worst_no_slip: 0.0,
        worst_balance: 0.0,
        markers: 0,
        wall_s: 0.0,
        passes: [1.0; 2],
        unconverged: (0, 0.0),
    };
    let m_a = setup.added_mass_kg_m;
    let m_enc = setup.enclosed_fluid_kg_m();
    let element = rod.element_length_m();
    let share = |i: usize| {
        if i == 0 || i + 1 == nodes {
            0.5 * element
        } else {
            element
        }
    };
    let mut previous: Option<Vec<[f64; 3]>> = None;
    let mut passes = (0_usize, 0_usize);
    // the lattice's saved state, kept across steps so that saving reuses its memory
    let mut checkpoint: Option<Checkpoint> = None;
    for step in 0..rod_steps {
        let t = rod.time_s();
        let start = rod.state().clone();
        let mut bar_pass = Pass {
            lattice: lattice.as_mut(),
            immersed: &mut immersed,
            correction: &mut correction,
            heights: &heights,
            steps: n,
            dt_b,
            added_mass_kg_m: if setup.correct_added_mass { m_a } else { 0.0 },
            enclosed_kg_m: m_enc,
            share: &share,
            held: t + 0.5 * dt_b < setup.hold_s,
        };
        let (given, out, count) = match setup.coupling {
            Coupling::SubIterated {
                tolerance,
                max_iterations,
            } if !bar_pass.held => {
                let it = sub_iterate(
                    &mut bar_pass,
                    &mut rod,
                    &start,
                    previous.as_deref(),
                    tolerance,
                    max_iterations,
                    &mut checkpoint,
                )?;
                if !it.converged {
                    history.unconverged.0 += 1;
                    history.unconverged.1 = history.unconverged.1.max(it.residual);
                }
                (it.given, it.out, it.passes)
            }
            _ => {
                let given = start.velocities_m_s.clone();
                let out = bar_pass.run(&mut rod, &start, &given, previous.as_deref())?;
                (given, out, 1)
            }
        };
        passes = (passes.0 + count, passes.1.max(count));
        previous = Some(given);
        let (report, enclosed) = (out.report, out.enclosed_n);
        history.worst_no_slip = history.worst_no_slip.max(report.no_slip_error);
        history.worst_balance = history.worst_balance.max(report.momentum_balance_error);
        history.markers = report.markers;
        let cylinder = lattice
            .mean_obstacle_forces()
            .map_err(|e| format!("lattice at t = {t:.4} s: {e}"))?
            .first()
            .copied()
            .unwrap_or([0.0; 2]);
        // what the bar's markers put into the cylinder is internal to the benchmark's body
        // (cylinder and bar): the force on it is the cylinder's exchange, the bar's and that
        let bar = [
            report.force_per_depth_n_m[0] + enclosed[0] + report.absorbed_per_depth_n_m[0],
            report.force_per_depth_n_m[1] + enclosed[1] + report.absorbed_per_depth_n_m[1],
        ];
        let tip = rod.tip_position_m();
        let sample = Sample {
            time_s: rod.time_s(),
            displacement_m: [tip[0] - POINT_A_M[0], tip[1] - POINT_A_M[1]],
            force_n: [cylinder[0] * scale + bar[0], cylinder[1] * scale + bar[1]],
            bar_n: bar,
        };
        let sane = sample
            .displacement_m
            .iter()
            .all(|u| u.is_finite() && u.abs() < 0.5)
            && sample.force_n.iter().all(|f| f.is_finite());
        if !sane {
            return Err(format!(
                "diverged at t = {:.4} s (tip displacement {:?} m, force {:?} N/m)",
                sample.time_s, sample.displacement_m, sample.force_n
            ));
        }
        history.samples.push(sample);
        if (step + 1) % check_every == 0
            && !lattice
                .is_finite()
                .map_err(|e| format!("lattice at t = {t:.4} s: {e}"))?
        {
            return Err(format!("the lattice diverged by t = {:.4} s", rod.time_s()));
        }
    }
    history.lattice_steps = lattice.steps();
    history.wall_s = started.elapsed().as_secs_f64();
    history.passes = [passes.0 as f64 / rod_steps.max(1) as f64, passes.1 as f64];
    Ok(history)
}

/// One lattice pass of a rod step and the rod's step after it.
struct Pass<'a> {
    lattice: &'a mut dyn LatticeSolver,
    immersed: &'a mut ImmersedRod,
    correction: &'a mut AddedMassCorrection,
    heights: &'a [f64],
    steps: u64,
    /// The rod's step [s].
    dt_b: f64,
    added_mass_kg_m: f64,
    enclosed_kg_m: f64,
    share: &'a dyn Fn(usize) -> f64,
    /// The bar is held straight: the rod gets no load.
    held: bool,
}

/// What a [`Pass`] gives.
struct PassOut {
    report: CouplingReport,
    /// The enclosed fluid's inertia added to the markers' force [N/m].
    enclosed_n: [f64; 2],
}

impl Pass<'_> {
    /// The lattice over the rod step with the markers leaving the nodes of `start` at
    /// `velocities`, then `rod` (at `start`) stepped under the force: the markers' plus the
    /// enclosed fluid's inertia, which the markers' force includes (they brought it from the
    /// last step's `previous` velocities to these): `F_hydro = F_IB + m_enc a`, Uhlmann 2005
    /// eq. 32.
    fn run(
        &mut self,
        rod: &mut Rod,
        start: &RodState,
        velocities: &[[f64; 3]],
        previous: Option<&[[f64; 3]]>,
    ) -> Result<PassOut, String> {
        let t = rod.time_s();
        let view = BodyView {
            time_s: t,
            positions_m: &start.positions_m,
            velocities_m_s: velocities,
            heights_m: self.heights,
            frames: None,
        };
        let report = self
            .immersed
            .advance(&mut *self.lattice, &view, self.steps)
            .map_err(|e| format!("coupling at t = {t:.4} s: {e}"))?;
        let mut forces = self.immersed.loads().force_n.clone();
        if self.added_mass_kg_m > 0.0 {
            let m_a = self.added_mass_kg_m;
            self.correction.apply(&view, &|_| m_a, &mut forces);
        }
        let dt_b = self.dt_b;
        let mut enclosed = [0.0; 2];
        if let Some(v0) = previous
            && self.enclosed_kg_m > 0.0
        {
            for (i, (v, v0)) in velocities.iter().zip(v0).enumerate() {
                let m = self.enclosed_kg_m * (self.share)(i);
                for c in 0..2 {
                    let df = m * (v[c] - v0[c]) / dt_b;
                    enclosed[c] += df;
                    forces[i][c] += df;
                }
            }
        }
        if self.held {
            // held straight while the flow starts: unloaded, it stays at rest
            rod.loads_mut().clear();
        } else {
            // the markers' whole wrench: their forces sit on the faces, so their tangential
            // parts also turn the sections (the enclosed fluid's rotary inertia, as small as
            // the bar's own, is left in it)
            let loads = rod.loads_mut();
            loads.force_n.copy_from_slice(&forces);
            loads
                .couple_n_m
                .copy_from_slice(&self.immersed.loads().couple_n_m);
        }
        rod.step()
            .map_err(|e| format!("rod at t = {t:.4} s: {e}"))?;
        if let Some(flat) = planar(rod.state()) {
            rod.set_state(flat)
                .map_err(|e| format!("rod at t = {t:.4} s: {e}"))?;
        }
        Ok(PassOut {
            report,
            enclosed_n: enclosed,
        })
    }
}

/// The outcome of [`sub_iterate`].
struct Iterated {
    /// The velocities the lattice moved the markers at in the pass kept.
    given: Vec<[f64; 3]>,
    out: PassOut,
    passes: usize,
    converged: bool,
    /// The last residual, as a fraction of the nodes' step.
    residual: f64,
}

/// The rod step repeated from `start` (lattice and rod) until the rod's end-of-step nodes
/// agree with those the markers were moved to, within `tolerance` of the nodes' step: the
/// guess starts where the nodes' velocities carry them and is relaxed by Aitken's factor
/// (Küttler & Wall 2008 eqs. 43-44). `checkpoint` holds the lattice's state between steps.
fn sub_iterate(
    pass: &mut Pass<'_>,
    rod: &mut Rod,
    start: &RodState,
    previous: Option<&[[f64; 3]]>,
    tolerance: f64,
    max_iterations: usize,
    checkpoint: &mut Option<Checkpoint>,
) -> Result<Iterated, String> {
    let dt_b = pass.dt_b;
    let t = rod.time_s();
    let saving = match checkpoint.as_mut() {
        Some(c) => pass.lattice.save_into(c),
        None => pass.lattice.checkpoint().map(|c| *checkpoint = Some(c)),
    };
    saving.map_err(|e| format!("lattice at t = {t:.4} s: {e}"))?;
    let Some(checkpoint) = checkpoint.as_ref() else {
        return Err(format!("lattice at t = {t:.4} s: no checkpoint"));
    };
    let saved = rod.clone();
    let x0 = &start.positions_m;
    let mut guess: Vec<[f64; 2]> = x0
        .iter()
        .zip(&start.velocities_m_s)
        .map(|(x, v)| [x[0] + dt_b * v[0], x[1] + dt_b * v[1]])
        .collect();
    let floor = 1e-6 * pass.immersed.frame().dx_m;
    let mut omega = INITIAL_RELAXATION;
    let mut last: Option<Vec<f64>> = None;
    let mut k = 0;
    loop {
        if k > 0 {
            pass.lattice
                .restore(checkpoint)
                .map_err(|e| format!("lattice at t = {t:.4} s: {e}"))?;
            rod.clone_from(&saved);
        }
        // the first pass moves the markers along the nodes' velocities, as the staggered
        // step does (to the bit: not through the guess, whose difference rounds)
        let given: Vec<[f64; 3]> = if k == 0 {
            start.velocities_m_s.clone()
        } else {
            guess
                .iter()
                .zip(x0)
                .map(|(g, x)| [(g[0] - x[0]) / dt_b, (g[1] - x[1]) / dt_b, 0.0])
                .collect()
        };
        let out = pass.run(rod, start, &given, previous)?;
        k += 1;
        let end = &rod.state().positions_m;
        let residual: Vec<f64> = end
            .iter()
            .zip(&guess)
            .flat_map(|(e, g)| [e[0] - g[0], e[1] - g[1]])
            .collect();
        let step_norm = end
            .iter()
            .zip(x0)
            .map(|(e, x)| (e[0] - x[0]).powi(2) + (e[1] - x[1]).powi(2))
            .sum::<f64>()
            .sqrt()
            .max(floor);
        let norm = residual.iter().map(|r| r * r).sum::<f64>().sqrt();
        let fraction = norm / step_norm;
        if !fraction.is_finite() {
            return Err(format!(
                "the sub-iterations diverged at t = {t:.4} s (pass {k})"
            ));
        }
        if fraction <= tolerance || k >= max_iterations {
            return Ok(Iterated {
                given,
                out,
                passes: k,
                converged: fraction <= tolerance,
                residual: fraction,
            });
        }
        if let Some(r0) = &last {
            let (mut num, mut den) = (0.0, 0.0);
            for (r, r0) in residual.iter().zip(r0) {
                let d = r - r0;
                num += r0 * d;
                den += d * d;
            }
            if den > 0.0 {
                omega = -omega * num / den;
            }
        }
        for (g, r) in guess.iter_mut().zip(residual.chunks_exact(2)) {
            g[0] += omega * r[0];
            g[1] += omega * r[1];
        }
        last = Some(residual);
    }
}

/// Aitken's factor for a rod step's first correction (Küttler & Wall 2008 start from a fixed
/// value below 1; each later one follows from the residuals).
const INITIAL_RELAXATION: f64 = 0.5;

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;
    use crate::fsi::turek_hron::fsi2;
    use flowtank_fsi::lbm::Precision;

    const CPU: Placement = Placement::Cpu(Precision::F32);

    #[test]
    fn a_restored_lattice_repeats_its_steps_bit_for_bit() {
        // the channel's whole state (populations, the convective outlet's memory, the inlet,
        // the Bouzidi cylinder's force history, the local forces) must come back
        let mut lattice = fsi2(10, 8, 1.0).channel().build(&CPU).unwrap();
        lattice.run(40).unwrap();
        let saved = lattice.checkpoint().unwrap();
        let forcing = [((40, 20), [1e-5, -2e-5])];
        let mut passes = Vec::new();
        for _ in 0..2 {
            lattice.restore(&saved).unwrap();
            lattice.set_local_forces(&forcing).unwrap();
            lattice.run(25).unwrap();
            let fields = lattice.macroscopic().unwrap();
            let forces = lattice.mean_obstacle_forces().unwrap();
            passes.push((lattice.steps(), fields.ux, fields.uy, fields.rho, forces));
        }
        assert_eq!(passes[0].0, 65);
        assert!(
            passes[0] == passes[1],
            "the second pass differs from the first"
        );
        // saved into the same checkpoint later, it returns to the later state
        let mut saved = saved;
        lattice.save_into(&mut saved).unwrap();
        let later = lattice.macroscopic().unwrap();
        lattice.run(10).unwrap();
        lattice.restore(&saved).unwrap();
        assert_eq!(lattice.steps(), 65);
        assert!(
            lattice.macroscopic().unwrap() == later,
            "save_into kept the earlier state"
        );
        let mut other = fsi2(12, 8, 1.0).channel().build(&CPU).unwrap();
        assert!(
            other.restore(&saved).is_err(),
            "a checkpoint of another size"
        );
    }

    #[test]
    fn one_sub_iterated_pass_is_the_staggered_step() {
        let staggered = fsi2(10, 8, 0.04);
        let once = Setup {
            coupling: Coupling::SubIterated {
                tolerance: 0.0,
                max_iterations: 1,
            },
            ..staggered
        };
        let a = simulate(&CPU, &staggered).unwrap();
        let b = simulate(&CPU, &once).unwrap();
        assert_eq!(a.samples, b.samples);
        assert_eq!(b.passes, [1.0, 1.0]);
    }

    #[test]
    fn the_sub_iterations_meet_their_tolerance() {
        let tight = Setup {
            coupling: Coupling::SubIterated {
                tolerance: 1e-6,
                max_iterations: 40,
            },
            ..fsi2(10, 8, 0.04)
        };
        let h = simulate(&CPU, &tight).unwrap();
        assert_eq!(h.unconverged.0, 0, "{:?}", h.unconverged);
        assert!(h.passes[1] > 1.0, "a step converged without a second pass");
    }
}
