//! Score a COCO results file against a COCO annotation file with camsim's COCO evaluation
//! (`camsim::metrics::detection`, `COCOeval`'s rules) and print the numbers as JSON:
//!
//! ```text
//! cargo run --profile ci --example coco_eval -- GT.json RESULTS.json
//! ```
//!
//! prints `{"overall": {12 stats}, "per_category": {"<id>": {12 stats}}, "voc_ap50": {"<id>":
//! ap}}`, the stats named as in `CocoSummary` (`ap`, `ap50`, ..., `ar_large`), -1 where
//! pycocotools gives -1. `scripts/coco_eval_check.py` runs it beside pycocotools.

use camsim::eval::coco_results::{coco_params, read_coco_results, truth_objects};
use camsim::frame::coco::read_coco;
use camsim::metrics::detection::evaluate;
use camsim::metrics::detection_voc::voc_ap;
use serde_json::{Map, Value, json};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 2 {
        eprintln!("usage: coco_eval GT.json RESULTS.json");
        std::process::exit(2);
    }
    if let Err(e) = run(Path::new(&args[0]), Path::new(&args[1])) {
        eprintln!("coco_eval: {e}");
        std::process::exit(1);
    }
}

fn run(gt_path: &Path, results_path: &Path) -> camsim::Result<()> {
    let file = read_coco(gt_path)?;
    let gts = truth_objects(&file);
    let dets = read_coco_results(results_path)?;
    let params = coco_params(&file);
    let e = evaluate(&gts, &dets, &params);
    let mut per_category = Map::new();
    let mut voc = Map::new();
    for &c in &e.params.category_ids {
        per_category.insert(c.to_string(), json!(e.summary_for(c)));
        voc.insert(c.to_string(), json!(voc_ap(&gts, &dets, c, 0.5)));
    }
    let out = json!({
        "overall": e.summary(),
        "per_category": Value::Object(per_category),
        "voc_ap50": Value::Object(voc),
    });
    println!(
        "{}",
        serde_json::to_string_pretty(&out).expect("plain numbers serialise")
    );
    Ok(())
}
