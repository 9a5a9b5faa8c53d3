//! # camsim
//!
//! A physically based camera and ground-truth simulator for computer vision: scenes from
//! TOML files, OBJ and glTF, a BVH path tracer (obvhs) with photometric lights, the physical
//! camera and image sensor, exact ground truth, the classical vision algorithms
//! ([`vision`]) and their scoring against that truth ([`metrics`], [`eval`]).
//!
//! ## Conventions (used everywhere, never deviated from)
//!
//! - **Units**: metres for scene geometry; millimetres for focal length, sensor size and
//!   circle of confusion; micrometres for pixel pitch; seconds for time; degrees in files,
//!   radians in code.
//! - **World frame**: right-handed, +y up (glTF's). **Camera frame**: OpenCV's (x right,
//!   y down, z forward). Extrinsics are OpenCV world -> camera `R | t`.
//! - **Pixels**: the top-left pixel's centre is (0, 0); u = column (right), v = row (down).
//!   `K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`; a centred principal point is `cx = (W-1)/2`.
//! - **Radiometry**: linear RGB with Rec.709/sRGB primaries, scaled so that luminance
//!   `Y = 0.2126 R + 0.7152 G + 0.0722 B` is in cd/m² (nits). Point and spot intensity in
//!   candela, sun illuminance in lux, area and environment luminance in nits.
//! - **Depth**: `depth_z` is planar distance along the optical axis, `range` the distance
//!   along the ray, both in metres; never a bare "depth".
//! - **Texture coordinates**: (0, 0) at the bottom-left of an image, v up.
//! - **Rotations in files**: `rotate_deg = [x, y, z]` rotates about the fixed world axes X,
//!   then Y, then Z (`R = Rz Ry Rx`), counter-clockwise looking down each axis.
//! - **Randomness**: every random number derives from (scene seed, pixel, sample,
//!   dimension); the same inputs give bit-identical files for any thread count.
//!
//! ## Data flow
//!
//! `scene::load(path) -> Scene` -> `accel::Bvh::build(&scene.geometry)` ->
//! `camera.generate_ray(pixel)` -> `integrator::path::PathTracer::render(...) -> Film`
//! (scene radiance in nits, with per-pixel variance) -> `image::io` (EXR, PNG); beside it
//! `integrator::truth` -> `dataset::bundle` (the frame's truth files). Then
//! `vision::gray::GrayImage::from_rgb8(image.png)` -> `vision::*` (detections) ->
//! `metrics::*(detections, truth)` -> `eval::report` (JSON, Markdown, plots, overlays).

pub mod accel;
pub mod camera;
pub mod cli;
pub mod dataset;
pub mod error;
pub mod eval;
pub mod export;
pub mod film;
pub mod frame;
pub mod image;
pub mod input;
pub mod integrator;
pub mod light;
pub mod material;
pub mod math;
pub mod metrics;
pub mod motion;
pub mod progress;
pub mod report;
pub mod sampler;
pub mod scene;
pub mod sensor;
pub mod truth;
pub mod vision;

pub use error::{Error, Result};
