//! Scenes: the file schema ([`desc`]), the loader with all validation ([`load`](mod@load)), meshes,
//! textures, and the loaded, world-space [`Scene`] the renderer consumes.

pub mod asset_error;
pub mod build;
pub mod camera_load;
pub mod desc;
pub mod gltf;
pub mod limits;
pub mod load;
pub mod mesh;
pub mod obj;
pub mod sensor_load;
pub mod surface;
pub mod texture;
pub mod validate;

use crate::camera::Camera;
use crate::light::{EmissiveTriangle, Light};
use crate::math::{Vec2, Vec3};
pub use load::{load, load_desc, load_str};
use std::path::PathBuf;
pub use surface::SurfaceMaterial;

/// Sampling settings of a render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Samples per pixel.
    pub spp: u32,
    /// Maximum number of path segments from the camera (1: directly visible emitters only).
    pub max_depth: u32,
    /// Seed of every random number.
    pub seed: u64,
    /// Frames per second of a sequence; frame k is at `t_k = k / frame_rate` seconds.
    pub frame_rate: f64,
    /// Number of frames rendered.
    pub frames: u32,
}

impl RenderSettings {
    /// Time of frame `k`, seconds.
    pub fn frame_time_s(&self, k: u32) -> f64 {
        k as f64 / self.frame_rate
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            spp: 64,
            max_depth: 8,
            seed: 0,
            frame_rate: 30.0,
            frames: 1,
        }
    }
}

/// One object of the scene file (one `[[object]]`, or the quad of an area light).
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    /// Name from the file (or `object_N` / `light_N`).
    pub name: String,
    /// Class name for labels.
    pub class: String,
    /// Instance id: 1-based in file order (objects first, then area lights); 0 means background.
    pub instance_id: u32,
    /// Class id: 1-based index of the class name in order of first appearance; 0 = background.
    pub class_id: u32,
    /// The triangles of this instance: `triangles[range]`.
    pub triangles: std::ops::Range<u32>,
    /// Keyframed motion: when set, the instance's triangles are stored in object space and
    /// placed in the world by `motion.transform(time)`.
    pub motion: Option<crate::motion::Keyframes>,
    /// Keypoints given in the scene file, in the same space as the triangles (world space, or
    /// object space for a moving instance). The mesh's corners are added by the truth pass.
    pub keypoints: Vec<Vec3>,
}

/// One world-space triangle with its attributes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Vertex indices into [`Geometry::positions`] (and normals/uvs).
    pub vertices: [u32; 3],
    /// Index into [`Scene::instances`].
    pub instance: u32,
    /// Index into [`Scene::materials`].
    pub material: u32,
    /// Index into [`Scene::emitters`], or `u32::MAX` when the triangle does not emit.
    pub emitter: u32,
    /// Whether per-vertex normals are interpolated (else the geometric normal is used).
    pub smooth: bool,
    /// Whether the triangle belongs to a moving instance (stored in object space).
    pub moving: bool,
}

/// All triangles of the scene, flattened to world space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    /// Vertex positions, metres.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals (one per position; the face normal where the mesh had none).
    pub normals: Vec<Vec3>,
    /// Texture coordinates (one per position; zero where the mesh had none).
    pub uvs: Vec<Vec2>,
    /// The triangles.
    pub triangles: Vec<Triangle>,
}

impl Geometry {
    /// The three vertex positions of triangle `i`.
    #[inline]
    pub fn triangle_positions(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[i].vertices;
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }
}

/// A loaded scene: everything in world space, validated.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The file it came from (for messages); `<memory>` for scenes built in code.
    pub source: PathBuf,
    /// The camera.
    pub camera: Camera,
    /// The image sensor.
    pub sensor: crate::sensor::SensorConfig,
    /// Sampling settings.
    pub render: RenderSettings,
    /// The triangles.
    pub geometry: Geometry,
    /// The objects, indexed by [`Triangle::instance`].
    pub instances: Vec<Instance>,
    /// Class names; class id `k` is `classes[k - 1]`.
    pub classes: Vec<String>,
    /// Materials, indexed by [`Triangle::material`].
    pub materials: Vec<SurfaceMaterial>,
    /// Point, spot, sun and environment lights.
    pub lights: Vec<Light>,
    /// Emitting triangles (area lights and emissive meshes).
    pub emitters: Vec<EmissiveTriangle>,
    /// Non-fatal findings of the loader (dropped degenerate triangles, skipped primitives).
    pub warnings: Vec<String>,
}

impl Scene {
    /// Axis-aligned bounds of all geometry `(min, max)`; zero for an empty scene.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut it = self.geometry.positions.iter();
        let Some(first) = it.next() else {
            return (Vec3::ZERO, Vec3::ZERO);
        };
        it.fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
    }

    /// True when any object or the camera moves.
    pub fn has_motion(&self) -> bool {
        self.camera.motion.is_some() || self.instances.iter().any(|i| i.motion.is_some())
    }

    /// Radius of a sphere around the bounds' centre that holds the scene and the camera.
    pub fn radius(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let c = 0.5 * (lo + hi);
        (0.5 * (hi - lo).length())
            .max((self.camera.position - c).length())
            .max(1e-3)
    }
}
