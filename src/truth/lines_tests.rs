//! Tests of [`super`] (visible parts of 3D line segments), kept in their own file.

use super::*;
use std::cell::Cell;

const W: u32 = 100;
const H: u32 = 80;

/// Pinhole with the camera frame equal to the world frame (OpenCV axes), fx = fy = 100,
/// principal point at the image centre (49.5, 39.5), near plane at z = 1e-3.
fn pinhole(p: Vec3) -> Option<Vec2> {
    (p.z > 1e-3).then(|| Vec2::new(100.0 * p.x / p.z + 49.5, 100.0 * p.y / p.z + 39.5))
}

fn close(a: Vec2, b: Vec2, tol: f32) -> bool {
    a.distance(b) <= tol
}

#[test]
fn fully_visible_segment_is_returned_whole() {
    let e = [Vec3::new(-0.2, -0.1, 2.0), Vec3::new(0.3, 0.2, 3.0)];
    let s = visible_segments(e, pinhole, |_| true, W, H, 1.0);
    assert_eq!(s.len(), 1);
    assert_eq!(s[0], [pinhole(e[0]).unwrap(), pinhole(e[1]).unwrap()]);
    assert_eq!(visible_intervals(e, pinhole, |_| true, W, H, 1.0), vec![[0.0, 1.0]]);
}

#[test]
fn half_hidden_by_occluder_plane() {
    let e = [Vec3::new(-0.4, 0.0, 2.0), Vec3::new(0.4, 0.0, 2.0)];
    let s = visible_segments(e, pinhole, |p| p.x < 0.0, W, H, 1.0);
    assert_eq!(s.len(), 1);
    assert!(close(s[0][0], Vec2::new(29.5, 39.5), 1e-4), "{:?}", s);
    assert!(close(s[0][1], Vec2::new(49.5, 39.5), 1e-3), "{:?}", s);
    assert!(s[0][1].x <= 49.5);
    // Reversed edge: same run, reported from the visible start.
    let r = visible_segments([e[1], e[0]], pinhole, |p| p.x < 0.0, W, H, 1.0);
    assert_eq!(r.len(), 1);
    assert!(close(r[0][0], Vec2::new(49.5, 39.5), 1e-3) && close(r[0][1], Vec2::new(29.5, 39.5), 1e-4));
}

#[test]
fn striped_occluder_gives_five_runs() {
    // Visible where floor(10 x) is even; x from -0.45 to 0.45 at z = 2 maps to u = 49.5 + 50 x.
    let vis = |p: Vec3| (10.0 * p.x).floor().rem_euclid(2.0) == 0.0;
    let e = [Vec3::new(-0.45, 0.0, 2.0), Vec3::new(0.45, 0.0, 2.0)];
    let s = visible_segments(e, pinhole, vis, W, H, 1.0);
    let want = [[29.5, 34.5], [39.5, 44.5], [49.5, 54.5], [59.5, 64.5], [69.5, 72.0]];
    assert_eq!(s.len(), want.len(), "{s:?}");
    for (seg, [u0, u1]) in s.iter().zip(want) {
        assert!((seg[0].x - u0).abs() < 1e-3 && (seg[1].x - u1).abs() < 1e-3, "{seg:?}");
    }
}

#[test]
fn clipped_exactly_at_image_border() {
    // Right border: u = 49.5 + 100 x at z = 1 runs to 249.5; clipped at W - 0.5 = 99.5. The ends are
    // chosen so that no sample falls on the border: only the bisection can reach it.
    let s = visible_segments(
        [Vec3::new(0.0123, 0.1, 1.0), Vec3::new(2.0, 0.1, 1.0)],
        pinhole,
        |_| true,
        W,
        H,
        1.0,
    );
    assert_eq!(s.len(), 1);
    assert!(close(s[0][0], Vec2::new(50.73, 49.5), 1e-4));
    assert!((s[0][1].x - 99.5).abs() < 1e-3 && s[0][1].x <= 99.5, "{s:?}");
    // Left border at -0.5.
    let s = visible_segments(
        [Vec3::new(-1.9, 0.1, 1.0), Vec3::new(0.0, 0.1, 1.0)],
        pinhole,
        |_| true,
        W,
        H,
        1.0,
    );
    assert_eq!(s.len(), 1);
    assert!((s[0][0].x + 0.5).abs() < 1e-3 && s[0][0].x >= -0.5, "{s:?}");
    // Crossing the whole image vertically: clipped at v = -0.5 and v = H - 0.5 = 79.5.
    let s = visible_segments(
        [Vec3::new(0.1, -0.987, 1.0), Vec3::new(0.1, 1.0, 1.0)],
        pinhole,
        |_| true,
        W,
        H,
        0.5,
    );
    assert_eq!(s.len(), 1);
    assert!(
        (s[0][0].y + 0.5).abs() < 1e-3 && (s[0][1].y - 79.5).abs() < 1e-3,
        "{s:?}"
    );
    assert!((s[0][0].x - 59.5).abs() < 1e-4 && (s[0][1].x - 59.5).abs() < 1e-4);
}

