//! The scenario the page opens with: a shared link, else the saved scenario, else the
//! default; a rejected link or saved scenario is explained in the banner. A saved
//! scenario that cannot be read is never dropped: it is moved aside to a key of its own
//! (never overwriting another) and the banner names that key and offers it for export.

use xytune_core::presets;
use xytune_core::scenario::Scenario;

use crate::notice::{Notice, NoticeKind};
use crate::scenario_parse;
use crate::storage::{self, KeptAside, STORAGE_KEY};
use crate::url;

/// The scenario the page opens with and what to tell the user about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Startup {
    /// The scenario to show.
    pub scenario: Scenario,
    /// A message for the banner, if a link or the saved state was rejected.
    pub notice: Option<Notice>,
}

/// The scenario of a first visit and of "reset": the reproduction preset.
pub fn default_scenario() -> Scenario {
    presets::reproduction()
}

/// Decide the opening scenario: a valid link wins, then the saved scenario, then the
/// default. A rejected link or saved scenario is explained, naming the problem; an
/// unreadable saved scenario is handed to `keep_aside`, and the message says where it is.
pub fn resolve_startup(
    link_token: Option<&str>,
    stored_json: Option<&str>,
    keep_aside: impl FnOnce(&str) -> KeptAside,
) -> Startup {
    let (fallback, fallback_name, stored_err) =
        match stored_json.map(|j| (j, scenario_parse::parse_scenario(j))) {
            Some((_, Ok(s))) => (s, "your last saved scenario", None),
            Some((j, Err(e))) => (default_scenario(), "the default scenario", Some((j, e))),
            None => (default_scenario(), "the default scenario", None),
        };
    let aside = stored_err.map(|(json, e)| {
        let kept = keep_aside(json);
        let size = if json.len() >= 10_000 {
            format!(" ({} characters)", json.len())
        } else {
            String::new()
        };
        let (text, key) = match kept {
            KeptAside::Moved(key) => (
                format!(
                    "The saved scenario{size} could not be read: {e}. It is kept, unchanged, under the key “{key}” of this site's storage (nothing overwrites it); “Export it as text” downloads it."
                ),
                key,
            ),
            KeptAside::Stayed(why) => (
                format!(
                    "The saved scenario{size} could not be read: {e}. It could not be moved aside ({why}), so it stays under the key “{STORAGE_KEY}” and this page will not save over it; “Export it as text” downloads it."
                ),
                STORAGE_KEY.to_string(),
            ),
        };
        (text, key)
    });
    let (scenario, link_text) = match link_token {
        Some(tok) => match scenario_parse::parse_scenario(tok) {
            Ok(scenario) => (scenario, None),
            Err(e) => (
                fallback,
                Some(format!(
                    "The shared link could not be opened: {e}. Showing {fallback_name} instead."
                )),
            ),
        },
        None => (fallback, None),
    };
    let notice = match (link_text, aside) {
        (None, None) => None,
        (Some(t), None) => Some(Notice::new(NoticeKind::Link, t)),
        (link, Some((t, key))) => {
            let shown = if link_token.is_some() && link.is_none() {
                "Showing the shared link."
            } else {
                "Showing the default scenario."
            };
            let text = match link {
                Some(l) => format!("{l} {t}"),
                None => format!("{t} {shown}"),
            };
            Some(Notice {
                kind: NoticeKind::Storage,
                text,
                kept_as: Some(key),
            })
        }
    };
    Startup { scenario, notice }
}

