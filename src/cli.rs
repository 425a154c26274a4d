//! Command-line interface: subcommands and their options.

use clap::{Args, Parser, Subcommand};
use flowtank_fsi::lbm::BackendChoice;
use std::path::PathBuf;

/// Simulate the soft robotic fish of the flow-tank study: its body, its controllers and the
/// flow, and check controller gains before a tank session.
#[derive(Debug, Parser)]
#[command(name = "flowtank", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario: the paper's flow-tank campaign by default.
    ///
    /// Without a scenario file, runs the embedded `scenarios/paper-flow-sweep.toml` (5 flow
    /// speeds x 5 trials x PID and PID-LRLES in the reduced-order flow). Writes summary.json,
    /// trials.csv, report.md, the tracking and error-statistics figures (PNG, SVG) and one MCAP
    /// recording per trial (open it in Foxglove). Ctrl-C finishes the running trials' records,
    /// keeps every finished trial and marks the report incomplete (exit status 130).
    Run(RunArgs),
    /// Fit the plant to the measured static-water PID trial and write the calibrated scenario.
    ///
    /// Simulates the measured trial with the recorded signal chain (the base scenario; default
    /// the embedded static-water-base.toml) and fits the chambers' moment gain and threshold
    /// pressure, the supply and exhaust valves' conductances, the body's damping, the
    /// regulator's lag and the trial's start (the warm-up's drive, when the envelope estimator
    /// started) to the recorded envelope, command and error make-up over the whole closed
    /// loop, start-up included (with --objective closed-and-opened also to the envelope
    /// of the plant driven by the recorded command; with --objective opened to that alone),
    /// averaged over seeded realisations (Nelder-Mead on the logarithms). Reports each parameter with its uncertainty and whether the recording
    /// identifies it, and cross-validates: fits the first half, predicts the second. Never
    /// replaces an existing file without --force.
    Calibrate(CalibrateArgs),
    /// Simulate a scenario on a recording's clock and compare the two.
    ///
    /// Reads a recorded trial of the real fish (the format of shared/data/static-water-pid.csv),
    /// runs the scenario's trial (default: the embedded static-water-calibrated.toml) with its
    /// clock started where the recording's loop closes, and reports over the window from 10 s
    /// after the reference starts to the end: the RMSE, the make-up of the error (mean, the
    /// reference's three harmonics, the band around the flapping frequency, the 0.1-0.6 Hz
    /// band, the rest), the envelope's dominant slow oscillation and the command's
    /// statistics, each beside its agreement target, and the residual (recorded minus
    /// simulated envelope) band by band; writes comparison.json, signals.csv and a figure.
    /// With --open-loop the plant is driven by the recorded command instead. Exits with
    /// status 1 when a target of the closed loop is missed.
    Compare(CompareArgs),
    /// Controller tools: gain pre-validation report and the list of presets.
    #[command(subcommand)]
    Controller(ControllerCommand),
    /// Run validation cases against analytic solutions and published benchmarks.
    ///
    /// Each case prints its reference value, the measured value, the tolerance and the source
    /// of the reference. Exits with status 1 if any case fails.
    Validate(ValidateArgs),
    /// Run a benchmark and report its figure (speed targets are checked here, not in tests).
    Bench(BenchArgs),
    /// Analyses of recorded outputs: the wake's dynamic modes.
    #[command(subcommand)]
    Analyse(AnalyseCommand),
    /// Studies built on many trials: the U continuation, the bumps.
    #[command(subcommand)]
    Study(StudyCommand),
    /// Sweeps: a scenario with `[sweep]` axes planned into independent units, run here or on a
    /// SLURM cluster.
    #[command(subcommand)]
    Sweep(SweepCommand),
}

