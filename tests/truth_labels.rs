//! Labels against independent oracles: masks line up with the colour render's edges (no
//! bleeding, BlenderProc 415 / 291; no filter mixing, Mitsuba 1059), the COCO RLE decodes to
//! the instance mask exactly, boxes equal the mask's extents, keypoint visibility agrees with
//! the depth map, and a translating textured plane has the exact constant flow and a
//! homography that maps its texture corners between frames.

use camsim::accel::Bvh;
use camsim::frame::annotations::SequenceAnnotations;
use camsim::frame::bundle::{FrameFolder, write_truth};
use camsim::frame::coco::read_coco;
use camsim::frame::names::INSTANCE_ID;
use camsim::frame::truth::FrameTruth;
use camsim::integrator::truth::{Truth, TruthOptions};
use camsim::integrator::world::World;
use camsim::math::{Vec2, Vec3, luminance};
use camsim::truth::labels::SceneFeatures;
use common::scenes::{load as scene, truth};
use glam::DVec2;

mod common;

/// Where a row's profile first crosses 0.5 going right from `x0`, interpolated between pixel
/// centres; `None` when it does not.
fn crossing(profile: &[f32]) -> Option<f32> {
    (1..profile.len()).find_map(|x| {
        let (a, b) = (profile[x - 1], profile[x]);
        (a < 0.5 && b >= 0.5).then(|| (x - 1) as f32 + (0.5 - a) / (b - a))
    })
}

#[test]
fn mask_and_coverage_edges_line_up_with_the_colour_render() {
    // An emitter tilted and turned in front of nothing: the box-filtered colour of a pixel is
    // the fraction of it the emitter covers (max depth 1: emission only).
    let text = r#"
[render]
spp = 256
max_depth = 1

[camera]
resolution = [64, 48]
focal_length_mm = 35.0
position = [0.0, 0.0, 3.0]
look_at = [0.0, 0.0, 0.0]

[materials.black]
type = "lambertian"
albedo = [0.0, 0.0, 0.0]

[[object]]
type = "quad"
size = [1.0, 0.7]
rotate_deg = [15.0, 25.0, 20.0]
material = "black"
emission_nits = 100.0
"#;
    let scene = scene(text);
    let bvh = Bvh::build(&scene.geometry);
    let frame = camsim::frame::render_frame(&scene, &bvh, &|_| {});
    let world = World::new(&scene, &bvh);
    let truth = Truth::render(&scene, &world, &scene.camera, 0.0, &TruthOptions::default());
    let (w, h) = (truth.width as usize, truth.height as usize);
    // Scan lines: rows (for edges steeper than 45 deg) and columns (for shallower ones), in
    // both directions. Along a line, the mask steps between the two pixel centres the edge
    // passes between, so it is within 0.5 px of the true edge there.
    let lines: Vec<Vec<usize>> = (0..h)
        .map(|y| (0..w).map(|x| y * w + x).collect())
        .chain((0..w).map(|x| (0..h).map(|y| y * w + x).collect()))
        .flat_map(|l: Vec<usize>| [l.clone(), l.into_iter().rev().collect()])
        .collect();
    let profile = |l: &[usize], f: &dyn Fn(usize) -> f32| -> Vec<f32> { l.iter().map(|&i| f(i)).collect() };
    let colour = |i: usize| luminance(frame.film.radiance[i]) / 100.0;
    let inside = |i: usize| (truth.pixels[i].instance_id == 1) as u8 as f32;
    // The pixel's coverage of the emitter: its coverage when it sees it, else 1 - coverage.
    let cov = |i: usize| {
        if truth.pixels[i].instance_id == 1 {
            truth.coverage[i]
        } else {
            1.0 - truth.coverage[i]
        }
    };
    let mask_edge: Vec<Option<f32>> = lines.iter().map(|l| crossing(&profile(l, &inside))).collect();
    let (mut compared, mut worst_mask, mut worst_cov) = (0, 0.0f32, 0.0f32);
    for (n, l) in lines.iter().enumerate() {
        let Some(em) = mask_edge[n] else { continue };
        // Neighbouring lines of the same kind and direction are 2 entries away.
        let near = |m: Option<usize>| m.and_then(|m| mask_edge.get(m).copied().flatten());
        let (Some(a), Some(b)) = (near(n.checked_sub(2)), near(Some(n + 2))) else {
            continue;
        };
        if (a - em).abs() > 1.0 || (b - em).abs() > 1.0 {
            continue; // the edge runs closer to this line's direction than 45 deg
        }
        let (Some(ec), Some(ek)) = (crossing(&profile(l, &colour)), crossing(&profile(l, &cov))) else {
            continue;
        };
        let em = em.floor() + 0.5;
        worst_mask = worst_mask.max((em - ec).abs());
        worst_cov = worst_cov.max((ek - ec).abs());
        compared += 1;
    }
    // The colour edge is itself an estimate: at 256 spp a pixel's covered fraction has a
    // standard error of at most 0.5 / 16 = 0.031, which moves a crossing whose profile rises
    // by at least 0.7 per pixel by under 0.045 px; 0.1 px is over 2 standard errors of the
    // two pixels' combined error.
    let rows = compared;
    assert!(rows > 30, "{rows} edges compared");
    assert!(
        worst_mask <= 0.5 + 0.1,
        "instance mask edge {worst_mask:.3} px from the colour edge"
    );
    assert!(
        worst_cov <= 0.5,
        "coverage 0.5 contour {worst_cov:.3} px from the colour edge"
    );
    eprintln!("{compared} edges: mask {worst_mask:.3} px, coverage {worst_cov:.3} px from the colour edge");
}

