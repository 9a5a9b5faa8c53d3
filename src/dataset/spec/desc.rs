//! The serde schema of dataset files (`DATASET.toml`), documented for users in
//! `docs/datasets.md`: every value spanned, unknown keys rejected. The checks that turn it into
//! a [`super::DatasetSpec`] are in [`super::load`](mod@super::load). Ranges are `[lo, hi]`.

use crate::scene::desc::Sp;
use serde::Deserialize;

/// The whole dataset file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetDesc {
    /// `[dataset]`.
    pub dataset: Option<Sp<DatasetTable>>,
    /// `[camera]`.
    pub camera: Option<Sp<CameraTable>>,
    /// `[objects]`.
    pub objects: Option<Sp<ObjectsTable>>,
    /// `[materials]`.
    pub materials: Option<Sp<MaterialsTable>>,
    /// `[lighting]`.
    pub lighting: Option<Sp<LightingTable>>,
    /// `[sensor]`.
    pub sensor: Option<Sp<SensorTable>>,
    /// `[distractors]`.
    pub distractors: Option<Sp<DistractorsTable>>,
    /// `[background]`.
    pub background: Option<Sp<BackgroundTable>>,
}

/// `[dataset]`: size and sampling of the dataset.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetTable {
    /// Seed of every draw, 0 to 2^63 - 1 (default 0).
    pub seed: Option<Sp<i64>>,
    /// Number of sequences N (default 4).
    pub sequences: Option<Sp<i64>>,
    /// Frames per sequence M (default 8).
    pub frames_per_sequence: Option<Sp<i64>>,
    /// Image width, pixels (default 320).
    pub width: Option<Sp<i64>>,
    /// Image height, pixels (default 240).
    pub height: Option<Sp<i64>>,
    /// Samples per pixel (default 16).
    pub spp: Option<Sp<i64>>,
    /// Maximum path depth (default 6).
    pub max_depth: Option<Sp<i64>>,
    /// Frames per second (default 30).
    pub frame_rate: Option<Sp<f64>>,
}

/// `[camera]`: the ranges camera poses, lenses and trajectories are drawn from.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraTable {
    /// Focal length range `[lo, hi]`, millimetres (default [24, 50]).
    pub focal_length_mm: Option<Sp<Vec<f64>>>,
    /// Sensor format preset (default `full_frame`); not with `sensor_width_mm`.
    pub sensor: Option<Sp<String>>,
    /// Sensor width, millimetres, instead of a preset.
    pub sensor_width_mm: Option<Sp<f64>>,
    /// Distance from the scene centre at frame 0, metres (default [3, 6]).
    pub distance_m: Option<Sp<Vec<f64>>>,
    /// Elevation above the horizontal, degrees (default [10, 35]).
    pub elevation_deg: Option<Sp<Vec<f64>>>,
    /// A trajectory name or a list of them, one drawn per sequence (default `"static"`).
    pub trajectory: Option<Sp<toml::Value>>,
    /// Orbit angular speed, degrees per second (default [5, 20]).
    pub orbit_speed_deg_s: Option<Sp<Vec<f64>>>,
    /// Dolly speed, metres per second (default [0.2, 1]).
    pub dolly_speed_m_s: Option<Sp<Vec<f64>>>,
    /// Speed along a random path, metres per second (default [0.2, 1]).
    pub random_speed_m_s: Option<Sp<Vec<f64>>>,
    /// Probability that a sequence's camera is a thin lens with depth of field (default 0).
    pub defocus_probability: Option<Sp<f64>>,
    /// Thin lens f-number range (default [1.4, 8]).
    pub f_number: Option<Sp<Vec<f64>>>,
    /// What the thin lens focuses on: `"object"`, `"centre"` or a list (default `"object"`).
    pub focus: Option<Sp<toml::Value>>,
}

