//! Every numeric scenario field the dashboard edits: its label, display unit, scale to SI,
//! valid range (from the core's range table, `xytune_core::ranges`, which
//! `Scenario::validate` checks), an optional slider range, and how to read and write it.
//! Pure data and parsing, so it is unit-tested without a browser.

use xytune_core::cmac::Association;
use xytune_core::control::Switching;
use xytune_core::ranges;
use xytune_core::timelaw::TimeLaw;

mod field;
mod ilc;
pub mod typed;

pub use field::{format_number, format_sig, round_sig, Field, Slider};
pub use ilc::{ILC, ILC_CUTOFF, ILC_FRACTION, ILC_GAIN};

// ---- the field tables --------------------------------------------------------------------

/// Time law: the paper's period.
pub const PERIOD: Field = Field::new(
    ranges::TIME_LAW_PERIOD,
    "Contour period T",
    "s",
    1.0,
    |s| match s.time_law {
        TimeLaw::Paper { period } => period,
        TimeLaw::Feedrate { .. } => 10.0,
    },
    |s, v| {
        if let TimeLaw::Paper { period } = &mut s.time_law {
            *period = v;
        }
    },
)
.log_slider(0.5, 100.0);

/// Time law: feed-rate scheduled.
pub const FEEDRATE: [Field; 3] = [
    Field::new(
        ranges::TIME_LAW_FEED,
        "Feed",
        "mm/s",
        1e-3,
        |s| match s.time_law {
            TimeLaw::Feedrate { feed, .. } => feed,
            TimeLaw::Paper { .. } => 0.02,
        },
        |s, v| {
            if let TimeLaw::Feedrate { feed, .. } = &mut s.time_law {
                *feed = v;
            }
        },
    )
    .log_slider(0.5, 500.0),
    Field::new(
        ranges::TIME_LAW_ACCEL,
        "Acceleration limit",
        "mm/s²",
        1e-3,
        |s| match s.time_law {
            TimeLaw::Feedrate { accel, .. } => accel,
            TimeLaw::Paper { .. } => 0.2,
        },
        |s, v| {
            if let TimeLaw::Feedrate { accel, .. } = &mut s.time_law {
                *accel = v;
            }
        },
    )
    .log_slider(10.0, 10_000.0),
    Field::new(
        ranges::TIME_LAW_JERK,
        "Jerk limit",
        "mm/s³",
        1e-3,
        |s| match s.time_law {
            TimeLaw::Feedrate { jerk, .. } => jerk,
            TimeLaw::Paper { .. } => 5.0,
        },
        |s, v| {
            if let TimeLaw::Feedrate { jerk, .. } = &mut s.time_law {
                *jerk = v;
            }
        },
    )
    .log_slider(100.0, 1_000_000.0),
];

