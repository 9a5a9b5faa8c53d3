//! The example scenes of `docs/scene-format.md` load, and load to what the document says.
//!
//! Every ```toml block of the document is a complete scene whose first line names its copy
//! under `tests/data/good/`; [`every_doc_example_is_a_fixture_and_loads`] checks that the
//! block and the file are identical and that the file loads, and the other tests check
//! something specific about each example (object, triangle and light counts, camera
//! intrinsics, materials, ids).

use camsim::light::Light;
use camsim::scene::{Scene, SurfaceMaterial, load};
use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn good(name: &str) -> PathBuf {
    root().join("tests/data/good").join(name)
}

fn load_good(name: &str) -> Scene {
    let path = good(name);
    match load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{} does not load: {e}", path.display()),
    }
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

/// Default tessellation of the round primitives (96 segments, 48 rings): `2 * 96 * 47`.
const DEFAULT_SPHERE_TRIANGLES: usize = 2 * 96 * 47;

/// The ```toml blocks of the scene-format document: (first line, whole block text).
fn doc_toml_blocks() -> Vec<(String, String)> {
    let doc = fs::read_to_string(root().join("docs/scene-format.md")).expect("docs/scene-format.md exists");
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in doc.lines() {
        match &mut current {
            None if line.trim_start().starts_with("```toml") => current = Some(String::new()),
            None => {}
            Some(_) if line.trim_start().starts_with("```") => {
                let text = current.take().expect("inside a block");
                let first = text.lines().next().unwrap_or_default().to_string();
                blocks.push((first, text));
            }
            Some(text) => {
                text.push_str(line);
                text.push('\n');
            }
        }
    }
    assert!(current.is_none(), "docs/scene-format.md: unterminated ```toml block");
    blocks
}

#[test]
fn every_doc_example_is_a_fixture_and_loads() {
    let blocks = doc_toml_blocks();
    assert!(
        blocks.len() >= 9,
        "expected the document's examples, found {} ```toml blocks",
        blocks.len()
    );
    let mut named = BTreeSet::new();
    for (first, text) in &blocks {
        let rel = first
            .strip_prefix("# tests/data/good/")
            .unwrap_or_else(|| panic!("a ```toml block must start with `# tests/data/good/NAME.toml`, got {first:?}"));
        assert!(named.insert(rel.to_string()), "two doc examples claim {rel}");
        let path = good(rel);
        let file = fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (extract the doc example into it)", path.display()));
        assert_eq!(
            &file,
            text,
            "{} differs from its example in docs/scene-format.md",
            path.display()
        );
        if let Err(e) = load(&path) {
            panic!("doc example {rel} does not load: {e}");
        }
    }
    // And every good fixture is shown in the document.
    let files: BTreeSet<String> = fs::read_dir(root().join("tests/data/good"))
        .expect("tests/data/good exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    assert_eq!(
        files, named,
        "tests/data/good/*.toml and the examples of docs/scene-format.md differ"
    );
}

#[test]
fn minimal_scene_fits_square_pixels_in_the_default_sensor() {
    let s = load_good("minimal.toml");
    assert_eq!(s.instances.len(), 1);
    assert_eq!(s.geometry.triangles.len(), DEFAULT_SPHERE_TRIANGLES);
    assert_eq!(s.lights.len(), 1);
    assert!(s.emitters.is_empty());
    assert_eq!(s.instances[0].name, "object_1");
    assert_eq!(s.classes, ["object"]);
    let c = &s.camera;
    assert_eq!((c.width, c.height), (320, 240));
    // Full frame 36 x 24 mm, 4:3 image: pitch min(36/320, 24/240) = 0.1 mm, used 32 x 24 mm.
    assert!(close(c.lens.sensor_width_mm, 32.0, 1e-4) && close(c.lens.sensor_height_mm, 24.0, 1e-4));
    assert!(close(c.fx, 35.0 / 0.1, 1e-2) && close(c.fy, c.fx, 0.0));
    assert!(close(c.cx, 159.5, 0.0) && close(c.cy, 119.5, 0.0));
    // The look_at point projects to the image centre.
    let p = c.project(camsim::math::Vec3::new(0.0, 0.5, 0.0)).expect("in front");
    assert!(close(p.x, c.cx, 1e-3) && close(p.y, c.cy, 1e-3), "{p}");
    // Render defaults.
    assert_eq!((s.render.spp, s.render.max_depth, s.render.seed), (64, 8, 0));
    // Point light: white, normalised to unit luminance, times the candela.
    match &s.lights[0] {
        Light::Point { intensity, .. } => {
            assert!((*intensity - camsim::math::Vec3::splat(100.0)).length() < 1e-3)
        }
        other => panic!("expected a point light, got {other:?}"),
    }
}

