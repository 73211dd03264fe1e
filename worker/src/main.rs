//! The simulation worker's entry point: answer each request the dashboard posts, with the
//! run and then its scores (see the library for the protocol), after saying it is ready.

#[cfg(target_arch = "wasm32")]
fn main() {
    use wasm_bindgen::closure::Closure;
    use wasm_bindgen::JsCast as _;
    use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

    let scope: DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
    let reply_to = scope.clone();
    let handler = Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| {
        xytune_worker::answer(&ev.data(), |msg, transfer| {
            let _ = reply_to.post_message_with_transfer(&msg, &transfer);
        });
    });
    scope.set_onmessage(Some(handler.as_ref().unchecked_ref()));
    handler.forget();
    let _ = scope.post_message(&xytune_worker::ready());
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("xytune-worker runs in a browser's Web Worker; build it with trunk (see README)");
    std::process::exit(2);
}
