//! What `xytune run` and `xytune emulate` ask of the host process: real-time scheduling,
//! and Ctrl-C handlers.

use std::sync::atomic::{AtomicBool, AtomicU32};
use std::sync::Arc;

use xytune_rig::realtime;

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
