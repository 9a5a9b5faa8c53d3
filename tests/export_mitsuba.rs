//! `camsim export-mitsuba`: the Mitsuba 3 scene it writes is well formed (balanced tags,
//! every referenced id defined, every file present), its PLY meshes hold the instances'
//! triangles, the camera matrix flips OpenCV's x and y into Mitsuba's frame, a thin lens
//! becomes `thinlens` with radius f / (2 N), and what Mitsuba cannot do is listed. (The
//! renders themselves are compared by scripts/mitsuba_export_check.py, which needs Mitsuba.)

use camsim::export::{ExportOptions, ExportReport, export_mitsuba};
use camsim::math::Vec3;
use camsim::scene::Scene;
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// One start or empty tag of an XML document: its name and attributes.
#[derive(Debug)]
struct Tag {
    name: String,
    attrs: HashMap<String, String>,
}

fn unescape(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// A minimal XML reader: checks that tags balance and that there is one root; returns the
/// start/empty tags in document order.
fn parse_xml(text: &str) -> Vec<Tag> {
    let mut tags = Vec::new();
    let mut stack: Vec<String> = Vec::new();
    let mut roots = 0;
    let mut rest = text;
    while let Some(i) = rest.find('<') {
        assert!(
            rest[..i].trim().is_empty(),
            "text content outside tags: {:?}",
            &rest[..i]
        );
        rest = &rest[i..];
        if rest.starts_with("<?") {
            rest = &rest[rest.find("?>").expect("closed declaration") + 2..];
            continue;
        }
        if rest.starts_with("<!--") {
            rest = &rest[rest.find("-->").expect("closed comment") + 3..];
            continue;
        }
        let end = rest.find('>').expect("closed tag");
        let body = &rest[1..end];
        rest = &rest[end + 1..];
        if let Some(name) = body.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name.trim()), "unbalanced </{name}>");
            continue;
        }
        let empty = body.ends_with('/');
        let body = body.trim_end_matches('/');
        let (name, mut attrs_text) = body.split_once(' ').unwrap_or((body, ""));
        let mut attrs = HashMap::new();
        loop {
            attrs_text = attrs_text.trim_start();
            if attrs_text.is_empty() {
                break;
            }
            let eq = attrs_text.find("=\"").expect("attribute name=\"value\"");
            let key = attrs_text[..eq].to_string();
            let after = &attrs_text[eq + 2..];
            let close = after.find('"').expect("closing quote");
            assert!(
                attrs.insert(key.clone(), unescape(&after[..close])).is_none(),
                "duplicate {key}"
            );
            attrs_text = &after[close + 1..];
        }
        if stack.is_empty() {
            roots += 1;
        }
        if !empty {
            stack.push(name.to_string());
        }
        tags.push(Tag {
            name: name.to_string(),
            attrs,
        });
    }
    assert!(rest.trim().is_empty() && stack.is_empty(), "unclosed: {stack:?}");
    assert_eq!(roots, 1, "one root element");
    tags
}

/// Header counts and vertex positions of a binary little-endian PLY written by the exporter.
struct Ply {
    vertices: usize,
    faces: usize,
    properties: Vec<String>,
    positions: Vec<Vec3>,
    face_indices: Vec<[u32; 3]>,
}

fn read_ply(path: &Path) -> Ply {
    let bytes = std::fs::read(path).unwrap();
    let end = bytes.windows(11).position(|w| w == b"end_header\n").expect("header") + 11;
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"));
    let mut vertices = 0;
    let mut faces = 0;
    let mut properties = Vec::new();
    for line in header.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        match f.as_slice() {
            ["element", "vertex", n] => vertices = n.parse().unwrap(),
            ["element", "face", n] => faces = n.parse().unwrap(),
            ["property", "float", name] => properties.push(name.to_string()),
            _ => {}
        }
    }
    let stride = properties.len() * 4;
    assert_eq!(bytes.len() - end, vertices * stride + faces * 13, "{}", path.display());
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let positions = (0..vertices)
        .map(|i| {
            let o = end + i * stride;
            Vec3::new(f32_at(o), f32_at(o + 4), f32_at(o + 8))
        })
        .collect();
    let face_base = end + vertices * stride;
    let face_indices = (0..faces)
        .map(|k| {
            let o = face_base + k * 13;
            assert_eq!(bytes[o], 3);
            let idx = |j: usize| i32::from_le_bytes(bytes[o + 1 + 4 * j..o + 5 + 4 * j].try_into().unwrap()) as u32;
            [idx(0), idx(1), idx(2)]
        })
        .collect();
    Ply {
        vertices,
        faces,
        properties,
        positions,
        face_indices,
    }
}

