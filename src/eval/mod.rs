//! Evaluation: runs a task over a dataset (camsim's algorithm from [`crate::vision`], or
//! another tool's predictions read by [`predictions`]) and scores it against the ground truth
//! with the field's standard metric ([`crate::metrics`]). One file per task; the formats and
//! protocols are in `docs/evaluation.md`.

pub mod dataset;
pub mod edges;
pub mod lines;
pub mod matches;
pub mod points;
pub mod predictions;
pub mod report;
pub mod template;

use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use crate::error::Result;
use dataset::EvalDataset;
use report::TaskReport;

/// The tasks `camsim eval` scores.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Task {
    /// Edge maps vs the boundary truth (BSDS: ODS, OIS, AP).
    Edges,
    /// Corner detections vs the visible keypoints (precision, recall, repeatability).
    Corners,
    /// Blob detections vs disc-like objects (position and scale).
    Blobs,
    /// Putative matches between consecutive frames vs the truth motion (matching precision).
    Matches,
    /// Plane homographies between consecutive frames (mean corner error).
    Homography,
    /// Infinite lines vs the visible straight edges (precision, recall).
    Lines,
    /// Template matching between consecutive frames (hit rate within 1 px).
    Template,
}

impl Task {
    /// The task's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Task::Edges => "edges",
            Task::Corners => "corners",
            Task::Blobs => "blobs",
            Task::Matches => "matches",
            Task::Homography => "homography",
            Task::Lines => "lines",
            Task::Template => "template",
        }
    }
}

/// How to run an evaluation.
#[derive(Clone, Debug, Default)]
pub struct EvalOptions {
    /// Score the predictions in this folder instead of running camsim's algorithm.
    pub predictions: Option<PathBuf>,
    /// At most this many overlay images.
    pub overlays: usize,
    /// No progress bar.
    pub quiet: bool,
}

/// Scores `task` over the dataset at `dataset_dir`, writing plots and overlays to `out`
/// (the caller writes the report itself with [`TaskReport::write`]).
pub fn run(task: Task, dataset_dir: &Path, out: &Path, options: &EvalOptions) -> Result<TaskReport> {
    let dataset = EvalDataset::open(dataset_dir)?;
    let missing = match &options.predictions {
        Some(pred) => predictions::missing_predictions(&dataset, task, pred)?,
        None => Vec::new(),
    };
    std::fs::create_dir_all(out).map_err(|e| crate::error::Error::io(out, e))?;
    let mut report = match task {
        Task::Edges => edges::evaluate(&dataset, out, options)?,
        Task::Corners => points::evaluate(&dataset, out, options, points::PointTask::Corners)?,
        Task::Blobs => points::evaluate(&dataset, out, options, points::PointTask::Blobs)?,
        Task::Matches => matches::evaluate(&dataset, out, options, false)?,
        Task::Homography => matches::evaluate(&dataset, out, options, true)?,
        Task::Lines => lines::evaluate(&dataset, out, options)?,
        Task::Template => template::evaluate(&dataset, out, options)?,
    };
    report.task = task.name().to_string();
    report.dataset = dataset_dir.display().to_string();
    if !missing.is_empty() {
        let (file, pairwise) = predictions::prediction_file(task);
        let (of, items) = if pairwise {
            (dataset.pairs().len(), "pairs (named by their first frame)")
        } else {
            (dataset.frames.len(), "frames")
        };
        report.notes.push(format!(
            "no {file} for {} of the {of} {items}: {}",
            missing.len(),
            missing.join(", ")
        ));
        if let Some(m) = report.metrics.as_object_mut() {
            m.insert(
                "missing_predictions".into(),
                serde_json::json!({"file": file, "pairwise": pairwise, "keys": missing}),
            );
        }
    }
    Ok(report)
}

/// A progress bar over `n` items named `what` (hidden when `quiet`).
pub(crate) fn progress(n: usize, what: &str, quiet: bool) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(n as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:32}] {pos}/{len} {elapsed_precise} eta {eta}")
            .expect("static template")
            .progress_chars("=> "),
    );
    bar.set_prefix(what.to_string());
    bar
}

/// The overlay image of the frame (or pair starting at the frame) `key`: `overlay_KEY.png`
/// with the key's `/` as `_`.
pub(crate) fn overlay_file(key: &str) -> String {
    format!("overlay_{}.png", key.replace('/', "_"))
}

/// `source` string of a report: the algorithm's name, or the predictions folder.
pub(crate) fn source(options: &EvalOptions, algorithm: &str) -> String {
    match &options.predictions {
        Some(p) => format!("predictions {}", p.display()),
        None => format!("camsim {algorithm}"),
    }
}
