//! The reduced-order flow model against closed-form limits: rest, skin friction of an aligned
//! plate (Blasius), added mass of an accelerating plate, and Lighthill's small-amplitude mean
//! thrust of a travelling wave.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

use flowtank_fsi::rom::{ReducedOrderFlow, ResistiveParams, RomParams};
use flowtank_fsi::{BodyView, FlowModel, Loads, Vec3, Water};
use std::f64::consts::{PI, TAU};

const LENGTH_M: f64 = 0.23;
const NODES: usize = 81;

fn straight_nodes() -> Vec<Vec3> {
    (0..NODES)
        .map(|i| [LENGTH_M * i as f64 / (NODES - 1) as f64, 0.0, 0.0])
        .collect()
}

fn total(forces: &[Vec3]) -> Vec3 {
    forces
        .iter()
        .fold([0.0; 3], |a, f| [a[0] + f[0], a[1] + f[1], a[2] + f[2]])
}

#[test]
fn a_body_at_rest_in_still_water_feels_no_force() {
    let mut rom = ReducedOrderFlow::new(RomParams::default(), Water::default(), 0.0, 1).unwrap();
    let x = straight_nodes();
    let v = vec![[0.0; 3]; NODES];
    let h = vec![0.02; NODES];
    let mut f = Loads::for_nodes(NODES);
    f.force_n.fill([1.0; 3]);
    f.couple_n_m.fill([1.0; 3]);
    for k in 0..3 {
        let body = BodyView {
            time_s: k as f64 * 1e-3,
            positions_m: &x,
            velocities_m_s: &v,
            heights_m: &h,
            frames: None,
        };
        rom.compute_loads(&body, &mut f).unwrap();
    }
    assert!(f.force_n.iter().flatten().all(|c| *c == 0.0));
    assert!(f.couple_n_m.iter().flatten().all(|c| *c == 0.0));
}

#[test]
fn an_aligned_plate_feels_blasius_skin_friction_only() {
    let water = Water::default();
    let u = 0.326;
    let h = 0.02;
    let mut rom = ReducedOrderFlow::new(RomParams::default(), water, u, 1).unwrap();
    let x = straight_nodes();
    let v = vec![[0.0; 3]; NODES];
    let heights = vec![h; NODES];
    let mut f = Loads::for_nodes(NODES);
    let body = BodyView {
        time_s: 0.0,
        positions_m: &x,
        velocities_m_s: &v,
        heights_m: &heights,
        frames: None,
    };
    rom.compute_loads(&body, &mut f).unwrap();
    let re = u * LENGTH_M / water.kinematic_viscosity_m2_s;
    let cf = 1.328 / re.sqrt();
    let expected = 0.5 * water.density_kg_m3 * u * u * cf * 2.0 * h * LENGTH_M;
    let t = total(&f.force_n);
    assert!(
        (t[0] - expected).abs() < 1e-12 * expected,
        "{} vs {expected}",
        t[0]
    );
    assert!(t[1].abs() < 1e-15 && t[2].abs() < 1e-15);
}

/// A 3 cm plate accelerated broadside from rest at 0.8 m/s^2 in still water for 0.2 s: the
/// total force after the last step, the added mass of the plate and its drag at that speed.
fn accelerating_plate(added_mass_in_body: bool) -> (Vec3, f64, f64) {
    let water = Water::default();
    let h = 0.03;
    let accel = 0.8;
    let params = RomParams {
        added_mass_in_body,
        ..RomParams::default()
    };
    let cd = params.resistive.normal_drag_coefficient;
    let mut rom = ReducedOrderFlow::new(params, water, 0.0, 1).unwrap();
    let dt = 1e-3;
    let heights = vec![h; NODES];
    let mut f = Loads::for_nodes(NODES);
    let mut last = [0.0; 3];
    let mut speed = 0.0;
    for k in 0..200 {
        let t = k as f64 * dt;
        speed = accel * t;
        let x: Vec<Vec3> = straight_nodes()
            .into_iter()
            .map(|p| [p[0], 0.5 * accel * t * t, 0.0])
            .collect();
        let v = vec![[0.0, speed, 0.0]; NODES];
        let body = BodyView {
            time_s: t,
            positions_m: &x,
            velocities_m_s: &v,
            heights_m: &heights,
            frames: None,
        };
        rom.compute_loads(&body, &mut f).unwrap();
        last = total(&f.force_n);
    }
    let rho = water.density_kg_m3;
    let added_mass_force = rho * PI * h * h / 4.0 * LENGTH_M * accel;
    let drag = 0.5 * rho * cd * h * LENGTH_M * speed * speed;
    (last, added_mass_force, drag)
}

