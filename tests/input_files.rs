//! Bad input files to `check`, `filter` and `eval`, run as a user runs them: devices,
//! named pipes and folders where a file belongs, invalid UTF-8 and broken values in
//! prediction files, missing prediction folders. Each must end within seconds with exit code
//! 2 and a message naming the path; none may read an endless device or block on a pipe (every
//! child runs under a timeout and is killed if it overruns, failing the test). Also: `filter`
//! and `eval` take `--threads` as `render` and `generate` do.

mod common;

use common::{camsim_within, s};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

/// [`camsim_within`] with a limit for commands that fail at once (they take well under a
/// second; the margin is for a loaded test machine).
fn camsim(args: &[&str]) -> (i32, String, String) {
    camsim_within(args, Duration::from_secs(60))
}

/// A named pipe at `path`, made with mkfifo(1). Nothing ever writes to it, so a reader
/// that opens it blocks forever.
fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs")
        .success();
    assert!(ok, "mkfifo {}", path.display());
}

fn assert_bad_input(r: &(i32, String, String), words: &[&str]) {
    assert_eq!(
        r.0, 2,
        "expected exit code 2 (bad input)\nstdout: {}\nstderr: {}",
        r.1, r.2
    );
    for w in words {
        assert!(r.2.contains(w), "stderr lacks {w:?}: {}", r.2);
    }
    assert!(!r.2.contains("panicked"), "{}", r.2);
}

#[test]
fn devices_pipes_and_folders_are_refused_without_reading() {
    // Before: `check /dev/zero` and `filter --input /dev/zero` read until memory ran out
    // (3-4 GB, exit 1); a folder as --input was exit 1; a pipe blocked forever.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.exr");
    let r = camsim(&["check", "/dev/zero"]);
    assert_bad_input(&r, &["/dev/zero", "a device", "scene file"]);
    let r = camsim(&["filter", "gaussian", "--input", "/dev/zero", "--output", s(&out)]);
    assert_bad_input(&r, &["/dev/zero", "a device"]);
    let r = camsim(&["filter", "gaussian", "--input", s(tmp.path()), "--output", s(&out)]);
    assert_bad_input(&r, &["is a folder"]);
    let fifo = tmp.path().join("scene.toml");
    mkfifo(&fifo);
    let r = camsim(&["check", s(&fifo)]);
    assert_bad_input(&r, &["scene.toml", "a named pipe"]);
    let r = camsim(&["filter", "box", "--input", s(&fifo), "--output", s(&out)]);
    assert_bad_input(&r, &["a named pipe"]);
    assert!(!out.exists());
}

#[test]
fn a_scene_file_over_the_size_limit_is_refused() {
    // A sparse file of 64 MiB + 1 byte: refused on its size, before it is read.
    let tmp = tempfile::tempdir().unwrap();
    let big = tmp.path().join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(camsim::input::TEXT_MAX_BYTES + 1).unwrap();
    let r = camsim(&["check", s(&big)]);
    assert_bad_input(&r, &["big.toml", "67108865 bytes", "64 MiB limit"]);
}

#[test]
fn filter_takes_threads_and_gives_the_same_output_for_any_count() {
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("in.png");
    let img = image::GrayImage::from_fn(37, 23, |x, y| image::Luma([((x * 7 + y * 13) % 256) as u8]));
    img.save(&png).unwrap();
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = tmp.path().join(format!("out{threads}.exr"));
        let r = camsim(&[
            "filter",
            "gaussian",
            "--input",
            s(&png),
            "--output",
            s(&out),
            "--sigma-px",
            "1.5",
            "--threads",
            threads,
        ]);
        assert_eq!(r.0, 0, "{}", r.2);
        outputs.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(outputs[0], outputs[1], "1 and 2 threads differ");
    let r = camsim(&[
        "filter",
        "gaussian",
        "--input",
        s(&png),
        "--output",
        s(&tmp.path().join("x.exr")),
        "--threads",
        "0",
    ]);
    assert_eq!(r.0, 2, "{}", r.2);
}

/// Two frames of scenes/eval.toml at 64 x 48, 1 spp (enough truth to score; fast).
fn dataset(dir: &Path) {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/eval.toml");
    let r = camsim_within(
        &[
            "render",
            scene,
            "--out",
            s(dir),
            "--frames",
            "2",
            "--width",
            "64",
            "--height",
            "48",
            "--spp",
            "1",
            "--quiet",
        ],
        Duration::from_secs(300),
    );
    assert_eq!(r.0, 0, "{}", r.2);
}

fn metrics(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
}

#[test]
fn eval_refuses_missing_predictions_and_reports_partly_missing_ones_per_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let (ds, pred, out) = (tmp.path().join("ds"), tmp.path().join("pred"), tmp.path().join("out"));
    dataset(&ds);
    let eval = |task: &str, pred: &Path| {
        camsim(&[
            "eval",
            task,
            "--dataset",
            s(&ds),
            "--predictions",
            s(pred),
            "--out",
            s(&out),
            "--quiet",
            "--threads",
            "1",
        ])
    };
    // Before: exit 0 with all-zero scores.
    let r = eval("corners", &tmp.path().join("no/such/dir"));
    assert_bad_input(&r, &["--predictions", "no such folder"]);
    // A folder with no prediction for any frame is a wrong path or layout, not a result.
    std::fs::create_dir_all(pred.join("frame_000000")).unwrap();
    std::fs::write(pred.join("corners.csv"), "x,y\n1,2\n").unwrap(); // at the top: wrong layout
    let r = eval("corners", &pred);
    assert_bad_input(
        &r,
        &["no corners.csv for any of the 2 frames", "frame_000000/corners.csv"],
    );
    let r = eval("matches", &pred);
    assert_bad_input(&r, &["no matches.csv for any of the 1 frame pairs"]);
    // One frame of two: scored, and the missing frame named on stderr and in metrics.json.
    std::fs::write(pred.join("frame_000000/corners.csv"), "x,y\n10,12\n").unwrap();
    let r = eval("corners", &pred);
    assert_eq!(r.0, 0, "{}", r.2);
    let missing = pred.join("frame_000001").join("corners.csv");
    assert!(
        r.2.contains(&format!("warning: {}: missing", missing.display())),
        "{}",
        r.2
    );
    assert!(!r.2.contains("frame_000000/corners.csv"), "{}", r.2);
    let m = metrics(&out);
    assert_eq!(
        m["metrics"]["missing_predictions"]["keys"],
        serde_json::json!(["frame_000001"])
    );
    assert!(
        m["notes"].as_array().unwrap().iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("no corners.csv for 1 of the 2 frames: frame_000001")),
        "{m}"
    );
}

