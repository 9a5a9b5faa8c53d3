//! A loaded scene as a Mitsuba 3 scene (`mitsuba == 3.9`): `scene.xml` (format version
//! 3.0.0), one PLY per shape in `meshes/`, textures in `textures/`, and `export.json` (the
//! [`ExportReport`]).
//!
//! Rendered with `scalar_rgb` (or any RGB variant), the scene gives camsim's scene radiance
//! (`radiance.exr`): camsim's linear Rec.709 RGB with luminance in nits is written as
//! Mitsuba's RGB radiance, intensity and irradiance unchanged, the integrator is `path`
//! with camsim's `max_depth` (both count path segments, 1 = emitters only) and the film
//! uses a one-pixel box filter like camsim's.
//!
//! `scene.xml` declares `spp`, `max_depth`, `width`, `height` and `seed` as defaults, so a
//! caller can override them: `mi.load_file("scene.xml", spp=256, width=64, height=64)`.
//! Mitsuba (3.5 and later) merges shapes that share a BSDF unless loaded with
//! `optimize=False`; with it, `scene.shapes()` is in the XML's order, the order of
//! [`ExportReport::shapes`].
//! Another width keeps the horizontal field of view (camsim's `with_resolution`).
//!
//! Camera: Mitsuba's camera frame has +x to the left and +y up looking along +z, camsim's
//! is OpenCV's (x right, y down, z forward), so `to_world = [R diag(-1, -1, 1) | c]`.
//! The field of view is `2 atan(W / (2 fx))` along x (for a thin lens `fx` includes the
//! image distance); Mitsuba's principal point offsets are fractions of the image size with
//! the opposite sign of camsim's pixel offsets.

use super::mitsuba_material::{TextureSink, write_bsdf};
use super::mitsuba_mesh::{build_mesh, mesh_groups, ply_bytes};
use super::xml::{Xml, num, vec3};
use super::{ExportOptions, ExportReport, ShapeRecord};
use crate::camera::{ApertureShape, Camera, Shutter};
use crate::error::{Error, Result};
use crate::image::io::write_atomic;
use crate::light::Light;
use crate::math::Vec3;
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// Mitsuba's camera-to-world matrix (row-major 4x4) of `camera` at `time_s`:
/// `[R diag(-1, -1, 1) | c]` with `R` camsim's OpenCV camera-to-world rotation.
pub fn camera_to_world(camera: &Camera, time_s: f64) -> [[f32; 4]; 4] {
    let (c, r) = camera.pose_at(time_s);
    let cols = [-r.x_axis, -r.y_axis, r.z_axis, c];
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate().take(3) {
        for (j, col) in cols.iter().enumerate() {
            row[j] = col[i];
        }
    }
    m[3][3] = 1.0;
    m
}

/// Horizontal field of view of `camera`, degrees: `2 atan(W / (2 fx))`.
pub fn fov_x_deg(camera: &Camera) -> f32 {
    (2.0 * (camera.width as f32 / (2.0 * camera.fx)).atan()).to_degrees()
}

/// Mitsuba's `principal_point_offset_x/y`: camsim's offset in pixels (+x right, +y down)
/// as a fraction of the image size, negated (Mitsuba moves the image window, not the axis).
pub fn principal_point_offset(camera: &Camera) -> (f32, f32) {
    let o = camera.principal_point_offset_px;
    (-o.x / camera.width as f32, -o.y / camera.height as f32)
}

/// What of `scene` Mitsuba cannot reproduce, one line each.
pub fn not_exported(scene: &Scene, time_s: f64) -> Vec<String> {
    let cam = &scene.camera;
    let mut out = Vec::new();
    if scene.has_motion() {
        out.push(format!(
            "motion blur (Mitsuba 3 ignores shutter times, its issue 1343): the camera and moving objects are placed where they are at t = {time_s} s"
        ));
    }
    if scene.render.frames > 1 {
        out.push(format!(
            "frames after the exported one (the scene has {}; export each with its own time)",
            scene.render.frames
        ));
    }
    if let Shutter::Rolling { row_readout_s } = cam.shutter {
        out.push(format!(
            "rolling shutter (row readout {row_readout_s} s): every row is exposed at the same time"
        ));
    }
    if !cam.distortion.is_identity() {
        let d = &cam.distortion;
        out.push(format!(
            "lens distortion (Brown-Conrady k1 {} k2 {} k3 {} p1 {} p2 {}): Mitsuba's cameras are distortion-free",
            d.k1, d.k2, d.k3, d.p1, d.p2
        ));
    }
    if cam.diffraction {
        out.push("diffraction (the Airy blur of the aperture at each channel's wavelength)".into());
    }
    if let Some(tl) = &cam.thin_lens {
        if let ApertureShape::Blades { blades, .. } = tl.aperture {
            out.push(format!(
                "aperture blades ({blades}): Mitsuba's thinlens aperture is round (same radius f / (2 N))"
            ));
        }
        if cam.principal_point_offset_px != crate::math::Vec2::ZERO {
            out.push(format!(
                "principal point offset ({} px) with a thin lens: Mitsuba's thinlens has none",
                cam.principal_point_offset_px
            ));
        }
    }
    out.push(format!(
        "image sensor \"{}\" (noise, CFA, ADC, development): the export renders scene radiance, like camsim's radiance.exr",
        scene.sensor.name
    ));
    out.push("exposure and metering (f-number, shutter time, ISO): the export renders scene radiance".into());
    out
}

