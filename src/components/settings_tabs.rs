//! The settings tabs: controller, plant, disturbance, run, tune (WAI-ARIA tabs pattern: arrow
//! keys move between tabs).

use leptos::prelude::*;

use crate::components::controller_panel::ControllerPanel;
use crate::components::disturbance_panel::DisturbancePanel;
use crate::components::keyboard::SettingsTab;
use crate::components::plant_panel::PlantPanel;
use crate::components::run_panel::RunPanel;
use crate::components::tune_panel::TunePanel;

const TABS: [(&str, &str); 5] = [
    ("controller", "Controller"),
    ("plant", "Plant"),
    ("disturbance", "Disturbance"),
    ("run", "Run"),
    ("tune", "Tune"),
];

fn focus_tab(i: usize) {
    if let Some(el) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(&format!("tab-{}", TABS[i].0)))
    {
        use wasm_bindgen::JsCast as _;
        if let Ok(el) = el.dyn_into::<web_sys::HtmlElement>() {
            let _ = el.focus();
        }
    }
}

/// The tabs card.
#[component]
pub fn SettingsTabs() -> impl IntoView {
    // Shared with the skip links when the page provides it.
    let tab = use_context::<SettingsTab>().map_or_else(|| RwSignal::new(0usize), |t| t.0);
    let on_key = move |ev: leptos::ev::KeyboardEvent| {
        let n = TABS.len();
        let next = match ev.key().as_str() {
            "ArrowRight" => (tab.get_untracked() + 1) % n,
            "ArrowLeft" => (tab.get_untracked() + n - 1) % n,
            "Home" => 0,
            "End" => n - 1,
            _ => return,
        };
        ev.prevent_default();
        tab.set(next);
        focus_tab(next);
    };
    view! {
        <section class="card settings" aria-labelledby="settings-title">
            // The page's first section: its heading keeps the outline in order (h1, h2, h3).
            <h2 id="settings-title" class="visually-hidden">"Settings"</h2>
            <div class="tabs" role="tablist" aria-label="Settings" on:keydown=on_key>
                {TABS
                    .iter()
                    .enumerate()
                    .map(|(i, (id, label))| {
                        view! {
                            <button
                                type="button"
                                role="tab"
                                id=format!("tab-{id}")
                                data-testid=format!("tab-{id}")
                                aria-controls=format!("panel-{id}")
                                aria-selected=move || (tab.get() == i).to_string()
                                tabindex=move || if tab.get() == i { "0" } else { "-1" }
                                on:click=move |_| tab.set(i)
                            >
                                {*label}
                            </button>
                        }
                    })
                    .collect_view()}
            </div>
            <div role="tabpanel" id="panel-controller" aria-labelledby="tab-controller" hidden=move || tab.get() != 0>
                <ControllerPanel />
            </div>
            <div role="tabpanel" id="panel-plant" aria-labelledby="tab-plant" hidden=move || tab.get() != 1>
                <PlantPanel />
            </div>
            <div role="tabpanel" id="panel-disturbance" aria-labelledby="tab-disturbance" hidden=move || tab.get() != 2>
                <DisturbancePanel />
            </div>
            <div role="tabpanel" id="panel-run" aria-labelledby="tab-run" hidden=move || tab.get() != 3>
                <RunPanel />
            </div>
            <div role="tabpanel" id="panel-tune" aria-labelledby="tab-tune" hidden=move || tab.get() != 4>
                <TunePanel />
            </div>
        </section>
    }
}
