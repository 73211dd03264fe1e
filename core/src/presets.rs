//! Preset scenarios, including the reproduction preset of the paper's Table 2.

use crate::cmac::{Association, CmacLayout};
use crate::control::{CmacSmcGains, PidFf, PidGains, SmcGains, Switching, FF_FRICTION_VELOCITY};
use crate::cross_coupling::CrossCoupling;
use crate::disturbance::DisturbanceSpec;
use crate::ilc::{IlcLaw, IlcSpec};
use crate::integrator::Integrator;
use crate::metrics::Scoring;
use crate::nurbs::ContourPreset;
use crate::plant::AxisParams;
use crate::scenario::{ControllerGains, ControllerKind, Scenario, VERSION};
use crate::sensor::SensingSpec;
use crate::sim_stage::PlantSpec;
use crate::timelaw::TimeLaw;

/// The CMAC sliding-mode gains of the reproduction preset (shared by DFCMACSMC and the
/// conventional CMAC SMC). See the README for how they map to the paper's r₁, c₁, η.
pub fn cmac_gains() -> CmacSmcGains {
    CmacSmcGains {
        c1: 300.0,
        eta: 100.0,
        r1: 0.5,
        e_range: 10e-3,
        edot_range: 1.0,
        layout: CmacLayout {
            layers: 4,
            blocks: 9,
            mean: 0.5,
            sigma: 1.0,
            association: Association::Neighbourhood,
        },
        switching: Switching::Boundary { phi: 0.15 },
        weight_bound: 2.0,
        leakage: 0.0,
    }
}

/// PID + FF gains for one axis, with feed-forward from the nominal model.
pub fn pid_gains(nominal: &AxisParams) -> PidGains {
    let (ff1, ff2, ff_friction, bias) = PidFf::feedforward_from(nominal);
    PidGains {
        kp: 2000.0,
        ki: 50_000.0,
        kd: 2.0,
        ff1,
        ff2,
        ff_friction,
        ff_friction_velocity: FF_FRICTION_VELOCITY,
        bias,
        i_limit: 1.0,
    }
}

/// The reproduction preset: SPEC §5 conditions (1 ms control period, contour traced once in
/// 10 s with the paper's u = t/T law, 0.1 ms sub-step, constant load, paper plant,
/// 0.5 µm encoder) on the circle with DFCMACSMC. `xytune reproduce` swaps contour and
/// controller.
pub fn reproduction() -> Scenario {
    let plant = PlantSpec::paper();
    Scenario {
        version: VERSION,
        name: "reproduction — circle — dfcmacsmc".into(),
        contour: ContourPreset::Circle.spec(),
        time_law: TimeLaw::Paper { period: 10.0 },
        plant,
        disturbance: DisturbanceSpec::default(),
        sensing: SensingSpec {
            resolution: 0.5e-6,
            noise: 0.0,
            velocity_cutoff: 0.0,
        },
        controller: ControllerKind::Dfcmacsmc,
        gains: ControllerGains {
            cmac: cmac_gains(),
            pid_x: pid_gains(&plant.x),
            pid_y: pid_gains(&plant.y),
            smc: SmcGains {
                c1: 100.0,
                eta: 100.0,
                phi: 0.15,
            },
            ccc: CrossCoupling::default(),
        },
        control_period: 1e-3,
        substep: 1e-4,
        integrator: Integrator::Exact,
        loop_delay: 0,
        scoring: Scoring::default(),
        ilc: None,
        duration: 10.0,
        seed: 1,
    }
}

/// Every preset name [`by_name`] knows, in the order `xytune preset` lists them: the five
/// scenario presets (each shipped as `assets/scenarios/<name>.json`), then the contour
/// presets, [`ContourPreset::name`] in [`ContourPreset::ALL`] order (each the reproduction
/// conditions on that contour, [`for_contour`]).
pub const NAMES: [&str; 9] = [
    "reproduction",
    "robustness",
    "robustness-ccc",
    "robustness-ilc",
    "paper-switching",
    "circle",
    "bowknot",
    "heart",
    "star",
];

