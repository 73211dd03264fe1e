//! Undo and redo of scenario edits.
//!
//! Every change of the working scenario is a step, except that a gesture (a drag of a
//! control point, from pointer down to up, or a double-click that adds a point and places
//! it) is one, and so is a run of changes to the same values in quick succession: a slider
//! moved, a point nudged with the same arrow key. Which numbers changed is found by
//! comparing the scenario before and after as JSON (its leaf paths: `gains.cmac.c1`,
//! `contour.points.3.0`, ...), so no editor has to say what it edits. A change of shape (a point added or removed) or of a
//! choice (a preset, the controller kind, a name) is always a step of its own, and so is a
//! replacement of the whole scenario (reset, import, link), so that undo brings back what
//! was there before.
//!
//! Pure and clock-free: the caller passes the time of each change. The stacks can be saved
//! as JSON and restored ([`History::to_json`], [`History::restore`]), so that the page can
//! keep them across a reload of its tab.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};
use serde_json::Value;
use xytune_core::scenario::Scenario;

/// Steps kept; older ones are forgotten.
pub const DEPTH: usize = 200;
/// Changes to the same values at most this far apart (ms) are one step.
pub const COALESCE_MS: f64 = 1000.0;
/// Version of the saved history's format.
const SAVED_VERSION: u32 = 1;

/// What a change touched: the numbers that changed, or something that is a step of its own.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Touched {
    /// The numbers at these leaf paths changed; nothing else did.
    Values(Vec<String>),
    /// An array changed length, a field appeared or went, a text or a choice changed:
    /// never merged with another change.
    Own,
}

/// The numeric leaves of `a` and `b` that differ, into `out`; `Err` on a change of shape,
/// or of a leaf that is not a number.
fn differences(a: &Value, b: &Value, path: &mut String, out: &mut Vec<String>) -> Result<(), ()> {
    let mut descend = |key: &str, a: &Value, b: &Value, out: &mut Vec<String>| {
        let len = path.len();
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(key);
        let r = differences(a, b, path, out);
        path.truncate(len);
        r
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            if x.len() != y.len() || x.keys().any(|k| !y.contains_key(k)) {
                return Err(());
            }
            for (k, v) in x {
                descend(k, v, &y[k], out)?;
            }
            Ok(())
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                return Err(());
            }
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                descend(&i.to_string(), v, w, out)?;
            }
            Ok(())
        }
        // A tagged enum switching variant (another controller kind, time law or switching
        // function) changes its fields: a change of shape.
        (Value::Object(_), _)
        | (_, Value::Object(_))
        | (Value::Array(_), _)
        | (_, Value::Array(_)) => Err(()),
        (Value::Number(_), Value::Number(_)) => {
            if a != b {
                out.push(path.clone());
            }
            Ok(())
        }
        _ if a == b => Ok(()),
        _ => Err(()),
    }
}

/// What changed from `a` to `b`.
fn touched(a: &Scenario, b: &Scenario) -> Touched {
    // Through the JSON text: the page has that serializer and the `Value` parser already
    // (`serde_json::to_value` would add 18 KB of wasm for the same tree).
    let value = |s: &Scenario| serde_json::from_str::<Value>(&serde_json::to_string(s).ok()?).ok();
    let (Some(x), Some(y)) = (value(a), value(b)) else {
        return Touched::Own;
    };
    let mut out = Vec::new();
    match differences(&x, &y, &mut String::new(), &mut out) {
        Ok(()) => Touched::Values(out),
        Err(()) => Touched::Own,
    }
}

/// How the scenario changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// An edit of some of its values (which ones decides whether it joins the last step).
    Edit,
    /// A replacement of the whole scenario (reset, import, link): a step of its own.
    Replacement,
}

/// The last step recorded, while later changes may still join it.
#[derive(Debug, Clone)]
struct Open {
    touched: Touched,
    at_ms: f64,
}

/// Which way through the history.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Back one step.
    Undo,
    /// Forward again.
    Redo,
}

impl Step {
    /// The past participle for a status line ("Undone", "Redone").
    pub fn done(self) -> &'static str {
        match self {
            Step::Undo => "Undone",
            Step::Redo => "Redone",
        }
    }
}

