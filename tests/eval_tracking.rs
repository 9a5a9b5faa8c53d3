//! `camsim eval tracks` and `camsim eval flow` as a user runs them, on a rendered sequence:
//! the truth given as predictions scores perfectly (so the TAP-Vid npz and .flo / KITTI
//! readers take the documented formats exactly), camsim's trackers beat the trivial "nothing
//! moves" prediction, and bad or missing predictions are errors naming the file, exit code 2.

use common::camsim_text as cli;
use std::path::Path;

mod common;

/// Four frames of scenes/eval.toml at 160 x 120 (a poster, boxes, balls, a floor; the camera
/// moves in and rolls), with its track truth.
fn dataset(dir: &Path) {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/eval.toml");
    let out = dir.to_str().unwrap();
    let (code, _, err) = cli(&[
        "render", scene, "--out", out, "--frames", "4", "--width", "160", "--height", "120", "--spp", "4", "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("tracks.npz").exists(), "render wrote no tracks.npz");
}

fn metrics(path: &Path) -> serde_json::Value {
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path.join("metrics.json")).unwrap()).unwrap();
    doc["metrics"].clone()
}

fn eval(task: &str, ds: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "eval",
        task,
        "--dataset",
        ds.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let (code, stdout, err) = cli(&args);
    assert_eq!(code, 0, "camsim {args:?}: {stdout}{err}");
    metrics(out)
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn tracks_truth_as_predictions_is_perfect_klt_beats_standing_still_and_bad_files_are_located() {
    let tmp = tempfile::tempdir().unwrap();
    let (ds, pred) = (tmp.path().join("ds"), tmp.path().join("pred"));
    dataset(&ds);
    let truth = camsim::truth::tracks_npz::read_tracks_npz(&ds.join("tracks.npz")).unwrap();
    assert!(truth.tracks.len() > 20, "{} query points", truth.tracks.len());

    // The truth itself: every figure perfect, survival at its ceiling.
    std::fs::create_dir_all(&pred).unwrap();
    camsim::truth::tracks_npz::write_tracks_npz(&pred.join("tracks.npz"), &truth).unwrap();
    let m = eval(
        "tracks",
        &ds,
        &tmp.path().join("perfect"),
        &["--predictions", pred.to_str().unwrap()],
    );
    for key in ["average_jaccard", "delta_avg", "occlusion_accuracy"] {
        assert_eq!(f(&m[key]), 1.0, "{key}: {m}");
    }
    assert_eq!(m["survival"], m["survival_ceiling"]);
    assert_eq!(f(&m["false_track_rate"]), 0.0);

    // "Nothing moves": every point stays at its query position, predicted visible.
    let mut still = truth.clone();
    for (n, q) in truth.query_points.iter().enumerate() {
        still.tracks.points[n].iter_mut().for_each(|p| *p = q.position_px);
        still.tracks.occluded[n].iter_mut().for_each(|o| *o = false);
    }
    camsim::truth::tracks_npz::write_tracks_npz(&pred.join("tracks.npz"), &still).unwrap();
    let standing = eval(
        "tracks",
        &ds,
        &tmp.path().join("still"),
        &["--predictions", pred.to_str().unwrap()],
    );
    let klt = eval("tracks", &ds, &tmp.path().join("klt"), &[]);
    assert!(
        f(&klt["average_jaccard"]) > f(&standing["average_jaccard"])
            && f(&klt["delta_avg"]) > f(&standing["delta_avg"]),
        "KLT {} / {} vs standing still {} / {}",
        klt["average_jaccard"],
        klt["delta_avg"],
        standing["average_jaccard"],
        standing["delta_avg"]
    );
    assert!(tmp.path().join("klt/survival.png").exists() && tmp.path().join("klt/overlay_sequence.png").exists());

    // A prediction with one point too few: exit 2, naming the file and the key.
    let mut short = truth.clone();
    short.query_points.pop();
    short.tracks.points.pop();
    short.tracks.occluded.pop();
    short.out_of_view.pop();
    short.depth_m.pop();
    short.blur_px.pop();
    short.instance_id.pop();
    short.on_keypoint.pop();
    camsim::truth::tracks_npz::write_tracks_npz(&pred.join("tracks.npz"), &short).unwrap();
    let (code, _, err) = cli(&[
        "eval",
        "tracks",
        "--dataset",
        ds.to_str().unwrap(),
        "--predictions",
        pred.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("tracks.npz") && err.contains("tracks"), "{err}");
    // Not an npz at all.
    std::fs::write(pred.join("tracks.npz"), b"not a zip").unwrap();
    let (code, _, err) = cli(&[
        "eval",
        "tracks",
        "--dataset",
        ds.to_str().unwrap(),
        "--predictions",
        pred.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("tracks.npz"), "{err}");
    // No prediction for any sequence: a wrong path, exit 2.
    std::fs::remove_file(pred.join("tracks.npz")).unwrap();
    let (code, _, err) = cli(&[
        "eval",
        "tracks",
        "--dataset",
        ds.to_str().unwrap(),
        "--predictions",
        pred.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("tracks.npz"), "{err}");
    // --method on a task with one method.
    let (code, _, err) = cli(&[
        "eval",
        "tracks",
        "--dataset",
        ds.to_str().unwrap(),
        "--method",
        "sift",
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn flow_truth_as_predictions_is_perfect_both_methods_beat_zero_flow_and_bad_files_are_located() {
    let tmp = tempfile::tempdir().unwrap();
    let (ds, pred) = (tmp.path().join("ds"), tmp.path().join("pred"));
    dataset(&ds);
    let frames = ["frame_000000", "frame_000001", "frame_000002"];

    // The truth's own .flo: EPE 0 exactly.
    for k in frames {
        std::fs::create_dir_all(pred.join(k)).unwrap();
        std::fs::copy(ds.join(k).join("flow_fwd.flo"), pred.join(k).join("flow.flo")).unwrap();
    }
    let m = eval(
        "flow",
        &ds,
        &tmp.path().join("perfect"),
        &["--predictions", pred.to_str().unwrap()],
    );
    assert_eq!(
        (f(&m["epe"]), f(&m["fl_all"]), f(&m["angular_error_deg"])),
        (0.0, 0.0, 0.0),
        "{m}"
    );
    assert!(m["valid_pixels"].as_u64().unwrap() > 3 * 160 * 100);

    // The truth's KITTI PNG: flow quantised to 1/64 px, so each component is off by at most
    // 1/128 px and the EPE by at most sqrt(2) / 128 = 0.011 px.
    for k in frames {
        std::fs::remove_file(pred.join(k).join("flow.flo")).unwrap();
        std::fs::copy(
            ds.join(k).join("flow_fwd_kitti.png"),
            pred.join(k).join("flow_kitti.png"),
        )
        .unwrap();
    }
    let m = eval(
        "flow",
        &ds,
        &tmp.path().join("kitti"),
        &["--predictions", pred.to_str().unwrap()],
    );
    assert!(
        f(&m["epe"]) <= 2f64.sqrt() / 128.0 + 1e-9 && f(&m["fl_all"]) == 0.0,
        "{m}"
    );

    // Zero flow is the EPE of standing still: the mean truth speed. Both methods must do
    // better. (Not by much on this scene: its wall, floor and sky are flat grey, where no
    // local method can see motion, and the zoom is largest there; the textured-scene figures
    // are in the unit tests and scripts/opencv_check.py.)
    let zero_dir = tmp.path().join("zero");
    for k in frames {
        let dir = zero_dir.join(k);
        std::fs::create_dir_all(&dir).unwrap();
        let zeros = vec![0.0f32; 160 * 120];
        camsim::image::flo::write_flo(&dir.join("flow.flo"), 160, 120, &zeros, &zeros).unwrap();
    }
    let zero = f(&eval(
        "flow",
        &ds,
        &tmp.path().join("zero_out"),
        &["--predictions", zero_dir.to_str().unwrap()],
    )["epe"]);
    let lk = f(&eval("flow", &ds, &tmp.path().join("lk"), &[])["epe"]);
    let hs = f(&eval("flow", &ds, &tmp.path().join("hs"), &["--method", "horn-schunck"])["epe"]);
    assert!(
        lk < zero && hs < zero,
        "EPE: dense LK {lk}, Horn-Schunck {hs}, zero flow {zero}"
    );
    assert!(
        tmp.path().join("lk/epe_histogram.png").exists() && tmp.path().join("lk/overlay_frame_000000.png").exists()
    );

    // A .flo of the wrong size, and an unknown value where a pixel is scored: exit 2, named.
    let bad = pred.join("frame_000001/flow.flo");
    let small = vec![0.0f32; 80 * 60];
    camsim::image::flo::write_flo(&bad, 80, 60, &small, &small).unwrap();
    let (code, _, err) = cli(&[
        "eval",
        "flow",
        "--dataset",
        ds.to_str().unwrap(),
        "--predictions",
        pred.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("frame_000001") && err.contains("flow.flo") && err.contains("160x120"),
        "{err}"
    );
    let mut unknown = vec![0.0f32; 160 * 120];
    unknown[60 * 160 + 80] = 1e10;
    camsim::image::flo::write_flo(&bad, 160, 120, &unknown, &unknown).unwrap();
    let (code, _, err) = cli(&[
        "eval",
        "flow",
        "--dataset",
        ds.to_str().unwrap(),
        "--predictions",
        pred.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("flow.flo") && err.contains("(80, 60)"), "{err}");
    // An unknown method names the known ones.
    let (code, _, err) = cli(&[
        "eval",
        "flow",
        "--dataset",
        ds.to_str().unwrap(),
        "--method",
        "farneback",
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("horn-schunck") && err.contains("lucas-kanade"), "{err}");
}