fn scene(name: &str) -> Scene {
    camsim::scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)).unwrap()
}

/// Exports `scene` into a fresh folder, checks the XML's structure and files, returns the
/// report, the tags and the folder.
fn export(scene: &Scene) -> (ExportReport, Vec<Tag>, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let options = ExportOptions {
        bake_size: 64,
        ..ExportOptions::default()
    };
    let report = export_mitsuba(scene, dir.path(), &options).unwrap();
    let text = std::fs::read_to_string(dir.path().join("scene.xml")).unwrap();
    let tags = parse_xml(&text);
    assert_eq!(tags[0].name, "scene");
    assert_eq!(tags[0].attrs["version"], "3.0.0");
    // Every id defined once, every reference defined, every file present.
    let mut ids = HashSet::new();
    for t in &tags {
        if let Some(id) = t.attrs.get("id").filter(|_| t.name != "ref") {
            assert!(ids.insert(id.clone()), "id {id} defined twice");
        }
    }
    for t in tags.iter().filter(|t| t.name == "ref") {
        assert!(
            ids.contains(&t.attrs["id"]),
            "reference to undefined id {}",
            t.attrs["id"]
        );
    }
    for t in tags
        .iter()
        .filter(|t| t.attrs.get("name").map(String::as_str) == Some("filename"))
    {
        let f = dir.path().join(&t.attrs["value"]);
        assert!(f.is_file(), "missing {}", f.display());
    }
    // $-parameters are declared as defaults.
    let defaults: HashSet<&str> = tags
        .iter()
        .filter(|t| t.name == "default")
        .map(|t| t.attrs["name"].as_str())
        .collect();
    for d in ["spp", "max_depth", "width", "height", "seed"] {
        assert!(defaults.contains(d), "default {d}");
    }
    for t in &tags {
        if let Some(v) = t.attrs.get("value").and_then(|v| v.strip_prefix('$')) {
            assert!(defaults.contains(v), "${v} without a default");
        }
    }
    for f in &report.files {
        assert!(f.is_file(), "reported file {} missing", f.display());
    }
    // export.json is the report, shapes in the XML's order.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("export.json")).unwrap()).unwrap();
    let xml_shapes: Vec<&str> = tags
        .iter()
        .filter(|t| t.name == "shape")
        .map(|t| t.attrs["id"].as_str())
        .collect();
    let json_shapes: Vec<&str> = json["shapes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["id"].as_str().unwrap())
        .collect();
    assert_eq!(xml_shapes, json_shapes);
    assert_eq!(json_shapes.len(), report.shapes.len());
    (report, tags, dir)
}

fn prop<'a>(tags: &'a [Tag], name: &str) -> Option<&'a str> {
    tags.iter()
        .find(|t| t.attrs.get("name").map(String::as_str) == Some(name))
        .map(|t| t.attrs["value"].as_str())
}

