//! One base ISO per sensor, the saturation point below it, and exposure settings kept as given
//! (issue 12, item 3).
//!
//! - `emva_example` documents K = 0.25 DN/e- at ISO 100, its base ISO. A render used to
//!   re-derive the base ISO (296.83) and record K = 0.0842; `camsim emva` used 100. Both now
//!   use the sensor's `base_iso` (`K = K_unity ISO / base_iso`).
//! - Below the base ISO the full well clips before the ADC: emva_example at ISO 50 has
//!   K = 0.125, the full well of 20 000 e- gives a plateau at 64 + 0.125 * 20 000 = 2564 DN and
//!   clips at 20 000 / 16 124 * 0.78 = 0.9675 lux s (the ADC's 16 124 e- saturate at
//!   78 / 100 lux s at the base ISO), not at 78 / 50 = 1.56 lux s.
//! - `slowest_shutter_s = 0.016666666` is 1/60 s; `shutter_s = 0.01` is written as 0.01.

use camsim::camera::exposure::{AutoIso, ExposureMode, ExposureSettings, choose_exposure};
use camsim::scene::Scene;
use camsim::sensor::presets::preset;
use common::compare::mean as mean_of;
use common::scenes::{emitting_wall, frame, load};

mod common;

/// A 16 x 16 camera at the emva_example's own pixel pitch (so its figures hold per pixel)
/// looking at an emitting wall of `nits`, manual at f/4 and 1/100 s.
fn wall_scene(iso: f64, nits: f64) -> String {
    let pitch_um = preset("emva_example").unwrap().pixel_pitch_um;
    format!(
        "[render]\nspp = 1\nmax_depth = 1\n\n[camera]\nexposure_mode = \"manual\"\nf_number = 4.0\nshutter_s = 0.01\niso = {iso}\n\
         natural_vignetting = false\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [16, 16]\nfocal_length_mm = 35.0\n\
         sensor_width_mm = {:.17}\n\n[sensor]\npreset = \"emva_example\"\n\n\
         {}",
        16.0 * pitch_um / 1000.0,
        emitting_wall(&nits.to_string())
    )
}

/// Renders `scene` and writes its frame; returns the parsed camera.json, its text and the
/// frame.
fn render(scene: &Scene) -> (serde_json::Value, String, camsim::frame::Frame) {
    let frame = frame(scene);
    let dir = common::temp_dir();
    camsim::frame::bundle::write_colour(dir.path(), &frame, &scene.sensor, 0.0, 1.0 / 30.0).expect("frame written");
    let text = std::fs::read_to_string(dir.path().join("camera.json")).unwrap();
    (serde_json::from_str(&text).unwrap(), text, frame)
}

#[test]
fn emva_example_at_iso_100_has_k_0_25_in_camera_json_and_in_camsim_emva() {
    let scene = load(&wall_scene(100.0, 600.0));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let (json, _, _) = render(&scene);
    let s = &json["sensor"];
    let k = s["system_gain_dn_per_e"].as_f64().unwrap();
    // The camera's pitch is the preset's to f32 precision (~1e-7): K scales with 1 / pitch^2.
    assert!((k / 0.25 - 1.0).abs() < 1e-6, "K = {k} DN/e- at ISO 100, want 0.25");
    assert_eq!(s["base_iso"].as_f64().unwrap(), 100.0);
    assert!((s["full_well_e"].as_f64().unwrap() / 20_000.0 - 1.0).abs() < 1e-6);

    // camsim emva at the ISO camera.json names configures and measures the same K.
    let iso = json["exposure"]["iso"].as_f64().unwrap();
    let dir = common::temp_dir();
    let out = common::camsim(&[
        "emva",
        "--sensor",
        "emva_example",
        "--iso",
        &iso.to_string(),
        "--out",
        common::s(dir.path()),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let emva: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("emva.json")).unwrap()).unwrap();
    let r = &emva["results"]["system_gain_dn_per_e"];
    assert!((r["configured"].as_f64().unwrap() / k - 1.0).abs() < 1e-6, "{r}");
    // The photon-transfer slope at 40 000 pixels: within the 3 % tests/emva.rs allows.
    assert!((r["measured"].as_f64().unwrap() / k - 1.0).abs() < 0.03, "{r}");
    // And emva's default ISO is the same base ISO.
    let p = preset("emva_example").unwrap();
    assert_eq!((p.base_iso, p.system_gain(p.base_iso)), (100.0, 0.25));
}

