//! The error banner (what went wrong and what the page did about it) and the polite status
//! line under it.

use std::time::Duration;

use leptos::prelude::*;

use crate::notice::NoticeKind;
use crate::state::AppState;

fn kind_id(k: NoticeKind) -> &'static str {
    match k {
        NoticeKind::Link => "link",
        NoticeKind::Edit => "edit",
        NoticeKind::Import => "import",
        NoticeKind::Storage => "storage",
    }
}

/// The banner; absent when there is nothing to report.
#[component]
pub fn ErrorBanner() -> impl IntoView {
    let st = expect_context::<AppState>();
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
                                <button
                                    type="button"
                                    class="ghost banner-close"
                                    data-testid="dismiss-error"
                                    aria-label="Dismiss the message"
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

/// Transient, non-error messages ("link copied", "value clamped").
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
