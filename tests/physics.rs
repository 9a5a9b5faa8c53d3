//! The Optics and Exposure numbers of `shared/PHYSICS.md`, each with the tolerance it states
//! (or its printed precision), plus a comparison to a hand computation at 1e-9 relative where
//! the printed figure is rounded; and the behaviour of `choose_exposure` and `meter`.

use camsim::camera::exposure::*;
use camsim::camera::metering::{MeteringPattern, meter};
use camsim::camera::optics::*;
use common::compare::{close, rel};
use std::f64::consts::PI;

mod common;

fn settings(f_number: f64, shutter_s: f64, iso: f64) -> ExposureSettings {
    ExposureSettings {
        f_number,
        shutter_s,
        iso,
    }
}

/// Full-frame lens limits used by the exposure tests: f/1.4 .. f/22.
const LENS: (f64, f64) = (1.4, 22.0);

// ---------------------------------------------------------------- Optics

#[test]
fn field_of_view_full_frame() {
    // Printed to 3 decimals (1e-3 deg) or 2 decimals (5e-3 deg: the rounding of the figure).
    let hand = |f: f64, d: f64| 2.0 * (d / (2.0 * f)).atan() * 180.0 / PI;
    let d = 36f64.hypot(24.0);
    close(d, 43.267, 1e-3);
    let f17 = field_of_view(17.0, 36.0, 24.0);
    close(f17.diagonal_deg, 103.678, 1e-3);
    close(f17.horizontal_deg, 93.27, 5e-3);
    let f50 = field_of_view(50.0, 36.0, 24.0);
    close(f50.diagonal_deg, 46.79, 5e-3);
    close(f50.horizontal_deg, 39.60, 5e-3);
    close(field_of_view(1000.0, 36.0, 24.0).diagonal_deg, 2.479, 1e-3);
    for (f, fov) in [(17.0, f17), (50.0, f50)] {
        rel(fov.horizontal_deg, hand(f, 36.0), 1e-9);
        rel(fov.vertical_deg, hand(f, 24.0), 1e-9);
        rel(fov.diagonal_deg, hand(f, d), 1e-9);
    }
    rel(fov_deg(1000.0, d), hand(1000.0, d), 1e-9);
    rel(focal_length_for_fov_mm(36.0, f50.horizontal_deg), 50.0, 1e-9);
}

#[test]
fn equivalent_focal_length() {
    rel(equivalent_focal_length_mm(50.0, 36.0, 24.0), 50.0, 1e-12);
    rel(FULL_FRAME_DIAGONAL_MM, 43.267, 1e-5);
    // APS-C 23.5 x 15.6 mm: 35 mm * 43.267 / 28.2065 = 53.69 mm.
    let aps_c = equivalent_focal_length_mm(35.0, 23.5, 15.6);
    rel(aps_c, 35.0 * 43.266_615_305_567_87 / 23.5f64.hypot(15.6), 1e-9);
    close(aps_c, 53.69, 5e-3);
}

#[test]
fn pinhole_intrinsics() {
    // fx = f / pitch: 50 mm over 6 um = 8333.33 px.
    rel(focal_length_px(50.0, 6.0), 50_000.0 / 6.0, 1e-12);
}

#[test]
fn thin_lens_and_aperture() {
    rel(aperture_diameter_mm(50.0, 2.0), 25.0, 1e-12);
    // 1/50 = 1/2000 + 1/s_i -> s_i = 2000 * 50 / 1950.
    rel(image_distance_mm(50.0, 2.0).unwrap(), 2000.0 * 50.0 / 1950.0, 1e-12);
    let s_i = image_distance_mm(50.0, 2.0).unwrap();
    rel(1.0 / 2000.0 + 1.0 / s_i, 1.0 / 50.0, 1e-12);
    assert_eq!(image_distance_mm(50.0, 0.05), None, "object at the focal point");
    rel(magnification(50.0, 2.0).unwrap(), 50.0 / 1950.0, 1e-12);
    assert_eq!(magnification(50.0, f64::INFINITY), Some(0.0));
}

