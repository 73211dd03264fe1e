//! What the commands print: the metrics of a run as text or as JSON (in the paper's units),
//! the reproduction table, and the summary of a stage run.

use anyhow::Result;
use serde::Serialize;
use xytune_core::diagnostics::Diagnostics;
use xytune_core::health::Health;
use xytune_core::hw::StageStats;
use xytune_core::metrics::{Metrics, ScoringWindow};
use xytune_core::nurbs::ContourPreset;
use xytune_core::safety::{SafetyLimits, StopEvent};
use xytune_core::scenario::Scenario;
use xytune_core::sim::Trace;
use xytune_core::study::Indices;
use xytune_rig::link::LinkStats;
use xytune_rig::paper;
use xytune_rig::realtime::JitterStats;
use xytune_rig::stage_run::RunReport;

mod trials;

pub use trials::print_trials;

/// Print `value` as pretty JSON on a line of its own.
pub fn print_json<T: Serialize + ?Sized>(value: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// The metrics of `trace` against the scenario's contour, over the samples in `window`.
pub fn metrics(s: &Scenario, trace: &Trace, window: ScoringWindow) -> Result<Metrics> {
    let curve = s.curve()?;
    Ok(Metrics::of_window(trace, &curve, window))
}

/// Metrics in the units of the paper (µm), for JSON output.
#[derive(Debug, Serialize)]
pub struct MetricsReport {
    contour: String,
    controller: &'static str,
    /// The indices in µm, A and A/s (the same fields as a study's outcome).
    #[serde(flatten)]
    indices: Indices,
    /// Seconds skipped at the start (only with `--skip`).
    #[serde(skip_serializing_if = "Option::is_none")]
    skip_s: Option<f64>,
    /// Last scored second when the scenario stops scoring at the end of the path.
    #[serde(skip_serializing_if = "Option::is_none")]
    until_s: Option<f64>,
    samples: usize,
    /// Controller diagnostics per axis, over the whole run (`xytune sim` and `reproduce`).
    #[serde(skip_serializing_if = "Option::is_none")]
    diagnostics: Option<Diagnostics>,
    /// Whether the controller held together (`xytune sim` and `reproduce`).
    #[serde(skip_serializing_if = "Option::is_none")]
    health: Option<HealthReport>,
    /// Each ILC trial's indices, when the scenario learns over trials (the keys above are
    /// the last trial's).
    #[serde(skip_serializing_if = "Option::is_none")]
    trials: Option<Vec<trials::TrialReport>>,
    /// The ILC series' outcome, beside `trials`.
    #[serde(skip_serializing_if = "Option::is_none")]
    ilc: Option<trials::SeriesReport>,
}

/// A run's [`Health`] in the report's units.
#[derive(Debug, Serialize)]
pub struct HealthReport {
    /// `ok`, `diverged`, `saturating`, `weights_at_bound` or `integrator_at_clamp`: the worst.
    state: &'static str,
    /// Every condition found, worst first.
    flags: Vec<&'static str>,
    /// Largest tracking error, µm.
    max_error_um: f64,
    /// RMS error of the last tenth ÷ the rest's after the first tenth (null under 20 periods).
    growth: f64,
    /// Time with a command at the current limit, s.
    saturated_s: f64,
    /// Largest |weight| ÷ weight_bound per axis (CMAC controllers).
    #[serde(skip_serializing_if = "Option::is_none")]
    weight_use: Option<[f64; 2]>,
    /// Fraction of periods with the integrator at its clamp per axis (PID+FF).
    #[serde(skip_serializing_if = "Option::is_none")]
    integrator_clamped: Option<[f64; 2]>,
}

impl From<&Health> for HealthReport {
    fn from(h: &Health) -> Self {
        HealthReport {
            state: h.state.id(),
            flags: h.flags.iter().map(|f| f.id()).collect(),
            max_error_um: h.max_error * 1e6,
            growth: h.growth,
            saturated_s: h.saturated_time,
            weight_use: h.weight_use,
            integrator_clamped: h.integrator_clamped,
        }
    }
}

impl MetricsReport {
    /// The report of `m` for scenario `s`, scored in `window` when one was asked for.
    pub fn new(s: &Scenario, m: &Metrics, window: Option<ScoringWindow>) -> Self {
        MetricsReport {
            contour: contour_name(s),
            controller: s.controller.id(),
            indices: Indices::of(m),
            skip_s: window.map(|w| w.skip),
            until_s: window.and_then(|w| w.until),
            samples: m.samples,
            diagnostics: None,
            health: None,
            trials: None,
            ilc: None,
        }
    }

    /// Whether the run's health says it diverged.
    pub fn diverged(&self) -> bool {
        self.health.as_ref().is_some_and(|h| h.state == "diverged")
    }

    /// The report with the run's health.
    pub fn with_health(self, h: &Health) -> Self {
        MetricsReport {
            health: Some(h.into()),
            ..self
        }
    }

    /// The report with each trial's indices (`trials`) and the series' outcome (`ilc`).
    pub fn with_trials(self, t: &xytune_core::ilc::trials::Trials) -> Self {
        MetricsReport {
            trials: Some(trials::TrialReport::all(t)),
            ilc: Some(trials::SeriesReport::of(t)),
            ..self
        }
    }

    /// "first → last (best b at trial i)" of the ATE, when the report has trials.
    pub fn trials_summary(&self) -> Option<String> {
        let best = self.ilc.as_ref().map_or(0, |s| s.best_trial);
        trials::ate_summary(self.trials.as_ref()?, best)
    }

    /// The report with the run's controller diagnostics.
    pub fn with_diagnostics(self, d: Diagnostics) -> Self {
        MetricsReport {
            diagnostics: Some(d),
            ..self
        }
    }
}

fn contour_name(s: &Scenario) -> String {
    ContourPreset::of(&s.contour)
        .map(|p| p.name().to_string())
        .unwrap_or_else(|| "custom".to_string())
}

/// Print the metrics as `xytune sim` does; `window` when one was asked for.
pub fn print_metrics(s: &Scenario, m: &Metrics, window: Option<ScoringWindow>) {
    println!("scenario    {}", s.name);
    println!("controller  {}", s.controller.label());
    println!("ATE         {:10.3} µm", m.ate * 1e6);
    println!("TESD        {:10.3} µm", m.tesd * 1e6);
    println!("max         {:10.3} µm", m.max * 1e6);
    println!("RMS         {:10.3} µm", m.rms * 1e6);
    println!(
        "contour     {:10.3} µm mean, {:.3} µm max",
        m.contour_mean * 1e6,
        m.contour_max * 1e6
    );
    println!("effort      {:10.4} A rms", m.effort);
    println!("chattering  {:10.2} A/s", m.chattering);
    if let Some(w) = window {
        println!("skipped     {:10.3} s at the start", w.skip);
        if let Some(until) = w.until {
            println!("scored to   {until:10.3} s (the end of the path)");
        }
    }
    println!("samples     {:10}", m.samples);
}

/// Print a run's health as `xytune sim` does: one line.
pub fn print_health(h: &Health) {
    let mut why = vec![format!("largest error {:.1} µm", h.max_error * 1e6)];
    if h.saturated_time > 0.0 {
        why.push(format!("{:.3} s at the current limit", h.saturated_time));
    }
    if let Some(u) = h.weight_use {
        why.push(format!(
            "weights up to {:.0} % of their bound",
            u[0].max(u[1]) * 100.0
        ));
    }
    if let Some(c) = h.integrator_clamped {
        if c[0].max(c[1]) > 0.0 {
            why.push(format!(
                "integrator at its clamp {:.1} % of the time",
                c[0].max(c[1]) * 100.0
            ));
        }
    }
    let flags: Vec<&str> = h.flags.iter().map(|f| f.label()).collect();
    let state = if flags.is_empty() {
        "ok".to_string()
    } else {
        flags.join(", ")
    };
    println!("health      {state} ({})", why.join("; "));
}

/// Print the controller diagnostics as `xytune sim` does, two lines per axis at most.
pub fn print_diagnostics(d: &Diagnostics) {
    for (name, a) in ["X", "Y"].into_iter().zip(d.axes()) {
        if let Some(line) = a.network_summary() {
            println!("network {name}   {line}");
        }
        println!("terms {name}     {}", a.terms_summary());
    }
}

/// Print the reproduction of the paper's Table 2 from `base`'s conditions and `rows`: for
/// each contour of [`ContourPreset::ALL`] in order, conventional CMAC SMC, DFCMACSMC and
/// PID+FF (twelve rows), scored in `window` when one was asked for.
pub fn print_reproduction(base: &Scenario, rows: &[MetricsReport], window: Option<ScoringWindow>) {
    println!("Reproduction of Mao et al. 2021, Table 2 (ATE / TESD in µm; paper in brackets)");
    println!(
        "conditions: Ts = {} ms, u = t/T with T = {} s, sub-step {} ms ({}), encoder {} µm, seed {}",
        base.control_period * 1e3,
        base.duration,
        base.substep * 1e3,
        base.integrator.id(),
        base.sensing.resolution * 1e6,
        base.seed
    );
    let m = &base.plant.mismatch;
    let d = &base.disturbance;
    println!(
        "plant: paper parameters × (mass {}, friction {}, K_t {}), backlash {}/{} A, coupling {}, \
         load {}/{} N; disturbance: sine {:?} N at {} Hz, noise {:?} N rms ({} Hz), step {:?} N",
        m.mass,
        m.friction,
        m.kt,
        base.plant.x.backlash,
        base.plant.y.backlash,
        base.plant.coupling,
        base.plant.x.load,
        base.plant.y.load,
        d.sine_amplitude,
        d.sine_frequency,
        d.noise_std,
        d.noise_bandwidth,
        d.step_force,
    );
    if let Some(w) = window {
        println!("scored: the first {} s of each run skipped", w.skip);
    }
    if let Some(ilc) = &base.ilc {
        println!(
            "ILC: each row is the last of {} trials ({} law, lead {}); trial 0's ATE below the table",
            ilc.trials,
            ilc.law.id(),
            ilc.lead
        );
    }
    println!();
    println!(
        "{:<9} {:>26} {:>26} {:>17} {:>8}",
        "contour", "conventional CMAC SMC", "DFCMACSMC", "PID+FF", "DFCMAC gain"
    );
    let mut sums = [[0.0; 2]; 3];
    for (i, (name, conv, dfc)) in paper::TABLE2.iter().enumerate() {
        let r = &rows[i * 3..i * 3 + 3];
        for (k, row) in r.iter().enumerate() {
            sums[k][0] += row.indices.ate_um / 4.0;
            sums[k][1] += row.indices.tesd_um / 4.0;
        }
        let gain = if r[0].diverged() || r[1].diverged() {
            "diverged".to_string()
        } else {
            format!(
                "{:.1} %",
                100.0 * (1.0 - r[1].indices.ate_um / r[0].indices.ate_um)
            )
        };
        println!(
            "{:<9} {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>6.2} {:>9}",
            name,
            r[0].indices.ate_um,
            r[0].indices.tesd_um,
            conv[0],
            conv[1],
            r[1].indices.ate_um,
            r[1].indices.tesd_um,
            dfc[0],
            dfc[1],
            r[2].indices.ate_um,
            r[2].indices.tesd_um,
            gain,
        );
    }
    let paper_avg = paper::TABLE2_AVERAGE;
    let cmac_diverged = rows
        .iter()
        .any(|r| r.diverged() && r.controller != "pid_ff");
    let gain = if cmac_diverged {
        "diverged".to_string()
    } else {
        format!("{:.1} %", 100.0 * (1.0 - sums[1][0] / sums[0][0]))
    };
    println!(
        "{:<9} {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>6.2} {:>9}",
        "average",
        sums[0][0],
        sums[0][1],
        paper_avg.0[0],
        paper_avg.0[1],
        sums[1][0],
        sums[1][1],
        paper_avg.1[0],
        paper_avg.1[1],
        sums[2][0],
        sums[2][1],
        gain,
    );
    let diverged: Vec<String> = rows
        .iter()
        .filter(|r| r.diverged())
        .map(|r| format!("{} on the {}", r.controller, r.contour))
        .collect();
    if !diverged.is_empty() {
        println!(
            "diverged (error over 1 mm or still growing): {}",
            diverged.join(", ")
        );
    }
    if base.ilc.is_some() {
        println!();
        println!("ILC, ATE in µm from trial 0 to the last:");
        for r in rows {
            if let Some(line) = r.trials_summary() {
                println!("  {:<9} {:<9} {line}", r.contour, r.controller);
            }
        }
    }
}

/// The summary of `xytune run`, as printed with `--json` and written into the run log.
#[derive(Debug, Serialize)]
pub struct RunSummary<'a> {
    stage: &'a str,
    completed: bool,
    cycles: u64,
    metrics: MetricsReport,
    jitter: JitterStats,
    stop: Option<StopEvent>,
    stop_message: Option<String>,
    stage_stats: StageCounters,
    link: Option<LinkStats>,
    log: Option<String>,
    /// What made the run: the limits used, the command line, the version.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    provenance: Option<Provenance>,
    /// The move to the contour's start before the run, when the stage was elsewhere.
    #[serde(skip_serializing_if = "Option::is_none")]
    approach: Option<MoveReport>,
}

