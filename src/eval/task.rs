//! What one evaluation task is: the [`Task`] trait each task file implements, the
//! [`TaskInfo`] it describes itself with, and the [`Context`] the runner hands its hooks.
//!
//! A task says how to load another tool's predictions, how to run camsim's built-in method,
//! how to score one frame (or one pair of consecutive frames) against the truth, and what its
//! report holds. The shared skeleton (walking the frames and pairs, progress, the overlay
//! count, the missing-prediction check, writing plots and overlays, the report's common
//! fields, the worker threads) is in [`super::runner`]; `docs/evaluation.md` ("Adding a
//! task") shows the steps.

use std::path::{Path, PathBuf};

use super::dataset::{EvalDataset, EvalFrame, EvalSequence, FrameData, Visit};
use super::report::Headline;
use crate::error::Result;
use crate::report::overlay::Overlay;

/// What a task iterates over, which also says what its predictions are keyed by and what
/// the progress counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Walk {
    /// Every frame once: predictions `PRED/KEY/FILE` per frame, progress per frame, the
    /// report's `pairs` is 0.
    Frames,
    /// Every frame, then every pair of consecutive frames (from the frames' derived data):
    /// predictions per frame, progress per frame, `pairs` counts the pairs.
    FramesAndPairs,
    /// Every pair of consecutive frames (each frame still read once): predictions per pair
    /// in the first frame's folder, progress per pair, `pairs` counts the pairs.
    Pairs,
    /// Every sequence (the frames of one folder) as a whole, after each of its frames: what
    /// [`Task::frame`] keeps of all its frames goes to [`Task::sequence`]; predictions per
    /// sequence in the sequence's folder (`PRED/SEQUENCE/FILE`), progress per frame.
    Sequences,
}

impl Walk {
    /// True when predictions are keyed by the first frame of a pair rather than by a frame.
    pub fn pairwise(self) -> bool {
        self == Walk::Pairs
    }
}

/// How a task describes itself: to the command line (name, help), to the runner (walk,
/// prediction file) and in its report (algorithm, missing-prediction note).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskInfo {
    /// The name on the command line and in reports (`edges`); also the registry's key.
    pub name: &'static str,
    /// One line for `camsim eval --help`: what is scored against what, and the metric.
    pub summary: &'static str,
    /// camsim's built-in method, as the report's `source` names it (`camsim <algorithm>`).
    pub algorithm: &'static str,
    /// The file a predictions folder holds per key: `PRED/KEY/<prediction_file>`.
    pub prediction_file: &'static str,
    /// Other formats the task reads in its place (`flow_kitti.png` for `flow.flo`); a key
    /// with any of them is not missing.
    pub alternative_files: &'static [&'static str],
    /// The rest of the note when some keys had no prediction file, after their count:
    /// `"frame(s) had no edges.png: scored as empty maps"`.
    pub missing_note: &'static str,
    /// Frames, frames and pairs, pairs, or sequences.
    pub walk: Walk,
    /// True when `--predictions` names one file for the whole dataset (the COCO results
    /// JSON of the detection task) rather than a folder mirroring the dataset; the task's
    /// [`Task::start`] reads it, and nothing is looked up per key.
    pub one_file: bool,
    /// camsim's built-in methods that `--method` chooses between, the first the default;
    /// empty when the task has one, named by `algorithm`.
    pub methods: &'static [MethodInfo],
}

/// One of a task's built-in methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MethodInfo {
    /// The name `--method` takes (`horn-schunck`).
    pub name: &'static str,
    /// What the report's `source` calls it (`camsim <algorithm>`).
    pub algorithm: &'static str,
}

impl TaskInfo {
    /// The built-in method `--method` names (None: the default), or a usage error listing
    /// the task's methods.
    pub fn method(&self, requested: Option<&str>) -> Result<Option<MethodInfo>> {
        match (requested, self.methods.first()) {
            (None, first) => Ok(first.copied()),
            (Some(name), _) => self
                .methods
                .iter()
                .find(|m| m.name == name)
                .copied()
                .map(Some)
                .ok_or_else(|| {
                    let known: Vec<&str> = self.methods.iter().map(|m| m.name).collect();
                    crate::error::Error::Usage(if known.is_empty() {
                        format!(
                            "--method {name}: the {} task has one built-in method ({}), so --method is not taken",
                            self.name, self.algorithm
                        )
                    } else {
                        format!(
                            "--method {name}: the {} task's methods are {}",
                            self.name,
                            known.join(", ")
                        )
                    })
                }),
        }
    }
}

/// The task-specific part of a report; the runner adds the common fields (task, source,
/// dataset, frame and pair counts, files, notes).
#[derive(Clone, Debug)]
pub struct Scores {
    /// The one figure the task is summarised by.
    pub headline: Headline,
    /// Every figure of the task (`metrics.json`'s `metrics`).
    pub metrics: serde_json::Value,
    /// Rows `(metric, value)` of `metrics.md`'s table.
    pub table: Vec<(String, String)>,
}

/// One evaluation task. Implement it in one file under `src/eval/`, then add one line to
/// [`super::registry::TASKS`]. The runner calls, in order: [`Task::start`] once,
/// [`Task::frame`] for every frame in key order, [`Task::pair`] for every pair of
/// consecutive frames (right after the pair's second frame, unless the walk is
/// [`Walk::Frames`]), and [`Task::finish`] once. Hooks record files, notes and missing
/// predictions through the [`Context`]; their order is the order they appear in the report.
pub trait Task: Sync {
    /// What [`Task::frame`] keeps of a frame for [`Task::pair`] (detections, features);
    /// `()` when the task does not pair frames.
    type Frame;
    /// The running totals, built by [`Task::start`] (by default `State::default()`) and
    /// consumed by [`Task::finish`].
    type State: Default;

