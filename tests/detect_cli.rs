//! `camsim train`, `camsim crops` and `camsim hog`: nonsense flag values are usage errors
//! (exit code 2) that name the flag and the range expected, before any data is read.

use std::process::Command;

/// Runs camsim with `args`; returns (exit code, stderr).
fn camsim(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(args)
        .output()
        .expect("run camsim");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_usage_error(args: &[&str], expect: &str) {
    let (code, err) = camsim(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(err.contains(expect), "{args:?}: expected {expect:?} in {err:?}");
}

#[test]
fn train_rejects_out_of_range_settings() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.safetensors");
    let out = out.to_str().unwrap();
    let base = [
        "train",
        "--model",
        "hog-svm",
        "--dataset",
        "no-such-dataset",
        "--out",
        out,
    ];
    let with = |extra: &[&'static str]| -> Vec<&str> { base.iter().copied().chain(extra.iter().copied()).collect() };
    assert_usage_error(&with(&["--window-cells", "5"]), "--window-cells 5: expected 9 ... 4096");
    assert_usage_error(
        &with(&["--window-cells", "100000"]),
        "--window-cells 100000: expected 9 ... 4096",
    );
    assert_usage_error(
        &with(&["--val-fraction", "1"]),
        "--val-fraction 1: expected a number in (0, 1)",
    );
    assert_usage_error(&with(&["--val-fraction", "nan"]), "--val-fraction NaN");
    assert_usage_error(&with(&["--components", "0"]), "0 is not in 1..=8");
    assert_usage_error(&with(&["--components", "9"]), "9 is not in 1..=8");
    // Valid settings, missing dataset: the error names the folder.
    assert_usage_error(&with(&[]), "no-such-dataset");
    assert!(!dir.path().join("m.safetensors").exists(), "nothing written");
}

#[test]
fn crops_and_hog_reject_out_of_range_settings() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("crops");
    let out = out.to_str().unwrap();
    let base = ["crops", "--dataset", "no-such-dataset", "--out", out];
    let with = |extra: &[&'static str]| -> Vec<&str> { base.iter().copied().chain(extra.iter().copied()).collect() };
    assert_usage_error(
        &with(&["--negatives-per-image", "100000000"]),
        "--negatives-per-image 100000000: expected 0 ... 10000",
    );
    assert_usage_error(
        &with(&["--context-fraction", "0.5"]),
        "--context-fraction 0.5: expected a number in [0, 0.45)",
    );
    assert_usage_error(&with(&["--window", "0x0"]), "--window 0x0: expected WxH in pixels");
    assert_usage_error(
        &with(&["--min-visible-fraction", "2"]),
        "--min-visible-fraction 2: expected a number in [0, 1]",
    );
    assert_usage_error(
        &with(&["--val-fraction", "0.9", "--test-fraction", "0.9"]),
        "must leave sequences for training",
    );
    let npy = dir.path().join("h.npy");
    assert_usage_error(
        &[
            "hog",
            "no-such-image.png",
            "--out",
            npy.to_str().unwrap(),
            "--cell-px",
            "0",
        ],
        "--cell-px 0: expected 1 ... 256",
    );
}