/// What a move to a point did (the approach before a run, or `xytune move`).
#[derive(Debug, Clone, Serialize)]
pub struct MoveReport {
    /// Where the stage was, mm.
    pub from_mm: [f64; 2],
    /// Where it was sent, mm.
    pub to_mm: [f64; 2],
    /// Straight-line distance, mm.
    pub distance_mm: f64,
    /// Length of the move with its settling time, s.
    pub duration_s: f64,
    /// Distance from the target at the move's last cycle, µm.
    pub final_error_um: f64,
    /// The safety stop that ended the move, if one did.
    pub stop: Option<String>,
}

/// What made a run, for its summary: `version` (of the `xytune` binary; it embeds no git
/// commit), `command_line` (the arguments, the program's name first) and `limits` (the
/// safety limits the supervisor enforced: the derived ones with any `--limits` file merged).
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    version: &'static str,
    command_line: Vec<String>,
    limits: SafetyLimits,
}

impl Provenance {
    /// This process's version and command line, and `limits`.
    pub fn of_this_process(limits: SafetyLimits) -> Self {
        Provenance {
            version: env!("CARGO_PKG_VERSION"),
            command_line: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
            limits,
        }
    }
}

#[derive(Debug, Serialize)]
struct StageCounters {
    commands: u64,
    feedbacks: u64,
    errors: u64,
}

