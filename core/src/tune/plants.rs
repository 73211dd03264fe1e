//! The plants a tune scores a candidate on: the base scenario's alone, or the base and
//! perturbed variants of it — the variants under which issue #16 found the shipped gains
//! failing.

use serde::{Deserialize, Serialize};

use crate::ranges::MAX_LOOP_DELAY;
use crate::scenario::Scenario;

/// Which plants a candidate is scored on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantSet {
    /// The base scenario's plant only.
    #[default]
    Nominal,
    /// The base plant and every [`PlantVariant::ROBUST`] variant of it.
    Robust,
}

impl PlantSet {
    /// The variants of this set, the base first.
    pub fn variants(self) -> &'static [PlantVariant] {
        match self {
            PlantSet::Nominal => &PlantVariant::ROBUST[..1],
            PlantSet::Robust => &PlantVariant::ROBUST,
        }
    }
}

/// One plant of a [`PlantSet`], a change to the base scenario's plant. Each change is
/// relative to the base: "mass ×1.5" multiplies the base's plant/model mismatch in mass
/// by 1.5 (so on the robustness preset, already at ×1.5, it gives ×2.25), "+0.02 A
/// backlash" adds to each axis's backlash.
/// "+1 period loop delay" adds one control period to the base's `loop_delay` (a drive that
/// samples at its servo tick and applies the command that arrived in the period before).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantVariant {
    /// The base scenario as it is.
    Nominal,
    /// The controllers' model exact: plant/model mismatch 1 in mass, friction and K_t.
    ExactModel,
    /// Mass ×1.5.
    Mass,
    /// Friction (viscous, Coulomb, static) ×1.3.
    Friction,
    /// Force constant K_t ×0.9.
    ForceConstant,
    /// Mass ×1.5, friction ×1.3 and K_t ×0.9 together.
    Combined,
    /// +0.02 A input backlash on each axis.
    Backlash,
    /// One more control period of loop delay (at most [`MAX_LOOP_DELAY`]).
    LoopDelay,
}

impl PlantVariant {
    /// The robust set, in scoring order.
    pub const ROBUST: [PlantVariant; 8] = [
        PlantVariant::Nominal,
        PlantVariant::ExactModel,
        PlantVariant::Mass,
        PlantVariant::Friction,
        PlantVariant::ForceConstant,
        PlantVariant::Combined,
        PlantVariant::Backlash,
        PlantVariant::LoopDelay,
    ];

    /// A short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            PlantVariant::Nominal => "nominal",
            PlantVariant::ExactModel => "exact model",
            PlantVariant::Mass => "mass x1.5",
            PlantVariant::Friction => "friction x1.3",
            PlantVariant::ForceConstant => "K_t x0.9",
            PlantVariant::Combined => "mass x1.5, friction x1.3, K_t x0.9",
            PlantVariant::Backlash => "+0.02 A backlash",
            PlantVariant::LoopDelay => "+1 period loop delay",
        }
    }

    /// `base` with this variant's change to its plant (not validated: a change that takes
    /// a field out of its valid range makes the candidate fail validation).
    pub fn apply(self, base: &Scenario) -> Scenario {
        let mut s = base.clone();
        let m = &mut s.plant.mismatch;
        match self {
            PlantVariant::Nominal => {}
            PlantVariant::ExactModel => *m = crate::plant::Mismatch::default(),
            PlantVariant::Mass => m.mass *= 1.5,
            PlantVariant::Friction => m.friction *= 1.3,
            PlantVariant::ForceConstant => m.kt *= 0.9,
            PlantVariant::Combined => {
                m.mass *= 1.5;
                m.friction *= 1.3;
                m.kt *= 0.9;
            }
            PlantVariant::Backlash => {
                s.plant.x.backlash += 0.02;
                s.plant.y.backlash += 0.02;
            }
            PlantVariant::LoopDelay => s.loop_delay = (s.loop_delay + 1).min(MAX_LOOP_DELAY),
        }
        s
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use crate::presets;
    use crate::tune::plants::*;

    #[test]
    fn variants_change_the_plant_relative_to_the_base() {
        let base = presets::robustness();
        assert_eq!(PlantSet::Nominal.variants(), &[PlantVariant::Nominal]);
        assert_eq!(PlantSet::Robust.variants().len(), 8);
        assert_eq!(PlantVariant::Nominal.apply(&base), base);
        let exact = PlantVariant::ExactModel.apply(&base);
        assert_eq!(exact.plant.mismatch, crate::plant::Mismatch::default());
        assert_eq!(PlantVariant::Mass.apply(&base).plant.mismatch.mass, 2.25);
        let c = PlantVariant::Combined
            .apply(&presets::reproduction())
            .plant
            .mismatch;
        assert_eq!((c.mass, c.friction, c.kt), (1.5, 1.3, 0.9));
        let b = PlantVariant::Backlash.apply(&base);
        assert_eq!(b.plant.x.backlash, 0.04);
        assert_eq!(b.plant.y.backlash, 0.04);
        assert_eq!(PlantVariant::LoopDelay.apply(&base).loop_delay, 1);
        for v in PlantVariant::ROBUST {
            v.apply(&base).validate().unwrap();
        }
    }
}
