//! Boxes and COCO keypoint categories against closed forms: the amodal box of a ball is the
//! extent of its projected mesh (not widened), which the ball's silhouette bounds analytically,
//! and the visible box is the extent of its mask's pixel squares; COCO categories with
//! different keypoint counts carry their own keypoint names, skeleton and OKS sigmas, so a
//! keypoint evaluation can run per category.

use camsim::frame::annotations::SequenceAnnotations;
use camsim::frame::coco::{KPT_OKS_SIGMA, read_coco};
use common::scenes::{load as scene, truth};
use glam::DVec3;

mod common;

/// A ball of radius 0.5 m, 5 m in front of a 160 x 120 camera, on its optical axis.
const BALL: &str = r#"
[render]
spp = 1

[camera]
resolution = [160, 120]
focal_length_mm = 35.0
position = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
type = "sphere"
radius = 0.5
segments = 512
rings = 256
material = "grey"
"#;

#[test]
fn amodal_box_is_the_projected_extent_and_the_visible_box_covers_pixel_squares() {
    let scene = scene(BALL);
    let (ft, _) = truth(&scene);
    let ball = &ft.objects[0];
    let a = ball.bbox_amodal.unwrap();
    let b = ball.bbox_visible.unwrap();
    assert!(!ball.truncated);

    // Oracle 1: the mesh's vertices projected here in f64 through K and the OpenCV R | t.
    let cam = &scene.camera;
    let (fx, fy, cx, cy) = (cam.fx as f64, cam.fy as f64, cam.cx as f64, cam.cy as f64);
    let (r, t) = cam.extrinsics();
    let (r, t) = (r.as_dmat3(), t.as_dvec3());
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in &scene.geometry.positions {
        let q = r * p.as_dvec3() + t;
        let uv = DVec3::new(fx * q.x / q.z + cx, fy * q.y / q.z + cy, 0.0);
        lo = lo.min(uv);
        hi = hi.max(uv);
    }
    let want = [lo.x, lo.y, hi.x, hi.y];
    // f32 projection of points ~5 m away: rounding well under 1e-3 px. The old box was this
    // extent widened by 0.5 px on every side.
    for s in 0..4 {
        assert!(
            (a[s] as f64 - want[s]).abs() < 1e-3,
            "side {s}: box {a:?}, vertex extent {want:?}"
        );
    }

    // Oracle 2: the silhouette of a ball of radius r at distance D on the axis is a circle
    // of radius fx r / sqrt(D^2 - r^2) around the principal point. The vertices lie on the
    // ball, so their extent is within it, short by at most the step of the equator ring:
    // u(phi) = fx r sin(phi) / (D - r cos(phi)) peaks at cos(phi*) = r / D, and the nearest
    // vertex is within half a step (pi / 512) of phi*.
    let (rad, dist) = (0.5f64, 5.0f64);
    let radius_px = fx * rad / (dist * dist - rad * rad).sqrt();
    let u = |phi: f64| fx * rad * phi.sin() / (dist - rad * phi.cos());
    let phi_star = (rad / dist).acos();
    let short_by = radius_px - u(phi_star + std::f64::consts::PI / 512.0);
    assert!(short_by > 0.0 && short_by < 1e-3, "{short_by}");
    let analytic = [cx - radius_px, cx + radius_px];
    for (got, w) in [(a[0] as f64, analytic[0]), (a[2] as f64, analytic[1])] {
        assert!(
            (got - w).abs() <= short_by + 1e-3,
            "amodal x {got} vs silhouette {w} (radius {radius_px} px)"
        );
    }

    // The visible box is the extent of the mask's pixel squares: its outermost pixel
    // centres are the outermost centres inside the silhouette, within the amodal box.
    let (w, h) = (ft.truth.width as usize, ft.truth.height as usize);
    let cols: Vec<usize> = (0..w * h)
        .filter(|&i| ft.truth.pixels[i].instance_id == 1)
        .map(|i| i % w)
        .collect();
    let (c0, c1) = (*cols.iter().min().unwrap(), *cols.iter().max().unwrap());
    assert_eq!((b[0], b[2]), (c0 as f32 - 0.5, c1 as f32 + 0.5));
    assert!(b[0] + 0.5 >= a[0] && b[1] + 0.5 >= a[1] && b[2] - 0.5 <= a[2] && b[3] - 0.5 <= a[3]);
    // ... and the next column out has its centre outside the silhouette.
    assert!((c0 as f64 - 1.0) < a[0] as f64 && (c1 as f64 + 1.0) > a[2] as f64);
}

