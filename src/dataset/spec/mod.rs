//! Dataset files (`DATASET.toml`), mirroring [`crate::scene`]: the serde schema ([`desc`]),
//! the loader with all validation ([`load`](mod@load)), and the validated [`DatasetSpec`] and its parts
//! that the generator consumes, with [`load()`] / [`load_str`]. Documented for users in
//! `docs/datasets.md`.
//!
//! As in scene files, any rejected value is reported at its file, line and column with the
//! key and what was expected, unknown keys are errors, and every key has a default (an
//! empty file is a valid, small dataset). Ranges are written `[lo, hi]` with `lo <= hi`.

pub mod desc;
pub mod load;

use crate::error::Result;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------
// Validated values

/// A closed interval `[lo, hi]` (lo <= hi) that a value is drawn from, uniformly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Interval {
    /// `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    /// A uniform draw in `[lo, hi]` from `d`: `lo + (hi - lo) u`, `u` 53-bit uniform.
    pub fn draw(self, d: &mut crate::random::RandomStream) -> f64 {
        d.between(self.lo, self.hi)
    }
}

/// A closed integer interval `[lo, hi]` (lo <= hi).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Count {
    /// Lower bound.
    pub lo: u32,
    /// Upper bound.
    pub hi: u32,
}

/// How the camera moves over a sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trajectory {
    /// It does not.
    Static,
    /// Around the vertical axis through the scene centre, at a constant angular speed.
    Orbit,
    /// Along its line of sight (towards or away from the centre), at a constant speed.
    Dolly,
    /// A random keyframed path (a key every 0.5 s) at a constant speed, looking at the centre.
    Random,
}

impl Trajectory {
    /// Names in dataset files.
    pub const NAMES: &'static [&'static str] = &["static", "orbit", "dolly", "random"];

    /// The value named `s` in dataset files.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "static" => Self::Static,
            "orbit" => Self::Orbit,
            "dolly" => Self::Dolly,
            "random" => Self::Random,
            _ => return None,
        })
    }
}

/// A built-in primitive an object can be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Primitive {
    /// `type = "box"`.
    Box,
    /// `type = "sphere"`.
    Sphere,
    /// `type = "cylinder"`.
    Cylinder,
    /// `type = "quad"` (stood upright).
    Quad,
    /// `type = "disk"` (stood upright).
    Disk,
}

impl Primitive {
    /// Names in dataset (and scene) files.
    pub const NAMES: &'static [&'static str] = &["box", "sphere", "cylinder", "quad", "disk"];

    /// The scene-file `type`.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The value named `s` in dataset files.
    pub fn from_name(s: &str) -> Option<Self> {
        const ALL: [Primitive; 5] = [
            Primitive::Box,
            Primitive::Sphere,
            Primitive::Cylinder,
            Primitive::Quad,
            Primitive::Disk,
        ];
        ALL.into_iter().find(|p| p.name() == s)
    }
}

/// A built-in assembly of primitives an object can be (one instance, several parts; see
/// `dataset::generate::assemblies`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Assembly {
    /// An articulated figure: torso, head, upper and lower arms and legs in a drawn pose.
    Figure,
    /// A vehicle: body, cabin and four wheels.
    Vehicle,
}

impl Assembly {
    /// Names in dataset files (and the class with `classes = "type"`).
    pub const NAMES: &'static [&'static str] = &["figure", "vehicle"];

    /// The name in dataset files.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The value named `s` in dataset files.
    pub fn from_name(s: &str) -> Option<Self> {
        [Self::Figure, Self::Vehicle].into_iter().find(|a| a.name() == s)
    }
}

/// What a thin-lens camera focuses on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Focus {
    /// The centre of one of the `[objects]`, drawn uniformly (the scene centre when none).
    Object,
    /// The scene centre the camera looks at.
    Centre,
}

impl Focus {
    /// Names in dataset files.
    pub const NAMES: &'static [&'static str] = &["object", "centre"];

    /// The value named `s` in dataset files.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "object" => Self::Object,
            "centre" => Self::Centre,
            _ => return None,
        })
    }
}

/// A mesh file objects can be made of, with its bounds (file units = metres, before scaling).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSpec {
    /// Absolute path of the file.
    pub path: PathBuf,
    /// `"obj"` or `"gltf"` (the scene-file `type`).
    pub kind: &'static str,
    /// Class name when `classes = "type"`: the file stem.
    pub stem: String,
    /// Minimum corner of the mesh's bounds.
    pub min: [f64; 3],
    /// Maximum corner.
    pub max: [f64; 3],
}