/// The preset scenario called `name` (one of [`NAMES`], exact match), or `None`.
pub fn by_name(name: &str) -> Option<Scenario> {
    match name {
        "reproduction" => Some(reproduction()),
        "robustness" => Some(robustness()),
        "robustness-ccc" => Some(robustness_ccc()),
        "robustness-ilc" => Some(robustness_ilc()),
        "paper-switching" => Some(paper_switching()),
        _ => ContourPreset::from_name(name).map(for_contour),
    }
}

/// The dashboard's starting scenario for a contour preset (reproduction conditions).
pub fn for_contour(preset: ContourPreset) -> Scenario {
    reproduction().with_contour(preset)
}

/// The robustness preset: the reproduction conditions plus what a real stage adds — the
/// plant departs from the controllers' nominal model (mass ×1.5, friction ×1.3, K_t ×0.9),
/// a 0.02 A input backlash, a 2 Hz 0.02 N sine and 0.005 N band-limited (50 Hz) noise
/// force on each axis.
pub fn robustness() -> Scenario {
    let mut s = reproduction();
    s.name = "robustness — circle — dfcmacsmc".into();
    s.plant.mismatch = crate::plant::Mismatch {
        mass: 1.5,
        friction: 1.3,
        kt: 0.9,
    };
    s.plant.x.backlash = 0.02;
    s.plant.y.backlash = 0.02;
    s.disturbance = DisturbanceSpec {
        sine_amplitude: [0.02, 0.02],
        sine_frequency: 2.0,
        noise_std: [0.005, 0.005],
        noise_bandwidth: 50.0,
        ..DisturbanceSpec::default()
    };
    s
}

/// The robustness preset with cross-coupled contour control on (k_p = 10⁴ /s²,
/// k_d = 200 /s): the same conditions, the contour error fed back to both axes.
pub fn robustness_ccc() -> Scenario {
    let mut s = robustness();
    s.name = "robustness, cross-coupled — circle — dfcmacsmc".into();
    s.gains.ccc = CrossCoupling { kp: 1e4, kd: 200.0 };
    s
}

/// The robustness preset learning over ten trials ([`crate::ilc`]): the loop's inverse
/// learned at 0.3 per trial (DFCMACSMC's own adaptation competes with a larger fraction),
/// a one-period lead, Q at 50 Hz, a 1 A bound and a 20 % guard.
pub fn robustness_ilc() -> Scenario {
    let mut s = robustness();
    s.name = "robustness, ILC — circle — dfcmacsmc".into();
    s.ilc = Some(IlcSpec {
        law: IlcLaw::ModelInverse { fraction: 0.3 },
        ..IlcSpec::default()
    });
    s
}

/// The reproduction preset with the paper's reaching law unchanged: sgn(s) with η = 1
/// instead of the boundary layer (a sensitivity study; see the README).
pub fn paper_switching() -> Scenario {
    let mut s = reproduction();
    s.name = "paper switching — circle — dfcmacsmc".into();
    s.gains.cmac.switching = Switching::Sign;
    s.gains.cmac.eta = 1.0;
    s
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn names_and_lookup_agree() {
        assert_eq!(by_name("reproduction"), Some(reproduction()));
        assert_eq!(by_name("robustness"), Some(robustness()));
        assert_eq!(by_name("robustness-ccc"), Some(robustness_ccc()));
        assert_eq!(by_name("robustness-ilc"), Some(robustness_ilc()));
        assert_eq!(by_name("paper-switching"), Some(paper_switching()));
        let contours: Vec<&str> = ContourPreset::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(&NAMES[5..], &contours[..]);
        for p in ContourPreset::ALL {
            assert_eq!(by_name(p.name()), Some(for_contour(p)));
        }
        for name in NAMES {
            assert!(by_name(name).is_some(), "{name}");
        }
        assert_eq!(by_name("Circle"), None);
        assert_eq!(by_name("nonesuch"), None);
    }
}
