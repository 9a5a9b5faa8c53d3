//! What an evaluation writes: `metrics.json` (every figure, machine-readable, with one
//! headline figure per task so runs can be compared) and `metrics.md` (the same as a
//! Markdown table), beside the task's plots and overlays.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::image::io::write_atomic;

/// The one figure a task is summarised by (higher is better), and how many items it is a
/// fraction of, so a comparison can state its binomial standard error
/// `sqrt(v (1 - v) / count)`.
#[derive(Clone, Debug, Serialize)]
pub struct Headline {
    /// Metric name (`ods_f`, `f_at_3px`, ...).
    pub name: String,
    /// Its value, in `[0, 1]`.
    pub value: f64,
    /// The number of items it is a fraction of.
    pub count: usize,
}

/// The result of one task over one dataset.
#[derive(Clone, Debug, Serialize)]
pub struct TaskReport {
    /// `edges`, `corners`, ...
    pub task: String,
    /// `camsim <algorithm>` or `predictions <folder>`.
    pub source: String,
    /// The dataset folder.
    pub dataset: String,
    /// Frames scored.
    pub frames: usize,
    /// Frame pairs scored (pairwise tasks), else 0.
    pub pairs: usize,
    /// The headline figure.
    pub headline: Headline,
    /// Every figure of the task, task-specific.
    pub metrics: serde_json::Value,
    /// Rows `(metric, value)` of the Markdown table.
    #[serde(skip)]
    pub table: Vec<(String, String)>,
    /// Files written beside `metrics.json` (plots, overlays), relative to the output folder.
    pub files: Vec<String>,
    /// Remarks (what was skipped and why).
    pub notes: Vec<String>,
}

impl TaskReport {
    /// Writes `metrics.json` and `metrics.md` into `out`; returns their paths.
    pub fn write(&self, out: &Path) -> Result<Vec<PathBuf>> {
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let json = serde_json::to_string_pretty(self).map_err(|e| Error::Encode {
            path: "metrics.json".into(),
            message: e.to_string(),
        })?;
        let json_path = out.join("metrics.json");
        write_atomic(&json_path, json.as_bytes())?;
        let md_path = out.join("metrics.md");
        write_atomic(&md_path, self.markdown().as_bytes())?;
        Ok(vec![json_path, md_path])
    }

    /// The Markdown page: a title, what was scored, the table, the files and the notes.
    pub fn markdown(&self) -> String {
        let mut s = format!("# camsim eval {}\n\n", self.task);
        s += &format!(
            "- source: {}\n- dataset: `{}`\n- frames: {}",
            self.source, self.dataset, self.frames
        );
        if self.pairs > 0 {
            s += &format!(", pairs: {}", self.pairs);
        }
        s += "\n\n| metric | value |\n|---|---|\n";
        for (k, v) in &self.table {
            s += &format!("| {k} | {v} |\n");
        }
        if !self.files.is_empty() {
            s += "\nFiles: ";
            s += &self
                .files
                .iter()
                .map(|f| format!("[{f}]({f})"))
                .collect::<Vec<_>>()
                .join(", ");
            s += "\n";
        }
        for n in &self.notes {
            s += &format!("\n> {n}\n");
        }
        s
    }
}

/// `value` with 3 decimals, or `n/a` for NaN.
pub fn fmt3(value: f64) -> String {
    if value.is_finite() {
        format!("{value:.3}")
    } else {
        "n/a".into()
    }
}
