//! Motion blur and rolling shutter against PHYSICS.md: streak length `(f v / Z) T / pitch`
//! with the flux conserved, and rolling-shutter skew `u_dot * t_row` per row.

use camsim::film::Film;
use common::scenes::{BLACK, frame, load};

mod common;

/// A 50 mm pinhole with 5 um pixels 20 m from an emitting quad of `size` metres that moves
/// along +x at `speed` m/s (centred on the axis at t = 0); manual exposure of `shutter_s`.
fn render(size: [f32; 2], speed: f32, shutter_s: f64, extra_camera: &str, w: u32, h: u32, spp: u32) -> Film {
    let sensor_w = w as f32 * 0.005;
    let keys = if speed == 0.0 {
        "translate = [0.0, 0.0, -20.0]".to_string()
    } else {
        format!(
            "keyframes = [{{ time_s = -1.0, translate = [{}, 0.0, -20.0] }}, {{ time_s = 1.0, translate = [{}, 0.0, -20.0] }}]",
            -speed, speed
        )
    };
    let text = format!(
        "[render]\nspp = {spp}\nmax_depth = 2\nseed = 9\n\n[camera]\nexposure_mode = \"manual\"\nf_number = 4.0\nshutter_s = {shutter_s}\n{extra_camera}\n\
         position = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [{w}, {h}]\nfocal_length_mm = 50.0\nsensor_width_mm = {sensor_w}\n\n\
         {BLACK}\n\
         [[object]]\ntype = \"quad\"\nsize = [{}, {}]\n{keys}\nmaterial = \"black\"\n\n\
         [[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 0.0]\nintensity_cd = 0.0\n",
        size[0], size[1]
    );
    // Moving emitters are not supported yet, so the quad is a white Lambertian lit by a sun
    // behind the camera (max depth 2: direct light only, exact with one sample).
    let text = text
        .replace("albedo = [0.0, 0.0, 0.0]", "albedo = [1.0, 1.0, 1.0]")
        .replace(
            "[[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 0.0]\nintensity_cd = 0.0\n",
            "[[light]]\ntype = \"sun\"\ndirection = [0.0, 0.0, -1.0]\nilluminance_lux = 1000.0\n",
        );
    frame(&load(&text)).film
}

fn column_profile(film: &Film) -> Vec<f64> {
    (0..film.width)
        .map(|x| (0..film.height).map(|y| film.at(x, y).y as f64).sum::<f64>())
        .collect()
}

#[test]
fn streak_length_and_flux_conservation() {
    // 10 m/s at 20 m, f = 50 mm, 5 um pixels, 1/250 s: (0.05 * 10 / 20) * 0.004 / 5e-6 = 20 px.
    let (w, h) = (200, 40);
    let square = [0.1, 0.1]; // 0.1 m at 20 m: 0.1 * 0.05 / 20 / 5e-6 = 50 px wide.
    let moving = column_profile(&render(square, 10.0, 0.004, "", w, h, 256));
    let still = column_profile(&render(square, 0.0, 0.004, "", w, h, 256));
    let flux = |p: &[f64]| p.iter().sum::<f64>();
    let (fm, fs) = (flux(&moving), flux(&still));
    assert!((fm / fs - 1.0).abs() < 0.005, "flux {fm} vs {fs}");
    // A box of width a blurred by a box of length L has variance (a^2 + L^2) / 12, plus the
    // pixel's own 1/12: L = sqrt(12 (var_moving - var_still) + a^2 ... ) = sqrt(12 dvar).
    let var = |p: &[f64]| {
        let m = p.iter().enumerate().map(|(i, v)| i as f64 * v).sum::<f64>() / flux(p);
        p.iter()
            .enumerate()
            .map(|(i, v)| (i as f64 - m).powi(2) * v)
            .sum::<f64>()
            / flux(p)
    };
    let streak = (12.0 * (var(&moving) - var(&still))).sqrt();
    assert!((streak - 20.0).abs() <= 1.0, "streak {streak} px, want 20 +- 1");
}

#[test]
fn rolling_shutter_skews_a_moving_edge_by_speed_times_row_time() {
    // 10 m/s at 20 m is 5000 px/s on the sensor; rows 10 us apart: 0.05 px per row.
    let (w, h) = (120, 100);
    // A tall quad whose right edge is in view.
    let film = render(
        [0.2, 2.0],
        10.0,
        1.0 / 8000.0,
        "shutter = \"rolling\"\nrow_readout_s = 1e-5",
        w,
        h,
        64,
    );
    let edges: Vec<(f64, f64)> = (10..h - 10)
        .map(|y| {
            let row: Vec<f64> = (0..w).map(|x| film.at(x, y).y as f64).collect();
            let top = row[10..40].iter().sum::<f64>() / 30.0;
            let i = row
                .windows(2)
                .position(|p| p[0] >= 0.5 * top && p[1] < 0.5 * top)
                .expect("an edge in the row");
            let x = i as f64 + (row[i] - 0.5 * top) / (row[i] - row[i + 1]);
            (y as f64, x)
        })
        .collect();
    let n = edges.len() as f64;
    let (my, mx) = (
        edges.iter().map(|e| e.0).sum::<f64>() / n,
        edges.iter().map(|e| e.1).sum::<f64>() / n,
    );
    let slope = edges.iter().map(|(y, x)| (y - my) * (x - mx)).sum::<f64>()
        / edges.iter().map(|(y, _)| (y - my).powi(2)).sum::<f64>();
    assert!(
        (slope - 0.05).abs() < 0.02 * 0.05,
        "skew {slope} px/row, want 0.05 (2 %)"
    );
    // The global shutter has no skew.
    let film = render([0.2, 2.0], 10.0, 1.0 / 8000.0, "", w, h, 16);
    let x_at = |y: u32| (0..w).position(|x| film.at(x, y).y < 0.5 * film.at(20, y).y).unwrap();
    assert_eq!(x_at(10), x_at(h - 10));
}