impl From<StageStats> for StageCounters {
    fn from(s: StageStats) -> Self {
        StageCounters {
            commands: s.commands,
            feedbacks: s.feedbacks,
            errors: s.errors,
        }
    }
}

impl<'a> RunSummary<'a> {
    /// The summary of a run on `stage` (the `--stage` argument) of scenario `s` with
    /// metrics `m`; `link` for a drive over UDP, `log` the run log's directory.
    pub fn new(
        stage: &'a str,
        s: &Scenario,
        m: &Metrics,
        report: &RunReport,
        link: Option<LinkStats>,
        log: Option<String>,
    ) -> Self {
        RunSummary {
            stage,
            completed: report.stop.is_none(),
            cycles: report.cycles,
            metrics: MetricsReport::new(s, m, None),
            jitter: report.jitter,
            stop: report.stop,
            stop_message: report.stop_message.clone(),
            stage_stats: report.stage.into(),
            link,
            log,
            provenance: None,
            approach: None,
        }
    }

    /// The summary with what made the run.
    pub fn with_provenance(self, p: &Provenance) -> Self {
        RunSummary {
            provenance: Some(p.clone()),
            ..self
        }
    }

    /// The summary with the move to the contour's start that came before the run.
    pub fn with_approach(self, approach: Option<MoveReport>) -> Self {
        RunSummary { approach, ..self }
    }
}

