//! Messages for the error banner: what happened and where it came from.

/// Where a message of the error banner comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoticeKind {
    /// A shared link could not be opened.
    Link,
    /// An edit was refused.
    Edit,
    /// A file could not be imported.
    Import,
    /// The saved scenario could not be restored.
    Storage,
}

/// A message for the error banner.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    /// Its origin.
    pub kind: NoticeKind,
    /// What happened and what the page did about it.
    pub text: String,
    /// The `localStorage` key of text the user may want back (an unreadable saved
    /// scenario kept aside); the banner offers to export it.
    pub kept_as: Option<String>,
}

impl Notice {
    /// A message with nothing to export.
    pub fn new(kind: NoticeKind, text: String) -> Notice {
        Notice {
            kind,
            text,
            kept_as: None,
        }
    }
}
