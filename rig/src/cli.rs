//! Command-line interface.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Tune and validate XY-stage trajectory controllers: headless runs and the stage driver.
#[derive(Debug, Parser)]
#[command(name = "xytune", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the paper's Table 2 reproduction: four contours × (conventional CMAC SMC,
    /// DFCMACSMC, PID+FF) and print ATE/TESD in µm next to the paper's figures.
    Reproduce {
        /// Print a JSON array instead of the table.
        #[arg(long)]
        json: bool,
        /// Reproduction scenario to start from (default: the built-in preset).
        #[arg(long)]
        scenario: Option<String>,
        /// Score each run from SECONDS on: the first SECONDS (finite, ≥ 0, shorter than
        /// the run) are left out of every index, and `samples` counts the scored ones.
        #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
        skip: Option<f64>,
        /// Run every scenario with this many control periods of loop delay (0 to 4; the
        /// command computed at period k acts from period k + N), in place of the scenario's
        /// own `loop_delay`.
        #[arg(long, value_name = "PERIODS")]
        loop_delay: Option<u32>,
        /// The fair comparison: tune every controller with the same optimiser, budget,
        /// seed and training contours (the two CMAC controllers over the same six gains in
        /// the same box), score each on all four contours, add the ablation at equal
        /// adaptation gain and each row's stability margins. Without --scenario it runs
        /// on the reproduction and robustness presets.
        #[arg(long)]
        fair: bool,
        /// With --fair: evaluations per controller.
        #[arg(long, default_value_t = 200, requires = "fair")]
        budget: usize,
        /// With --fair: the seeds, comma-separated; each seed is a whole comparison (every
        /// controller tuned with it), and the tables show their spread.
        #[arg(long, default_value = "0", value_delimiter = ',', requires = "fair")]
        seed: Vec<u64>,
        /// With --fair: the training contours, comma-separated (the others are held out).
        #[arg(long, default_value = "circle,heart", requires = "fair")]
        train: String,
        /// With --fair: the plants tuned on.
        #[arg(long, value_enum, default_value = "nominal", requires = "fair")]
        plants: PlantsArg,
        /// With --fair: threads (default: one per core).
        #[arg(long, requires = "fair")]
        jobs: Option<usize>,
    },
    /// Run one scenario and print its metrics.
    Sim {
        /// A scenario JSON file or a share token.
        #[arg(long)]
        scenario: String,
        /// Write the trace as CSV (SI units: s, m, A); `-` writes it to stdout, and the
        /// indices are then not printed.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print metrics as JSON.
        #[arg(long)]
        json: bool,
        /// Score the run from SECONDS on: the first SECONDS (finite, ≥ 0, shorter than
        /// the run) are left out of every index, and `samples` counts the scored ones.
        #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
        skip: Option<f64>,
    },
    /// Print a preset scenario as JSON: reproduction, robustness, robustness-ccc, robustness-ilc, paper-switching, circle, bowknot, heart or star.
    Preset {
        /// Preset name.
        #[arg(required_unless_present = "list")]
        name: Option<String>,
        /// Print the preset names, one a line, instead.
        #[arg(long, conflicts_with = "name")]
        list: bool,
    },
    /// Print the share token of a scenario file (or re-encode a token).
    Token {
        /// A scenario JSON file or a share token.
        scenario: String,
    },
    /// Serve the simulated stage behind the UDP drive protocol (docs/wire-protocol.md),
    /// with the drive's 5 ms command watchdog and fault latches. Prints
    /// `listening on ADDR` once bound, then runs until killed or Ctrl-C.
    Emulate(EmulateArgs),
    /// Run a scenario's contour on a stage in real time with its controller and the safety
    /// supervisor; print the metrics of `xytune sim` and the loop's jitter. Exit status 0
    /// when done, 3 on a safety stop (its reason and cycle are printed), 2 on invalid
    /// input. Ctrl-C performs a category 1 stop (a second Ctrl-C: category 0).
    Run(RunArgs),
    /// Move the stage to a point (jog, park): a jerk-limited straight move from where it is,
    /// with the scenario's controller under the limits a run of it uses. A target or a stage
    /// outside the soft limits is refused before anything moves (exit status 2); 3 on a
    /// safety stop. With `--stage sim` the simulated stage starts at the contour's start.
    Move(MoveArgs),
    /// Print the safety limits a run of a scenario uses, as pretty JSON in the form
    /// `xytune run --limits` reads (derived from the scenario; with --limits, that file
    /// merged over them). Exit status 2 on invalid input.
    Limits {
        /// A scenario JSON file or a share token.
        #[arg(long)]
        scenario: String,
        /// A limits file to merge over the derived limits, as `xytune run --limits`.
        #[arg(long)]
        limits: Option<PathBuf>,
    },
    /// Tune free scenario fields with CMA-ES: each candidate runs on the training contours
    /// (× the plant set) and is scored by the objective; the result is shown on the training
    /// and the held-out validation contours. A progress bar with ETA and the best objective
    /// so far goes to stderr. Exit status 2 on invalid input.
    Tune(TuneArgs),
    /// Identification: excite one axis through the safety supervisor (a low-bandwidth
    /// position hold from the nominal model plus a multisine, chirp or steps in current)
    /// and log it like `xytune run`. Exit status 0 when done, 3 on a safety stop, 2 on
    /// invalid input. See docs/identification.md.
    Excite(ExciteArgs),
    /// Fit one axis's model (b = K_t/M, B/M, Coulomb, static, Stribeck velocity, load)
    /// to an excitation log by output error; print each estimate with its standard error,
    /// the fit on a held-out segment and the residual. Exit status 2 on a bad log.
    Fit(FitArgs),
    /// The frequency response from current to velocity of a multisine or chirp log
    /// (Welch H1, Hann, 50 % overlap, coherence) beside the linear model's. Exit status 2
    /// on a bad log.
    Frf(FrfArgs),
    /// Monte-Carlo robustness studies and sweeps: plan one, run it (sharded, resumable),
    /// merge the results into statistics per contour and controller.
    #[command(subcommand)]
    Study(StudyCommand),
}