/// The undo and redo stacks.
#[derive(Debug, Clone, Default)]
pub struct History {
    /// Scenarios before each step, oldest first.
    past: VecDeque<Scenario>,
    /// Scenarios undone, the next to redo last.
    future: Vec<Scenario>,
    open: Option<Open>,
    /// A gesture is on: `Some(true)` once it has recorded its step.
    gesture: Option<bool>,
}

impl History {
    /// A gesture starts: every change until [`History::end_gesture`] is one step.
    pub fn begin_gesture(&mut self) {
        self.gesture = Some(false);
        self.open = None;
    }

    /// The gesture is over: the next change is a new step.
    pub fn end_gesture(&mut self) {
        self.gesture = None;
        self.open = None;
    }

    /// Record that the scenario went from `before` to `after` at `now_ms` by `change`.
    /// Clears what could be redone.
    pub fn record(&mut self, before: &Scenario, after: &Scenario, now_ms: f64, change: Change) {
        if before == after {
            return;
        }
        self.future.clear();
        // In a gesture, every change joins its one step: nothing to compare.
        if let Some(recorded) = self.gesture {
            if !recorded {
                self.push(before);
                self.gesture = Some(true);
            }
            return;
        }
        let touched = match change {
            Change::Edit => touched(before, after),
            Change::Replacement => Touched::Own,
        };
        let joins = self.open.as_ref().is_some_and(|o| {
            o.touched == touched
                && matches!(touched, Touched::Values(_))
                && now_ms - o.at_ms <= COALESCE_MS
                && now_ms >= o.at_ms
        });
        if !joins {
            self.push(before);
        }
        self.open = Some(Open {
            touched,
            at_ms: now_ms,
        });
    }

    fn push(&mut self, before: &Scenario) {
        self.past.push_back(before.clone());
        if self.past.len() > DEPTH {
            self.past.pop_front();
        }
    }

    /// The scenario to go back to from `current`, if any; `current` becomes redoable. A
    /// step that came back to where it started (a slider moved and put back) is skipped.
    pub fn undo(&mut self, current: &Scenario) -> Option<Scenario> {
        let prev = std::iter::from_fn(|| self.past.pop_back()).find(|p| p != current)?;
        self.future.push(current.clone());
        self.open = None;
        Some(prev)
    }

    /// The scenario undone last, if any; `current` becomes undoable again.
    pub fn redo(&mut self, current: &Scenario) -> Option<Scenario> {
        let next = std::iter::from_fn(|| self.future.pop()).find(|n| n != current)?;
        self.push(current);
        self.open = None;
        Some(next)
    }

    /// [`History::undo`] or [`History::redo`].
    pub fn step(&mut self, step: Step, current: &Scenario) -> Option<Scenario> {
        match step {
            Step::Undo => self.undo(current),
            Step::Redo => self.redo(current),
        }
    }

    /// Whether there is a step to take that way.
    pub fn can(&self, step: Step) -> bool {
        match step {
            Step::Undo => self.can_undo(),
            Step::Redo => self.can_redo(),
        }
    }

    /// Whether there is a step to undo.
    pub fn can_undo(&self) -> bool {
        !self.past.is_empty()
    }

    /// Whether there is a step to redo.
    pub fn can_redo(&self) -> bool {
        !self.future.is_empty()
    }

    /// Steps that can be undone.
    pub fn depth(&self) -> usize {
        self.past.len()
    }

    /// The stacks as JSON, together with `present`, the scenario they lead to (the working
    /// one), which [`History::restore`] checks. Each scenario is kept as its own JSON text,
    /// which [`Scenario::from_json`] reads back with its validation. A step still open (a
    /// slider being moved) is closed: after a restore, the next change is a step of its own.
    pub fn to_json(&self, present: &Scenario) -> String {
        let saved = Saved {
            version: SAVED_VERSION,
            present: present.to_json(),
            past: self.past.iter().map(Scenario::to_json).collect(),
            future: self.future.iter().map(Scenario::to_json).collect(),
        };
        // Strings and a number: cannot fail.
        serde_json::to_string(&saved).unwrap_or_default()
    }

