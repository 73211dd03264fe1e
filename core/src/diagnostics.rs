//! Controller diagnostics of a run, per axis: whether the CMAC network is doing anything,
//! and which terms make up the command.
//!
//! For the CMAC controllers ([`NetworkDiagnostics`]):
//! * **visited range**, per input z₁ = e/e_range and z₂ = ė/edot_range: (max − min)/2 of the
//!   input over the run after clipping to [−1, 1], as the network sees it, so 0 when the input
//!   never moves and 1 when it sweeps the whole range;
//! * **cells**: the number of distinct hypercubes (layer, cell) the network activated at least
//!   once (the fuzzy network's whole 5 × 5 neighbourhood per layer counts), and **state
//!   cells**: the distinct hypercubes that contained the state (one per layer per sample, the
//!   binary network's cells), of `cells_total` = layers × (blocks + 1)²;
//! * **mean Σξ²**: the mean over the samples of the effective adaptation gain factor
//!   [`Cmac::strength_sq`], summed layer by layer (4 for the binary network with 4 layers, 6.28 at the origin for the
//!   shipped fuzzy one).
//!
//! For every controller ([`AxisDiagnostics`]):
//! * **outside the boundary layer**: the fraction of samples with |s| > Φ, for a switching term
//!   with a boundary layer (CMAC controllers with `sat(s/Φ)`, classic SMC); `None` (not
//!   applicable) for sgn(s), whose switching term is never linear, and for PID + FF;
//! * **term shares**: each term's RMS over the run, in A, and its share
//!   RMS(term) / Σⱼ RMS(termⱼ), so the shares are in [0, 1] and add up to 1 even when terms
//!   cancel. CMAC: adaptive ξᵀθ and switching; PID + FF: P = k_p·e, I (the integrator),
//!   D = k_d·ė and feed-forward; SMC: equivalent and switching; with cross-coupled contour
//!   control on, its correction is one more term, `cross_coupling`.
//!
//! Every figure is over all samples of the run (no scoring window).
//!
//! [`Diagnostics::of`] computes them from a scenario and its trace, replaying what each
//! controller saw rather than instrumenting the loop: the trace holds the controller's
//! inputs exactly (e = x_d − x as the loop computes it, the estimated velocity it was given,
//! and the reference velocity is the plan's at the sample's time), so the replay sees the
//! same numbers to the bit (tested), the simulation's hot path is untouched and a run the
//! dashboard resumed from an earlier one is diagnosed the same as a fresh one. The replay
//! holds for a plain simulation, whose controllers are never frozen.

use serde::{Deserialize, Serialize};

use crate::cmac::{Basis, Cmac, CmacLayout, MAX_LAYERS};
use crate::control::Switching;
use crate::control_loop::ControlLoop;
use crate::hw::AXES;
use crate::scenario::{ControllerKind, Scenario, ScenarioError};
use crate::sim::Trace;

/// What a CMAC network did over a run (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NetworkDiagnostics {
    /// Fraction of the range of z₁ = e/e_range visited, (max − min)/2, in [0, 1].
    pub visited_e: f64,
    /// Fraction of the range of z₂ = ė/edot_range visited, in [0, 1].
    pub visited_edot: f64,
    /// Distinct hypercubes activated at least once.
    pub cells: usize,
    /// Distinct hypercubes that contained the state at least once.
    pub state_cells: usize,
    /// Hypercubes in the network, layers × (blocks + 1)².
    pub cells_total: usize,
    /// Mean of Σξ² over the samples.
    pub mean_strength_sq: f64,
}

/// One term of the command (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TermShare {
    /// `adaptive`, `switching`, `equivalent`, `p`, `i`, `d`, `feedforward` or
    /// `cross_coupling`.
    pub term: String,
    /// RMS of the term over the run, A.
    pub rms_a: f64,
    /// RMS(term) / Σ RMS of all terms, in [0, 1] (0 when every term is 0).
    pub share: f64,
}

