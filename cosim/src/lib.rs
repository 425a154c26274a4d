//! The co-simulation loop (Drake's `Simulator` over its systems): one scheduler steps the
//! controller block (`flowtank-controller`), the fish plant (`flowtank-sim`) and a flow model
//! (`flowtank-fsi`) at their own rates, deterministically. The body and the flow know nothing
//! of each other: what crosses between them is `flowtank-seam`'s vocabulary (the body's
//! kinematics out, loads in, a field view for recording), and this crate is the only one that
//! holds both.
//!
//! Rates: the controller ticks every `dt_c` (1 ms); the bend sensor holds samples at its own
//! rate inside the plant; the body and pneumatics step every `dt_b` with `dt_c = n dt_b` (or
//! `dt_b = m dt_c`, [`schedule`]); the flow model is evaluated before every body step.
//!
//! Order of one controller tick at time t_k = k dt_c (written down as Drake documents its
//! simulator's update order):
//! 1. the controller reads the bend sensor's held sample (its output port at t_k);
//! 2. the controller computes the regulator command and the valve pattern, held over
//!    [t_k, t_k + dt_c) (zero-order hold, as the real DAC and digital outputs);
//! 3. n times: the flow model reads the body's midline and writes the hydrodynamic loads (a
//!    force per node, a couple per element) into the rod's loads (explicit in the flow; the
//!    added mass, when the model asks for it, is carried by the body and therefore implicit);
//!    the plant steps by dt_b;
//! 4. observers see the tick (recording, progress, cancellation);
//! 5. when an observer asks for it ([`Observer::wants_flow_field`], at the observer's own
//!    rate), the flow model's resolved field after the tick
//!    ([`flowtank_fsi::FlowModel::flow_field`]) is handed to it ([`Observer::flow_field`]);
//!    models without one (the reduced-order flow) hand nothing. The loop only passes the
//!    field on: the observer writes it.
//!
//! A trial ([`trial`]): open-loop warm-up ([`warmup`]) at a fixed command until the envelope is
//! steady, then the closed loop for `closed_loop_s` on the reference clock (trial time 0 at the
//! switch, with a bumpless preload of the integrator). A solver that fails (NaN, no Newton
//! convergence, a body speed beyond any physical value, a flow field that cannot be read) ends
//! the trial with [`TrialError`] naming the time and the cause; what the observers saw until
//! then is theirs to keep.
//!
//! A continuation ([`continuation`]): the same blocks stepped once through a list of flow
//! speeds, each started from the state the previous one left, for a bifurcation-style
//! diagram in U.

pub mod bench;
pub mod continuation;
pub mod error;
pub mod observer;
pub mod schedule;
pub mod trial;
pub mod warmup;

pub use continuation::{
    Continuation, ContinuationOutcome, ContinuationPlan, Drive, MAX_SPEED_STEPS, SpeedRecord,
};
pub use error::TrialError;
pub use observer::{NoObserver, Observer, Stage, Tick};
pub use schedule::{PlantSchedule, apply_flow_loads};
pub use trial::{BLOW_UP_SPEED_M_S, ClosedLoopRecord, Trial, TrialOutcome};
pub use warmup::{LoopClosing, WarmupMonitor, WarmupParams};
