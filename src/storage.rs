//! The browser's storage: the working scenario and the theme in `localStorage`, the undo
//! history in this tab's `sessionStorage`.

use xytune_core::scenario::Scenario;

/// `localStorage` key of the working scenario (JSON).
pub const STORAGE_KEY: &str = "xytune.scenario.v1";
/// `localStorage` key of the explicit theme choice.
pub const THEME_KEY: &str = "xytune.theme";
/// `sessionStorage` key of the undo history: saved when the page is hidden (a reload, say),
/// restored when the tab opens the page again on the same scenario.
pub const HISTORY_KEY: &str = "xytune.history.v1";

/// This page's `localStorage`, if it has one.
pub fn storage() -> Option<web_sys::Storage> {
    web_sys::window()?.local_storage().ok()?
}

/// This tab's `sessionStorage`, if it has one.
pub fn session_storage() -> Option<web_sys::Storage> {
    web_sys::window()?.session_storage().ok()?
}

/// The value saved under `key` in `localStorage`.
pub fn load_key(key: &str) -> Option<String> {
    storage()?.get_item(key).ok()?
}

/// Save `value` under `key` in `localStorage` (a failure is logged).
pub fn save_key(key: &str, value: &str) {
    if let Some(s) = storage() {
        if let Err(e) = s.set_item(key, value) {
            leptos::logging::warn!("could not save {key}: {e:?}");
        }
    }
}

/// Save the working scenario.
pub fn save_stored(s: &Scenario) {
    save_key(STORAGE_KEY, &s.to_json());
}

/// Forget the saved scenario.
pub fn clear_stored() {
    if let Some(s) = storage() {
        let _ = s.remove_item(STORAGE_KEY);
    }
}