#[test]
fn materials_scene_has_one_of_each_type() {
    let s = load_good("materials.toml");
    assert_eq!(s.instances.len(), 5);
    assert_eq!(s.geometry.triangles.len(), 2 + 4 * DEFAULT_SPHERE_TRIANGLES);
    assert_eq!(s.lights.len(), 2);
    let kinds: BTreeSet<&str> = s
        .materials
        .iter()
        .map(|m| match m {
            SurfaceMaterial::Lambertian { .. } => "lambertian",
            SurfaceMaterial::Mirror { .. } => "mirror",
            SurfaceMaterial::Conductor { .. } => "conductor",
            SurfaceMaterial::Plastic { .. } => "plastic",
        })
        .collect();
    assert_eq!(kinds, BTreeSet::from(["lambertian", "mirror", "conductor", "plastic"]));
    // The roughness is GGX alpha as written (not squared).
    assert!(
        s.materials
            .iter()
            .any(|m| matches!(m, SurfaceMaterial::Conductor { alpha, .. } if *alpha == 0.2))
    );
    assert!(
        s.materials
            .iter()
            .any(|m| matches!(m, SurfaceMaterial::Plastic { alpha, ior, .. } if *alpha == 0.1 && *ior == 1.5))
    );
    // The sun's direction is normalised; its colour is white: irradiance = lux.
    let sun = s.lights.iter().find_map(|l| match l {
        Light::Sun { direction, irradiance } => Some((*direction, *irradiance)),
        _ => None,
    });
    let (d, e) = sun.expect("a sun");
    assert!(close(d.length(), 1.0, 1e-6) && d.y < 0.0);
    assert!(close(camsim::math::luminance(e), 80000.0, 1.0));
    // The sky's colour is normalised to unit luminance.
    let sky = s.lights.iter().find_map(|l| match l {
        Light::Environment { radiance } => Some(*radiance),
        _ => None,
    });
    assert!(close(camsim::math::luminance(sky.expect("a sky")), 6000.0, 0.1));
}

#[test]
fn textures_scene_loads_every_texture_type() {
    use camsim::scene::texture::Texture;
    let s = load_good("textures.toml");
    assert_eq!(s.instances.len(), 5);
    assert_eq!(s.geometry.triangles.len(), 10);
    let textures: Vec<&Texture> = s
        .materials
        .iter()
        .map(|m| match m {
            SurfaceMaterial::Lambertian { albedo } => albedo,
            SurfaceMaterial::Plastic { diffuse, .. } => diffuse,
            other => panic!("unexpected material {other:?}"),
        })
        .collect();
    let images: Vec<_> = textures
        .iter()
        .filter_map(|t| if let Texture::Image(i) = t { Some(i) } else { None })
        .collect();
    assert_eq!(images.len(), 2, "the sRGB and the linear image");
    assert!(images.iter().all(|i| (i.width, i.height) == (8, 8)));
    assert!(images.iter().any(|i| i.uv_scale == camsim::math::Vec2::splat(2.0)));
    // The same 8-bit texel decodes differently with srgb = true and srgb = false.
    assert_ne!(images[0].texels[0], images[1].texels[0]);
    assert!(textures.iter().any(|t| matches!(t, Texture::Checker { .. })));
    assert!(
        textures
            .iter()
            .any(|t| matches!(t, Texture::Grid { line_width, .. } if *line_width == 0.04))
    );
    assert!(textures.iter().any(|t| matches!(
        t,
        Texture::Noise {
            octaves: 5,
            seed: 7,
            ..
        }
    )));
}

