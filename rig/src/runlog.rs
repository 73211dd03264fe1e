//! Run logs: each run writes its scenario token, its trace (the CSV columns of
//! `xytune sim --csv`), its events and a summary into a directory of its own. Every file is
//! written to a temporary name, synced and renamed, so a crash never leaves a half-written
//! file under its real name.

use std::fs;
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::time::{SystemTime, UNIX_EPOCH};

use xytune_core::sim::Trace;

use crate::stage_run::{LogItem, RunEvent};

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

/// A run's log directory, made (with its `scenario.token`) before the run starts, so a path
/// that cannot be written is found before anything moves. While the run goes, a thread
/// streams its rows and events into `trace.partial.csv` and `events.partial.csv`
/// ([`RunLog::stream`]), so a killed run leaves what it had; [`RunLog::finish`] writes the
/// final files atomically and removes the partial ones.
#[derive(Debug)]
pub struct RunLog {
    dir: PathBuf,
}

/// The writing side of a [`RunLog`]'s stream: a bounded channel and the thread that drains
/// it.
#[derive(Debug)]
pub struct LogStream {
    tx: Option<SyncSender<LogItem>>,
    thread: Option<std::thread::JoinHandle<io::Result<u64>>>,
}

/// Items the stream holds before the run's sends start to drop (a few seconds at 1 kHz).
pub const STREAM_CAPACITY: usize = 8192;

impl RunLog {
    /// A new run directory under `root` holding `scenario.token`.
    pub fn create(root: &Path, token: &str) -> io::Result<RunLog> {
        let dir = create_run_dir(root)?;
        write_atomic(&dir.join("scenario.token"), format!("{token}\n").as_bytes())?;
        Ok(RunLog { dir })
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Start streaming: the sender goes into the run's options, the rows and events it
    /// receives are appended to the partial files (flushed every 100 rows and at each
    /// event).
    pub fn stream(&self) -> io::Result<LogStream> {
        let mut rows = csv::Writer::from_path(self.dir.join("trace.partial.csv"))?;
        rows.write_record(Trace::COLUMNS)?;
        rows.flush()?;
        let mut events = csv::Writer::from_path(self.dir.join("events.partial.csv"))?;
        events.write_record(["cycle", "t", "kind", "detail"])?;
        events.flush()?;
        let (tx, rx) = sync_channel::<LogItem>(STREAM_CAPACITY);
        let thread = std::thread::Builder::new()
            .name("xytune-log".into())
            .spawn(move || -> io::Result<u64> {
                let mut n = 0u64;
                for item in rx {
                    match item {
                        LogItem::Row(r) => {
                            rows.write_record(r.iter().map(|v| format!("{v:e}")))?;
                            n += 1;
                            if n.is_multiple_of(100) {
                                rows.flush()?;
                            }
                        }
                        LogItem::Event(e) => {
                            events.write_record([
                                e.cycle.to_string(),
                                format!("{:e}", e.t),
                                e.kind.to_string(),
                                e.detail,
                            ])?;
                            events.flush()?;
                            rows.flush()?;
                        }
                    }
                }
                rows.flush()?;
                events.flush()?;
                Ok(n)
            })?;
        Ok(LogStream {
            tx: Some(tx),
            thread: Some(thread),
        })
    }

    /// Write the final `trace.csv`, `events.csv` and `summary.json` atomically, then remove
    /// the partial files.
    pub fn finish(&self, trace: &Trace, events: &[RunEvent], summary_json: &str) -> io::Result<()> {
        write_atomic(&self.dir.join("trace.csv"), &trace_csv(trace)?)?;
        write_atomic(&self.dir.join("events.csv"), &events_csv(events)?)?;
        write_atomic(&self.dir.join("summary.json"), summary_json.as_bytes())?;
        for partial in ["trace.partial.csv", "events.partial.csv"] {
            match fs::remove_file(self.dir.join(partial)) {
                Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
                _ => {}
            }
        }
        Ok(())
    }
}

impl LogStream {
    /// The sender for the run's options (clones share the one channel).
    pub fn sender(&self) -> Option<SyncSender<LogItem>> {
        self.tx.clone()
    }

    /// Close the stream once every sender is dropped: the rows written, or why not.
    pub fn close(mut self) -> io::Result<u64> {
        drop(self.tx.take());
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(io::Error::other("the log thread panicked")),
            None => Ok(0),
        }
    }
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