/// Where an object's class name comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Classes {
    /// The primitive type (`"box"`, ...) or the mesh file's stem.
    ByType,
    /// One of these names, drawn uniformly.
    Names(Vec<String>),
}

/// A material type objects can have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaterialKind {
    /// Diffuse.
    Lambertian,
    /// Diffuse under a GGX coat.
    Plastic,
    /// Rough metal.
    Conductor,
    /// Perfect mirror.
    Mirror,
}

/// A procedural or image texture kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureKind {
    /// Two-colour checkerboard.
    Checker,
    /// Lines on a background.
    Grid,
    /// Fractal value noise.
    Noise,
    /// One of `[materials] images`.
    Image,
}

impl TextureKind {
    /// Names in dataset (and scene) files.
    pub const NAMES: &'static [&'static str] = &["checker", "grid", "noise", "image"];

    /// The value named `s` in dataset files.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "checker" => Self::Checker,
            "grid" => Self::Grid,
            "noise" => Self::Noise,
            "image" => Self::Image,
            _ => return None,
        })
    }
}

/// `[camera]`.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraSpec {
    /// Focal length, mm.
    pub focal_length_mm: Interval,
    /// Sensor preset name (`None` with `sensor_width_mm`).
    pub sensor: Option<String>,
    /// Sensor width, mm (the height follows from the image's aspect ratio), with no preset.
    pub sensor_width_mm: Option<f64>,
    /// Used sensor area (width, height) in mm for the image size, as the scene loader fits it.
    pub sensor_used_mm: (f64, f64),
    /// Distance from the scene centre at frame 0, metres.
    pub distance_m: Interval,
    /// Elevation above the horizontal through the centre at frame 0, degrees.
    pub elevation_deg: Interval,
    /// Trajectories, one drawn per sequence.
    pub trajectories: Vec<Trajectory>,
    /// Orbit angular speed, degrees per second (the direction is drawn too).
    pub orbit_speed_deg_s: Interval,
    /// Dolly speed, metres per second.
    pub dolly_speed_m_s: Interval,
    /// Speed along a random path, metres per second.
    pub random_speed_m_s: Interval,
    /// Probability that a sequence's camera is a thin lens (depth of field).
    pub defocus_probability: f64,
    /// Thin lens f-number N = f / aperture diameter, drawn uniformly.
    pub f_number: Interval,
    /// What a thin lens focuses on, one drawn per sequence.
    pub focus: Vec<Focus>,
}

/// `[objects]`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectsSpec {
    /// Number of objects per sequence (besides the ground).
    pub count: Count,
    /// Primitive types allowed.
    pub types: Vec<Primitive>,
    /// Mesh files allowed (drawn like one more type each).
    pub meshes: Vec<MeshSpec>,
    /// The object's largest dimension, metres.
    pub size_m: Interval,
    /// Class names.
    pub classes: Classes,
    /// Probability that an object moves.
    pub motion_probability: f64,
    /// Speed of a moving object along the ground, m/s.
    pub speed_m_s: Interval,
    /// Spin of a moving object about the vertical, degrees per second.
    pub angular_speed_deg_s: Interval,
    /// Mesh objects keep their files' own materials instead of a drawn one.
    pub keep_mesh_materials: bool,
    /// Built-in assemblies allowed (drawn like one more type each, after the meshes).
    pub assemblies: Vec<Assembly>,
    /// Distance of a placed centre along its ray from the camera, in camera distances (this
    /// applies to `[distractors]` too).
    pub depth_factor: Interval,
}

/// `[distractors]`: clutter of class `distractor` (background for detection).
#[derive(Clone, Debug, PartialEq)]
pub struct DistractorsSpec {
    /// Number per sequence.
    pub count: Count,
    /// Primitive types, drawn uniformly.
    pub types: Vec<Primitive>,
    /// Largest dimension, metres.
    pub size_m: Interval,
}

/// `[background]`: upright textured quads (class `ground`) behind every object.
#[derive(Clone, Debug, PartialEq)]
pub struct BackgroundSpec {
    /// Number per sequence.
    pub backdrops: Count,
    /// Width, metres.
    pub backdrop_width_m: Interval,
    /// Height, metres.
    pub backdrop_height_m: Interval,
}

/// `[materials]`.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialsSpec {
    /// Material types with their (unnormalised) probabilities; only those > 0.
    pub types: Vec<(MaterialKind, f64)>,
    /// GGX alpha of plastic and conductor materials.
    pub roughness: Interval,
    /// Probability that a lambertian or plastic material (and the ground) is textured.
    pub texture_probability: f64,
    /// Texture kinds, drawn uniformly.
    pub textures: Vec<TextureKind>,
    /// Image files for `"image"` textures (absolute paths).
    pub images: Vec<PathBuf>,
}

