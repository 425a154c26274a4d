//! The fish in the 3D tank (issue 20): the Cosserat rod with its pneumatics, driven open loop
//! by the paper's valve rhythm (1.2 Hz, duty 0.55) at a constant regulator command, its
//! surface (foil, chambers, cuffs, caudal fin) immersed in a D3Q19 tank, the loads back to the
//! rod as force and couple per element. Prints, over the last whole flap period: the tail's
//! lateral amplitude, the body's twist (the torsion angle from the head clamp to the tip, the
//! integral of the rod's twist curvature), the mean thrust and the RMS lateral force the lattice
//! puts on the body, the pitch moment the body puts on the mast (before the F/T sensor), the
//! coupling's no-slip and momentum-balance errors.
//!
//! ```text
//! cargo run --release -p flowtank-cosim --example fish_tank3d -- FIN SPEED_M_S SECONDS DX_MM COMMAND [PRINT_EVERY [BODY_DT_MS]]
//! ```
//!
//! `FIN`: `rect` (the default body's 0.10 x 0.06 m fin) or `AR,EPS` (the preset of that
//! aspect ratio and asymmetry, `sim::fin_planform`, at the default fin's area; the fin's
//! length along the body is set to the planform's). The tank: 0.6 x 0.3 x 0.2 m, free-slip side
//! walls and lid, no-slip floor, the head clamp 0.2 m behind the inlet, centred, at mid-depth;
//! regularised Smagorinsky BGK, f32.

use std::error::Error;
use std::time::Instant;