/// CMAC sliding-mode gains (DFCMACSMC and conventional CMAC SMC).
pub const CMAC: [Field; 11] = [
    Field::new(
        ranges::CMAC_C1,
        "Surface slope c₁",
        "1/s",
        1.0,
        |s| s.gains.cmac.c1,
        |s, v| s.gains.cmac.c1 = v,
    )
    .log_slider(1.0, 3000.0),
    Field::new(
        ranges::CMAC_ETA,
        "Reaching gain η",
        "m/s²",
        1.0,
        |s| s.gains.cmac.eta,
        |s, v| s.gains.cmac.eta = v,
    )
    .log_slider(0.1, 10_000.0),
    Field::new(
        ranges::CMAC_R1,
        "Learning rate r₁",
        "",
        1.0,
        |s| s.gains.cmac.r1,
        |s, v| s.gains.cmac.r1 = v,
    )
    .log_slider(0.01, 1000.0),
    Field::new(
        ranges::CMAC_E_RANGE,
        "Error input range",
        "µm",
        1e-6,
        |s| s.gains.cmac.e_range,
        |s, v| s.gains.cmac.e_range = v,
    )
    .log_slider(1.0, 100_000.0),
    Field::new(
        ranges::CMAC_EDOT_RANGE,
        "Error-rate input range",
        "mm/s",
        1e-3,
        |s| s.gains.cmac.edot_range,
        |s, v| s.gains.cmac.edot_range = v,
    )
    .log_slider(0.1, 10_000.0),
    Field::new(
        ranges::CMAC_LAYERS,
        "Layers",
        "",
        1.0,
        |s| s.gains.cmac.layout.layers as f64,
        |s, v| s.gains.cmac.layout.layers = v as usize,
    )
    .slider(1.0, 16.0),
    Field::new(
        ranges::CMAC_BLOCKS,
        "Blocks per input",
        "",
        1.0,
        |s| s.gains.cmac.layout.blocks as f64,
        |s, v| s.gains.cmac.layout.blocks = v as usize,
    )
    .slider(2.0, 64.0),
    Field::new(
        ranges::CMAC_MEAN,
        "Gaussian centre m",
        "block",
        1.0,
        |s| s.gains.cmac.layout.mean,
        |s, v| s.gains.cmac.layout.mean = v,
    )
    .slider(0.0, 1.0),
    Field::new(
        ranges::CMAC_SIGMA,
        "Gaussian width σ",
        "block",
        1.0,
        |s| s.gains.cmac.layout.sigma,
        |s, v| s.gains.cmac.layout.sigma = v,
    )
    .log_slider(0.1, 10.0),
    Field::new(
        ranges::CMAC_WEIGHT_BOUND,
        "Weight bound",
        "A",
        1.0,
        |s| s.gains.cmac.weight_bound,
        |s, v| s.gains.cmac.weight_bound = v,
    ),
    Field::new(
        ranges::CMAC_LEAKAGE,
        "Leakage σ-mod",
        "/update",
        1.0,
        |s| s.gains.cmac.leakage,
        |s, v| s.gains.cmac.leakage = v,
    ),
];

/// The choices of `gains.cmac.layout.association` as the CMAC fields' select offers them:
/// (option value, label, association), the default first.
pub const CMAC_ASSOCIATIONS: [(&str, &str, Association); 2] = [
    (
        "neighbourhood",
        "5 × 5 neighbourhood per layer",
        Association::Neighbourhood,
    ),
    (
        "active",
        "one cell per layer (eq. 12 as written)",
        Association::Active,
    ),
];

/// The association an option value of the select names (`None` for an unknown value).
pub fn association_of(value: &str) -> Option<Association> {
    CMAC_ASSOCIATIONS
        .iter()
        .find(|(v, _, _)| *v == value)
        .map(|&(_, _, a)| a)
}

/// Boundary-layer width of the CMAC controllers' switching term (when not `sgn`).
pub const CMAC_PHI: Field = Field::new(
    ranges::CMAC_PHI,
    "Boundary layer Φ",
    "mm/s",
    1e-3,
    |s| match s.gains.cmac.switching {
        Switching::Boundary { phi } => phi,
        Switching::Sign => 5e-3,
    },
    |s, v| {
        if let Switching::Boundary { phi } = &mut s.gains.cmac.switching {
            *phi = v;
        }
    },
)
.log_slider(0.1, 1000.0);

/// Classic SMC gains.
pub const SMC: [Field; 3] = [
    Field::new(
        ranges::SMC_C1,
        "Surface slope c₁",
        "1/s",
        1.0,
        |s| s.gains.smc.c1,
        |s, v| s.gains.smc.c1 = v,
    )
    .log_slider(1.0, 3000.0),
    Field::new(
        ranges::SMC_ETA,
        "Reaching gain η",
        "m/s²",
        1.0,
        |s| s.gains.smc.eta,
        |s, v| s.gains.smc.eta = v,
    )
    .log_slider(0.1, 10_000.0),
    Field::new(
        ranges::SMC_PHI,
        "Boundary layer Φ",
        "mm/s",
        1e-3,
        |s| s.gains.smc.phi,
        |s, v| s.gains.smc.phi = v,
    )
    .log_slider(0.1, 1000.0),
];