/// A box (8 corners), a quad (4), a ball (none) and a second box with one extra keypoint.
const CATEGORIES: &str = r#"
[render]
spp = 1

[camera]
resolution = [96, 64]
focal_length_mm = 24.0
position = [0.0, 1.5, 5.0]
look_at = [0.0, 0.3, 0.0]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
class = "crate"
type = "box"
size = [0.6, 0.6, 0.6]
translate = [-1.0, 0.3, 0.0]
rotate_deg = [0.0, 30.0, 0.0]
material = "grey"

[[object]]
class = "crate"
type = "box"
size = [0.5, 0.5, 0.5]
translate = [1.0, 0.25, 0.0]
keypoints = [[0.0, 0.25, 0.0]]
material = "grey"

[[object]]
class = "tile"
type = "quad"
size = [0.8, 0.8]
translate = [0.0, 0.5, -1.0]
material = "grey"

[[object]]
class = "ball"
type = "sphere"
radius = 0.3
translate = [0.0, 0.3, 0.8]
material = "grey"
"#;

#[test]
fn coco_categories_carry_their_own_keypoints_skeleton_and_sigmas() {
    let scene = scene(CATEGORIES);
    let (ft, features) = truth(&scene);
    let dir = tempfile::tempdir().unwrap();
    let mut annotations = SequenceAnnotations::new(&scene, &features, "categories");
    annotations.add("", &ft);
    let coco = read_coco(&annotations.write(dir.path()).unwrap()).unwrap();
    let cat = |name: &str| coco.categories.iter().find(|c| c.name == name).unwrap();
    // Keypoint counts: crate 8 corners + 1 listed (the most of its instances), tile 4, ball 0.
    for (name, n) in [("crate", 9), ("tile", 4), ("ball", 0)] {
        let c = cat(name);
        assert_eq!(c.keypoints.len(), n, "{name}");
        assert_eq!(c.camsim_kpt_oks_sigmas, vec![KPT_OKS_SIGMA; n], "{name}");
        for a in coco.annotations.iter().filter(|a| a.category_id == c.id) {
            assert_eq!(a.keypoints.len(), 3 * n, "{name}: annotation {}", a.id);
        }
        assert!(
            c.skeleton.iter().flatten().all(|&k| k >= 1 && k as usize <= n),
            "{name}: {:?}",
            c.skeleton
        );
    }
    // The skeletons are the meshes' edges between corners: a cube's 12 edges, every corner
    // on three, the listed keypoint on none; a square's 4 edges, a cycle; none for a ball.
    let degree = |sk: &[[u32; 2]], n: u32| -> Vec<usize> {
        (1..=n).map(|k| sk.iter().filter(|e| e.contains(&k)).count()).collect()
    };
    let crate_sk = &cat("crate").skeleton;
    assert_eq!(crate_sk.len(), 12, "{crate_sk:?}");
    assert_eq!(degree(crate_sk, 9), [3, 3, 3, 3, 3, 3, 3, 3, 0]);
    let tile_sk = &cat("tile").skeleton;
    assert_eq!(tile_sk.len(), 4, "{tile_sk:?}");
    assert_eq!(degree(tile_sk, 4), [2, 2, 2, 2]);
    assert!(cat("ball").skeleton.is_empty());
    // The skeleton is that of the crate with the most keypoints (the second): every bone
    // joins two of its corners one cube edge (0.5 m) apart.
    let second = &ft.objects[1];
    assert_eq!(second.keypoints.len(), 9);
    for &[i, j] in crate_sk {
        let (p, q) = (
            second.keypoints[i as usize - 1].position,
            second.keypoints[j as usize - 1].position,
        );
        let d = glam::Vec3::from(p).distance(glam::Vec3::from(q));
        assert!((d - 0.5).abs() < 1e-5, "bone {i}-{j}: {d} m");
    }
}