#[test]
fn circle_of_confusion() {
    // f = 50 mm, N = 2, S = 2 m, s = 4 m -> 0.32051 mm; 64.1 px at 5 um; infinity 0.64103 mm.
    let c = circle_of_confusion_mm(50.0, 2.0, 2.0, 4.0).unwrap();
    close(c, 0.32051, 5e-6);
    rel(c, 25.0 * 2000.0 / 4000.0 * 50.0 / 1950.0, 1e-9);
    close(c * 1000.0 / 5.0, 64.1, 0.05);
    let c_inf = circle_of_confusion_mm(50.0, 2.0, 2.0, f64::INFINITY).unwrap();
    close(c_inf, 0.64103, 5e-6);
    rel(c_inf, 25.0 * 50.0 / 1950.0, 1e-9);
    // A point at the focus distance is sharp.
    assert_eq!(circle_of_confusion_mm(50.0, 2.0, 2.0, 2.0), Some(0.0));
}

#[test]
fn hyperfocal_and_depth_of_field() {
    // f = 50 mm, N = 8, c = 0.03 mm -> H = 10.467 m; at 3 m: Dn = 2.3379 m, Df = 4.1853 m.
    let h_hand = (50.0 * 50.0 / (8.0 * 0.03) + 50.0) / 1000.0;
    let h = hyperfocal_m(50.0, 8.0, 0.03);
    close(h, 10.467, 5e-4);
    rel(h, h_hand, 1e-9);
    let dof = depth_of_field(50.0, 8.0, 3.0, 0.03).unwrap();
    close(dof.near_m, 2.3379, 5e-5);
    close(dof.far_m, 4.1853, 5e-5);
    let (hm, s, f) = (h_hand * 1000.0, 3000.0, 50.0);
    rel(dof.near_m, s * (hm - f) / (hm + s - 2.0 * f) / 1000.0, 1e-9);
    rel(dof.far_m, s * (hm - f) / (hm - s) / 1000.0, 1e-9);
    rel(dof.hyperfocal_m, h_hand, 1e-12);
    // The circle of confusion at both limits is the criterion, 0.03 mm.
    rel(circle_of_confusion_mm(50.0, 8.0, 3.0, dof.near_m).unwrap(), 0.03, 1e-9);
    rel(circle_of_confusion_mm(50.0, 8.0, 3.0, dof.far_m).unwrap(), 0.03, 1e-9);
    // Beyond the hyperfocal distance the far limit is infinite; at H it starts at ~H/2.
    let at_h = depth_of_field(50.0, 8.0, h, 0.03).unwrap();
    assert!(at_h.far_m.is_infinite());
    rel(
        at_h.near_m,
        (h_hand * 1000.0 * (hm - f) / (2.0 * hm - 2.0 * f)) / 1000.0,
        1e-9,
    );
    assert!(depth_of_field(50.0, 8.0, 20.0, 0.03).unwrap().far_m.is_infinite());
}

#[test]
fn defocused_edge_width() {
    // A uniform-disk defocus blur of diameter c has a 10-90 % edge width of 0.687 c.
    close(disk_edge_width_10_90(1.0), 0.687, 5e-4);
    rel(disk_edge_width_10_90(12.0), 12.0 * disk_edge_width_10_90(1.0), 1e-12);
}

#[test]
fn airy_disk() {
    // 2.44 lambda N = 10.7 um at f/8, 550 nm.
    let d = airy_disk_diameter_um(550.0, 8.0);
    close(d, 10.7, 0.05);
    rel(d, 2.44 * 0.55 * 8.0, 1e-12);
    rel(airy_first_dark_ring_radius_um(550.0, 8.0), d / 2.0, 1e-12);
}

// ---------------------------------------------------------------- Exposure

