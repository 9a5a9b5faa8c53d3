//! Exports of a loaded [`Scene`] to other renderers, as an external check of camsim's
//! renders.
//!
//! * [`mitsuba`]: the scene as a Mitsuba 3 XML scene (`scene.xml`, PLY meshes, textures)
//!   that renders the same scene radiance as camsim's `radiance.exr`. What Mitsuba cannot
//!   do (motion blur, rolling shutter, distortion, diffraction, the sensor, ...) is listed in
//!   [`ExportReport::not_exported`], never silently dropped.
//!
//! The exporters take the scene as loaded: the CLI applies `--width/--height`
//! ([`crate::camera::Camera::with_resolution`]) before exporting.

pub mod mitsuba;
pub mod mitsuba_material;
pub mod mitsuba_mesh;
pub mod xml;

pub use mitsuba::export_mitsuba;

use serde::Serialize;
use std::path::PathBuf;

/// Choices of an export.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExportOptions {
    /// Samples per pixel written as the `spp` default (`None`: the scene's `[render] spp`).
    pub spp: Option<u32>,
    /// Path segments written as the `max_depth` default (`None`: the scene's `[render]
    /// max_depth`; 1 = directly visible emitters only, as in Mitsuba).
    pub max_depth: Option<u32>,
    /// The frame exported: moving objects and the camera are placed where their motion puts
    /// them at this frame's time `t_k` ([`crate::scene::RenderSettings::frame_time_s`]).
    pub frame: u32,
    /// Width and height (texels) of the images that procedural textures without a Mitsuba
    /// equivalent (grid, noise) are baked into.
    pub bake_size: u32,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            spp: None,
            max_depth: None,
            frame: 0,
            bake_size: 1024,
        }
    }
}

/// One shape of the exported scene, in the order of the exported file's shapes (so that,
/// with the scene loaded by `mi.load_file(path, optimize=False)`, which keeps Mitsuba from
/// merging shapes that share a BSDF, a `shape_index` AOV maps to camsim instance ids).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShapeRecord {
    /// The shape's id in the exported scene.
    pub id: String,
    /// camsim instance id (1-based, as in `truth.exr`).
    pub instance_id: u32,
    /// camsim class id.
    pub class_id: u32,
    /// Index into [`crate::scene::Scene::materials`].
    pub material_id: u32,
    /// The mesh file, relative to the export folder.
    pub file: PathBuf,
}

/// What an export wrote and what it could not express.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ExportReport {
    /// Every file written (absolute or relative as the export folder was given).
    pub files: Vec<PathBuf>,
    /// Features of the scene the target renderer cannot reproduce, one line each:
    /// `"motion blur (...)"`.
    pub not_exported: Vec<String>,
    /// Textures baked to images because the target has no equivalent, one line each.
    pub baked: Vec<String>,
    /// The shapes, in the exported scene's order.
    pub shapes: Vec<ShapeRecord>,
}
