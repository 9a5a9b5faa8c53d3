//! The pre-render the light meter reads: a quick, small pinhole render of the scene. Every
//! metering before the final render goes through [`pre_render`]: a frame whose exposure mode
//! chooses the f-number of a thin lens or the shutter time of a moving scene
//! ([`super::render_frame_at`]), `camsim meter`, and so the dataset generator.
//!
//! A pinhole has no depth of field, so the meter sees the scene before the aperture is
//! known; the shutter is closed (no motion blur), so it sees it before the shutter time is
//! known. A camera's meter works from a similar low-resolution image of the whole scene.

use crate::accel::Bvh;
use crate::camera::Camera;
use crate::camera::exposure::ExposureChoice;
use crate::camera::program::ExposureProgram;
use crate::film::Film;
use crate::integrator::path::PathTracer;
use crate::scene::{RenderSettings, Scene};

/// Samples per pixel of the pre-render a frame meters on.
pub const DEFAULT_SPP: u32 = 8;

/// The pre-render's resolution as a fraction of the scene's, for a frame's metering.
pub const DEFAULT_SCALE: f64 = 0.25;

/// The smallest pre-render side, pixels (unless the image itself is smaller).
pub const MIN_SIDE_PX: u32 = 16;

/// A pre-render: scene radiance through a pinhole version of the scene's camera.
#[derive(Clone, Debug)]
pub struct PreRender {
    /// The pinhole camera it was rendered through (the scene's, at the pre-render size).
    pub camera: Camera,
    /// Its samples per pixel.
    pub spp: u32,
    /// Scene radiance, RGB nits.
    pub film: Film,
}

impl PreRender {
    /// What `program` chooses for `camera` (the full-size camera of the frame) when it meters
    /// this pre-render.
    pub fn choose(&self, program: &ExposureProgram, camera: &Camera) -> ExposureChoice {
        program.choose(camera, &self.film.radiance, self.film.width, self.film.height)
    }
}

/// The pre-render size for a `width` x `height` image at `scale`: each side `scale` times the
/// scene's (rounded down), at least [`MIN_SIDE_PX`] and at most the scene's.
pub fn pre_render_size(width: u32, height: u32, scale: f64) -> (u32, u32) {
    let side = |n: u32| ((n as f64 * scale) as u32).max(MIN_SIDE_PX).min(n);
    (side(width), side(height))
}

/// Renders frame `k` of `scene` (at `t_k`, shutter closed) through a pinhole version of its
/// camera at `scale` of its resolution ([`pre_render_size`]), `spp` samples per pixel, the
/// scene's max depth and seed.
pub fn pre_render(scene: &Scene, bvh: &Bvh, k: u32, spp: u32, scale: f64) -> PreRender {
    let (w, h) = pre_render_size(scene.camera.width, scene.camera.height, scale);
    let mut camera = scene.camera.with_resolution(w, h);
    camera.thin_lens = None;
    let settings = RenderSettings { spp, ..scene.render };
    let film = PathTracer::new(scene, bvh, scene.render.max_depth)
        .with_camera(camera.clone())
        .with_time(scene.render.frame_time_s(k), 0.0)
        .render(&settings, &|_: u64| {});
    PreRender { camera, spp, film }
}
