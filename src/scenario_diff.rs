//! What differs between two scenarios, in the dashboard's words and units: the baseline's
//! "what changed" list.

use xytune_core::scenario::Scenario;

use crate::fields::{self, format_number};

/// The differences from `base` to `now`, one line each: every editable number that differs
/// (label, both values and the unit), then the controller, the contour, the time law, the
/// switching term, the association and the integrator when they differ.
pub fn differences(base: &Scenario, now: &Scenario) -> Vec<String> {
    let mut out = Vec::new();
    if base.controller != now.controller {
        out.push(format!(
            "Controller: {} → {}",
            base.controller.label(),
            now.controller.label()
        ));
    }
    if base.contour != now.contour {
        let (a, b) = (base.contour.points.len(), now.contour.points.len());
        out.push(if a == b {
            format!("Contour: control points moved ({a} points)")
        } else {
            format!("Contour: {a} → {b} control points")
        });
    }
    if std::mem::discriminant(&base.time_law) != std::mem::discriminant(&now.time_law) {
        out.push("Time law: changed kind".into());
    }
    let (sa, sb) = (&base.gains.cmac.switching, &now.gains.cmac.switching);
    if std::mem::discriminant(sa) != std::mem::discriminant(sb) {
        out.push("Switching term: changed kind".into());
    }
    if base.gains.cmac.layout.association != now.gains.cmac.layout.association {
        out.push("Fuzzy association: changed".into());
    }
    if base.integrator != now.integrator {
        out.push(format!(
            "Plant integrator: {} → {}",
            base.integrator.label(),
            now.integrator.label()
        ));
    }
    match (&base.ilc, &now.ilc) {
        (None, Some(_)) => out.push("Iterative learning: off → on".into()),
        (Some(_), None) => out.push("Iterative learning: on → off".into()),
        (Some(a), Some(b)) => {
            if std::mem::discriminant(&a.law) != std::mem::discriminant(&b.law) {
                out.push("Learning law: changed kind".into());
            }
            if a.cutoff.is_some() != b.cutoff.is_some() {
                out.push(format!(
                    "Zero-phase Q filter: {} → {}",
                    on_off(a.cutoff.is_some()),
                    on_off(b.cutoff.is_some())
                ));
            }
        }
        (None, None) => {}
    }
    let ilc_both = base.ilc.is_some() && now.ilc.is_some();
    for f in fields::all() {
        // ILC's numbers only mean something while it is on in both (the line above says
        // when it is not).
        if f.key.starts_with("ilc.") && !ilc_both {
            continue;
        }
        let (a, b) = (f.display_value(base), f.display_value(now));
        // A field of a variant only one of them has (Φ of sgn switching, the feed-rate law's
        // fields) reads as NaN there: the kind change above says it.
        if a == b || a.is_nan() || b.is_nan() {
            continue;
        }
        let unit = if f.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", f.unit)
        };
        let axis = axis_of(f.key);
        out.push(format!(
            "{}{axis}: {} → {}{unit}",
            f.label,
            format_number(a),
            format_number(b)
        ));
    }
    out
}

fn on_off(on: bool) -> &'static str {
    if on {
        "on"
    } else {
        "off"
    }
}

/// " (X)" or " (Y)" for a per-axis field whose label does not say it.
fn axis_of(key: &str) -> &'static str {
    if key.contains("_x.") || key.starts_with("plant.x.") || key.ends_with("[0]") {
        " (X)"
    } else if key.contains("_y.") || key.starts_with("plant.y.") || key.ends_with("[1]") {
        " (Y)"
    } else {
        ""
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use xytune_core::presets;
    use xytune_core::scenario::ControllerKind;

    #[test]
    fn the_same_scenario_differs_in_nothing() {
        let s = presets::reproduction();
        assert!(differences(&s, &s).is_empty());
    }

    #[test]
    fn ilc_on_off_is_one_line_and_its_numbers_count_only_while_on_in_both() {
        let a = presets::robustness();
        let b = presets::robustness_ilc();
        assert_eq!(
            differences(&a, &b),
            ["Iterative learning: off → on".to_string()]
        );
        assert_eq!(
            differences(&b, &a),
            ["Iterative learning: on → off".to_string()]
        );
        let mut c = b.clone();
        c.ilc = b.ilc.map(|i| xytune_core::ilc::IlcSpec {
            trials: 3,
            cutoff: None,
            ..i
        });
        let d = differences(&b, &c);
        assert!(d.contains(&"Trials: 10 → 3".to_string()), "{d:?}");
        assert!(
            d.contains(&"Zero-phase Q filter: on → off".to_string()),
            "{d:?}"
        );
    }

    #[test]
    fn each_change_is_one_line_in_display_units() {
        let a = presets::reproduction();
        let mut b = a.clone();
        b.gains.cmac.c1 = 250.0;
        b.gains.pid_y.kp = 1500.0;
        b.plant.x.backlash = 0.01;
        b = b.with_controller(ControllerKind::PidFf);
        b.contour.points[2] = [0.0, 0.03];
        let d = differences(&a, &b);
        assert_eq!(
            d[0],
            "Controller: DFCMACSMC (fuzzy CMAC SMC) → PID + feed-forward"
        );
        assert_eq!(d[1], "Contour: control points moved (7 points)");
        assert!(
            d.iter()
                .any(|l| l.starts_with("Surface slope c₁: 300 → 250 1/s")),
            "{d:?}"
        );
        assert!(
            d.iter().any(|l| l.contains("(Y): 2000 → 1500 A/m")),
            "{d:?}"
        );
        assert!(
            d.iter()
                .any(|l| l.contains("(X): 0 → 10 mA") || l.contains("(X): 0 → 0.01 A")),
            "{d:?}"
        );
        assert_eq!(d.len(), 5, "{d:?}");
    }
}