#[test]
fn exposure_value() {
    // f/16 at 1/125 s -> EV 14.966; at ISO 400 EV100 = 12.966.
    let e = ev(16.0, 1.0 / 125.0);
    close(e, 14.966, 5e-4);
    rel(e, (256.0f64 * 125.0).log2(), 1e-12);
    close(ev100(16.0, 1.0 / 125.0, 400.0), 12.966, 5e-4);
    rel(ev100(16.0, 1.0 / 125.0, 400.0), e - 2.0, 1e-12);
    rel(exposure_lux_s(44.0, 0.01), 0.44, 1e-12);
}

#[test]
fn camera_equation() {
    // L = 1000 cd/m2, N = 4, T = 0.9 -> 44.18 lx on axis, 24.85 lx at 30 deg.
    let on = camera_equation_lux(1000.0, 4.0, 0.9, 0.0, 0.0);
    close(on, 44.18, 5e-3);
    rel(on, PI / 4.0 * 1000.0 * 0.9 / 16.0, 1e-12);
    let off = camera_equation_lux(1000.0, 4.0, 0.9, 30f64.to_radians(), 0.0);
    close(off, 24.85, 5e-3);
    rel(off, on * 0.75f64.powi(2), 1e-12);
    // ISETCam / EMVA: pi L / (1 + 4 N^2) = 48.33 lx vs (pi/4) L / N^2 = 49.09 lx at f/4, T = 1.
    close(camera_equation_isetcam_lux(1000.0, 4.0, 1.0), 48.33, 5e-3);
    close(camera_equation_lux(1000.0, 4.0, 1.0, 0.0, 0.0), 49.09, 5e-3);
    // Close focus: the working f-number N (1 + m).
    rel(
        camera_equation_lux(1000.0, 4.0, 1.0, 0.0, 1.0),
        camera_equation_lux(1000.0, 8.0, 1.0, 0.0, 0.0),
        1e-12,
    );
}

#[test]
fn photons_per_lux_second() {
    // At 555 nm 1 lux s delivers 4.09e3 photons per um^2.
    close(PHOTONS_PER_UM2_PER_LUX_S_555NM, 4.09e3, 5.0);
    let hand = (1.0 / 683.0) / (6.626_070_15e-34 * 299_792_458.0 / 555e-9) * 1e-12;
    rel(PHOTONS_PER_UM2_PER_LUX_S_555NM, hand, 1e-12);
    rel(photons_per_um2_per_lux_s(555.0, 1.0), hand, 1e-12);
}

#[test]
fn reciprocity() {
    // f/2.8 1/100 vs f/4 1/50: 0.980, not 1.
    let r = relative_exposure(2.8, 1.0 / 100.0) / relative_exposure(4.0, 1.0 / 50.0);
    close(r, 1.0 / 0.980, 5e-4);
    let r = relative_exposure(4.0, 1.0 / 50.0) / relative_exposure(2.8, 1.0 / 100.0);
    close(r, 0.980, 5e-4);
    rel(r, 2.8 * 2.8 * 2.0 / 16.0, 1e-12);
}

#[test]
fn reflected_light_meter() {
    assert_eq!(METER_CONSTANT_K, 12.5);
    // Sunny 16: L = K N^2 = 3200 cd/m2.
    rel(metered_luminance_nits(16.0, 1.0 / 100.0, 100.0), 3200.0, 1e-12);
    rel(METER_CONSTANT_K * 16.0 * 16.0, 3200.0, 1e-12);
    // Aperture priority by the formula: L = 100, f/2.8, ISO 100 -> 0.0098 s -> 1/100.
    let t = metered_shutter_s(100.0, 2.8, 100.0).unwrap();
    rel(t, 0.0098, 1e-9);
    assert_eq!(snap_shutter_s(t), Some(1.0 / 100.0));
    // Shutter priority: L = 1000, 1/60 s, ISO 100 -> N = 11.55 -> f/11.
    let n = metered_f_number(1000.0, 1.0 / 60.0, 100.0).unwrap();
    close(n, 11.55, 5e-3);
    rel(n, (1000.0 * 100.0 / 60.0 / 12.5f64).sqrt(), 1e-12);
    assert_eq!(snap_f_number(n), Some(11.0));
    assert_eq!(metered_shutter_s(0.0, 2.8, 100.0), None, "a black scene");
    assert_eq!(metered_f_number(f64::NAN, 0.01, 100.0), None);
}

