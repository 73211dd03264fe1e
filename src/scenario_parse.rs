//! Clearer messages for rejected share links and files. The core names the offending field
//! (its JSON path) for almost every error; when it can only say `(json)`, this module looks
//! for the first `null` or "NaN"-like value (what NaN and infinities become in JSON) itself.

use serde_json::Value;
use xytune_core::scenario::{Scenario, ScenarioError};

/// A one-line explanation of why `input` (a share token or JSON text) was rejected with
/// `err`, naming the field where one can be found.
pub fn explain(input: &str, err: &ScenarioError) -> String {
    if err.field == "(json)" && input.trim_start().starts_with('{') {
        if let Some(path) = non_number_path(input) {
            return format!("{path} is not a finite number (NaN or infinity?) — {err}");
        }
    }
    err.to_string()
}

/// Dotted path of the first `null` or numeric-looking string ("NaN", "inf") in `json`.
fn non_number_path(json: &str) -> Option<String> {
    let v: Value = serde_json::from_str(json).ok()?;
    find(&v, String::new())
}

fn find(v: &Value, path: String) -> Option<String> {
    match v {
        Value::Null => Some(if path.is_empty() {
            "(root)".into()
        } else {
            path
        }),
        Value::String(s) => {
            let l = s.to_ascii_lowercase();
            matches!(
                l.as_str(),
                "nan" | "inf" | "-inf" | "infinity" | "-infinity"
            )
            .then_some(path)
        }
        Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| find(x, format!("{path}[{i}]"))),
        Value::Object(m) => m.iter().find_map(|(k, x)| {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            find(x, p)
        }),
        _ => None,
    }
}

/// Parse a scenario from a share token or JSON, with the clearer message on failure.
pub fn parse_scenario(input: &str) -> Result<Scenario, String> {
    Scenario::from_token_or_json(input).map_err(|e| explain(input, &e))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use xytune_core::presets;

    #[test]
    fn nan_is_located() {
        let mut s = presets::reproduction();
        s.contour.points[2][0] = f64::NAN;
        let token = s.to_token();
        let msg = parse_scenario(&token).unwrap_err();
        assert!(msg.starts_with("contour.points[2][0]"), "{msg}");
        let good = presets::reproduction();
        assert_eq!(parse_scenario(&good.to_token()).unwrap(), good);
    }
}
