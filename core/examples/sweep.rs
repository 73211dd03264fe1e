//! Evaluate one set of shared CMAC sliding-mode gains on the four contours, for both bases.
//!
//! This is how the reproduction preset's gains were explored: every candidate is scored
//! for the conventional CMAC SMC and DFCMACSMC with the same gains. Arguments are
//! `key=value` overrides of `presets::cmac_gains()`:
//!
//! ```text
//! cargo run --release -p xytune-core --example sweep -- c1=300 eta=100 phi=0.15 r1=0.5 er=1e-2 edr=1
//! ```
//!
//! keys: c1, eta, r1, er (e_range, m), edr (edot_range, m/s), phi (boundary layer, m/s;
//! 0 = sgn), layers, blocks, bound, leak, sigma, vc (velocity filter cutoff, Hz).

use std::process::ExitCode;

use xytune_core::control::{CmacSmcGains, Switching};
use xytune_core::metrics::Metrics;
use xytune_core::nurbs::ContourPreset;
use xytune_core::presets;
use xytune_core::scenario::ControllerKind;
use xytune_core::sim;

fn eval(g: CmacSmcGains, kind: ControllerKind, vc: f64) -> Result<(f64, f64, Vec<f64>), String> {
    let (mut ate, mut tesd, mut each) = (0.0, 0.0, vec![]);
    for p in ContourPreset::ALL {
        let mut s = presets::for_contour(p).with_controller(kind);
        s.gains.cmac = g;
        s.sensing.velocity_cutoff = vc;
        let m = Metrics::of(&sim::run(&s).map_err(|e| e.to_string())?, &p.curve());
        ate += m.ate * 1e6 / 4.0;
        tesd += m.tesd * 1e6 / 4.0;
        each.push((m.ate * 1e7).round() / 10.0);
    }
    Ok((ate, tesd, each))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("sweep: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(args: &[String]) -> Result<String, String> {
    let mut g = presets::cmac_gains();
    let mut vc = 0.0;
    for a in args {
        let (k, v) = a
            .split_once('=')
            .ok_or(format!("{a}: expected key=value"))?;
        let v: f64 = v.parse().map_err(|_| format!("{a}: not a number"))?;
        match k {
            "c1" => g.c1 = v,
            "eta" => g.eta = v,
            "r1" => g.r1 = v,
            "er" => g.e_range = v,
            "edr" => g.edot_range = v,
            "phi" if v > 0.0 => g.switching = Switching::Boundary { phi: v },
            "phi" => g.switching = Switching::Sign,
            "layers" => g.layout.layers = v as usize,
            "blocks" => g.layout.blocks = v as usize,
            "bound" => g.weight_bound = v,
            "leak" => g.leakage = v,
            "sigma" => g.layout.sigma = v,
            "vc" => vc = v,
            _ => return Err(format!("unknown key {k}")),
        }
    }
    let (a1, t1, e1) = eval(g, ControllerKind::CmacSmc, vc)?;
    let (a2, t2, e2) = eval(g, ControllerKind::Dfcmacsmc, vc)?;
    Ok(format!(
        "{} | conventional {a1:.2}/{t1:.2} µm {e1:?} | dfcmacsmc {a2:.2}/{t2:.2} µm {e2:?}",
        args.join(" ")
    ))
}
