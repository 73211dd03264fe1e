//! The scenario the page opens with: a shared link, else the saved scenario, else the
//! default; a rejected link or saved scenario is explained in the banner.

use xytune_core::presets;
use xytune_core::scenario::Scenario;

use crate::notice::{Notice, NoticeKind};
use crate::scenario_parse;
use crate::storage::{load_key, STORAGE_KEY};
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
/// default. A rejected link or saved scenario is explained, naming the problem.
pub fn resolve_startup(link_token: Option<&str>, stored_json: Option<&str>) -> Startup {
    let (fallback, fallback_name, stored_err) =
        match stored_json.map(scenario_parse::parse_scenario) {
            Some(Ok(s)) => (s, "your last saved scenario", None),
            Some(Err(e)) => (default_scenario(), "the default scenario", Some(e)),
            None => (default_scenario(), "the default scenario", None),
        };
    match link_token {
        Some(tok) => match scenario_parse::parse_scenario(tok) {
            Ok(scenario) => Startup {
                scenario,
                notice: None,
            },
            Err(e) => Startup {
                scenario: fallback,
                notice: Some(Notice {
                    kind: NoticeKind::Link,
                    text: format!(
                        "The shared link could not be opened: {e}. Showing {fallback_name} instead."
                    ),
                }),
            },
        },
        None => Startup {
            scenario: fallback,
            notice: stored_err.map(|e| Notice {
                kind: NoticeKind::Storage,
                text: format!(
                    "The saved scenario could not be restored: {e}. Showing the default scenario."
                ),
            }),
        },
    }
}

/// The opening scenario of this page: the URL fragment, else `localStorage`, else default.
pub fn startup_from_environment() -> Startup {
    let token = url::token_from_fragment(&url::current_fragment());
    let stored = load_key(STORAGE_KEY);
    resolve_startup(token.as_deref(), stored.as_deref())
}
