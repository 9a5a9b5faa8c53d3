//! Metrics: how well a result agrees with the ground truth, one file per task, each following
//! the field's standard protocol (BSDS boundaries, HPatches repeatability, SuperPoint's
//! homography accuracy, ...). Pure data in, scores out: they know nothing of images on disk
//! or of the algorithms that made the predictions.

pub mod detection;
pub mod detection_breakdown;
pub mod detection_summary;
pub mod detection_voc;
pub mod edge_summary;
pub mod edges;
pub mod error;
pub mod features;
pub mod flow;
pub mod geometry;
pub mod lines;
pub mod matching;
pub mod pr;
pub mod regions;
pub mod thin;
pub mod tracking;
pub mod tracking_breakdown;
