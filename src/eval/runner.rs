//! The eval runner: the skeleton every [`Task`] shares. It opens the dataset, checks the
//! predictions folder, walks the frames (and pairs of consecutive frames) once in key
//! order calling the task's hooks, reports progress, adds the missing-prediction notes and
//! fills the report's common fields; on a worker pool of the requested size when given.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use super::dataset::{EvalDataset, FrameData};
use super::predictions::missing_predictions;
use super::report::TaskReport;
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::{Error, Result};
use crate::progress::Progress;

/// How to run an evaluation.
#[derive(Clone, Debug, Default)]
pub struct EvalOptions {
    /// Score the predictions in this folder instead of running camsim's algorithm.
    pub predictions: Option<PathBuf>,
    /// At most this many overlay images.
    pub overlays: usize,
    /// Worker threads (0: all cores); None runs on the caller's pool. Scores are identical
    /// for any count.
    pub threads: Option<usize>,
    /// camsim's built-in method by name (`--method`; None: the task's default).
    pub method: Option<String>,
    /// A trained model for a task whose built-in method is learnt (`--model`).
    pub model: Option<PathBuf>,
}

/// A [`Task`] behind a pointer: what the registry holds and [`run`] takes. Every `Task`
/// is one (a blanket implementation); a task file never implements it itself.
pub trait AnyTask: Sync {
    /// The task's [`TaskInfo`].
    fn describe(&self) -> TaskInfo;
    /// Walks `dataset` through the task's hooks (see [`Task`]) and returns its figures.
    fn evaluate(&self, dataset: &EvalDataset, cx: &mut Context<'_>, progress: &dyn Progress) -> Result<Scores>;
}

impl<T: Task> AnyTask for T {
    fn describe(&self) -> TaskInfo {
        Task::info(self)
    }

    fn evaluate(&self, dataset: &EvalDataset, cx: &mut Context<'_>, progress: &dyn Progress) -> Result<Scores> {
        drive(self, dataset, cx, progress)
    }
}

/// The walk of [`AnyTask::evaluate`]: `start`, then `frame` for each frame and `pair` for
/// each pair as [`EvalDataset::walk`] hands them over, the missing-prediction note, `finish`.
fn drive<T: Task>(task: &T, dataset: &EvalDataset, cx: &mut Context<'_>, progress: &dyn Progress) -> Result<Scores> {
    let info = Task::info(task);
    let total = match info.walk {
        Walk::Pairs => dataset.pairs().len(),
        Walk::Frames | Walk::FramesAndPairs | Walk::Sequences => dataset.frames.len(),
    };
    progress.start(total as u64, &format!("eval {}", info.name));
    let mut state = task.start(dataset, cx)?;
    if info.walk == Walk::Sequences {
        for (index, sequence) in dataset.sequences().iter().enumerate() {
            let mut kept = Vec::with_capacity(sequence.frames.len());
            for i in sequence.frames.clone() {
                let frame = &dataset.frames[i];
                let data = FrameData::load(frame)?;
                kept.push(task.frame(cx, &mut state, i, frame, &data)?);
                progress.advance(1);
            }
            task.sequence(cx, &mut state, index, sequence, kept)?;
        }
        progress.finish();
        if cx.missing_count() > 0 {
            cx.note(format!("{} {}", cx.missing_count(), info.missing_note));
        }
        return task.finish(cx, state);
    }
    // Both hooks need the totals and the context; the walk calls them one at a time.
    let shared = RefCell::new((state, cx));
    dataset.walk(
        |i, frame, data| {
            let (state, cx) = &mut *shared.borrow_mut();
            let kept = task.frame(cx, state, i, frame, data)?;
            if info.walk != Walk::Pairs {
                progress.advance(1);
            }
            Ok(kept)
        },
        |i, a, b| {
            if info.walk == Walk::Frames {
                return Ok(());
            }
            let (state, cx) = &mut *shared.borrow_mut();
            task.pair(cx, state, i, a, b)?;
            if info.walk == Walk::Pairs {
                progress.advance(1);
            }
            Ok(())
        },
    )?;
    progress.finish();
    let (state, cx) = shared.into_inner();
    if cx.missing_count() > 0 {
        cx.note(format!("{} {}", cx.missing_count(), info.missing_note));
    }
    task.finish(cx, state)
}

/// Scores `task` over the dataset at `dataset_dir`, writing plots and overlays to `out`
/// (the caller writes the report itself with [`TaskReport::write`]); `progress` hears of
/// each frame (or pair) done. Runs on `options.threads` worker threads (None: the current
/// thread pool).
pub fn run(
    task: &dyn AnyTask,
    dataset_dir: &Path,
    out: &Path,
    options: &EvalOptions,
    progress: &dyn Progress,
) -> Result<TaskReport> {
    on_threads(options.threads, || {
        let info = task.describe();
        let method = info.method(options.method.as_deref())?;
        if method.is_some() && options.predictions.is_some() && options.method.is_some() {
            return Err(Error::Usage(
                "--method chooses camsim's own method; it cannot be combined with --predictions".into(),
            ));
        }
        let dataset = EvalDataset::open(dataset_dir)?;
        let missing = match &options.predictions {
            Some(pred) => missing_predictions(&dataset, &info, pred)?,
            None => Vec::new(),
        };
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let mut cx = Context::new(options.predictions.as_deref(), out, options.overlays)
            .with_method(method)
            .with_model(options.model.as_deref());
        let scores = task.evaluate(&dataset, &mut cx, progress)?;
        let (files, mut notes) = cx.into_records();
        let mut metrics = scores.metrics;
        if !missing.is_empty() {
            let (file, pairwise) = (info.prediction_file, info.walk.pairwise());
            let (of, items) = match info.walk {
                Walk::Pairs => (dataset.pairs().len(), "pairs (named by their first frame)"),
                Walk::Sequences => (dataset.sequences().len(), "sequences"),
                Walk::Frames | Walk::FramesAndPairs => (dataset.frames.len(), "frames"),
            };
            notes.push(format!(
                "no {file} for {} of the {of} {items}: {}",
                missing.len(),
                missing.join(", ")
            ));
            if let Some(m) = metrics.as_object_mut() {
                m.insert(
                    "missing_predictions".into(),
                    serde_json::json!({"file": file, "pairwise": pairwise, "keys": missing}),
                );
            }
        }
        Ok(TaskReport {
            task: info.name.to_string(),
            source: match &options.predictions {
                Some(p) => format!("predictions {}", p.display()),
                None => format!("camsim {}", method.map_or(info.algorithm, |m| m.algorithm)),
            },
            dataset: dataset_dir.display().to_string(),
            frames: dataset.frames.len(),
            pairs: match info.walk {
                Walk::Frames | Walk::Sequences => 0,
                Walk::FramesAndPairs | Walk::Pairs => dataset.pairs().len(),
            },
            headline: scores.headline,
            metrics,
            table: scores.table,
            files,
            notes,
        })
    })
}

/// `f` on a pool of `threads` worker threads, or on the current pool when None.
fn on_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> Result<T> + Send) -> Result<T> {
    match threads {
        None => f(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Error::Threads(e.to_string()))?
            .install(f),
    }
}
