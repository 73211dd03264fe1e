//! The subcommands' implementations.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{Context as _, Result};
use serde::Serialize;
use xytune_core::metrics::Metrics;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::{ControllerKind, Scenario, ScenarioError};
use xytune_core::sim::{self, Trace};

use crate::cli::{Cli, Command};

/// Invalid input (a scenario, a token, a file) exits with this status.
pub const EXIT_INVALID: u8 = 2;

/// Exit status for an error: 2 for invalid input, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if e.chain()
        .any(|c| c.is::<ScenarioError>() || c.is::<InvalidInput>())
    {
        EXIT_INVALID
    } else {
        1
    }
}

/// A bad argument or file that is not a scenario error.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InvalidInput(pub String);

/// Run a parsed command line.
pub fn dispatch(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Reproduce { json, scenario } => {
            let base = match scenario {
                Some(s) => load_scenario(&s)?,
                None => presets::reproduction(),
            };
            reproduce(&base, json)?;
        }
        Command::Sim {
            scenario,
            csv,
            json,
        } => {
            let s = load_scenario(&scenario)?;
            let trace = sim::run(&s)?;
            let m = metrics(&s, &trace)?;
            if let Some(path) = csv {
                write_csv(&path, &trace)?;
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&MetricsReport::new(&s, &m))?
                );
            } else {
                print_metrics(&s, &m);
            }
        }
        Command::Preset { name } => {
            let s = preset(&name)?;
            println!("{}", s.to_json());
        }
        Command::Token { scenario } => {
            let s = load_scenario(&scenario)?;
            println!("{}", s.to_token());
        }
        Command::Emulate {
            listen,
            scenario,
            period_ms,
            watchdog_ms,
            realtime,
        } => {
            return crate::drive::emulate(&crate::drive::EmulateArgs {
                listen,
                scenario,
                period_ms,
                watchdog_ms,
                realtime,
            })
        }
        Command::Run {
            stage,
            scenario,
            log,
            json,
            limits,
            realtime,
            lockstep,
            max_overruns,
        } => {
            return crate::drive::run(&crate::drive::RunArgs {
                stage,
                scenario,
                log,
                json,
                limits,
                realtime,
                lockstep,
                max_overruns,
            })
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A preset scenario by name.
pub fn preset(name: &str) -> Result<Scenario> {
    presets::by_name(name).ok_or_else(|| {
        let (last, rest) = presets::NAMES.split_last().unwrap_or((&"", &[]));
        InvalidInput(format!(
            "unknown preset {name:?} (expected {} or {last})",
            rest.join(", ")
        ))
        .into()
    })
}

/// A scenario from a file path or a share token.
pub fn load_scenario(arg: &str) -> Result<Scenario> {
    let path = Path::new(arg);
    if path.exists() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InvalidInput(format!("cannot read {arg}: {e}")))?;
        Scenario::from_token_or_json(&text).with_context(|| format!("invalid scenario in {arg}"))
    } else if arg.trim_start().starts_with('{') || arg.starts_with("xy") {
        Scenario::from_token_or_json(arg).context("invalid scenario token")
    } else {
        Err(InvalidInput(format!("{arg}: no such file, and not a share token")).into())
    }
}

/// The metrics of `trace` against the scenario's contour.
pub fn metrics(s: &Scenario, trace: &Trace) -> Result<Metrics> {
    let curve = s.contour.build().map_err(|e| ScenarioError {
        field: "contour".into(),
        message: e.to_string(),
    })?;
    Ok(Metrics::of(trace, &curve))
}

/// Metrics in the units of the paper (µm), for JSON output.
#[derive(Debug, Serialize)]
pub struct MetricsReport {
    contour: String,
    controller: &'static str,
    ate_um: f64,
    tesd_um: f64,
    max_um: f64,
    rms_um: f64,
    contour_mean_um: f64,
    contour_max_um: f64,
    effort_a: f64,
    chattering_a_per_s: f64,
    samples: usize,
}

