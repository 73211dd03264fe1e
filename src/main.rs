//! Entry point of the browser app: mount the dashboard on <body>.
fn main() {
    console_error_panic_hook::set_once();
    leptos::mount::mount_to_body(xytune_web::App);
    xytune_web::app::remove_boot_message();
}
