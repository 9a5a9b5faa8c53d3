use super::*;
use crate::accel::Bvh;
use std::path::Path;

/// A fine checker (0.25 m squares on the 6 m floor: about 2-3 px at the camera's distance),
/// so the texture test passes almost everywhere on it.
const MATERIALS: &str = r#"
[materials.board]
type = "lambertian"
albedo_texture = { type = "checker", uv_scale = [24.0, 24.0], color_a = [0.1, 0.1, 0.1], color_b = [0.9, 0.9, 0.9] }

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[light]]
type = "sun"
direction = [0.2, -1.0, -0.3]
illuminance_lux = 20000.0
"#;

/// Static textured floor and box, a camera that moves, rises and turns over 4 frames.
const RIGID: &str = r#"
[render]
frame_rate = 10.0
frames = 4

[camera]
resolution = [64, 48]
focal_length_mm = 28.0
keyframes = [
    { time_s = 0.0, position = [0.0, 1.5, 5.0], look_at = [0.0, 0.4, 0.0] },
    { time_s = 0.3, position = [0.8, 1.8, 4.4], look_at = [0.3, 0.3, 0.0] },
]

[[object]]
type = "box"
size = [0.8, 0.6, 0.5]
translate = [-0.5, 0.3, 0.0]
material = "board"

[[object]]
type = "plane"
size = [6.0, 6.0]
material = "board"
"#;

/// A static camera looking down -z at a static checker quad 5 m away, and a grey box 3 m away
/// sliding from left to right across it over 8 frames (at 0.3 m per frame).
pub(crate) const CROSSING: &str = r#"
[render]
frame_rate = 10.0
frames = 8

[camera]
resolution = [64, 48]
focal_length_mm = 35.0
position = [0.0, 0.0, 0.0]
look_at = [0.0, 0.0, -1.0]

[[object]]
type = "quad"
size = [3.0, 3.0]
translate = [0.0, 0.0, -5.0]
material = "board"

[[object]]
type = "box"
size = [0.5, 0.5, 0.5]
material = "grey"
keyframes = [
    { time_s = 0.0, translate = [-1.2, 0.0, -3.0] },
    { time_s = 0.7, translate = [0.9, 0.0, -3.0] },
]
"#;

/// A checker quad 4 m in front of a static camera, sliding right at 0.3 m/s.
const SLIDING: &str = r#"
[render]
frame_rate = 10.0
frames = 3

[camera]
resolution = [64, 48]
focal_length_mm = 35.0
position = [0.0, 0.0, 0.0]
look_at = [0.0, 0.0, -1.0]

[[object]]
type = "quad"
size = [6.0, 6.0]
material = "board"
keyframes = [
    { time_s = 0.0, translate = [0.0, 0.0, -4.0] },
    { time_s = 1.0, translate = [0.3, 0.0, -4.0] },
]
"#;

pub(crate) fn scene(text: &str) -> Scene {
    crate::scene::load_str(&format!("{text}\n{MATERIALS}"), Path::new("<tracks>"), Path::new(".")).unwrap()
}

/// The track truth of `scene` with `options` and shutter `shutter_s` on every frame.
pub(crate) fn tracks_of(scene: &Scene, options: &TrackTruthOptions, shutter_s: f64) -> TrackTruth {
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(scene, &bvh);
    let features = SceneFeatures::new(scene);
    let shutters = vec![shutter_s; scene.render.frames as usize];
    track_truth(scene, &world, &features, &scene.camera, &shutters, options)
}

