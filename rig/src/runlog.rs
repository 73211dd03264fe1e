//! Run logs: each run writes its scenario token, its trace (the CSV columns of
//! `xytune sim --csv`), its events and a summary into a directory of its own. Every file is
//! written to a temporary name, synced and renamed, so a crash never leaves a half-written
//! file under its real name.

use std::fs;
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use xytune_core::sim::Trace;

use crate::stage_run::RunEvent;

/// Write `bytes` to `path` atomically: a hidden temporary file beside it, `fsync`, rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(".tmp");
    let tmp = path.with_file_name(tmp_name);
    {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)
}

/// The trace as CSV: a header of [`Trace::COLUMNS`], values in `{:e}` notation.
pub fn trace_csv(trace: &Trace) -> io::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(Trace::COLUMNS)?;
    let cols = trace.columns();
    let mut row = Vec::with_capacity(cols.len());
    for i in 0..trace.len() {
        row.clear();
        row.extend(cols.iter().map(|c| format!("{:e}", c[i])));
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| io::Error::other(e.to_string()))
}

/// The events as CSV: `cycle,t,kind,detail`.
pub fn events_csv(events: &[RunEvent]) -> io::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["cycle", "t", "kind", "detail"])?;
    for e in events {
        w.write_record([
            e.cycle.to_string(),
            format!("{:e}", e.t),
            e.kind.to_string(),
            e.detail.clone(),
        ])?;
    }
    w.into_inner().map_err(|e| io::Error::other(e.to_string()))
}

/// Create a fresh run directory `root/run-<unix seconds>-<pid>[-n]`.
pub fn create_run_dir(root: &Path) -> io::Result<PathBuf> {
    fs::create_dir_all(root)?;
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let base = format!("run-{secs}-{}", std::process::id());
    for n in 0..1000 {
        let name = if n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        };
        let dir = root.join(name);
        match fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        "no free run directory name",
    ))
}

/// Write a run's files into a new directory under `root`: `scenario.token`, `trace.csv`,
/// `events.csv`, `summary.json`. Returns the directory.
pub fn write_run_log(
    root: &Path,
    token: &str,
    trace: &Trace,
    events: &[RunEvent],
    summary_json: &str,
) -> io::Result<PathBuf> {
    let dir = create_run_dir(root)?;
    write_log_into(&dir, token, trace, events, summary_json)?;
    Ok(dir)
}

/// Write a run's files into the existing directory `dir` (as [`write_run_log`] does).
pub fn write_log_into(
    dir: &Path,
    token: &str,
    trace: &Trace,
    events: &[RunEvent],
    summary_json: &str,
) -> io::Result<()> {
    write_atomic(&dir.join("scenario.token"), format!("{token}\n").as_bytes())?;
    write_atomic(&dir.join("trace.csv"), &trace_csv(trace)?)?;
    write_atomic(&dir.join("events.csv"), &events_csv(events)?)?;
    write_atomic(&dir.join("summary.json"), summary_json.as_bytes())
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_leaves_no_temporary_and_replaces_whole() {
        let dir = std::env::temp_dir().join(format!("xytune-runlog-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.csv");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.csv")]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn trace_csv_parses_back() {
        let s = xytune_core::presets::reproduction()
            .with_controller(xytune_core::scenario::ControllerKind::PidFf);
        let mut s = s;
        s.duration = 0.05;
        let t = xytune_core::sim::run(&s).unwrap();
        let text = String::from_utf8(trace_csv(&t).unwrap()).unwrap();
        let back = Trace::from_csv(&text).unwrap();
        assert_eq!(back.len(), t.len());
        assert_eq!(back.x, t.x);
    }
}
