//! The serde schema of scene files (TOML), documented for users in `docs/scene-format.md`.
//!
//! Every field is wrapped in [`Sp`] (a value with its byte span in the file) so that the
//! loader ([`super::load`](mod@super::load)) can point at the exact line and column of any value it rejects.
//! Unknown keys are rejected by serde (`deny_unknown_fields`) with their location.
//!
//! The structs serialise too, to the same TOML: the dataset generator builds its scenes as
//! descriptions in code (values wrapped by [`sp`], with no span), loads them with
//! [`crate::scene::load_desc`] and writes them as `scene.toml`.
//!
//! Each table is flat: its `type` key selects the variant and the loader checks that only the
//! keys meaningful for that type are present. (Serde's internally tagged enums would lose the
//! spans, so they are not used.)

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A value with the byte range it came from in the scene file.
pub type Sp<T> = toml::Spanned<T>;

/// A value built in code, with no place in a file (the empty span at offset 0): how the
/// dataset generator fills a description.
pub fn sp<T>(value: T) -> Sp<T> {
    Sp::new(0..0, value)
}

/// `Default` for a table whose `type` key is required: an empty `type` (to be set) and no
/// other key.
macro_rules! default_with_type {
    ($t:ident { $($field:ident),* $(,)? }) => {
        impl Default for $t {
            fn default() -> Self {
                Self { kind: sp(String::new()), $($field: None),* }
            }
        }
    };
}

/// The whole scene file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDesc {
    /// `[render]`: sampling settings.
    #[serde(default)]
    pub render: Option<Sp<RenderDesc>>,
    /// `[camera]`: the camera (required).
    pub camera: Option<Sp<CameraDesc>>,
    /// `[sensor]`: the image sensor (reserved for the sensor model; `preset = "ideal"` now).
    #[serde(default)]
    pub sensor: Option<Sp<SensorDesc>>,
    /// `[materials.NAME]`: named materials, referenced by objects.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub materials: BTreeMap<String, Sp<MaterialDesc>>,
    /// `[[object]]`: the shapes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub object: Vec<Sp<ObjectDesc>>,
    /// `[[light]]`: the lights.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub light: Vec<Sp<LightDesc>>,
}

/// `[render]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RenderDesc {
    /// Samples per pixel (default 64).
    pub spp: Option<Sp<i64>>,
    /// Maximum number of path segments (default 8; 1 = emitters seen directly only).
    pub max_depth: Option<Sp<i64>>,
    /// Seed of every random number (default 0).
    pub seed: Option<Sp<i64>>,
    /// Frames per second of a sequence (default 30).
    pub frame_rate: Option<Sp<f64>>,
    /// Number of frames (default 1).
    pub frames: Option<Sp<i64>>,
}

/// One key of `keyframes = [{ time_s = ..., translate = [...], rotate_deg = [...], scale = ... }]`
/// (objects) or `{ time_s, position, look_at, up }` / `{ time_s, translate, rotate_deg }`
/// (camera).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KeyDesc {
    /// Time of the key, seconds.
    pub time_s: Sp<f64>,
    /// Translation, metres.
    pub translate: Option<Sp<Vec<f32>>>,
    /// Rotation in degrees about world X, then Y, then Z.
    pub rotate_deg: Option<Sp<Vec<f32>>>,
    /// Uniform or per-axis scale (objects).
    pub scale: Option<Sp<toml::Value>>,
    /// Camera position, metres (camera, with `look_at`).
    pub position: Option<Sp<Vec<f32>>>,
    /// Point the camera looks at (camera).
    pub look_at: Option<Sp<Vec<f32>>>,
    /// Up hint (camera, default +y).
    pub up: Option<Sp<Vec<f32>>>,
}

