//! The coupled run: the lattice and the immersed bar stepped together, the enclosed fluid's
//! inertia added back, the rod held, loaded and kept planar, one [`Sample`] per rod step.

use super::measurement::{History, Sample};
use super::planar::planar;
use super::setup::Setup;
use super::{FLUID_DENSITY_KG_M3, POINT_A_M};
use flowtank_fsi::BodyView;
use flowtank_fsi::coupling::rod::{AddedMassCorrection, ImmersedRod, LatticeFrame};
use flowtank_fsi::lbm::Placement;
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
    let mut forces = vec![[0.0; 3]; nodes];
    for step in 0..rod_steps {
        let t = rod.time_s();
        let state = rod.state();
        let view = BodyView {
            time_s: t,
            positions_m: &state.positions_m,
            velocities_m_s: &state.velocities_m_s,
            heights_m: &heights,
        };
        let report = immersed
            .advance(lattice.as_mut(), &view, n)
            .map_err(|e| format!("coupling at t = {t:.4} s: {e}"))?;
        forces.copy_from_slice(&immersed.loads().force_n);
        if m_a > 0.0 && setup.correct_added_mass {
            correction.apply(&view, &|_| m_a, &mut forces);
        }
        // the enclosed fluid's inertia, which the markers' force includes (they brought it
        // from the last interval's velocity to this one's): F_hydro = F_IB + m_enc a, Uhlmann
        // 2005 eq. 32, with `a` over the last rod step (the same lag as the markers' force)
        let mut enclosed = [0.0; 2];
        if let Some(v0) = &previous
            && m_enc > 0.0
        {
            for (i, (v, v0)) in state.velocities_m_s.iter().zip(v0).enumerate() {
                let m = m_enc * share(i);
                for c in 0..2 {
                    let df = m * (v[c] - v0[c]) / dt_b;
                    enclosed[c] += df;
                    forces[i][c] += df;
                }
            }
        }
        previous = Some(state.velocities_m_s.clone());
        if t + 0.5 * dt_b < setup.hold_s {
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
                .copy_from_slice(&immersed.loads().couple_n_m);
        }
        rod.step()
            .map_err(|e| format!("rod at t = {t:.4} s: {e}"))?;
        if let Some(flat) = planar(rod.state()) {
            rod.set_state(flat)
                .map_err(|e| format!("rod at t = {t:.4} s: {e}"))?;
        }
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
    Ok(history)
}
