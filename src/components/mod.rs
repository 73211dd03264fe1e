//! The dashboard's components, one per file.

pub mod comparison_panel;
pub mod contour_editor;
pub mod controller_panel;
pub mod disturbance_panel;
pub mod error_banner;
pub mod fair_panel;
pub mod header;
pub mod ilc_panel;
pub mod keyboard;
pub mod metrics_panel;
pub mod plant_panel;
pub mod plot_card;
pub mod plots_panel;
pub mod point_editor;
pub mod robustness_panel;
pub mod run_panel;
pub mod settings_tabs;
pub mod time_law;
pub mod tune_panel;
