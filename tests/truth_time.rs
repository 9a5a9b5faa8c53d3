//! Truth and poses at in-between times: with a rolling shutter and `truth_time = "row"` a
//! moving ball's labels sit where its image is (each row labelled at its exposure time), and
//! a keyframed camera aimed with `look_at` keeps the (interpolated) target on its principal
//! point between keys, not only on them.

use camsim::math::{Vec3, luminance};
use camsim::scene::load_str;
use common::scenes::{frame, load as scene, truth};
use std::path::Path;

mod common;

/// An emitting ball (radius 0.6 m, 5 m away) crossing the upper part of a rolling-shutter
/// view: the camera tracks past it at 50 m/s, rows read 2e-4 s apart; a 10 us exposure (no
/// blur to speak of). (The ball stands still: camsim does not move emitters.)
fn ball(truth_time: &str) -> String {
    format!(
        r#"
[render]
spp = 64
max_depth = 1

[camera]
resolution = [96, 64]
focal_length_mm = 35.0
keyframes = [
    {{ time_s = -1.0, position = [50.0, 0.0, 5.0], look_at = [50.0, 0.0, 0.0] }},
    {{ time_s = 1.0, position = [-50.0, 0.0, 5.0], look_at = [-50.0, 0.0, 0.0] }},
]
exposure_mode = "shutter_priority"
shutter_s = 1e-5
shutter = "rolling"
row_readout_s = 2e-4
{truth_time}

[materials.black]
type = "lambertian"
albedo = [0.0, 0.0, 0.0]

[[object]]
type = "sphere"
radius = 0.6
material = "black"
emission_nits = 100.0
translate = [0.0, 0.95, 0.0]
"#
    )
}

/// Weighted mean column and row of `weight` over a `w`-wide image.
fn centroid(w: usize, weight: impl Iterator<Item = f64>) -> (f64, f64, f64) {
    let (mut s, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (i, m) in weight.enumerate() {
        s += m;
        sx += m * (i % w) as f64;
        sy += m * (i / w) as f64;
    }
    (sx / s, sy / s, s)
}

#[test]
fn rolling_shutter_labels_per_row_match_the_image() {
    let mut offsets = Vec::new();
    for truth_time in ["truth_time = \"row\"", "truth_time = \"frame\"", ""] {
        let scene = scene(&ball(truth_time));
        assert_eq!(scene.camera.truth_per_row, truth_time.contains("row"));
        let frame = frame(&scene);
        let (ft, _) = truth(&scene);
        let w = ft.truth.width as usize;
        // The image: the emitter's covered fraction of each pixel (box filter, 64 spp).
        let (ix, iy, area) = centroid(w, frame.film.radiance.iter().map(|&l| luminance(l) as f64 / 100.0));
        let (mx, my, n) = centroid(w, ft.truth.pixels.iter().map(|p| (p.instance_id == 1) as u8 as f64));
        // The ball, radius ~11 px, in the upper third: its rows are exposed about
        // (14 - 31.5) * 2e-4 = -3.5 ms from t_0, when the camera was 50 m/s * 3.5 ms =
        // 0.175 m further right, so the ball 3.3 px further left in the image.
        let radius_px = (area / std::f64::consts::PI).sqrt();
        assert!(radius_px > 9.0 && iy < 20.0, "r {radius_px} px, row {iy}");
        offsets.push((mx - ix, my - iy, n, radius_px));
        eprintln!(
            "{truth_time:?}: mask - image centroid = ({:.4}, {:.4}) px, R = {radius_px:.2} px",
            mx - ix,
            my - iy
        );
        let obj = &ft.objects[0];
        let (a, b) = (obj.bbox_amodal.unwrap(), obj.bbox_visible.unwrap());
        if truth_time.contains("row") {
            // The amodal box, vertex by vertex at its row's time, holds the mask's centres.
            assert!(
                b[0] + 0.5 >= a[0] - 1e-3 && b[2] - 0.5 <= a[2] + 1e-3,
                "amodal {a:?} visible {b:?}"
            );
            assert!(obj.homography_to_next.is_none());
        }
    }
    // Digitising a disc of radius R px into whole pixels moves its centroid by at most
    // (perimeter 2 pi R px x 0.5 px) / area pi R^2 = 1 / R px; the colour centroid at 64
    // stratified spp is far closer (its error per edge pixel is ~0.5 / 8).
    let (dx, dy, _, r) = offsets[0];
    assert!(
        dx.abs() < 1.0 / r && dy.abs() < 1.0 / r,
        "per row: mask - image = ({dx}, {dy}) px"
    );
    // At the frame time (the default, and "frame") the labels sit 3.3 px right of the
    // image, as before: 50 m/s over the ball's mean row offset, through fx.
    for &(dx, dy, _, r) in &offsets[1..] {
        assert!(dx > 2.5 && dx < 4.0 && dy.abs() < 1.0 / r, "at t_k: ({dx}, {dy}) px");
    }
}

#[test]
fn rolling_truth_option_is_checked() {
    let bad = ball("truth_time = \"sometimes\"");
    let err = load_str(&bad, Path::new("s.toml"), Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(err.contains("truth_time") && err.contains("row"), "{err}");
    let global = ball("truth_time = \"row\"").replace("shutter = \"rolling\"\nrow_readout_s = 2e-4\n", "");
    let err = load_str(&global, Path::new("g.toml"), Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(err.contains("truth_time") && err.contains("rolling"), "{err}");
}

#[test]
fn look_at_keyframes_keep_the_interpolated_target_on_the_principal_point() {
    // The camera tracks sideways past a target that itself moves from the origin to
    // x = 1 m; both keys look at it. Half-way between keys the camera is at (0, 0, 4)
    // and must look at (0.5, 0, 0); a slerp of the key rotations looks elsewhere.
    let scene = scene(
        r#"
[render]
spp = 1

[camera]
resolution = [640, 480]
focal_length_mm = 35.0
keyframes = [
    { time_s = 0.0, position = [-2.0, 0.0, 4.0], look_at = [0.0, 0.0, 0.0] },
    { time_s = 1.0, position = [2.0, 1.0, 4.0], look_at = [1.0, 0.0, 0.0], up = [0.0, 1.0, 0.0] },
]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
type = "sphere"
radius = 0.1
material = "grey"
"#,
    );
    let cam = &scene.camera;
    for t in [0.0, 0.25, 0.5, 0.9, 1.0] {
        let target = Vec3::new(t as f32, 0.0, 0.0);
        let q = cam.project_at(target, t).unwrap();
        let miss = (q.x - cam.cx).hypot(q.y - cam.cy);
        // f32 projection through fx = 700 px: rounding ~1e-4 px.
        assert!(
            miss < 2e-3,
            "t = {t}: target at {q} vs principal point ({}, {})",
            cam.cx,
            cam.cy
        );
    }
    // Half-way: at (0, 0.5, 4), looking along (0.5, -0.5, -4).
    let (_, r) = cam.pose_at(0.5);
    assert!((r.z_axis - Vec3::new(0.5, -0.5, -4.0).normalize()).length() < 1e-5);
}