macro_rules! pid_fields {
    ($axis:ident, $r:expr) => {
        [
            Field::new(
                $r.kp,
                "Kp",
                "A/m",
                1.0,
                |s| s.gains.$axis.kp,
                |s, v| s.gains.$axis.kp = v,
            )
            .log_slider(1.0, 100_000.0),
            Field::new(
                $r.ki,
                "Ki",
                "A/(m·s)",
                1.0,
                |s| s.gains.$axis.ki,
                |s, v| s.gains.$axis.ki = v,
            )
            .log_slider(1.0, 10_000_000.0),
            Field::new(
                $r.kd,
                "Kd",
                "A·s/m",
                1.0,
                |s| s.gains.$axis.kd,
                |s, v| s.gains.$axis.kd = v,
            )
            .log_slider(0.01, 100.0),
            Field::new(
                $r.ff1,
                "Velocity FF1",
                "A·s/m",
                1.0,
                |s| s.gains.$axis.ff1,
                |s, v| s.gains.$axis.ff1 = v,
            ),
            Field::new(
                $r.ff2,
                "Acceleration FF2",
                "A·s²/m",
                1.0,
                |s| s.gains.$axis.ff2,
                |s, v| s.gains.$axis.ff2 = v,
            ),
            Field::new(
                $r.ff_friction,
                "Friction FF",
                "A",
                1.0,
                |s| s.gains.$axis.ff_friction,
                |s, v| s.gains.$axis.ff_friction = v,
            ),
            Field::new(
                $r.ff_friction_velocity,
                "Friction FF boundary",
                "mm/s",
                1e-3,
                |s| s.gains.$axis.ff_friction_velocity,
                |s, v| s.gains.$axis.ff_friction_velocity = v,
            ),
            Field::new(
                $r.bias,
                "Bias",
                "A",
                1.0,
                |s| s.gains.$axis.bias,
                |s, v| s.gains.$axis.bias = v,
            ),
            Field::new(
                $r.i_limit,
                "Integrator clamp",
                "A",
                1.0,
                |s| s.gains.$axis.i_limit,
                |s, v| s.gains.$axis.i_limit = v,
            ),
        ]
    };
}

/// PID + FF gains of the X axis.
pub const PID_X: [Field; 9] = pid_fields!(pid_x, ranges::PID_X);
/// PID + FF gains of the Y axis.
pub const PID_Y: [Field; 9] = pid_fields!(pid_y, ranges::PID_Y);

macro_rules! axis_fields {
    ($axis:ident, $r:expr) => {
        [
            Field::new(
                $r.kt,
                "Force constant Kt",
                "N/A",
                1.0,
                |s| s.plant.$axis.kt,
                |s, v| s.plant.$axis.kt = v,
            ),
            Field::new(
                $r.mass,
                "Moving mass M",
                "g",
                1e-3,
                |s| s.plant.$axis.mass,
                |s, v| s.plant.$axis.mass = v,
            ),
            Field::new(
                $r.viscous,
                "Viscous friction B",
                "N·s/m",
                1.0,
                |s| s.plant.$axis.viscous,
                |s, v| s.plant.$axis.viscous = v,
            ),
            Field::new(
                $r.load,
                "Constant load F_L",
                "N",
                1.0,
                |s| s.plant.$axis.load,
                |s, v| s.plant.$axis.load = v,
            ),
            Field::new(
                $r.coulomb,
                "Coulomb friction F_c",
                "N",
                1.0,
                |s| s.plant.$axis.coulomb,
                |s, v| s.plant.$axis.coulomb = v,
            ),
            Field::new(
                $r.stiction,
                "Static friction F_s",
                "N",
                1.0,
                |s| s.plant.$axis.stiction,
                |s, v| s.plant.$axis.stiction = v,
            ),
            Field::new(
                $r.stribeck_velocity,
                "Stribeck velocity V_s",
                "mm/s",
                1e-3,
                |s| s.plant.$axis.stribeck_velocity,
                |s, v| s.plant.$axis.stribeck_velocity = v,
            ),
            Field::new(
                $r.backlash,
                "Backlash (current play)",
                "A",
                1.0,
                |s| s.plant.$axis.backlash,
                |s, v| s.plant.$axis.backlash = v,
            ),
        ]
    };
}