#[test]
fn metering_modes_reproduce_physics_md() {
    // Aperture priority: L = 100 cd/m2, f/2.8, ISO 100 -> t = 0.0098 s -> 1/100.
    let a = choose_exposure(
        ExposureMode::AperturePriority,
        100.0,
        0.0,
        settings(2.8, 0.0, 100.0),
        None,
        50.0,
        LENS,
    );
    rel(a.exact_before_snapping.shutter_s, 0.0098, 1e-9);
    assert_eq!(a.settings, settings(2.8, 1.0 / 100.0, 100.0));
    // Shutter priority: L = 1000 cd/m2, 1/60 s, ISO 100 -> N = 11.55 -> f/11.
    let s = choose_exposure(
        ExposureMode::ShutterPriority,
        1000.0,
        0.0,
        settings(0.0, 1.0 / 60.0, 100.0),
        None,
        50.0,
        LENS,
    );
    close(s.exact_before_snapping.f_number, 11.55, 5e-3);
    assert_eq!(s.settings, settings(11.0, 1.0 / 60.0, 100.0));
    // A sunlit 18 % grey card (55 850 lx) is L = 0.18 E / pi = 3200 cd/m2: f/16, ISO 100 -> 1/100 s.
    let l = lambertian_luminance_nits(0.18, 55_850.0);
    close(l, 3200.0, 0.05);
    let g = choose_exposure(
        ExposureMode::AperturePriority,
        l,
        0.0,
        settings(16.0, 0.0, 100.0),
        None,
        50.0,
        LENS,
    );
    assert_eq!(g.settings.shutter_s, 1.0 / 100.0);
    rel(g.ev100, (100.0 * l / 12.5).log2(), 1e-12);
}

#[test]
fn metered_grey_fraction_of_saturation() {
    // PHYSICS.md: 12.7 % of saturation (ISO 12232, H_sat = 78 / S). From first principles the
    // camera equation and K = 12.5 give (pi/4) K / 78 = 0.12587: 1.1 % below 12.7 %, which is
    // the ISO 12232 design intent 0.18 / sqrt(2) that the rounded constant 78 approximates.
    rel(saturation_exposure_lux_s(100.0), 0.78, 1e-12);
    let f = fraction_of_saturation_for_metered_grey();
    rel(f, PI / 4.0 * 12.5 / 78.0, 1e-12);
    close(f, 0.12587, 5e-6);
    rel(ISO_12232_DESIGN_GREY_FRACTION, 0.18 / 2f64.sqrt(), 1e-12);
    close(ISO_12232_DESIGN_GREY_FRACTION, 0.127, 5e-4);
    assert!((f / 0.127 - 1.0).abs() < 0.012, "within 1.2 % of PHYSICS.md's 12.7 %");
    // The fraction does not depend on the luminance, aperture or ISO the meter was given.
    for (l, n, iso) in [(3200.0, 16.0, 100.0), (10.0, 2.0, 1600.0), (1e4, 5.6, 50.0)] {
        let t = metered_shutter_s(l, n, iso).unwrap();
        rel(fraction_of_saturation(l, n, t, iso), f, 1e-12);
    }
}

#[test]
fn motion_blur_and_rolling_shutter() {
    // 10 m/s at 20 m, f = 50 mm, 5 um, 1/250 s -> 20 px; 5000 px/s, 10 us rows -> 0.05 px/row.
    rel(motion_blur_streak_px(50.0, 10.0, 20.0, 1.0 / 250.0, 5.0), 20.0, 1e-12);
    rel(rolling_shutter_skew_px_per_row(5000.0, 10e-6), 0.05, 1e-12);
}

