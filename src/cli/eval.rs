//! `camsim eval TASK --dataset DIR [--predictions DIR] [--out DIR]`: scores a detector over a
//! dataset against its ground truth, camsim's own algorithm by default or another tool's
//! predictions (formats in docs/evaluation.md). The work lives in [`camsim::eval`]; the task
//! names, their help and the parser of the `TASK` argument come from its registry.

use std::path::PathBuf;

use super::progress::{ITEMS_TEMPLATE, TerminalBar};
use clap::Args;
use clap::builder::{PossibleValue, PossibleValuesParser};

use camsim::error::{Error, Result};
use camsim::eval;

/// Arguments of `camsim eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// What to score (one of the registry's tasks).
    #[arg(value_parser = task_parser(), help = task_help())]
    pub task: String,
    /// The dataset: a folder written by `camsim render` or `camsim generate`.
    #[arg(long)]
    pub dataset: PathBuf,
    /// Score another tool's predictions from this folder (it mirrors the dataset's frame
    /// folders; formats in docs/evaluation.md) instead of running camsim's algorithm; for
    /// detection, one COCO results JSON file.
    #[arg(long)]
    pub predictions: Option<PathBuf>,
    /// camsim's own method, for a task that has several (flow: lucas-kanade or horn-schunck;
    /// default: the task's first).
    #[arg(long)]
    pub method: Option<String>,
    /// A trained model for a task whose method is learnt (detection: the file `camsim train`
    /// wrote).
    #[arg(long)]
    pub model: Option<PathBuf>,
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

/// The `TASK` argument's parser: the registry's names, each with its one-line summary.
fn task_parser() -> PossibleValuesParser {
    PossibleValuesParser::new(
        eval::TASKS
            .iter()
            .map(|(name, new)| PossibleValue::new(*name).help(new().describe().summary)),
    )
}

/// `What to score: edges, corners, ... or template`, from the registry.
fn task_help() -> String {
    let names: Vec<&str> = eval::registry::names().collect();
    match names.split_last() {
        Some((last, [])) => format!("What to score: {last}"),
        Some((last, rest)) => format!("What to score: {} or {last}", rest.join(", ")),
        None => "What to score".into(),
    }
}

/// Runs `camsim eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    let task = eval::find(&args.task).ok_or_else(|| Error::Usage(format!("no eval task `{}`", args.task)))?;
    let out = args.out.clone().unwrap_or_else(|| {
        let base = match &args.predictions {
            // A predictions file (detection's COCO results): beside it.
            Some(p) if p.is_file() => p.parent().unwrap_or(std::path::Path::new(".")).to_path_buf(),
            Some(p) => p.clone(),
            None => args.dataset.clone(),
        };
        base.join("eval").join(&args.task)
    });
    let options = eval::EvalOptions {
        predictions: args.predictions.clone(),
        overlays: args.overlays,
        threads: Some(args.threads.unwrap_or(0) as usize),
        method: args.method.clone(),
        model: args.model.clone(),
    };
    let report = eval::run(
        &*task,
        &args.dataset,
        &out,
        &options,
        &TerminalBar::new(args.quiet, ITEMS_TEMPLATE),
    )?;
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