/// The diagnostics of one axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisDiagnostics {
    /// The network, for the CMAC controllers.
    pub network: Option<NetworkDiagnostics>,
    /// Fraction of samples with |s| > Φ; `None` without a boundary layer.
    pub outside_boundary: Option<f64>,
    /// The command's terms.
    pub terms: Vec<TermShare>,
    /// RMS of the command, A.
    pub u_rms_a: f64,
    /// Samples.
    pub samples: usize,
}

impl AxisDiagnostics {
    /// One line on the network, for a CMAC controller: `"visited 0.246 % of e, 0.603 % of ė
    /// range; 100 of 400 cells (4 held the state); mean Σξ² 6.284; |s|>Φ 0.0 %"`.
    pub fn network_summary(&self) -> Option<String> {
        let n = self.network?;
        Some(format!(
            "visited {:.3} % of e, {:.3} % of ė range; {} of {} cells ({} held the state); \
             mean Σξ² {:.3}; |s|>Φ {}",
            100.0 * n.visited_e,
            100.0 * n.visited_edot,
            n.cells,
            n.cells_total,
            n.state_cells,
            n.mean_strength_sq,
            self.outside_summary()
        ))
    }

    /// `"0.0 %"`, or `"n/a (sgn)"` without a boundary layer.
    pub fn outside_summary(&self) -> String {
        self.outside_boundary.map_or_else(
            || "n/a (sgn)".to_string(),
            |f| format!("{:.1} %", 100.0 * f),
        )
    }

    /// One line on the terms: `"adaptive 99.4 %, switching 0.6 % of Σ RMS (u 0.2690 A
    /// rms)"`, with `|s|>Φ` for a controller without a network but with a boundary layer.
    pub fn terms_summary(&self) -> String {
        let terms: Vec<String> = self
            .terms
            .iter()
            .map(|t| format!("{} {:.1} %", t.term, 100.0 * t.share))
            .collect();
        let boundary = match (self.network, self.outside_boundary) {
            (None, Some(f)) => format!("; |s|>Φ {:.1} %", 100.0 * f),
            _ => String::new(),
        };
        format!(
            "{} of Σ RMS (u {:.4} A rms){boundary}",
            terms.join(", "),
            self.u_rms_a
        )
    }
}

/// The diagnostics of a run, per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// X axis.
    pub x: AxisDiagnostics,
    /// Y axis.
    pub y: AxisDiagnostics,
}

/// A set of hypercube indices: a bitset of fixed size, one bit per hypercube.
#[derive(Debug, Clone)]
struct CellSet {
    words: Vec<u64>,
}

impl CellSet {
    fn new(cells: usize) -> Self {
        CellSet {
            words: vec![0; cells.div_ceil(64)],
        }
    }

    fn insert(&mut self, k: usize) {
        if let Some(w) = self.words.get_mut(k / 64) {
            *w |= 1 << (k % 64);
        }
    }

    fn len(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }
}

/// Accumulates [`NetworkDiagnostics`] from the network's scaled inputs, one sample at a time.
#[derive(Debug, Clone)]
pub struct NetworkAccumulator {
    net: Cmac,
    /// The binary network of the same layout: its active cells are the state's.
    state: Cmac,
    cells: CellSet,
    state_cells: CellSet,
    lo: [f64; 2],
    hi: [f64; 2],
    /// The state's cells of the last sample: while they stay, so do the active cells.
    last: [usize; MAX_LAYERS],
    strength_sq: f64,
    samples: usize,
}

impl NetworkAccumulator {
    /// An accumulator for a network of `layout` and `basis`.
    pub fn new(layout: CmacLayout, basis: Basis) -> Self {
        let net = Cmac::new(layout, basis);
        let total = net.weights().len();
        NetworkAccumulator {
            state: Cmac::new(*net.layout(), Basis::Binary),
            net,
            cells: CellSet::new(total),
            state_cells: CellSet::new(total),
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
            last: [usize::MAX; MAX_LAYERS],
            strength_sq: 0.0,
            samples: 0,
        }
    }

