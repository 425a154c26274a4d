//! The co-simulation loop hands a flow model's resolved field to the observer that asks for
//! it, at the observer's rate, and ends the trial when the field cannot be read.

#![allow(clippy::unwrap_used)] // tests may panic on what they check

mod common;

use flowtank_cosim::{Observer, Tick, Trial, TrialError, WarmupParams};
use flowtank_fsi::Water;
use flowtank_fsi::flow::{BodyView, FieldFrame, FlowError, FlowModel, Loads};
use flowtank_fsi::rom::{ReducedOrderFlow, RomParams};
use flowtank_seam::{FieldChannel, FieldGrid};
use flowtank_sim::plant::{FishPlant, FishPlantParams};

/// No loads (the body in air) and a uniform field whose streamwise velocity is the model's
/// time, so that a snapshot tells when it was taken; `fail_on` makes that read fail.
struct FieldFlow {
    time_s: f64,
    reads: usize,
    fail_on: Option<usize>,
}

impl FlowModel for FieldFlow {
    fn name(&self) -> &'static str {
        "fake-field"
    }
    fn free_stream_m_s(&self) -> f64 {
        0.0
    }
    fn compute_loads(&mut self, body: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError> {
        self.time_s = body.time_s;
        loads.clear();
        Ok(())
    }
    fn reset(&mut self) {
        self.time_s = 0.0;
        self.reads = 0;
    }
    fn flow_field(&mut self) -> Result<Option<FieldFrame>, FlowError> {
        self.reads += 1;
        if self.fail_on == Some(self.reads) {
            return Err(FlowError::Diverged {
                time_s: self.time_s,
                cause: "device lost while downloading the populations".into(),
            });
        }
        let cells = 4 * 2;
        Ok(Some(FieldFrame {
            time_s: self.time_s,
            grid: FieldGrid {
                cells: [4, 2, 1],
                spacing_m: 1e-3,
                origin_m: [0.0, -1e-3, 0.0],
            },
            channels: vec![FieldChannel {
                name: "ux_m_s",
                values: vec![self.time_s as f32; cells],
            }],
        }))
    }
}

/// `added_mass_in_body`: the body carries the strip added mass (with the reduced-order flow).
fn trial(flow: Box<dyn FlowModel + Send>, added_mass_in_body: bool) -> Trial {
    let controller = common::paper_controller("paper-pid");
    let mut params = FishPlantParams::default();
    params.body.hydrodynamic_added_mass = added_mass_in_body;
    let plant = FishPlant::new(&params).unwrap();
    Trial {
        controller,
        plant,
        flow,
        warmup: WarmupParams {
            min_s: 0.3,
            max_s: 0.3,
            ..WarmupParams::default()
        },
        closed_loop_s: 0.5,
        command_replay: None,
    }
}

/// Asks every `period_ticks` ticks and keeps what it gets.
struct Every {
    period_ticks: u64,
    ticks: u64,
    last_tick_s: f64,
    asked: Vec<f64>,
    fields: Vec<(f64, FieldFrame)>,
}

impl Every {
    fn new(period_ticks: u64) -> Self {
        Self {
            period_ticks,
            ticks: 0,
            last_tick_s: f64::NAN,
            asked: Vec::new(),
            fields: Vec::new(),
        }
    }
}

impl Observer for Every {
    fn tick(&mut self, tick: &Tick<'_>) {
        self.ticks += 1;
        self.last_tick_s = tick.time_s;
    }
    fn wants_flow_field(&self, time_s: f64) -> bool {
        assert_eq!(
            time_s, self.last_tick_s,
            "asked after the tick, with its time"
        );
        (self.ticks - 1).is_multiple_of(self.period_ticks)
    }
    fn flow_field(&mut self, time_s: f64, field: &FieldFrame) {
        self.asked.push(time_s);
        self.fields.push((time_s, field.clone()));
    }
}

#[test]
fn the_field_reaches_the_observer_only_when_it_asks() {
    let mut t = trial(
        Box::new(FieldFlow {
            time_s: 0.0,
            reads: 0,
            fail_on: None,
        }),
        false,
    );
    let mut obs = Every::new(100);
    let out = t.run(&mut obs).unwrap();
    assert!(out.completed);
    // about 0.8 s of ticks at 1 kHz (the switch and the last tick add one each), one field
    // every 100 ticks from the first
    assert!((800..=802).contains(&obs.ticks), "{}", obs.ticks);
    assert_eq!(obs.fields.len() as u64, obs.ticks.div_ceil(100));
    for (k, (time_s, s)) in obs.fields.iter().enumerate() {
        assert!((time_s - k as f64 * 0.1).abs() < 1e-9, "{time_s}");
        // taken after the tick: the flow model's clock is that of the body's last step
        // (2 ms steps under 1 ms ticks)
        assert!(
            (s.time_s - time_s).abs() <= 2e-3 + 1e-12,
            "{} {time_s}",
            s.time_s
        );
        assert_eq!(s.channel("ux_m_s").map(|u| u[0]), Some(s.time_s as f32));
    }
}

#[test]
fn a_field_that_cannot_be_read_ends_the_trial_with_the_cause() {
    let mut t = trial(
        Box::new(FieldFlow {
            time_s: 0.0,
            reads: 0,
            fail_on: Some(3),
        }),
        false,
    );
    let mut obs = Every::new(100);
    let err = t.run(&mut obs).unwrap_err();
    let text = err.to_string();
    match err {
        TrialError::Diverged {
            time_s,
            stage,
            cause,
        } => {
            // the third read, after the tick at 0.2 s
            assert!((time_s - 0.201).abs() < 1e-9, "{text}");
            assert_eq!(stage, "open-loop warm-up");
            assert!(cause.contains("fake-field flow field"), "{cause}");
            assert!(cause.contains("device lost"), "{cause}");
        }
        other => panic!("expected a divergence, got {other}"),
    }
    // the two fields before the failure were handed over
    assert_eq!(obs.fields.len(), 2);
}

#[test]
fn a_flow_without_a_field_hands_nothing() {
    let rom = RomParams {
        added_mass_in_body: true,
        ..RomParams::default()
    };
    let rom = ReducedOrderFlow::new(rom, Water::default(), 0.1, 1).unwrap();
    let mut t = trial(Box::new(rom), true);
    let mut obs = Every::new(1);
    let out = t.run(&mut obs).unwrap();
    assert!(out.completed);
    assert!(obs.fields.is_empty());
}
