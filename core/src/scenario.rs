//! The one versioned description of a run (SPEC §6): contour, time law, plant, sensing,
//! disturbances, controller and its gains, timing and seed. A run is a pure function of
//! its scenario. Scenarios round-trip through JSON and through the compact share token
//! `xy1.<base64url(deflate(json))>` that the browser, the command line and the stage driver
//! all accept.

use base64::Engine as _;
use serde::{Deserialize, Serialize};

use crate::cmac::CmacLayout;
use crate::control::{CmacSmcGains, PidGains, SmcGains, Switching};
use crate::cross_coupling::CrossCoupling;
use crate::disturbance::DisturbanceSpec;
use crate::ilc::{IlcLaw, IlcSpec};
use crate::integrator::Integrator;
use crate::metrics::{Scoring, ScoringWindow};
use crate::nurbs::{ContourPreset, NurbsSpec};
use crate::plant::AxisParams;
use crate::ranges::{self, AxisRanges, FieldRange, PidRanges};
use crate::sensor::SensingSpec;
use crate::sim_stage::PlantSpec;
use crate::timelaw::{ReferencePlan, TimeLaw};

/// The scenario format version this build writes and reads.
pub const VERSION: u32 = 1;
/// Prefix of a share token of [`VERSION`].
pub const TOKEN_PREFIX: &str = "xy1.";
/// Longest share token accepted, characters.
pub const MAX_TOKEN_LEN: usize = 16 * 1024;
/// Largest decompressed scenario accepted, bytes.
pub const MAX_JSON_LEN: usize = 256 * 1024;
pub use crate::ranges::MAX_STEPS;

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The paper's direct fuzzy CMAC sliding-mode controller (Gaussian basis).
    Dfcmacsmc,
    /// The conventional CMAC sliding-mode controller (binary basis), the paper's baseline.
    CmacSmc,
    /// PID with velocity/acceleration/friction feed-forward.
    PidFf,
    /// Classic model-based SMC with a boundary layer.
    Smc,
}

impl ControllerKind {
    /// All kinds, in display order.
    pub const ALL: [ControllerKind; 4] = [
        ControllerKind::Dfcmacsmc,
        ControllerKind::CmacSmc,
        ControllerKind::PidFf,
        ControllerKind::Smc,
    ];

    /// The identifier used in JSON, CSV and on the command line.
    pub fn id(self) -> &'static str {
        match self {
            ControllerKind::Dfcmacsmc => "dfcmacsmc",
            ControllerKind::CmacSmc => "cmac_smc",
            ControllerKind::PidFf => "pid_ff",
            ControllerKind::Smc => "smc",
        }
    }

    /// A human-readable name.
    pub fn label(self) -> &'static str {
        match self {
            ControllerKind::Dfcmacsmc => "DFCMACSMC (fuzzy CMAC SMC)",
            ControllerKind::CmacSmc => "Conventional CMAC SMC",
            ControllerKind::PidFf => "PID + feed-forward",
            ControllerKind::Smc => "Sliding mode (boundary layer)",
        }
    }

    /// Parse an [`ControllerKind::id`].
    pub fn from_id(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == s)
    }
}

/// Gains of every controller; the scenario's `controller` picks which one runs. The two
/// CMAC controllers read the same `cmac` gains: they differ only in the basis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerGains {
    /// DFCMACSMC and conventional CMAC SMC.
    pub cmac: CmacSmcGains,
    /// PID + FF, X axis.
    pub pid_x: PidGains,
    /// PID + FF, Y axis.
    pub pid_y: PidGains,
    /// Classic SMC.
    pub smc: SmcGains,
    /// Cross-coupled contour control, added to whichever controller runs (zero = off;
    /// scenarios written before it existed read as off).
    #[serde(default)]
    pub ccc: CrossCoupling,
}

