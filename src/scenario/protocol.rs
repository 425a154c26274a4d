//! `[protocol]`, `[seeds]` and `[outputs]`: how trials are run, repeated and recorded.

use flowtank_cosim::WarmupParams;
use serde::Deserialize;

/// Order of the trials within a flow condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TrialOrder {
    /// Controllers alternate trial by trial (the paper: "interleaved to avoid systematic drift").
    #[default]
    Interleaved,
    /// All trials of one controller, then the next.
    Blocked,
}

/// `[protocol]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProtocolSpec {
    /// Repetitions per flow speed and controller (paper: 5).
    pub trials_per_condition: usize,
    /// Length of the closed-loop stage [s] (paper: 30 s, one reference period).
    pub closed_loop_s: f64,
    /// Window of the RMSE of eq. 10 on the trial clock [s] (paper: [10, 30]).
    pub rmse_window_s: [f64; 2],
    pub order: TrialOrder,
    pub warmup: WarmupParams,
    /// Randomise the flapping phase at the start of each trial (seeded).
    pub random_start_phase: bool,
}

impl Default for ProtocolSpec {
    fn default() -> Self {
        Self {
            trials_per_condition: 5,
            closed_loop_s: 30.0,
            rmse_window_s: [10.0, 30.0],
            order: TrialOrder::Interleaved,
            warmup: WarmupParams::default(),
            random_start_phase: true,
        }
    }
}

/// `[seeds]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SeedSpec {
    /// Every random source of every trial derives its seed from this one.
    pub base: u64,
}

impl Default for SeedSpec {
    fn default() -> Self {
        Self { base: 2026 }
    }
}

/// `[outputs]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// One MCAP recording per trial.
    pub mcap: bool,
    /// Rate of the controller, pneumatics and F/T channels in the recordings [Hz] (the bend
    /// sensor is always recorded at its own rate). The default, 1000, keeps every tick of the
    /// 1 kHz loop (about 8 MB per 50 s trial); 200 brings a trial near 3 MB.
    pub signal_rate_hz: f64,
    /// Rate of the body midline (foxglove.SceneUpdate) in the recordings [Hz].
    pub scene_rate_hz: f64,
    /// PNG and SVG figures.
    pub figures: bool,
    /// Rate of the flow-field snapshots of lattice-Boltzmann runs (foxglove.Grid in the MCAP
    /// file, `.npy` stacks) [Hz]; 0 disables them. It applies to the channel-flow study and
    /// to every trial whose flow model resolves the field (`/flow/grid` in the trial's MCAP
    /// recording, `<trial>_<field>.npy` beside it; trials in the reduced-order flow have
    /// none). A frame is 16 bytes a cell in the `.npy` stacks (four float32 fields) and about
    /// as much in the MCAP file before compression: mind the disk at long trials and fine
    /// lattices.
    pub snapshot_rate_hz: f64,
    /// The 3D tank's horizontal snapshot planes, as heights above the floor [m] (at
    /// `snapshot_rate_hz`; empty: one at mid-depth).
    pub planes_z_m: Vec<f64>,
    /// The 3D tank's vertical snapshot planes along the flow, as distances from the lower
    /// side wall [m] (at `snapshot_rate_hz`; empty: one through the obstacle's centre).
    pub planes_y_m: Vec<f64>,
    /// Rate of the 3D tank's whole-field snapshots (`.vti` files in a ParaView `.pvd`
    /// collection, `.npy` stacks) [Hz]; 0 (default): none. 32 bytes a cell a frame in each.
    pub volume_rate_hz: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            mcap: true,
            signal_rate_hz: 1000.0,
            scene_rate_hz: 25.0,
            figures: true,
            snapshot_rate_hz: 10.0,
            planes_z_m: Vec::new(),
            planes_y_m: Vec::new(),
            volume_rate_hz: 0.0,
        }
    }
}
