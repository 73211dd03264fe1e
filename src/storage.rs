//! The browser's storage: the working scenario and the theme in `localStorage`, the undo
//! history in this tab's `sessionStorage`.

use std::sync::atomic::{AtomicBool, Ordering};
use wasm_bindgen::JsCast as _;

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

/// Where an unreadable saved scenario went: the key that now holds it, and whether it
/// could be moved there (if not it stays under [`STORAGE_KEY`], which this page then
/// leaves alone).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KeptAside {
    /// Moved to this key.
    Moved(String),
    /// Could not be moved (the reason); it stays where it was and is not overwritten.
    Stayed(String),
}

/// The key to move an unreadable saved scenario to: `xytune.scenario.v1.unreadable`, or
/// `….unreadable.2`, `….unreadable.3`, … — the first one `taken` says is free.
pub fn aside_key(taken: impl Fn(&str) -> bool) -> String {
    let base = format!("{STORAGE_KEY}.unreadable");
    (1..)
        .map(|n| {
            if n == 1 {
                base.clone()
            } else {
                format!("{base}.{n}")
            }
        })
        .find(|k| !taken(k))
        .unwrap_or(base)
}

/// Set when an unreadable saved scenario could not be moved aside and stays under
/// [`STORAGE_KEY`]: the page then does not save over it.
static KEEP_STORED: AtomicBool = AtomicBool::new(false);

/// Save the working scenario (unless an unreadable one holds the key, see [`keep_aside`]).
pub fn save_stored(s: &Scenario) {
    if !KEEP_STORED.load(Ordering::Relaxed) {
        save_key(STORAGE_KEY, &s.to_json());
    }
}

/// Move `text`, the unreadable value under [`STORAGE_KEY`], to the first free key of
/// [`aside_key`]. It is removed first (a large value may not fit twice in the quota) and
/// put back if the new key cannot take it; then this page never saves over it.
pub fn keep_aside(text: &str) -> KeptAside {
    let Some(store) = storage() else {
        KEEP_STORED.store(true, Ordering::Relaxed);
        return KeptAside::Stayed("no storage".into());
    };
    let key = aside_key(|k| store.get_item(k).ok().flatten().is_some());
    let _ = store.remove_item(STORAGE_KEY);
    match store.set_item(&key, text) {
        Ok(()) => KeptAside::Moved(key),
        Err(e) => {
            KEEP_STORED.store(true, Ordering::Relaxed);
            let why = e
                .dyn_ref::<js_sys::Error>()
                .map(|e| String::from(e.message()))
                .unwrap_or_else(|| "the storage refused it".into());
            let _ = store.set_item(STORAGE_KEY, text);
            KeptAside::Stayed(why)
        }
    }
}

/// Forget the saved scenario (not an unreadable one that could not be moved aside).
pub fn clear_stored() {
    if KEEP_STORED.load(Ordering::Relaxed) {
        return;
    }
    if let Some(s) = storage() {
        let _ = s.remove_item(STORAGE_KEY);
    }
}
