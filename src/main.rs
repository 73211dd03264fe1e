//! Entry point of the browser app: mount the dashboard on <body>. The simulation worker
//! loads this same module; it has no window, and `xytune_worker_main` starts it instead.
fn main() {
    console_error_panic_hook::set_once();
    if web_sys::window().is_none() {
        return;
    }
    leptos::mount::mount_to_body(xytune_web::App);
    xytune_web::app::remove_boot_message();
}