/// `[lighting]`.
#[derive(Clone, Debug, PartialEq)]
pub struct LightingSpec {
    /// Probability of a sun.
    pub sun_probability: f64,
    /// Sun illuminance, lux.
    pub sun_illuminance_lux: Interval,
    /// Sun elevation, degrees.
    pub sun_elevation_deg: Interval,
    /// Probability of a sky (a uniform environment).
    pub sky_probability: f64,
    /// Sky luminance, nits.
    pub sky_luminance_nits: Interval,
    /// Number of point lights.
    pub point_lights: Count,
    /// Point-light intensity, candela.
    pub point_intensity_cd: Interval,
    /// Point-light height above the ground, metres.
    pub point_height_m: Interval,
}

/// A validated dataset file.
#[derive(Clone, Debug, PartialEq)]
pub struct DatasetSpec {
    /// The file it came from.
    pub source: PathBuf,
    /// Its text, byte for byte (copied to `DIR/dataset.toml`).
    pub text: String,
    /// Seed of every draw.
    pub seed: u64,
    /// Number of sequences N.
    pub sequences: u32,
    /// Frames per sequence M.
    pub frames_per_sequence: u32,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Maximum path depth.
    pub max_depth: u32,
    /// Frames per second.
    pub frame_rate: f64,
    /// `[camera]`.
    pub camera: CameraSpec,
    /// `[objects]`.
    pub objects: ObjectsSpec,
    /// `[materials]`.
    pub materials: MaterialsSpec,
    /// `[lighting]`.
    pub lighting: LightingSpec,
    /// `[sensor] preset`.
    pub sensor_preset: String,
    /// `[distractors]`.
    pub distractors: DistractorsSpec,
    /// `[background]`.
    pub background: BackgroundSpec,
}

impl DatasetSpec {
    /// Duration of a sequence, seconds: M / frame_rate.
    pub fn duration_s(&self) -> f64 {
        self.frames_per_sequence as f64 / self.frame_rate
    }
}

// ---------------------------------------------------------------------------------------
// Loading

/// Loads and validates the dataset file at `path`.
pub fn load(path: &Path) -> Result<DatasetSpec> {
    let text = crate::scene::load::read_input_text(path, "dataset")?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_str(&text, path, &dir)
}

/// Validates the dataset file text `text`, reporting errors against `file` and resolving
/// mesh and image paths against `dir`.
pub fn load_str(text: &str, file: &Path, dir: &Path) -> Result<DatasetSpec> {
    load::parse(text, file, dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<DatasetSpec> {
        load_str(text, Path::new("d.toml"), Path::new("."))
    }

    #[test]
    fn an_empty_file_is_the_default_dataset() {
        let s = load("").unwrap();
        assert_eq!(
            (s.sequences, s.frames_per_sequence, s.width, s.height),
            (4, 8, 320, 240)
        );
        assert_eq!(s.camera.trajectories, vec![Trajectory::Static]);
        assert_eq!(s.objects.types.len(), 5);
        assert_eq!(s.sensor_preset, "ideal");
        assert_eq!(s.camera.sensor_used_mm, (32.0, 24.0));
    }

    #[test]
    fn errors_are_located_and_name_the_key() {
        let e = load("[objects]\ncount = [5, 2]\n").unwrap_err().to_string();
        assert!(
            e.starts_with("d.toml:2:9:") && e.contains("`count`") && e.contains("lo <= hi"),
            "{e}"
        );
        let e = load("[camera]\ntrajectory = [\"orbit\", \"spin\"]\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("d.toml:2:14:") && e.contains("\"spin\""), "{e}");
        let e = load("[dataset]\nsequence = 3\n").unwrap_err().to_string();
        assert!(e.starts_with("d.toml:2:1:") && e.contains("`sequences`"), "{e}");
        let e = load("[materials]\ntypes = { lambertian = 0 }\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least one material type"), "{e}");
        let e = load("[lighting]\nsun_illuminance_lux = [1e3, 1e9]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`sun_illuminance_lux`") && e.contains("1000000000"), "{e}");
    }

    #[test]
    fn trajectory_and_classes_accept_a_name_or_a_list() {
        let s = load("[camera]\ntrajectory = \"orbit\"\n[objects]\nclasses = [\"a\", \"b\"]\n").unwrap();
        assert_eq!(s.camera.trajectories, vec![Trajectory::Orbit]);
        assert_eq!(s.objects.classes, Classes::Names(vec!["a".into(), "b".into()]));
    }
}
