//! `xytune frf`: the measured frequency response from current to velocity of a multisine or
//! chirp excitation log (Welch H1 over Hann windows with 50 % overlap, and the coherence)
//! beside the linear model's, `ẍ = b·u − (B/M)·ẋ` sampled as the log is
//! ([`xytune_core::ident::frf::model_response`]): the nominal model's, or a fit's
//! (`--model plant.json`).

use std::path::Path;
use std::process::ExitCode;

use anyhow::Result;
use serde::Serialize;
use xytune_core::ident::fit::{velocity, Ratios};
use xytune_core::ident::frf::{db_deg, model_response, welch_h1};
use xytune_core::ident::signal::SignalKind;
use xytune_core::plant::AxisParams;

use super::identlog::{self, axis_name};
use crate::cli::FrfArgs;
use crate::input::InvalidInput;

/// One row of the output.
#[derive(Debug, Clone, Serialize)]
pub struct FrfRow {
    /// Frequency, Hz.
    pub f_hz: f64,
    /// |H|, dB re 1 (m/s)/A.
    pub mag_db: f64,
    /// ∠H, degrees.
    pub phase_deg: f64,
    /// γ².
    pub coherence: f64,
    /// The model's |H|, dB.
    pub model_mag_db: f64,
    /// The model's ∠H, degrees.
    pub model_phase_deg: f64,
}

#[derive(Debug, Serialize)]
struct FrfOut<'a> {
    axis: &'static str,
    /// Where the model comes from: `nominal` or the plant file.
    model: String,
    b: f64,
    viscous_per_mass: f64,
    segment_samples: usize,
    segments: usize,
    rows: &'a [FrfRow],
}

/// The FRF rows of the log in `dir` against the linear part of `model` (or the nominal
/// axis): the bins inside the excited band.
pub fn frf_rows(
    dir: &Path,
    model: Option<AxisParams>,
) -> Result<(Vec<FrfRow>, usize, usize, Ratios)> {
    let log = identlog::read(dir)?;
    if log.summary.signal.signal == SignalKind::Steps {
        return Err(InvalidInput(format!(
            "log {}: a steps excitation has no band-limited spectrum to average; excite with --signal multisine or chirp",
            dir.display()
        ))
        .into());
    }
    let axis = log.excited_axis();
    let nseg = log.summary.signal.period_samples;
    let ts = log.scenario.control_period;
    // One multisine period of transient first, then at least two segments.
    let periods = 3.0 * nseg as f64 * ts * log.summary.signal.f_low;
    let (u, x) = log.axis_data(dir, axis, periods.max(4.0))?;
    let y = velocity(&x, ts);
    let pts = welch_h1(&u[nseg..], &y[nseg..], nseg, ts);
    let segments = (u.len() - nseg - nseg / 2) / (nseg / 2);
    let p = model.unwrap_or(*log.scenario.plant.axis(axis));
    let r = Ratios::of(&p);
    let sig = log.summary.signal;
    let rows = pts
        .iter()
        .filter(|p| p.f >= sig.f_low && p.f <= sig.f_high)
        .map(|p| {
            let (mag_db, phase_deg) = db_deg(p.h);
            let (model_mag_db, model_phase_deg) = db_deg(model_response(r.b, r.viscous, ts, p.f));
            FrfRow {
                f_hz: p.f,
                mag_db,
                phase_deg,
                coherence: p.coherence,
                model_mag_db,
                model_phase_deg,
            }
        })
        .collect();
    Ok((rows, nseg, segments, r))
}

/// `xytune frf`.
pub fn frf(args: &FrfArgs) -> Result<ExitCode> {
    let log = identlog::read(&args.log)?;
    let axis = log.excited_axis();
    let model = match &args.model {
        Some(path) => Some(super::fit::read_plant_axis(path, axis)?),
        None => None,
    };
    let (rows, nseg, segments, r) = frf_rows(&args.log, model)?;
    let source = match &args.model {
        Some(p) => p.display().to_string(),
        None => "nominal".to_string(),
    };
    if args.json {
        crate::report::print_json(&FrfOut {
            axis: axis_name(axis),
            model: source,
            b: r.b,
            viscous_per_mass: r.viscous,
            segment_samples: nseg,
            segments,
            rows: &rows,
        })?;
    } else {
        if !args.csv {
            println!(
                "# axis {}: H1 from current to velocity, {segments} Hann segments of {nseg} samples, 50 % overlap; model ({source}): b = {:.6e} m/s²/A, B/M = {:.6e} 1/s",
                axis_name(axis),
                r.b,
                r.viscous
            );
        }
        println!("f_hz,mag_db,phase_deg,coherence,model_mag_db,model_phase_deg");
        for w in &rows {
            println!(
                "{:.6},{:.4},{:.3},{:.5},{:.4},{:.3}",
                w.f_hz, w.mag_db, w.phase_deg, w.coherence, w.model_mag_db, w.model_phase_deg
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
