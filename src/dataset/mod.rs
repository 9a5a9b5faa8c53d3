//! Datasets: the frame bundle (every file a labelled frame produces), the COCO writer, and
//! the procedural scene generator with sharding, resume and a manifest.

pub mod appearance;
pub mod bundle;
pub mod coco;
pub mod draws;
pub mod generate;
pub mod lock;
pub mod manifest;
pub mod run;
pub mod shard;
pub mod spec;
pub mod spec_load;
pub mod verify;