    /// The history saved by [`History::to_json`]: `Ok(None)` if it led to another scenario
    /// than `present` (the page opened a link, say), and an error naming what is wrong if
    /// it is not a saved history, holds more than [`DEPTH`] steps either way, or holds a
    /// scenario that does not validate.
    pub fn restore(text: &str, present: &Scenario) -> Result<Option<History>, String> {
        let saved: Saved =
            serde_json::from_str(text).map_err(|e| format!("not a saved history ({e})"))?;
        if saved.version != SAVED_VERSION {
            return Err(format!(
                "its format version {} is not {SAVED_VERSION}",
                saved.version
            ));
        }
        if saved.present != present.to_json() {
            return Ok(None);
        }
        // Each stack read back with the scenario loader's validation, its steps counted from
        // the present outwards, as the user would step.
        let read = |what: &str, steps: &[String]| -> Result<Vec<Scenario>, String> {
            if steps.len() > DEPTH {
                return Err(format!("{} {what} steps, more than {DEPTH}", steps.len()));
            }
            let n = steps.len();
            steps
                .iter()
                .enumerate()
                .map(|(k, text)| {
                    Scenario::from_json(text).map_err(|e| format!("{what} step {}: {e}", n - k))
                })
                .collect()
        };
        let past = read("undo", &saved.past)?;
        let future = read("redo", &saved.future)?;
        Ok(Some(History {
            past: past.into(),
            future,
            open: None,
            gesture: None,
        }))
    }
}