#[test]
fn standard_series() {
    // Full f-stops are sqrt(2)^k, marked to two significant figures.
    let full: Vec<f64> = F_NUMBERS_THIRD_STOPS.iter().step_by(3).copied().collect();
    assert_eq!(
        full,
        [1.0, 1.4, 2.0, 2.8, 4.0, 5.6, 8.0, 11.0, 16.0, 22.0, 32.0, 45.0, 64.0]
    );
    // Third stops are 2^(k/3) within the marking rounding (< 1/6 stop, so snapping the exact
    // value always finds its own marking).
    let check = |series: &[f64], exact: &dyn Fn(usize) -> f64| {
        for (k, &v) in series.iter().enumerate() {
            let stops = (v / exact(k)).log2().abs();
            assert!(stops < 1.0 / 6.0, "marking {v} is {stops} stops from {}", exact(k));
            assert_eq!(snap_log_nearest(series, exact(k)), Some(v));
            if k > 0 {
                assert!(v > series[k - 1]);
            }
        }
    };
    check(&F_NUMBERS_THIRD_STOPS, &|k| 2f64.powf(k as f64 / 6.0));
    check(&SHUTTER_THIRD_STOPS_S, &|k| 2f64.powf((k as f64 - 39.0) / 3.0));
    check(&ISO_THIRD_STOPS, &|k| 100.0 * 2f64.powf((k as f64 - 3.0) / 3.0));
    // Full shutter stops 2^-k: ..., 1/60, 1/125, 1/250, ...; ISO 100, 125, 160, 200.
    let i60 = SHUTTER_THIRD_STOPS_S.iter().position(|&t| t == 1.0 / 60.0).unwrap();
    assert_eq!(SHUTTER_THIRD_STOPS_S[i60 - 3], 1.0 / 125.0);
    assert_eq!(SHUTTER_THIRD_STOPS_S[i60 - 6], 1.0 / 250.0);
    assert_eq!(SHUTTER_THIRD_STOPS_S[0], 1.0 / 8000.0);
    assert_eq!(*SHUTTER_THIRD_STOPS_S.last().unwrap(), 30.0);
    assert_eq!(ISO_THIRD_STOPS[3..7], [100.0, 125.0, 160.0, 200.0]);
    assert_eq!(*ISO_THIRD_STOPS.last().unwrap(), 102_400.0);
}

#[test]
fn snapping_ties_and_degenerate_values() {
    // Exactly between two markings in stops: the smaller (faster) value wins.
    assert_eq!(snap_f_number((2.0f64 * 2.2).sqrt()), Some(2.0));
    assert_eq!(snap_shutter_s((1.0f64 / 125.0 / 100.0).sqrt()), Some(1.0 / 125.0));
    assert_eq!(snap_iso((100.0f64 * 125.0).sqrt()), Some(100.0));
    assert_eq!(snap_iso(1e9), Some(102_400.0));
    assert_eq!(snap_iso(f64::INFINITY), Some(102_400.0));
    assert_eq!(snap_shutter_s(1e-9), Some(1.0 / 8000.0));
    assert_eq!(snap_f_number(0.0), None);
    assert_eq!(snap_f_number(-2.0), None);
    assert_eq!(snap_shutter_s(f64::NAN), None);
}

// ---------------------------------------------------------------- choose_exposure

#[test]
fn exposure_mode_names() {
    for m in [
        ExposureMode::Manual,
        ExposureMode::AperturePriority,
        ExposureMode::ShutterPriority,
        ExposureMode::Program,
    ] {
        assert_eq!(ExposureMode::from_name(m.name()), Some(m));
    }
    assert_eq!(
        ExposureMode::from_name("aperture_priority"),
        Some(ExposureMode::AperturePriority)
    );
    assert_eq!(ExposureMode::from_name("Av"), None);
}

#[test]
fn compensation_plus_one_ev_doubles_the_time() {
    let pick = |c: f64| {
        choose_exposure(
            ExposureMode::AperturePriority,
            100.0,
            c,
            settings(2.8, 0.0, 100.0),
            None,
            50.0,
            LENS,
        )
    };
    let (a, b) = (pick(0.0), pick(1.0));
    rel(
        b.exact_before_snapping.shutter_s,
        2.0 * a.exact_before_snapping.shutter_s,
        1e-12,
    );
    assert_eq!(a.settings.shutter_s, 1.0 / 100.0);
    assert_eq!(b.settings.shutter_s, 1.0 / 50.0);
    rel(b.ev100, a.ev100 - 1.0, 1e-12);
    let c = pick(-2.0 / 3.0);
    rel(
        c.exact_before_snapping.shutter_s,
        a.exact_before_snapping.shutter_s * 2f64.powf(-2.0 / 3.0),
        1e-12,
    );
}

