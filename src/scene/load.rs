//! Scene file -> [`Scene`]: parsing, every validation, render settings, materials and
//! textures. The camera is built in [`super::camera_load`], objects and lights in
//! [`super::build`].
//!
//! The load path never panics on user input: every problem is an [`crate::error::Error::Input`] naming
//! the file, line, column, key and what was expected.

use crate::error::Result;
use crate::math::{Vec2, Vec3};
use crate::scene::build::Builder;
use crate::scene::desc::{MaterialDesc, RenderDesc, SceneDesc, Sp, TextureDesc};
use crate::scene::texture::{ImageTexture, Texture};
use crate::scene::validate::Ctx;
use crate::scene::{RenderSettings, Scene, SurfaceMaterial};
use std::collections::BTreeMap;
use std::path::Path;

/// Loads and validates the scene file at `path`.
pub fn load(path: &Path) -> Result<Scene> {
    let text = read_input_text(path, "scene")?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_str(&text, path, &dir)
}

/// The text of the UTF-8 TOML input file `path` (a `kind` file: "scene", "dataset"), read
/// through [`crate::input::read_text`]: a folder, a pipe, a device, a missing file or one
/// over [`crate::input::TEXT_MAX_BYTES`] is a usage error, invalid UTF-8 an error located at
/// the first bad byte (exit code 2 for all).
pub fn read_input_text(path: &Path, kind: &str) -> Result<String> {
    crate::input::read_text(path, &format!("{kind} file"), crate::input::TEXT_MAX_BYTES)
}

/// Loads a scene from `text`, reporting errors against `file` and resolving relative paths
/// against `dir`.
pub fn load_str(text: &str, file: &Path, dir: &Path) -> Result<Scene> {
    let ctx = Ctx {
        file,
        src: text,
        dir: dir.to_path_buf(),
    };
    let desc: SceneDesc = toml::from_str(text).map_err(|e| ctx.from_toml(&e))?;
    build(&ctx, &desc)
}

/// Loads a scene from its description `desc` (built in code, e.g. by the dataset generator),
/// with every check of [`load_str`]; errors name `file` (at line 1: a description built in
/// code has no text) and relative paths resolve against `dir`.
pub fn load_desc(desc: &SceneDesc, file: &Path, dir: &Path) -> Result<Scene> {
    let ctx = Ctx {
        file,
        src: "",
        dir: dir.to_path_buf(),
    };
    build(&ctx, desc)
}

/// Validates `desc` and builds the scene.
fn build(ctx: &Ctx, desc: &SceneDesc) -> Result<Scene> {
    let file = ctx.file;
    let render = render_settings(ctx, desc.render.as_ref())?;
    let Some(cam) = desc.camera.as_ref() else {
        return Err(ctx.err(
            0..0,
            "missing table [camera] (position, look_at, resolution and focal_length_mm or fov_deg)",
        ));
    };
    let camera = crate::scene::camera_load::camera(ctx, cam)?;
    let sensor = crate::scene::sensor_load::sensor(ctx, desc.sensor.as_ref())?;
    let mut materials = Vec::new();
    let mut names = BTreeMap::new();
    for (name, m) in &desc.materials {
        names.insert(name.clone(), materials.len() as u32);
        materials.push(material(ctx, name, m)?);
    }
    let mut builder = Builder::new(ctx, materials, names);
    for (i, o) in desc.object.iter().enumerate() {
        builder.object(i, o)?;
    }
    for (i, l) in desc.light.iter().enumerate() {
        builder.light(i, l)?;
    }
    if builder.geometry.triangles.is_empty() && builder.lights.is_empty() {
        return Err(ctx.err(0..0, "the scene has no [[object]] and no [[light]]: nothing to render"));
    }
    let mut scene = builder.finish(file.to_path_buf(), camera, sensor, render);
    let radius = scene.radius();
    crate::scene::sensor_load::resolve_illuminant(&mut scene.sensor, &scene.lights, &scene.emitters, radius);
    scene
        .warnings
        .extend(crate::scene::sensor_load::iso_warning(&scene.camera, &scene.sensor));
    Ok(scene)
}

fn render_settings(ctx: &Ctx, r: Option<&Sp<RenderDesc>>) -> Result<RenderSettings> {
    let mut s = RenderSettings::default();
    let Some(r) = r else { return Ok(s) };
    let r = r.get_ref();
    if let Some(v) = &r.spp {
        s.spp = ctx.int_in(v, "spp", 1, 1 << 20)? as u32;
    }
    if let Some(v) = &r.max_depth {
        s.max_depth = ctx.int_in(v, "max_depth", 1, 1024)? as u32;
    }
    if let Some(v) = &r.seed {
        s.seed = ctx.int_in(v, "seed", 0, i64::MAX)? as u64;
    }
    if let Some(v) = &r.frame_rate {
        let f = *v.get_ref();
        if !(f.is_finite() && f > 0.0 && f <= 1e6) {
            return Err(ctx.err(
                v.span(),
                format!("key `frame_rate`: expected frames per second in (0, 1e6], got {f}"),
            ));
        }
        s.frame_rate = f;
    }
    if let Some(v) = &r.frames {
        s.frames = ctx.int_in(v, "frames", 1, 100_000)? as u32;
    }
    Ok(s)
}