/// `[camera]`. Later models (thin lens, exposure) add keys here without breaking files.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    /// `"pinhole"` (default) or `"thin_lens"`.
    pub model: Option<Sp<String>>,
    /// f-number N = f / aperture diameter (thin lens: depth of field; both: exposure).
    pub f_number: Option<Sp<f64>>,
    /// Distance of the plane in focus, metres (thin lens).
    pub focus_distance_m: Option<Sp<f32>>,
    /// Number of straight aperture blades, 3 to 32 (thin lens; default: a round aperture).
    pub aperture_blades: Option<Sp<i64>>,
    /// Rotation of the bladed aperture, degrees (thin lens).
    pub aperture_rotation_deg: Option<Sp<f32>>,
    /// Offset of the principal point from the image centre `[dx, dy]`, pixels.
    pub principal_point_offset_px: Option<Sp<Vec<f32>>>,
    /// `"program"` (default), `"aperture_priority"`, `"shutter_priority"` or `"manual"`.
    pub exposure_mode: Option<Sp<String>>,
    /// Exposure time, seconds (manual, shutter priority).
    pub shutter_s: Option<Sp<f64>>,
    /// ISO speed (default 100; with auto ISO the lowest it uses).
    pub iso: Option<Sp<f64>>,
    /// Exposure compensation, EV (default 0; +1 doubles the exposure).
    pub exposure_compensation_ev: Option<Sp<f64>>,
    /// `"center_weighted"` (default), `"average"` or `"spot"`.
    pub metering: Option<Sp<String>>,
    /// Spot meter centre `[u, v]`, pixels (default: the image centre).
    pub metering_spot_px: Option<Sp<Vec<f32>>>,
    /// Spot meter diameter as a fraction of the image diagonal (default 0.05).
    pub metering_spot_diameter: Option<Sp<f32>>,
    /// Automatic ISO (default false): raises the ISO up to `auto_iso_max` rather than
    /// exposing longer than `slowest_shutter_s`.
    pub auto_iso: Option<Sp<bool>>,
    /// Highest ISO auto ISO may use (default 6400).
    pub auto_iso_max: Option<Sp<f64>>,
    /// Slowest hand-held shutter time for auto ISO, seconds (default 1 / f_eq).
    pub slowest_shutter_s: Option<Sp<f64>>,
    /// Lens transmittance in (0, 1] (default 1).
    pub transmittance: Option<Sp<f32>>,
    /// Natural vignetting, the cos^4 law (default true).
    pub natural_vignetting: Option<Sp<bool>>,
    /// Brown-Conrady lens distortion (OpenCV's coefficients).
    pub distortion: Option<Sp<DistortionDesc>>,
    /// Blur the sensor-plane image by the aperture's Airy pattern (default false).
    pub diffraction: Option<Sp<bool>>,
    /// `"global"` (default) or `"rolling"`.
    pub shutter: Option<Sp<String>>,
    /// Rolling shutter: time between the readout of consecutive rows, seconds.
    pub row_readout_s: Option<Sp<f64>>,
    /// Rolling shutter: when the ground truth is taken, `"frame"` (default: every row at the
    /// frame time) or `"row"` (each row at its own exposure time, matching the pixels).
    pub truth_time: Option<Sp<String>>,
    /// Keyframed camera motion, instead of `position` / `translate`.
    pub keyframes: Option<Sp<Vec<Sp<KeyDesc>>>>,
    /// Centre of projection, metres (with `look_at`).
    pub position: Option<Sp<Vec<f32>>>,
    /// Point the optical axis passes through, metres.
    pub look_at: Option<Sp<Vec<f32>>>,
    /// World up hint (default +y).
    pub up: Option<Sp<Vec<f32>>>,
    /// Alternative to position/look_at: camera-to-world translation (metres) ...
    pub translate: Option<Sp<Vec<f32>>>,
    /// ... and rotation (degrees about world X, then Y, then Z) of the OpenCV camera frame.
    pub rotate_deg: Option<Sp<Vec<f32>>>,
    /// Image size in pixels `[width, height]`.
    pub resolution: Option<Sp<Vec<i64>>>,
    /// Focal length, millimetres.
    pub focal_length_mm: Option<Sp<f32>>,
    /// Sensor preset name (`full_frame`, `aps_c`, `micro_four_thirds`, `one_inch`,
    /// `one_over_2_3_inch`, `phone`).
    pub sensor: Option<Sp<String>>,
    /// Sensor width, millimetres.
    pub sensor_width_mm: Option<Sp<f32>>,
    /// Sensor height, millimetres.
    pub sensor_height_mm: Option<Sp<f32>>,
    /// Field of view in degrees, instead of a focal length.
    pub fov_deg: Option<Sp<f32>>,
    /// Axis `fov_deg` is measured along: `"x"`, `"y"` or `"diagonal"`.
    pub fov_axis: Option<Sp<String>>,
}

