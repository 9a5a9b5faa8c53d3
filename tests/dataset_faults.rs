//! Faults in and around a generated dataset: `camsim verify` on a folder where a file is a
//! named pipe, or whose manifest names a path outside the dataset; two `generate` runs of one
//! shard at once; a temporary left inside a finished frame. Every child runs under a timeout
//! and is killed if it overruns, failing the test instead of hanging the suite.

mod common;

use common::{camsim_within, s};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn camsim(args: &[&str]) -> (i32, String, String) {
    camsim_within(args, Duration::from_secs(300))
}

/// One sequence of two 32 x 24 frames at 1 spp, two boxes, one light.
const SPEC: &str = r#"[dataset]
seed = 7
sequences = 1
frames_per_sequence = 2
width = 32
height = 24
spp = 1
max_depth = 2

[objects]
count = [2, 2]

[lighting]
point_lights = [1, 1]
"#;

/// A generated dataset in a temporary folder: (the folder's guard, the dataset file, DIR).
fn generated() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("tiny.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let out = tmp.path().join("ds");
    let r = camsim(&["generate", s(&spec), "--out", s(&out), "--threads", "1", "--quiet"]);
    assert_eq!(r.0, 0, "{}{}", r.1, r.2);
    let r = camsim(&["verify", s(&out)]);
    assert_eq!(r.0, 0, "{}{}", r.1, r.2);
    (tmp, spec, out)
}

fn verify(out: &Path) -> (i32, String, String) {
    // verify reads a few hundred kilobytes: 60 s is only the margin of a loaded machine.
    camsim_within(&["verify", s(out)], Duration::from_secs(60))
}

#[test]
fn verify_reports_a_named_pipe_instead_of_blocking_on_it() {
    // Before: verify opened the pipe to hash it and blocked forever.
    let (_tmp, _, out) = generated();
    let file = out.join("sequence_000000/frame_000001/labels.json");
    std::fs::remove_file(&file).unwrap();
    assert!(Command::new("mkfifo").arg(&file).status().unwrap().success());
    let r = verify(&out);
    assert_eq!(r.0, 1, "{}{}", r.1, r.2);
    assert!(
        r.1.contains("mismatch:") && r.1.contains("frame_000001/labels.json") && r.1.contains("a named pipe"),
        "{}",
        r.1
    );
}

#[test]
fn a_manifest_path_outside_the_dataset_is_rejected_never_read() {
    let (tmp, _, out) = generated();
    // A file outside the dataset whose hash and size the tampered manifest records, so that
    // reading it would find nothing wrong: only the path check can report it.
    let outside = tmp.path().join("outside.txt");
    std::fs::write(&outside, "not part of the dataset\n").unwrap();
    let entry = camsim::dataset::manifest::hash_file(&outside).unwrap();
    let seq = out.join("sequence_000000");
    let manifest_path = seq.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&manifest_path).unwrap()).unwrap();
    let files = m["files"].as_object_mut().unwrap();
    for rel in ["../../outside.txt", "frame_000000/../../../outside.txt", s(&outside)] {
        files.insert(
            rel.to_string(),
            serde_json::json!({"sha256": entry.sha256, "size": entry.size}),
        );
    }
    std::fs::write(&manifest_path, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    // A symbolic link inside the sequence to the outside file, listed with its hash too.
    std::os::unix::fs::symlink(&outside, seq.join("frame_000000/link.txt")).unwrap();
    let files = m["files"].as_object_mut().unwrap();
    files.insert(
        "frame_000000/link.txt".into(),
        serde_json::json!({"sha256": entry.sha256, "size": entry.size}),
    );
    std::fs::write(&manifest_path, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let r = verify(&out);
    assert_eq!(r.0, 1, "{}{}", r.1, r.2);
    for rel in ["../../outside.txt", "frame_000000/../../../outside.txt"] {
        assert!(
            r.1.contains(&format!(
                "sequence_000000/{rel}: the manifest names a path outside the sequence folder: not read"
            )),
            "{rel}: {}",
            r.1
        );
    }
    assert!(
        r.1.contains(&format!("{}: the manifest names a path outside", s(&outside))),
        "{}",
        r.1
    );
    assert!(
        r.1.contains("frame_000000/link.txt: a symbolic link to") && r.1.contains("outside the dataset: not read"),
        "{}",
        r.1
    );
}

#[test]
fn a_second_run_of_a_shard_in_progress_is_refused() {
    let (_tmp, spec, out) = generated();
    // Hold the shard's lock as a running `camsim generate` does.
    let lock_path = out.join(".generate-shard-0-of-1.lock");
    let lock = std::fs::File::create(&lock_path).unwrap();
    lock.try_lock().unwrap();
    std::fs::write(&lock_path, "4242\n").unwrap();
    let r = camsim(&["generate", s(&spec), "--out", s(&out), "--resume", "--quiet"]);
    assert_eq!(r.0, 2, "{}{}", r.1, r.2);
    assert!(
        r.2.contains("another camsim generate (process 4242) is writing the dataset into"),
        "{}",
        r.2
    );
    // Another sharding of the same folder is refused too, at the sequence it shares.
    let seq_lock = out.join(".sequence_000000.lock");
    let held = std::fs::File::create(&seq_lock).unwrap();
    held.try_lock().unwrap();
    let r = camsim(&[
        "generate",
        s(&spec),
        "--out",
        s(&out),
        "--resume",
        "--quiet",
        "--shard-index",
        "0",
        "--num-shards",
        "2",
    ]);
    assert_eq!(r.0, 2, "{}{}", r.1, r.2);
    assert!(r.2.contains("is writing sequence_000000 into"), "{}", r.2);
    drop(held);
    drop(lock);
    // Released (as when the other run ends or is killed): the run goes ahead.
    let r = camsim(&["generate", s(&spec), "--out", s(&out), "--resume", "--quiet"]);
    assert_eq!(r.0, 0, "{}{}", r.1, r.2);
    assert!(
        !lock_path.exists() && !seq_lock.exists(),
        "a run removes its lock files"
    );
    assert_eq!(verify(&out).0, 0);
}

#[test]
fn resume_removes_a_temporary_left_inside_a_finished_frame() {
    // What two concurrent runs left before the lock: a temporary renamed into place with its
    // frame folder, in a sequence that is done. verify reports it; before, --resume skipped
    // the done sequence and never removed it.
    let (_tmp, spec, out) = generated();
    let stray = out.join("sequence_000000/frame_000000/.depth_mm.png.tmp-17401-10");
    std::fs::write(&stray, b"partial").unwrap();
    let r = verify(&out);
    assert_eq!(r.0, 1, "{}", r.1);
    assert!(r.1.contains(".depth_mm.png.tmp-17401-10: extra file"), "{}", r.1);
    let r = camsim(&["generate", s(&spec), "--out", s(&out), "--resume", "--quiet"]);
    assert_eq!(r.0, 0, "{}{}", r.1, r.2);
    assert!(!stray.exists(), "--resume left the temporary");
    let r = verify(&out);
    assert_eq!(r.0, 0, "{}{}", r.1, r.2);
}
