//! Shared by the command-line tests: run the `xytune` binary as a user would, and a scratch
//! directory per test process.

#![allow(dead_code, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

/// Run `xytune args…`: its exit code (−1 if killed), stdout and stderr.
pub fn xytune(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_xytune"))
        .args(args)
        .output()
        .expect("run xytune");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `name` in this test process's scratch directory.
pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xytune-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir.join(name)
}
