//! Light or dark: the explicit choice, else the system's preference.

use leptos::prelude::*;

/// Light or dark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Theme {
    /// Dark text on light backgrounds.
    Light,
    /// Light text on dark backgrounds.
    Dark,
}

impl Theme {
    /// The `data-theme` value.
    pub fn id(self) -> &'static str {
        match self {
            Theme::Light => "light",
            Theme::Dark => "dark",
        }
    }
}

/// The theme signals: the choice, the system's preference and the theme in effect.
#[derive(Debug, Clone, Copy)]
pub struct ThemeState {
    /// Explicit theme choice (`None` = follow the system).
    pub choice: RwSignal<Option<Theme>>,
    /// Whether the system prefers dark.
    pub system_dark: RwSignal<bool>,
    /// The theme in effect.
    pub current: Memo<Theme>,
}

impl ThemeState {
    /// Follow the system, which is taken as light until it says otherwise.
    pub(crate) fn new() -> Self {
        let choice = RwSignal::new(None);
        let system_dark = RwSignal::new(false);
        let current = Memo::new(move |_| {
            choice.get().unwrap_or(if system_dark.get() {
                Theme::Dark
            } else {
                Theme::Light
            })
        });
        ThemeState {
            choice,
            system_dark,
            current,
        }
    }
}
