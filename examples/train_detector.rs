//! Train camsim's HOG + linear SVM detector on one generated dataset and score it on another
//! with the COCO metrics, all in memory (what `camsim train` and `camsim eval detection` do
//! through files):
//!
//! ```text
//! camsim generate scenes/detection.toml --out det-train
//! cargo run --release --example train_detector -- det-train det-test
//! ```
//!
//! prints the per-category training table and the test set's AP, AP50 and AR100.
//! `CAMSIM_WINDOW_CELLS=N` sets the windows' area in cells and `CAMSIM_MINING_ROUNDS=N` the
//! hard-negative rounds (defaults: `TrainOptions`'s).

use camsim::eval::coco_results::{coco_params, truth_objects};
use camsim::eval::dataset::EvalDataset;
use camsim::eval::detection::dataset_truth;
use camsim::eval::labelled_images::read_labelled_images;
use camsim::metrics::detection::{DetectionResult, evaluate};
use camsim::vision::detect::detector::{DetectOptions, detect};
use camsim::vision::detect::train::{TrainOptions, train_detector};
use std::collections::HashMap;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 2 {
        eprintln!("usage: train_detector TRAIN_DATASET TEST_DATASET");
        std::process::exit(2);
    }
    if let Err(e) = run(Path::new(&args[0]), Path::new(&args[1])) {
        eprintln!("train_detector: {e}");
        std::process::exit(1);
    }
}

fn run(train: &Path, test: &Path) -> camsim::Result<()> {
    let t = std::time::Instant::now();
    let mut opts = TrainOptions::default();
    if let Some(cells) = std::env::var("CAMSIM_WINDOW_CELLS").ok().and_then(|v| v.parse().ok()) {
        opts.window_area_cells = cells;
    }
    if let Some(rounds) = std::env::var("CAMSIM_MINING_ROUNDS").ok().and_then(|v| v.parse().ok()) {
        opts.mining_rounds = rounds;
    }
    let model = train_detector(&read_labelled_images(train)?, &opts, &camsim::progress::Silent)?;
    println!(
        "trained {} categories in {:.1} s",
        model.categories.len(),
        t.elapsed().as_secs_f64()
    );
    for c in &model.categories {
        println!(
            "  {}: {}x{} cells, C {}",
            c.name, c.shape.w_cells, c.shape.h_cells, c.facts.c
        );
    }
    let truth = dataset_truth(&EvalDataset::open(test)?)?;
    let ids: HashMap<&str, u32> = truth.categories.iter().map(|c| (c.name.as_str(), c.id)).collect();
    let t = std::time::Instant::now();
    let mut dets = Vec::new();
    for (i, img) in read_labelled_images(test)?.iter().enumerate() {
        for d in detect(&model, &img.image, &DetectOptions::default()) {
            if let Some(&category_id) = ids.get(d.category.as_str()) {
                dets.push(DetectionResult {
                    image_id: i as u64 + 1,
                    category_id,
                    bbox: d.bbox,
                    score: d.score,
                });
            }
        }
    }
    let s = evaluate(&truth_objects(&truth), &dets, &coco_params(&truth)).summary();
    println!(
        "test: {} images in {:.2} s; AP {:.3}, AP50 {:.3}, AR100 {:.3}",
        truth.images.len(),
        t.elapsed().as_secs_f64(),
        s.ap,
        s.ap50,
        s.ar100
    );
    Ok(())
}
