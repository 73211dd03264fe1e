//! What `xytune run` and `xytune emulate` ask of the host process: real-time scheduling,
//! and Ctrl-C handlers; and, for every command, the default action on a closed pipe.

use std::sync::atomic::{AtomicBool, AtomicU32};
use std::sync::Arc;

use xytune_rig::realtime;

/// Let a write to a closed pipe end the process quietly, as it does any Unix tool
/// (`xytune reproduce | head`), instead of failing the write (Rust ignores SIGPIPE, so
/// `println!` would panic on the broken pipe).
pub fn default_sigpipe() {
    #[cfg(target_os = "linux")]
    #[allow(unsafe_code)]
    // SAFETY: signal(2) with SIG_DFL installs no handler; called once, before any thread
    // is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// What `xytune run` asks of the host before a run on a real clock: SCHED_FIFO and locked
/// memory unless `off`, and CPU `cpu` when given; a warning for each part refused.
pub fn prepare_realtime(off: bool, cpu: Option<usize>) {
    if !off {
        request_realtime();
    }
    if let Some(cpu) = cpu {
        if let Err(e) = realtime::pin_to_cpu(cpu) {
            eprintln!("xytune: warning: {e}");
        }
    }
}

/// Ask for SCHED_FIFO and locked memory; print a warning for each part refused.
pub fn request_realtime() {
    let st = realtime::enable_realtime(80);
    for w in &st.warnings {
        eprintln!("xytune: warning: {w}");
    }
}

/// Ctrl-C presses, counted (first: category 1 stop, second: category 0).
pub fn operator_presses() -> Arc<AtomicU32> {
    let presses = Arc::new(AtomicU32::new(0));
    #[cfg(unix)]
    {
        let p = Arc::clone(&presses);
        if let Err(e) = ctrlc::set_handler(move || {
            p.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }) {
            eprintln!("xytune: warning: no Ctrl-C handler ({e})");
        }
    }
    presses
}

/// A flag that Ctrl-C raises.
pub fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    #[cfg(unix)]
    {
        let st = Arc::clone(&stop);
        if let Err(e) =
            ctrlc::set_handler(move || st.store(true, std::sync::atomic::Ordering::Relaxed))
        {
            eprintln!("xytune: warning: no Ctrl-C handler ({e})");
        }
    }
    stop
}
