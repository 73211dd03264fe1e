//! xytune-web: the Leptos dashboard that runs `xytune-core` in the browser.
//!
//! One `Scenario` signal ([`state::AppState::scenario`]) is the single source of truth; the
//! run and its metrics follow it, computed in a Web Worker ([`runner`]); editors write the
//! scenario through validation; effects push it outward (canvases, `localStorage`, the URL
//! fragment).

pub mod app;
pub mod components;
pub mod csv;
pub mod diagnose;
pub mod fields;
pub mod history;
pub mod indices;
pub mod io;
pub mod plots;
pub mod runner;
pub mod state;
pub mod url;

pub use app::{App, Dashboard};
