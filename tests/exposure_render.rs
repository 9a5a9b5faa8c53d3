//! The camera equation on rendered images: a uniform-luminance emitter seen through the
//! camera gives the sensor-plane illuminance of PHYSICS.md, and brightness follows t / N^2.

use camsim::frame::Frame;
use camsim::math::{Vec2, luminance};
use common::scenes::{BLACK, emitting_wall, frame, load};

mod common;

/// A camera in manual mode facing a 1000-nit emitting wall that fills its view.
fn render(camera_keys: &str, spp: u32, seed: u32) -> Frame {
    let text = format!(
        "[render]\nspp = {spp}\nmax_depth = 1\nseed = {seed}\n\n[camera]\nexposure_mode = \"manual\"\n{camera_keys}\n\
         position = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [64, 48]\nfocal_length_mm = 12.0\nsensor = \"full_frame\"\n\n\
         {}",
        emitting_wall("1000.0")
    );
    frame(&load(&text))
}

#[test]
fn camera_equation_on_axis_and_at_30_degrees() {
    let f = render("f_number = 4.0\nshutter_s = 0.01\niso = 100\ntransmittance = 0.9", 1, 0);
    let cam = &f.camera;
    // On axis: E = pi/4 * 1000 * 0.9 / 16 = 44.18 lx. The principal point (31.5, 23.5) lies
    // between pixels; evaluate the camera equation there via the per-pixel factor.
    let on_axis = 1000.0 * f.imaging.lux_per_nit(cam, Vec2::new(cam.cx, cam.cy));
    assert!((on_axis - 44.1786).abs() < 1e-4 * 44.1786, "on axis {on_axis}");
    // At 30 degrees off axis along x: u = cx + fx tan(30).
    let u30 = cam.cx + cam.fx * 30f32.to_radians().tan();
    let at30 = 1000.0 * f.imaging.lux_per_nit(cam, Vec2::new(u30, cam.cy));
    assert!((at30 - 24.85).abs() < 5e-4 * 24.85, "at 30 deg {at30}");
    // The rendered irradiance image: the emitter's radiance is exact with one sample, so each
    // pixel's illuminance is the camera equation at its centre.
    let (w, _) = (f.film.width, f.film.height);
    for (i, e) in f.irradiance.iter().enumerate() {
        let p = Vec2::new((i as u32 % w) as f32, (i as u32 / w) as f32);
        let want = 1000.0 * f.imaging.lux_per_nit(cam, p);
        let cos = cam.cos_off_axis(p) as f64;
        let direct = std::f64::consts::FRAC_PI_4 * 1000.0 * 0.9 * cos.powi(4) / 16.0;
        assert!(
            (luminance(*e) as f64 - want).abs() < 1e-4 * want,
            "pixel {p}: {} vs {want}",
            luminance(*e)
        );
        assert!((want - direct).abs() < 1e-6 * direct);
    }
}

#[test]
fn natural_vignetting_can_be_switched_off() {
    let f = render(
        "f_number = 4.0\nshutter_s = 0.01\ntransmittance = 0.9\nnatural_vignetting = false",
        1,
        0,
    );
    for e in &f.irradiance {
        assert!((luminance(*e) - 44.1786).abs() < 1e-4 * 44.1786);
    }
}

fn mean_exposure(f: &Frame) -> (f64, f64) {
    // Mean exposure (lux s) over the image and its standard error from the variance output.
    let t = f.imaging.settings.shutter_s;
    let n = f.film.radiance.len() as f64;
    let cam = &f.camera;
    let w = f.film.width;
    let (mut sum, mut var) = (0.0, 0.0);
    for (i, (l, v)) in f.film.radiance.iter().zip(&f.film.variance).enumerate() {
        let k = f
            .imaging
            .lux_per_nit(cam, Vec2::new((i as u32 % w) as f32, (i as u32 / w) as f32))
            * t;
        sum += luminance(*l) as f64 * k;
        var += luminance(*v) as f64 * k * k;
    }
    (sum / n, var.sqrt() / n)
}

