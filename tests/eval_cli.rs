//! `camsim eval` as a user runs it: on a rendered dataset, with another tool's predictions.
//! Predictions that are the truth itself must score perfectly (so the external path reads
//! the formats of docs/evaluation.md exactly as documented), and bad prediction files are
//! errors naming the file and line, exit code 2.

use common::camsim_text as camsim;
use std::path::Path;

mod common;

/// Two frames of scenes/eval.toml at 160 x 120 (a poster, boxes, balls, a floor; the camera
/// moves in and rolls).
fn dataset(dir: &Path) {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/eval.toml");
    let out = dir.to_str().unwrap();
    let (code, _, err) = camsim(&[
        "render", scene, "--out", out, "--frames", "2", "--width", "160", "--height", "120", "--spp", "4", "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
}

fn metrics(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path.join("metrics.json")).unwrap()).unwrap()
}

fn labels(dir: &Path, frame: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(frame).join("labels.json")).unwrap()).unwrap()
}

#[test]
fn the_truth_given_as_predictions_scores_perfectly_and_bad_files_name_their_line() {
    let tmp = tempfile::tempdir().unwrap();
    let (ds, pred) = (tmp.path().join("ds"), tmp.path().join("pred"));
    dataset(&ds);
    for frame in ["frame_000000", "frame_000001"] {
        let l = labels(&ds, frame);
        let dir = pred.join(frame);
        std::fs::create_dir_all(&dir).unwrap();
        // Corners: every visible keypoint, header in another column order.
        let mut csv = String::from("score,y,x\n");
        let mut lines = Vec::new();
        let mut homographies = Vec::new();
        for o in l["objects"].as_array().unwrap() {
            for k in o["keypoints"].as_array().unwrap() {
                if k["visible"].as_bool().unwrap() {
                    csv += &format!("1,{},{}\n", k["pixel"][1], k["pixel"][0]);
                }
            }
            // Lines: the supporting line of every visible segment at least 20 px long.
            for s in o["lines"].as_array().unwrap() {
                let (x1, y1, x2, y2) = (
                    s[0][0].as_f64().unwrap(),
                    s[0][1].as_f64().unwrap(),
                    s[1][0].as_f64().unwrap(),
                    s[1][1].as_f64().unwrap(),
                );
                if (x2 - x1).hypot(y2 - y1) >= 20.0 {
                    // The normal of the direction (dx, dy), theta in [0, pi).
                    let mut theta = (x1 - x2).atan2(y2 - y1);
                    if theta < 0.0 {
                        theta += std::f64::consts::PI;
                    }
                    let rho = x1 * theta.cos() + y1 * theta.sin();
                    // Collinear segments are one truth line: predict it once.
                    let seen = lines
                        .iter()
                        .any(|(r, t): &(f64, f64)| (r - rho).abs() < 1.0 && (t - theta).abs() < 0.01);
                    if !seen {
                        lines.push((rho, theta));
                    }
                }
            }
            if !o["homography_to_next"].is_null() {
                homographies.push(serde_json::json!({"instance_id": o["instance_id"], "H": o["homography_to_next"]}));
            }
        }
        std::fs::write(dir.join("corners.csv"), csv).unwrap();
        let lines: Vec<_> = lines
            .iter()
            .map(|(r, t)| serde_json::json!({"rho_px": r, "theta_rad": t}))
            .collect();
        std::fs::write(
            dir.join("lines.json"),
            serde_json::json!({ "lines": lines }).to_string(),
        )
        .unwrap();
        std::fs::write(
            dir.join("homography.json"),
            serde_json::json!({ "homographies": homographies }).to_string(),
        )
        .unwrap();
    }
    let run = |task: &str| {
        let out = tmp.path().join(format!("out_{task}"));
        let (code, stdout, err) = camsim(&[
            "eval",
            task,
            "--dataset",
            ds.to_str().unwrap(),
            "--predictions",
            pred.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, 0, "{task}: {err}");
        assert!(stdout.contains("metrics.json"), "{stdout}");
        metrics(&out)
    };
    let c = run("corners");
    assert_eq!(c["headline"]["value"].as_f64(), Some(1.0), "corners: {c}");
    assert!(c["metrics"]["radii"][0]["rms_error_px"].as_f64().unwrap() < 1e-4);
    let l = run("lines");
    assert_eq!(
        (l["metrics"]["precision"].as_f64(), l["metrics"]["recall"].as_f64()),
        (Some(1.0), Some(1.0)),
        "lines: {l}"
    );
    let h = run("homography");
    assert!(
        h["metrics"]["cases"].as_u64().unwrap() >= 2,
        "the poster and the floor: {h}"
    );
    assert!(
        h["metrics"]["mean_error_px"].as_f64().unwrap() < 1e-6,
        "homography: {h}"
    );

    // camsim's own algorithm on the same data writes its report and overlays.
    let own = tmp.path().join("own_edges");
    let (code, _, err) = camsim(&[
        "eval",
        "edges",
        "--dataset",
        ds.to_str().unwrap(),
        "--out",
        own.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        own.join("pr_curve.png").is_file()
            && own.join("overlay_frame_000000.png").is_file()
            && own.join("metrics.md").is_file()
    );
    assert!(metrics(&own)["headline"]["value"].as_f64().unwrap() > 0.3);

    // A bad value: file, line and column named, exit code 2.
    std::fs::write(pred.join("frame_000001").join("corners.csv"), "x,y\n10,20\n11,twelve\n").unwrap();
    let (code, _, err) = camsim(&[
        "eval",
        "corners",
        "--dataset",
        ds.to_str().unwrap(),
        "--predictions",
        pred.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("frame_000001/corners.csv:3") && err.contains("twelve"),
        "{err}"
    );
    // No dataset: exit code 2 with what was expected.
    let (code, _, err) = camsim(&["eval", "edges", "--dataset", tmp.path().join("none").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("not a folder"), "{err}");
}
