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
//! `integrator::truth` -> `frame::bundle` (the frame's truth files). Then
//! `vision::gray::GrayImage::from_rgb8(image.png)` -> `vision::*` (detections) ->
//! `metrics::*(detections, truth)` -> `eval::report` (JSON, Markdown, plots, overlays).
//!
//! ## Use as a library
//!
//! Everything the `camsim` command does is a library call; the command line itself (clap,
//! progress bars) is behind the default `cli` feature, so `default-features = false` gives
//! the library alone. The main types are re-exported here. Render a scene to arrays:
//!
//! ```no_run
//! use camsim::{Scene, accel::Bvh};
//!
//! let mut scene: Scene = camsim::scene::load("scenes/cornell.toml".as_ref())?;
//! scene.camera = scene.camera.with_resolution(128, 96); // same lens, fewer pixels
//! let bvh = Bvh::build(&scene.geometry);
//! let frame = camsim::render_frame(&scene, &bvh, &camsim::progress::Silent);
//! // Scene radiance in nits (linear Rec.709 RGB), row-major, row 0 at the top.
//! let nits: Vec<f32> = frame.film.radiance.iter().map(|&p| camsim::math::luminance(p)).collect();
//! println!("{} x {} pixels, f/{}", frame.film.width, frame.film.height, frame.imaging.settings.f_number);
//! # let _ = nits;
//! # Ok::<(), camsim::Error>(())
//! ```
//!
//! `examples/` holds three short programs: `render_in_memory` (the above), `labelled_frame`
//! (one frame with its ground truth: depth, instance ids, motion, boxes) and `score_corners`
//! (a detector scored against that truth with [`metrics`]).

#![warn(missing_docs)]

pub mod accel;
pub mod camera;
pub mod dataset;
pub mod error;
pub mod eval;
pub mod export;
pub mod film;
pub mod frame;
pub mod geometry;
pub mod image;
pub mod input;
pub mod integrator;
pub mod learn;
pub mod light;
pub mod material;
pub mod math;
pub mod metrics;
pub mod motion;
pub mod progress;
pub mod random;
pub mod report;
pub mod scene;
pub mod sensor;
pub mod truth;
pub mod vision;

pub use camera::Camera;
pub use dataset::run::{GenerateOptions, GenerateReport, generate};
pub use dataset::spec::DatasetSpec;
pub use error::{Error, Result};
pub use eval::{EvalOptions, Task, run as evaluate};
pub use frame::labelled::{LabelledFrame, render_labelled_frame};
pub use frame::truth::FrameTruth;
pub use frame::{Frame, render_frame, render_frame_at};
pub use progress::Progress;
pub use scene::Scene;
pub use sensor::SensorConfig;