/// A history as [`History::to_json`] writes it: each scenario as its JSON text.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saved {
    version: u32,
    present: String,
    past: Vec<String>,
    future: Vec<String>,
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use xytune_core::presets;

    fn with_c1(s: &Scenario, c1: f64) -> Scenario {
        let mut s = s.clone();
        s.gains.cmac.c1 = c1;
        s
    }

    #[test]
    fn quick_changes_to_one_value_are_one_step_others_are_not() {
        let s0 = presets::reproduction();
        let mut h = History::default();
        // A slider moved: three changes of c1 within a second of each other.
        let (s1, s2, s3) = (
            with_c1(&s0, 310.0),
            with_c1(&s0, 320.0),
            with_c1(&s0, 330.0),
        );
        h.record(&s0, &s1, 0.0, Change::Edit);
        h.record(&s1, &s2, 400.0, Change::Edit);
        h.record(&s2, &s3, 1300.0, Change::Edit);
        assert_eq!(h.depth(), 1);
        // Another value at once: a step of its own.
        let mut s4 = s3.clone();
        s4.gains.cmac.eta = 50.0;
        h.record(&s3, &s4, 1400.0, Change::Edit);
        assert_eq!(h.depth(), 2);
        // The same value again after a pause: another step.
        let s5 = with_c1(&s4, 340.0);
        h.record(&s4, &s5, 1500.0, Change::Edit);
        let s6 = with_c1(&s5, 350.0);
        h.record(&s5, &s6, 2600.0, Change::Edit);
        assert_eq!(h.depth(), 4);
        assert_eq!(h.undo(&s6), Some(s5.clone()));
        assert_eq!(h.undo(&s5), Some(s4.clone()));
        assert_eq!(h.undo(&s4), Some(s3.clone()));
        assert_eq!(
            h.undo(&s3),
            Some(s0.clone()),
            "the slider's moves undo at once"
        );
        assert_eq!(h.undo(&s0), None);
    }

    #[test]
    fn a_drag_is_one_step_an_added_point_and_a_preset_are_their_own() {
        let s0 = presets::reproduction();
        let mut h = History::default();
        let mut prev = s0.clone();
        h.begin_gesture();
        // Sideways, then both ways, then up, with a pause: one gesture, one step.
        for k in 1..=30 {
            let mut next = prev.clone();
            if k % 3 != 0 {
                next.contour.points[3][0] += 1e-4;
            }
            if k > 10 {
                next.contour.points[3][1] -= 1e-4;
            }
            let t = 50.0 * k as f64 + if k > 20 { 3000.0 } else { 0.0 };
            h.record(&prev, &next, t, Change::Edit);
            prev = next;
        }
        h.end_gesture();
        assert_eq!(h.depth(), 1, "a drag of one point");
        // The next change of that point, at once, is a step of its own.
        let mut nudged = prev.clone();
        nudged.contour.points[3][0] += 1e-4;
        h.record(&prev, &nudged, 4600.0, Change::Edit);
        assert_eq!(h.depth(), 2);
        assert_eq!(h.undo(&nudged), Some(prev.clone()));
        assert_eq!(h.redo(&prev), Some(nudged.clone()));
        let prev = nudged;
        let mut more = prev.clone();
        more.contour.points.push([0.0, 0.0]);
        more.contour.weights.push(1.0);
        h.record(&prev, &more, 5100.0, Change::Edit);
        let mut again = more.clone();
        again.contour.points.push([0.0, 0.0]);
        again.contour.weights.push(1.0);
        h.record(&more, &again, 5150.0, Change::Edit);
        assert_eq!(h.depth(), 4, "each change of shape is a step");
        let star = presets::robustness();
        h.record(&again, &star, 5200.0, Change::Replacement);
        let star2 = with_c1(&star, 1.0);
        h.record(&star, &star2, 5210.0, Change::Edit);
        assert_eq!(
            h.depth(),
            6,
            "a replacement is a step, and nothing joins it"
        );
        assert_eq!(h.undo(&star2), Some(star.clone()));
        assert_eq!(h.undo(&star), Some(again.clone()));
    }

    #[test]
    fn redo_replays_undone_steps_until_a_new_edit() {
        let s0 = presets::reproduction();
        let (s1, s2) = (with_c1(&s0, 1.0), with_c1(&s0, 2.0));
        let mut h = History::default();
        h.record(&s0, &s1, 0.0, Change::Edit);
        h.record(&s1, &s2, 5000.0, Change::Edit);
        assert!(!h.can_redo());
        assert_eq!(h.undo(&s2), Some(s1.clone()));
        assert_eq!(h.undo(&s1), Some(s0.clone()));
        assert!(h.can_redo() && !h.can_undo());
        assert_eq!(h.redo(&s0), Some(s1.clone()));
        assert!(h.can_undo());
        // An undo ends the open step: the next change of c1 does not join the old one.
        let s3 = with_c1(&s1, 3.0);
        h.record(&s1, &s3, 5100.0, Change::Edit);
        assert!(!h.can_redo(), "a new edit drops what could be redone");
        assert_eq!(h.undo(&s3), Some(s1.clone()));
        assert_eq!(h.undo(&s1), Some(s0.clone()));
        // Recording no change records nothing.
        let mut h = History::default();
        h.record(&s1, &s1, 0.0, Change::Edit);
        assert!(!h.can_undo());
        // A slider moved and put back within a second is a step that changed nothing:
        // undo skips it.
        let mut h = History::default();
        h.record(&s0, &s1, 0.0, Change::Edit);
        h.record(&s1, &s2, 5000.0, Change::Edit);
        h.record(&s2, &s1, 5200.0, Change::Edit);
        assert_eq!(h.undo(&s1), Some(s0.clone()), "past the empty step");
        assert!(!h.can_undo());
    }

    #[test]
    fn the_oldest_steps_are_forgotten_beyond_the_depth() {
        let s0 = presets::reproduction();
        let mut h = History::default();
        let mut prev = s0.clone();
        for k in 0..DEPTH + 10 {
            let next = with_c1(&prev, k as f64);
            h.record(&prev, &next, 2000.0 * k as f64, Change::Edit);
            prev = next;
        }
        assert_eq!(h.depth(), DEPTH);
        let mut last = prev;
        while let Some(p) = h.undo(&last) {
            last = p;
        }
        assert_eq!(last.gains.cmac.c1, 9.0, "the first ten steps are gone");
    }

    #[test]
    fn switching_a_tagged_variant_is_a_change_of_shape() {
        let s0 = presets::reproduction();
        let mut s1 = s0.clone();
        s1.time_law = xytune_core::timelaw::TimeLaw::Paper { period: 7.0 };
        assert_eq!(
            touched(&s0, &s1),
            Touched::Values(vec!["time_law.period".into()])
        );
        let mut s2 = s0.clone();
        s2.gains.cmac.switching = xytune_core::control::Switching::Sign;
        assert_eq!(touched(&s0, &s2), Touched::Own, "boundary layer → sign");
        let mut s3 = s0.clone();
        s3.name = "another".into();
        assert_eq!(touched(&s0, &s3), Touched::Own, "a text");
        // The controller kind is a choice: two within a second are two steps.
        let pid = s0
            .clone()
            .with_controller(xytune_core::scenario::ControllerKind::PidFf);
        let smc = pid
            .clone()
            .with_controller(xytune_core::scenario::ControllerKind::Smc);
        let mut h = History::default();
        h.record(&s0, &pid, 0.0, Change::Edit);
        h.record(&pid, &smc, 100.0, Change::Edit);
        assert_eq!(h.depth(), 2);
        let mut v = with_c1(&s0, 1.0);
        v.gains.cmac.eta = 2.0;
        assert_eq!(
            touched(&s0, &v),
            Touched::Values(vec!["gains.cmac.c1".into(), "gains.cmac.eta".into()])
        );
    }

    #[test]
    fn a_saved_history_restores_the_same_steps_and_nothing_else() {
        let s0 = presets::reproduction();
        let (s1, s2, s3) = (
            with_c1(&s0, 100.0),
            presets::for_contour(xytune_core::nurbs::ContourPreset::Star),
            with_c1(&s0, 200.0),
        );
        let mut h = History::default();
        h.record(&s0, &s1, 0.0, Change::Edit);
        h.record(&s1, &s2, 5000.0, Change::Replacement);
        h.record(&s2, &s3, 9000.0, Change::Replacement);
        // One step undone: s3 is redoable, s2 the present.
        assert_eq!(h.undo(&s3), Some(s2.clone()));
        let text = h.to_json(&s2);
        let mut back = History::restore(&text, &s2)
            .expect("valid")
            .expect("the same present");
        assert_eq!((back.depth(), back.can_redo()), (2, true));
        assert_eq!(back.redo(&s2), Some(s3.clone()));
        assert_eq!(back.undo(&s3), Some(s2.clone()));
        assert_eq!(back.undo(&s2), Some(s1.clone()));
        assert_eq!(back.undo(&s1), Some(s0.clone()));
        assert_eq!(back.undo(&s0), None);
        // A history of another scenario (a link was opened) is not this page's.
        assert_eq!(History::restore(&text, &s3).map(|h| h.is_some()), Ok(false));
        // Closed on saving: a change after the restore is a step of its own.
        let mut again = History::restore(&text, &s2).unwrap().unwrap();
        again.record(&s2, &with_c1(&s2, 1.0), 9001.0, Change::Edit);
        assert_eq!((again.depth(), again.can_redo()), (3, false));
    }

    #[test]
    fn a_broken_saved_history_is_refused_with_what_is_wrong() {
        let s0 = presets::reproduction();
        let mut h = History::default();
        h.record(&s0, &with_c1(&s0, 100.0), 0.0, Change::Edit);
        h.record(
            &with_c1(&s0, 100.0),
            &with_c1(&s0, 200.0),
            5000.0,
            Change::Edit,
        );
        let present = with_c1(&s0, 200.0);
        let text = h.to_json(&present);
        let err = |t: &str| History::restore(t, &present).expect_err(t);
        assert!(err("").starts_with("not a saved history"));
        assert!(err("{\"version\":1}").starts_with("not a saved history"));
        assert!(err(&text.replacen("\"version\":1", "\"version\":9", 1)).contains("version 9"));
        // The nearest undo step (c1 = 100) made invalid: named as undo step 1.
        let mut saved: Saved = serde_json::from_str(&text).unwrap();
        assert_eq!(saved.past.len(), 2);
        saved.past[1] = with_c1(&s0, -1.0).to_json();
        let e = err(&serde_json::to_string(&saved).unwrap());
        assert!(e.starts_with("undo step 1: gains.cmac.c1"), "{e}");
        // More steps than the depth.
        let many = vec![s0.to_json(); DEPTH + 1];
        let huge = serde_json::to_string(&Saved {
            version: SAVED_VERSION,
            present: present.to_json(),
            past: many,
            future: Vec::new(),
        })
        .unwrap();
        assert!(err(&huge).contains("more than 200"), "{}", err(&huge));
    }
}