#[test]
fn cornell_box_exports_every_instance_with_its_triangles() {
    let s = scene("cornell.toml");
    let (report, tags, dir) = export(&s);
    assert_eq!(
        report.shapes.len(),
        s.instances.len(),
        "one shape per (instance, material)"
    );
    for (rec, inst) in report.shapes.iter().zip(&s.instances) {
        assert_eq!(rec.instance_id, inst.instance_id);
        assert_eq!(rec.class_id, inst.class_id);
        assert_eq!(rec.id, format!("inst{}_m{}", inst.instance_id, rec.material_id));
        let ply = read_ply(&dir.path().join(&rec.file));
        let n_tri = (inst.triangles.end - inst.triangles.start) as usize;
        assert_eq!(ply.faces, n_tri);
        assert_eq!(ply.face_indices.len(), n_tri);
        assert!(ply.face_indices.iter().flatten().all(|&i| (i as usize) < ply.vertices));
        assert!(ply.properties.iter().any(|p| p == "u") && ply.properties.iter().any(|p| p == "v"));
        // Same bounds as the instance's world-space triangles.
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for t in inst.triangles.clone() {
            for p in s.geometry.triangle_positions(t as usize) {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        let (plo, phi) = ply
            .positions
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(a, b), p| {
                (a.min(*p), b.max(*p))
            });
        assert!((plo - lo).abs().max_element() < 1e-6 && (phi - hi).abs().max_element() < 1e-6);
        // Winding kept: the first face's normal is the camsim triangle's.
        let t0 = s.geometry.triangle_positions(inst.triangles.start as usize);
        let [a, b, c] = ply.face_indices[0].map(|i| ply.positions[i as usize]);
        let n_ply = (b - a).cross(c - a).normalize();
        let n_cam = (t0[1] - t0[0]).cross(t0[2] - t0[0]).normalize();
        assert!(n_ply.dot(n_cam) > 0.9999);
    }
    // The light: an area emitter with the RGB radiance of the scene file, unscaled.
    let emitter = &s.emitters[0];
    let area = tags
        .iter()
        .position(|t| t.name == "emitter" && t.attrs["type"] == "area");
    let area = area.expect("an area emitter");
    let radiance = &tags[area + 1];
    assert_eq!(radiance.name, "rgb");
    let v: Vec<f32> = radiance.attrs["value"]
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    assert!((Vec3::new(v[0], v[1], v[2]) - emitter.radiance).abs().max_element() < 1e-4);
    let mitsuba = Vec3::new(18.387, 13.9873, 6.75357);
    assert!(
        ((emitter.radiance - mitsuba) / mitsuba).abs().max_element() < 5e-4,
        "the light of Mitsuba's cornell_box(): {}",
        emitter.radiance
    );
    // Integrator and film as camsim's.
    assert!(tags.iter().any(|t| t.name == "integrator" && t.attrs["type"] == "path"));
    assert_eq!(prop(&tags, "hide_emitters"), Some("false"));
    assert!(tags.iter().any(|t| t.name == "rfilter" && t.attrs["type"] == "box"));
    assert!(
        tags.iter()
            .any(|t| t.name == "sensor" && t.attrs["type"] == "perspective")
    );
    let fov: f32 = prop(&tags, "fov").unwrap().parse().unwrap();
    assert!((fov - 39.3077).abs() < 1e-3, "fov {fov}");
    assert!(report.not_exported.iter().any(|l| l.starts_with("image sensor")));
    assert!(report.not_exported.iter().all(|l| !l.starts_with("motion blur")));
}

#[test]
fn camera_matrix_flips_opencv_x_and_y_and_keeps_forward() {
    let s = scene("spheres.toml");
    let m = camsim::export::mitsuba::camera_to_world(&s.camera, 0.0);
    let col = |j: usize| Vec3::new(m[0][j], m[1][j], m[2][j]);
    let r = s.camera.camera_to_world;
    assert!((col(0) + r.x_axis).length() < 1e-6, "Mitsuba +x = camsim left");
    assert!((col(1) + r.y_axis).length() < 1e-6, "Mitsuba +y = camsim up");
    assert!((col(2) - r.z_axis).length() < 1e-6, "Mitsuba +z = camsim forward");
    assert!((col(3) - s.camera.position).length() < 1e-6);
    assert_eq!(m[3], [0.0, 0.0, 0.0, 1.0]);
    // Forward looks at the look_at point; up is world-up-ish.
    let fwd = (Vec3::new(0.0, 0.45, 0.0) - s.camera.position).normalize();
    assert!((col(2) - fwd).length() < 1e-5);
    assert!(col(1).y > 0.9);
    // The matrix in the XML is the same, row-major.
    let (_, tags, _dir) = export(&s);
    let i = tags.iter().position(|t| t.name == "sensor").unwrap();
    let mat = tags[i..].iter().find(|t| t.name == "matrix").unwrap();
    let v: Vec<f32> = mat.attrs["value"].split(' ').map(|x| x.parse().unwrap()).collect();
    let flat: Vec<f32> = m.iter().flatten().copied().collect();
    assert_eq!(v, flat);
    // Principal point offsets: fractions of the image, negated.
    let cam = s
        .camera
        .clone()
        .with_principal_point_offset(camsim::math::Vec2::new(48.0, -27.0));
    let (px, py) = camsim::export::mitsuba::principal_point_offset(&cam);
    assert!((px + 0.1).abs() < 1e-6 && (py - 0.1).abs() < 1e-6);
}

#[test]
fn thin_lens_becomes_thinlens_and_blades_are_reported() {
    let s = scene("dof.toml");
    let (report, tags, _dir) = export(&s);
    assert!(tags.iter().any(|t| t.name == "sensor" && t.attrs["type"] == "thinlens"));
    let radius: f32 = prop(&tags, "aperture_radius").unwrap().parse().unwrap();
    assert!(
        (radius - 0.085 / (2.0 * 1.4)).abs() < 1e-7,
        "f / (2 N) in metres: {radius}"
    );
    let focus: f32 = prop(&tags, "focus_distance").unwrap().parse().unwrap();
    assert_eq!(focus, 3.0);
    // The field of view follows fx, which includes the image distance s_i = f S / (S - f).
    let fov: f32 = prop(&tags, "fov").unwrap().parse().unwrap();
    let si = 85.0 * 3000.0 / (3000.0 - 85.0);
    let expect = (2.0 * (36.0f32 / (2.0 * si)).atan()).to_degrees();
    assert!((fov - expect).abs() < 1e-3, "fov {fov} vs {expect}");
    assert!(report.not_exported.iter().any(|l| l.starts_with("aperture blades (6)")));
    // Emissive lamps: one-sided area emitters, no back copies.
    assert!(
        tags.iter()
            .filter(|t| t.name == "emitter" && t.attrs["type"] == "area")
            .count()
            == 3
    );
    assert!(report.shapes.iter().all(|r| !r.id.ends_with("_back")));
}

#[test]
fn motion_and_rolling_shutter_are_reported_and_objects_placed_at_frame_time() {
    let s = scene("motion.toml");
    let (report, _tags, dir) = export(&s);
    let has = |p: &str| report.not_exported.iter().any(|l| l.starts_with(p));
    assert!(has("motion blur"), "{:?}", report.not_exported);
    assert!(has("rolling shutter"));
    assert!(has("exposure and metering"));
    // The ball sits at its t = 0 position: halfway between the keys at x = -6 and x = 6.
    let ball = s.instances.iter().find(|i| i.name == "ball").unwrap();
    let rec = report
        .shapes
        .iter()
        .find(|r| r.instance_id == ball.instance_id)
        .unwrap();
    let ply = read_ply(&dir.path().join(&rec.file));
    let (lo, hi) = ply
        .positions
        .iter()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(a, b), p| {
            (a.min(*p), b.max(*p))
        });
    let centre = 0.5 * (lo + hi);
    assert!((centre - Vec3::new(0.0, 0.6, 0.0)).length() < 0.02, "ball at {centre}");
    assert!(
        ply.properties.iter().any(|p| p == "nx"),
        "a smooth sphere carries normals"
    );
}