#[test]
fn an_accelerating_plate_feels_its_added_mass_and_drag() {
    let (force, added_mass_force, drag) = accelerating_plate(false);
    let expected = -added_mass_force - drag;
    assert!(
        (force[1] - expected).abs() < 1e-9 * expected.abs(),
        "{} vs {expected}",
        force[1]
    );
}

#[test]
fn a_travelling_wave_gives_lighthills_small_amplitude_mean_thrust() {
    // h(x, t) = A (x/L)^2 sin(k x - w t), reactive forces only, U = 0.2 m/s.
    let water = Water::default();
    let u = 0.2;
    let height = 0.04;
    let amplitude = 0.004;
    let omega = TAU * 1.2;
    let wave_speed = 1.5 * u;
    let k = omega / wave_speed;
    let params = RomParams {
        reactive: true,
        resistive: ResistiveParams {
            normal_drag_coefficient: 0.0,
            friction_factor: 0.0,
            vertical_drag_coefficient: 0.0,
            body_thickness_m: 0.0,
        },
        turbulence: None,
        added_mass_in_body: false,
    };
    let mut rom = ReducedOrderFlow::new(params, water, u, 1).unwrap();
    let base = straight_nodes();
    let heights = vec![height; NODES];
    let mut f = Loads::for_nodes(NODES);
    let dt = 1e-4;
    let periods: f64 = 4.0;
    let steps = (periods / 1.2 / dt).round() as usize;
    let (mut sum, mut count) = (0.0, 0usize);
    for n in 0..=steps + 2000 {
        let t = n as f64 * dt;
        let lateral = |x: f64| amplitude * (x / LENGTH_M).powi(2) * (k * x - omega * t).sin();
        let rate = |x: f64| -omega * amplitude * (x / LENGTH_M).powi(2) * (k * x - omega * t).cos();
        let x: Vec<Vec3> = base.iter().map(|p| [p[0], lateral(p[0]), 0.0]).collect();
        let v: Vec<Vec3> = base.iter().map(|p| [0.0, rate(p[0]), 0.0]).collect();
        let body = BodyView {
            time_s: t,
            positions_m: &x,
            velocities_m_s: &v,
            heights_m: &heights,
            frames: None,
        };
        rom.compute_loads(&body, &mut f).unwrap();
        if n >= 2000 {
            sum += -total(&f.force_n)[0]; // thrust points upstream, -x
            count += 1;
        }
    }
    let thrust = sum / count as f64;
    // Lighthill (1960): T = (1/2) m_a(L) <(dh/dt)^2 - U^2 (dh/dx)^2> at the tail.
    let ma = water.density_kg_m3 * PI * height * height / 4.0;
    let a_tail = amplitude;
    let slope = a_tail * (2.0 / LENGTH_M).hypot(k); // |dh/dx| amplitude at x = L
    let expected = 0.5 * ma * 0.5 * ((omega * a_tail).powi(2) - u * u * slope * slope);
    assert!(expected > 0.0);
    println!("mean thrust {thrust:.6e} N, Lighthill {expected:.6e} N");
    assert!(
        (thrust - expected).abs() < 0.03 * expected,
        "thrust {thrust} vs Lighthill {expected}"
    );
}

#[test]
fn with_the_added_mass_in_the_body_an_accelerating_plate_feels_only_its_drag() {
    // The same plate, but the body carries m_a: the model must leave -m_a a out.
    let (force, _, drag) = accelerating_plate(true);
    assert!(
        (force[1] + drag).abs() < 1e-9 * drag,
        "{} vs {}",
        force[1],
        -drag
    );
}
