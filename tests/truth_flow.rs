//! Optical flow ground truth against independent oracles: rigid flow equals depth reprojected
//! through the poses and K (Kubric issue 301's fault must not exist), forward-backward
//! consistency, the occlusion mask on a scene built to occlude a known region, flow for
//! the background (BlenderProc issue 1146) and for non-adjacent frames (issue 1011).

use camsim::accel::Bvh;
use camsim::integrator::truth::{OCCLUDED, OUT_OF_VIEW, Truth, TruthOptions, pixel_motion, trace_pixel};
use camsim::integrator::world::World;
use camsim::math::{Vec2, Vec3};
use camsim::scene::Scene;
use common::scenes::load as scene;
use glam::{DMat3, DMat4, DVec3};

mod common;

/// A camera that pans, rises and turns; a box that slides and spins; a static sphere and
/// floor; the sky (background) in the upper part of the view.
const RIGID: &str = r#"
[render]
frame_rate = 10.0
frames = 3

[camera]
resolution = [96, 64]
focal_length_mm = 28.0
keyframes = [
    { time_s = 0.0, position = [0.0, 1.2, 5.0], look_at = [0.0, 0.9, 0.0] },
    { time_s = 0.3, position = [0.6, 1.4, 4.6], look_at = [0.3, 0.8, 0.0] },
]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
type = "box"
size = [0.8, 0.6, 0.5]
material = "grey"
class = "crate"
keyframes = [
    { time_s = 0.0, translate = [-0.8, 0.3, 0.0] },
    { time_s = 0.3, translate = [0.1, 0.45, 0.4], rotate_deg = [10.0, 50.0, 0.0] },
]

[[object]]
type = "sphere"
radius = 0.4
translate = [1.0, 0.4, -0.5]
material = "grey"

[[object]]
type = "plane"
size = [12.0, 12.0]
material = "grey"

[[light]]
type = "sun"
direction = [0.2, -1.0, -0.3]
illuminance_lux = 20000.0
"#;

fn k_inverse(cam: &camsim::camera::Camera) -> (DMat3, DMat3) {
    let k = DMat3::from_cols(
        DVec3::new(cam.fx as f64, 0.0, 0.0),
        DVec3::new(0.0, cam.fy as f64, 0.0),
        DVec3::new(cam.cx as f64, cam.cy as f64, 1.0),
    );
    (k, k.inverse())
}

/// Object-to-world matrix of instance `i` at `t` (identity when static), f64.
fn object_matrix(scene: &Scene, i: usize, t: f64) -> DMat4 {
    match &scene.instances[i].motion {
        Some(m) => m.transform(t).matrix.as_dmat4(),
        None => DMat4::IDENTITY,
    }
}

#[test]
fn rigid_flow_equals_depth_reprojected_through_poses_and_k() {
    let scene = scene(RIGID);
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(&scene, &bvh);
    let cam = &scene.camera;
    let (k, k_inv) = k_inverse(cam);
    // Adjacent frames, and a non-adjacent pair (frame 0 -> frame 2) and backwards.
    for (ta, tb) in [(0.0, 0.1), (0.0, 0.2), (0.2, 0.1)] {
        let truth = Truth::render(&scene, &world, cam, ta, &TruthOptions::default());
        let field = truth.motion_to(&scene, &world, cam, tb);
        let (ra, ta_vec) = cam.extrinsics_at(ta);
        let (rb, tb_vec) = cam.extrinsics_at(tb);
        let (ra, rb) = (ra.as_dmat3(), rb.as_dmat3());
        let (ta_vec, tb_vec) = (ta_vec.as_dvec3(), tb_vec.as_dvec3());
        let (mut worst, mut checked, mut background) = (0.0f64, 0, 0);
        for y in 0..truth.height {
            for x in 0..truth.width {
                let i = (y * truth.width + x) as usize;
                let p = &truth.pixels[i];
                let ray = k_inv * DVec3::new(x as f64, y as f64, 1.0);
                let q = if p.instance_id == 0 {
                    background += 1;
                    // A point at infinity: only the rotation acts.
                    let dir_world = ra.transpose() * ray;
                    k * (rb * dir_world)
                } else {
                    let x_cam = ray * p.depth_z as f64;
                    let x_world = ra.transpose() * (x_cam - ta_vec);
                    let inst = (p.instance_id - 1) as usize;
                    let carried = object_matrix(&scene, inst, tb) * object_matrix(&scene, inst, ta).inverse();
                    k * (rb * carried.transform_point3(x_world) + tb_vec)
                };
                let q = (q.x / q.z, q.y / q.z);
                let (du, dv) = (q.0 - x as f64, q.1 - y as f64);
                let err = (du - field.du[i] as f64).hypot(dv - field.dv[i] as f64);
                worst = worst.max(err);
                checked += 1;
            }
        }
        assert!(background > 100, "the sky is in view ({background} px)");
        assert!(
            worst < 0.01,
            "{ta} -> {tb}: worst rigid-flow error {worst:.4} px over {checked} px"
        );
        // The motion is large enough that a convention error could not hide.
        let mean_motion: f64 = field.du.iter().map(|d| d.abs() as f64).sum::<f64>() / field.du.len() as f64;
        assert!(mean_motion > 1.5, "mean |du| {mean_motion:.2} px");
    }
}

