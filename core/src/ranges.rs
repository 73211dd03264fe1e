//! The valid range of every numeric scenario field, in one table: [`ALL`].
//!
//! [`Scenario::validate`](crate::scenario::Scenario::validate) checks each field against
//! its entry, and the dashboard's inputs take their limits from it, so the two cannot
//! disagree. Each entry names its field by the dotted path error messages use (e.g.
//! `gains.cmac.c1`, `disturbance.step_force.x` for `step_force[0]`), its SI unit and two
//! bounds, each open or closed.
//!
//! Some fields are also limited by other fields; those limits are checked by `validate`
//! beside the table, which holds the widest range the field can have:
//!
//! * `substep` is at most `control_period` and makes at most 1000 sub-steps per period
//!   (counted as the scenario's integrator counts them, [`crate::integrator`]);
//! * `duration` is at most [`MAX_STEPS`] control periods (so at most
//!   `MAX_STEPS · CONTROL_PERIOD.max` = 20 000 s, the table's bound);
//! * `plant.x.stiction` (and `y`) is at least the axis's Coulomb friction;
//! * `time_law.*`, `gains.cmac.switching.phi` and `ilc.law.*` exist only in their variant;
//! * `ilc.cutoff` lies below the Nyquist frequency 1/(2·`control_period`), and `ilc.trials`
//!   times the run's control periods is at most ten of the longest runs.
//!
//! ```
//! use xytune_core::ranges;
//! assert!(ranges::CMAC_C1.contains(0.0));
//! assert!(!ranges::CMAC_E_RANGE.contains(0.0)); // open: must be positive
//! assert_eq!(ranges::by_path("gains.pid_y.kd"), Some(ranges::PID_Y.kd));
//! ```

use crate::cmac::{MAX_BLOCKS, MAX_LAYERS};

/// Longest run accepted, control periods (keeps a hostile link from freezing a page).
pub const MAX_STEPS: f64 = 200_000.0;

/// One end of a valid range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The bound (SI). Infinite for a side without a limit.
    pub value: f64,
    /// Whether `value` itself is outside the range.
    pub open: bool,
}

impl Bound {
    /// `value` is inside the range.
    pub const fn closed(value: f64) -> Bound {
        Bound { value, open: false }
    }

    /// `value` is outside the range; only values beyond it are inside.
    pub const fn open(value: f64) -> Bound {
        Bound { value, open: true }
    }
}

/// The valid range of one numeric scenario field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldRange {
    /// Dotted path of the field, as error messages name it.
    pub path: &'static str,
    /// SI unit ("" for a pure number).
    pub unit: &'static str,
    /// Lower bound.
    pub min: Bound,
    /// Upper bound.
    pub max: Bound,
    /// Whether the field holds a whole number.
    pub integer: bool,
}

impl FieldRange {
    /// `[min, max]`.
    pub const fn closed(path: &'static str, unit: &'static str, min: f64, max: f64) -> Self {
        FieldRange {
            path,
            unit,
            min: Bound::closed(min),
            max: Bound::closed(max),
            integer: false,
        }
    }

    /// `(0, max]`.
    pub const fn positive(path: &'static str, unit: &'static str, max: f64) -> Self {
        FieldRange {
            path,
            unit,
            min: Bound::open(0.0),
            max: Bound::closed(max),
            integer: false,
        }
    }

    /// `[min, max]`, whole numbers.
    pub const fn integer(path: &'static str, min: f64, max: f64) -> Self {
        FieldRange {
            integer: true,
            ..FieldRange::closed(path, "", min, max)
        }
    }