#[test]
fn auto_iso_kicks_in_beyond_one_over_f_eq() {
    let auto = AutoIso {
        min_iso: 100.0,
        max_iso: 6400.0,
        slowest_shutter_s: None,
    };
    // Bright: t = 12.5 * 16 / (1000 * 100) = 1/500 s is faster than 1/50: ISO stays at 100.
    let bright = choose_exposure(
        ExposureMode::AperturePriority,
        1000.0,
        0.0,
        settings(4.0, 0.0, 800.0),
        Some(auto),
        50.0,
        LENS,
    );
    assert_eq!(bright.settings, settings(4.0, 1.0 / 500.0, 100.0));
    // Dim: at ISO 100 t would be 0.2 s > 1/50 s; ISO 1000 gives exactly 1/50 s.
    let dim = choose_exposure(
        ExposureMode::AperturePriority,
        10.0,
        0.0,
        settings(4.0, 0.0, 100.0),
        Some(auto),
        50.0,
        LENS,
    );
    rel(dim.exact_before_snapping.iso, 1000.0, 1e-9);
    rel(dim.exact_before_snapping.shutter_s, 1.0 / 50.0, 1e-9);
    assert_eq!(dim.settings, settings(4.0, 1.0 / 50.0, 1000.0));
    // With a 200 mm lens the rule is 1/200 s: ISO 4000.
    let tele = choose_exposure(
        ExposureMode::AperturePriority,
        10.0,
        0.0,
        settings(4.0, 0.0, 100.0),
        Some(auto),
        200.0,
        LENS,
    );
    assert_eq!(tele.settings, settings(4.0, 1.0 / 200.0, 4000.0));
    // At the ISO ceiling the time gets slower (and still exposes correctly).
    let dark = choose_exposure(
        ExposureMode::AperturePriority,
        0.1,
        0.0,
        settings(4.0, 0.0, 100.0),
        Some(auto),
        50.0,
        LENS,
    );
    assert_eq!(dark.settings.iso, 6400.0);
    rel(dark.exact_before_snapping.shutter_s, 12.5 * 16.0 / (0.1 * 6400.0), 1e-9);
    // An explicit slowest time overrides 1/f_eq; without auto ISO the given ISO stays.
    let explicit = AutoIso {
        slowest_shutter_s: Some(1.0 / 125.0),
        ..auto
    };
    let e = choose_exposure(
        ExposureMode::AperturePriority,
        10.0,
        0.0,
        settings(4.0, 0.0, 100.0),
        Some(explicit),
        50.0,
        LENS,
    );
    assert_eq!(e.settings, settings(4.0, 1.0 / 125.0, 2500.0));
    let fixed = choose_exposure(
        ExposureMode::AperturePriority,
        10.0,
        0.0,
        settings(4.0, 0.0, 100.0),
        None,
        50.0,
        LENS,
    );
    assert_eq!(fixed.settings, settings(4.0, 0.2, 100.0));
    // Shutter priority: the ISO rises only when the lens cannot open further.
    let sp = choose_exposure(
        ExposureMode::ShutterPriority,
        10.0,
        0.0,
        settings(8.0, 1.0 / 250.0, 100.0),
        Some(auto),
        50.0,
        LENS,
    );
    assert_eq!(sp.settings.f_number, 1.4);
    rel(sp.exact_before_snapping.iso, 12.5 * 1.96 / (10.0 / 250.0), 1e-9);
    assert_eq!(sp.settings.iso, 640.0);
    assert!(sp.exposure_error_ev.abs() < 1.0 / 3.0);
}

