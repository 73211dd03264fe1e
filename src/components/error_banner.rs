//! The error banner (what went wrong and what the page did about it) and the polite status
//! line under it.

use std::time::Duration;

use leptos::prelude::*;

use crate::notice::NoticeKind;
use crate::state::AppState;
use crate::{io, storage};

fn kind_id(k: NoticeKind) -> &'static str {
    match k {
        NoticeKind::Link => "link",
        NoticeKind::Edit => "edit",
        NoticeKind::Import => "import",
        NoticeKind::Storage => "storage",
    }
}

/// Offer the text under `key` of `localStorage` as a download.
fn export_kept(st: AppState, key: &str) {
    let Some(text) = storage::load_key(key) else {
        st.say(format!("Nothing is stored under “{key}” any more."));
        return;
    };
    let name = format!("{key}.txt");
    match io::download_text(&name, "text/plain", &text) {
        Ok(()) => st.say(format!("“{key}” exported as {name}.")),
        Err(e) => st.say(format!("“{key}” could not be exported: {e}")),
    }
}

/// The banner; absent when there is nothing to report. Escape closes it (unless a field
/// takes the Escape first, to put its value back).
#[component]
pub fn ErrorBanner() -> impl IntoView {
    let st = expect_context::<AppState>();
    let escape = window_event_listener(leptos::ev::keydown, move |ev| {
        if ev.key() == "Escape" && st.messages.notice.get_untracked().is_some() {
            st.messages.notice.set(None);
        }
    });
    on_cleanup(move || escape.remove());
    view! {
        <div class="banner-slot">
            {move || {
                st.messages.notice
                    .get()
                    .map(|n| {
                        view! {
                            <div
                                class="error-banner"
                                role="alert"
                                data-testid="error-banner"
                                data-kind=kind_id(n.kind)
                            >
                                <span class="banner-icon" aria-hidden="true">"!"</span>
                                <p class="banner-text">{n.text}</p>
                                {n.kept_as.map(|key| {
                                    view! {
                                        <button
                                            type="button"
                                            class="banner-action"
                                            data-testid="export-kept"
                                            on:click=move |_| export_kept(st, &key)
                                        >
                                            "Export it as text"
                                        </button>
                                    }
                                })}
                                <button
                                    type="button"
                                    class="ghost banner-close"
                                    data-testid="dismiss-error"
                                    aria-label="Dismiss the message (Escape)"
                                    on:click=move |_| st.messages.notice.set(None)
                                >
                                    "✕"
                                </button>
                            </div>
                        }
                    })
            }}
        </div>
    }
}

/// Transient, non-error messages ("link copied", "undone").
#[component]
pub fn StatusLine() -> impl IntoView {
    let st = expect_context::<AppState>();
    let generation = StoredValue::new(0u64);
    Effect::new(move |_| {
        if st.messages.status.get().is_some() {
            let g = generation.get_value().wrapping_add(1);
            generation.set_value(g);
            set_timeout(
                move || {
                    if generation.try_get_value() == Some(g) {
                        st.messages.status.try_set(None);
                    }
                },
                Duration::from_secs(6),
            );
        }
    });
    view! {
        <div class="status-line" role="status" aria-live="polite" data-testid="status">
            {move || st.messages.status.get()}
        </div>
    }
}
