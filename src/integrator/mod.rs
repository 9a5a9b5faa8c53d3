//! Integrators: [`path`] computes scene radiance; [`truth`] is the deterministic
//! ground-truth pass (depth, normals, labels, coverage, motion fields).

pub mod light_sampler;
pub mod path;
pub mod surface;
pub mod truth;
pub mod world;
