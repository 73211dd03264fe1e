//! Browser file I/O: downloads (blob and data URLs) and reading a picked or dropped file.

use wasm_bindgen::JsCast as _;
use wasm_bindgen::JsValue;

/// Largest file accepted for import, bytes.
pub const MAX_IMPORT_BYTES: f64 = 64.0 * 1024.0 * 1024.0;

/// Offer `text` as a download named `name`.
pub fn download_text(name: &str, mime: &str, text: &str) -> Result<(), String> {
    let parts = js_sys::Array::of1(&JsValue::from_str(text));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &opts)
        .map_err(|e| format!("could not build the file: {e:?}"))?;
    let url = web_sys::Url::create_object_url_with_blob(&blob)
        .map_err(|e| format!("could not create a download URL: {e:?}"))?;
    let r = download_url(name, &url);
    let revoke = url.clone();
    leptos::prelude::set_timeout(
        move || {
            let _ = web_sys::Url::revoke_object_url(&revoke);
        },
        std::time::Duration::from_secs(30),
    );
    r
}

/// Offer the resource at `url` (blob: or data:) as a download named `name`.
pub fn download_url(name: &str, url: &str) -> Result<(), String> {
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let a: web_sys::HtmlAnchorElement = doc
        .create_element("a")
        .map_err(|e| format!("{e:?}"))?
        .dyn_into()
        .map_err(|_| "not an anchor")?;
    a.set_href(url);
    a.set_download(name);
    a.set_attribute("hidden", "")
        .map_err(|e| format!("{e:?}"))?;
    let body = doc.body().ok_or("no body")?;
    body.append_child(&a).map_err(|e| format!("{e:?}"))?;
    a.click();
    let _ = body.remove_child(&a);
    Ok(())
}

/// Read `file` as text.
pub async fn read_text(file: web_sys::File) -> Result<String, String> {
    if file.size() > MAX_IMPORT_BYTES {
        return Err(format!(
            "{} is larger than {} MiB",
            file.name(),
            MAX_IMPORT_BYTES / 1024.0 / 1024.0
        ));
    }
    let v = wasm_bindgen_futures::JsFuture::from(file.text())
        .await
        .map_err(|e| format!("could not read {}: {e:?}", file.name()))?;
    v.as_string()
        .ok_or_else(|| format!("{} is not text", file.name()))
}

/// The first file of an `<input type=file>` change event, if any; the input is cleared so
/// the same file can be picked again.
pub fn picked_file(ev: &web_sys::Event) -> Option<web_sys::File> {
    let input: web_sys::HtmlInputElement = ev.target()?.dyn_into().ok()?;
    let file = input.files()?.get(0);
    input.set_value("");
    file
}

/// Offer `canvas` as a PNG download named `xytune-<name>.png`; on failure, the message
/// for the banner.
pub fn save_png(canvas: &web_sys::HtmlCanvasElement, name: &str) -> Result<(), String> {
    let url = canvas
        .to_data_url()
        .map_err(|e| format!("PNG export failed: {e:?}."))?;
    download_url(&format!("xytune-{name}.png"), &url)
        .map_err(|e| format!("PNG export failed: {e}."))
}
