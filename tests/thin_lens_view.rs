//! A thin lens's field of view and f-number as a user sees them (issue 12, items 2 and 5):
//! `camera.json` and `camsim check` report the view the image has (from `K`, which includes
//! the image distance `s_i = f S / (S - f)`), a requested `fov_deg` is what the image covers at
//! the focus distance, and a thin lens needs `f_number` exactly when its exposure mode keeps
//! the f-number.
//!
//! Figures (tests/data/good/thin_lens.toml: 50 mm focused at 2 m, 320 x 240 px on the 32 x 24 mm
//! used of a full-frame sensor): `2 atan(16 / 50) = 35.489` deg is the view at infinity focus,
//! `2 atan(16 / 51.282) = 34.656` deg the one K gives. With `fov_deg = 40` the old loader set
//! `f` from the view, so the image covered `2 atan(16 / s_i(f)) = 39.188` deg.

use camsim::accel::Bvh;
use camsim::camera::FovAxis;
use camsim::camera::metadata::camera_json;
use camsim::frame::render_frame;
use camsim::scene::{Scene, load_str};
use std::path::Path;
use std::process::Command;

const THIN_LENS: &str = "tests/data/good/thin_lens.toml";

fn thin_lens_text() -> String {
    std::fs::read_to_string(THIN_LENS).expect("fixture")
}

fn load(text: &str) -> Scene {
    load_str(text, Path::new("<thin lens>"), Path::new("tests/data/good")).unwrap_or_else(|e| panic!("{e}"))
}

/// `camera.json` of a 1-spp render of `scene` at a small resolution (which keeps the sensor
/// width and so the view).
fn camera_record(mut scene: Scene) -> serde_json::Value {
    scene.camera = scene.camera.with_resolution(32, 24);
    scene.render.spp = 1;
    let frame = render_frame(&scene, &Bvh::build(&scene.geometry), &|_| {});
    camera_json(&frame.camera, &frame.choice, &frame.imaging, 0.0)
}

/// The view of K's pixels: `2 atan(W / (2 fx))` for a centred principal point.
fn fov_from_k(record: &serde_json::Value) -> f64 {
    let w = record["image_size"][0].as_f64().unwrap();
    let fx = record["K"][0][0].as_f64().unwrap();
    2.0 * (w / (2.0 * fx)).atan().to_degrees()
}

#[test]
fn camera_json_fov_is_the_view_k_gives_for_a_thin_lens() {
    // Centred principal point, so the view is 2 atan(W / 2 fx).
    let text = thin_lens_text().replace("principal_point_offset_px = [2.0, -1.5]\n", "");
    let scene = load(&text);
    let record = camera_record(scene);
    let x = record["fov_deg"]["x"].as_f64().unwrap();
    // f32 intrinsics: 1e-4 deg is about 3e-6 relative, the precision of fx.
    assert!((x - 34.656).abs() < 1e-3, "fov x {x}, want 34.656 (K), not 35.489 (f)");
    assert!((x - fov_from_k(&record)).abs() < 1e-4);
    let y = record["fov_deg"]["y"].as_f64().unwrap();
    let want_y = 2.0 * (12.0f64 / (50.0 * 2000.0 / 1950.0)).atan().to_degrees();
    assert!((y - want_y).abs() < 1e-4, "fov y {y}, want {want_y}");
    let d = record["fov_deg"]["diagonal"].as_f64().unwrap();
    let want_d = 2.0 * (20.0f64 / (50.0 * 2000.0 / 1950.0)).atan().to_degrees();
    assert!((d - want_d).abs() < 1e-4, "fov diagonal {d}, want {want_d}");
    assert_eq!(
        record["focal_length_mm"].as_f64().unwrap(),
        50.0,
        "the lens is still 50 mm"
    );
}

#[test]
fn requested_fov_is_what_a_thin_lens_covers_at_its_focus_distance() {
    let text = thin_lens_text()
        .replace("principal_point_offset_px = [2.0, -1.5]\n", "")
        .replace("focal_length_mm = 50.0", "fov_deg = 40.0\nfov_axis = \"x\"");
    let scene = load(&text);
    assert!(
        (scene.camera.fov_deg(FovAxis::X) - 40.0).abs() < 1e-3,
        "covers {} deg, asked for 40 (the old loader gave 39.188)",
        scene.camera.fov_deg(FovAxis::X)
    );
    // The focal length that puts the sensor at s_i = 16 / tan(20 deg) when focused at 2 m:
    // f = s_i S / (S + s_i).
    let s_i = 16.0 / 20f64.to_radians().tan();
    let want_f = s_i * 2000.0 / (2000.0 + s_i);
    let f = scene.camera.lens.focal_length_mm as f64;
    assert!((f - want_f).abs() < 1e-3, "f = {f} mm, want {want_f}");
    let record = camera_record(scene);
    let x = record["fov_deg"]["x"].as_f64().unwrap();
    assert!((x - 40.0).abs() < 1e-3, "camera.json says {x}");
    assert!(
        (fov_from_k(&record) - 40.0).abs() < 1e-3,
        "K covers {}",
        fov_from_k(&record)
    );

    // A pinhole is unchanged: the view fixes f itself.
    let pinhole = text
        .replace("model = \"thin_lens\"\n", "")
        .replace("focus_distance_m = 2.0\n", "")
        .replace("aperture_blades = 6\n", "")
        .replace("aperture_rotation_deg = 15.0\n", "");
    let scene = load(&pinhole);
    let want_f = 16.0 / 20f64.to_radians().tan();
    assert!((scene.camera.lens.focal_length_mm as f64 - want_f).abs() < 1e-3);
    assert!((scene.camera.fov_deg(FovAxis::X) - 40.0).abs() < 1e-3);
}