/// The opening scenario of this page: the URL fragment, else `localStorage`, else default.
pub fn startup_from_environment() -> Startup {
    let token = url::token_from_fragment(&url::current_fragment());
    let stored = storage::load_key(STORAGE_KEY);
    resolve_startup(token.as_deref(), stored.as_deref(), storage::keep_aside)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::storage::aside_key;
    use std::cell::RefCell;
    use std::collections::BTreeMap;

    /// A stand-in for `localStorage`: moves the text aside as the page does.
    struct Store(RefCell<BTreeMap<String, String>>);

    impl Store {
        fn with(pairs: &[(&str, &str)]) -> Store {
            Store(RefCell::new(
                pairs
                    .iter()
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect(),
            ))
        }
        fn keep_aside(&self, text: &str) -> KeptAside {
            let key = aside_key(|k| self.0.borrow().contains_key(k));
            let mut m = self.0.borrow_mut();
            m.remove(STORAGE_KEY);
            m.insert(key.clone(), text.to_string());
            KeptAside::Moved(key)
        }
        fn open(&self, link: Option<&str>) -> Startup {
            let stored = self.0.borrow().get(STORAGE_KEY).cloned();
            resolve_startup(link, stored.as_deref(), |t| self.keep_aside(t))
        }
    }

    fn nan_json() -> String {
        let good = default_scenario().to_json();
        let v: serde_json::Value = serde_json::from_str(&good).unwrap();
        let mut v = v;
        v["gains"]["cmac"]["c1"] = serde_json::Value::Null;
        v.to_string()
    }

    #[test]
    fn unreadable_saved_scenarios_are_kept_aside_and_named() {
        let oversized = "x".repeat(4 << 20);
        let nan = nan_json();
        for (what, text, reason) in [
            ("garbage", "hello world", "unknown token version"),
            ("NaN in a field", nan.as_str(), "gains.cmac.c1"),
            ("oversized", oversized.as_str(), "longer than"),
        ] {
            let store = Store::with(&[(STORAGE_KEY, text)]);
            let s = store.open(None);
            assert_eq!(s.scenario, default_scenario(), "{what}");
            let n = s.notice.expect(what);
            assert_eq!(n.kind, NoticeKind::Storage);
            let key = format!("{STORAGE_KEY}.unreadable");
            assert_eq!(n.kept_as.as_deref(), Some(key.as_str()), "{what}");
            assert!(n.text.contains(&key), "{what}: {}", n.text);
            assert!(n.text.contains(reason), "{what}: {}", n.text);
            assert_eq!(
                store.0.borrow().get(&key).map(String::as_str),
                Some(text),
                "{what}"
            );
            assert!(!store.0.borrow().contains_key(STORAGE_KEY), "{what}");
        }
    }

    #[test]
    fn an_earlier_unreadable_scenario_is_never_overwritten() {
        let first = format!("{STORAGE_KEY}.unreadable");
        let second = format!("{STORAGE_KEY}.unreadable.2");
        let store = Store::with(&[
            (STORAGE_KEY, "garbage two"),
            (first.as_str(), "garbage one"),
        ]);
        let n = store.open(None).notice.unwrap();
        assert_eq!(n.kept_as.as_deref(), Some(second.as_str()));
        let m = store.0.borrow();
        assert_eq!(m.get(&first).unwrap(), "garbage one");
        assert_eq!(m.get(&second).unwrap(), "garbage two");
        assert_eq!(
            aside_key(|k| k == first || k == second),
            format!("{STORAGE_KEY}.unreadable.3")
        );
    }

    #[test]
    fn links_and_readable_scenarios() {
        let good = default_scenario().with_contour(xytune_core::nurbs::ContourPreset::Star);
        let store = Store::with(&[(STORAGE_KEY, &good.to_json())]);
        let s = store.open(None);
        assert_eq!((s.scenario, s.notice), (good.clone(), None));
        // A bad link falls back to the saved scenario.
        let s = store.open(Some("xy1.@@"));
        assert_eq!(s.scenario, good);
        assert_eq!(s.notice.unwrap().kind, NoticeKind::Link);
        // A good link with an unreadable saved scenario: the link, and the aside named.
        let store = Store::with(&[(STORAGE_KEY, "garbage")]);
        let s = store.open(Some(&good.to_token()));
        assert_eq!(s.scenario, good);
        let n = s.notice.unwrap();
        assert!(
            n.kept_as.is_some() && n.text.contains("Showing the shared link"),
            "{}",
            n.text
        );
        // Moving aside failed: it stays, and the message says so.
        let s = resolve_startup(None, Some("garbage"), |_| KeptAside::Stayed("quota".into()));
        let n = s.notice.unwrap();
        assert_eq!(n.kept_as.as_deref(), Some(STORAGE_KEY));
        assert!(n.text.contains("quota") && n.text.contains("will not save over it"));
    }
}
