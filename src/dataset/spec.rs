//! The dataset file (`DATASET.toml`): its serde schema and its validation into a
//! [`DatasetSpec`], documented for users in `docs/datasets.md`.
//!
//! As in scene files, every value is wrapped in [`Sp`] so that any rejected value is
//! reported at its file, line and column with the key and what was expected, unknown keys
//! are errors (`deny_unknown_fields`), and every key has a default (an empty file is a
//! valid, small dataset). Ranges are written `[lo, hi]` with `lo <= hi`.

use crate::error::{Error, Result};
use crate::scene::desc::Sp;
use crate::scene::validate::{Ctx, quoted};
use serde::Deserialize;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------
// Schema

/// The whole dataset file.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct DatasetDesc {
    dataset: Option<Sp<DatasetTable>>,
    camera: Option<Sp<CameraTable>>,
    objects: Option<Sp<ObjectsTable>>,
    materials: Option<Sp<MaterialsTable>>,
    lighting: Option<Sp<LightingTable>>,
    sensor: Option<Sp<SensorTable>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct DatasetTable {
    seed: Option<Sp<i64>>,
    sequences: Option<Sp<i64>>,
    frames_per_sequence: Option<Sp<i64>>,
    width: Option<Sp<i64>>,
    height: Option<Sp<i64>>,
    spp: Option<Sp<i64>>,
    max_depth: Option<Sp<i64>>,
    frame_rate: Option<Sp<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
    focal_length_mm: Option<Sp<Vec<f64>>>,
    sensor: Option<Sp<String>>,
    sensor_width_mm: Option<Sp<f64>>,
    distance_m: Option<Sp<Vec<f64>>>,
    elevation_deg: Option<Sp<Vec<f64>>>,
    trajectory: Option<Sp<toml::Value>>,
    orbit_speed_deg_s: Option<Sp<Vec<f64>>>,
    dolly_speed_m_s: Option<Sp<Vec<f64>>>,
    random_speed_m_s: Option<Sp<Vec<f64>>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectsTable {
    count: Option<Sp<Vec<i64>>>,
    types: Option<Sp<Vec<Sp<String>>>>,
    meshes: Option<Sp<Vec<Sp<String>>>>,
    size_m: Option<Sp<Vec<f64>>>,
    classes: Option<Sp<toml::Value>>,
    motion_probability: Option<Sp<f64>>,
    speed_m_s: Option<Sp<Vec<f64>>>,
    angular_speed_deg_s: Option<Sp<Vec<f64>>>,
    keep_mesh_materials: Option<Sp<bool>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialsTable {
    types: Option<Sp<MaterialWeights>>,
    roughness: Option<Sp<Vec<f64>>>,
    texture_probability: Option<Sp<f64>>,
    textures: Option<Sp<Vec<Sp<String>>>>,
    images: Option<Sp<Vec<Sp<String>>>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialWeights {
    lambertian: Option<Sp<f64>>,
    plastic: Option<Sp<f64>>,
    conductor: Option<Sp<f64>>,
    mirror: Option<Sp<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightingTable {
    sun_probability: Option<Sp<f64>>,
    sun_illuminance_lux: Option<Sp<Vec<f64>>>,
    sun_elevation_deg: Option<Sp<Vec<f64>>>,
    sky_probability: Option<Sp<f64>>,
    sky_luminance_nits: Option<Sp<Vec<f64>>>,
    point_lights: Option<Sp<Vec<i64>>>,
    point_intensity_cd: Option<Sp<Vec<f64>>>,
    point_height_m: Option<Sp<Vec<f64>>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorTable {
    preset: Option<Sp<String>>,
}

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

    fn from_name(s: &str) -> Option<Self> {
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

    fn from_name(s: &str) -> Option<Self> {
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

    fn from_name(s: &str) -> Option<Self> {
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
    if path.is_dir() {
        return Err(Error::Usage(format!(
            "{}: is a folder, not a dataset file",
            path.display()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => Error::Usage(format!("{}: dataset file not found", path.display())),
        _ => Error::io(path, e),
    })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let prefix = String::from_utf8_lossy(&e.as_bytes()[..valid]).into_owned();
        Error::at_offset(
            path,
            &prefix,
            valid,
            "the file is not valid UTF-8 text (dataset files are UTF-8 TOML)",
        )
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_str(&text, path, &dir)
}

/// Validates the dataset file text `text`, reporting errors against `file` and resolving
/// mesh and image paths against `dir`.
pub fn load_str(text: &str, file: &Path, dir: &Path) -> Result<DatasetSpec> {
    let ctx = Ctx {
        file,
        src: text,
        dir: dir.to_path_buf(),
    };
    let desc: DatasetDesc = toml::from_str(text).map_err(|e| ctx.from_toml(&e))?;
    let v = V { ctx: &ctx };
    let default = DatasetTable::default();
    let d = desc.dataset.as_ref().map_or(&default, |t| t.get_ref());
    let seed = v.int(&d.seed, "seed", 0, i64::MAX, 0)? as u64;
    let sequences = v.int(&d.sequences, "sequences", 1, 1_000_000, 4)? as u32;
    let frames_per_sequence = v.int(&d.frames_per_sequence, "frames_per_sequence", 1, 100_000, 8)? as u32;
    let width = v.int(&d.width, "width", 1, 65536, 320)? as u32;
    let height = v.int(&d.height, "height", 1, 65536, 240)? as u32;
    if width as u64 * height as u64 > crate::camera::MAX_PIXELS {
        let span = d.width.as_ref().or(d.height.as_ref()).map_or(0..0, |s| s.span());
        return Err(ctx.err(
            span,
            format!(
                "keys `width`, `height`: {width} x {height} exceeds the limit of {} pixels",
                crate::camera::MAX_PIXELS
            ),
        ));
    }
    let spp = v.int(&d.spp, "spp", 1, 1 << 20, 16)? as u32;
    let max_depth = v.int(&d.max_depth, "max_depth", 1, 1024, 6)? as u32;
    let frame_rate = v.num(&d.frame_rate, "frame_rate", 1e-6, 1e6, 30.0, "frames per second")?;

    let camera = camera(&v, desc.camera.as_ref().map(|t| t.get_ref()), width, height)?;
    let objects = objects(&v, desc.objects.as_ref().map(|t| t.get_ref()))?;
    let materials = materials(&v, desc.materials.as_ref().map(|t| t.get_ref()))?;
    let lighting = lighting(&v, desc.lighting.as_ref().map(|t| t.get_ref()))?;
    let sensor_preset = match desc.sensor.as_ref().and_then(|s| s.get_ref().preset.as_ref()) {
        Some(p) => ctx
            .choice(p, "preset", crate::sensor::presets::PRESET_NAMES)?
            .to_string(),
        None => "ideal".to_string(),
    };
    Ok(DatasetSpec {
        source: file.to_path_buf(),
        text: text.to_string(),
        seed,
        sequences,
        frames_per_sequence,
        width,
        height,
        spp,
        max_depth,
        frame_rate,
        camera,
        objects,
        materials,
        lighting,
        sensor_preset,
    })
}

fn camera(v: &V, t: Option<&CameraTable>, width: u32, height: u32) -> Result<CameraSpec> {
    let default = CameraTable::default();
    let t = t.unwrap_or(&default);
    let ctx = v.ctx;
    let focal_length_mm = v.range(&t.focal_length_mm, "focal_length_mm", 1.0, 2000.0, (24.0, 50.0))?;
    let (sensor, sensor_width_mm, full) = match (&t.sensor, &t.sensor_width_mm) {
        (Some(_), Some(w)) => {
            return Err(ctx.err(
                w.span(),
                "give either `sensor` (a preset) or `sensor_width_mm`, not both".to_string(),
            ));
        }
        (None, Some(w)) => {
            let w = v.num(&Some(w.clone()), "sensor_width_mm", 0.1, 1000.0, 36.0, "millimetres")?;
            (None, Some(w), (w, w * height as f64 / width as f64))
        }
        (s, None) => {
            let names: Vec<&str> = crate::camera::lens::SENSOR_FORMATS.iter().map(|f| f.name).collect();
            let name = match s {
                Some(s) => ctx.choice(s, "sensor", &names)?,
                None => "full_frame",
            };
            let f = crate::camera::lens::sensor_format(name).expect("name checked above");
            (Some(name.to_string()), None, (f.width_mm as f64, f.height_mm as f64))
        }
    };
    // Square pixels fitted inside the sensor, as `scene::camera_load` does.
    let pitch = (full.0 / width as f64).min(full.1 / height as f64);
    let sensor_used_mm = (pitch * width as f64, pitch * height as f64);
    let distance_m = v.range(&t.distance_m, "distance_m", 0.05, 1e4, (3.0, 6.0))?;
    let elevation_deg = v.range(&t.elevation_deg, "elevation_deg", 0.0, 85.0, (10.0, 35.0))?;
    let trajectories = match &t.trajectory {
        None => vec![Trajectory::Static],
        Some(val) => v.names(val, "trajectory", Trajectory::NAMES, Trajectory::from_name)?,
    };
    Ok(CameraSpec {
        focal_length_mm,
        sensor,
        sensor_width_mm,
        sensor_used_mm,
        distance_m,
        elevation_deg,
        trajectories,
        orbit_speed_deg_s: v.range(&t.orbit_speed_deg_s, "orbit_speed_deg_s", 0.0, 3600.0, (5.0, 20.0))?,
        dolly_speed_m_s: v.range(&t.dolly_speed_m_s, "dolly_speed_m_s", 0.0, 1000.0, (0.2, 1.0))?,
        random_speed_m_s: v.range(&t.random_speed_m_s, "random_speed_m_s", 0.0, 1000.0, (0.2, 1.0))?,
    })
}

fn objects(v: &V, t: Option<&ObjectsTable>) -> Result<ObjectsSpec> {
    let default = ObjectsTable::default();
    let t = t.unwrap_or(&default);
    let ctx = v.ctx;
    let count = v.count(&t.count, "count", 0, 1000, (3, 6))?;
    let types = match &t.types {
        None => vec![
            Primitive::Box,
            Primitive::Sphere,
            Primitive::Cylinder,
            Primitive::Quad,
            Primitive::Disk,
        ],
        Some(list) => list
            .get_ref()
            .iter()
            .map(|s| {
                Primitive::from_name(s.get_ref()).ok_or_else(|| {
                    ctx.err(
                        s.span(),
                        format!(
                            "key `types`: expected one of {}, got \"{}\" (mesh files go in `meshes`)",
                            quoted(Primitive::NAMES),
                            s.get_ref()
                        ),
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?,
    };
    let mut meshes = Vec::new();
    for p in t.meshes.as_ref().map(|m| m.get_ref().as_slice()).unwrap_or(&[]) {
        meshes.push(mesh(ctx, p)?);
    }
    if types.is_empty() && meshes.is_empty() && count.hi > 0 {
        let span = t.types.as_ref().map_or(0..0, |s| s.span());
        return Err(ctx.err(span, "key `types`: expected at least one type (or a file in `meshes`)"));
    }
    let classes = match &t.classes {
        None => Classes::ByType,
        Some(val) => match val.get_ref() {
            toml::Value::String(s) if s == "type" => Classes::ByType,
            toml::Value::Array(a) if !a.is_empty() => {
                let mut names = Vec::new();
                for x in a {
                    match x {
                        toml::Value::String(s) if !s.trim().is_empty() => names.push(s.clone()),
                        _ => {
                            return Err(ctx.err(
                                val.span(),
                                format!("key `classes`: expected non-empty class names, got {x}"),
                            ));
                        }
                    }
                }
                Classes::Names(names)
            }
            other => {
                return Err(ctx.err(
                    val.span(),
                    format!("key `classes`: expected \"type\" or a non-empty list of class names, got {other}"),
                ));
            }
        },
    };
    Ok(ObjectsSpec {
        count,
        types,
        meshes,
        size_m: v.range(&t.size_m, "size_m", 0.001, 1000.0, (0.3, 1.2))?,
        classes,
        motion_probability: v.num(
            &t.motion_probability,
            "motion_probability",
            0.0,
            1.0,
            0.3,
            "a probability",
        )?,
        speed_m_s: v.range(&t.speed_m_s, "speed_m_s", 0.0, 1000.0, (0.1, 1.0))?,
        angular_speed_deg_s: v.range(&t.angular_speed_deg_s, "angular_speed_deg_s", 0.0, 36000.0, (0.0, 90.0))?,
        keep_mesh_materials: t.keep_mesh_materials.as_ref().is_some_and(|b| *b.get_ref()),
    })
}

/// Checks a mesh file by loading it in a one-object scene, and measures its bounds.
fn mesh(ctx: &Ctx, p: &Sp<String>) -> Result<MeshSpec> {
    let path = existing(ctx, p, "meshes")?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let kind = match ext.as_str() {
        "obj" => "obj",
        "gltf" | "glb" => "gltf",
        _ => {
            return Err(ctx.err(
                p.span(),
                format!(
                    "key `meshes`: expected an .obj, .gltf or .glb file, got {}",
                    p.get_ref()
                ),
            ));
        }
    };
    let scene = probe_scene(&format!(
        "[[object]]\ntype = \"{kind}\"\npath = {}\n",
        toml_string(&path)
    ))
    .map_err(|e| {
        ctx.err(
            p.span(),
            format!("key `meshes`: {}: {}", p.get_ref(), inner_message(&e)),
        )
    })?;
    let (lo, hi) = scene.bounds();
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(MeshSpec {
        path,
        kind,
        stem,
        min: [lo.x as f64, lo.y as f64, lo.z as f64],
        max: [hi.x as f64, hi.y as f64, hi.z as f64],
    })
}

/// A path relative to the dataset file that must exist, made absolute.
fn existing(ctx: &Ctx, p: &Sp<String>, key: &str) -> Result<PathBuf> {
    let path = ctx.dir.join(p.get_ref());
    if !path.is_file() {
        return Err(ctx.err(
            p.span(),
            format!(
                "key `{key}`: file not found: {} (paths are relative to the dataset file)",
                path.display()
            ),
        ));
    }
    std::fs::canonicalize(&path).map_err(|e| Error::io(&path, e))
}

/// Checks an image texture file by loading it on a quad.
fn image(ctx: &Ctx, p: &Sp<String>) -> Result<PathBuf> {
    let path = existing(ctx, p, "images")?;
    probe_scene(&format!(
        "[materials.m]\ntype = \"lambertian\"\nalbedo_texture = {{ type = \"image\", path = {} }}\n\
         [[object]]\ntype = \"quad\"\nsize = [1.0, 1.0]\nmaterial = \"m\"\n",
        toml_string(&path)
    ))
    .map_err(|e| {
        ctx.err(
            p.span(),
            format!("key `images`: {}: {}", p.get_ref(), inner_message(&e)),
        )
    })?;
    Ok(path)
}

/// Loads a scene made of `body` and a small camera.
fn probe_scene(body: &str) -> Result<crate::scene::Scene> {
    let text = format!(
        "[camera]\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\nresolution = [8, 8]\n\
         focal_length_mm = 35.0\n{body}"
    );
    crate::scene::load_str(&text, Path::new("<probe>"), Path::new("."))
}

/// The message of an error without the location in the probe scene.
fn inner_message(e: &Error) -> String {
    match e {
        Error::Input { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

/// `path` as a TOML basic string.
pub fn toml_string(path: &Path) -> String {
    toml::Value::String(path.to_string_lossy().into_owned()).to_string()
}

fn materials(v: &V, t: Option<&MaterialsTable>) -> Result<MaterialsSpec> {
    let default = MaterialsTable::default();
    let t = t.unwrap_or(&default);
    let ctx = v.ctx;
    let types = match &t.types {
        None => vec![
            (MaterialKind::Lambertian, 0.5),
            (MaterialKind::Plastic, 0.3),
            (MaterialKind::Conductor, 0.15),
            (MaterialKind::Mirror, 0.05),
        ],
        Some(w) => {
            let d = w.get_ref();
            let mut out = Vec::new();
            for (kind, val, key) in [
                (MaterialKind::Lambertian, &d.lambertian, "lambertian"),
                (MaterialKind::Plastic, &d.plastic, "plastic"),
                (MaterialKind::Conductor, &d.conductor, "conductor"),
                (MaterialKind::Mirror, &d.mirror, "mirror"),
            ] {
                if val.is_some() {
                    let p = v.num(val, key, 0.0, 1e9, 0.0, "a probability weight >= 0")?;
                    if p > 0.0 {
                        out.push((kind, p));
                    }
                }
            }
            if out.is_empty() {
                return Err(ctx.err(
                    w.span(),
                    "key `types`: expected at least one material type with a weight > 0 \
                     (lambertian, plastic, conductor, mirror)",
                ));
            }
            out
        }
    };
    let mut images = Vec::new();
    for p in t.images.as_ref().map(|m| m.get_ref().as_slice()).unwrap_or(&[]) {
        images.push(image(ctx, p)?);
    }
    let textures = match &t.textures {
        None if images.is_empty() => vec![TextureKind::Checker, TextureKind::Grid, TextureKind::Noise],
        None => vec![
            TextureKind::Checker,
            TextureKind::Grid,
            TextureKind::Noise,
            TextureKind::Image,
        ],
        Some(list) => {
            let mut out = Vec::new();
            for s in list.get_ref() {
                let k = TextureKind::from_name(s.get_ref()).ok_or_else(|| {
                    ctx.err(
                        s.span(),
                        format!(
                            "key `textures`: expected one of {}, got \"{}\"",
                            quoted(TextureKind::NAMES),
                            s.get_ref()
                        ),
                    )
                })?;
                if k == TextureKind::Image && images.is_empty() {
                    return Err(ctx.err(s.span(), "key `textures`: \"image\" needs image files in `images`"));
                }
                out.push(k);
            }
            out
        }
    };
    let texture_probability = v.num(
        &t.texture_probability,
        "texture_probability",
        0.0,
        1.0,
        0.5,
        "a probability",
    )?;
    if textures.is_empty() && texture_probability > 0.0 {
        let span = t.textures.as_ref().map_or(0..0, |s| s.span());
        return Err(ctx.err(
            span,
            "key `textures`: expected at least one texture kind (or texture_probability = 0)",
        ));
    }
    Ok(MaterialsSpec {
        types,
        roughness: v.range(&t.roughness, "roughness", 0.0, 1.0, (0.05, 0.5))?,
        texture_probability,
        textures,
        images,
    })
}

fn lighting(v: &V, t: Option<&LightingTable>) -> Result<LightingSpec> {
    let default = LightingTable::default();
    let t = t.unwrap_or(&default);
    Ok(LightingSpec {
        sun_probability: v.num(&t.sun_probability, "sun_probability", 0.0, 1.0, 1.0, "a probability")?,
        sun_illuminance_lux: v.range(
            &t.sun_illuminance_lux,
            "sun_illuminance_lux",
            0.0,
            2e5,
            (10_000.0, 100_000.0),
        )?,
        sun_elevation_deg: v.range(&t.sun_elevation_deg, "sun_elevation_deg", 1.0, 90.0, (20.0, 70.0))?,
        sky_probability: v.num(&t.sky_probability, "sky_probability", 0.0, 1.0, 1.0, "a probability")?,
        sky_luminance_nits: v.range(&t.sky_luminance_nits, "sky_luminance_nits", 0.0, 1e5, (1000.0, 8000.0))?,
        point_lights: v.count(&t.point_lights, "point_lights", 0, 64, (0, 2))?,
        point_intensity_cd: v.range(&t.point_intensity_cd, "point_intensity_cd", 0.0, 1e7, (50.0, 2000.0))?,
        point_height_m: v.range(&t.point_height_m, "point_height_m", 0.01, 1e4, (1.5, 4.0))?,
    })
}

/// Located checks of dataset values (numbers are f64 here, f32 in scenes).
struct V<'a> {
    ctx: &'a Ctx<'a>,
}

impl V<'_> {
    /// An integer in `[lo, hi]`, or `default`.
    fn int(&self, v: &Option<Sp<i64>>, key: &str, lo: i64, hi: i64, default: i64) -> Result<i64> {
        match v {
            None => Ok(default),
            Some(v) => self.ctx.int_in(v, key, lo, hi),
        }
    }

    /// A finite number in `[lo, hi]`, or `default`; `what` says what it is.
    fn num(&self, v: &Option<Sp<f64>>, key: &str, lo: f64, hi: f64, default: f64, what: &str) -> Result<f64> {
        let Some(v) = v else { return Ok(default) };
        let x = *v.get_ref();
        if x.is_finite() && (lo..=hi).contains(&x) {
            Ok(x)
        } else {
            Err(self.ctx.err(
                v.span(),
                format!("key `{key}`: expected {what} in [{lo}, {hi}], got {x}"),
            ))
        }
    }

    /// A range `[a, b]` of finite numbers with `lo <= a <= b <= hi`, or `default`.
    fn range(&self, v: &Option<Sp<Vec<f64>>>, key: &str, lo: f64, hi: f64, default: (f64, f64)) -> Result<Interval> {
        let Some(v) = v else {
            return Ok(Interval::new(default.0, default.1));
        };
        let err = |msg: String| Err(self.ctx.err(v.span(), format!("key `{key}`: {msg}")));
        let [a, b] = v.get_ref().as_slice() else {
            return err(format!(
                "expected a range [lo, hi] of two numbers, got {} numbers",
                v.get_ref().len()
            ));
        };
        if let Some(x) = [a, b].into_iter().find(|x| !(x.is_finite() && (lo..=hi).contains(*x))) {
            return err(format!("expected numbers in [{lo}, {hi}], got {x}"));
        }
        if a > b {
            return err(format!("expected a range [lo, hi] with lo <= hi, got [{a}, {b}]"));
        }
        Ok(Interval::new(*a, *b))
    }

    /// An integer range `[a, b]` with `lo <= a <= b <= hi`, or `default`.
    fn count(&self, v: &Option<Sp<Vec<i64>>>, key: &str, lo: i64, hi: i64, default: (u32, u32)) -> Result<Count> {
        let Some(v) = v else {
            return Ok(Count {
                lo: default.0,
                hi: default.1,
            });
        };
        let err = |msg: String| Err(self.ctx.err(v.span(), format!("key `{key}`: {msg}")));
        let [a, b] = v.get_ref().as_slice() else {
            return err(format!(
                "expected a range [lo, hi] of two integers, got {} numbers",
                v.get_ref().len()
            ));
        };
        if let Some(x) = [a, b].into_iter().find(|x| !(lo..=hi).contains(*x)) {
            return err(format!("expected integers in [{lo}, {hi}], got {x}"));
        }
        if a > b {
            return err(format!("expected a range [lo, hi] with lo <= hi, got [{a}, {b}]"));
        }
        Ok(Count {
            lo: *a as u32,
            hi: *b as u32,
        })
    }

    /// A name or a non-empty list of names, each one of `choices`.
    fn names<T>(
        &self,
        v: &Sp<toml::Value>,
        key: &str,
        choices: &[&str],
        parse: fn(&str) -> Option<T>,
    ) -> Result<Vec<T>> {
        let expected = || format!("key `{key}`: expected one of {} or a list of them", quoted(choices));
        let items: Vec<&toml::Value> = match v.get_ref() {
            toml::Value::Array(a) if !a.is_empty() => a.iter().collect(),
            toml::Value::String(_) => vec![v.get_ref()],
            other => return Err(self.ctx.err(v.span(), format!("{}, got {other}", expected()))),
        };
        items
            .into_iter()
            .map(|x| match x {
                toml::Value::String(s) => {
                    parse(s).ok_or_else(|| self.ctx.err(v.span(), format!("{}, got \"{s}\"", expected())))
                }
                other => Err(self.ctx.err(v.span(), format!("{}, got {other}", expected()))),
            })
            .collect()
    }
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