#[test]
fn shutter_priority_clamps_to_the_lens() {
    // Very bright at 1/30 s: N would be sqrt(1e5 * 100 / 30 / 12.5) = 163; the lens stops at f/22.
    let c = choose_exposure(
        ExposureMode::ShutterPriority,
        1e5,
        0.0,
        settings(8.0, 1.0 / 30.0, 100.0),
        None,
        50.0,
        LENS,
    );
    assert_eq!(c.settings.f_number, 22.0);
    assert!(c.exposure_error_ev > 5.0, "overexposed by {} EV", c.exposure_error_ev);
}

#[test]
fn program_mode_is_on_the_series_and_exposes_within_a_third_stop() {
    let auto = AutoIso {
        min_iso: 100.0,
        max_iso: 12800.0,
        slowest_shutter_s: None,
    };
    let mut l = 0.05;
    while l < 2e5 {
        for auto_iso in [None, Some(auto)] {
            let c = choose_exposure(
                ExposureMode::Program,
                l,
                0.0,
                settings(8.0, 0.01, 100.0),
                auto_iso,
                50.0,
                LENS,
            );
            let s = c.settings;
            let on_f = F_NUMBERS_THIRD_STOPS.contains(&s.f_number) || s.f_number == LENS.0 || s.f_number == LENS.1;
            assert!(on_f, "L = {l}: f/{} not on the series", s.f_number);
            assert!(
                SHUTTER_THIRD_STOPS_S.contains(&s.shutter_s),
                "L = {l}: {} s",
                s.shutter_s
            );
            assert!(ISO_THIRD_STOPS.contains(&s.iso), "L = {l}: ISO {}", s.iso);
            assert!((LENS.0..=LENS.1).contains(&s.f_number));
            // Exposure error from the meter equation, computed here independently.
            let error = (s.shutter_s * s.iso / (s.f_number * s.f_number) / (12.5 / l)).log2();
            rel(error + 1.0, c.exposure_error_ev + 1.0, 1e-9);
            let slow_limited = s.shutter_s >= 30.0 && s.f_number == LENS.0;
            if !slow_limited {
                assert!(error.abs() < 1.0 / 3.0, "L = {l}: {s:?} is {error} EV off");
            }
            // The program never goes slower than 1/f_eq while the aperture can open.
            if s.f_number > LENS.0 {
                assert!(s.shutter_s <= 1.0 / 50.0, "L = {l}: {s:?}");
            }
            if auto_iso.is_some() && s.iso > 100.0 {
                assert_eq!(s.f_number, LENS.0);
                assert!(s.shutter_s <= 1.0 / 50.0 || s.iso == 12800.0, "L = {l}: {s:?}");
            }
        }
        l *= 1.37;
    }
    // EV 12 at ISO 100 (L = 12.5 * 4096 / 100 = 512 cd/m2): the APEX split f/8 at 1/64 -> 1/60.
    let c = choose_exposure(
        ExposureMode::Program,
        512.0,
        0.0,
        settings(2.0, 1.0, 100.0),
        None,
        50.0,
        LENS,
    );
    rel(c.exact_before_snapping.f_number, 8.0, 1e-9);
    rel(c.exact_before_snapping.shutter_s, 1.0 / 64.0, 1e-9);
    assert_eq!(c.settings, settings(8.0, 1.0 / 60.0, 100.0));
}

#[test]
fn manual_mode_keeps_the_settings() {
    let given = settings(5.6, 1.0 / 250.0, 400.0);
    let c = choose_exposure(ExposureMode::Manual, 3200.0, 0.0, given, None, 50.0, LENS);
    assert_eq!(c.settings, given);
    assert_eq!(c.exact_before_snapping, given);
    // Sunny 16 at ISO 400 would be f/16 1/400: f/5.6 1/250 is 3 + 2/3 stops brighter.
    close(
        c.exposure_error_ev,
        2.0 * (16.0f64 / 5.6).log2() + (400.0f64 / 250.0).log2(),
        1e-9,
    );
}