/// `[objects]`: how many objects, of which shapes, sizes, classes and motions.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectsTable {
    /// Objects per sequence `[lo, hi]` (default [3, 6]).
    pub count: Option<Sp<Vec<i64>>>,
    /// Primitive types allowed (default all five).
    pub types: Option<Sp<Vec<Sp<String>>>>,
    /// Mesh files (.obj, .gltf, .glb) relative to the dataset file.
    pub meshes: Option<Sp<Vec<Sp<String>>>>,
    /// Largest dimension of an object, metres (default [0.3, 1.2]).
    pub size_m: Option<Sp<Vec<f64>>>,
    /// `"type"` (default) or a list of class names.
    pub classes: Option<Sp<toml::Value>>,
    /// Probability that an object moves (default 0.3).
    pub motion_probability: Option<Sp<f64>>,
    /// Speed of a moving object, metres per second (default [0.1, 1]).
    pub speed_m_s: Option<Sp<Vec<f64>>>,
    /// Spin of a moving object, degrees per second (default [0, 90]).
    pub angular_speed_deg_s: Option<Sp<Vec<f64>>>,
    /// Mesh objects keep their files' materials (default false).
    pub keep_mesh_materials: Option<Sp<bool>>,
    /// Built-in assemblies of primitives (`"figure"`, `"vehicle"`; default none).
    pub assemblies: Option<Sp<Vec<Sp<String>>>>,
    /// Distance of an object's centre along its placement ray, as a multiple of the camera
    /// distance (default [0.3, 1.5]).
    pub depth_factor: Option<Sp<Vec<f64>>>,
}

/// `[distractors]`: clutter primitives of class `distractor`, besides `[objects]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistractorsTable {
    /// Distractors per sequence `[lo, hi]` (default [0, 0]).
    pub count: Option<Sp<Vec<i64>>>,
    /// Primitive types (default all five).
    pub types: Option<Sp<Vec<Sp<String>>>>,
    /// Largest dimension, metres (default [0.1, 0.6]).
    pub size_m: Option<Sp<Vec<f64>>>,
}

/// `[background]`: upright textured backdrops behind the objects.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BackgroundTable {
    /// Backdrops per sequence `[lo, hi]` (default [0, 0]).
    pub backdrops: Option<Sp<Vec<i64>>>,
    /// Backdrop width, metres (default [2, 6]).
    pub backdrop_width_m: Option<Sp<Vec<f64>>>,
    /// Backdrop height, metres (default [1, 3]).
    pub backdrop_height_m: Option<Sp<Vec<f64>>>,
}

/// `[materials]`: material types, roughness and textures.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialsTable {
    /// Material types with weights (default lambertian 0.5, plastic 0.3, conductor 0.15, mirror 0.05).
    pub types: Option<Sp<MaterialWeights>>,
    /// GGX alpha range of plastic and conductor materials (default [0.05, 0.5]).
    pub roughness: Option<Sp<Vec<f64>>>,
    /// Probability that a diffuse material is textured (default 0.5).
    pub texture_probability: Option<Sp<f64>>,
    /// Texture kinds drawn (default checker, grid, noise, and image with `images`).
    pub textures: Option<Sp<Vec<Sp<String>>>>,
    /// Image files for image textures, relative to the dataset file.
    pub images: Option<Sp<Vec<Sp<String>>>>,
}

/// `[materials] types = { lambertian = w, ... }`: unnormalised probabilities.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialWeights {
    /// Weight of diffuse materials.
    pub lambertian: Option<Sp<f64>>,
    /// Weight of plastic (diffuse under a GGX coat).
    pub plastic: Option<Sp<f64>>,
    /// Weight of rough metals.
    pub conductor: Option<Sp<f64>>,
    /// Weight of mirrors.
    pub mirror: Option<Sp<f64>>,
}

/// `[lighting]`: sun, sky and point lights, in photometric units.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightingTable {
    /// Probability of a sun (default 1).
    pub sun_probability: Option<Sp<f64>>,
    /// Sun illuminance, lux (default [10000, 100000]).
    pub sun_illuminance_lux: Option<Sp<Vec<f64>>>,
    /// Sun elevation, degrees (default [20, 70]).
    pub sun_elevation_deg: Option<Sp<Vec<f64>>>,
    /// Probability of a sky (default 1).
    pub sky_probability: Option<Sp<f64>>,
    /// Sky luminance, cd/m^2 (default [1000, 8000]).
    pub sky_luminance_nits: Option<Sp<Vec<f64>>>,
    /// Number of point lights `[lo, hi]` (default [0, 2]).
    pub point_lights: Option<Sp<Vec<i64>>>,
    /// Point-light intensity, candela (default [50, 2000]).
    pub point_intensity_cd: Option<Sp<Vec<f64>>>,
    /// Point-light height above the ground, metres (default [1.5, 4]).
    pub point_height_m: Option<Sp<Vec<f64>>>,
}

/// `[sensor]`: the sensor preset of every sequence.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorTable {
    /// Sensor preset of every sequence (default `"ideal"`).
    pub preset: Option<Sp<String>>,
}
