//! The scenario in the URL fragment, `#s=<token>`: parsing, formatting and writing it with
//! `history.replaceState` (the fragment never reaches a server and the history is not
//! flooded).

/// Key of the scenario in the fragment.
pub const KEY: &str = "s";
/// Key of the Tune tab's robustness study, when it is not the default
/// ([`crate::robustness::RobustnessSettings::to_param`]).
pub const STUDY_KEY: &str = "r";

/// The value of entry `key` in a fragment such as `#s=xy1.abc&r=…` (with or without the
/// `#`), if any.
pub fn param_from_fragment(fragment: &str, key: &str) -> Option<String> {
    let f = fragment.strip_prefix('#').unwrap_or(fragment);
    f.split('&').find_map(|part| {
        let (k, v) = part.split_once('=')?;
        (k == key).then(|| decode_component(v))
    })
}

/// The token in a fragment such as `#s=xy1.abc` (with or without the `#`), if any.
/// Other `&`-separated entries are ignored.
pub fn token_from_fragment(fragment: &str) -> Option<String> {
    param_from_fragment(fragment, KEY)
}

/// The fragment (with `#`) that carries `token`.
pub fn fragment_for(token: &str) -> String {
    format!("#{KEY}={token}")
}

/// The fragment that carries `token` and, when given, the robustness study `study`.
pub fn fragment_with(token: &str, study: Option<&str>) -> String {
    match study {
        Some(r) => format!("#{KEY}={token}&{STUDY_KEY}={r}"),
        None => fragment_for(token),
    }
}

/// A share link: `base` (origin and path, without fragment) plus the token fragment.
pub fn share_link(base: &str, token: &str) -> String {
    link_with(base, &fragment_for(token))
}

/// `base` (its fragment dropped) with `fragment`.
pub fn link_with(base: &str, fragment: &str) -> String {
    let base = base.split('#').next().unwrap_or(base);
    format!("{base}{fragment}")
}

/// Undo percent-encoding a browser or chat client may have added (`%2E` and so on).
fn decode_component(v: &str) -> String {
    let bytes = v.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(b) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The page's current fragment (`#…`), or empty.
pub fn current_fragment() -> String {
    web_sys::window()
        .and_then(|w| w.location().hash().ok())
        .unwrap_or_default()
}

/// The page URL without its fragment.
pub fn current_base() -> String {
    web_sys::window()
        .and_then(|w| w.location().href().ok())
        .map(|h| h.split('#').next().unwrap_or_default().to_string())
        .unwrap_or_default()
}

/// Replace the fragment with `#s=<token>` without adding a history entry.
pub fn write_token(token: &str) {
    write_fragment(&fragment_for(token));
}

/// Replace the fragment with `fragment` without adding a history entry.
pub fn write_fragment(fragment: &str) {
    let Some(w) = web_sys::window() else { return };
    let Ok(history) = w.history() else { return };
    let url = link_with(&current_base(), fragment);
    if let Err(e) = history.replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(&url)) {
        leptos::logging::warn!("could not write the URL fragment: {e:?}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fragment_round_trip() {
        let f = fragment_for("xy1.AbC-_");
        assert_eq!(f, "#s=xy1.AbC-_");
        assert_eq!(token_from_fragment(&f).as_deref(), Some("xy1.AbC-_"));
        assert_eq!(
            token_from_fragment("x=1&s=xy1%2Eq").as_deref(),
            Some("xy1.q")
        );
        assert_eq!(token_from_fragment("#other"), None);
        assert_eq!(token_from_fragment(""), None);
        assert_eq!(
            share_link("http://h/p/#old", "xy1.t"),
            "http://h/p/#s=xy1.t"
        );
        let f = fragment_with("xy1.t", Some("30,30,0,12,1100"));
        assert_eq!(f, "#s=xy1.t&r=30,30,0,12,1100");
        assert_eq!(token_from_fragment(&f).as_deref(), Some("xy1.t"));
        assert_eq!(
            param_from_fragment(&f, STUDY_KEY).as_deref(),
            Some("30,30,0,12,1100")
        );
        assert_eq!(fragment_with("xy1.t", None), "#s=xy1.t");
    }
}