/// A complete, versioned run description. SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Format version, [`VERSION`].
    pub version: u32,
    /// A label for humans.
    pub name: String,
    /// The reference contour (metres).
    pub contour: NurbsSpec,
    /// How the contour is traversed in time.
    pub time_law: TimeLaw,
    /// The stage.
    pub plant: PlantSpec,
    /// External disturbances.
    pub disturbance: DisturbanceSpec,
    /// Encoder and velocity estimation.
    pub sensing: SensingSpec,
    /// The controller that runs.
    pub controller: ControllerKind,
    /// Gains of every controller.
    pub gains: ControllerGains,
    /// Control period Ts, s.
    pub control_period: f64,
    /// Largest plant integration sub-step, s (≤ Ts).
    pub substep: f64,
    /// How the plant is integrated ([`Integrator`]). Absent in scenarios written before the
    /// choice existed, which read as [`Integrator::Euler`] and keep their runs; not written
    /// out when it is Euler, so such scenarios also keep their JSON and share tokens.
    #[serde(default, skip_serializing_if = "Integrator::is_euler")]
    pub integrator: Integrator,
    /// Loop delay, control periods: the command computed from the position sampled at period
    /// k acts on the stage from period k + `loop_delay` (0, the ideal drive that applies it
    /// the instant the position is sampled; 1, a drive that samples at its servo tick and
    /// applies the command that arrived during the previous period). Absent in scenarios
    /// written before it existed, which read as 0 and keep their runs; not written when 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub loop_delay: u32,
    /// Which part of the run the indices score ([`Scoring`]). Absent in scenarios written
    /// before the choice existed, which score the whole run as they did; not written when it
    /// is the whole run.
    #[serde(default, skip_serializing_if = "Scoring::is_whole_run")]
    pub scoring: Scoring,
    /// Iterative learning control over repeated trials ([`crate::ilc`]). Absent (the
    /// default, and every scenario written before it existed) means one trial with no
    /// learned feed-forward: today's run, byte for byte. Not written when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ilc: Option<IlcSpec>,
    /// Run length, s.
    pub duration: f64,
    /// Seed of every random source.
    pub seed: u64,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

/// Why a scenario was rejected: which field, and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ScenarioError {
    /// Dotted path of the offending field, e.g. `plant.x.mass` or `contour.knots[4]`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl ScenarioError {
    fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        ScenarioError {
            field: field.into(),
            message: message.into(),
        }
    }
}

struct Check {
    first: Option<ScenarioError>,
}

impl Check {
    fn fail(&mut self, field: &str, msg: String) {
        if self.first.is_none() {
            self.first = Some(ScenarioError::new(field, msg));
        }
    }
    fn finite(&mut self, field: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(field, format!("{v} is not a finite number"));
            false
        }
    }
    /// `v` is inside the field's entry of the range table.
    fn range(&mut self, r: &FieldRange, v: f64) {
        if let Err(msg) = r.check(v) {
            self.fail(r.path, msg);
        }
    }
}