fn default(x: &mut Xml, name: &str, value: &str) {
    x.leaf("default", &[("name", name), ("value", value)]);
}

fn sensor(x: &mut Xml, scene: &Scene, time_s: f64) {
    let cam = &scene.camera;
    let kind = if cam.thin_lens.is_some() {
        "thinlens"
    } else {
        "perspective"
    };
    x.open("sensor", &[("type", kind)]);
    x.prop("string", "fov_axis", "x");
    x.prop("float", "fov", &num(fov_x_deg(cam)));
    x.prop("float", "near_clip", "0.001");
    x.prop("float", "far_clip", &num((scene.radius() * 10.0).max(1e4)));
    match &cam.thin_lens {
        Some(tl) => {
            x.prop(
                "float",
                "aperture_radius",
                &num(crate::camera::lens::aperture_radius_m(
                    cam.lens.focal_length_mm,
                    cam.exposure.unmetered_f_number(),
                )),
            );
            x.prop("float", "focus_distance", &num(tl.focus_distance_m));
        }
        None => {
            let (px, py) = principal_point_offset(cam);
            x.prop("float", "principal_point_offset_x", &num(px));
            x.prop("float", "principal_point_offset_y", &num(py));
        }
    }
    x.open("transform", &[("name", "to_world")]);
    let m = camera_to_world(cam, time_s);
    let value: Vec<String> = m.iter().flatten().map(|v| num(*v)).collect();
    x.leaf("matrix", &[("value", &value.join(" "))]);
    x.close();
    x.open("sampler", &[("type", "independent")]);
    x.prop("integer", "sample_count", "$spp");
    x.prop("integer", "seed", "$seed");
    x.close();
    x.open("film", &[("type", "hdrfilm")]);
    x.prop("integer", "width", "$width");
    x.prop("integer", "height", "$height");
    x.prop("string", "pixel_format", "rgb");
    x.prop("string", "component_format", "float32");
    x.leaf("rfilter", &[("type", "box")]);
    x.close();
    x.close();
}

fn light(x: &mut Xml, l: &Light) {
    match *l {
        Light::Point { position, intensity } => {
            x.open("emitter", &[("type", "point")]);
            x.prop("point", "position", &vec3(position));
            x.prop("rgb", "intensity", &vec3(intensity));
        }
        Light::Spot {
            position,
            axis,
            intensity,
            cos_inner,
            cos_outer,
        } => {
            x.open("emitter", &[("type", "spot")]);
            let up = if axis.y.abs() > 0.9 { Vec3::X } else { Vec3::Y };
            x.open("transform", &[("name", "to_world")]);
            x.leaf(
                "lookat",
                &[
                    ("origin", &vec3(position)),
                    ("target", &vec3(position + axis)),
                    ("up", &vec3(up)),
                ],
            );
            x.close();
            x.prop("rgb", "intensity", &vec3(intensity));
            let outer = cos_outer.clamp(-1.0, 1.0).acos().to_degrees();
            // Mitsuba divides by (cutoff - beam_width): keep them apart.
            let inner = cos_inner.clamp(-1.0, 1.0).acos().to_degrees().min(outer * (1.0 - 1e-5));
            x.prop("float", "cutoff_angle", &num(outer));
            x.prop("float", "beam_width", &num(inner));
        }
        Light::Sun { direction, irradiance } => {
            x.open("emitter", &[("type", "directional")]);
            x.prop("vector", "direction", &vec3(direction));
            x.prop("rgb", "irradiance", &vec3(irradiance));
        }
        Light::Environment { radiance } => {
            x.open("emitter", &[("type", "constant")]);
            x.prop("rgb", "radiance", &vec3(radiance));
        }
    }
    x.close();
}

