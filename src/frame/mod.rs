//! The frame pipeline: one frame through the whole camera, as one library call that the
//! command line, the dataset generator, studies and any user program share.
//!
//! - [`render_frame_at`]: meter ([`meter`]), choose the exposure, path-trace the scene
//!   radiance through the lens and form the sensor-plane image (camera equation), then
//!   capture it with the sensor: a [`Frame`] in memory.
//! - [`truth::FrameTruth`]: the frame's ground truth (truth pass, motion fields, per-object
//!   labels, boundary maps), in memory; [`labelled::render_labelled_frame`] gives both.
//! - [`bundle`]: the frame folder, the only writer and reader of its files ([`names`] lists
//!   them); [`colour`] and [`truth`] turn a frame into the images and records it holds.
//! - [`sequence::render_sequence`]: the frames of a scene rendered and written one by one,
//!   each frame folder atomically, with the sequence's COCO file ([`annotations`],
//!   [`coco`]) built from the labels in memory.
//!
//! When the exposure mode chooses the f-number of a thin lens (shutter priority, program),
//! the depth of field depends on the meter's decision, so the scene is first metered on a
//! quick pre-render ([`meter::pre_render`]: a quarter of the resolution, 8 samples per pixel,
//! pinhole), and so is a moving scene whose mode chooses the shutter time (which sets the
//! motion blur); otherwise the final render itself is metered, since exposure does not change
//! the radiance.

pub mod annotations;
pub mod bundle;
pub mod coco;
pub mod coco_merge;
pub mod colour;
pub mod labelled;
pub mod meter;
pub mod names;
pub mod sequence;
pub mod truth;
pub mod truth_sheet;

use crate::accel::Bvh;
use crate::camera::Camera;
use crate::camera::diffraction::diffract_rgb;
use crate::camera::exposure::{ExposureChoice, ExposureMode};
use crate::camera::imaging::Imaging;
use crate::film::Film;
use crate::integrator::path::PathTracer;
use crate::math::Vec3;
use crate::progress::Progress;
use crate::scene::Scene;
use crate::sensor::noise::CaptureSettings;
use crate::sensor::pipeline::{Raw, capture_frame};

/// A rendered frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The camera as used (the scene's; a thin lens renders at the f-number of
    /// `choice.settings`, the frame's one home of the exposure settings).
    pub camera: Camera,
    /// Scene radiance through the lens, RGB nits, with per-pixel variance.
    pub film: Film,
    /// What the exposure program decided: `choice.settings` holds the frame's f-number,
    /// shutter time and ISO, chosen once; the rays, the camera equation, diffraction, the
    /// sensor and camera.json all read them from here.
    pub choice: ExposureChoice,
    /// The image formation with the chosen settings.
    pub imaging: Imaging,
    /// Sensor-plane illuminance per pixel, RGB scaled so that luminance is in lux.
    pub irradiance: Vec<Vec3>,
    /// The sensor's digital numbers, unless the sensor is ideal.
    pub raw: Option<Raw>,
}

/// Renders frame 0 of `scene` through its camera. `progress` receives finished pixels of the
/// main render ([`Progress::advance`]).
pub fn render_frame(scene: &Scene, bvh: &Bvh, progress: &dyn Progress) -> Frame {
    render_frame_at(scene, bvh, 0, progress)
}

/// Whether frame rendering meters a pre-render ([`meter::pre_render`]) rather than the final
/// render: when the exposure chooses the f-number of a thin lens, or the shutter time of a
/// scene that moves.
pub fn meters_pre_render(scene: &Scene) -> bool {
    let camera = &scene.camera;
    let program = camera.exposure;
    let chooses_t = !matches!(program.mode, ExposureMode::Manual | ExposureMode::ShutterPriority);
    (camera.thin_lens.is_some() && program.chooses_f_number()) || (scene.has_motion() && chooses_t)
}

/// Renders frame `k` (at `t_k = k / frame_rate`) of `scene`: samples spread over the shutter
/// interval, so moving objects and a moving camera blur. `progress` receives finished pixels
/// of the main render.
pub fn render_frame_at(scene: &Scene, bvh: &Bvh, k: u32, progress: &dyn Progress) -> Frame {
    let camera = scene.camera.clone();
    let program = camera.exposure;
    let frame_time_s = scene.render.frame_time_s(k);
    let pre_metered = meters_pre_render(scene)
        .then(|| meter::pre_render(scene, bvh, k, meter::DEFAULT_SPP, meter::DEFAULT_SCALE).choose(&program, &camera));
    // Before metering, the shutter time is known only in manual and shutter priority; the
    // f-number only in manual and aperture priority (where a thin lens's mode chooses it, the
    // pre-render's meter chose it; a pinhole ignores it).
    let shutter_s = pre_metered.map_or(program.given.shutter_s, |c| c.settings.shutter_s);
    let f_number = program
        .kept_f_number()
        .or(pre_metered.map(|c| c.settings.f_number))
        .unwrap_or(program.given.f_number);
    let tracer = PathTracer::new(scene, bvh, scene.render.max_depth)
        .with_time(frame_time_s, if scene.has_motion() { shutter_s } else { 0.0 })
        .with_f_number(f_number);
    let film = tracer.render(&scene.render, &|n| progress.advance(n));
    let choice = pre_metered.unwrap_or_else(|| program.choose(&camera, &film.radiance, film.width, film.height));
    debug_assert!(
        camera.thin_lens.is_none() || choice.settings.f_number == f_number,
        "the rays and the exposure use one f-number"
    );
    let imaging = program.imaging(choice.settings);
    let mut irradiance = imaging.irradiance(&camera, &film);
    if camera.diffraction {
        let (w, h) = (film.width as usize, film.height as usize);
        irradiance = diffract_rgb(
            &irradiance,
            w,
            h,
            choice.settings.f_number,
            camera.pixel_pitch_um() as f64,
        );
    }
    let raw = (!scene.sensor.is_ideal()).then(|| {
        let exposure = imaging.exposure(&irradiance);
        let settings = CaptureSettings {
            iso: choice.settings.iso,
            exposure_time_s: choice.settings.shutter_s,
            frame_index: k as u64,
            seed: scene.render.seed,
        };
        capture_frame(
            &scene.sensor,
            &exposure,
            film.width as usize,
            film.height as usize,
            camera.pixel_pitch_um() as f64,
            &settings,
        )
    });
    Frame {
        camera,
        film,
        choice,
        imaging,
        irradiance,
        raw,
    }
}