    /// Name, help, walk and prediction file.
    fn info(&self) -> TaskInfo;

    /// Builds the running totals before the first frame (a task whose scoring depends on
    /// the whole set of predictions reads them here, as the edge sweep reads the levels).
    /// The default starts from `State::default()`.
    fn start(&self, _dataset: &EvalDataset, _cx: &mut Context<'_>) -> Result<Self::State> {
        Ok(Self::State::default())
    }

    /// Runs camsim's method on (or reads the predictions of) frame number `index`, scores
    /// what can be scored per frame, and returns what [`Task::pair`] needs of it.
    fn frame(
        &self,
        cx: &mut Context<'_>,
        state: &mut Self::State,
        index: usize,
        frame: &EvalFrame,
        data: &FrameData,
    ) -> Result<Self::Frame>;

    /// Scores sequence number `index` (walk [`Walk::Sequences`]) from what [`Task::frame`]
    /// kept of each of its frames, in order. The default does nothing.
    fn sequence(
        &self,
        _cx: &mut Context<'_>,
        _state: &mut Self::State,
        _index: usize,
        _sequence: &EvalSequence,
        _frames: Vec<Self::Frame>,
    ) -> Result<()> {
        Ok(())
    }

    /// Scores pair number `index` of consecutive frames `a` and `b`. The default does nothing.
    fn pair(
        &self,
        _cx: &mut Context<'_>,
        _state: &mut Self::State,
        _index: usize,
        _a: Visit<'_, Self::Frame>,
        _b: Visit<'_, Self::Frame>,
    ) -> Result<()> {
        Ok(())
    }

    /// Turns the totals into the report's figures, writing the plots through `cx`.
    fn finish(&self, cx: &mut Context<'_>, state: Self::State) -> Result<Scores>;
}

/// What a task's hooks see of the run: the predictions folder, the output folder, the
/// overlay budget; what they record: files written, notes, missing predictions.
#[derive(Debug)]
pub struct Context<'a> {
    predictions: Option<&'a Path>,
    method: Option<MethodInfo>,
    model: Option<&'a Path>,
    out: &'a Path,
    overlays: usize,
    files: Vec<String>,
    notes: Vec<String>,
    missing: usize,
}

impl<'a> Context<'a> {
    /// A context writing into `out`, reading predictions from `predictions` (None: camsim's
    /// method), with at most `overlays` overlay images.
    pub fn new(predictions: Option<&'a Path>, out: &'a Path, overlays: usize) -> Self {
        Self {
            predictions,
            method: None,
            model: None,
            out,
            overlays,
            files: Vec::new(),
            notes: Vec::new(),
            missing: 0,
        }
    }

    /// The predictions folder, or None when camsim's own method runs.
    pub fn predictions(&self) -> Option<&'a Path> {
        self.predictions
    }

    /// The context with camsim's built-in method `method` chosen (see [`TaskInfo::method`]).
    pub fn with_method(mut self, method: Option<MethodInfo>) -> Self {
        self.method = method;
        self
    }

    /// The context with the trained model file `--model` names (a task whose built-in
    /// method is learnt, such as detection's, loads it).
    pub fn with_model(mut self, model: Option<&'a Path>) -> Self {
        self.model = model;
        self
    }

    /// The model file given with `--model`, if any.
    pub fn model(&self) -> Option<&'a Path> {
        self.model
    }

    /// The built-in method chosen with `--method` (or the task's default), None for a task
    /// with one method.
    pub fn method(&self) -> Option<MethodInfo> {
        self.method
    }

    /// `PRED/KEY/FILE` when scoring predictions, else None.
    pub fn prediction_path(&self, key: &str, file: &str) -> Option<PathBuf> {
        self.predictions.map(|p| p.join(key).join(file))
    }

    /// The output folder.
    pub fn out(&self) -> &'a Path {
        self.out
    }

    /// True when frame (or pair) number `index` gets an overlay image: the first
    /// `--overlays` of them, in order.
    pub fn wants_overlay(&self, index: usize) -> bool {
        index < self.overlays
    }

    /// Writes `overlay` as the overlay image of the frame (or pair starting at the frame)
    /// `key` ([`overlay_file`]) and lists it in the report.
    pub fn save_overlay(&mut self, key: &str, overlay: &Overlay) -> Result<()> {
        let name = overlay_file(key);
        overlay.save(&self.out.join(&name))?;
        self.files.push(name);
        Ok(())
    }

    /// Writes the file `name` of the output folder with `write` (given its path) and lists
    /// it in the report.
    pub fn write_file(&mut self, name: &str, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
        write(&self.out.join(name))?;
        self.files.push(name.to_string());
        Ok(())
    }

    /// Adds a remark to the report (what was skipped and why).
    pub fn note(&mut self, note: impl Into<String>) {
        self.notes.push(note.into());
    }

    /// Counts one frame (or pair) whose prediction file is missing: it is scored as no
    /// prediction, and the report says how many ([`TaskInfo::missing_note`]).
    pub fn missing(&mut self) {
        self.missing += 1;
    }

    /// How many predictions were counted missing so far.
    pub fn missing_count(&self) -> usize {
        self.missing
    }

    /// The files and notes recorded, in order.
    pub fn into_records(self) -> (Vec<String>, Vec<String>) {
        (self.files, self.notes)
    }
}

/// The overlay image of the frame (or pair starting at the frame) `key`: `overlay_KEY.png`
/// with the key's `/` as `_`.
pub fn overlay_file(key: &str) -> String {
    format!("overlay_{}.png", key.replace('/', "_"))
}