/// `distortion = { k1 = ..., k2 = ..., k3 = ..., p1 = ..., p2 = ... }`: each default 0.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DistortionDesc {
    /// Radial r^2 coefficient.
    pub k1: Option<Sp<f64>>,
    /// Radial r^4 coefficient.
    pub k2: Option<Sp<f64>>,
    /// Radial r^6 coefficient.
    pub k3: Option<Sp<f64>>,
    /// Tangential coefficient p1.
    pub p1: Option<Sp<f64>>,
    /// Tangential coefficient p2.
    pub p2: Option<Sp<f64>>,
}

/// `[sensor]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorDesc {
    /// A sensor preset (`"ideal"` default: noise-free), whose fields the keys below override.
    pub preset: Option<Sp<String>>,
    /// Quantum efficiency per channel `[r, g, b]`, in (0, 1].
    pub quantum_efficiency: Option<Sp<Vec<f64>>>,
    /// Full-well capacity, electrons.
    pub full_well_e: Option<Sp<f64>>,
    /// Read noise, electrons (sigma).
    pub read_noise_e: Option<Sp<f64>>,
    /// Dark current at the reference temperature, electrons per second.
    pub dark_current_e_per_s: Option<Sp<f64>>,
    /// Sensor temperature, degrees Celsius.
    pub temperature_c: Option<Sp<f64>>,
    /// Dark signal non-uniformity, electrons (sigma of the fixed pattern).
    pub dsnu_e: Option<Sp<f64>>,
    /// Photo response non-uniformity, relative sigma of the fixed pattern.
    pub prnu: Option<Sp<f64>>,
    /// Conversion gain at the base ISO, DN per electron.
    pub conversion_gain_dn_per_e: Option<Sp<f64>>,
    /// ISO at unity analog gain.
    pub base_iso: Option<Sp<f64>>,
    /// Black level, DN.
    pub black_level_dn: Option<Sp<f64>>,
    /// ADC resolution, bits (8 to 16).
    pub bits: Option<Sp<i64>>,
    /// Fraction of hot, dead and stuck pixels.
    pub hot_pixel_rate: Option<Sp<f64>>,
    /// Fraction of dead pixels.
    pub dead_pixel_rate: Option<Sp<f64>>,
    /// Fraction of stuck pixels.
    pub stuck_pixel_rate: Option<Sp<f64>>,
    /// Seed of the fixed patterns (DSNU, PRNU, defects).
    pub sensor_seed: Option<Sp<i64>>,
    /// Colour filter array: `"none"` (monochrome), `"rggb"`, `"bggr"`, `"grbg"`, `"gbrg"`.
    pub cfa: Option<Sp<String>>,
    /// `"malvar"` (default) or `"bilinear"`.
    pub demosaic: Option<Sp<String>>,
    /// `"none"` (default), `"grey_world"`, `"illuminant"` (the scene's brightest light), or
    /// gains `[r, g, b]`.
    pub white_balance: Option<Sp<toml::Value>>,
    /// Colour correction matrix, three rows of three (default identity).
    pub color_matrix: Option<Sp<Vec<Vec<f32>>>>,
    /// Dark current doubles every this many degrees Celsius.
    pub dark_doubling_c: Option<Sp<f64>>,
    /// Temperature at which `dark_current_e_per_s` holds, degrees Celsius.
    pub reference_temperature_c: Option<Sp<f64>>,
    /// `"srgb"` (default), `"linear"` or `"gamma"`.
    pub tone_curve: Option<Sp<String>>,
    /// Exponent of `tone_curve = "gamma"` (default 2.2).
    pub gamma: Option<Sp<f64>>,
    /// Additive Gaussian noise injected after the ADC, DN (sigma).
    pub gaussian_noise_dn: Option<Sp<f64>>,
    /// Salt-and-pepper noise rate (fraction of pixels).
    pub salt_pepper_rate: Option<Sp<f64>>,
    /// Impulse (random-valued) noise rate (fraction of pixels).
    pub impulse_rate: Option<Sp<f64>>,
}

