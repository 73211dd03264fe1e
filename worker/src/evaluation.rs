//! The tuning half of the protocol: evaluate one candidate of a tune
//! (`xytune_core::tune::evaluate`) in a worker of the dashboard's tuning pool.
//!
//! A request is `{kind: "evaluate", id, spec, scenario}`: the tune's [`TuneSpec`] and the
//! candidate scenario, each as compact JSON (`float_roundtrip`, so they round-trip
//! exactly). The answer is `{kind: "evaluation", id, evaluation, eval_ms}`, the
//! [`Evaluation`] as JSON (`float_roundtrip`), or `{kind: "evaluation", id, error}` when the
//! request cannot be read. A tune sends the same spec with every candidate; the worker
//! keeps the last one parsed, so only the first request of a tune pays for it.

use std::cell::RefCell;
use std::rc::Rc;

use js_sys::Object;
use wasm_bindgen::JsValue;
use xytune_core::scenario::Scenario;
use xytune_core::tune::{evaluate, Evaluation, TuneSpec};

use crate::{get, now_ms, set};

thread_local! {
    /// The spec of the last evaluation request, as its text and parsed.
    static SPEC: RefCell<Option<(String, Rc<TuneSpec>)>> = const { RefCell::new(None) };
}

/// The spec whose JSON is `text`, parsed once per tune.
fn spec_of(text: &str) -> Result<Rc<TuneSpec>, String> {
    SPEC.with_borrow_mut(|slot| {
        if let Some((t, spec)) = slot.as_ref() {
            if t == text {
                return Ok(spec.clone());
            }
        }
        let spec: Rc<TuneSpec> =
            Rc::new(serde_json::from_str(text).map_err(|e| format!("tune spec: {e}"))?);
        *slot = Some((text.to_string(), spec.clone()));
        Ok(spec)
    })
}

/// Evaluate the candidate of a request's texts, here and now.
pub fn evaluate_texts(spec: &str, scenario: &str) -> Result<Evaluation, String> {
    let spec = spec_of(spec)?;
    // Not `Scenario::from_json`: that validates, and an invalid candidate is a result
    // (the invalid penalty), not an error of the request.
    let candidate: Scenario =
        serde_json::from_str(scenario).map_err(|e| format!("candidate scenario: {e}"))?;
    Ok(evaluate(&spec, &candidate))
}

/// The request to evaluate `candidate` (JSON) of the tune whose spec is `spec` (JSON).
pub fn evaluate_request(id: u32, spec: &str, candidate: &str) -> Object {
    let msg = Object::new();
    set(&msg, "kind", &"evaluate".into());
    set(&msg, "id", &id.into());
    set(&msg, "spec", &spec.into());
    set(&msg, "scenario", &candidate.into());
    msg
}

/// Whether `request` is an evaluation request.
pub fn is_evaluate(request: &JsValue) -> bool {
    get(request, "kind").as_string().as_deref() == Some("evaluate")
}

/// Answer an evaluation request.
pub fn answer_evaluate(request: &JsValue) -> Object {
    let reply = Object::new();
    set(&reply, "kind", &"evaluation".into());
    set(&reply, "id", &get(request, "id"));
    let texts = get(request, "spec")
        .as_string()
        .zip(get(request, "scenario").as_string())
        .ok_or_else(|| "the request has no spec or no scenario".to_string());
    let t0 = now_ms();
    match texts.and_then(|(spec, s)| evaluate_texts(&spec, &s)) {
        Ok(e) => {
            let ms = now_ms() - t0;
            let text = serde_json::to_string(&e).unwrap_or_default();
            set(&reply, "evaluation", &text.into());
            set(&reply, "eval_ms", &ms.into());
        }
        Err(e) => set(&reply, "error", &e.into()),
    }
    reply
}

/// Read an evaluation reply: its id and the evaluation or why there is none.
pub fn read_evaluation(data: &JsValue) -> Option<(u32, Result<Evaluation, String>)> {
    let id = get(data, "id").as_f64()? as u32;
    if let Some(e) = get(data, "error").as_string() {
        return Some((id, Err(e)));
    }
    let text = get(data, "evaluation").as_string().unwrap_or_default();
    let e = serde_json::from_str(&text)
        .map_err(|e| format!("the tuning worker sent a bad evaluation: {e}"));
    Some((id, e))
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use xytune_core::presets;
    use xytune_core::tune::{FreeParam, Scale};

    #[test]
    fn texts_evaluate_to_the_same_bits_as_the_core_and_the_evaluation_round_trips() {
        let mut base = presets::reproduction();
        base.duration = 0.2;
        let spec = TuneSpec::new(
            base.clone(),
            vec![FreeParam::bounded(
                "gains.cmac.c1",
                Scale::Log,
                30.0,
                3000.0,
            )],
        );
        let mut candidate = base;
        candidate.gains.cmac.c1 = 123.456_789_012_345_67;
        let spec_text = serde_json::to_string(&spec).unwrap();
        let text = serde_json::to_string(&candidate).unwrap();
        let e = evaluate_texts(&spec_text, &text).unwrap();
        assert_eq!(e, evaluate(&spec, &candidate));
        assert!(e.failure.is_none(), "{e:?}");
        let back: Evaluation = serde_json::from_str(&serde_json::to_string(&e).unwrap()).unwrap();
        assert_eq!(back, e);
        assert_eq!(back.objective.to_bits(), e.objective.to_bits());
        // The parsed spec is kept, and a new one replaces it.
        let again = evaluate_texts(&spec_text, &text).unwrap();
        assert_eq!(again, e);
        let mut other = spec.clone();
        other.objective.index = xytune_core::tune::Index::ContourMax;
        let max = evaluate_texts(&serde_json::to_string(&other).unwrap(), &text).unwrap();
        assert_eq!(max, evaluate(&other, &candidate));
        assert_ne!(max.objective, e.objective);
    }

    #[test]
    fn an_invalid_candidate_is_a_penalty_and_a_bad_request_an_error() {
        let spec = TuneSpec::new(
            presets::reproduction(),
            vec![FreeParam::new("gains.cmac.c1", Scale::Linear)],
        );
        let spec_text = serde_json::to_string(&spec).unwrap();
        let mut bad = spec.base.clone();
        bad.gains.cmac.c1 = -1.0;
        let e = evaluate_texts(&spec_text, &serde_json::to_string(&bad).unwrap()).unwrap();
        assert!(e.failure.is_some());
        let err = evaluate_texts("{", "{}").unwrap_err();
        assert!(err.starts_with("tune spec:"), "{err}");
        let err = evaluate_texts(&spec_text, "[]").unwrap_err();
        assert!(err.starts_with("candidate scenario:"), "{err}");
    }
}