#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Expand a scenario's `[sweep]` into a folder of hashed work units (plan.json).
    ///
    /// Checks every value of every axis as `flowtank run` would (the other axes at their first
    /// value), refusing a bad key or value by its line and column before anything is planned;
    /// prints the unit count and the estimated cost per unit and in total.
    Plan(SweepPlanArgs),
    /// Run a plan's units: all that are not finished (worker processes, Ctrl-C safe), or one
    /// (`--unit N`, as a batch job does). Each unit's result appears in one rename when it
    /// ends, so a killed run loses only its running units and a rerun skips finished ones.
    Run(SweepRunArgs),
    /// Which units are finished, failed (with their error) or missing.
    Status(SweepStatusArgs),
    /// Write an `sbatch` script for a SLURM job array over the plan's units (one array task
    /// per unit, or per `--units-per-task` units), and with `--submit` submit it.
    ///
    /// Each task runs `flowtank sweep run DIR --unit $SLURM_ARRAY_TASK_ID`, so the executable
    /// and DIR must be on a filesystem the compute nodes share. `--missing` takes only the
    /// units that are not finished (a resubmission after `sweep status`).
    Slurm(SweepSlurmArgs),
    /// Merge the finished units' results into one trials.csv, summary.json, report.md and a
    /// figure per axis (default folder: DIR/gathered): the same bytes wherever the units ran.
    Gather(SweepGatherArgs),
}