#[test]
fn below_base_iso_the_full_well_sets_the_saturation_exposure_and_the_plateau() {
    // 30 000 nits at f/4, 1/100 s: H = pi/4 * 30 000 / 16 * 0.01 = 14.7 lux s, far past
    // saturation at either ISO.
    let scene = load(&wall_scene(50.0, 30_000.0));
    assert!(
        scene.warnings.iter().any(|w| w.contains("below the base ISO 100")),
        "{:?}",
        scene.warnings
    );
    let (json, _, frame) = render(&scene);
    let h_sat = json["exposure"]["saturation_exposure_lux_s"].as_f64().unwrap();
    let want_h = 20_000.0 / 16_124.0 * 0.78;
    assert!(
        (h_sat / want_h - 1.0).abs() < 1e-6,
        "{h_sat} lux s, want {want_h} (not 78 / 50 = 1.56)"
    );
    let s = &json["sensor"];
    assert!((s["system_gain_dn_per_e"].as_f64().unwrap() / 0.125 - 1.0).abs() < 1e-6);
    assert!((s["saturation_dn"].as_f64().unwrap() - 2564.0).abs() < 1e-3, "{s}");
    // The raw plateau: the full well's 20 000 e- plus read noise of 2 e- (0.25 DN at K = 0.125),
    // rounded: every pixel within 1 DN of 2564, the mean within 4 standard errors.
    let raw = frame.raw.as_ref().unwrap();
    assert!(
        raw.dn.iter().all(|&d| (d as f64 - 2564.0).abs() <= 1.0),
        "{:?}",
        &raw.dn[..8]
    );
    let n = raw.dn.len() as f64;
    let mean = mean_of(raw.dn.iter().map(|&d| d as f64));
    let se = (0.25f64.powi(2) + 1.0 / 12.0).sqrt() / n.sqrt();
    assert!((mean - 2564.0).abs() < 4.0 * se, "plateau {mean} DN");

    // Between ISO 80.6 (where 4031 DN / K reaches the full well) and the base ISO the ADC still
    // clips first, at 78 / ISO: no warning there.
    let scene = load(&wall_scene(90.0, 30_000.0));
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let pitch = scene.camera.pixel_pitch_um() as f64;
    let h = camsim::sensor::pipeline::saturation_exposure_lux_s(&scene.sensor, pitch, 90.0);
    assert!((h * 90.0 / 78.0 - 1.0).abs() < 1e-6, "{h}");

    // At the base ISO the ADC clips first, at 78 / ISO, and the plateau is the ADC's end.
    let scene = load(&wall_scene(100.0, 30_000.0));
    let (json, _, frame) = render(&scene);
    let h_sat = json["exposure"]["saturation_exposure_lux_s"].as_f64().unwrap();
    assert!((h_sat / 0.78 - 1.0).abs() < 1e-6, "{h_sat}");
    assert!(frame.raw.unwrap().dn.iter().all(|&d| d == 4095));
}

#[test]
fn camera_json_writes_the_given_settings_as_given() {
    let text = wall_scene(100.0, 600.0).replace("f_number = 4.0", "f_number = 5.6");
    let (json, raw, _) = render(&load(&text));
    assert!(raw.contains("\"shutter_s\": 0.01,"), "{raw}");
    assert!(raw.contains("\"f_number\": 5.6,"), "{raw}");
    assert_eq!(json["exposure"]["shutter_s"].as_f64().unwrap(), 0.01);
    assert_eq!(json["exposure"]["iso"].as_f64().unwrap(), 100.0);
}

#[test]
fn a_slowest_shutter_written_to_nine_digits_allows_that_marking() {
    // Aperture priority at f/4, ISO 100: 120 nits needs t = 12.5 * 16 / (120 * 100) = 1/60 s.
    let auto = AutoIso {
        min_iso: 100.0,
        max_iso: 6400.0,
        slowest_shutter_s: Some(0.016666666),
    };
    let given = ExposureSettings {
        f_number: 4.0,
        shutter_s: 0.01,
        iso: 100.0,
    };
    let c = choose_exposure(
        ExposureMode::AperturePriority,
        120.0,
        0.0,
        given,
        Some(auto),
        50.0,
        (1.0, 64.0),
    );
    assert_eq!(c.settings.shutter_s, 1.0 / 60.0, "{c:?}");
    assert_eq!(c.settings.iso, 100.0, "no need to raise the ISO: {c:?}");
    assert!(c.exposure_error_ev.abs() < 1e-9, "{c:?}");
    // A slower scene still raises the ISO at the rule.
    let c = choose_exposure(
        ExposureMode::AperturePriority,
        60.0,
        0.0,
        given,
        Some(auto),
        50.0,
        (1.0, 64.0),
    );
    assert_eq!((c.settings.shutter_s, c.settings.iso), (1.0 / 60.0, 200.0), "{c:?}");

    // Through the scene file (the key is kept in double precision).
    let text = wall_scene(100.0, 120.0)
        .replace(
            "exposure_mode = \"manual\"\n",
            "exposure_mode = \"aperture_priority\"\nauto_iso = true\nslowest_shutter_s = 0.016666666\n",
        )
        .replace("shutter_s = 0.01\n", "");
    let scene = load(&text);
    assert_eq!(
        scene.camera.exposure.auto_iso.unwrap().slowest_shutter_s,
        Some(0.016666666)
    );
}

#[test]
fn the_base_iso_key_sets_the_gain_and_other_keys_re_derive_it() {
    let pitch = preset("emva_example").unwrap().pixel_pitch_um;
    // An explicit base ISO is the ISO at unity gain (a render used to ignore the key).
    let scene = load(&wall_scene(100.0, 600.0).replace(
        "preset = \"emva_example\"\n",
        "preset = \"emva_example\"\nbase_iso = 200\n",
    ));
    let p = camsim::sensor::pipeline::params_for_pixel(&scene.sensor, pitch);
    assert!(
        (p.system_gain(100.0) / 0.125 - 1.0).abs() < 1e-6,
        "{}",
        p.system_gain(100.0)
    );
    // A smaller full well without base_iso: the base ISO is the new saturation-based speed,
    // 78 / (10 000 e- / (0.6 pitch^2 4.09e3)) = 100 * 16 124 / 10 000 = 161.24.
    let scene = load(&wall_scene(200.0, 600.0).replace(
        "preset = \"emva_example\"\n",
        "preset = \"emva_example\"\nfull_well_e = 10000\n",
    ));
    assert!(
        (scene.sensor.params.base_iso / 161.24 - 1.0).abs() < 1e-9,
        "{}",
        scene.sensor.params.base_iso
    );
}
