//! The sensor in the frame pipeline: a uniform wall photographed through the camera lands
//! on the EMVA 1288 mean and variance predicted from its sensor-plane exposure.

use camsim::camera::exposure::PHOTONS_PER_UM2_PER_LUX_S_555NM;
use camsim::math::luminance;
use camsim::sensor::pipeline::params_for_pixel;
use common::compare::mean as mean_of;
use common::scenes::{emitting_wall, frame, load};

mod common;

#[test]
fn uniform_wall_gives_the_emva_mean_and_variance() {
    let text = format!(
        "[render]\nspp = 1\nmax_depth = 1\nseed = 2\n\n[camera]\nexposure_mode = \"manual\"\nf_number = 4.0\nshutter_s = 0.01\niso = 100\n\
                natural_vignetting = false\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [64, 64]\nfocal_length_mm = 35.0\n\
                sensor_width_mm = 0.32\n\n[sensor]\npreset = \"emva_example\"\n\n\
                {}",
        emitting_wall("600.0")
    );
    let scene = load(&text);
    let frame = frame(&scene);
    let raw = frame.raw.as_ref().expect("a real sensor gives raw data");
    // 5 um pixels (0.32 mm / 64), the preset's own pitch or scaled to it.
    let pitch = frame.camera.pixel_pitch_um() as f64;
    let params = params_for_pixel(&scene.sensor, pitch);
    let h = luminance(frame.irradiance[0]) as f64 * 0.01;
    let photons = h * pitch * pitch * PHOTONS_PER_UM2_PER_LUX_S_555NM;
    let want_mean = params.mean_dn(photons, 1, 100.0, 0.01);
    let want_var = params.variance_dn2(photons, 1, 100.0, 0.01);
    let n = raw.dn.len() as f64;
    let mean = mean_of(raw.dn.iter().map(|&d| d as f64));
    let var = raw.dn.iter().map(|&d| (d as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0);
    // The mean's standard error is sqrt(var / n); the variance's relative standard error is
    // sqrt(2 / (n - 1)) (2.2 % at 4096 pixels): 4 sigma each. PRNU (a fixed pattern) adds to
    // the spatial variance, so the preset's PRNU must be accounted for by the model's variance.
    assert!(
        want_mean > 200.0 && want_mean < 3500.0,
        "the exposure is mid-range: {want_mean}"
    );
    assert!(
        (mean - want_mean).abs() < 4.0 * (var / n).sqrt() + 0.5,
        "mean {mean} DN, EMVA {want_mean}"
    );
    assert!(
        (var / want_var - 1.0).abs() < 4.0 * (2.0 / (n - 1.0)).sqrt(),
        "variance {var}, EMVA {want_var}"
    );
    let expected = mean_of(raw.expected_dn.iter().map(|&d| d as f64));
    assert!(
        (expected - want_mean).abs() < 0.5,
        "expected.exr {expected} vs {want_mean}"
    );
}

#[test]
fn illuminant_white_balance_and_colour_matrix_from_the_scene_file() {
    let text = "[camera]\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [8, 8]\nfocal_length_mm = 35.0\n\n\
                [sensor]\npreset = \"phone\"\ncfa = \"rggb\"\nwhite_balance = \"illuminant\"\n\
                color_matrix = [[1.5, -0.3, -0.2], [-0.1, 1.2, -0.1], [0.0, -0.4, 1.4]]\n\n\
                [materials.grey]\ntype = \"lambertian\"\nalbedo = [0.5, 0.5, 0.5]\n\n[[object]]\ntype = \"plane\"\nsize = [10.0, 10.0]\nmaterial = \"grey\"\n\n\
                [[light]]\ntype = \"sun\"\ndirection = [0.0, -1.0, 0.0]\nilluminance_lux = 1000.0\ncolor = [1.0, 0.8, 0.6]\n\n\
                [[light]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\nintensity_cd = 1.0\ncolor = [0.2, 0.2, 1.0]\n";
    let scene = load(text);
    let dev = &scene.sensor.development;
    // The sun is by far the brightest light: its colour comes out neutral.
    let camsim::sensor::response::WhiteBalance::Gains(g) = dev.white_balance else {
        panic!("gains expected")
    };
    let sun = camsim::math::Vec3::new(1.0, 0.8, 0.6);
    let balanced = g * sun;
    assert!(
        (balanced.x - balanced.y).abs() < 1e-5 && (balanced.y - balanced.z).abs() < 1e-5,
        "{balanced}"
    );
    // Rows as written: the matrix times +x is its first column.
    let first_column = dev.color_matrix * camsim::math::Vec3::X;
    assert_eq!(first_column, camsim::math::Vec3::new(1.5, -0.1, 0.0));
}