/// Nominal parameters of the X axis.
pub const AXIS_X: [Field; 8] = axis_fields!(x, ranges::PLANT_X);
/// Nominal parameters of the Y axis.
pub const AXIS_Y: [Field; 8] = axis_fields!(y, ranges::PLANT_Y);

/// Model mismatch, coupling and drive limit.
pub const PLANT_OTHER: [Field; 5] = [
    Field::new(
        ranges::MISMATCH_MASS,
        "Mass mismatch",
        "×",
        1.0,
        |s| s.plant.mismatch.mass,
        |s, v| s.plant.mismatch.mass = v,
    )
    .slider(0.5, 2.0),
    Field::new(
        ranges::MISMATCH_FRICTION,
        "Friction mismatch",
        "×",
        1.0,
        |s| s.plant.mismatch.friction,
        |s, v| s.plant.mismatch.friction = v,
    )
    .slider(0.0, 3.0),
    Field::new(
        ranges::MISMATCH_KT,
        "Kt mismatch",
        "×",
        1.0,
        |s| s.plant.mismatch.kt,
        |s, v| s.plant.mismatch.kt = v,
    )
    .slider(0.5, 2.0),
    Field::new(
        ranges::COUPLING,
        "Cross-axis coupling",
        "",
        1.0,
        |s| s.plant.coupling,
        |s, v| s.plant.coupling = v,
    )
    .slider(-0.5, 0.5),
    Field::new(
        ranges::CURRENT_LIMIT,
        "Drive current limit",
        "A",
        1.0,
        |s| s.plant.current_limit,
        |s, v| s.plant.current_limit = v,
    )
    .log_slider(0.1, 100.0),
];

/// Encoder and velocity estimation.
pub const SENSING: [Field; 3] = [
    Field::new(
        ranges::SENSING_RESOLUTION,
        "Encoder resolution",
        "µm",
        1e-6,
        |s| s.sensing.resolution,
        |s, v| s.sensing.resolution = v,
    )
    .slider(0.0, 10.0),
    Field::new(
        ranges::SENSING_NOISE,
        "Position noise σ",
        "µm",
        1e-6,
        |s| s.sensing.noise,
        |s, v| s.sensing.noise = v,
    )
    .slider(0.0, 5.0),
    Field::new(
        ranges::VELOCITY_CUTOFF,
        "Velocity filter corner",
        "Hz",
        1.0,
        |s| s.sensing.velocity_cutoff,
        |s, v| s.sensing.velocity_cutoff = v,
    ),
];