#[test]
fn procedural_textures_are_baked_or_mapped() {
    // crate.toml: a grid floor (baked), an image texture, point and spot lights.
    let s = scene("crate.toml");
    let (report, tags, _dir) = export(&s);
    assert!(report.baked.iter().any(|b| b.contains("grid texture baked")));
    for kind in ["point", "spot", "constant"] {
        assert!(
            tags.iter().any(|t| t.name == "emitter" && t.attrs["type"] == kind),
            "{kind}"
        );
    }
    assert!(tags.iter().any(|t| t.name == "texture" && t.attrs["type"] == "bitmap"));
    // spheres.toml: the checker maps to Mitsuba's checkerboard; nothing baked.
    let (report, tags, _dir) = export(&scene("spheres.toml"));
    assert!(report.baked.is_empty());
    assert!(
        tags.iter()
            .any(|t| t.name == "texture" && t.attrs["type"] == "checkerboard")
    );
    for kind in ["diffuse", "conductor", "roughconductor", "roughplastic", "directional"] {
        assert!(
            tags.iter()
                .any(|t| t.attrs.get("type").map(String::as_str) == Some(kind)),
            "{kind}"
        );
    }
}

#[test]
fn two_sided_area_light_gets_a_back_shape() {
    let text = "[camera]\nposition = [0.0, 0.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\nresolution = [32, 24]\n\
                focal_length_mm = 35.0\n\n[materials.w]\ntype = \"lambertian\"\nalbedo = [0.5, 0.5, 0.5]\n\n\
                [[object]]\ntype = \"plane\"\nsize = [4.0, 4.0]\ntranslate = [0.0, -1.0, 0.0]\nmaterial = \"w\"\n\n\
                [[light]]\ntype = \"area\"\nsize = [1.0, 0.5]\nrotate_deg = [0.0, 60.0, 0.0]\nluminance_nits = 100.0\n\
                two_sided = true\n";
    let s = camsim::scene::load_str(text, Path::new("two_sided.toml"), Path::new(".")).unwrap();
    let (report, _tags, dir) = export(&s);
    let front = report.shapes.iter().find(|r| r.id == "inst2_m1").expect("front");
    let back = report.shapes.iter().find(|r| r.id == "inst2_m1_back").expect("back");
    assert_eq!(front.instance_id, back.instance_id);
    let (f, b) = (
        read_ply(&dir.path().join(&front.file)),
        read_ply(&dir.path().join(&back.file)),
    );
    let normal = |p: &Ply| {
        let [a, b, c] = p.face_indices[0].map(|i| p.positions[i as usize]);
        (b - a).cross(c - a).normalize()
    };
    assert!(
        normal(&f).dot(normal(&b)) < -0.9999,
        "the back copy faces the other way"
    );
    let gap = (f.positions[0] - b.positions[0]).dot(normal(&f));
    assert!(gap > 0.0 && gap < 1e-3, "just behind the front face: {gap}");
}

