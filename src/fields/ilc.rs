//! The `ilc` section's fields ([`xytune_core::ilc`]). Each reads the section's value, or the
//! default section's while ILC is off (the inputs are hidden then); writing one turns
//! the section on with the defaults for the rest.

use xytune_core::ilc::{IlcLaw, IlcSpec};
use xytune_core::ranges;
use xytune_core::scenario::Scenario;

use super::field::Field;

fn spec(s: &Scenario) -> IlcSpec {
    s.ilc.unwrap_or_default()
}

fn spec_mut(s: &mut Scenario) -> &mut IlcSpec {
    s.ilc.get_or_insert_with(IlcSpec::default)
}

/// The P-type law's gain (shown with the P law).
pub const ILC_GAIN: Field = Field::new(
    ranges::ILC_GAIN,
    "Learning gain",
    "A/mm",
    1e3,
    |s| match spec(s).law {
        IlcLaw::P { gain } => gain,
        IlcLaw::ModelInverse { .. } => 1e3,
    },
    |s, v| {
        if let IlcLaw::P { gain } = &mut spec_mut(s).law {
            *gain = v;
        }
    },
);

/// The loop-inverse law's fraction (shown with that law).
pub const ILC_FRACTION: Field = Field::new(
    ranges::ILC_FRACTION,
    "Fraction of the inverse per trial",
    "",
    1.0,
    |s| match spec(s).law {
        IlcLaw::ModelInverse { fraction } => fraction,
        IlcLaw::P { .. } => 0.5,
    },
    |s, v| {
        if let IlcLaw::ModelInverse { fraction } = &mut spec_mut(s).law {
            *fraction = v;
        }
    },
);

/// The Q filter's cut-off (shown while Q is on).
pub const ILC_CUTOFF: Field = Field::new(
    ranges::ILC_CUTOFF,
    "Q filter cut-off",
    "Hz",
    1.0,
    |s| spec(s).cutoff.unwrap_or(50.0),
    |s, v| {
        let ilc = spec_mut(s);
        if ilc.cutoff.is_some() {
            ilc.cutoff = Some(v);
        }
    },
);

/// The fields every law has.
pub const ILC: [Field; 4] = [
    Field::new(
        ranges::ILC_TRIALS,
        "Trials",
        "",
        1.0,
        |s| f64::from(spec(s).trials),
        |s, v| spec_mut(s).trials = v as u32,
    ),
    Field::new(
        ranges::ILC_LEAD,
        "Lead",
        "periods",
        1.0,
        |s| f64::from(spec(s).lead),
        |s, v| spec_mut(s).lead = v as u32,
    ),
    Field::new(
        ranges::ILC_BOUND,
        "Feed-forward bound",
        "A",
        1.0,
        |s| spec(s).bound,
        |s, v| spec_mut(s).bound = v,
    ),
    Field::new(
        ranges::ILC_GUARD,
        "Divergence guard",
        "%",
        0.01,
        |s| spec(s).guard,
        |s, v| spec_mut(s).guard = v,
    ),
];
