//! Validation of dataset files: the [`super::desc`] schema checked into a [`DatasetSpec`], each
//! failure an [`Error::Input`] at the value's file, line and column naming the key and what was
//! expected.

use super::desc::*;
use super::*;
use crate::error::{Error, Result};
use crate::scene::desc::{MaterialDesc, ObjectDesc, SceneDesc, Sp, TextureDesc, sp};
use crate::scene::validate::{Ctx, quoted};
use std::path::{Path, PathBuf};

/// Parses and validates `text` (see [`super::load_str`]).
pub fn parse(text: &str, file: &Path, dir: &Path) -> Result<DatasetSpec> {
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
    let distractors = distractors(&v, desc.distractors.as_ref().map(|t| t.get_ref()))?;
    let background = background(&v, desc.background.as_ref().map(|t| t.get_ref()))?;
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
        distractors,
        background,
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
        defocus_probability: v.num(
            &t.defocus_probability,
            "defocus_probability",
            0.0,
            1.0,
            0.0,
            "a probability",
        )?,
        f_number: v.range(&t.f_number, "f_number", 0.5, 256.0, (1.4, 8.0))?,
        focus: match &t.focus {
            None => vec![Focus::Object],
            Some(val) => v.names(val, "focus", Focus::NAMES, Focus::from_name)?,
        },
    })
}

fn objects(v: &V, t: Option<&ObjectsTable>) -> Result<ObjectsSpec> {
    let default = ObjectsTable::default();
    let t = t.unwrap_or(&default);
    let ctx = v.ctx;
    let count = v.count(&t.count, "count", 0, 1000, (3, 6))?;
    let types = primitives(ctx, t.types.as_ref())?;
    let mut meshes = Vec::new();
    for p in t.meshes.as_ref().map(|m| m.get_ref().as_slice()).unwrap_or(&[]) {
        meshes.push(mesh(ctx, p)?);
    }
    let mut assemblies = Vec::new();
    for a in t.assemblies.as_ref().map(|m| m.get_ref().as_slice()).unwrap_or(&[]) {
        assemblies.push(Assembly::from_name(a.get_ref()).ok_or_else(|| {
            ctx.err(
                a.span(),
                format!(
                    "key `assemblies`: expected one of {}, got \"{}\"",
                    quoted(Assembly::NAMES),
                    a.get_ref()
                ),
            )
        })?);
    }
    if types.is_empty() && meshes.is_empty() && assemblies.is_empty() && count.hi > 0 {
        let span = t.types.as_ref().map_or(0..0, |s| s.span());
        return Err(ctx.err(
            span,
            "key `types`: expected at least one type (or a file in `meshes`, or `assemblies`)",
        ));
    }
    let classes = classes(ctx, t.classes.as_ref())?;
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
        assemblies,
        depth_factor: v.range(&t.depth_factor, "depth_factor", 0.01, 100.0, (0.3, 1.5))?,
    })
}

/// `types = [...]`: primitive names (default all five).
fn primitives(ctx: &Ctx, types: Option<&Sp<Vec<Sp<String>>>>) -> Result<Vec<Primitive>> {
    match types {
        None => Ok(vec![
            Primitive::Box,
            Primitive::Sphere,
            Primitive::Cylinder,
            Primitive::Quad,
            Primitive::Disk,
        ]),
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
            .collect(),
    }
}

fn distractors(v: &V, t: Option<&DistractorsTable>) -> Result<DistractorsSpec> {
    let default = DistractorsTable::default();
    let t = t.unwrap_or(&default);
    let count = v.count(&t.count, "count", 0, 1000, (0, 0))?;
    let types = primitives(v.ctx, t.types.as_ref())?;
    if types.is_empty() && count.hi > 0 {
        let span = t.types.as_ref().map_or(0..0, |s| s.span());
        return Err(v.ctx.err(span, "key `types`: expected at least one primitive type"));
    }
    Ok(DistractorsSpec {
        count,
        types,
        size_m: v.range(&t.size_m, "size_m", 0.001, 1000.0, (0.1, 0.6))?,
    })
}

fn background(v: &V, t: Option<&BackgroundTable>) -> Result<BackgroundSpec> {
    let default = BackgroundTable::default();
    let t = t.unwrap_or(&default);
    Ok(BackgroundSpec {
        backdrops: v.count(&t.backdrops, "backdrops", 0, 64, (0, 0))?,
        backdrop_width_m: v.range(&t.backdrop_width_m, "backdrop_width_m", 0.01, 1e4, (2.0, 6.0))?,
        backdrop_height_m: v.range(&t.backdrop_height_m, "backdrop_height_m", 0.01, 1e4, (1.0, 3.0))?,
    })
}

/// `classes = "type"` (default) or a non-empty list of non-empty names.
fn classes(ctx: &Ctx, classes: Option<&Sp<toml::Value>>) -> Result<Classes> {
    Ok(match classes {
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
    let object = ObjectDesc {
        kind: sp(kind.to_string()),
        path: Some(sp(path.to_string_lossy().into_owned())),
        ..Default::default()
    };
    let scene = probe_scene(SceneDesc {
        object: vec![sp(object)],
        ..Default::default()
    })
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
    let texture = TextureDesc {
        kind: sp("image".into()),
        path: Some(sp(path.to_string_lossy().into_owned())),
        ..Default::default()
    };
    let material = MaterialDesc {
        kind: sp("lambertian".into()),
        albedo_texture: Some(sp(texture)),
        ..Default::default()
    };
    let quad = ObjectDesc {
        kind: sp("quad".into()),
        size: Some(sp(vec![1.0, 1.0])),
        material: Some(sp("m".into())),
        ..Default::default()
    };
    probe_scene(SceneDesc {
        materials: [("m".to_string(), sp(material))].into(),
        object: vec![sp(quad)],
        ..Default::default()
    })
    .map_err(|e| {
        ctx.err(
            p.span(),
            format!("key `images`: {}: {}", p.get_ref(), inner_message(&e)),
        )
    })?;
    Ok(path)
}

/// Loads the scene `desc` with a small camera added.
fn probe_scene(mut desc: SceneDesc) -> Result<crate::scene::Scene> {
    desc.camera = Some(sp(crate::scene::desc::CameraDesc {
        position: Some(sp(vec![0.0, 0.0, 10.0])),
        look_at: Some(sp(vec![0.0, 0.0, 0.0])),
        resolution: Some(sp(vec![8, 8])),
        focal_length_mm: Some(sp(35.0)),
        ..Default::default()
    }));
    crate::scene::load_desc(&desc, Path::new("<probe>"), Path::new("."))
}

/// The message of an error without the location in the probe scene.
fn inner_message(e: &Error) -> String {
    match e {
        Error::Input { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

fn materials(v: &V, t: Option<&MaterialsTable>) -> Result<MaterialsSpec> {
    let default = MaterialsTable::default();
    let t = t.unwrap_or(&default);
    let ctx = v.ctx;
    let types = material_types(v, t.types.as_ref())?;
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

/// `types = { lambertian = w, ... }`: the kinds with weight > 0 (at least one), or the default
/// mix.
fn material_types(v: &V, types: Option<&Sp<MaterialWeights>>) -> Result<Vec<(MaterialKind, f64)>> {
    let ctx = v.ctx;
    Ok(match types {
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