// The argument structs carry no doc comment of their own: the variant's comment above is the
// subcommand's help, and a struct comment would replace it.

#[derive(Debug, Args)]
pub struct EmulateArgs {
    /// Address to listen on, e.g. 127.0.0.1:5005 (port 0 picks a free one).
    #[arg(long)]
    pub listen: String,
    /// Scenario whose plant, sensing and period to emulate (default: the reproduction
    /// preset); the stage starts at rest at the start of its reference.
    #[arg(long)]
    pub scenario: Option<String>,
    /// Override the servo period, ms.
    #[arg(long)]
    pub period_ms: Option<f64>,
    /// Command watchdog, ms (default: 5 ms, or 5.5 periods when longer).
    #[arg(long)]
    pub watchdog_ms: Option<f64>,
    /// Extra latency of the emulated drive, servo periods (0 to 4): a command acts on the
    /// plant this many periods after the position it answers was sampled, as the scenario's
    /// `loop_delay` does in simulation (default: the scenario's own).
    #[arg(long)]
    pub loop_delay: Option<u32>,
    /// Ask for SCHED_FIFO and locked memory (ignored with a warning where not permitted).
    #[arg(long)]
    pub realtime: bool,
}

/// An axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AxisArg {
    /// The X axis.
    X,
    /// The Y axis.
    Y,
}

impl AxisArg {
    /// Index, 0 = X.
    pub fn index(self) -> usize {
        match self {
            AxisArg::X => 0,
            AxisArg::Y => 1,
        }
    }
}

/// An excitation signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SignalArg {
    /// Periodic multisine, random phases from the scenario's seed.
    Multisine,
    /// Logarithmic sweep over the band.
    Chirp,
    /// Random current levels held 1/(2·f_high) to 1/(2·f_low).
    Steps,
}