#[derive(Debug, Args)]
pub struct SweepGatherArgs {
    /// The sweep's folder.
    pub dir: PathBuf,
    /// Output folder (default: DIR/gathered).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Gather the finished units even if some are not (the summary says which are absent).
    #[arg(long)]
    pub partial: bool,
    /// Print what was written as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct SweepSlurmArgs {
    /// The sweep's folder.
    pub dir: PathBuf,
    /// Partition (`#SBATCH --partition`; default: the cluster's default).
    #[arg(long)]
    pub partition: Option<String>,
    /// Account (`#SBATCH --account`).
    #[arg(long)]
    pub account: Option<String>,
    /// Wall-time limit per task, as SLURM writes it (`HH:MM:SS`, `D-HH:MM:SS`, minutes);
    /// default: three times the plan's estimate of the task's units, at least 10 minutes.
    #[arg(long)]
    pub time: Option<String>,
    /// CPU cores per task (default: 1 for reduced-order units, 4 for lattice units).
    #[arg(long)]
    pub cpus_per_task: Option<usize>,
    /// GPUs per task (`#SBATCH --gpus-per-task`; lattice units take `--backend gpu` then).
    #[arg(long)]
    pub gpus_per_task: Option<usize>,
    /// Memory per task, as SLURM writes it (`4G`).
    #[arg(long)]
    pub mem: Option<String>,
    /// Most array tasks running at once (`%K`).
    #[arg(long)]
    pub array_limit: Option<usize>,
    /// Units per array task (consecutive units, run one after another).
    #[arg(long, default_value_t = 1)]
    pub units_per_task: usize,
    /// Only the units that are not finished (failed or missing).
    #[arg(long)]
    pub missing: bool,
    /// Submit the script with `sbatch` and print the job id.
    #[arg(long)]
    pub submit: bool,
    /// Print one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct SweepPlanArgs {
    /// Scenario file (TOML) with a `[sweep]` table.
    pub scenario: PathBuf,
    /// The sweep's folder (default: out/<scenario name>-sweep).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the plan's summary as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct SweepRunArgs {
    /// The sweep's folder (`flowtank sweep plan --out DIR`).
    pub dir: PathBuf,
    /// Run exactly this unit (what one array task of a batch job runs).
    #[arg(long, conflicts_with = "units")]
    pub unit: Option<usize>,
    /// Run the units A to B (inclusive, `A..B`) that are not finished.
    #[arg(long)]
    pub units: Option<String>,
    /// Units run at once (default: every core for reduced-order units, one for lattice
    /// units, whose lattice uses every core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Worker threads of one unit (default: the cores shared among the jobs).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Lattice-Boltzmann backend of the units (default: each scenario's own).
    #[arg(long)]
    pub backend: Option<BackendChoice>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct SweepStatusArgs {
    /// The sweep's folder.
    pub dir: PathBuf,
    /// Print one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Subcommand)]
pub enum StudyCommand {
    /// A continuation in the flow speed U: a bifurcation-style diagram of the response.
    ///
    /// Steps the scenario's fish once through the speeds --from-cm-s to --to-cm-s and back
    /// down, each speed started from the state the previous one left (only the flow's speed
    /// changes), open loop at the scenario's `protocol.warmup.command` by default. After
    /// --settle-s at each speed it records --dwell-s and reports the mean bending angle, the
    /// mean envelope, the tail's peak-to-peak amplitude, the flapping frequency and the
    /// envelope's dominant frequency in 0.1-0.6 Hz (the bump), each with its standard error
    /// over blocks of whole cycles, and, at each speed of both sweeps, up minus down against
    /// a threshold from those errors (a branch change: hysteresis). Writes continuation.csv,
    /// continuation.json and the figure continuation.png / .svg into --out. Reduced-order
    /// flow only (`flow.model = "rom"`, or "none" at U = 0). Ctrl-C keeps the finished
    /// speeds (exit status 130).
    Continuation(ContinuationArgs),
    /// The bumps: control artefact or body-fluid mode?
    ///
    /// Runs the scenario's trials in open loop (the warm-up's command held), under each of its
    /// controllers, at each of its speeds, in the reduced-order flow and, for a lattice
    /// scenario, in the lattice tank too (--flows chooses). Per trial: the envelope's
    /// residual after the reference's harmonics, its power and dominant frequency in
    /// 0.1-0.6 Hz and the modes above its noise floor; per condition: the lobes and the dip
    /// test of the errors. Splits each metric's variance between the drive, the speed and the
    /// flow model and says what it follows. Writes trials.jsonl (as trials finish),
    /// bumps.csv, bumps.json, report.md and bumps.png / .svg into --out. Ctrl-C keeps the
    /// finished trials (exit status 130).
    Bumps(BumpsArgs),
}

#[derive(Debug, Args)]
pub struct BumpsArgs {
    /// Scenario file (TOML); default: the embedded paper-flow-sweep.toml.
    pub scenario: Option<PathBuf>,
    /// Flow models, comma-separated (rom, lbm); default: the scenario's, with rom beside lbm.
    #[arg(long, value_delimiter = ',')]
    pub flows: Option<Vec<String>>,
    /// Output folder (default out/<scenario name>-bumps).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads for the reduced-order trials (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Lattice-Boltzmann backend of the lattice trials: `auto`, `cpu`, `gpu` (default: the
    /// scenario's `flow.lbm.backend`).
    #[arg(long)]
    pub backend: Option<BackendChoice>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `flowtank study continuation --drive`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DriveArg {
    /// A fixed command (the plant's own response to U).
    OpenLoop,
    /// The tracking law on the scenario's reference, after the warm-up at the first speed.
    ClosedLoop,
}

#[derive(Debug, Args)]
pub struct ContinuationArgs {
    /// Scenario file (TOML); default: the embedded paper-flow-sweep.toml.
    pub scenario: Option<PathBuf>,
    /// Lowest speed [cm/s].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub from_cm_s: f64,
    /// Highest speed [cm/s].
    #[arg(long, default_value_t = 40.0, allow_negative_numbers = true)]
    pub to_cm_s: f64,
    /// Speed step [cm/s].
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub step_cm_s: f64,
    /// Unrecorded time after each speed change [s].
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub settle_s: f64,
    /// Recorded time at each speed [s] (at least two flapping periods).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub dwell_s: f64,
    /// What drives the chambers.
    #[arg(long, value_enum, default_value_t = DriveArg::OpenLoop)]
    pub drive: DriveArg,
    /// The open loop's command (default: the scenario's `protocol.warmup.command`).
    #[arg(long, allow_negative_numbers = true)]
    pub command: Option<f64>,
    /// The scenario's controller (its envelope estimator, valve rhythm and, in closed loop,
    /// its law; default: the first).
    #[arg(long)]
    pub controller: Option<String>,
    /// Output folder (default: out/<scenario name>-continuation).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Subcommand)]
pub enum AnalyseCommand {
    /// Exact dynamic mode decomposition of a field stack (Tu et al. 2014).
    ///
    /// Reads a `(frames, ny, nx)` or `(frames, nz, ny, nx)` `.npy` stack (flowtank writes
    /// `<trial>_<field>.npy` beside each trial's MCAP file), its time step from the
    /// `<prefix>_t.npy` beside it (the longest prefix that has one) unless --dt is given, or
    /// one --field of a trial recording's `/flow/grid` (`TRIAL.mcap`: times, cell size and
    /// corner from the grids themselves), and reports each mode's frequency, growth rate, amplitude and energy rank, the rank
    /// chosen and the reconstruction error; writes dmd.json, the leading modes (modes_re.npy,
    /// modes_im.npy) and a figure (dmd.png, dmd.svg: the eigenvalues on the unit circle,
    /// amplitude against frequency, the leading oscillatory modes' shapes) into --out.
    Dmd(DmdArgs),
}

#[derive(Debug, Args)]
pub struct DmdArgs {
    /// The stack (`.npy`), with --field the prefix `X` of `X_<field>.npy`, or a trial
    /// recording (`.mcap`, with --field).
    pub file: PathBuf,
    /// The field of a flowtank trial's stacks or recording (vorticity_1_s, ux_m_s, uy_m_s,
    /// pressure_pa).
    #[arg(long)]
    pub field: Option<String>,
    /// Time step between frames [s] (default: from the `_t.npy` beside the stack).
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Frames to analyse, `A..B` (first included, last excluded).
    #[arg(long)]
    pub frames: Option<String>,
    /// Region to keep, `x_min,x_max,y_min,y_max` [m] in the tank's frame: the grid's cell
    /// size and corner come from the recording (the `.mcap` itself, or the trial's `.mcap`
    /// beside a `.npy` stack), or from --dx-m and --origin-m.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub crop: Option<Vec<f64>>,
    /// Cell size of the stack's grid [m], for --crop.
    #[arg(long, allow_negative_numbers = true)]
    pub dx_m: Option<f64>,
    /// Corner of the grid's cell (0, 0), `x,y` [m], for --crop.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub origin_m: Option<Vec<f64>>,
    /// Keep exactly this many modes (default: Gavish and Donoho's optimal hard threshold).
    #[arg(long, conflicts_with = "energy")]
    pub rank: Option<usize>,
    /// Keep the fewest modes whose singular values hold this fraction of the energy.
    #[arg(long)]
    pub energy: Option<f64>,
    /// Subtract each point's temporal mean first (default: keep it, the mean flow then the
    /// mode at lambda = 1; over a window that is not a whole number of periods, subtracting
    /// it biases the frequencies: Chen, Tu & Rowley 2012).
    #[arg(long)]
    pub subtract_mean: bool,
    /// Time-delay embedding: stack this many consecutive frames into one snapshot (for
    /// standing or low-rank oscillations; 1: none).
    #[arg(long, default_value_t = 1)]
    pub delays: usize,
    /// Mark this frequency's harmonics k f in the figure's spectrum [Hz] (the flapping
    /// frequency, say).
    #[arg(long)]
    pub mark_hz: Option<f64>,
    /// Also fit optimized DMD (Askham & Kutz 2018, variable projection, started from the
    /// exact DMD's eigenvalues): unbiased by noise where exact DMD's growth rates decay too
    /// fast.
    #[arg(long)]
    pub optimized: bool,
    /// Also bag optimized DMD over this many random subsets of the frames (BOP-DMD, Sashidhar
    /// & Kutz 2022): each eigenvalue's mean and spread across them.
    #[arg(long)]
    pub bagging: Option<usize>,
    /// Share of the frames in each bagging subset.
    #[arg(long, default_value_t = flowtank::analysis::dmd::BOP_DMD_FRACTION)]
    pub bagging_fraction: f64,
    /// Seed of the bagging subsets.
    #[arg(long, default_value_t = flowtank::analysis::dmd::BOP_DMD_SEED)]
    pub seed: u64,
    /// Leading modes (by amplitude) written to modes_re.npy and modes_im.npy.
    #[arg(long, default_value_t = 6)]
    pub modes: usize,
    /// Output folder (default: out/dmd-<file stem>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Subcommand)]
pub enum ControllerCommand {
    /// Pre-validate a PID-LRLES design before booking the tank.
    ///
    /// Reports the number of states, the largest real part of the q_pi roots, the discrete pole
    /// radius, the DC gain of LC and |LC(j k w0)| with its phase for k = 0..5 against the ideal
    /// repetitive-control gain mu b/(1-beta). Flags designs whose Padé approximants cannot hold
    /// the remembered delays at the fundamental, and names (p, m) choices that can.
    Report(ReportArgs),
    /// List the named controller presets (the paper's Table 2 and learning variants).
    Presets(JsonFlag),
}

#[derive(Debug, Args)]
pub struct JsonFlag {
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Preset to analyse (see `flowtank controller presets`); default paper-pid-lrles.
    #[arg(long, conflicts_with = "scenario")]
    pub preset: Option<String>,
    /// Scenario file whose controller to analyse.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// With --scenario: the controller's name (default: the first PID-LRLES entry).
    #[arg(long, requires = "scenario")]
    pub controller: Option<String>,
    /// Control step [s] when no scenario sets the rate (the paper's loop runs at 1 kHz).
    #[arg(long, default_value_t = 1e-3)]
    pub dt_s: f64,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The measured trial (shared/data/static-water-pid.csv).
    #[arg(long)]
    pub data: PathBuf,
    /// Scenario of the measured trial (default: the embedded static-water-base.toml).
    #[arg(long)]
    pub base: Option<PathBuf>,
    /// Where to write the calibrated scenario.
    #[arg(long, default_value = "scenarios/static-water-calibrated.toml")]
    pub out: PathBuf,
    /// Replace `--out` if it exists.
    #[arg(long)]
    pub force: bool,
    /// Simulations of the cost each fit may use (each simulates every realisation).
    #[arg(long, default_value_t = 120)]
    pub max_evaluations: usize,
    /// Simulated realisations per evaluation (start phase and sensor noise seeded apart;
    /// with --objective closed-and-opened each is run closed and opened).
    #[arg(long, default_value_t = 4)]
    pub realisations: usize,
    /// What the fit compares with the recording: `closed` (the closed loop's envelope,
    /// command and error make-up), `closed-and-opened` (and the plant driven by the recorded
    /// command against the recorded envelope, docs/signal-chain.md §6; twice the simulations
    /// per evaluation) or `opened` (that alone: an output-error fit of the plant, the closed
    /// loop then a prediction, §8).
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Closed)]
    pub objective: ObjectiveArg,
    /// The same as `--objective closed-and-opened` (kept for earlier commands).
    #[arg(long, conflicts_with = "objective")]
    pub with_open_loop: bool,
    /// Skip the cross-validation (fit the first half of the recording, predict the second).
    #[arg(long)]
    pub no_cross_validation: bool,
    /// Skip the uncertainty (the cost's curvature: 2 n^2 + 1 more evaluations).
    #[arg(long)]
    pub no_uncertainty: bool,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `flowtank calibrate --objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    Closed,
    ClosedAndOpened,
    Opened,
}

impl CalibrateArgs {
    /// The objective the flags select.
    #[must_use]
    pub fn objective(&self) -> flowtank::calibration::Objective {
        use flowtank::calibration::Objective;
        if self.with_open_loop {
            return Objective::ClosedAndOpened;
        }
        match self.objective {
            ObjectiveArg::Closed => Objective::Closed,
            ObjectiveArg::ClosedAndOpened => Objective::ClosedAndOpened,
            ObjectiveArg::Opened => Objective::Opened,
        }
    }
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The recorded trial (CSV: four (sample index, value) column pairs at 1 kHz).
    #[arg(long)]
    pub data: PathBuf,
    /// Scenario of the trial (default: the embedded static-water-calibrated.toml).
    pub scenario: Option<PathBuf>,
    /// The scenario's controller to simulate (default: its first trial's).
    #[arg(long)]
    pub controller: Option<String>,
    /// Open the loop: drive the plant with the recorded command instead of the controller,
    /// and report the residual (recorded minus simulated envelope) band by band: what the
    /// plant model and its disturbances leave unexplained, free of the feedback's answer.
    /// The agreement targets are for the closed loop: this mode exits 0 when it runs.
    #[arg(long)]
    pub open_loop: bool,
    /// With --open-loop: size the disturbance of the regulator's output pressure that would
    /// explain the residual (the first realisation run again without the scenario's
    /// disturbance and with 1000 Pa; docs/signal-chain.md §8). An upper bound: the residual
    /// holds the model's own error too.
    #[arg(long, requires = "open_loop")]
    pub size_disturbance: bool,
    /// Simulated realisations (start phase and random streams seeded apart from the
    /// scenario's base seed): the targets are judged on their mean, the slow oscillation on
    /// their mean spectrum. 1 simulates the scenario's trial as written.
    #[arg(long, default_value_t = 8)]
    pub realisations: usize,
    /// Output folder (default: out/compare-<scenario name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML); default: the embedded paper-flow-sweep.toml.
    pub scenario: Option<PathBuf>,
    /// Output folder (default: out/<scenario name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    pub json: bool,
    /// Lattice-Boltzmann backend: `auto` (a hardware GPU if one exists, else the CPU), `cpu`,
    /// `gpu` (default: the scenario's `flow.lbm.backend`, itself `auto`).
    #[arg(long)]
    pub backend: Option<BackendChoice>,
    /// Complete an interrupted run in its output folder: the scenario is the one the folder's
    /// journal holds, the trials it kept are not run again, the missing ones run with the same
    /// seeds, and the outputs equal an uninterrupted run's.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "out"])]
    pub resume: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Suite to run (default: all). Suites: controller, body, lbm, lbm3d, fsi, fsi3d.
    #[arg(long, conflicts_with = "study")]
    pub suite: Option<String>,
    /// Run the quick subset (what CI runs); with `--study`, the study's quick grid.
    #[arg(long)]
    pub quick: bool,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Backend of the lattice-Boltzmann suite: `cpu` (default), `gpu`, `auto`.
    #[arg(long, default_value = "cpu")]
    pub backend: BackendChoice,
    /// Run a study instead of the suites: the measurements behind a suite's tolerances, a row
    /// per setting and no pass or fail. Studies: rom-cross-check (the reduced-order flow and
    /// the lattice tank on the same prescribed body wave, with the linear strip and plate
    /// theories, at each speed; 300 cells across and 2 + 4 periods, `--quick` 150 and 2 + 2).
    #[arg(long)]
    pub study: Option<String>,
    #[command(flatten)]
    pub study_settings: StudySettings,
}

/// Settings of `validate --study rom-cross-check` (each overrides the study's default).
#[derive(Debug, Args)]
pub struct StudySettings {
    /// Lattice cells across the 0.6 m test section.
    #[arg(long, requires = "study")]
    pub cells_across: Option<usize>,
    /// Flapping periods before the measurement (the first is the smooth start).
    #[arg(long, requires = "study")]
    pub startup_periods: Option<usize>,
    /// Flapping periods measured.
    #[arg(long, requires = "study")]
    pub measured_periods: Option<usize>,
    /// Tip half-amplitude of the body wave [m] (default 0.04, the robot's).
    #[arg(long, requires = "study")]
    pub tip_amplitude_m: Option<f64>,
    /// Flow speeds [cm/s], comma-separated (default: the paper's five).
    #[arg(long, requires = "study", value_delimiter = ',')]
    pub speeds_cm_s: Option<Vec<f64>>,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Benchmark: `controller` (ns per PID-LRLES step), `body` (realtime factor of the fish),
    /// `trial` (realtime factor of one closed-loop trial in the reduced-order flow), `lbm`
    /// (MLUPS and roofline fraction of the lattice-Boltzmann kernel), `lbm3d` (the same for
    /// the D3Q19 CPU kernel on 128³ cells), `fsi` (realtime
    /// factor of one coupled trial: the fish in the lattice tank of paper-flow-sweep-lbm.toml),
    /// `fsi3d` (the same with the fish's surface in the 3D tank of fish-lbm3d-quick.toml, beside
    /// the bare D3Q19 kernel on its grid),
    /// `dmd` (seconds of the DMD of a 600 x 300 stack of `--steps` frames, default 200) or
    /// `sweep` (the local sweep runner's speed-up over one worker on `--steps` reduced-order
    /// units, default 8).
    pub name: String,
    /// Number of steps or repetitions (default chosen per benchmark).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Print one JSON document on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Backend of `bench lbm` and `bench fsi`: `cpu` (default: rayon kernel vs a STREAM
    /// copy), `gpu` (wgpu kernels vs a device-to-device copy), `auto`.
    #[arg(long, default_value = "cpu")]
    pub backend: BackendChoice,
    /// `bench lbm --backend gpu`: one small lattice per case instead of the full sizes (a
    /// smoke test of the benchmark itself, e.g. on a software adapter in CI; not a figure);
    /// `bench fsi`: the quick scenario's coarse lattice.
    #[arg(long)]
    pub quick: bool,
    /// `bench fsi`: wall and CPU time per part of the coupled step (the lattice sweep, its
    /// boundary parts, the immersed boundary's parts, the rod, the controller, the
    /// observers), per body step and as shares of the trial's wall time, with the cores busy
    /// in each part and, on the GPU path, the host-device transfers per body step.
    #[arg(long)]
    pub profile: bool,
}
