//! Scoring edge cases of `camsim eval` with predictions built from the truth itself, on a
//! small generated dataset (issue 12, item 6): a perfect edge map must score F = 1 whatever
//! its levels (8-bit 0/255, 0/1, 16-bit below 1 % of full scale), every truth line segment
//! given back must recall every truth line, and repeating correct rows of `matches.csv` must
//! not change the matching precision.

use std::path::Path;
use std::process::Command;

use camsim::eval::dataset::{EvalDataset, FrameData};

fn camsim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_camsim")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// 3 sequences of 2 frames at 160 x 120, boxes, quads and cylinders (many straight edges),
/// an orbiting camera (so consecutive frames differ), 2 spp: the truth does not depend on spp.
fn dataset(dir: &Path) {
    let toml = dir.with_extension("toml");
    std::fs::write(
        &toml,
        r#"
[dataset]
seed = 12
sequences = 3
frames_per_sequence = 2
width = 160
height = 120
spp = 2
max_depth = 2
[camera]
trajectory = "orbit"
orbit_speed_deg_s = [20.0, 40.0]
[objects]
count = [4, 6]
types = ["box", "quad", "cylinder"]
"#,
    )
    .unwrap();
    let (code, _, err) = camsim(&[
        "generate",
        toml.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
        "--threads",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
}

fn eval(task: &str, ds: &Path, pred: &Path, out: &Path) -> serde_json::Value {
    let (code, _, err) = camsim(&[
        "eval",
        task,
        "--dataset",
        ds.to_str().unwrap(),
        "--predictions",
        pred.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--overlays",
        "1",
    ]);
    assert_eq!(code, 0, "{task}: {err}");
    serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
}

#[test]
fn predictions_made_of_the_truth_score_perfectly() {
    let tmp = tempfile::tempdir().unwrap();
    let ds = tmp.path().join("ds");
    dataset(&ds);
    let data = EvalDataset::open(&ds).unwrap();
    let frames: Vec<(String, FrameData)> = data
        .frames
        .iter()
        .map(|f| (f.key.clone(), FrameData::load(f).unwrap()))
        .collect();

    // Edges: boundary.any written as edges.png at three level sets. Before the fixes the
    // 0/255 map scored ODS F 0.89 (thinning took the staircase's corners out of reach) and the
    // 0/1 and 16-bit maps F 0 (thresholds k/100 of full scale lie above their only level).
    let maps: [(&str, u16, bool); 3] = [("u8_255", 255, false), ("u8_1", 1, false), ("u16_600", 600, true)];
    for (name, level, sixteen) in maps {
        let pred = tmp.path().join(format!("edges_{name}"));
        for (key, d) in &frames {
            let dir = pred.join(key);
            std::fs::create_dir_all(&dir).unwrap();
            let (w, h) = (d.width as u32, d.height as u32);
            let path = dir.join("edges.png");
            if sixteen {
                let px: Vec<u16> = d.boundary.any.iter().map(|&b| if b { level } else { 0 }).collect();
                image::ImageBuffer::<image::Luma<u16>, _>::from_raw(w, h, px)
                    .unwrap()
                    .save(&path)
                    .unwrap();
            } else {
                let px: Vec<u8> = d
                    .boundary
                    .any
                    .iter()
                    .map(|&b| if b { level as u8 } else { 0 })
                    .collect();
                image::GrayImage::from_raw(w, h, px).unwrap().save(&path).unwrap();
            }
        }
        let m = eval("edges", &ds, &pred, &tmp.path().join(format!("out_edges_{name}")));
        let ods = &m["metrics"]["ods"];
        assert_eq!(
            (ods["precision"].as_f64(), ods["recall"].as_f64(), ods["f"].as_f64()),
            (Some(1.0), Some(1.0), Some(1.0)),
            "{name}: {m}"
        );
        assert_eq!(
            m["metrics"]["thresholds"].as_array().unwrap().len(),
            1,
            "{name}: one level, one threshold"
        );
    }

    // Lines: every truth segment (at least 20 px) given back as its supporting line, collinear
    // pieces included (each is a prediction: precision may be below 1, recall may not).
    let pred = tmp.path().join("lines");
    let mut segments = 0;
    for (key, d) in &frames {
        let mut lines = Vec::new();
        for s in camsim::eval::lines::truth_segments(d) {
            let l = camsim::metrics::lines::segment_to_polar(s).unwrap();
            lines.push(serde_json::json!({"rho_px": l.rho_px, "theta_rad": l.theta_rad}));
        }
        segments += lines.len();
        let dir = pred.join(key);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("lines.json"),
            serde_json::json!({ "lines": lines }).to_string(),
        )
        .unwrap();
    }
    let m = eval("lines", &ds, &pred, &tmp.path().join("out_lines"));
    assert!(
        m["metrics"]["truth_lines"].as_u64().unwrap() >= 20,
        "a dataset with lines: {m}"
    );
    assert_eq!(m["metrics"]["predicted_lines"].as_u64(), Some(segments as u64));
    assert_eq!(m["metrics"]["recall"].as_f64(), Some(1.0), "lines: {m}");

    // Matches: per pair, the correct match of a few object pixels (through the truth motion)
    // and as many wrong ones (the correct one shifted by 20 px): precision 1/2. Each correct
    // row repeated 8 times gave 9/10; repeated rows count once.
    let score = |copies: usize, tag: &str| {
        let pred = tmp.path().join(format!("matches_{tag}"));
        for w in frames.windows(2) {
            let ((ka, a), (kb, _)) = (&w[0], &w[1]);
            if ka.split('/').next() != kb.split('/').next() {
                continue; // not a pair: different sequences
            }
            let mut csv = String::from("x_a,y_a,x_b,y_b\n");
            let mut n = 0;
            'px: for y in (10..a.height - 10).step_by(7) {
                for x in (10..a.width - 10).step_by(7) {
                    let i = y * a.width + x;
                    if a.instance_id[i] < 2 {
                        continue; // ground or nothing
                    }
                    let Some(b) = a.forward_map(x as f32, y as f32) else {
                        continue;
                    };
                    if !(b.0 >= 30.0 && b.0 < a.width as f32 - 30.0 && b.1 >= 0.0) {
                        continue;
                    }
                    for _ in 0..copies {
                        csv += &format!("{x},{y},{},{}\n", b.0, b.1);
                    }
                    csv += &format!("{x},{y},{},{}\n", b.0 + 20.0, b.1);
                    n += 1;
                    if n == 10 {
                        break 'px;
                    }
                }
            }
            let dir = pred.join(ka);
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join("matches.csv"), csv).unwrap();
        }
        eval("matches", &ds, &pred, &tmp.path().join(format!("out_matches_{tag}")))
    };
    let once = score(1, "once");
    let repeated = score(9, "repeated");
    let p = once["metrics"]["precision"].as_f64().unwrap();
    assert_eq!(p, 0.5, "{once}");
    assert_eq!(repeated["metrics"]["precision"].as_f64(), Some(p), "{repeated}");
    assert_eq!(repeated["metrics"]["matches"], once["metrics"]["matches"]);
    assert_eq!(
        repeated["metrics"]["duplicates"].as_u64(),
        Some(8 * once["metrics"]["correct"].as_u64().unwrap())
    );
}