#[derive(Debug, Args)]
pub struct ExciteArgs {
    /// `sim` (the scenario's true plant: its nominal plant with `plant.mismatch` applied)
    /// or `udp://HOST:PORT`.
    #[arg(long)]
    pub stage: String,
    /// A scenario JSON file or a share token (its plant is the nominal model the hold is
    /// designed from; its seed draws the signal).
    #[arg(long)]
    pub scenario: String,
    /// The axis to excite (the other one is held).
    #[arg(long, value_enum)]
    pub axis: AxisArg,
    /// The signal.
    #[arg(long, value_enum)]
    pub signal: SignalArg,
    /// Band F1-F2, Hz (e.g. 2-100).
    #[arg(long)]
    pub band: String,
    /// Peak current of the signal, A.
    #[arg(long)]
    pub amplitude: f64,
    /// Duration, s.
    #[arg(long)]
    pub duration: f64,
    /// Write the log (scenario token, trace CSV, events, summary) into DIR (created; it
    /// must be empty or absent).
    #[arg(long)]
    pub log: PathBuf,
    /// Safety limits as in `xytune run --limits`.
    #[arg(long)]
    pub limits: Option<PathBuf>,
    /// With `--stage sim`: run on a virtual clock, as fast as possible.
    #[arg(long)]
    pub lockstep: bool,
    /// Real-time overruns in a row that stop the stage (category 0), 1 to 1000.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub max_overruns: u32,
    /// Accepted for older scripts: SCHED_FIFO and locked memory are the default on a real
    /// clock, as for `xytune run`.
    #[arg(long, hide = true)]
    pub realtime: bool,
    /// Run without SCHED_FIFO and locked memory.
    #[arg(long, conflicts_with = "realtime")]
    pub no_realtime: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct FitArgs {
    /// An excitation log directory (`xytune excite --log`).
    #[arg(long)]
    pub log: PathBuf,
    /// The axis to fit (default: the excited one).
    #[arg(long, value_enum)]
    pub axis: Option<AxisArg>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the fitted axis as a scenario fragment `{"plant": {"x": {...}}}`, or with
    /// --apply-to, a whole scenario.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A scenario whose plant axis the fit replaces (mismatch reset to 1): --out then
    /// holds that whole scenario, which `xytune sim` reads.
    #[arg(long, requires = "out")]
    pub apply_to: Option<String>,
}

#[derive(Debug, Args)]
pub struct FrfArgs {
    /// A multisine or chirp excitation log directory.
    #[arg(long)]
    pub log: PathBuf,
    /// Print CSV (f_hz,mag_db,phase_deg,coherence,model_mag_db,model_phase_deg).
    #[arg(long, conflicts_with = "json")]
    pub csv: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Beside the data: the linear part (b, B/M) of this fit instead of the nominal
    /// model's; a `plant.json` written by `xytune fit --out`.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// `sim` (the simulated stage in-process) or `udp://HOST:PORT` (a drive, or
    /// `xytune emulate`).
    #[arg(long)]
    pub stage: String,
    /// A scenario JSON file or a share token.
    #[arg(long)]
    pub scenario: String,
    /// Write the run's log (scenario token, trace CSV, events, summary) into a new
    /// directory under DIR.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Safety limits as JSON: any of the keys `xytune limits` prints, merged over the limits
    /// derived from the scenario (an unknown key, a bad value or a current limit above the
    /// scenario's `plant.current_limit` exits with status 2).
    #[arg(long)]
    pub limits: Option<PathBuf>,
    /// SCHED_FIFO and locked memory are asked for by default on a real clock (refused with
    /// a warning where not permitted); this flag is accepted for older scripts.
    #[arg(long, hide = true)]
    pub realtime: bool,
    /// Run without SCHED_FIFO and locked memory.
    #[arg(long, conflicts_with = "realtime")]
    pub no_realtime: bool,
    /// Pin the process to CPU N (refused with a warning where not permitted).
    #[arg(long)]
    pub cpu: Option<usize>,
    /// With `--stage sim`: run on a virtual clock, as fast as possible.
    #[arg(long)]
    pub lockstep: bool,
    /// Real-time overruns (periods the host missed) in a row that stop the stage
    /// (category 0), 1 to 1000.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub max_overruns: u32,
    /// Run N trials back to back, learning a feed-forward from each (the scenario's `ilc`
    /// section gives the law; docs/ilc.md), 1 to 50. More than one needs `--stage sim`.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub trials: Option<u32>,
    /// Start from a feed-forward saved by an earlier series (`--ilc-out`).
    #[arg(long)]
    pub ilc_from: Option<PathBuf>,
    /// With `--trials`: save the learned feed-forward to FILE after each completed trial
    /// (atomically; a trial ended by a safety stop leaves the last one saved).
    #[arg(long)]
    pub ilc_out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct MoveArgs {
    /// `sim` or `udp://HOST:PORT`, as for `xytune run`.
    #[arg(long)]
    pub stage: String,
    /// A scenario JSON file or a share token: the controller, the plant and the limits.
    #[arg(long)]
    pub scenario: String,
    /// The target, `X,Y` in mm.
    #[arg(long, allow_hyphen_values = true)]
    pub to: String,
    /// Safety limits as for `xytune run --limits`.
    #[arg(long)]
    pub limits: Option<PathBuf>,
    /// With `--stage sim`: run on a virtual clock, as fast as possible.
    #[arg(long)]
    pub lockstep: bool,
    /// Accepted for older scripts: SCHED_FIFO and locked memory are the default on a real
    /// clock, as for `xytune run`.
    #[arg(long, hide = true)]
    pub realtime: bool,
    /// Run without SCHED_FIFO and locked memory.
    #[arg(long, conflicts_with = "realtime")]
    pub no_realtime: bool,
    /// Print the move's report as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct TuneArgs {
    /// A scenario JSON file or a share token: the starting point.
    #[arg(long)]
    pub scenario: String,
    /// The free fields, comma-separated, each `PATH[:lin|:log][=MIN..MAX]` (e.g.
    /// `gains.cmac.r1`, `gains.cmac.c1:log=30..3000`). A bare PATH searches a decade on
    /// each side of its value on a log scale (linear over the valid range for a field at 0
    /// or one that can be negative); with a scale and no bounds, the whole valid range;
    /// with bounds and no scale, log when MIN > 0.
    #[arg(long, value_delimiter = ',', required = true)]
    pub free: Vec<String>,
    /// Evaluations in all (the first is the starting point itself).
    #[arg(long)]
    pub budget: usize,
    /// Training contours, comma-separated: circle, bowknot, heart, star.
    #[arg(long)]
    pub train: String,
    /// Held-out validation contours, comma-separated (not used by the search).
    #[arg(long)]
    pub validate: Option<String>,
    /// Plants each candidate runs on: the scenario's (nominal) or it and seven perturbed
    /// variants (robust: exact model, mass ×1.5, friction ×1.3, K_t ×0.9, all three,
    /// +0.02 A backlash, one more period of loop delay).
    #[arg(long, value_enum, default_value = "nominal")]
    pub plants: PlantsArg,
    /// The index each run is scored by.
    #[arg(long, value_enum, default_value = "ate")]
    pub objective: IndexArg,
    /// How runs (contours × plants) combine.
    #[arg(long, value_enum, default_value = "mean")]
    pub aggregate: AggregateArg,
    /// Weight of the RMS current in the objective, m/A (0 = off).
    #[arg(long, default_value_t = 0.0)]
    pub effort_weight: f64,
    /// Weight of the RMS period-to-period command change, m/A (0 = off).
    #[arg(long, default_value_t = 0.0)]
    pub chattering_weight: f64,
    /// Score each run from SECONDS on (as `xytune sim --skip`).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub skip: Option<f64>,
    /// The optimiser's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Threads evaluating candidates (default: all cores); the result does not depend on it.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the tuned scenario (the whole scenario, as `xytune preset` writes one).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `--plants`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum PlantsArg {
    /// The scenario's plant.
    Nominal,
    /// The scenario's plant and seven perturbed variants.
    Robust,
}

/// `--objective`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum IndexArg {
    /// Average tracking error (the paper's ATE).
    Ate,
    /// RMS tracking error.
    Rms,
    /// Mean contour error.
    #[value(name = "contour_mean")]
    ContourMean,
    /// Largest contour error.
    #[value(name = "contour_max")]
    ContourMax,
}

/// `--aggregate`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum AggregateArg {
    /// The mean over contours × plants.
    Mean,
    /// The worst.
    Worst,
}

