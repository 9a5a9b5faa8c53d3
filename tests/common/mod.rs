//! What the integration tests share, in one place: running the camsim binary as a user does
//! (plainly, or under a timeout for tests that must never hang), comparing numbers, arrays and
//! images ([`compare`]), and loading and rendering scenes written as TOML text ([`scenes`]).
//!
//! Each file in tests/ is its own crate and takes `mod common;`, so a helper that one crate
//! does not use is dead code there: hence the `dead_code` allowances.
#![allow(dead_code)]

pub mod compare;
pub mod scenes;

use std::io::Read;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The environment variables that select a shard of an array job (Slurm, Kubernetes
/// indexed jobs): removed from every child, so a test run inside such a job is not sharded.
const SHARD_VARIABLES: [&str; 5] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_STEP",
    "JOB_COMPLETION_INDEX",
];

/// `camsim args` as a command, not yet run: in the crate's root directory (so relative paths
/// such as `scenes/eval.toml` resolve), with no standard input and without the array-job
/// variables. A test adds its own environment or arguments before running it.
pub fn command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_camsim"));
    c.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null());
    for v in SHARD_VARIABLES {
        c.env_remove(v);
    }
    c
}

/// Runs `camsim args` (see [`command`]) to the end and returns its output.
pub fn camsim(args: &[&str]) -> Output {
    command(args).output().expect("the camsim binary runs")
}

/// Runs `camsim args` (see [`command`]) and returns (exit code, stdout, stderr) as text; the
/// exit code is -1 when a signal ended it.
pub fn camsim_text(args: &[&str]) -> (i32, String, String) {
    let out = camsim(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `camsim args` with no standard input and without the array-job variables that
/// select a shard; returns (exit code, stdout, stderr). Kills it and fails the test after
/// `timeout` (a child that blocks on a pipe or reads /dev/zero would otherwise hang the
/// suite). Output is drained on threads, so a chatty child cannot block on a full pipe.
pub fn camsim_within(args: &[&str], timeout: Duration) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_camsim"));
    for v in SHARD_VARIABLES {
        cmd.env_remove(v);
    }
    let mut child = cmd
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the camsim binary runs");
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = r.read_to_string(&mut s);
            s
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            panic!("camsim {args:?} ran past {timeout:?} (blocked or reading without end); killed");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    (status.code().unwrap_or(-1), out.join().unwrap(), err.join().unwrap())
}

/// A new empty temporary folder for a test's outputs, removed when the guard drops.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

/// A temporary path as the `&str` a command line takes.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}