impl Scenario {
    /// Check every field; the first problem found is returned, naming its field.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.version != VERSION {
            return Err(ScenarioError::new(
                "version",
                format!(
                    "unknown scenario version {} (this build reads version {VERSION})",
                    self.version
                ),
            ));
        }
        if self.name.len() > 200 {
            return Err(ScenarioError::new("name", "longer than 200 characters"));
        }
        self.curve()?;
        let mut c = Check { first: None };
        match self.time_law {
            TimeLaw::Paper { period } => c.range(&ranges::TIME_LAW_PERIOD, period),
            TimeLaw::Feedrate { feed, accel, jerk } => {
                c.range(&ranges::TIME_LAW_FEED, feed);
                c.range(&ranges::TIME_LAW_ACCEL, accel);
                c.range(&ranges::TIME_LAW_JERK, jerk);
            }
        }
        check_axis(&mut c, &ranges::PLANT_X, &self.plant.x);
        check_axis(&mut c, &ranges::PLANT_Y, &self.plant.y);
        let m = &self.plant.mismatch;
        c.range(&ranges::MISMATCH_MASS, m.mass);
        c.range(&ranges::MISMATCH_FRICTION, m.friction);
        c.range(&ranges::MISMATCH_KT, m.kt);
        c.range(&ranges::COUPLING, self.plant.coupling);
        c.range(&ranges::CURRENT_LIMIT, self.plant.current_limit);
        let d = &self.disturbance;
        for i in 0..2 {
            c.range(&ranges::STEP_FORCE[i], d.step_force[i]);
            c.range(&ranges::SINE_AMPLITUDE[i], d.sine_amplitude[i]);
            c.range(&ranges::NOISE_STD[i], d.noise_std[i]);
        }
        c.range(&ranges::STEP_TIME, d.step_time);
        c.range(&ranges::SINE_FREQUENCY, d.sine_frequency);
        c.range(&ranges::NOISE_BANDWIDTH, d.noise_bandwidth);
        c.range(&ranges::SENSING_RESOLUTION, self.sensing.resolution);
        c.range(&ranges::SENSING_NOISE, self.sensing.noise);
        c.range(&ranges::VELOCITY_CUTOFF, self.sensing.velocity_cutoff);
        check_cmac(&mut c, &self.gains.cmac);
        check_pid(&mut c, &ranges::PID_X, &self.gains.pid_x);
        check_pid(&mut c, &ranges::PID_Y, &self.gains.pid_y);
        let s = &self.gains.smc;
        c.range(&ranges::SMC_C1, s.c1);
        c.range(&ranges::SMC_ETA, s.eta);
        c.range(&ranges::SMC_PHI, s.phi);
        c.range(&ranges::CCC_KP, self.gains.ccc.kp);
        c.range(&ranges::CCC_KD, self.gains.ccc.kd);
        c.range(&ranges::CONTROL_PERIOD, self.control_period);
        // The limits that depend on control_period first, with their own messages; the
        // table's bound after them is implied by them once control_period is valid.
        if c.finite("substep", self.substep) {
            if self.substep <= 0.0 || self.substep > self.control_period {
                c.fail(
                    "substep",
                    format!(
                        "{} s must be positive and at most control_period",
                        self.substep
                    ),
                );
            } else if self.integrator.substeps(self.control_period, self.substep) > 1000 {
                c.fail(
                    "substep",
                    format!("{} s is over 1000 sub-steps per period", self.substep),
                );
            }
        }
        c.range(&ranges::SUBSTEP, self.substep);
        c.range(&ranges::LOOP_DELAY, f64::from(self.loop_delay));
        if c.finite("duration", self.duration) {
            if self.duration <= 0.0 {
                c.fail("duration", format!("{} s must be positive", self.duration));
            } else if self.control_period > 0.0 && self.duration / self.control_period > MAX_STEPS {
                c.fail(
                    "duration",
                    format!("{} s is over {MAX_STEPS} control periods", self.duration),
                );
            }
        }
        c.range(&ranges::DURATION, self.duration);
        c.range(&ranges::SCORING_SKIP, self.scoring.skip);
        if c.first.is_none() && !self.scoring.is_whole_run() {
            if let Err(e) = self.scoring_window() {
                c.first = Some(e);
            }
        }
        if let Some(ilc) = &self.ilc {
            check_ilc(&mut c, ilc, self.control_period, self.steps());
        }
        // Every u64 is a valid seed; checked for the table's completeness.
        c.range(&ranges::SEED, self.seed as f64);
        match c.first {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The samples the indices of this scenario's run score: from
    /// [`scoring.skip`](Scoring::skip) on, to the end of the run or, with
    /// [`scoring.to_path_end`](Scoring::to_path_end), to the time the reference reaches the
    /// end of the path. An error names `scoring.skip` when no sample would be scored (the
    /// whole run, the default, is never refused: a run of no sample scores zeros).
    pub fn scoring_window(&self) -> Result<ScoringWindow, ScenarioError> {
        if self.scoring.is_whole_run() {
            return Ok(ScoringWindow::default());
        }
        let skip = self.scoring.skip;
        let field = |msg: String| ScenarioError::new("scoring.skip", msg);
        if !skip.is_finite() || skip < 0.0 {
            return Err(field(format!(
                "{skip} s must be a finite, non-negative time"
            )));
        }
        // −0 is 0.
        let mut window = ScoringWindow::skipping(skip + 0.0);
        let last = self.steps().saturating_sub(1) as f64 * self.control_period;
        let mut end = last;
        if self.scoring.to_path_end {
            let curve = self.curve()?;
            let plan = ReferencePlan::new(curve, &self.time_law)
                .map_err(|e| ScenarioError::new("time_law", e.to_string()))?;
            window = window.until(plan.duration());
            end = end.min(plan.duration());
        }
        if self.steps() == 0 || !window.admits(end) {
            let what = if self.scoring.to_path_end && end < last {
                format!("the end of the path ({end:.3} s)")
            } else {
                format!("the run's last sample ({last:.3} s)")
            };
            return Err(field(format!(
                "skipping {skip} s leaves nothing to score: it must be at most {what}"
            )));
        }
        Ok(window)
    }

    /// Parse and validate a JSON scenario.
    pub fn from_json(text: &str) -> Result<Self, ScenarioError> {
        if text.len() > MAX_JSON_LEN {
            return Err(ScenarioError::new(
                "(file)",
                format!("larger than {MAX_JSON_LEN} bytes"),
            ));
        }
        let de = &mut serde_json::Deserializer::from_str(text);
        let s: Scenario = serde_path_to_error::deserialize(&mut *de).map_err(|e| json_error(&e))?;
        de.end()
            .map_err(|e| ScenarioError::new("(json)", format!("trailing characters: {e}")))?;
        s.validate()?;
        Ok(s)
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        // Serialising plain data with finite floats cannot fail; non-finite floats become
        // `null`, which `from_json` then rejects with the field's name.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The compact URL-safe share token.
    pub fn to_token(&self) -> String {
        let json = serde_json::to_vec(self).unwrap_or_default();
        let packed = miniz_oxide::deflate::compress_to_vec(&json, 9);
        format!(
            "{TOKEN_PREFIX}{}",
            base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(packed)
        )
    }

    /// Decode and validate a share token.
    pub fn from_token(token: &str) -> Result<Self, ScenarioError> {
        let token = token.trim();
        if token.len() > MAX_TOKEN_LEN {
            return Err(ScenarioError::new(
                "token",
                format!("longer than {MAX_TOKEN_LEN} characters"),
            ));
        }
        let Some(body) = token.strip_prefix(TOKEN_PREFIX) else {
            let shown: String = token.chars().take(8).collect();
            return Err(ScenarioError::new(
                "token",
                format!("unknown token version (expected it to start with {TOKEN_PREFIX:?}, got {shown:?})"),
            ));
        };
        let packed = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(body)
            .map_err(|e| ScenarioError::new("token", format!("not valid base64url: {e}")))?;
        let json = miniz_oxide::inflate::decompress_to_vec_with_limit(&packed, MAX_JSON_LEN)
            .map_err(|e| {
                ScenarioError::new(
                    "token",
                    format!("corrupt or truncated data ({:?})", e.status),
                )
            })?;
        let text = std::str::from_utf8(&json)
            .map_err(|_| ScenarioError::new("token", "payload is not UTF-8 text"))?;
        Scenario::from_json(text)
    }

    /// A scenario from either a share token or JSON text.
    pub fn from_token_or_json(input: &str) -> Result<Self, ScenarioError> {
        let t = input.trim();
        if t.starts_with('{') {
            Scenario::from_json(t)
        } else {
            Scenario::from_token(t)
        }
    }

    /// The same scenario on another preset contour.
    pub fn with_contour(mut self, preset: ContourPreset) -> Self {
        self.contour = preset.spec();
        self.name = format!("{} — {}", preset.name(), self.controller.id());
        self
    }

    /// The same scenario with another controller.
    pub fn with_controller(mut self, kind: ControllerKind) -> Self {
        self.controller = kind;
        self
    }

    /// The contour as a curve, or why it cannot be built (named `contour`).
    pub fn curve(&self) -> Result<crate::nurbs::Nurbs, ScenarioError> {
        self.contour
            .build()
            .map_err(|e| ScenarioError::new("contour", e.to_string()))
    }

    /// Number of control periods in the run.
    pub fn steps(&self) -> usize {
        (self.duration / self.control_period).round().max(0.0) as usize
    }
}

fn json_error(e: &serde_path_to_error::Error<serde_json::Error>) -> ScenarioError {
    let path = e.path().to_string();
    let inner = e.inner().to_string();
    // serde_json names a missing field in its message, not in the path.
    let field = if inner.starts_with("missing field") {
        let missing = inner.split('`').nth(1).unwrap_or("?");
        if path == "." {
            missing.to_string()
        } else {
            format!("{path}.{missing}")
        }
    } else if path == "." {
        "(json)".to_string()
    } else {
        path
    };
    let message = if inner.contains("null") && inner.contains("f64") {
        format!("not a finite number ({inner})")
    } else {
        with_suggestion(inner)
    };
    ScenarioError::new(field, message)
}

/// serde's "unknown field `mas`, expected one of `kt`, `mass`, …" with the closest known
/// name added ("; did you mean `mass`?"); any other message as it is.
pub fn with_suggestion(message: String) -> String {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return message;
    };
    let Some((unknown, expected)) = rest.split_once('`') else {
        return message;
    };
    let best = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|name| (strsim::jaro_winkler(unknown, name), name))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((_, name)) => format!("{message}; did you mean `{name}`?"),
        None => message,
    }
}