    /// Whether `v` is inside the range (NaN never is).
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min.open {
            v > self.min.value
        } else {
            v >= self.min.value
        };
        let below = if self.max.open {
            v < self.max.value
        } else {
            v <= self.max.value
        };
        above && below
    }

    /// `Ok` if `v` is inside the range, else what is wrong with it (without the path).
    pub fn check(&self, v: f64) -> Result<(), String> {
        if self.contains(v) {
            return Ok(());
        }
        let unbounded_above = self.max.value == f64::INFINITY;
        // A range closed at infinity (the weight bound) says "positive" to NaN and -∞, as
        // validate always has; every other field must be finite.
        let infinity_allowed = unbounded_above && !self.max.open;
        if !v.is_finite() && !infinity_allowed {
            return Err(format!("{v} is not a finite number"));
        }
        let (lo, hi, unit) = (self.min.value, self.max.value, self.unit);
        Err(match (self.min.open, self.max.open) {
            _ if self.integer => format!("{v} is outside [{lo}, {hi}]"),
            (true, _) if lo == 0.0 && unbounded_above => format!("{v} {unit} must be positive"),
            (true, false) if lo == 0.0 => {
                format!("{v} {unit} must be positive and at most {hi} {unit}")
            }
            (false, false) => {
                format!("{v} {unit} is outside the valid range [{lo}, {hi}] {unit}")
            }
            (min_open, max_open) => format!(
                "{v} {unit} is outside the valid range {}{lo}, {hi}{} {unit}",
                if min_open { "(" } else { "[" },
                if max_open { ")" } else { "]" }
            ),
        })
    }
}

/// The ranges of one axis's plant parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisRanges {
    /// Force constant, N/A.
    pub kt: FieldRange,
    /// Moving mass, kg.
    pub mass: FieldRange,
    /// Viscous friction, N·s/m.
    pub viscous: FieldRange,
    /// Constant load, N.
    pub load: FieldRange,
    /// Coulomb friction, N.
    pub coulomb: FieldRange,
    /// Static friction, N (also at least `coulomb`).
    pub stiction: FieldRange,
    /// Stribeck velocity, m/s.
    pub stribeck_velocity: FieldRange,
    /// Input backlash width, A.
    pub backlash: FieldRange,
}

impl AxisRanges {
    /// Every entry, in field order.
    pub const fn all(&self) -> [FieldRange; 8] {
        [
            self.kt,
            self.mass,
            self.viscous,
            self.load,
            self.coulomb,
            self.stiction,
            self.stribeck_velocity,
            self.backlash,
        ]
    }
}

macro_rules! axis_ranges {
    ($p:literal) => {
        AxisRanges {
            kt: FieldRange::positive(concat!($p, ".kt"), "N/A", 1e3),
            mass: FieldRange::positive(concat!($p, ".mass"), "kg", 1e4),
            viscous: FieldRange::closed(concat!($p, ".viscous"), "N·s/m", 0.0, 1e4),
            load: FieldRange::closed(concat!($p, ".load"), "N", -1e3, 1e3),
            coulomb: FieldRange::closed(concat!($p, ".coulomb"), "N", 0.0, 1e3),
            stiction: FieldRange::closed(concat!($p, ".stiction"), "N", 0.0, 1e3),
            stribeck_velocity: FieldRange::positive(concat!($p, ".stribeck_velocity"), "m/s", 1e3),
            backlash: FieldRange::closed(concat!($p, ".backlash"), "A", 0.0, 10.0),
        }
    };
}

/// The ranges of one axis's PID + feed-forward gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidRanges {
    /// Proportional gain, A/m.
    pub kp: FieldRange,
    /// Integral gain, A/(m·s).
    pub ki: FieldRange,
    /// Derivative gain, A·s/m.
    pub kd: FieldRange,
    /// Velocity feed-forward, A·s/m.
    pub ff1: FieldRange,
    /// Acceleration feed-forward, A·s²/m.
    pub ff2: FieldRange,
    /// Friction feed-forward, A.
    pub ff_friction: FieldRange,
    /// Friction feed-forward boundary layer, m/s.
    pub ff_friction_velocity: FieldRange,
    /// Bias, A.
    pub bias: FieldRange,
    /// Integrator clamp, A.
    pub i_limit: FieldRange,
}

impl PidRanges {
    /// Every entry, in field order.
    pub const fn all(&self) -> [FieldRange; 9] {
        [
            self.kp,
            self.ki,
            self.kd,
            self.ff1,
            self.ff2,
            self.ff_friction,
            self.ff_friction_velocity,
            self.bias,
            self.i_limit,
        ]
    }
}