#[test]
fn choose_exposure_never_returns_nan() {
    let bad = [f64::NAN, -1.0, 0.0, f64::INFINITY, 1e300, 1e-300];
    for mode in [
        ExposureMode::Manual,
        ExposureMode::AperturePriority,
        ExposureMode::ShutterPriority,
        ExposureMode::Program,
    ] {
        for &x in &bad {
            let auto = AutoIso {
                min_iso: x,
                max_iso: x,
                slowest_shutter_s: Some(x),
            };
            for auto_iso in [None, Some(auto)] {
                let c = choose_exposure(mode, x, x, settings(x, x, x), auto_iso, x, (x, x));
                let s = c.settings;
                for v in [
                    s.f_number,
                    s.shutter_s,
                    s.iso,
                    c.ev100,
                    c.exposure_error_ev,
                    c.metered_luminance_nits,
                ] {
                    assert!(v.is_finite(), "{mode:?} x = {x}: {c:?}");
                }
                assert!(s.f_number > 0.0 && s.shutter_s > 0.0 && s.iso > 0.0);
            }
        }
    }
}

// ---------------------------------------------------------------- metering

fn disk_image(w: usize, h: usize, center: (f64, f64), radius: f64, inside: f32, outside: f32) -> Vec<f32> {
    let mut img = vec![outside; w * h];
    for y in 0..h {
        for x in 0..w {
            if (x as f64 - center.0).hypot(y as f64 - center.1) <= radius {
                img[y * w + x] = inside;
            }
        }
    }
    img
}

#[test]
fn metering_uniform_image_is_exact() {
    let (w, h) = (64, 48);
    let img = vec![123.25f32; w * h];
    for name in ["average", "center_weighted", "spot"] {
        let p = MeteringPattern::from_name(name, w, h).unwrap();
        assert_eq!(p.name(), name);
        rel(meter(&img, w, h, p), 123.25, 1e-12);
    }
    assert_eq!(MeteringPattern::from_name("matrix", w, h), None);
}

#[test]
fn spot_on_a_bright_disk_reads_the_disk() {
    let (w, h) = (200, 150);
    let img = disk_image(w, h, (60.0, 40.0), 20.0, 5000.0, 10.0);
    let spot = MeteringPattern::Spot {
        center: (60.0, 40.0),
        diameter_frac: 0.05, // 12.5 px across, inside the 40 px disk
    };
    rel(meter(&img, w, h, spot), 5000.0, 1e-12);
    let elsewhere = MeteringPattern::Spot {
        center: (150.0, 100.0),
        diameter_frac: 0.05,
    };
    rel(meter(&img, w, h, elsewhere), 10.0, 1e-12);
    // The average is the area-weighted mean.
    let n_in = img.iter().filter(|&&v| v == 5000.0).count() as f64;
    let n = (w * h) as f64;
    rel(
        meter(&img, w, h, MeteringPattern::Average),
        (5000.0 * n_in + 10.0 * (n - n_in)) / n,
        1e-9,
    );
}

#[test]
fn center_weighted_lies_between_average_and_spot() {
    let (w, h) = (160, 120);
    let c = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
    let img = disk_image(w, h, c, 25.0, 1000.0, 50.0);
    let avg = meter(&img, w, h, MeteringPattern::Average);
    let spot = meter(&img, w, h, MeteringPattern::from_name("spot", w, h).unwrap());
    let cw = meter(&img, w, h, MeteringPattern::from_name("center_weighted", w, h).unwrap());
    rel(spot, 1000.0, 1e-12);
    assert!(
        avg < cw && cw < spot,
        "average {avg} < centre-weighted {cw} < spot {spot}"
    );
    // A narrower Gaussian moves towards the spot reading, a very wide one towards the average.
    let narrow = meter(&img, w, h, MeteringPattern::CenterWeighted { sigma_frac: 0.05 });
    let wide = meter(&img, w, h, MeteringPattern::CenterWeighted { sigma_frac: 100.0 });
    assert!(cw < narrow && narrow < spot);
    rel(wide, avg, 1e-3);
}