#[test]
fn reciprocity_and_one_stop() {
    // A thin lens so that the aperture is sampled (a noisy estimate); a textured emitter would
    // do the same. (N, t) and (sqrt 2 N, 2 t) expose equally, within 3 standard errors.
    let lens = "model = \"thin_lens\"\nfocus_distance_m = 2.0\n";
    let a = render(&format!("{lens}f_number = 2.0\nshutter_s = 0.01"), 4, 1);
    let b = render(
        &format!("{lens}f_number = {}\nshutter_s = 0.02", 2.0 * 2f32.sqrt()),
        4,
        2,
    );
    let ((ha, sa), (hb, sb)) = (mean_exposure(&a), mean_exposure(&b));
    assert!(
        (ha - hb).abs() < 3.0 * (sa * sa + sb * sb).sqrt() + 1e-6 * ha,
        "{ha} vs {hb}"
    );
    // One stop more light: twice the exposure, within 1 %.
    let c = render(&format!("{lens}f_number = 2.0\nshutter_s = 0.02"), 4, 3);
    let (hc, _) = mean_exposure(&c);
    assert!((hc / ha - 2.0).abs() < 0.02, "one stop: ratio {}", hc / ha);
}

#[test]
fn aperture_priority_meters_a_grey_card_like_a_camera() {
    // PHYSICS.md: L = 100 nits, f/2.8, ISO 100 -> t = 0.0098 s -> 1/100 s.
    let text = format!(
        "[render]\nspp = 1\nmax_depth = 1\n\n[camera]\nexposure_mode = \"aperture_priority\"\nf_number = 2.8\nmetering = \"average\"\n\
                position = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [32, 24]\nfocal_length_mm = 50.0\n\n\
                {}",
        emitting_wall("100.0")
    );
    let f = frame(&load(&text));
    assert!((f.choice.metered_luminance_nits - 100.0).abs() < 1e-3);
    assert!(
        (f.imaging.settings.shutter_s - 0.01).abs() < 1e-9,
        "t = {}",
        f.imaging.settings.shutter_s
    );
    assert!((f.choice.exact_before_snapping.shutter_s - 0.0098).abs() < 1e-4);
}

#[test]
fn diffraction_spreads_a_point_more_when_stopped_down_and_keeps_its_flux() {
    // A tiny emitter (one pixel) imaged with 2 um pixels: the Airy disk is 2.44 lambda N,
    // 5.4 um at f/4 and 21.5 um at f/16 (G, 550 nm).
    let scene = |n: f32, diffraction: bool| {
        let text = format!(
            "[render]\nspp = 16\nmax_depth = 1\n\n[camera]\nexposure_mode = \"manual\"\nf_number = {n}\nshutter_s = 0.01\ndiffraction = {diffraction}\n\
             position = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [129, 129]\nfocal_length_mm = 50.0\nsensor_width_mm = 0.258\n\n\
             {BLACK}\n\
             [[object]]\ntype = \"disk\"\nradius = 0.00002\ntranslate = [0.0, 0.0, -1.0]\nmaterial = \"black\"\nemission_nits = 1.0\n"
        );
        frame(&load(&text))
    };
    let spread = |f: &Frame| {
        let (total, centre) = (
            f.irradiance.iter().map(|e| e.y as f64).sum::<f64>(),
            f.irradiance[64 * 129 + 64].y as f64,
        );
        (total, centre / total)
    };
    let (t4, c4) = spread(&scene(4.0, true));
    let (t16, c16) = spread(&scene(16.0, true));
    let (t16_sharp, c16_sharp) = spread(&scene(16.0, false));
    // Flux per unit aperture area: 16x less light at f/16; diffraction itself keeps the flux
    // (the kernel is normalised and at most 129 x 129 taps, all inside this image).
    assert!(
        (t16 / t16_sharp - 1.0).abs() < 0.01,
        "diffraction conserves flux: {t16} vs {t16_sharp}"
    );
    assert!((t4 / t16 - 16.0).abs() < 0.16, "f/4 vs f/16 flux ratio {}", t4 / t16);
    assert!(
        c16 < c4 && c4 < c16_sharp,
        "peak fraction: f/4 {c4}, f/16 {c16}, without diffraction {c16_sharp}"
    );
}