impl From<PlantsArg> for xytune_core::tune::PlantSet {
    fn from(p: PlantsArg) -> Self {
        match p {
            PlantsArg::Nominal => xytune_core::tune::PlantSet::Nominal,
            PlantsArg::Robust => xytune_core::tune::PlantSet::Robust,
        }
    }
}

/// `xytune study`.
#[derive(Debug, Subcommand)]
pub enum StudyCommand {
    /// Print the number of runs and an estimate of the time on this machine (from a few
    /// timed runs).
    Plan {
        /// The study JSON file.
        study: PathBuf,
        /// Threads the estimate is for (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Run a study, or shard K of N of it, writing one JSON line per run; an existing
    /// results file of the same study is resumed (its finished runs are not made again).
    Run {
        /// The study JSON file.
        study: PathBuf,
        /// Run only shard K of N (0 ≤ K < N): the runs whose index is K modulo N.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Threads (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// The results file (JSON lines; its first line names the study).
        #[arg(long, default_value = "results.jsonl")]
        out: PathBuf,
    },
    /// Print an example study as JSON (the files of assets/studies).
    Preset {
        /// Study name.
        #[arg(required_unless_present = "list")]
        name: Option<String>,
        /// List the names.
        #[arg(long)]
        list: bool,
    },
    /// Merge results files of one study: per grid point, contour and controller, the
    /// mean, median, 95th percentile and worst of each index, and the worst run.
    Merge {
        /// Results files (of shards, or of one run).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long, conflicts_with = "csv")]
        json: bool,
        /// Print the summary as CSV, one row per group and index.
        #[arg(long)]
        csv: bool,
    },
}