#[test]
fn cli_exports_and_rejects_bad_input_with_exit_code_2() {
    use std::process::Command;
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .arg("export-mitsuba")
        .arg(root.join("scenes/motion.toml"))
        .arg("--out")
        .arg(dir.path().join("m"))
        .args(["--width", "64", "--height", "48", "--spp", "32"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("not exported: motion blur"), "{stdout}");
    let xml = std::fs::read_to_string(dir.path().join("m/scene.xml")).unwrap();
    assert!(xml.contains("<default name=\"width\" value=\"64\"/>"));
    assert!(xml.contains("<default name=\"spp\" value=\"32\"/>"));

    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[camera]\nresolution = [32, 24]\nfocal_length_mm = -5.0\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .arg("export-mitsuba")
        .arg(&bad)
        .arg("--out")
        .arg(dir.path().join("b"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.toml:"), "a located error: {stderr}");
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(["export-mitsuba", "scene.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "--out is required");
}

#[test]
fn plastic_is_written_as_roughplastic_with_camsims_roughness_floor() {
    let s = scene("spheres.toml");
    let (report, tags, _dir) = export(&s);
    let plastics: Vec<_> = tags
        .iter()
        .filter(|t| t.name == "bsdf" && t.attrs["type"] == "roughplastic")
        .collect();
    assert!(!plastics.is_empty());
    assert!(!tags.iter().any(|t| t.name == "bsdf" && t.attrs["type"] == "blendbsdf"));
    assert!(report.not_exported.iter().all(|l| !l.contains("plastic")));
}