    /// One sample: the network's scaled inputs `z` (clipped to [−1, 1] as the network clips
    /// them).
    pub fn record(&mut self, z: [f64; 2]) {
        for (i, &zi) in z.iter().enumerate() {
            let c = zi.clamp(-1.0, 1.0);
            self.lo[i] = self.lo[i].min(c);
            self.hi[i] = self.hi[i].max(c);
        }
        self.net.associate(z);
        self.state.associate(z);
        let mut moved = false;
        for ((k, _), last) in self.state.active().zip(&mut self.last) {
            moved |= k != *last;
            *last = k;
        }
        if moved {
            // The active cells are a function of the state's: new ones only when it moved.
            for (k, _) in self.state.active() {
                self.state_cells.insert(k);
            }
            for (k, _) in self.net.active() {
                self.cells.insert(k);
            }
        }
        self.strength_sq += self.net.strength_sq_by_layer();
        self.samples += 1;
    }

    /// The figures so far (all zero before any sample).
    pub fn finish(&self) -> NetworkDiagnostics {
        let visited = |i: usize| {
            if self.samples == 0 {
                0.0
            } else {
                (self.hi[i] - self.lo[i]) / 2.0
            }
        };
        NetworkDiagnostics {
            visited_e: visited(0),
            visited_edot: visited(1),
            cells: self.cells.len(),
            state_cells: self.state_cells.len(),
            cells_total: self.net.weights().len(),
            mean_strength_sq: if self.samples == 0 {
                0.0
            } else {
                self.strength_sq / self.samples as f64
            },
        }
    }
}

/// Accumulates the RMS of `N` named terms and their shares (see [`TermShare`]).
#[derive(Debug, Clone)]
pub struct TermAccumulator<const N: usize> {
    names: [&'static str; N],
    sum_sq: [f64; N],
    samples: usize,
}

impl<const N: usize> TermAccumulator<N> {
    /// An accumulator of the terms `names`.
    pub fn new(names: [&'static str; N]) -> Self {
        TermAccumulator {
            names,
            sum_sq: [0.0; N],
            samples: 0,
        }
    }

    /// One sample of every term, A.
    pub fn record(&mut self, values: [f64; N]) {
        for (s, v) in self.sum_sq.iter_mut().zip(values) {
            *s += v * v;
        }
        self.samples += 1;
    }

    /// Each term's RMS and share, in the order of `names`.
    pub fn finish(&self) -> Vec<TermShare> {
        let n = self.samples.max(1) as f64;
        let rms = self.sum_sq.map(|s| (s / n).sqrt());
        let total: f64 = rms.iter().sum();
        self.names
            .iter()
            .zip(rms)
            .map(|(&term, rms_a)| TermShare {
                term: term.to_string(),
                rms_a,
                share: if total > 0.0 { rms_a / total } else { 0.0 },
            })
            .collect()
    }
}

/// Term shares with the cross-coupling term when it is on.
fn shares<const N: usize, const M: usize>(
    ccc_on: bool,
    without: &TermAccumulator<N>,
    with: &TermAccumulator<M>,
) -> Vec<TermShare> {
    if ccc_on {
        with.finish()
    } else {
        without.finish()
    }
}

impl Diagnostics {
    /// The diagnostics of `trace`, a plain simulation of `scenario` (see the module docs).
    pub fn of<'a>(scenario: &Scenario, trace: &'a Trace) -> Result<Diagnostics, ScenarioError> {
        let lp = ControlLoop::new(scenario)?;
        let plan = lp.plan();
        let reference_vel: Vec<[f64; AXES]> = trace
            .t
            .iter()
            .map(|&t| {
                let v = plan.sample(t).vel;
                [v[0], v[1]]
            })
            .collect();
        let axis = |i: usize| {
            let pick = |x: &'a [f64], y: &'a [f64]| if i == 0 { x } else { y };
            let input = AxisInput {
                e: pick(&trace.ex, &trace.ey),
                edot: reference_vel
                    .iter()
                    .zip(pick(&trace.vx, &trace.vy))
                    .map(|(r, v)| r[i] - v)
                    .collect(),
                s: pick(&trace.sx, &trace.sy),
                u: pick(&trace.ux, &trace.uy),
                equivalent: pick(&trace.ux_eq, &trace.uy_eq),
                switching: pick(&trace.ux_sw, &trace.uy_sw),
                adaptive: pick(&trace.ux_ad, &trace.uy_ad),
                feedback: pick(&trace.ux_fb, &trace.uy_fb),
            };
            axis_diagnostics(scenario, i, &input)
        };
        Ok(Diagnostics {
            x: axis(0),
            y: axis(1),
        })
    }