#[test]
fn forward_and_backward_flow_cancel_where_visible() {
    let scene = scene(RIGID);
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(&scene, &bvh);
    let cam = &scene.camera;
    let (t0, t1) = (0.0, 0.1);
    let truth0 = Truth::render(&scene, &world, cam, t0, &TruthOptions::default());
    let fwd = truth0.motion_to(&scene, &world, cam, t1);
    let truth1 = Truth::render(&scene, &world, cam, t1, &TruthOptions::default());
    let bwd = truth1.motion_to(&scene, &world, cam, t0);
    let w = truth0.width as usize;
    let (mut exact_worst, mut interp_worst, mut visible, mut interp_n) = (0.0f32, 0.0f32, 0, 0);
    for i in 0..truth0.pixels.len() {
        if fwd.occlusion[i] != 0 {
            continue;
        }
        visible += 1;
        let p = Vec2::new((i % w) as f32, (i / w) as f32);
        let f = Vec2::new(fwd.du[i], fwd.dv[i]);
        let q = p + f;
        // Exact: trace frame 1 at q and carry what it sees back to t0.
        let seen = trace_pixel(&scene, &world, cam, q, t1);
        assert_eq!(
            seen.instance_id, truth0.pixels[i].instance_id,
            "pixel {p}: a visible point is seen at p + fwd(p)"
        );
        let (b, _, bits) = pixel_motion(&scene, &world, cam, &seen, q, t0);
        assert_eq!(bits & OUT_OF_VIEW, 0);
        exact_worst = exact_worst.max((f + b).length());
        // From the written backward field: bilinear interpolation where the four neighbours
        // see the same face (same instance and normal: the field is smooth there; across a
        // box's crease its gradient jumps).
        let (x0, y0) = (q.x.floor() as i64, q.y.floor() as i64);
        if x0 < 0 || y0 < 0 || x0 + 1 >= truth1.width as i64 || y0 + 1 >= truth1.height as i64 {
            continue;
        }
        let at = |x: i64, y: i64| (y as usize) * w + x as usize;
        let corners = [at(x0, y0), at(x0 + 1, y0), at(x0, y0 + 1), at(x0 + 1, y0 + 1)];
        let id = truth0.pixels[i].instance_id;
        let n = seen.normal;
        if corners
            .iter()
            .any(|&c| truth1.pixels[c].instance_id != id || truth1.pixels[c].normal.dot(n) < 0.9999)
        {
            continue;
        }
        let (fx, fy) = (q.x - x0 as f32, q.y - y0 as f32);
        let wts = [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy];
        let mut bi = Vec2::ZERO;
        for (c, wt) in corners.iter().zip(wts) {
            bi += Vec2::new(bwd.du[*c], bwd.dv[*c]) * wt;
        }
        interp_worst = interp_worst.max((f + bi).length());
        interp_n += 1;
    }
    assert!(visible > 4000, "{visible} visible pixels");
    assert!(exact_worst < 0.01, "fwd + bwd(p + fwd) = {exact_worst:.5} px at worst");
    assert!(interp_n > 1500, "{interp_n} interpolated");
    assert!(
        interp_worst < 0.01,
        "fwd + interpolated bwd = {interp_worst:.5} px at worst over {interp_n} px"
    );
}