fn check_axis(c: &mut Check, r: &AxisRanges, a: &AxisParams) {
    c.range(&r.kt, a.kt);
    c.range(&r.mass, a.mass);
    c.range(&r.viscous, a.viscous);
    c.range(&r.load, a.load);
    c.range(&r.coulomb, a.coulomb);
    c.range(&r.stiction, a.stiction);
    c.range(&r.stribeck_velocity, a.stribeck_velocity);
    c.range(&r.backlash, a.backlash);
    if a.stiction.is_finite() && a.coulomb.is_finite() && a.stiction < a.coulomb {
        c.fail(
            r.stiction.path,
            format!(
                "{} N is below the Coulomb friction {} N",
                a.stiction, a.coulomb
            ),
        );
    }
}

fn check_cmac(c: &mut Check, g: &CmacSmcGains) {
    c.range(&ranges::CMAC_C1, g.c1);
    c.range(&ranges::CMAC_ETA, g.eta);
    c.range(&ranges::CMAC_R1, g.r1);
    c.range(&ranges::CMAC_E_RANGE, g.e_range);
    c.range(&ranges::CMAC_EDOT_RANGE, g.edot_range);
    check_layout(c, &g.layout);
    if let Switching::Boundary { phi } = g.switching {
        c.range(&ranges::CMAC_PHI, phi);
    }
    c.range(&ranges::CMAC_WEIGHT_BOUND, g.weight_bound);
    c.range(&ranges::CMAC_LEAKAGE, g.leakage);
}