#[test]
fn broken_prediction_files_are_located_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let (ds, pred, out) = (tmp.path().join("ds"), tmp.path().join("pred"), tmp.path().join("out"));
    dataset(&ds);
    let dir = pred.join("frame_000000");
    std::fs::create_dir_all(&dir).unwrap();
    let eval = |task: &str| {
        camsim(&[
            "eval",
            task,
            "--dataset",
            s(&ds),
            "--predictions",
            s(&pred),
            "--out",
            s(&out),
            "--quiet",
        ])
    };
    // Invalid UTF-8 (before: exit 1, "stream did not contain valid UTF-8", no line).
    std::fs::write(dir.join("corners.csv"), b"x,y\n1,2\n3,\xff4\n").unwrap();
    assert_bad_input(&eval("corners"), &["corners.csv:3:3:", "UTF-8"]);
    std::fs::write(dir.join("blobs.csv"), b"x,y,sigma_px\n\xfe\n").unwrap();
    assert_bad_input(&eval("blobs"), &["blobs.csv:2:1:", "UTF-8"]);
    // Zero and negative blob scales (before: accepted silently, scored as circles of no or
    // negative radius).
    for (bad, line) in [("0", 3), ("-2.5", 3), ("-0", 3)] {
        std::fs::write(
            dir.join("blobs.csv"),
            format!("x,y,sigma_px,score\n10,10,2,1\n20,20,{bad},1\n"),
        )
        .unwrap();
        assert_bad_input(
            &eval("blobs"),
            &[
                &format!("blobs.csv:{line}:"),
                "`sigma_px`",
                "positive",
                bad.trim_start_matches('-'),
            ],
        );
    }
    std::fs::write(dir.join("blobs.csv"), "x,y,sigma_px\n10,10,2\n").unwrap();
    let r = eval("blobs");
    assert_eq!(r.0, 0, "{}", r.2);
    // A folder or a pipe where the prediction file belongs.
    std::fs::remove_file(dir.join("corners.csv")).unwrap();
    std::fs::create_dir(dir.join("corners.csv")).unwrap();
    assert_bad_input(&eval("corners"), &["corners.csv", "is a folder"]);
    mkfifo(&dir.join("lines.json"));
    assert_bad_input(&eval("lines"), &["lines.json", "a named pipe"]);
}

/// A scene with one mesh object of `kind` ("obj" / "gltf") at `mesh` (a file name in the
/// scene's folder).
fn mesh_scene(dir: &Path, kind: &str, mesh: &str) -> std::path::PathBuf {
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "[camera]\nposition = [0.0, 1.0, 4.0]\nlook_at = [0.0, 0.5, 0.0]\nresolution = [32, 24]\n\
             focal_length_mm = 35.0\n\n[[object]]\ntype = \"{kind}\"\npath = \"{mesh}\"\n\n\
             [[light]]\ntype = \"point\"\nposition = [1.0, 3.0, 2.0]\nintensity_cd = 100.0\n"
        ),
    )
    .unwrap();
    scene
}

#[test]
fn files_a_mesh_names_are_refused_when_they_are_pipes_or_devices() {
    // Before: an OBJ's `mtllib` was read with a plain read (a pipe blocked, /dev/zero ran out
    // of memory), and a glTF `file://` buffer or any image URI went to the gltf crate unchecked.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let fixture = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/good/assets/");
    let obj = std::fs::read_to_string(format!("{fixture}tetra.obj")).unwrap();
    std::fs::write(
        dir.join("tetra.obj"),
        obj.replace("mtllib tetra.mtl", "mtllib pipe.mtl"),
    )
    .unwrap();
    mkfifo(&dir.join("pipe.mtl"));
    let scene = mesh_scene(dir, "obj", "tetra.obj");
    assert_bad_input(&camsim(&["check", s(&scene)]), &["pipe.mtl", "a named pipe"]);

    let gltf = std::fs::read_to_string(format!("{fixture}panel.gltf")).unwrap();
    let uri = gltf
        .split("\"uri\"")
        .nth(1)
        .and_then(|rest| rest.split('"').nth(1))
        .expect("the fixture has an external or embedded buffer")
        .to_string();
    for (name, target) in [
        ("zero.gltf", "file:///dev/zero"),
        ("http.gltf", "https://example.invalid/b.bin"),
    ] {
        std::fs::write(dir.join(name), gltf.replacen(&uri, target, 1)).unwrap();
        let scene = mesh_scene(dir, "gltf", name);
        let r = camsim(&["check", s(&scene)]);
        assert_bad_input(&r, &[name]);
    }
}
