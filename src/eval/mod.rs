//! Evaluation: runs a task over a dataset (camsim's algorithm from [`crate::vision`], or
//! another tool's predictions read by [`predictions`]) and scores it against the ground truth
//! with the field's standard metric ([`crate::metrics`]). One file per task, each a
//! [`Task`]; [`runner`] holds the skeleton they share and [`registry`] lists them. The
//! formats and protocols are in `docs/evaluation.md`, with the steps to add a task.

pub mod coco_results;
pub mod dataset;
pub mod detection;
pub mod detection_physics;
pub mod detection_plots;
pub mod edges;
pub mod flow;
pub mod homography;
pub mod labelled_images;
pub mod lines;
pub mod matches;
pub mod points;
pub mod predictions;
pub mod registry;
pub mod report;
pub mod runner;
pub mod task;
pub mod template;
pub mod tracks;

pub use registry::{TASKS, find};
pub use report::TaskReport;
pub use runner::{AnyTask, EvalOptions, run};
pub use task::{Context, MethodInfo, Scores, Task, TaskInfo, Walk};
