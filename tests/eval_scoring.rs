//! Scoring edge cases of `camsim eval` with predictions built from the truth itself, on a
//! small generated dataset (issue 12, item 6): a perfect edge map must score F = 1 whatever
//! its levels (8-bit 0/255, 0/1, 16-bit below 1 % of full scale), every truth line segment
//! given back must recall every truth line, and repeating correct rows of `matches.csv` must
//! not change the matching precision.

use std::path::Path;

use camsim::eval::dataset::{EvalDataset, FrameData};
use common::camsim_text as camsim;

mod common;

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
                    let Some(b) = a.forward_map(glam::vec2(x as f32, y as f32)).map(<(f32, f32)>::from) else {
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

/// A task written outside the crate, as a contributor writes one: it records what the runner
/// hands its hooks, so the skeleton's contract (key order, pairs of one sequence, progress,
/// overlays, notes and files in order, missing predictions) is checked on a real dataset.
struct Census;

#[derive(Default)]
struct CensusState {
    frames: Vec<String>,
    pairs: Vec<(usize, String, String)>,
}

impl camsim::eval::Task for Census {
    type Frame = String;
    type State = CensusState;

    fn info(&self) -> camsim::eval::TaskInfo {
        camsim::eval::TaskInfo {
            name: "census",
            summary: "Counts frames and pairs",
            algorithm: "a census",
            prediction_file: "census.txt",
            missing_note: "frame(s) had no census.txt",
            walk: camsim::eval::Walk::FramesAndPairs,
            one_file: false,
            methods: &[],
            alternative_files: &[],
        }
    }

    fn start(&self, dataset: &EvalDataset, cx: &mut camsim::eval::Context<'_>) -> camsim::error::Result<CensusState> {
        cx.note(format!("{} frames to visit", dataset.frames.len()));
        Ok(CensusState::default())
    }

    fn frame(
        &self,
        cx: &mut camsim::eval::Context<'_>,
        state: &mut CensusState,
        index: usize,
        frame: &camsim::eval::dataset::EvalFrame,
        data: &FrameData,
    ) -> camsim::error::Result<String> {
        assert_eq!(index, state.frames.len());
        if let Some(path) = cx.prediction_path(&frame.key, "census.txt")
            && !path.exists()
        {
            cx.missing();
        }
        if cx.wants_overlay(index) {
            let o = camsim::report::overlay::Overlay::from_rgb(data.width, data.height, &data.rgb);
            cx.save_overlay(&frame.key, &o)?;
        }
        state.frames.push(frame.key.clone());
        Ok(frame.key.clone())
    }

    fn pair(
        &self,
        _: &mut camsim::eval::Context<'_>,
        state: &mut CensusState,
        index: usize,
        (fa, _, ka): camsim::eval::dataset::Visit<'_, String>,
        (fb, _, kb): camsim::eval::dataset::Visit<'_, String>,
    ) -> camsim::error::Result<()> {
        assert_eq!((&fa.key, &fb.key), (ka, kb), "each side carries what its frame kept");
        state.pairs.push((index, ka.clone(), kb.clone()));
        Ok(())
    }

    fn finish(
        &self,
        cx: &mut camsim::eval::Context<'_>,
        state: CensusState,
    ) -> camsim::error::Result<camsim::eval::Scores> {
        let text = format!("{}\n", state.frames.join("\n"));
        cx.write_file("census.txt", |path| {
            std::fs::write(path, &text).map_err(|e| camsim::error::Error::io(path, e))
        })?;
        cx.note("census done");
        Ok(camsim::eval::Scores {
            headline: camsim::eval::report::Headline {
                name: "pairs".into(),
                value: 1.0,
                count: state.pairs.len(),
            },
            metrics: serde_json::json!({
                "frames": state.frames,
                "pairs": state.pairs.iter().map(|(i, a, b)| serde_json::json!([i, a, b])).collect::<Vec<_>>(),
            }),
            table: vec![("pairs".into(), state.pairs.len().to_string())],
        })
    }
}

#[test]
fn a_task_from_outside_the_crate_runs_through_the_runner() {
    use std::sync::atomic::{AtomicU64, Ordering};
    let tmp = tempfile::tempdir().unwrap();
    let ds = tmp.path().join("ds");
    dataset(&ds);
    let keys: Vec<String> = EvalDataset::open(&ds)
        .unwrap()
        .frames
        .into_iter()
        .map(|f| f.key)
        .collect();
    assert_eq!(keys.len(), 6);
    // Predictions for every frame but the last one.
    let pred = tmp.path().join("pred");
    for k in &keys[..5] {
        std::fs::create_dir_all(pred.join(k)).unwrap();
        std::fs::write(pred.join(k).join("census.txt"), "").unwrap();
    }
    let done = AtomicU64::new(0);
    let count = |n: u64| {
        done.fetch_add(n, Ordering::Relaxed);
    };
    let options = camsim::eval::EvalOptions {
        predictions: Some(pred.clone()),
        overlays: 2,
        threads: Some(2),
        method: None,
        model: None,
    };
    let out = tmp.path().join("out");
    let r = camsim::eval::run(&Census, &ds, &out, &options, &count).unwrap();
    assert_eq!(done.load(Ordering::Relaxed), 6, "progress counts frames");
    assert_eq!((r.task.as_str(), r.frames, r.pairs), ("census", 6, 3));
    assert_eq!(r.source, format!("predictions {}", pred.display()));
    let frames: Vec<String> = serde_json::from_value(r.metrics["frames"].clone()).unwrap();
    assert_eq!(frames, keys, "frames in key order");
    // Three sequences of two frames: one pair each, numbered in order, never across sequences.
    let pairs = r.metrics["pairs"].as_array().unwrap();
    for (i, p) in pairs.iter().enumerate() {
        assert_eq!(p[0].as_u64(), Some(i as u64));
        assert_eq!(
            (p[1].as_str().unwrap(), p[2].as_str().unwrap()),
            (&*keys[2 * i], &*keys[2 * i + 1])
        );
    }
    assert_eq!(
        r.files,
        [
            format!("overlay_{}.png", keys[0].replace('/', "_")),
            format!("overlay_{}.png", keys[1].replace('/', "_")),
            "census.txt".to_string()
        ]
    );
    assert!(r.files.iter().all(|f| out.join(f).is_file()));
    assert_eq!(
        r.notes,
        [
            "6 frames to visit".to_string(),
            "1 frame(s) had no census.txt".into(),
            "census done".into(),
            format!("no census.txt for 1 of the 6 frames: {}", keys[5]),
        ],
        "start's notes, the missing count, finish's notes, then the runner's list"
    );
    assert_eq!(r.metrics["missing_predictions"]["keys"][0].as_str(), Some(&*keys[5]));
}