#[test]
fn check_prints_the_view_k_gives() {
    let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
        .args(["check", THIN_LENS])
        .output()
        .expect("camsim runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    // The fixture's principal point is 2 px right of centre (cx = 161.5): the view is the sum
    // of the half angles to the outer pixel edges, atan(162 / fx) + atan(158 / fx) with
    // fx = 51.282 mm / 0.1 mm = 512.82 px: 34.655 deg (35.49 before, from f).
    let fx = 50.0 * 2000.0 / 1950.0 / 0.1;
    let want = ((162.0f64 / fx).atan() + (158.0f64 / fx).atan()).to_degrees();
    assert!((want - 34.655).abs() < 1e-3);
    assert!(
        text.contains(&format!("hfov {want:.2} deg")),
        "want hfov {want:.2}: {text}"
    );
    assert!(text.contains("sensor at s_i = 51.282 mm"), "{text}");
}

#[test]
fn thin_lens_without_f_number_lets_the_meter_choose_it() {
    let text = thin_lens_text().replace("f_number = 2.0\n", "");
    let scene = load(&text);
    assert_eq!(scene.camera.exposure.mode.name(), "program");
    let record = camera_record(scene);
    let chosen = record["exposure"]["f_number"].as_f64().unwrap();
    let lens = record["lens"]["f_number"].as_f64().unwrap();
    assert!(
        camsim::camera::exposure::F_NUMBERS_THIRD_STOPS.contains(&chosen),
        "a marked f-number: {chosen}"
    );
    assert!(
        (lens - chosen).abs() < 1e-6,
        "the lens renders at the chosen f/{chosen}: f/{lens}"
    );
}

#[test]
fn thin_lens_without_f_number_is_a_located_error_where_the_mode_keeps_it() {
    let dir = std::env::temp_dir().join(format!("camsim-thin-lens-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for mode in ["manual", "aperture_priority"] {
        let text = thin_lens_text().replace("f_number = 2.0\n", &format!("exposure_mode = \"{mode}\"\n"));
        let line = text.lines().position(|l| l.starts_with("exposure_mode")).unwrap() + 1;
        let path = dir.join(format!("{mode}.toml"));
        std::fs::write(&path, &text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_camsim"))
            .arg("check")
            .arg(&path)
            .output()
            .expect("camsim runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{mode}: {err}");
        assert!(
            err.contains(&format!("{}:{line}:", path.display())),
            "{mode}: line {line}: {err}"
        );
        assert!(err.contains("`f_number`") && err.contains(mode), "{mode}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Shutter priority chooses the f-number: accepted.
    let text = thin_lens_text().replace("f_number = 2.0\n", "shutter_s = 0.01\n");
    let scene = load(&text);
    assert_eq!(scene.camera.exposure.mode.name(), "shutter_priority");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_f_number_beyond_the_lens_limits_renders_at_the_one_it_exposes_at() {
    // The loader takes f/0.5 .. f/256, the lens stops at f/1 .. f/64 (`LENS_LIMITS`): f/0.7
    // exposes at f/1, and since issue 13 the rays pass the f/1 aperture too (they passed an
    // f/0.7 one, the thin lens's own copy of the given value).
    let render = |n: &str| {
        let mut scene = load(&thin_lens_text().replace("f_number = 2.0\n", &format!("f_number = {n}\n")));
        scene.camera = scene.camera.with_resolution(32, 24);
        scene.render.spp = 4;
        let bvh = Bvh::build(&scene.geometry);
        let frame = render_frame(&scene, &bvh, &|_| {});
        let at_given = camsim::integrator::path::PathTracer::new(&scene, &bvh, scene.render.max_depth)
            .with_f_number(n.parse().unwrap())
            .render(&scene.render, &|_| {});
        (frame, at_given)
    };
    let ((wide, at_0_7), (limit, _)) = (render("0.7"), render("1.0"));
    assert_eq!(wide.choice.settings.f_number, 1.0, "exposed at the lens limit");
    assert_eq!(
        wide.film.radiance, limit.film.radiance,
        "rendered through the f/1 aperture"
    );
    assert_ne!(wide.film.radiance, at_0_7.radiance, "not through the f/0.7 one");
    let record = camera_json(&wide.camera, &wide.choice, &wide.imaging, 0.0);
    assert_eq!(record["lens"]["f_number"], record["exposure"]["f_number"]);
    assert_eq!(record["lens"]["f_number"].as_f64(), Some(1.0));
}