/// Writes `scene` as a Mitsuba 3 scene into `dir` (created if needed): `scene.xml`,
/// `meshes/*.ply`, `textures/*.exr` and `export.json`. Moving objects and the camera are
/// placed at the time of frame `options.frame`.
pub fn export_mitsuba(scene: &Scene, dir: &Path, options: &ExportOptions) -> Result<ExportReport> {
    let meshes_dir = dir.join("meshes");
    std::fs::create_dir_all(&meshes_dir).map_err(|e| Error::io(&meshes_dir, e))?;
    let time_s = scene.render.frame_time_s(options.frame);
    let cam = &scene.camera;
    let mut report = ExportReport {
        not_exported: not_exported(scene, time_s),
        ..Default::default()
    };

    let mut x = Xml::new();
    x.comment(&format!(
        "camsim export of {} (frame {}, t = {time_s} s) for Mitsuba 3; renders camsim's radiance.exr",
        scene.source.display(),
        options.frame
    ));
    for line in &report.not_exported {
        x.comment(&format!("not exported: {line}"));
    }
    x.open("scene", &[("version", "3.0.0")]);
    default(&mut x, "spp", &options.spp.unwrap_or(scene.render.spp).to_string());
    default(
        &mut x,
        "max_depth",
        &options.max_depth.unwrap_or(scene.render.max_depth).to_string(),
    );
    default(&mut x, "width", &cam.width.to_string());
    default(&mut x, "height", &cam.height.to_string());
    default(&mut x, "seed", "0");

    x.open("integrator", &[("type", "path")]);
    x.prop("integer", "max_depth", "$max_depth");
    x.prop("boolean", "hide_emitters", "false");
    x.close();
    sensor(&mut x, scene, time_s);

    let groups = mesh_groups(scene);
    let mut sink = TextureSink::new(dir, options.bake_size);
    let mut written = vec![false; scene.materials.len()];
    for g in &groups {
        let m = g.material as usize;
        if !written[m] {
            written[m] = true;
            write_bsdf(&mut x, &format!("mat{m}"), &scene.materials[m], &mut sink)?;
        }
    }
    for l in &scene.lights {
        light(&mut x, l);
    }

    let back_offset = 1e-5 * scene.radius().max(1.0);
    let mut used_ids = std::collections::HashSet::new();
    let mut mesh_files = Vec::new();
    for g in &groups {
        let inst = &scene.instances[g.instance as usize];
        let base = format!("inst{}_m{}", inst.instance_id, g.material);
        let mut id = base.clone();
        let mut k = 1;
        while !used_ids.insert(id.clone()) {
            id = format!("{base}_{k}");
            k += 1;
        }
        let moving = g
            .triangles
            .first()
            .is_some_and(|&t| scene.geometry.triangles[t as usize].moving);
        let transform = inst.motion.as_ref().filter(|_| moving).map(|m| m.transform(time_s));
        let sides: &[bool] = match g.emission {
            Some((_, true)) => &[false, true],
            _ => &[false],
        };
        for &back in sides {
            let id = if back { format!("{id}_back") } else { id.clone() };
            let mesh = build_mesh(scene, g, transform.as_ref(), back.then_some(back_offset));
            let rel = PathBuf::from(format!("meshes/{id}.ply"));
            let path = dir.join(&rel);
            write_atomic(&path, &ply_bytes(&mesh))?;
            mesh_files.push(path);
            x.open("shape", &[("type", "ply"), ("id", &id)]);
            x.prop("string", "filename", &rel.to_string_lossy());
            if !g.smooth {
                x.prop("boolean", "face_normals", "true");
            }
            x.leaf("ref", &[("id", &format!("mat{}", g.material))]);
            if let Some((radiance, _)) = g.emission {
                x.open("emitter", &[("type", "area")]);
                x.prop("rgb", "radiance", &vec3(radiance));
                x.close();
            }
            x.close();
            report.shapes.push(ShapeRecord {
                id,
                instance_id: inst.instance_id,
                class_id: inst.class_id,
                material_id: g.material,
                file: rel,
            });
        }
    }
    x.close();

    let xml_path = dir.join("scene.xml");
    write_atomic(&xml_path, x.finish().as_bytes())?;
    report.files.push(xml_path);
    report.files.extend(mesh_files);
    report.files.append(&mut sink.files);
    report.baked = sink.baked;
    let json_path = dir.join("export.json");
    report.files.push(json_path.clone());
    let text = serde_json::to_string_pretty(&report).map_err(|e| Error::Encode {
        path: "export.json".into(),
        message: e.to_string(),
    })?;
    write_atomic(&json_path, text.as_bytes())?;
    Ok(report)
}