/// External disturbances.
pub const DISTURBANCE: [Field; 9] = [
    Field::new(
        ranges::STEP_FORCE[0],
        "Step force",
        "N",
        1.0,
        |s| s.disturbance.step_force[0],
        |s, v| s.disturbance.step_force[0] = v,
    )
    .slider(-2.0, 2.0),
    Field::new(
        ranges::STEP_FORCE[1],
        "Step force",
        "N",
        1.0,
        |s| s.disturbance.step_force[1],
        |s, v| s.disturbance.step_force[1] = v,
    )
    .slider(-2.0, 2.0),
    Field::new(
        ranges::STEP_TIME,
        "Step time",
        "s",
        1.0,
        |s| s.disturbance.step_time,
        |s, v| s.disturbance.step_time = v,
    ),
    Field::new(
        ranges::SINE_AMPLITUDE[0],
        "Sine amplitude",
        "N",
        1.0,
        |s| s.disturbance.sine_amplitude[0],
        |s, v| s.disturbance.sine_amplitude[0] = v,
    )
    .slider(-2.0, 2.0),
    Field::new(
        ranges::SINE_AMPLITUDE[1],
        "Sine amplitude",
        "N",
        1.0,
        |s| s.disturbance.sine_amplitude[1],
        |s, v| s.disturbance.sine_amplitude[1] = v,
    )
    .slider(-2.0, 2.0),
    Field::new(
        ranges::SINE_FREQUENCY,
        "Sine frequency",
        "Hz",
        1.0,
        |s| s.disturbance.sine_frequency,
        |s, v| s.disturbance.sine_frequency = v,
    )
    .slider(0.0, 50.0),
    Field::new(
        ranges::NOISE_STD[0],
        "Noise force σ",
        "N",
        1.0,
        |s| s.disturbance.noise_std[0],
        |s, v| s.disturbance.noise_std[0] = v,
    )
    .slider(0.0, 1.0),
    Field::new(
        ranges::NOISE_STD[1],
        "Noise force σ",
        "N",
        1.0,
        |s| s.disturbance.noise_std[1],
        |s, v| s.disturbance.noise_std[1] = v,
    )
    .slider(0.0, 1.0),
    Field::new(
        ranges::NOISE_BANDWIDTH,
        "Noise bandwidth",
        "Hz",
        1.0,
        |s| s.disturbance.noise_bandwidth,
        |s, v| s.disturbance.noise_bandwidth = v,
    ),
];

/// Run timing and seed.
pub const RUN: [Field; 5] = [
    Field::new(
        ranges::CONTROL_PERIOD,
        "Control period Ts",
        "ms",
        1e-3,
        |s| s.control_period,
        |s, v| s.control_period = v,
    ),
    Field::new(
        ranges::SUBSTEP,
        "Plant sub-step",
        "ms",
        1e-3,
        |s| s.substep,
        |s, v| s.substep = v,
    ),
    Field::new(
        ranges::DURATION,
        "Run length",
        "s",
        1.0,
        |s| s.duration,
        |s, v| s.duration = v,
    )
    .log_slider(0.5, 200.0),
    Field::new(
        ranges::LOOP_DELAY,
        "Loop delay",
        "periods",
        1.0,
        |s| f64::from(s.loop_delay),
        |s, v| s.loop_delay = v as u32,
    ),
    Field::new(
        ranges::SEED,
        "Random seed",
        "",
        1.0,
        |s| s.seed as f64,
        |s, v| s.seed = v as u64,
    ),
];

/// The scoring window's start (its end, the run's or the path's, is a checkbox).
pub const SCORING: [Field; 1] = [Field::new(
    ranges::SCORING_SKIP,
    "Score from",
    "s",
    1.0,
    |s| s.scoring.skip,
    |s, v| s.scoring.skip = v,
)];

/// Cross-coupled contour control, added to whichever controller runs (0 and 0 = off).
pub const CCC: [Field; 2] = [
    Field::new(
        ranges::CCC_KP,
        "Contour gain k_p",
        "1/s²",
        1.0,
        |s| s.gains.ccc.kp,
        |s, v| s.gains.ccc.kp = v,
    ),
    Field::new(
        ranges::CCC_KD,
        "Contour gain k_d",
        "1/s",
        1.0,
        |s| s.gains.ccc.kd,
        |s, v| s.gains.ccc.kd = v,
    ),
];

/// Every field (for tests and lookups).
pub fn all() -> Vec<Field> {
    let mut v = vec![PERIOD, CMAC_PHI];
    v.extend(FEEDRATE);
    v.extend(CMAC);
    v.extend(SMC);
    v.extend(CCC);
    v.extend(PID_X);
    v.extend(PID_Y);
    v.extend(AXIS_X);
    v.extend(AXIS_Y);
    v.extend(PLANT_OTHER);
    v.extend(SENSING);
    v.extend(DISTURBANCE);
    v.extend(RUN);
    v.extend(SCORING);
    v.extend(ILC);
    v.extend([ILC_GAIN, ILC_FRACTION, ILC_CUTOFF]);
    v
}

#[cfg(test)]
mod tests;