macro_rules! pid_ranges {
    ($p:literal) => {
        PidRanges {
            kp: FieldRange::closed(concat!($p, ".kp"), "A/m", 0.0, 1e7),
            ki: FieldRange::closed(concat!($p, ".ki"), "A/(m·s)", 0.0, 1e9),
            kd: FieldRange::closed(concat!($p, ".kd"), "A·s/m", 0.0, 1e5),
            ff1: FieldRange::closed(concat!($p, ".ff1"), "A·s/m", -1e3, 1e3),
            ff2: FieldRange::closed(concat!($p, ".ff2"), "A·s²/m", -1e3, 1e3),
            ff_friction: FieldRange::closed(concat!($p, ".ff_friction"), "A", -100.0, 100.0),
            ff_friction_velocity: FieldRange::positive(
                concat!($p, ".ff_friction_velocity"),
                "m/s",
                10.0,
            ),
            bias: FieldRange::closed(concat!($p, ".bias"), "A", -100.0, 100.0),
            i_limit: FieldRange::closed(concat!($p, ".i_limit"), "A", 0.0, 100.0),
        }
    };
}

/// The paper time law's period, s.
pub const TIME_LAW_PERIOD: FieldRange = FieldRange::positive("time_law.period", "s", 3600.0);
/// The feed-rate time law's feed, m/s.
pub const TIME_LAW_FEED: FieldRange = FieldRange::positive("time_law.feed", "m/s", 10.0);
/// The feed-rate time law's acceleration limit, m/s².
pub const TIME_LAW_ACCEL: FieldRange = FieldRange::positive("time_law.accel", "m/s²", 1e4);
/// The feed-rate time law's jerk limit, m/s³.
pub const TIME_LAW_JERK: FieldRange = FieldRange::positive("time_law.jerk", "m/s³", 1e7);

/// The X axis's plant parameters.
pub const PLANT_X: AxisRanges = axis_ranges!("plant.x");
/// The Y axis's plant parameters.
pub const PLANT_Y: AxisRanges = axis_ranges!("plant.y");
/// Mass of the plant over the controllers' nominal model, ×.
pub const MISMATCH_MASS: FieldRange = FieldRange::closed("plant.mismatch.mass", "×", 0.1, 10.0);
/// Friction of the plant over the nominal model, ×.
pub const MISMATCH_FRICTION: FieldRange =
    FieldRange::closed("plant.mismatch.friction", "×", 0.0, 10.0);
/// Force constant of the plant over the nominal model, ×.
pub const MISMATCH_KT: FieldRange = FieldRange::closed("plant.mismatch.kt", "×", 0.1, 10.0);
/// Cross-axis coupling.
pub const COUPLING: FieldRange = FieldRange::closed("plant.coupling", "", -0.5, 0.5);
/// Drive current limit, A.
pub const CURRENT_LIMIT: FieldRange = FieldRange::positive("plant.current_limit", "A", 100.0);

/// Step force on X and Y, N.
pub const STEP_FORCE: [FieldRange; 2] = [
    FieldRange::closed("disturbance.step_force.x", "N", -10.0, 10.0),
    FieldRange::closed("disturbance.step_force.y", "N", -10.0, 10.0),
];
/// Sine force amplitude on X and Y, N.
pub const SINE_AMPLITUDE: [FieldRange; 2] = [
    FieldRange::closed("disturbance.sine_amplitude.x", "N", -10.0, 10.0),
    FieldRange::closed("disturbance.sine_amplitude.y", "N", -10.0, 10.0),
];
/// Noise force standard deviation on X and Y, N.
pub const NOISE_STD: [FieldRange; 2] = [
    FieldRange::closed("disturbance.noise_std.x", "N", 0.0, 10.0),
    FieldRange::closed("disturbance.noise_std.y", "N", 0.0, 10.0),
];
/// Time of the step force, s.
pub const STEP_TIME: FieldRange = FieldRange::closed("disturbance.step_time", "s", 0.0, 1e6);
/// Sine force frequency, Hz.
pub const SINE_FREQUENCY: FieldRange =
    FieldRange::closed("disturbance.sine_frequency", "Hz", 0.0, 1e4);
/// Noise force bandwidth, Hz.
pub const NOISE_BANDWIDTH: FieldRange =
    FieldRange::closed("disturbance.noise_bandwidth", "Hz", 0.0, 1e4);

/// Encoder resolution, m.
pub const SENSING_RESOLUTION: FieldRange = FieldRange::closed("sensing.resolution", "m", 0.0, 1e-3);
/// Position noise standard deviation, m.
pub const SENSING_NOISE: FieldRange = FieldRange::closed("sensing.noise", "m", 0.0, 1e-3);
/// Velocity filter corner, Hz.
pub const VELOCITY_CUTOFF: FieldRange =
    FieldRange::closed("sensing.velocity_cutoff", "Hz", 0.0, 1e5);