impl MetricsReport {
    /// The report of `m` for scenario `s`.
    pub fn new(s: &Scenario, m: &Metrics) -> Self {
        MetricsReport {
            contour: contour_name(s),
            controller: s.controller.id(),
            ate_um: m.ate * 1e6,
            tesd_um: m.tesd * 1e6,
            max_um: m.max * 1e6,
            rms_um: m.rms * 1e6,
            contour_mean_um: m.contour_mean * 1e6,
            contour_max_um: m.contour_max * 1e6,
            effort_a: m.effort,
            chattering_a_per_s: m.chattering,
            samples: m.samples,
        }
    }
}

fn contour_name(s: &Scenario) -> String {
    ContourPreset::of(&s.contour)
        .map(|p| p.name().to_string())
        .unwrap_or_else(|| "custom".to_string())
}

/// Print the metrics as `xytune sim` does.
pub fn print_metrics(s: &Scenario, m: &Metrics) {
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
    println!("samples     {:10}", m.samples);
}

fn write_csv(path: &Path, trace: &Trace) -> Result<()> {
    let bytes = xytune_rig::runlog::trace_csv(trace)?;
    xytune_rig::runlog::write_atomic(path, &bytes)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// The paper's Table 2 (ATE, TESD in µm): conventional CMAC, DFCMACSMC.
const PAPER_TABLE2: [(&str, [f64; 2], [f64; 2]); 4] = [
    ("circle", [50.04, 17.53], [22.51, 7.92]),
    ("bowknot", [32.89, 11.48], [21.79, 7.62]),
    ("heart", [48.67, 17.04], [27.22, 9.52]),
    ("star", [32.79, 11.48], [21.88, 7.66]),
];

fn reproduce(base: &Scenario, json: bool) -> Result<()> {
    let kinds = [
        ControllerKind::CmacSmc,
        ControllerKind::Dfcmacsmc,
        ControllerKind::PidFf,
    ];
    let jobs: Vec<Scenario> = ContourPreset::ALL
        .into_iter()
        .flat_map(|p| kinds.map(|k| base.clone().with_controller(k).with_contour(p)))
        .collect();
    // The twelve runs are independent: spread them over the cores. Each run is a pure
    // function of its scenario, so the rows do not depend on the thread count.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = jobs.len().div_ceil(threads);
    let results: Vec<Result<MetricsReport>> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .map(|s| Ok(MetricsReport::new(s, &metrics(s, &sim::run(s)?)?)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec![Err(anyhow::anyhow!("a run panicked"))])
            })
            .collect()
    });
    let rows = results.into_iter().collect::<Result<Vec<_>>>()?;
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!("Reproduction of Mao et al. 2021, Table 2 (ATE / TESD in µm; paper in brackets)");
    println!(
        "conditions: Ts = {} ms, u = t/T with T = {} s, sub-step {} ms, encoder {} µm, seed {}",
        base.control_period * 1e3,
        base.duration,
        base.substep * 1e3,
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
    println!();
    println!(
        "{:<9} {:>26} {:>26} {:>17} {:>8}",
        "contour", "conventional CMAC SMC", "DFCMACSMC", "PID+FF", "DFCMAC gain"
    );
    let mut sums = [[0.0; 2]; 3];
    for (i, (name, conv, dfc)) in PAPER_TABLE2.iter().enumerate() {
        let r = &rows[i * 3..i * 3 + 3];
        for (k, row) in r.iter().enumerate() {
            sums[k][0] += row.ate_um / 4.0;
            sums[k][1] += row.tesd_um / 4.0;
        }
        println!(
            "{:<9} {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>6.2} {:>7.1} %",
            name,
            r[0].ate_um,
            r[0].tesd_um,
            conv[0],
            conv[1],
            r[1].ate_um,
            r[1].tesd_um,
            dfc[0],
            dfc[1],
            r[2].ate_um,
            r[2].tesd_um,
            100.0 * (1.0 - r[1].ate_um / r[0].ate_um),
        );
    }
    println!(
        "{:<9} {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>5.2} ({:>5.2}/{:>5.2}) {:>7.2} / {:>6.2} {:>7.1} %",
        "average",
        sums[0][0],
        sums[0][1],
        41.09,
        14.38,
        sums[1][0],
        sums[1][1],
        23.35,
        8.18,
        sums[2][0],
        sums[2][1],
        100.0 * (1.0 - sums[1][0] / sums[0][0]),
    );
    Ok(())
}
