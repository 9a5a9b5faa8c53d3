//! `camsim eval TASK --dataset DIR [--predictions DIR] [--out DIR]`: scores a detector over a
//! dataset against its ground truth, camsim's own algorithm by default or another tool's
//! predictions (formats in docs/evaluation.md). The work lives in [`crate::eval`].

use std::path::PathBuf;

use clap::Args;

use crate::error::Result;
use crate::eval::{self, Task};

/// Arguments of `camsim eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// What to score: edges, corners, blobs, matches, homography, lines or template.
    #[arg(value_enum)]
    pub task: Task,
    /// The dataset: a folder written by `camsim render` or `camsim generate`.
    #[arg(long)]
    pub dataset: PathBuf,
    /// Score another tool's predictions from this folder (it mirrors the dataset's frame
    /// folders; formats in docs/evaluation.md) instead of running camsim's algorithm.
    #[arg(long)]
    pub predictions: Option<PathBuf>,
    /// Output folder (default: DATASET/eval/TASK, or PREDICTIONS/eval/TASK).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// At most this many overlay images (one per frame or pair, in order).
    #[arg(long, default_value_t = 4)]
    pub overlays: usize,
    /// Worker threads (default: all cores). Scores are identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `camsim eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| {
        args.predictions
            .as_ref()
            .unwrap_or(&args.dataset)
            .join("eval")
            .join(args.task.name())
    });
    let options = eval::EvalOptions {
        predictions: args.predictions.clone(),
        overlays: args.overlays,
        quiet: args.quiet,
    };
    let report = super::thread_pool(args.threads)?.install(|| eval::run(args.task, &args.dataset, &out, &options))?;
    if let (Some(pred), Some(m)) = (&args.predictions, report.metrics.get("missing_predictions")) {
        let file = m["file"].as_str().unwrap_or("");
        let keys = m["keys"].as_array().map(Vec::as_slice).unwrap_or_default();
        for k in keys.iter().filter_map(|k| k.as_str()) {
            eprintln!(
                "warning: {}: missing, scored as no prediction",
                pred.join(k).join(file).display()
            );
        }
    }
    let written = report.write(&out)?;
    for (k, v) in &report.table {
        println!("  {k}: {v}");
    }
    for n in &report.notes {
        println!("  note: {n}");
    }
    println!(
        "{} {} = {:.3} over {} items; wrote {} and {} more file(s) in {}",
        report.task,
        report.headline.name,
        report.headline.value,
        report.headline.count,
        written[0].display(),
        report.files.len() + written.len() - 1,
        out.display()
    );
    Ok(())
}