/// A static camera looks at a far wall; a near box moves right by a known amount, so the
/// wall pixels it covers at t1 but not at t0 are occluded in the forward flow, and nothing
/// else is; the wall's flow is exactly zero (static camera, static wall).
#[test]
fn occlusion_mask_marks_exactly_the_region_the_mover_covers() {
    let text = r#"
[render]
frame_rate = 1.0

[camera]
resolution = [80, 60]
focal_length_mm = 35.0
position = [0.0, 0.0, 4.0]
look_at = [0.0, 0.0, 0.0]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
type = "quad"
size = [20.0, 20.0]
translate = [0.0, 0.0, -2.0]
material = "grey"
class = "wall"

[[object]]
type = "box"
size = [0.6, 0.6, 0.6]
material = "grey"
class = "mover"
keyframes = [
    { time_s = 0.0, translate = [-0.5, 0.0, 0.0] },
    { time_s = 1.0, translate = [0.4, 0.1, 0.0] },
]

[[light]]
type = "sun"
direction = [0.0, 0.0, -1.0]
illuminance_lux = 1000.0
"#;
    let scene = scene(text);
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(&scene, &bvh);
    let cam = &scene.camera;
    let t0 = Truth::render(&scene, &world, cam, 0.0, &TruthOptions::default());
    let t1 = Truth::render(&scene, &world, cam, 1.0, &TruthOptions::default());
    let fwd = t0.motion_to(&scene, &world, cam, 1.0);
    let (wall, mover) = (1, 2);
    let (mut occluded, mut newly_covered) = (0, 0);
    for i in 0..t0.pixels.len() {
        if t0.pixels[i].instance_id != wall {
            continue;
        }
        // Only the rounding of the hit point (its projection lands within 1e-4 px of p).
        assert!(
            fwd.du[i].hypot(fwd.dv[i]) < 1e-3,
            "the wall does not move: ({}, {})",
            fwd.du[i],
            fwd.dv[i]
        );
        let covered = t1.pixels[i].instance_id == mover;
        newly_covered += covered as u32;
        let bit = fwd.occlusion[i] & OCCLUDED != 0;
        occluded += bit as u32;
        assert_eq!(bit, covered, "pixel {i}: occluded iff the box covers it at t1");
    }
    assert!(newly_covered > 50, "{newly_covered} px newly covered");
    assert_eq!(occluded, newly_covered);
    // The box is convex and in front of everything: its points are hidden at t1 exactly
    // when their face has turned away from the camera.
    let (centre, _) = cam.pose_at(1.0);
    let motion = scene.instances[1].motion.as_ref().unwrap();
    let (mut self_hidden, mut box_px) = (0, 0);
    for i in 0..t0.pixels.len() {
        let p = &t0.pixels[i];
        if p.instance_id != mover {
            continue;
        }
        box_px += 1;
        let (m0, m1) = (motion.transform(0.0), motion.transform(1.0));
        let normal_t1 = m1.normal(m0.matrix.inverse().transform_vector3(p.normal)).normalize();
        let point_t1 = m1.point(m0.matrix.inverse().transform_point3(p.position));
        let back_facing = normal_t1.dot(point_t1 - centre) > 0.0;
        self_hidden += back_facing as u32;
        assert_eq!(fwd.occlusion[i] & OCCLUDED != 0, back_facing, "box pixel {i}");
    }
    assert!(
        box_px > 100 && self_hidden > 0,
        "{box_px} box px, {self_hidden} turn away"
    );
}

#[test]
fn points_leaving_the_image_are_out_of_view_and_the_sky_moves_with_the_rotation() {
    let text = r#"
[camera]
resolution = [64, 48]
focal_length_mm = 35.0
keyframes = [
    { time_s = 0.0, position = [0.0, 1.0, 0.0], look_at = [0.0, 1.0, -1.0] },
    { time_s = 1.0, position = [0.0, 1.0, 0.0], look_at = [-0.2, 1.0, -1.0] },
]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
type = "plane"
size = [20.0, 20.0]
material = "grey"

[[light]]
type = "sun"
direction = [0.0, -1.0, 0.0]
illuminance_lux = 1000.0
"#;
    let scene = scene(text);
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(&scene, &bvh);
    let cam = &scene.camera;
    let t0 = Truth::render(&scene, &world, cam, 0.0, &TruthOptions::default());
    let fwd = t0.motion_to(&scene, &world, cam, 1.0);
    // Turning left by atan(0.2) moves everything right by about f_px * 0.2 at the centre;
    // the right-most columns leave the image.
    let w = t0.width as usize;
    let yaw = 0.2f64.atan();
    for (i, p) in t0.pixels.iter().enumerate() {
        let (x, y) = ((i % w) as f64, (i / w) as f64);
        let (qu, qv) = (x + fwd.du[i] as f64, y + fwd.dv[i] as f64);
        let expect_out =
            !(-0.5..=t0.width as f64 - 0.5).contains(&qu) || !(-0.5..=t0.height as f64 - 0.5).contains(&qv);
        assert_eq!(fwd.occlusion[i] & OUT_OF_VIEW != 0, expect_out, "pixel {i}");
        if p.instance_id == 0 {
            // Pure rotation about the vertical axis: u' = cx + f tan(atan((u - cx)/f) + yaw).
            let f = cam.fx as f64;
            let cx = cam.cx as f64;
            let want = cx + f * (((x - cx) / f).atan() + yaw).tan() - x;
            assert!(
                (want - fwd.du[i] as f64).abs() < 0.01,
                "sky pixel {i}: du {} vs {want}",
                fwd.du[i]
            );
        }
    }
    assert!(fwd.occlusion.iter().filter(|&&o| o & OUT_OF_VIEW != 0).count() > 48 * 5);
    assert!(t0.pixels.iter().any(|p| p.instance_id == 0), "the sky is visible");
    let _ = Vec3::ZERO;
}