#[test]
fn segment_crossing_behind_the_camera() {
    // u = 49.5 + 10 / z, v = 39.5 + 5 / z: leaves the image at u = 99.5 when z = 0.2 (v = 64.5),
    // long before the near plane.
    let e = [Vec3::new(0.1, 0.05, 2.0), Vec3::new(0.1, 0.05, -2.0)];
    let s = visible_segments(e, pinhole, |_| true, W, H, 1.0);
    assert_eq!(s.len(), 1, "{s:?}");
    assert!(close(s[0][0], Vec2::new(54.5, 42.0), 1e-5));
    assert!(close(s[0][1], Vec2::new(99.5, 64.5), 1e-3), "{s:?}");
    // Entirely behind the camera: nothing, and `visible` is never asked.
    let asked = Cell::new(false);
    let e = [Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.1, 0.0, -3.0)];
    assert!(visible_segments(e, pinhole, |_| asked.replace(true), W, H, 1.0).is_empty());
    assert!(!asked.get());
}

#[test]
fn near_plane_clips_a_segment_through_the_camera_plane() {
    // A camera that sees everything (projection to the centre pixel): only the near plane clips.
    let proj = |p: Vec3| (p.z > 0.5).then_some(Vec2::new(10.0 + p.z, 10.0));
    let s = visible_segments(
        [Vec3::new(0.0, 0.0, 2.0), Vec3::new(0.0, 0.0, -1.0)],
        proj,
        |_| true,
        20,
        20,
        0.1,
    );
    assert_eq!(s.len(), 1);
    assert!(
        close(s[0][0], Vec2::new(12.0, 10.0), 1e-6) && close(s[0][1], Vec2::new(10.5, 10.0), 1e-3),
        "{s:?}"
    );
}

#[test]
fn sample_count_follows_step_and_cap() {
    let calls = Cell::new(0usize);
    let count = |_: Vec3| {
        calls.set(calls.get() + 1);
        true
    };
    // 20 px long at step 1: about 21 samples (plus none for bisection).
    let e = [Vec3::new(-0.1, 0.0, 1.0), Vec3::new(0.1, 0.0, 1.0)];
    visible_segments(e, pinhole, count, W, H, 1.0);
    assert!((21..=22).contains(&calls.get()), "{}", calls.get());
    // 2000 px projected length at step 0.1 would need 20001 samples: capped.
    calls.set(0);
    let e = [Vec3::new(-10.0, 0.0, 1.0), Vec3::new(10.0, 0.0, 1.0)];
    let s = visible_segments(e, pinhole, count, W, H, 0.1);
    assert!(calls.get() <= MAX_SAMPLES + 2 * MAX_BISECTIONS, "{}", calls.get());
    assert!((s[0][0].x + 0.5).abs() < 1e-3 && (s[0][1].x - 99.5).abs() < 1e-3);
}

#[test]
fn distorted_projection_returns_the_chord() {
    // Barrel distortion: the straight edge projects to a curve; the segment joins the end projections.
    let dist = |p: Vec3| {
        let (x, y) = (p.x / p.z, p.y / p.z);
        let f = 1.0 - 0.2 * (x * x + y * y);
        (p.z > 1e-3).then(|| Vec2::new(100.0 * x * f + 49.5, 100.0 * y * f + 39.5))
    };
    let e = [Vec3::new(-0.3, 0.2, 1.0), Vec3::new(0.3, 0.2, 1.0)];
    let s = visible_segments(e, dist, |_| true, W, H, 1.0);
    assert_eq!(s, vec![[dist(e[0]).unwrap(), dist(e[1]).unwrap()]]);
    let mid = dist(Vec3::new(0.0, 0.2, 1.0)).unwrap();
    assert!(mid.y > s[0][0].y + 0.1, "the projected curve bows away from the chord");
}

#[test]
fn degenerate_edge_gives_nothing() {
    let p = Vec3::new(0.0, 0.0, 2.0);
    assert!(visible_segments([p, p], pinhole, |_| true, W, H, 1.0).is_empty());
}