use flowtank_controller::valves::ValveRhythm;
use flowtank_cosim::apply_flow_loads;
use flowtank_fsi::Water;
use flowtank_fsi::coupling::{LbmTank3, Tank3Params, TankBody3};
use flowtank_fsi::lbm::ChannelFlowParams;
use flowtank_fsi::lbm::channel_flow::OperatorChoice;
use flowtank_seam::Loads;
use flowtank_sim::fin_planform::FinPlanform;
use flowtank_sim::plant::{FishPlant, FishPlantParams};

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |k: usize, default: &str| args.get(k).cloned().unwrap_or_else(|| default.into());
    let fin = arg(0, "rect");
    let speed: f64 = arg(1, "0").parse()?;
    let seconds: f64 = arg(2, "1.7").parse()?;
    let dx_mm: f64 = arg(3, "4").parse()?;
    let command: f64 = arg(4, "1").parse()?;
    let print_every: usize = arg(5, "100").parse()?;
    let body_dt_s: f64 = arg(6, "1").parse::<f64>()? * 1e-3;

    let tank_params = Tank3Params {
        mount_m: Some([0.2, 0.15, 0.1]),
        ..Tank3Params::default()
    };
    let mut params = FishPlantParams::default();
    params.body.time_step_s = body_dt_s;
    params.body.hydrodynamic_added_mass = tank_params.added_mass_stabilisation;
    params.body.hydrodynamic_added_mass_factor = tank_params.added_mass_factor;
    // the water the diffuse interface drags along a sheet: the 4-point kernel's width
    params.body.hydrodynamic_pitch_entrainment_m = 4.0 * dx_mm * 1e-3;
    if fin != "rect" {
        let (ar, eps) = fin
            .split_once(',')
            .ok_or("FIN: rect or AR,EPS (for example 2,-0.5)")?;
        let planform = FinPlanform::preset(ar.parse()?, eps.parse()?, 0.006)?;
        params.body.fin_length_m = planform.length_m();
        params.body.fin_planform = Some(planform);
    }
    let mut plant = FishPlant::new(&params)?;
    let sections = plant.body().element_sections()?;
    let rotary = plant.body().rotary_added_inertia_kg_m();
    let width_m = 0.3;
    let channel = ChannelFlowParams {
        length_m: 0.6,
        width_m,
        cells_across: (width_m / (dx_mm * 1e-3)).round() as usize,
        depth_m: Some(0.2),
        operator: OperatorChoice::RegularizedSmagorinskyBgk,
        sponge_m: [0.03, 0.1],
        duration_s: seconds,
        ..ChannelFlowParams::default()
    };
    let mut tank = LbmTank3::new(
        &channel,
        tank_params,
        TankBody3 {
            sections,
            rotary_added_inertia_kg_m: rotary,
        },
        speed,
        Water::default(),
        params.body.time_step_s,
        8 << 30,
    )?;
    let units = *tank.units();
    println!(
        "fin {fin}, U = {speed} m/s, dx = {dx_mm} mm: {:?} cells, dt_L = {:.3e} s, {} lattice \
         steps per body step, tau = {:.6}",
        tank.channel_flow().dims(),
        units.dt_s,
        tank.lattice_steps_per_body_step(),
        3.0 * units.nu_lattice + 0.5
    );
    let rhythm = ValveRhythm::paper();
    let dt = params.body.time_step_s;
    let steps = (seconds / dt).round() as usize;
    let length = plant.body().rod().length_m();
    let mut loads = Loads::zeros(plant.body().rod().element_count());
    // per body step: time, tip y, twist, thrust, lateral force, pitch torque
    let mut rows: Vec<[f64; 6]> = Vec::with_capacity(steps);
    let start = Instant::now();
    for k in 0..steps {
        let t = k as f64 * dt;
        plant.step_pneumatics(dt, command, rhythm.pattern_at(t))?;
        apply_flow_loads(&mut plant, &mut tank, t, &mut loads)?;
        // the lattice's force on the body over the interval (without the stabilisation's terms)
        let force = tank.last_report().map_or([0.0; 3], |r| r.force_n);
        let roll: f64 = loads.couple_n_m.iter().map(|c| c[0]).sum();
        plant.step_body()?;
        let rod = plant.body().rod();
        let twist = rod.integrated_curvature(0.0, length)?[2];
        let tip = rod.tip_displacement_m();
        // the mast's load from the body, before the F/T sensor's range and filter
        let pitch = rod.mast_load().moment_n_m[1];
        rows.push([t + dt, tip[1], twist, -force[0], force[1], pitch]);
        if (k + 1) % print_every.max(1) == 0 {
            println!(
                "t = {:.3} s: tip y {:+.4} m, twist {:+.5} rad, fluid force [{:+.4}, {:+.4}, {:+.4}] N, roll couple {roll:+.2e} N m, wall {:.0} s",
                t + dt,
                tip[1],
                twist,
                force[0],
                force[1],
                force[2],
                start.elapsed().as_secs_f64()
            );
        }
    }
    let period = 1.0 / rhythm.flap_frequency_hz;
    let last: Vec<&[f64; 6]> = rows.iter().filter(|r| r[0] > seconds - period).collect();
    // half the peak-to-peak, the mean and the RMS about the mean of column `j`
    let stat = |j: usize| {
        let (lo, hi) = last
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                (a.min(r[j]), b.max(r[j]))
            });
        let n = last.len() as f64;
        let mean = last.iter().map(|r| r[j]).sum::<f64>() / n;
        let rms = (last.iter().map(|r| (r[j] - mean).powi(2)).sum::<f64>() / n).sqrt();
        (0.5 * (hi - lo), mean, rms)
    };
    let (tip_amp, _, _) = stat(1);
    let (twist_amp, twist_mean, twist_rms) = stat(2);
    let (_, thrust, _) = stat(3);
    let (_, _, lateral_rms) = stat(4);
    let (_, pitch_mean, pitch_rms) = stat(5);
    let (slip, balance) = tank.worst_errors();
    println!(
        "over the last period ({:.3} s): tail amplitude {tip_amp:.4} m, twist amplitude \
         {twist_amp:.5} rad (mean {twist_mean:+.5}, rms {twist_rms:.5}), mean thrust \
         {thrust:+.5} N, lateral force rms {lateral_rms:.4} N, mast pitch moment mean \
         {pitch_mean:+.6} rms {pitch_rms:.6} N m; worst no-slip error {slip:.2e}, momentum \
         balance {balance:.1e}; wall {:.0} s",
        period,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