#[test]
fn rigid_tracks_equal_depth_reprojected_through_the_two_cameras() {
    let scene = scene(RIGID);
    let options = TrackTruthOptions {
        points: 64,
        ..Default::default()
    };
    let tt = tracks_of(&scene, &options, 0.0);
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(&scene, &bvh);
    let cam = &scene.camera;
    assert!(tt.len() >= 48, "only {} of 64 textured queries found", tt.len());
    assert_eq!(tt.frames(), 4);
    let (mut worst, mut worst_depth, mut moved, mut compared) = (0.0f64, 0.0f64, 0.0f64, 0);
    for (n, q) in tt.query_points.iter().enumerate() {
        let tq = scene.render.frame_time_s(q.frame as u32);
        // Unproject the query pixel with the truth pass's depth there (planar depth times the
        // camera ray with z = 1), in f64.
        let seen = trace_pixel(&scene, &world, cam, q.position_px, tq);
        let (c, r) = cam.pose_at(tq);
        let x_cam = cam.camera_direction(q.position_px).as_dvec3() * seen.depth_z as f64;
        let x_world = c.as_dvec3() + r.as_dmat3() * x_cam;
        for k in 0..tt.frames() {
            let tk = scene.render.frame_time_s(k as u32);
            let Some(expected) = cam.project_at(x_world.as_vec3(), tk) else {
                assert!(tt.out_of_view[n][k]);
                continue;
            };
            let got = tt.tracks.points[n][k];
            worst = worst.max((got - expected).length() as f64);
            moved = moved.max((expected - q.position_px).length() as f64);
            assert_eq!(tt.out_of_view[n][k], !cam.in_image(expected), "track {n} frame {k}");
            let (ck, rk) = cam.pose_at(tk);
            let depth = rk.z_axis.as_dvec3().dot(x_world - ck.as_dvec3());
            worst_depth = worst_depth.max((tt.depth_m[n][k] as f64 - depth).abs() / depth);
            compared += 1;
        }
        assert!(!tt.tracks.occluded[n][q.frame], "a query is visible on its own frame");
    }
    // 0.01 px: the issue's bound; f32 hit points 5 m away round to ~1e-6 m, ~1e-5 px.
    assert!(
        worst < 0.01,
        "worst reprojection difference {worst:.5} px over {compared} points"
    );
    // f32 depth: relative 1e-5 is ten f32 roundings.
    assert!(worst_depth < 1e-5, "worst relative depth difference {worst_depth:.2e}");
    // The camera motion moves points by many pixels: a convention error could not hide.
    assert!(moved > 5.0, "largest image motion {moved:.2} px");
    // Still scene and zero shutter: no blur.
    assert!(tt.blur_px.iter().flatten().all(|&b| b == 0.0 || b.is_nan()));
}

#[test]
fn a_point_behind_a_moving_box_is_occluded_on_exactly_the_frames_it_is_hidden() {
    let scene = scene(CROSSING);
    let options = TrackTruthOptions {
        points: 160,
        include_keypoints: false,
        query_frames: QueryFrames::First,
        ..Default::default()
    };
    let tt = tracks_of(&scene, &options, 0.0);
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(&scene, &bvh);
    let cam = &scene.camera;
    let plane_id = scene.instances[0].instance_id;
    let (mut hidden, mut visible, mut switched, mut plane_tracks) = (0, 0, 0, 0);
    for n in 0..tt.len() {
        if tt.instance_id[n] != plane_id {
            continue;
        }
        plane_tracks += 1;
        let p = tt.query_points[n].position_px;
        for k in 0..tt.frames() {
            let tk = scene.render.frame_time_s(k as u32);
            // Static camera and plane: the point stays at its query pixel.
            assert!((tt.tracks.points[n][k] - p).length() < 1e-3);
            // The independent test: what the chief ray through that pixel meets first.
            let first = trace_pixel(&scene, &world, cam, p, tk).instance_id;
            let is_hidden = first != plane_id;
            assert_eq!(
                tt.tracks.occluded[n][k], is_hidden,
                "track {n} at {p} frame {k}: first hit instance {first}"
            );
            assert!(!tt.out_of_view[n][k]);
            if is_hidden {
                hidden += 1;
            } else {
                visible += 1;
            }
        }
        if tt.tracks.occluded[n].iter().any(|&o| o) {
            switched += 1;
        }
    }
    assert!(plane_tracks > 100, "{plane_tracks} tracks on the plane");
    // The box's shadow band covers a fifth of the quad's height: some tracks are hidden for
    // a few frames, and most frames are visible.
    assert!(
        switched >= 5 && hidden >= 8,
        "{switched} tracks hidden, {hidden} hidden frames"
    );
    assert!(visible > hidden * 3, "{visible} visible vs {hidden} hidden");
}