/// CMAC SMC surface slope c₁, 1/s.
pub const CMAC_C1: FieldRange = FieldRange::closed("gains.cmac.c1", "1/s", 0.0, 1e5);
/// CMAC SMC reaching gain η, m/s².
pub const CMAC_ETA: FieldRange = FieldRange::closed("gains.cmac.eta", "m/s²", 0.0, 1e6);
/// CMAC learning rate r₁.
pub const CMAC_R1: FieldRange = FieldRange::closed("gains.cmac.r1", "", 0.0, 1e6);
/// CMAC error input range, m.
pub const CMAC_E_RANGE: FieldRange = FieldRange::positive("gains.cmac.e_range", "m", 1.0);
/// CMAC error-rate input range, m/s.
pub const CMAC_EDOT_RANGE: FieldRange = FieldRange::positive("gains.cmac.edot_range", "m/s", 10.0);
/// CMAC layers.
pub const CMAC_LAYERS: FieldRange =
    FieldRange::integer("gains.cmac.layout.layers", 1.0, MAX_LAYERS as f64);
/// CMAC blocks per input.
pub const CMAC_BLOCKS: FieldRange =
    FieldRange::integer("gains.cmac.layout.blocks", 2.0, MAX_BLOCKS as f64);
/// Gaussian centre within a block.
pub const CMAC_MEAN: FieldRange = FieldRange::closed("gains.cmac.layout.mean", "block", 0.0, 1.0);
/// Gaussian width, blocks.
pub const CMAC_SIGMA: FieldRange = FieldRange::positive("gains.cmac.layout.sigma", "block", 10.0);
/// Boundary-layer width of the CMAC controllers' switching term, m/s.
pub const CMAC_PHI: FieldRange = FieldRange::positive("gains.cmac.switching.phi", "m/s", 1e3);
/// CMAC weight bound, A: any positive value, no upper limit (infinity included).
pub const CMAC_WEIGHT_BOUND: FieldRange = FieldRange {
    max: Bound::closed(f64::INFINITY),
    ..FieldRange::positive("gains.cmac.weight_bound", "A", 0.0)
};
/// CMAC σ-modification leakage, per update.
pub const CMAC_LEAKAGE: FieldRange =
    FieldRange::closed("gains.cmac.leakage", "per update", 0.0, 0.5);

/// Classic SMC surface slope c₁, 1/s.
pub const SMC_C1: FieldRange = FieldRange::closed("gains.smc.c1", "1/s", 0.0, 1e5);
/// Classic SMC reaching gain η, m/s².
pub const SMC_ETA: FieldRange = FieldRange::closed("gains.smc.eta", "m/s²", 0.0, 1e6);
/// Classic SMC boundary layer, m/s.
pub const SMC_PHI: FieldRange = FieldRange::positive("gains.smc.phi", "m/s", 1e3);
/// Cross-coupled contour control gain k_p, 1/s².
pub const CCC_KP: FieldRange = FieldRange::closed("gains.ccc.kp", "1/s²", 0.0, 1e7);
/// Cross-coupled contour control gain k_d, 1/s.
pub const CCC_KD: FieldRange = FieldRange::closed("gains.ccc.kd", "1/s", 0.0, 1e4);
/// PID + FF gains of the X axis.
pub const PID_X: PidRanges = pid_ranges!("gains.pid_x");
/// PID + FF gains of the Y axis.
pub const PID_Y: PidRanges = pid_ranges!("gains.pid_y");

/// Control period, s.
pub const CONTROL_PERIOD: FieldRange = FieldRange::closed("control_period", "s", 1e-5, 0.1);
/// Plant sub-step, s (also at most `control_period`, at least a thousandth of it).
pub const SUBSTEP: FieldRange = FieldRange::positive("substep", "s", CONTROL_PERIOD.max.value);
/// Run length, s (also at most [`MAX_STEPS`] control periods).
pub const DURATION: FieldRange =
    FieldRange::positive("duration", "s", MAX_STEPS * CONTROL_PERIOD.max.value);