#[test]
fn primitives_scene_has_the_documented_triangle_counts() {
    let s = load_good("primitives.toml");
    let count = |name: &str| {
        let i = s
            .instances
            .iter()
            .find(|i| i.name == name)
            .unwrap_or_else(|| panic!("no object {name}"));
        (i.triangles.end - i.triangles.start) as usize
    };
    assert_eq!(count("floor"), 2);
    assert_eq!(count("backdrop"), 2);
    assert_eq!(count("crate"), 12);
    assert_eq!(count("ball"), 2 * 32 * (16 - 1));
    assert_eq!(count("coaster"), 24);
    assert_eq!(count("can"), 2 * 24 + 2 * 24);
    assert_eq!(count("tube"), 2 * 16);
    assert_eq!(count("mirrored_crate"), 12);
    assert_eq!(s.instances.len(), 8);
    assert_eq!(s.geometry.triangles.len(), 2 + 2 + 12 + 960 + 24 + 96 + 32 + 12);
    // Instance ids 1-based in file order; class ids in order of first appearance.
    let ids: Vec<u32> = s.instances.iter().map(|i| i.instance_id).collect();
    assert_eq!(ids, (1..=8).collect::<Vec<_>>());
    assert_eq!(s.classes, ["ground", "box", "sphere", "disk", "cylinder"]);
    let class_of = |name: &str| s.instances.iter().find(|i| i.name == name).expect("object").class_id;
    assert_eq!(
        (
            class_of("floor"),
            class_of("backdrop"),
            class_of("crate"),
            class_of("mirrored_crate")
        ),
        (1, 1, 2, 2)
    );
    // The plane is the XZ floor at y = 0, the crate is half as high as wide after its scale.
    let (lo, hi) = bounds_of(&s, "floor");
    assert!(close(lo.y, 0.0, 1e-6) && close(hi.y, 0.0, 1e-6));
    assert!(close(hi.x - lo.x, 8.0, 1e-5) && close(hi.z - lo.z, 6.0, 1e-5));
    let (lo, hi) = bounds_of(&s, "crate");
    assert!(close(hi.y - lo.y, 0.5, 1e-5) && close(lo.y, 0.0, 1e-5));
    // The disk rotated by -90 degrees about x faces +y (its front normal).
    let disk = s.instances.iter().find(|i| i.name == "coaster").expect("coaster");
    let [a, b, c] = s.geometry.triangle_positions(disk.triangles.start as usize);
    let n = (b - a).cross(c - a).normalize();
    assert!(close(n.y, 1.0, 1e-5), "disk normal {n}");
    // The tube lies along x: rotated 90 degrees about z, scaled by 1.5: 1.2 m long.
    let (lo, hi) = bounds_of(&s, "tube");
    assert!(close(hi.x - lo.x, 1.2, 1e-4), "tube extent {}", hi.x - lo.x);
    // Mirroring keeps the faces facing out: every face normal points away from the centre.
    let m = s
        .instances
        .iter()
        .find(|i| i.name == "mirrored_crate")
        .expect("mirrored crate");
    let centre = camsim::math::Vec3::new(2.5, 0.25, 1.5);
    for t in m.triangles.clone() {
        let [a, b, c] = s.geometry.triangle_positions(t as usize);
        let n = (b - a).cross(c - a);
        assert!(
            n.dot((a + b + c) / 3.0 - centre) > 0.0,
            "triangle {t} of the mirrored box faces in"
        );
    }
}