const OBJECTS: &str = r#"
[camera]
resolution = [96, 64]
focal_length_mm = 30.0
position = [0.3, 1.6, 4.5]
look_at = [0.0, 0.4, 0.0]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
name = "front"
type = "box"
size = [0.7, 0.8, 0.5]
translate = [-0.2, 0.4, 0.8]
rotate_deg = [0.0, 20.0, 0.0]
material = "grey"
class = "crate"

[[object]]
name = "behind"
type = "box"
size = [0.8, 0.6, 0.6]
translate = [0.35, 0.3, -0.5]
rotate_deg = [0.0, -30.0, 0.0]
material = "grey"
class = "crate"
keypoints = [[0.0, 0.3, 0.0]]

[[object]]
name = "ball"
type = "sphere"
radius = 0.3
translate = [1.1, 0.3, 0.2]
material = "grey"
class = "ball"

[[object]]
type = "plane"
size = [8.0, 8.0]
material = "grey"
class = "floor"

[[light]]
type = "sun"
direction = [0.2, -1.0, -0.3]
illuminance_lux = 20000.0
"#;

#[test]
fn coco_masks_boxes_and_keypoints_agree_with_the_truth() {
    let scene = scene(OBJECTS);
    let (ft, features) = truth(&scene);
    let dir = tempfile::tempdir().unwrap();
    let mut annotations = SequenceAnnotations::new(&scene, &features, "objects");
    annotations.add("", &ft);
    let path = annotations.write(dir.path()).unwrap();
    let coco = read_coco(&path).unwrap();
    let t = &ft.truth;
    let (w, h) = (t.width as usize, t.height as usize);
    assert_eq!(coco.annotations.len(), 4, "every object is visible");
    for ann in &coco.annotations {
        let id = ann.camsim_instance_id;
        let mask: Vec<bool> = t.pixels.iter().map(|p| p.instance_id == id).collect();
        assert_eq!(
            ann.mask_rle().unwrap().to_mask(),
            mask,
            "RLE of instance {id} decodes to its mask"
        );
        let (mut lo, mut hi) = ((usize::MAX, usize::MAX), (0, 0));
        for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
            let (x, y) = (i % w, i / w);
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        let extents = [
            lo.0 as f64,
            lo.1 as f64,
            (hi.0 - lo.0 + 1) as f64,
            (hi.1 - lo.1 + 1) as f64,
        ];
        assert_eq!(ann.bbox, extents, "COCO box of {id} is the mask's extent");
        assert_eq!(ann.area, mask.iter().filter(|&&m| m).count() as f64);
        let obj = &ft.objects[(id - 1) as usize];
        let b = obj.bbox_visible.unwrap();
        assert_eq!(
            [b[0] + 0.5, b[1] + 0.5, b[2] - b[0], b[3] - b[1]].map(|v| v as f64),
            extents,
            "labels.json box is the same box on pixel edges"
        );
        // The amodal box (the projected mesh's exact extent) holds the centres of the visible
        // box's outermost pixels (a pixel is in the mask when the object covers its centre).
        let a = obj.bbox_amodal.unwrap();
        assert!(
            a[0] <= b[0] + 0.5 + 1e-3
                && a[1] <= b[1] + 0.5 + 1e-3
                && a[2] >= b[2] - 0.5 - 1e-3
                && a[3] >= b[3] - 0.5 - 1e-3,
            "amodal {a:?} visible {b:?}"
        );
    }
    let front = &ft.objects[0];
    let behind = &ft.objects[1];
    assert_eq!(front.visible_fraction, 1.0, "nothing hides the front box");
    assert!(
        behind.visible_fraction > 0.2 && behind.visible_fraction < 0.95,
        "the box behind is partly hidden: {}",
        behind.visible_fraction
    );
    assert_eq!(behind.keypoints.len(), 9, "8 corners and the scene file's keypoint");
    // Keypoint visibility against the depth map: a visible keypoint has nothing nearer at its
    // pixel; a hidden one has something clearly nearer.
    let (mut visible, mut hidden) = (0, 0);
    let depth =
        |x: i64, y: i64| t.pixels[(y.clamp(0, h as i64 - 1) as usize) * w + x.clamp(0, w as i64 - 1) as usize].depth_z;
    for obj in &ft.objects[..3] {
        for kp in obj.keypoints.iter().filter(|k| k.in_view) {
            let [u, v] = kp.pixel.unwrap();
            let (x, y) = (u.round() as i64, v.round() as i64);
            if kp.visible {
                // Some pixel next to it sees as far as the keypoint or farther (a corner on a
                // silhouette, or on a face running away from the camera).
                visible += 1;
                let far = (-1..=1)
                    .flat_map(|j| (-1..=1).map(move |i| (i, j)))
                    .map(|(i, j)| depth(x + i, y + j))
                    .fold(0.0f32, f32::max);
                assert!(
                    far >= kp.depth_z * 0.98,
                    "{}: visible keypoint at {u},{v} but every neighbour is nearer ({far} < {})",
                    obj.name,
                    kp.depth_z
                );
            } else {
                hidden += 1;
                let z = depth(x, y);
                assert!(
                    z < kp.depth_z * 0.99,
                    "{}: hidden keypoint at {u},{v} but depth {z} >= {}",
                    obj.name,
                    kp.depth_z
                );
            }
        }
    }
    assert!(
        visible >= 8 && hidden >= 3,
        "{visible} visible, {hidden} hidden keypoints"
    );
    // Line segments lie inside the image and on the objects' silhouettes or creases.
    for l in front.lines.iter().flatten() {
        assert!(
            l[0] >= -0.5 - 1e-3
                && l[0] <= w as f32 - 0.5 + 1e-3
                && l[1] >= -0.5 - 1e-3
                && l[1] <= h as f32 - 0.5 + 1e-3
        );
    }
    assert!(front.lines.len() >= 9, "a box shows 9 edges: {}", front.lines.len());
}