#[test]
fn blur_is_the_image_motion_over_the_shutter() {
    let scene = scene(SLIDING);
    let options = TrackTruthOptions {
        points: 16,
        include_keypoints: false,
        ..Default::default()
    };
    let shutter_s = 0.02;
    let tt = tracks_of(&scene, &options, shutter_s);
    assert!(tt.len() >= 12);
    // A fronto-parallel plane at 4 m sliding 0.3 m/s: fx * v * shutter / Z pixels.
    let expected = scene.camera.fx * 0.3 * shutter_s as f32 / 4.0;
    for row in &tt.blur_px {
        for (k, b) in row.iter().enumerate() {
            // Frame 0's exposure is centred on t = 0, before which the keyframes hold the
            // pose: the plane moves during half of it.
            let want = if k == 0 { expected * 0.5 } else { expected };
            // f32 projections of 40 px-ish coordinates: 1e-3 px is a few ulps.
            assert!((b - want).abs() < 1e-3, "frame {k}: blur {b} px vs {want} px");
        }
    }
    // The same plane's depth stays 4 m.
    assert!(tt.depth_m.iter().flatten().all(|d| (d - 4.0).abs() < 1e-5));
}

#[test]
fn queries_are_spread_deterministic_and_start_where_queried() {
    let scene = scene(CROSSING);
    let options = TrackTruthOptions {
        points: 40,
        seed: 7,
        ..Default::default()
    };
    let a = tracks_of(&scene, &options, 0.0);
    let b = tracks_of(&scene, &options, 0.0);
    assert_eq!(a, b, "same seed, same truth");
    let c = tracks_of(&scene, &TrackTruthOptions { seed: 8, ..options }, 0.0);
    assert_ne!(a.query_points, c.query_points, "another seed, other queries");
    // 8 frames over 4 query frames: 0, 2, 4, 6, ten points each (all textured pixels exist).
    let mut frames: Vec<usize> = a.query_points.iter().map(|q| q.frame).collect();
    frames.dedup();
    assert_eq!(frames, [0, 2, 4, 6]);
    for (n, q) in a.query_points.iter().enumerate() {
        assert!((a.tracks.points[n][q.frame] - q.position_px).length() < 1e-3);
        assert!(!a.tracks.occluded[n][q.frame]);
        assert_ne!(a.instance_id[n], 0, "never the background");
    }
}

#[test]
fn keypoint_queries_sit_on_projected_corners() {
    let scene = scene(RIGID);
    let options = TrackTruthOptions {
        points: 32,
        keypoint_fraction: 0.5,
        query_frames: QueryFrames::First,
        ..Default::default()
    };
    let tt = tracks_of(&scene, &options, 0.0);
    let features = SceneFeatures::new(&scene);
    let cam = &scene.camera;
    let corners: Vec<Vec2> = features
        .keypoints
        .iter()
        .flatten()
        .filter_map(|&p| cam.project_at(p, 0.0))
        .collect();
    let on: Vec<usize> = (0..tt.len()).filter(|&n| tt.on_keypoint[n]).collect();
    assert!(!on.is_empty() && on.len() <= 16, "{} keypoint queries", on.len());
    for n in on {
        let q = tt.query_points[n].position_px;
        let d = corners.iter().map(|c| (*c - q).length()).fold(f32::INFINITY, f32::min);
        assert!(d < 1e-4, "keypoint query {q} is {d} px from the nearest corner");
    }
}
