//! Keyboard access: skip links to the settings tabs, the contour points and the results
//! (the first Tab stops of the page), and the `?` sheet of every shortcut.

use leptos::prelude::*;
use wasm_bindgen::JsCast as _;

use crate::state::in_text_field;

/// The settings tab shown (0 = Controller), shared by the tabs and the skip links.
#[derive(Debug, Clone, Copy)]
pub struct SettingsTab(pub RwSignal<usize>);

/// Focus the element with id `id`, scrolled into view.
pub fn focus_id(id: &str) {
    if let Some(el) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(id))
        .and_then(|e| e.dyn_into::<web_sys::HtmlElement>().ok())
    {
        let _ = el.focus();
    }
}

/// The shortcuts, by place: (keys, what they do).
pub const SHORTCUTS: [(&str, &[(&str, &str)]); 4] = [
    (
        "Anywhere",
        &[
            ("?", "show or hide this sheet"),
            ("Ctrl+Z / ⌘Z", "undo"),
            ("Ctrl+Shift+Z, Ctrl+Y / ⌘⇧Z", "redo"),
            ("Escape", "close this sheet or the message banner"),
            (
                "Tab",
                "the skip links first: settings, plant, contour points, results",
            ),
        ],
    ),
    (
        "Settings tabs",
        &[
            ("← →, Home, End", "move between tabs"),
            (
                "Enter in a field",
                "apply the value; Escape puts the last valid one back",
            ),
            ("← → on a slider", "step the value"),
        ],
    ),
    (
        "Contour (focus the canvas)",
        &[
            ("[ ]", "select the previous / next control point"),
            ("arrows", "move the point 0.05 cm (Shift ×10, Alt ÷10)"),
            ("+ / Delete", "insert a point after it / remove it"),
            ("i, o, 0", "zoom in, zoom out, fit"),
        ],
    ),
    (
        "Time plots (focus a plot)",
        &[
            ("+ −, 0", "zoom the time axis, reset"),
            ("← →", "move the time cursor"),
        ],
    ),
];

/// The skip links and the shortcut sheet.
#[component]
pub fn Keyboard(tab: SettingsTab) -> impl IntoView {
    let open = RwSignal::new(false);
    let keys = window_event_listener(leptos::ev::keydown, move |ev| {
        if ev.key() == "?" && !ev.ctrl_key() && !ev.meta_key() && !in_text_field(&ev) {
            ev.prevent_default();
            open.update(|o| *o = !*o);
            if open.get_untracked() {
                request_animation_frame(|| focus_id("shortcut-sheet"));
            }
        } else if ev.key() == "Escape" && open.get_untracked() {
            open.set(false);
        }
    });
    on_cleanup(move || keys.remove());
    let to_tab = move |i: usize, id: &'static str| {
        move |ev: leptos::ev::MouseEvent| {
            ev.prevent_default();
            tab.0.set(i);
            focus_id(id);
        }
    };
    view! {
        <nav class="skip-links" aria-label="Skip links">
            <a class="skip-link" href="#tab-controller" data-testid="skip-controller" on:click=to_tab(0, "tab-controller")>
                "Skip to the controller gains"
            </a>
            <a class="skip-link" href="#tab-plant" data-testid="skip-plant" on:click=to_tab(1, "tab-plant")>
                "Skip to the plant"
            </a>
            <a class="skip-link" href="#points-title" data-testid="skip-contour">
                "Skip to the contour points"
            </a>
            <a class="skip-link" href="#results" data-testid="skip-results">
                "Skip to results"
            </a>
            <button type="button" class="skip-link" data-testid="shortcuts-open" on:click=move |_| {
                open.set(true);
                request_animation_frame(|| focus_id("shortcut-sheet"));
            }>
                "Keyboard shortcuts (?)"
            </button>
        </nav>
        <div
            class="shortcut-sheet"
            id="shortcut-sheet"
            data-testid="shortcut-sheet"
            role="dialog"
            aria-modal="false"
            aria-labelledby="shortcut-title"
            tabindex="-1"
            hidden=move || !open.get()
        >
            <div class="card-head">
                <h2 id="shortcut-title">"Keyboard shortcuts"</h2>
                <button type="button" data-testid="shortcuts-close" on:click=move |_| open.set(false)>
                    "Close"
                </button>
            </div>
            {SHORTCUTS
                .iter()
                .map(|(place, keys)| {
                    view! {
                        <h3>{*place}</h3>
                        <dl>
                            {keys
                                .iter()
                                .map(|(k, what)| view! { <dt><kbd>{*k}</kbd></dt> <dd>{*what}</dd> })
                                .collect_view()}
                        </dl>
                    }
                })
                .collect_view()}
        </div>
    }
}