/// Print a move as one line, `what` first (`approach`, `move`).
pub fn print_move(what: &str, a: &MoveReport) {
    println!(
        "{what:<11} {:.3} mm from ({:.3}, {:.3}) to ({:.3}, {:.3}) mm in {:.2} s, {:.1} µm from the target at its end",
        a.distance_mm, a.from_mm[0], a.from_mm[1], a.to_mm[0], a.to_mm[1], a.duration_s, a.final_error_um
    );
}

/// Print a stage run as text: the metrics as `xytune sim` does, the loop's jitter, the
/// link's counters (over UDP) and the run log's directory.
pub fn print_run(s: &Scenario, m: &Metrics, report: &RunReport, summary: &RunSummary<'_>) {
    if let Some(a) = &summary.approach {
        print_move("approach", a);
    }
    print_metrics(s, m, None);
    let j = &report.jitter;
    println!(
        "jitter      {:10.1} µs median, {:.1} µs p99, {:.1} µs worst period error ({} cycles, {} overruns)",
        j.median_us, j.p99_us, j.worst_us, j.cycles, j.overruns
    );
    if let Some(l) = summary.link {
        println!(
            "link        {:10} bad of {} cycles: {} timeouts, {} corrupt, {} stale, {} duplicate; error counter max {}",
            l.bad, l.good + l.bad, l.timeouts, l.corrupt, l.stale, l.duplicates, l.max_error_counter
        );
    }
    if let Some(d) = &summary.log {
        println!("log         {d}");
    }
}
