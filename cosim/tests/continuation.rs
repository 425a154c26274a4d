//! The continuation in U: one run through the speeds, the state carried over, cancellation,
//! and the flow models that cannot change their speed.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common;

use flowtank_cosim::{
    Continuation, ContinuationPlan, Drive, NoObserver, Observer, Tick, TrialError, WarmupParams,
};
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_fsi::{BodyView, FlowError, FlowModel, Loads, Water};
use flowtank_sim::plant::{FishPlant, FishPlantParams};

/// As `trial_rom.rs`'s trial: the body carries the strip added mass, the flow the rest.
fn blocks(flow: Box<dyn FlowModel + Send>) -> Continuation {
    let mut params = FishPlantParams::default();
    params.body.hydrodynamic_added_mass = true;
    Continuation {
        controller: common::paper_controller("paper-pid"),
        plant: FishPlant::new(&params).unwrap(),
        flow,
        warmup: WarmupParams {
            min_s: 0.5,
            max_s: 0.5,
            ..WarmupParams::default()
        },
    }
}

fn rom(speed_m_s: f64) -> Box<dyn FlowModel + Send> {
    let params = RomParams {
        added_mass_in_body: true,
        ..RomParams::default()
    };
    Box::new(ReducedOrderFlow::new(params, Water::default(), speed_m_s, 1).unwrap())
}

fn plan(speeds_m_s: &[f64], settle_s: f64, dwell_s: f64) -> ContinuationPlan {
    ContinuationPlan {
        speeds_m_s: speeds_m_s.to_vec(),
        settle_s,
        dwell_s,
        drive: Drive::OpenLoop { command: 0.8 },
    }
}

#[test]
fn a_speed_step_to_the_same_speed_changes_nothing_the_state_carries_over() {
    // [u, u] with settle s and dwell d is one run at u: its second dwell is the samples
    // s + d + s later, bit for bit, as an uninterrupted dwell of s + d + s + d shows.
    let u = 0.1;
    let two = blocks(rom(0.0)).run_plan(&plan(&[u, u], 0.2, 0.3));
    let one = blocks(rom(0.0)).run_plan(&plan(&[u], 0.2, 0.8));
    assert_eq!(two.steps.len(), 2);
    let (second, whole) = (&two.steps[1], &one.steps[0]);
    assert_eq!((second.step, second.flow_speed_m_s), (1, u));
    assert_eq!(second.time_s.len(), 300);
    let offset = whole.time_s.len() - second.time_s.len();
    assert_eq!(&whole.time_s[offset..], &second.time_s[..]);
    assert_eq!(&whole.tail_lateral_m[offset..], &second.tail_lateral_m[..]);
    assert_eq!(&whole.envelope_rad[offset..], &second.envelope_rad[..]);
    assert_eq!(
        &whole.bending_angle_rad[..300],
        &two.steps[0].bending_angle_rad[..]
    );
    // the open loop holds its command and has no reference
    assert!(second.command.iter().all(|&c| c == 0.8) && second.reference_rad.is_empty());
}

#[test]
fn a_speed_change_reaches_the_body_and_a_closed_loop_runs_after_its_warmup() {
    let mut c = blocks(rom(0.0));
    let out = c
        .run(
            &ContinuationPlan {
                drive: Drive::ClosedLoop,
                ..plan(&[0.0, 0.3], 0.1, 0.2)
            },
            &mut NoObserver,
        )
        .unwrap();
    assert!(
        out.completed && (out.warmup_s - 0.501).abs() < 1e-9,
        "{}",
        out.warmup_s
    );
    assert_eq!(c.flow.free_stream_m_s(), 0.3);
    let last = &out.steps[1];
    assert_eq!(last.reference_rad.len(), 200);
    // the dwell starts after the warm-up and both settles and the first dwell
    assert!((last.time_s[0] - (0.501 + 0.1 + 0.2 + 0.1)).abs() < 1e-9);
}

struct CancelAfter {
    ticks: usize,
    seen: usize,
}

impl Observer for CancelAfter {
    fn tick(&mut self, _: &Tick<'_>) {
        self.seen += 1;
    }
    fn cancelled(&self) -> bool {
        self.seen >= self.ticks
    }
}

#[test]
fn a_cancelled_continuation_keeps_the_speeds_it_finished() {
    let mut observer = CancelAfter {
        ticks: 750,
        seen: 0,
    };
    let out = blocks(rom(0.0))
        .run(&plan(&[0.0, 0.05, 0.1], 0.1, 0.2), &mut observer)
        .unwrap();
    // 300 ticks per speed: two finished, the third under way dropped
    assert!(!out.completed);
    assert_eq!(out.steps.len(), 2);
    assert_eq!(observer.seen, 750);
}

/// A flow model that keeps the trait's default refusal (as the lattice tank does).
struct FixedSpeed;

impl FlowModel for FixedSpeed {
    fn name(&self) -> &'static str {
        "fixed"
    }
    fn free_stream_m_s(&self) -> f64 {
        0.0
    }
    fn compute_loads(&mut self, _: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError> {
        loads.clear();
        Ok(())
    }
    fn reset(&mut self) {}
}

#[test]
fn a_flow_model_that_cannot_change_its_speed_and_a_bad_plan_are_refused_before_a_step() {
    let e = blocks(Box::new(FixedSpeed))
        .run(&plan(&[0.0], 0.1, 0.2), &mut NoObserver)
        .unwrap_err();
    assert!(
        matches!(&e, TrialError::Setup(m) if m.contains("cannot change its speed")),
        "{e}"
    );
    for (bad, key) in [
        (plan(&[], 0.1, 0.2), "speeds"),
        (plan(&[0.1, -0.1], 0.1, 0.2), "speed 1"),
        (plan(&[0.1], f64::NAN, 0.2), "settle_s"),
        (plan(&[0.1], 0.1, 0.0), "dwell_s"),
    ] {
        let e = blocks(rom(0.0)).run(&bad, &mut NoObserver).unwrap_err();
        assert!(
            matches!(&e, TrialError::Setup(m) if m.contains(key)),
            "{key}: {e}"
        );
    }
}

trait RunPlan {
    fn run_plan(self, plan: &ContinuationPlan) -> flowtank_cosim::ContinuationOutcome;
}

impl RunPlan for Continuation {
    fn run_plan(mut self, plan: &ContinuationPlan) -> flowtank_cosim::ContinuationOutcome {
        self.run(plan, &mut NoObserver).unwrap()
    }
}
