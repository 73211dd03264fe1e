//! xytune-web: the Leptos dashboard that runs `xytune-core` in the browser.
//!
//! One `Scenario` signal ([`state::AppState::scenario`]) is the single source of truth; the
//! run and its metrics follow it, computed in a Web Worker ([`worker_client`]); editors write the
//! scenario through validation; effects push it outward (canvases, `localStorage`, the URL
//! fragment).

pub mod app;
pub mod components;
pub mod csv;
pub mod fields;
pub mod history;
pub mod io;
pub mod metric_display;
pub mod plots;
pub mod scenario_parse;
pub mod state;
pub mod url;
pub mod worker_client;

pub use app::{App, Dashboard};