/// A texture given inline as `albedo_texture = { type = "...", ... }`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TextureDesc {
    /// `"image"`, `"checker"`, `"grid"` or `"noise"`.
    #[serde(rename = "type")]
    pub kind: Sp<String>,
    /// Image file, relative to the scene file (`image`).
    pub path: Option<Sp<String>>,
    /// Whether the image holds sRGB-encoded values (default true) or linear ones (`image`).
    pub srgb: Option<Sp<bool>>,
    /// Repetitions per unit of uv (default `[1, 1]`).
    pub uv_scale: Option<Sp<Vec<f32>>>,
    /// First colour (`checker`, `noise`) or background (`grid`).
    pub color_a: Option<Sp<Vec<f32>>>,
    /// Second colour (`checker`, `noise`) or line colour (`grid`).
    pub color_b: Option<Sp<Vec<f32>>>,
    /// Line width as a fraction of a cell (`grid`, default 0.05).
    pub line_width: Option<Sp<f32>>,
    /// Number of octaves (`noise`, default 4).
    pub octaves: Option<Sp<i64>>,
    /// Seed of the noise lattice (`noise`, default 0).
    pub seed: Option<Sp<i64>>,
}

/// `[materials.NAME]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDesc {
    /// `"lambertian"`, `"mirror"`, `"conductor"` or `"plastic"`.
    #[serde(rename = "type")]
    pub kind: Sp<String>,
    /// Diffuse reflectance (lambertian, plastic), linear RGB in [0, 1].
    pub albedo: Option<Sp<Vec<f32>>>,
    /// Textured diffuse reflectance (lambertian, plastic).
    pub albedo_texture: Option<Sp<TextureDesc>>,
    /// Specular reflectance colour (mirror, conductor), linear RGB in [0, 1].
    pub color: Option<Sp<Vec<f32>>>,
    /// GGX roughness alpha (conductor, plastic), in [0, 1]; 0 is a perfect mirror.
    pub roughness: Option<Sp<f32>>,
    /// Index of refraction of the plastic's coat (default 1.5).
    pub ior: Option<Sp<f32>>,
}

/// `[[object]]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectDesc {
    /// `"quad"`, `"plane"`, `"box"`, `"sphere"`, `"disk"`, `"cylinder"`, `"obj"`, `"gltf"`
    /// or `"group"` (several primitives in `parts`).
    #[serde(rename = "type")]
    pub kind: Sp<String>,
    /// A name for messages and metadata (default `object_N`).
    pub name: Option<Sp<String>>,
    /// Class name for segmentation labels (default `"object"`).
    pub class: Option<Sp<String>>,
    /// Name of a `[materials.NAME]` table (required, except for obj/gltf, whose own materials
    /// are used when absent).
    pub material: Option<Sp<String>>,
    /// Translation, metres.
    pub translate: Option<Sp<Vec<f32>>>,
    /// Rotation in degrees about world X, then Y, then Z.
    pub rotate_deg: Option<Sp<Vec<f32>>>,
    /// Uniform (number) or per-axis (`[x, y, z]`) scale.
    pub scale: Option<Sp<toml::Value>>,
    /// Size in metres: `[w, h]` (quad, plane) or `[x, y, z]` (box).
    pub size: Option<Sp<Vec<f32>>>,
    /// Radius, metres (sphere, disk, cylinder).
    pub radius: Option<Sp<f32>>,
    /// Height, metres (cylinder).
    pub height: Option<Sp<f32>>,
    /// Whether the cylinder has end caps (default true).
    pub capped: Option<Sp<bool>>,
    /// Tessellation: segments around (sphere, disk, cylinder).
    pub segments: Option<Sp<i64>>,
    /// Tessellation: rings pole to pole (sphere).
    pub rings: Option<Sp<i64>>,
    /// Mesh file relative to the scene file (obj, gltf).
    pub path: Option<Sp<String>>,
    /// Emitted luminance of the front faces, cd/m^2 (nits).
    pub emission_nits: Option<Sp<f32>>,
    /// Colour of the emission (normalised to unit luminance; default white).
    pub emission_color: Option<Sp<Vec<f32>>>,
    /// Turn the surface inside out: the front side (and emission) faces inwards (default false).
    pub flip_normals: Option<Sp<bool>>,
    /// Keyframed motion, instead of `translate` / `rotate_deg` / `scale`.
    pub keyframes: Option<Sp<Vec<Sp<KeyDesc>>>>,
    /// Extra keypoints `[[x, y, z], ...]` in the object's own frame (before its transform),
    /// metres; labelled with the mesh's corners.
    pub keypoints: Option<Sp<Vec<Sp<Vec<f32>>>>>,
    /// The primitives of a `type = "group"` object (`[[object.parts]]`), each with its own
    /// `translate`, `rotate_deg`, `scale` and optional `material` in the group's frame: one
    /// instance (one id, one class) made of several shapes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parts: Option<Sp<Vec<Sp<ObjectDesc>>>>,
}