/// Largest loop delay, control periods.
pub const MAX_LOOP_DELAY: u32 = 4;
/// Loop delay, control periods (an integer).
pub const LOOP_DELAY: FieldRange = FieldRange::integer("loop_delay", 0.0, MAX_LOOP_DELAY as f64);
/// Seconds of the run left unscored at its start, s (at most half the longest run; a
/// scenario also refuses a skip that leaves none of its own run scored).
pub const SCORING_SKIP: FieldRange = FieldRange::closed(
    "scoring.skip",
    "s",
    0.0,
    MAX_STEPS * CONTROL_PERIOD.max.value / 2.0,
);
/// ILC trials per run (an integer).
pub const ILC_TRIALS: FieldRange =
    FieldRange::integer("ilc.trials", 1.0, crate::ilc::MAX_TRIALS as f64);
/// P-type ILC learning gain, A/m.
pub const ILC_GAIN: FieldRange = FieldRange::closed("ilc.law.gain", "A/m", 0.0, 1e7);
/// Model-inverse ILC: the fraction of the inverse applied per trial.
pub const ILC_FRACTION: FieldRange = FieldRange::closed("ilc.law.fraction", "", 0.0, 2.0);
/// ILC time lead, control periods (an integer).
pub const ILC_LEAD: FieldRange = FieldRange::integer("ilc.lead", 0.0, 1000.0);
/// Cut-off of the ILC's zero-phase Q filter, Hz (also below the Nyquist frequency).
pub const ILC_CUTOFF: FieldRange = FieldRange::positive("ilc.cutoff", "Hz", 1e4);
/// Largest learned feed-forward per sample, A.
pub const ILC_BOUND: FieldRange = FieldRange::positive("ilc.bound", "A", 100.0);
/// ILC divergence guard: the fraction by which a trial may exceed the best ATE.
pub const ILC_GUARD: FieldRange = FieldRange::closed("ilc.guard", "", 0.0, 100.0);
/// Seed of every random source: any `u64`.
pub const SEED: FieldRange = FieldRange::integer("seed", 0.0, u64::MAX as f64);

/// Every numeric scenario field's range.
pub const ALL: [FieldRange; 85] = {
    let (px, py, gx, gy) = (PLANT_X.all(), PLANT_Y.all(), PID_X.all(), PID_Y.all());
    [
        TIME_LAW_PERIOD,
        TIME_LAW_FEED,
        TIME_LAW_ACCEL,
        TIME_LAW_JERK,
        px[0],
        px[1],
        px[2],
        px[3],
        px[4],
        px[5],
        px[6],
        px[7],
        py[0],
        py[1],
        py[2],
        py[3],
        py[4],
        py[5],
        py[6],
        py[7],
        MISMATCH_MASS,
        MISMATCH_FRICTION,
        MISMATCH_KT,
        COUPLING,
        CURRENT_LIMIT,
        STEP_FORCE[0],
        STEP_FORCE[1],
        SINE_AMPLITUDE[0],
        SINE_AMPLITUDE[1],
        NOISE_STD[0],
        NOISE_STD[1],
        STEP_TIME,
        SINE_FREQUENCY,
        NOISE_BANDWIDTH,
        SENSING_RESOLUTION,
        SENSING_NOISE,
        VELOCITY_CUTOFF,
        CMAC_C1,
        CMAC_ETA,
        CMAC_R1,
        CMAC_E_RANGE,
        CMAC_EDOT_RANGE,
        CMAC_LAYERS,
        CMAC_BLOCKS,
        CMAC_MEAN,
        CMAC_SIGMA,
        CMAC_PHI,
        CMAC_WEIGHT_BOUND,
        CMAC_LEAKAGE,
        SMC_C1,
        SMC_ETA,
        SMC_PHI,
        CCC_KP,
        CCC_KD,
        gx[0],
        gx[1],
        gx[2],
        gx[3],
        gx[4],
        gx[5],
        gx[6],
        gx[7],
        gx[8],
        gy[0],
        gy[1],
        gy[2],
        gy[3],
        gy[4],
        gy[5],
        gy[6],
        gy[7],
        gy[8],
        CONTROL_PERIOD,
        SUBSTEP,
        LOOP_DELAY,
        DURATION,
        SCORING_SKIP,
        ILC_TRIALS,
        ILC_GAIN,
        ILC_FRACTION,
        ILC_LEAD,
        ILC_CUTOFF,
        ILC_BOUND,
        ILC_GUARD,
        SEED,
    ]
};

/// The entry of the field at `path`, if it is a numeric scenario field.
pub fn by_path(path: &str) -> Option<FieldRange> {
    ALL.into_iter().find(|r| r.path == path)
}
