//! Datasets: the procedural scene generator with sharding, resume and a manifest. Each
//! frame is written by the frame pipeline ([`crate::frame`]: the frame bundle, COCO).

pub mod appearance;
pub mod generate;
pub mod lock;
pub mod manifest;
pub mod run;
pub mod shard;
pub mod spec;
pub mod verify;