fn material(ctx: &Ctx, name: &str, m: &Sp<MaterialDesc>) -> Result<SurfaceMaterial> {
    let d = m.get_ref();
    let kind = ctx.choice(&d.kind, "type", &["lambertian", "mirror", "conductor", "plastic"])?;
    let allowed: &[&str] = match kind {
        "lambertian" => &["albedo", "albedo_texture"],
        "mirror" => &["color"],
        "conductor" => &["color", "roughness"],
        _ => &["albedo", "albedo_texture", "roughness", "ior"],
    };
    let present = [
        ("albedo", d.albedo.as_ref().map(|v| v.span())),
        ("albedo_texture", d.albedo_texture.as_ref().map(|v| v.span())),
        ("color", d.color.as_ref().map(|v| v.span())),
        ("roughness", d.roughness.as_ref().map(|v| v.span())),
        ("ior", d.ior.as_ref().map(|v| v.span())),
    ];
    ctx.only_keys(&format!("[materials.{name}]"), kind, &present, allowed)?;
    let albedo = || -> Result<Texture> {
        match (&d.albedo, &d.albedo_texture) {
            (Some(a), None) => Ok(Texture::Constant(ctx.reflectance(a, "albedo")?)),
            (None, Some(t)) => texture(ctx, t),
            (None, None) => Err(ctx.err(
                d.kind.span(),
                format!("[materials.{name}]: missing key `albedo` (or `albedo_texture`)"),
            )),
            (Some(a), Some(_)) => Err(ctx.err(a.span(), "give either `albedo` or `albedo_texture`, not both")),
        }
    };
    let color = || -> Result<Vec3> {
        match &d.color {
            Some(c) => ctx.reflectance(c, "color"),
            None => Err(ctx.err(
                d.kind.span(),
                format!("[materials.{name}]: missing key `color` (linear RGB reflectance)"),
            )),
        }
    };
    let roughness = || -> Result<f32> {
        match &d.roughness {
            Some(r) => ctx.in_range(r, "roughness", 0.0, 1.0),
            None => Err(ctx.err(
                d.kind.span(),
                format!("[materials.{name}]: missing key `roughness` (GGX alpha in [0, 1])"),
            )),
        }
    };
    Ok(match kind {
        "lambertian" => SurfaceMaterial::Lambertian { albedo: albedo()? },
        "mirror" => SurfaceMaterial::Mirror { color: color()? },
        "conductor" => SurfaceMaterial::Conductor {
            color: color()?,
            alpha: roughness()?,
        },
        _ => {
            let ior = match &d.ior {
                Some(v) => ctx.in_range(v, "ior", 1.0001, 4.0)?,
                None => 1.5,
            };
            SurfaceMaterial::Plastic {
                diffuse: albedo()?,
                ior,
                alpha: roughness()?,
            }
        }
    })
}

/// Builds a texture from its inline table.
pub fn texture(ctx: &Ctx, t: &Sp<TextureDesc>) -> Result<Texture> {
    let d = t.get_ref();
    let kind = ctx.choice(&d.kind, "type", &["image", "checker", "grid", "noise"])?;
    let allowed: &[&str] = match kind {
        "image" => &["path", "srgb", "uv_scale"],
        "checker" => &["color_a", "color_b", "uv_scale"],
        "grid" => &["color_a", "color_b", "line_width", "uv_scale"],
        _ => &["color_a", "color_b", "octaves", "seed", "uv_scale"],
    };
    let present = [
        ("path", d.path.as_ref().map(|v| v.span())),
        ("srgb", d.srgb.as_ref().map(|v| v.span())),
        ("color_a", d.color_a.as_ref().map(|v| v.span())),
        ("color_b", d.color_b.as_ref().map(|v| v.span())),
        ("line_width", d.line_width.as_ref().map(|v| v.span())),
        ("octaves", d.octaves.as_ref().map(|v| v.span())),
        ("seed", d.seed.as_ref().map(|v| v.span())),
    ];
    ctx.only_keys("texture", kind, &present, allowed)?;
    let uv_scale = match &d.uv_scale {
        Some(s) => ctx.size2(s, "uv_scale")?,
        None => Vec2::ONE,
    };
    let color = |v: &Option<Sp<Vec<f32>>>, key: &str, default: Vec3| -> Result<Vec3> {
        v.as_ref().map_or(Ok(default), |v| ctx.reflectance(v, key))
    };
    let (a, b) = (
        color(&d.color_a, "color_a", Vec3::splat(0.8))?,
        color(&d.color_b, "color_b", Vec3::splat(0.2))?,
    );
    Ok(match kind {
        "image" => {
            let Some(p) = &d.path else {
                return Err(ctx.err(d.kind.span(), "image texture: missing key `path`"));
            };
            let path = ctx.existing_path(p, "path")?;
            let srgb = d.srgb.as_ref().is_none_or(|s| *s.get_ref());
            let img =
                ImageTexture::load(&path, srgb, uv_scale).map_err(|e| ctx.err(p.span(), format!("key `path`: {e}")))?;
            Texture::Image(img)
        }
        "checker" => Texture::Checker {
            color_a: a,
            color_b: b,
            uv_scale,
        },
        "grid" => {
            let line_width = match &d.line_width {
                Some(v) => ctx.in_range(v, "line_width", 0.0, 1.0)?,
                None => 0.05,
            };
            Texture::Grid {
                color_a: a,
                color_b: b,
                line_width,
                uv_scale,
            }
        }
        _ => {
            let octaves = d.octaves.as_ref().map_or(Ok(4), |v| ctx.int_in(v, "octaves", 1, 16))? as u32;
            let seed = d
                .seed
                .as_ref()
                .map_or(Ok(0), |v| ctx.int_in(v, "seed", 0, u32::MAX as i64))? as u32;
            Texture::Noise {
                color_a: a,
                color_b: b,
                octaves,
                seed,
                uv_scale,
            }
        }
    })
}
