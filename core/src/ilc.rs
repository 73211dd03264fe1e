//! Iterative learning control (ILC): a feed-forward learned from trial to trial of the same
//! contour, added to whichever controller runs.
//!
//! After trial j the feed-forward of each axis is updated as
//! `u_ff,j+1 = Q(u_ff,j + L·e_j)`, then bounded sample by sample to ±[`IlcSpec::bound`]:
//!
//! * `e_j` is the axis's measured tracking error of trial j (x_d − x, the encoder's x);
//! * `L` is the learning law ([`IlcLaw`]): P-type, `gain·e[k + lead]`, or the inverse of the
//!   loop's response from feed-forward to error, from the controller's nominal plant model
//!   and the trial's own feedback effort ([`IlcLaw::ModelInverse`]);
//! * `Q` is a zero-phase low-pass: a second-order Butterworth section run forward and then
//!   backward over the trial, so it adds no lag ([`zero_phase_lowpass`]).
//!
//! The lead compensates the loop's phase lag: the command at k acts on the error some samples
//! later. Q keeps learning out of the band where the loop's response is not known well
//! enough for it to converge (without Q, a high gain diverges). What repeats from trial to
//! trial is what a real stage repeats (the reference, friction, backlash, the sinusoidal
//! disturbance); random forces and encoder noise are drawn afresh each trial
//! ([`trial_seed`]). The trials runner is [`trials`].

use serde::{Deserialize, Serialize};

pub use crate::feedforward::FeedForward;
use crate::plant::AxisParams;
use crate::sim::Trace;

pub mod trials;

/// Largest number of trials in one scenario.
pub const MAX_TRIALS: u32 = 50;

/// The `ilc` section of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IlcSpec {
    /// Trials run back to back, the first with no feed-forward (1 ..= [`MAX_TRIALS`]).
    pub trials: u32,
    /// The learning law.
    pub law: IlcLaw,
    /// Time lead of the learning law, control periods: the correction of period k is taken
    /// from the error at k + lead (the command at k acts on the error some periods later).
    pub lead: u32,
    /// Cut-off of the zero-phase Q filter, Hz; absent (`null`) for no Q filter.
    #[serde(default)]
    pub cutoff: Option<f64>,
    /// Largest |u_ff| per sample, A.
    pub bound: f64,
    /// Divergence guard: learning stops, and the best trial's feed-forward is kept, once a
    /// trial's ATE exceeds the best so far by this fraction (0.2 = 20 %).
    pub guard: f64,
}

/// How the error of a trial becomes a correction of the feed-forward.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum IlcLaw {
    /// P-type: Δu[k] = gain·e[k + lead], gain in A/m.
    P {
        /// Learning gain, A/m.
        gain: f64,
    },
    /// The inverse of the loop's response from feed-forward to error: Δu[k] =
    /// fraction·((ë + (B/M)·ė)/b + u_fb) at k + lead, from the controller's nominal model
    /// (b = K_t/M) and the trial's feedback effort u_fb.
    ///
    /// With a feedback controller C in the loop, a feed-forward change Δu changes the error
    /// by −P·S·Δu (S = 1/(1 + PC)), so the correction that cancels an error e is
    /// (PS)⁻¹·e = P⁻¹·e + C·e. The plant inverse P⁻¹·e alone learns almost nothing below the
    /// loop's bandwidth, where the feedback shapes the error; C·e is what the controller
    /// itself commanded from the error: the trial's switching, adaptive and feedback terms
    /// (everything but the model's equivalent control or the reference feed-forward, which
    /// the learned feed-forward joins). For a nonlinear controller this is its effort along
    /// the trial, not a linearisation.
    ModelInverse {
        /// Fraction of the inverse applied per trial (1 = all of it).
        fraction: f64,
    },
}

impl IlcLaw {
    /// The identifier used in JSON.
    pub fn id(&self) -> &'static str {
        match self {
            IlcLaw::P { .. } => "p",
            IlcLaw::ModelInverse { .. } => "model_inverse",
        }
    }
}

impl Default for IlcSpec {
    /// Ten trials learning half the loop's inverse per trial with a one-sample lead, Q at
    /// 50 Hz, a 1 A bound and a 20 % guard (the `robustness-ilc` preset's law).
    fn default() -> Self {
        IlcSpec {
            trials: 10,
            law: IlcLaw::ModelInverse { fraction: 0.5 },
            lead: 1,
            cutoff: Some(50.0),
            bound: 1.0,
            guard: 0.2,
        }
    }
}

