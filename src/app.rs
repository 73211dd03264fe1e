//! The top-level component: builds the state from the URL fragment or `localStorage`,
//! provides it to every component and lays out the dashboard.

use leptos::prelude::*;

use crate::components::comparison_panel::ComparisonPanel;
use crate::components::contour_editor::{ContourEditor, ContourPoints};
use crate::components::error_banner::{ErrorBanner, StatusLine};
use crate::components::header::{import_file, Header};
use crate::components::keyboard::{Keyboard, SettingsTab};
use crate::components::metrics_panel::{ControllerDiagnostics, MetricsPanel};
use crate::components::plots_panel::PlotsPanel;
use crate::components::settings_tabs::SettingsTabs;
use crate::startup::{startup_from_environment, Startup};
use crate::state::AppState;

/// The dashboard, opening with the scenario of the page's URL or storage.
#[component]
pub fn App() -> impl IntoView {
    view! { <Dashboard startup=startup_from_environment() /> }
}

/// The dashboard opening with `startup`.
#[component]
pub fn Dashboard(startup: Startup) -> impl IntoView {
    let st = AppState::new(startup);
    provide_context(st);
    let tab = SettingsTab(RwSignal::new(0));
    provide_context(tab);
    st.install_effects();
    let dropping = RwSignal::new(false);

    let on_dragover = move |ev: leptos::ev::DragEvent| {
        ev.prevent_default();
        if !dropping.get_untracked() {
            dropping.set(true);
        }
    };
    let on_drop = move |ev: leptos::ev::DragEvent| {
        ev.prevent_default();
        dropping.set(false);
        if let Some(file) = ev
            .data_transfer()
            .and_then(|d| d.files())
            .and_then(|f| f.get(0))
        {
            import_file(st, file);
        }
    };

    view! {
        <div
            class="app"
            class:dropping=move || dropping.get()
            on:dragover=on_dragover
            on:dragleave=move |_| dropping.set(false)
            on:drop=on_drop
        >
            <Keyboard tab=tab />
            <Header />
            <ErrorBanner />
            <StatusLine />
            <main class="layout">
                // The settings first: the gains are a few Tab stops in. The editor column
                // scrolls on its own and the metrics strip is sticky, so the field being
                // edited, the metrics, the path and the error plot are in view together.
                <aside class="editor" aria-label="Scenario editor">
                    <SettingsTabs />
                    <ContourPoints />
                </aside>
                <div class="results" id="results">
                    <MetricsPanel />
                    <div class="workspace">
                        <ContourEditor />
                        <PlotsPanel />
                    </div>
                    <ControllerDiagnostics />
                    <ComparisonPanel />
                </div>
            </main>
            <footer class="footer">
                <span>
                    "xytune — direct fuzzy CMAC sliding-mode control of XY stages. Drop a scenario JSON or a run-log CSV anywhere on the page."
                </span>
            </footer>
            <div class="drop-hint" aria-hidden="true">"Drop a scenario JSON or a run-log CSV"</div>
        </div>
    }
}

/// Remove the "loading" placeholder of index.html once the dashboard is mounted (it stays
/// if the WebAssembly cannot start, so the page is never blank).
pub fn remove_boot_message() {
    if let Some(el) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("boot"))
    {
        el.remove();
    }
}