fn bounds_of(s: &Scene, name: &str) -> (camsim::math::Vec3, camsim::math::Vec3) {
    let inst = s
        .instances
        .iter()
        .find(|i| i.name == name)
        .unwrap_or_else(|| panic!("no object {name}"));
    let mut lo = camsim::math::Vec3::splat(f32::INFINITY);
    let mut hi = -lo;
    for t in inst.triangles.clone() {
        for p in s.geometry.triangle_positions(t as usize) {
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (lo, hi)
}

#[test]
fn meshes_scene_maps_obj_and_gltf_materials() {
    let s = load_good("meshes.toml");
    // tetra.obj: a tetrahedron (4) and a ground triangle (1); panel.gltf: a quad (2) and a
    // triangle (1); plus the area light's quad (2).
    assert_eq!(s.instances.len(), 4);
    let count = |name: &str| {
        let i = s
            .instances
            .iter()
            .find(|i| i.name == name)
            .unwrap_or_else(|| panic!("no object {name}"));
        (i.triangles.end - i.triangles.start) as usize
    };
    assert_eq!(
        (count("tetra"), count("grey_tetra"), count("panel"), count("light_1")),
        (5, 5, 3, 2)
    );
    assert_eq!(s.geometry.triangles.len(), 15);
    assert_eq!(s.emitters.len(), 2);
    assert_eq!(s.classes, ["prop", "sign", "light"]);
    let materials_of = |name: &str| -> BTreeSet<u32> {
        let i = s.instances.iter().find(|i| i.name == name).expect("object");
        i.triangles
            .clone()
            .map(|t| s.geometry.triangles[t as usize].material)
            .collect()
    };
    // OBJ: map_Kd -> textured lambertian, Kd -> constant lambertian.
    let tetra = materials_of("tetra");
    assert_eq!(tetra.len(), 2);
    for m in &tetra {
        assert!(
            matches!(s.materials[*m as usize], SurfaceMaterial::Lambertian { .. }),
            "{:?}",
            s.materials[*m as usize]
        );
    }
    assert!(tetra.iter().any(|m| matches!(
        &s.materials[*m as usize],
        SurfaceMaterial::Lambertian {
            albedo: camsim::scene::texture::Texture::Image(_)
        }
    )));
    // `material` overrides every part of the file.
    let grey = materials_of("grey_tetra");
    assert_eq!(grey.len(), 1);
    assert_eq!(
        s.materials[*grey.first().expect("one") as usize],
        SurfaceMaterial::Lambertian {
            albedo: camsim::scene::texture::Texture::Constant(camsim::math::Vec3::splat(0.5))
        }
    );
    // glTF: metallic 1 -> conductor with alpha = roughness^2; metallic 0 -> plastic.
    let panel: Vec<&SurfaceMaterial> = materials_of("panel")
        .iter()
        .map(|m| &s.materials[*m as usize])
        .collect();
    assert_eq!(panel.len(), 2);
    assert!(
        panel
            .iter()
            .any(|m| matches!(m, SurfaceMaterial::Conductor { alpha, .. } if close(*alpha, 0.09, 1e-6))),
        "{panel:?}"
    );
    assert!(
        panel.iter().any(
            |m| matches!(m, SurfaceMaterial::Plastic { alpha, ior, .. } if close(*alpha, 0.25, 1e-6) && *ior == 1.5)
        ),
        "{panel:?}"
    );
}

#[test]
fn lights_scene_has_every_light_type_and_ids_objects_first() {
    let s = load_good("lights.toml");
    assert_eq!(
        s.lights.len(),
        4,
        "point, spot, sun and environment (area lights are emitters)"
    );
    assert!(matches!(s.lights[0], Light::Point { .. }));
    assert!(matches!(s.lights[1], Light::Spot { .. }));
    assert!(matches!(s.lights[2], Light::Sun { .. }));
    assert!(matches!(s.lights[3], Light::Environment { .. }));
    // Emitters: the neon quad (2, front face only) and the softbox (2, two-sided).
    assert_eq!(s.emitters.len(), 4);
    assert_eq!(s.emitters.iter().filter(|e| e.two_sided).count(), 2);
    // Colours are normalised to unit luminance, then scaled by the photometric quantity.
    for e in &s.emitters {
        let y = camsim::math::luminance(e.radiance);
        assert!(close(y, 500.0, 0.05) || close(y, 3000.0, 0.3), "emitter luminance {y}");
    }
    match &s.lights[0] {
        Light::Point { intensity, .. } => {
            assert!(close(camsim::math::luminance(*intensity), 80.0, 1e-3))
        }
        _ => unreachable!(),
    }
    // Spot: cosines of the inner and outer angles.
    match &s.lights[1] {
        Light::Spot {
            cos_inner,
            cos_outer,
            axis,
            ..
        } => {
            assert!(close(*cos_inner, 15f32.to_radians().cos(), 1e-6));
            assert!(close(*cos_outer, 25f32.to_radians().cos(), 1e-6));
            assert!(close(axis.length(), 1.0, 1e-6));
        }
        _ => unreachable!(),
    }
    // The sun travels along its (normalised) direction.
    match &s.lights[2] {
        Light::Sun { direction, .. } => {
            assert!((*direction - camsim::math::Vec3::new(0.0, -1.0, -1.0).normalize()).length() < 1e-6)
        }
        _ => unreachable!(),
    }
    // The area light, rotated 90 degrees about x, emits along -y (its local +z).
    let softbox = s.emitters.iter().find(|e| e.two_sided).expect("softbox");
    assert!(close(softbox.normal.y, -1.0, 1e-5), "{}", softbox.normal);
    let neon = s.emitters.iter().find(|e| !e.two_sided).expect("neon");
    assert!(close(neon.normal.z, 1.0, 1e-5), "{}", neon.normal);
    // Instance ids: objects in file order, then area lights; the area light's class is "light".
    let ids: Vec<(&str, u32, u32)> = s
        .instances
        .iter()
        .map(|i| (i.name.as_str(), i.instance_id, i.class_id))
        .collect();
    assert_eq!(ids, [("floor", 1, 1), ("neon", 2, 2), ("softbox", 3, 3)]);
    assert_eq!(s.classes, ["ground", "sign", "light"]);
}

#[test]
fn camera_look_at_uses_the_preset_and_focal_length() {
    let s = load_good("camera_look_at.toml");
    assert_eq!(s.instances.len(), 1);
    assert_eq!(s.geometry.triangles.len(), 12);
    let c = &s.camera;
    // APS-C 23.5 x 15.6 mm, 600 x 400 px: pitch = min(23.5/600, 15.6/400) = 0.039 mm.
    assert!(close(c.pixel_pitch_um(), 39.0, 1e-3), "{}", c.pixel_pitch_um());
    assert!(close(c.fx, 50.0 / 0.039, 0.05), "fx {}", c.fx);
    assert!(close(c.lens.sensor_width_mm, 23.4, 1e-4) && close(c.lens.sensor_height_mm, 15.6, 1e-4));
    // Looking at (0, 0.5, 0): that point is at the image centre, a higher point above it.
    let centre = c.project(camsim::math::Vec3::new(0.0, 0.5, 0.0)).expect("in front");
    assert!(close(centre.x, c.cx, 1e-2) && close(centre.y, c.cy, 1e-2), "{centre}");
    let above = c.project(camsim::math::Vec3::new(0.0, 1.0, 0.0)).expect("in front");
    assert!(above.y < c.cy, "world +y is up in the image");
}

#[test]
fn camera_translate_uses_rotation_and_field_of_view() {
    let s = load_good("camera_translate.toml");
    let c = &s.camera;
    assert_eq!((c.width, c.height), (640, 480));
    // 36 x 24 mm sensor, 4:3 image: pitch min(36/640, 24/480) = 0.05 mm -> 32 x 24 mm used.
    assert!(close(c.lens.sensor_width_mm, 32.0, 1e-4) && close(c.lens.sensor_height_mm, 24.0, 1e-4));
    // Vertical fov 60 degrees over 480 px: fy = 240 / tan(30 deg).
    let fy = 240.0 / 30f32.to_radians().tan();
    assert!(close(c.fy, fy, 0.05), "fy {} vs {fy}", c.fy);
    assert!(close(
        c.lens.focal_length_mm,
        24.0 / (2.0 * 30f32.to_radians().tan()),
        1e-3
    ));
    // rotate_deg = [180, 0, 0]: the camera looks along world -z, image-down is world -y.
    assert!((c.camera_to_world.z_axis - camsim::math::Vec3::new(0.0, 0.0, -1.0)).length() < 1e-5);
    assert!((c.camera_to_world.y_axis - camsim::math::Vec3::new(0.0, -1.0, 0.0)).length() < 1e-5);
    assert!((c.position - camsim::math::Vec3::new(0.0, 0.5, 4.0)).length() < 1e-6);
    let p = c.project(camsim::math::Vec3::new(0.0, 0.5, 0.0)).expect("in front");
    assert!(close(p.x, c.cx, 1e-3) && close(p.y, c.cy, 1e-3), "{p}");
}

#[test]
fn render_settings_scene_reads_render_sensor_and_diagonal_fov() {
    let s = load_good("render_settings.toml");
    assert_eq!((s.render.spp, s.render.max_depth, s.render.seed), (16, 4, 42));
    assert_eq!(s.geometry.triangles.len(), 96);
    let c = &s.camera;
    // sensor_width_mm alone: the height follows from the image aspect (6.4 x 4.8 mm).
    assert!(close(c.lens.sensor_height_mm, 4.8, 1e-4));
    assert!(close(c.pixel_pitch_um(), 16.0, 1e-3));
    // Diagonal fov 75 degrees over the 500 px diagonal: f_px = 250 / tan(37.5 deg).
    let f = 250.0 / 37.5f32.to_radians().tan();
    assert!(close(c.fx, f, 0.05), "fx {} vs {f}", c.fx);
    let diag = c.lens.fov(camsim::camera::FovAxis::Diagonal).to_degrees();
    assert!(close(diag, 75.0, 1e-3), "{diag}");
}

#[test]
fn thin_lens_scene_puts_the_sensor_at_the_image_distance() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/good/thin_lens.toml");
    let scene = camsim::scene::load(&path).unwrap();
    let cam = &scene.camera;
    let tl = cam.thin_lens.expect("thin lens");
    assert_eq!(
        cam.exposure.given.f_number, 2.0,
        "the f-number is the exposure program's"
    );
    assert_eq!(cam.exposure.kept_f_number(), Some(2.0));
    assert_eq!(
        tl.aperture,
        camsim::camera::ApertureShape::Blades {
            blades: 6,
            rotation_rad: 15f32.to_radians()
        }
    );
    // Full frame at 4:3 uses 32 x 24 mm: pitch min(36/320, 24/240) = 0.1 mm; s_i = 50 * 2000 / 1950 mm.
    let want_fx = 50.0 * 2000.0 / 1950.0 / 0.1;
    assert!(
        (cam.fx - want_fx).abs() < 1e-3 * want_fx,
        "fx {} want {want_fx}",
        cam.fx
    );
    assert!((cam.cx - (159.5 + 2.0)).abs() < 1e-5 && (cam.cy - (119.5 - 1.5)).abs() < 1e-5);
}

#[test]
fn motion_scene_has_keyframed_camera_and_object() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/good/motion.toml");
    let scene = load(&path).unwrap();
    assert_eq!(scene.render.frames, 2);
    assert!((scene.render.frame_time_s(1) - 1.0 / 24.0).abs() < 1e-12);
    let cam = &scene.camera;
    assert_eq!(cam.shutter, camsim::camera::Shutter::Rolling { row_readout_s: 2e-5 });
    assert!(cam.diffraction);
    let (p, _) = cam.pose_at(0.5);
    assert!(
        (p - camsim::math::Vec3::new(0.25, 1.0, 4.0)).length() < 1e-5,
        "camera halfway at t = 0.5: {p}"
    );
    let ball = &scene.instances[0];
    let motion = ball.motion.as_ref().expect("the ball moves");
    let (t, _, _) = motion.pose(0.25);
    assert!((t - camsim::math::Vec3::new(-0.5, 0.75, 0.0)).length() < 1e-5);
    assert!(scene.geometry.triangles[ball.triangles.start as usize].moving);
    assert!(scene.instances[1].motion.is_none());
}