fn check_ilc(c: &mut Check, ilc: &IlcSpec, ts: f64, steps: usize) {
    c.range(&ranges::ILC_TRIALS, f64::from(ilc.trials));
    match ilc.law {
        IlcLaw::P { gain } => c.range(&ranges::ILC_GAIN, gain),
        IlcLaw::ModelInverse { fraction } => c.range(&ranges::ILC_FRACTION, fraction),
    }
    c.range(&ranges::ILC_LEAD, f64::from(ilc.lead));
    if let Some(fc) = ilc.cutoff {
        c.range(&ranges::ILC_CUTOFF, fc);
        if fc.is_finite() && ts > 0.0 && fc >= 0.5 / ts {
            c.fail(
                "ilc.cutoff",
                format!(
                    "{fc} Hz must be below the Nyquist frequency {} Hz",
                    0.5 / ts
                ),
            );
        }
    }
    c.range(&ranges::ILC_BOUND, ilc.bound);
    c.range(&ranges::ILC_GUARD, ilc.guard);
    if f64::from(ilc.trials) * steps as f64 > 10.0 * MAX_STEPS {
        c.fail(
            "ilc.trials",
            format!(
                "{} trials of {steps} control periods are over {} periods in all",
                ilc.trials,
                10.0 * MAX_STEPS
            ),
        );
    }
}

fn check_layout(c: &mut Check, l: &CmacLayout) {
    c.range(&ranges::CMAC_LAYERS, l.layers as f64);
    c.range(&ranges::CMAC_BLOCKS, l.blocks as f64);
    c.range(&ranges::CMAC_MEAN, l.mean);
    c.range(&ranges::CMAC_SIGMA, l.sigma);
}

fn check_pid(c: &mut Check, r: &PidRanges, p: &PidGains) {
    for (range, v) in r.all().iter().zip([
        p.kp,
        p.ki,
        p.kd,
        p.ff1,
        p.ff2,
        p.ff_friction,
        p.ff_friction_velocity,
        p.bias,
        p.i_limit,
    ]) {
        c.range(range, v);
    }
}