/// `[[light]]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    /// `"point"`, `"spot"`, `"sun"`, `"area"` or `"environment"`.
    #[serde(rename = "type")]
    pub kind: Sp<String>,
    /// A name for messages (default `light_N`).
    pub name: Option<Sp<String>>,
    /// Colour (normalised to unit luminance; default white).
    pub color: Option<Sp<Vec<f32>>>,
    /// Position, metres (point, spot).
    pub position: Option<Sp<Vec<f32>>>,
    /// Point the spot is aimed at, metres.
    pub look_at: Option<Sp<Vec<f32>>>,
    /// Luminous intensity, candela (point, spot: on the axis).
    pub intensity_cd: Option<Sp<f32>>,
    /// Full intensity inside this angle from the axis, degrees (spot).
    pub inner_angle_deg: Option<Sp<f32>>,
    /// No light outside this angle, degrees (spot).
    pub outer_angle_deg: Option<Sp<f32>>,
    /// Direction the sunlight travels (from the sun into the scene).
    pub direction: Option<Sp<Vec<f32>>>,
    /// Illuminance on a surface facing the sun, lux (sun).
    pub illuminance_lux: Option<Sp<f32>>,
    /// Luminance, cd/m^2 (area, environment).
    pub luminance_nits: Option<Sp<f32>>,
    /// Rectangle size `[w, h]`, metres (area; in its local XY plane, emitting along +z).
    pub size: Option<Sp<Vec<f32>>>,
    /// Translation, metres (area).
    pub translate: Option<Sp<Vec<f32>>>,
    /// Rotation in degrees about world X, then Y, then Z (area).
    pub rotate_deg: Option<Sp<Vec<f32>>>,
    /// Whether the area light emits from both faces (default false).
    pub two_sided: Option<Sp<bool>>,
}

impl Default for KeyDesc {
    /// A key at time 0 with no pose keys.
    fn default() -> Self {
        Self {
            time_s: sp(0.0),
            translate: None,
            rotate_deg: None,
            scale: None,
            position: None,
            look_at: None,
            up: None,
        }
    }
}

default_with_type!(TextureDesc {
    path,
    srgb,
    uv_scale,
    color_a,
    color_b,
    line_width,
    octaves,
    seed
});
default_with_type!(MaterialDesc {
    albedo,
    albedo_texture,
    color,
    roughness,
    ior
});
default_with_type!(ObjectDesc {
    name,
    class,
    material,
    translate,
    rotate_deg,
    scale,
    size,
    radius,
    height,
    capped,
    segments,
    rings,
    path,
    emission_nits,
    emission_color,
    flip_normals,
    keyframes,
    keypoints,
    parts,
});
default_with_type!(LightDesc {
    name,
    color,
    position,
    look_at,
    intensity_cd,
    inner_angle_deg,
    outer_angle_deg,
    direction,
    illuminance_lux,
    luminance_nits,
    size,
    translate,
    rotate_deg,
    two_sided,
});