/// The seed of trial `trial` (0-based) of a scenario seeded `seed`: the first trial keeps the
/// scenario's own seed (so one trial is today's run), each later one a fresh stream.
pub fn trial_seed(seed: u64, trial: u32) -> u64 {
    if trial == 0 {
        return seed;
    }
    // splitmix64 of (seed, trial): well-separated streams for neighbouring trials.
    let mut z = seed ^ u64::from(trial).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One learning step: the feed-forward for the next trial from this trial's `ff` and `trace`,
/// the axes' nominal models (X first) and the control period `ts`, s.
pub fn learn(
    spec: &IlcSpec,
    ff: &FeedForward,
    trace: &Trace,
    nominal: [&AxisParams; 2],
    ts: f64,
) -> FeedForward {
    let n = trace.len();
    let mut next = FeedForward::default();
    // A column shorter than the trace (an imported log without the terms) counts as zero.
    let at = |c: &[f64], k: usize| c.get(k).copied().unwrap_or(0.0);
    let effort = |sw: &[f64], ad: &[f64], fb: &[f64]| -> Vec<f64> {
        (0..n).map(|k| at(sw, k) + at(ad, k) + at(fb, k)).collect()
    };
    let efforts = [
        effort(&trace.ux_sw, &trace.ux_ad, &trace.ux_fb),
        effort(&trace.uy_sw, &trace.uy_ad, &trace.uy_fb),
    ];
    for (axis, e) in [&trace.ex, &trace.ey].into_iter().enumerate() {
        let e: Vec<f64> = (0..n).map(|k| at(e, k)).collect();
        let correction = law_output(spec, &e, &efforts[axis], nominal[axis], ts);
        let mut u: Vec<f64> = (0..n).map(|k| ff.at(axis, k) + correction[k]).collect();
        if let Some(fc) = spec.cutoff {
            u = zero_phase_lowpass(&u, fc, ts);
        }
        for v in &mut u {
            *v = v.clamp(-spec.bound, spec.bound);
        }
        next.u[axis] = u;
    }
    next
}

/// L·e for one axis: the law's correction at every sample, from the axis's error `e` and
/// its feedback effort `effort` (the lead looks ahead, holding the last sample past the end).
fn law_output(
    spec: &IlcSpec,
    e: &[f64],
    effort: &[f64],
    nominal: &AxisParams,
    ts: f64,
) -> Vec<f64> {
    let n = e.len();
    if n == 0 {
        return Vec::new();
    }
    let lead = spec.lead as usize;
    let ahead = |k: usize| (k + lead).min(n - 1);
    match spec.law {
        IlcLaw::P { gain } => (0..n).map(|k| gain * e[ahead(k)]).collect(),
        IlcLaw::ModelInverse { fraction } => {
            let (b, damping) = (nominal.gain(), nominal.viscous / nominal.mass);
            (0..n)
                .map(|k| {
                    let i = ahead(k);
                    let prev = e[i.saturating_sub(1)];
                    let next = e[(i + 1).min(n - 1)];
                    let de = (next - prev) / (2.0 * ts);
                    let dde = (next - 2.0 * e[i] + prev) / (ts * ts);
                    fraction * ((dde + damping * de) / b + effort[i])
                })
                .collect()
        }
    }
}

/// A zero-phase low-pass of `x` sampled every `ts` s: a second-order Butterworth section
/// with its −3 dB point at `cutoff` Hz (bilinear transform, pre-warped), run forward and
/// then backward, each pass started in its steady state at the first sample it meets, so a
/// constant passes unchanged. Its gain is that of the section squared: −6 dB at `cutoff`,
/// no phase at any frequency. `cutoff` must lie below the Nyquist frequency 1/(2·ts).
pub fn zero_phase_lowpass(x: &[f64], cutoff: f64, ts: f64) -> Vec<f64> {
    let section = Biquad::butterworth(cutoff, ts);
    let mut y = section.run(x.iter().copied());
    y.reverse();
    let mut z = section.run(y.into_iter());
    z.reverse();
    z
}

#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    fn butterworth(cutoff: f64, ts: f64) -> Self {
        let k = libm::tan(std::f64::consts::PI * cutoff * ts);
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
        }
    }

    /// Direct form II transposed, in steady state for the first input.
    fn run(&self, x: impl Iterator<Item = f64>) -> Vec<f64> {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let mut x = x.peekable();
        let first = x.peek().copied().unwrap_or(0.0);
        // Steady state for a constant input c (DC gain 1): y = c, z2 = (b2 − a2)·c,
        // z1 = (b1 − a1)·c + z2.
        let mut z2 = (b2 - a2) * first;
        let mut z1 = (b1 - a1) * first + z2;
        x.map(|v| {
            let y = b0 * v + z1;
            z1 = b1 * v - a1 * y + z2;
            z2 = b2 * v - a2 * y;
            y
        })
        .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests;
