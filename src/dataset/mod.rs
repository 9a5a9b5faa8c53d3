//! Datasets: the frame bundle (every file a labelled frame produces), the COCO writer, and
//! the procedural scene generator with sharding, resume and a manifest.

pub mod bundle;
pub mod generate;
pub mod manifest;
pub mod run;
pub mod shard;
pub mod spec;
pub mod verify;