/// A resumed sequence reads the labels of the frames an earlier run wrote back from their
/// folders: the COCO records built from those files are the ones built from the labels in
/// memory.
#[test]
fn coco_from_a_frame_folder_read_back_equals_coco_from_memory() {
    let scene = scene(OBJECTS);
    let (ft, features) = truth(&scene);
    let dir = tempfile::tempdir().unwrap();
    write_truth(dir.path(), &ft).unwrap();
    let folder = FrameFolder::new(dir.path());
    let ids = folder.truth().unwrap().u32(INSTANCE_ID).unwrap().to_vec();
    let labels = folder.labels().unwrap();
    assert_eq!(labels, ft.labels(), "labels.json reads back to the labels written");
    let mut from_disk = SequenceAnnotations::new(&scene, &features, "objects");
    from_disk.add_labels("frame_000000/", &labels, &ids);
    let mut from_memory = SequenceAnnotations::new(&scene, &features, "objects");
    from_memory.add("frame_000000/", &ft);
    let (a, b) = (from_disk.into_coco(), from_memory.into_coco());
    assert!(!b.annotations.is_empty());
    assert_eq!(a, b);
}

#[test]
fn translating_textured_plane_has_constant_flow_and_an_exact_homography() {
    // A checkerboard quad 4 m in front of a static camera, sliding right and up while turning
    // about its normal: 0.3 m/s and 0.1 m/s, 20 deg/s.
    let text = r#"
[render]
frame_rate = 10.0

[camera]
resolution = [80, 60]
focal_length_mm = 35.0
position = [0.0, 0.0, 0.0]
look_at = [0.0, 0.0, -1.0]

[materials.board]
type = "lambertian"
albedo_texture = { type = "checker", uv_scale = [8.0, 8.0], color_a = [0.1, 0.1, 0.1], color_b = [0.9, 0.9, 0.9] }

[[object]]
type = "quad"
size = [1.6, 1.2]
material = "board"
keyframes = [
    { time_s = 0.0, translate = [0.0, 0.0, -4.0] },
    { time_s = 1.0, translate = [0.3, 0.1, -4.0] },
]

[[object]]
type = "quad"
size = [1.2, 1.2]
material = "board"
keyframes = [
    { time_s = 0.0, translate = [0.0, 0.0, -6.0], rotate_deg = [-20.0, 0.0, 0.0] },
    { time_s = 1.0, translate = [-0.2, 0.1, -5.5], rotate_deg = [-10.0, 15.0, 20.0] },
]

[[light]]
type = "sun"
direction = [0.0, 0.0, -1.0]
illuminance_lux = 1000.0
"#;
    let scene = scene(text);
    let bvh = Bvh::build(&scene.geometry);
    let world = World::new(&scene, &bvh);
    let features = SceneFeatures::new(&scene);
    let cam = &scene.camera;
    let ft = FrameTruth::render(&scene, &world, &features, cam, 0);
    // Sliding plane: flow = f * displacement / Z, the same at every pixel of it (0.1 s: 3 cm, 1 cm).
    let (du, dv) = (cam.fx * 0.03 / 4.0, -cam.fy * 0.01 / 4.0);
    let mut n = 0;
    for (i, p) in ft.truth.pixels.iter().enumerate() {
        if p.instance_id == 1 {
            n += 1;
            assert!(
                (ft.forward.du[i] - du).abs() < 1e-3 && (ft.forward.dv[i] - dv).abs() < 1e-3,
                "pixel {i}: ({}, {}) vs ({du}, {dv})",
                ft.forward.du[i],
                ft.forward.dv[i]
            );
        }
    }
    assert!(n > 200);
    // Homographies: the texture's corners (every 1/8 of the uv square) found in frame 0 by
    // projection map to their projections in frame 1.
    let (t0, t1) = (0.0, 0.1);
    for (idx, size) in [(0usize, Vec2::new(1.6, 1.2)), (1, Vec2::new(1.2, 1.2))] {
        let h = ft.objects[idx].homography_to_next.expect("a quad is planar");
        let motion = scene.instances[idx].motion.as_ref().unwrap();
        let mut worst = 0.0f64;
        for i in 0..=8 {
            for j in 0..=8 {
                let local = Vec3::new((i as f32 / 8.0 - 0.5) * size.x, (j as f32 / 8.0 - 0.5) * size.y, 0.0);
                let p0 = cam.project_at(motion.transform(t0).point(local), t0).unwrap();
                let p1 = cam.project_at(motion.transform(t1).point(local), t1).unwrap();
                let mapped = h.apply(DVec2::new(p0.x as f64, p0.y as f64)).unwrap();
                worst = worst.max((mapped - DVec2::new(p1.x as f64, p1.y as f64)).length());
            }
        }
        assert!(worst < 0.01, "object {idx}: homography error {worst:.5} px");
    }
    // The rotating plane's homography is not a translation.
    let h = ft.objects[1].homography_to_next.unwrap();
    assert!((h.0[0][0] - 1.0).abs() > 1e-3 || h.0[0][1].abs() > 1e-3);
}