    /// The two axes, X first.
    pub fn axes(&self) -> [&AxisDiagnostics; AXES] {
        [&self.x, &self.y]
    }
}

/// What one axis' controller saw and did, sample by sample.
struct AxisInput<'a> {
    e: &'a [f64],
    edot: Vec<f64>,
    s: &'a [f64],
    u: &'a [f64],
    equivalent: &'a [f64],
    switching: &'a [f64],
    adaptive: &'a [f64],
    feedback: &'a [f64],
}

fn axis_diagnostics(scenario: &Scenario, axis: usize, x: &AxisInput<'_>) -> AxisDiagnostics {
    let g = &scenario.gains;
    let ccc = !g.ccc.is_off();
    let n = x.e.len();
    let fraction = |count: usize| count as f64 / n.max(1) as f64;
    let outside = |phi: f64| fraction(x.s.iter().filter(|s| s.abs() > phi).count());
    let (network, outside_boundary, terms) = match scenario.controller {
        ControllerKind::Dfcmacsmc | ControllerKind::CmacSmc => {
            let c = &g.cmac;
            let basis = if scenario.controller == ControllerKind::Dfcmacsmc {
                Basis::Gaussian
            } else {
                Basis::Binary
            };
            let mut net = NetworkAccumulator::new(c.layout, basis);
            let mut plain = TermAccumulator::new(["adaptive", "switching"]);
            let mut coupled = TermAccumulator::new(["adaptive", "switching", "cross_coupling"]);
            for k in 0..n {
                net.record([x.e[k] / c.e_range, x.edot[k] / c.edot_range]);
                plain.record([x.adaptive[k], x.switching[k]]);
                coupled.record([x.adaptive[k], x.switching[k], x.feedback[k]]);
            }
            let outside_boundary = match c.switching {
                Switching::Boundary { phi } => Some(outside(phi)),
                Switching::Sign => None,
            };
            (
                Some(net.finish()),
                outside_boundary,
                shares(ccc, &plain, &coupled),
            )
        }
        ControllerKind::Smc => {
            let mut plain = TermAccumulator::new(["equivalent", "switching"]);
            let mut coupled = TermAccumulator::new(["equivalent", "switching", "cross_coupling"]);
            for k in 0..n {
                plain.record([x.equivalent[k], x.switching[k]]);
                coupled.record([x.equivalent[k], x.switching[k], x.feedback[k]]);
            }
            (
                None,
                Some(outside(g.smc.phi)),
                shares(ccc, &plain, &coupled),
            )
        }
        ControllerKind::PidFf => {
            let p = if axis == 0 { g.pid_x } else { g.pid_y };
            let dt = scenario.control_period;
            let mut plain = TermAccumulator::new(["p", "i", "d", "feedforward"]);
            let mut coupled =
                TermAccumulator::new(["p", "i", "d", "feedforward", "cross_coupling"]);
            let mut integral = 0.0f64;
            for k in 0..n {
                // The controller's own operations, in its order (`PidFf::update`).
                integral = (integral + p.ki * x.e[k] * dt).clamp(-p.i_limit, p.i_limit);
                let (pt, dt_) = (p.kp * x.e[k], p.kd * x.edot[k]);
                let own = pt + integral + dt_;
                plain.record([pt, integral, dt_, x.equivalent[k]]);
                coupled.record([pt, integral, dt_, x.equivalent[k], x.feedback[k] - own]);
            }
            (None, None, shares(ccc, &plain, &coupled))
        }
    };
    let u_rms_a = (x.u.iter().map(|u| u * u).sum::<f64>() / n.max(1) as f64).sqrt();
    AxisDiagnostics {
        network,
        outside_boundary,
        terms,
        u_rms_a,
        samples: n,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests;
