//! xytune-web: the Leptos dashboard that runs `xytune-core` in the browser.
//!
//! One `Scenario` signal ([`state::AppState::scenario`]) is the single source of truth; the
//! run and its metrics follow it, computed in a Web Worker ([`worker_client`]); editors write the
//! scenario through validation; effects push it outward (canvases, `localStorage`, the URL
//! fragment).

pub mod app;
pub mod bench_timing;
pub mod components;
pub mod contour_edits;
pub mod csv;
pub mod fair;
pub mod fair_session;
pub mod fields;
pub mod history;
pub mod io;
pub mod metric_display;
pub mod notice;
pub mod plots;
pub mod robustness;
pub mod robustness_session;
pub mod run;
pub mod run_queue;
pub mod scenario_diff;
pub mod scenario_parse;
pub mod startup;
pub mod state;
pub mod storage;
pub mod theme;
pub mod tune_pool;
pub mod tune_session;
pub mod tuning;
pub mod url;
pub mod widgets;
pub mod worker_client;

pub use app::{App, Dashboard};
