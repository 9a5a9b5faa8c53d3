//! The classical detectors on rendered scenes with known answers: Canny against the boundary
//! truth, Harris against the projected box corners, the LoG against rendered discs, SIFT
//! matches giving the truth homography of a plane under rotation and scale, Hough against
//! the projected edges of a quad, and NCC finding a patch under a brightness change. Each
//! scene is rendered through the whole pipeline (`write_frame`: colour, developed image,
//! truth bundle) and scored through `camsim::eval`, as `camsim eval` scores a dataset.

use std::path::Path;

use camsim::accel::Bvh;
use camsim::eval::EvalOptions;
use camsim::eval::dataset::{EvalDataset, FrameData};
use camsim::frame::names::frame_dir_name;
use camsim::frame::sequence::render_frame_folder;
use camsim::geometry::Homography;
use camsim::metrics::geometry::{corner_error, image_corner_points};

use camsim::scene::{Scene, load_str};
use camsim::vision::blob::{BlobOptions, detect_blobs};
use camsim::vision::harris::{HarrisOptions, detect_keypoints};
use camsim::vision::matching::{MatchOptions, match_descriptors};
use camsim::vision::ransac::{PointMatch, RansacOptions, ransac};
use camsim::vision::sift::{SiftOptions, sift};
use camsim::vision::template::{MatchMethod, TemplateMatchOptions, best_match};

/// Writes `blobs.png` into `dir`: a 512 x 512 texture of 700 random grey discs of radius 3 to
/// 20 texels over a mid-grey ground, full contrast, every level between black and white: the
/// multi-scale structure SIFT needs (value noise is too smooth and low in contrast).
fn write_blob_texture(dir: &Path) {
    let n = 512usize;
    let mut img = vec![128.0f32; n * n];
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f32 / (1u64 << 53) as f32
    };
    for _ in 0..700 {
        let (cx, cy, r, g) = (
            next() * n as f32,
            next() * n as f32,
            3.0 + 17.0 * next(),
            255.0 * next(),
        );
        let (x0, x1) = ((cx - r - 1.0).max(0.0) as usize, ((cx + r + 1.0) as usize).min(n - 1));
        let (y0, y1) = ((cy - r - 1.0).max(0.0) as usize, ((cy + r + 1.0) as usize).min(n - 1));
        for y in y0..=y1 {
            for x in x0..=x1 {
                let d = (x as f32 - cx).hypot(y as f32 - cy);
                let cover = (r + 0.5 - d).clamp(0.0, 1.0);
                img[y * n + x] = img[y * n + x] * (1.0 - cover) + g * cover;
            }
        }
    }
    let rgb: Vec<u8> = img.iter().flat_map(|v| [v.round() as u8; 3]).collect();
    camsim::image::io::write_png_rgb8(&dir.join("blobs.png"), n as u32, n as u32, &rgb).unwrap();
}

fn scene(text: &str, dir: &Path) -> Scene {
    load_str(text, &dir.join("scene.toml"), dir).unwrap_or_else(|e| panic!("{e}"))
}

/// Renders every frame of `text` into `dir` (a dataset `camsim eval` reads); image textures
/// are looked up in `dir`.
fn render(text: &str, dir: &Path) -> EvalDataset {
    write_blob_texture(dir);
    let scene = scene(text, dir);
    let bvh = Bvh::build(&scene.geometry);
    for k in 0..scene.render.frames {
        render_frame_folder(&scene, &bvh, k, &dir.join(frame_dir_name(k)), &|_| {}).unwrap();
    }
    EvalDataset::open(dir).unwrap()
}

fn eval(task: &str, dir: &Path) -> camsim::eval::report::TaskReport {
    let out = dir.join("eval").join(task);
    let options = EvalOptions {
        predictions: None,
        overlays: 1,
        threads: None,
        method: None,
        model: None,
    };
    let task = camsim::eval::find(task).unwrap();
    camsim::eval::run(&*task, dir, &out, &options, &camsim::progress::Silent).unwrap()
}

/// A grey cube and a slab floating in front of a dark sky, lit by a sun from above so that
/// each visible face has its own grey level; no floor, so no shadow edges.
const BOXES: &str = r#"
[render]
spp = 64
max_depth = 2
seed = 3

[camera]
resolution = [240, 180]
focal_length_mm = 35.0
position = [2.2, 1.9, 3.4]
look_at = [0.0, 0.0, 0.0]
shutter_s = 0.001

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
name = "cube"
type = "box"
size = [1.2, 1.2, 1.2]
rotate_deg = [0.0, 10.0, 0.0]
material = "grey"

[[object]]
name = "slab"
type = "box"
size = [0.5, 0.3, 1.0]
translate = [-1.3, -0.45, 0.4]
rotate_deg = [0.0, -15.0, 0.0]
material = "grey"

[[light]]
type = "sun"
direction = [-0.35, -0.85, -0.4]
illuminance_lux = 50000.0

[[light]]
type = "environment"
luminance_nits = 300.0
"#;

#[test]
fn canny_reaches_f_090_against_the_boundary_truth_of_a_clean_render() {
    let dir = tempfile::tempdir().unwrap();
    render(BOXES, dir.path());
    let r = eval("edges", dir.path());
    let f = r.metrics["ods"]["f"].as_f64().unwrap();
    assert!(f >= 0.9, "ODS F = {f}: {:?}", r.table);
}

/// The visible keypoints that are image corners: where two visible truth line segments at
/// least 8 px long meet at an angle between 20 and 135 degrees. A mesh vertex whose visible
/// edges run on almost straight (a box's far corner seen edge-on), or whose edges vanish
/// behind another object within a few pixels, has no corner in the image for any detector.
fn image_corners(data: &FrameData) -> Vec<(f32, f32)> {
    let segments: Vec<[[f32; 2]; 2]> = data.objects.iter().flat_map(|o| o.lines.iter().copied()).collect();
    data.visible_keypoints()
        .into_iter()
        .map(<(f32, f32)>::from)
        .filter(|&(u, v)| {
            let dirs: Vec<(f32, f32)> = segments
                .iter()
                .filter_map(|[p, q]| {
                    let (dp, dq) = ((p[0] - u).hypot(p[1] - v), (q[0] - u).hypot(q[1] - v));
                    let far = if dp < 0.5 {
                        q
                    } else if dq < 0.5 {
                        p
                    } else {
                        return None;
                    };
                    let (dx, dy) = (far[0] - u, far[1] - v);
                    let n = dx.hypot(dy);
                    (n >= 8.0).then(|| (dx / n, dy / n))
                })
                .collect();
            dirs.iter().enumerate().any(|(i, a)| {
                dirs[i + 1..].iter().any(|b| {
                    let angle = (a.0 * b.0 + a.1 * b.1).clamp(-1.0, 1.0).acos().to_degrees();
                    (20.0..=135.0).contains(&angle)
                })
            })
        })
        .collect()
}

#[test]
fn harris_finds_the_projected_box_corners_within_one_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let ds = render(BOXES, dir.path());
    let data = FrameData::load(&ds.frames[0]).unwrap();
    let corners = detect_keypoints(&data.gray, &HarrisOptions::default());
    let truth = image_corners(&data);
    assert!(
        truth.len() >= 8,
        "the cube and the slab show 8 image corners: {}",
        truth.len()
    );
    let mut worst = 0.0f32;
    for t in &truth {
        let d = corners
            .iter()
            .map(|c| (c.position_px.x - t.0).hypot(c.position_px.y - t.1))
            .fold(f32::INFINITY, f32::min);
        worst = worst.max(d);
    }
    assert!(
        worst <= 1.0,
        "worst distance from an image corner to a Harris corner: {worst} px"
    );
}

/// Three emissive discs (spheres seen only by their emission, max depth 1) of different
/// apparent radii on black.
const DISCS: &str = r#"
[render]
spp = 64
max_depth = 1

[camera]
resolution = [240, 120]
focal_length_mm = 35.0
position = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]
shutter_s = 0.01

[materials.black]
type = "lambertian"
albedo = [0.0, 0.0, 0.0]

[[object]]
type = "sphere"
radius = 0.15
translate = [-1.0, 0.0, 0.0]
material = "black"
emission_nits = 400.0

[[object]]
type = "sphere"
radius = 0.25
translate = [-0.3, 0.05, 0.0]
material = "black"
emission_nits = 400.0

[[object]]
type = "sphere"
radius = 0.4
translate = [0.75, -0.05, 0.0]
material = "black"
emission_nits = 400.0
"#;

#[test]
fn log_finds_rendered_discs_at_sigma_r_over_sqrt2() {
    let dir = tempfile::tempdir().unwrap();
    let ds = render(DISCS, dir.path());
    let data = FrameData::load(&ds.frames[0]).unwrap();
    let discs = camsim::eval::points::truth_discs(&data);
    assert_eq!(discs.len(), 3, "three disc-like masks");
    let blobs = detect_blobs(&data.gray, &BlobOptions::default());
    for d in &discs {
        let b = blobs
            .iter()
            .min_by(|a, b| {
                let (pa, pb) = (a.position_px - d.centre_px, b.position_px - d.centre_px);
                pa.x.hypot(pa.y).total_cmp(&pb.x.hypot(pb.y))
            })
            .expect("a blob");
        let want = d.radius_px / std::f32::consts::SQRT_2;
        let off = b.position_px - d.centre_px;
        assert!(
            off.x.hypot(off.y) < 1.0,
            "blob at {} for disc at {}",
            b.position_px,
            d.centre_px
        );
        assert!(
            (b.sigma_px - want).abs() <= 0.1 * want,
            "sigma {} vs r / sqrt 2 = {want} (r = {})",
            b.sigma_px,
            d.radius_px
        );
    }
}

/// A plane textured with random discs (`write_blob_texture`) filling the view; between the two frames the camera rolls by 20
/// degrees and moves in by a quarter of the distance (scale 1.33).
const PLANE: &str = r#"
[render]
spp = 32
max_depth = 2
frame_rate = 1.0
frames = 2

[camera]
resolution = [240, 180]
focal_length_mm = 35.0
shutter_s = 0.0001
keyframes = [
    { time_s = 0.0, position = [0.0, 0.0, 4.0], look_at = [0.0, 0.0, 0.0], up = [0.0, 1.0, 0.0] },
    { time_s = 1.0, position = [0.1, 0.05, 3.0], look_at = [0.1, 0.05, 0.0], up = [0.342, 0.94, 0.0] },
]

[materials.black]
type = "lambertian"
albedo = [0.0, 0.0, 0.0]

[materials.poster]
type = "lambertian"
albedo_texture = { type = "image", path = "blobs.png", srgb = true }

[[object]]
name = "poster"
type = "quad"
size = [6.0, 6.0]
material = "poster"

[[light]]
type = "environment"
luminance_nits = 4000.0
"#;

#[test]
fn sift_matches_give_the_plane_homography_within_one_pixel_under_rotation_and_scale() {
    let dir = tempfile::tempdir().unwrap();
    let ds = render(PLANE, dir.path());
    let a = FrameData::load(&ds.frames[0]).unwrap();
    let b = FrameData::load(&ds.frames[1]).unwrap();
    let truth = a.objects[0].homography_to_next.expect("a plane has a homography");
    let options = SiftOptions::default();
    let (fa, fb) = (sift(&a.gray, &options), sift(&b.gray, &options));
    let da: Vec<&[f32]> = fa.iter().map(|f| &f.descriptor[..]).collect();
    let db: Vec<&[f32]> = fb.iter().map(|f| &f.descriptor[..]).collect();
    let matches = match_descriptors(&da, &db, &MatchOptions::default());
    assert!(matches.len() >= 30, "{} matches", matches.len());
    let data: Vec<PointMatch> = matches
        .iter()
        .map(|m| PointMatch {
            src: fa[m.query].keypoint.position_px.as_dvec2(),
            dst: fb[m.train].keypoint.position_px.as_dvec2(),
        })
        .collect();
    let fit = ransac::<Homography>(
        &data,
        &RansacOptions {
            threshold: 3.0,
            ..Default::default()
        },
    )
    .expect("a homography");
    let corners = image_corner_points(a.width, a.height);
    let error = corner_error(&fit.model, &truth, &corners).expect("finite corners");
    assert!(
        error < 1.0,
        "mean corner error {error} px ({} inliers of {})",
        fit.inlier_count,
        data.len()
    );
}

/// A white quad turned in its plane in front of black: four straight edges.
const QUAD: &str = r#"
[render]
spp = 64
max_depth = 1

[camera]
resolution = [200, 160]
focal_length_mm = 35.0
position = [0.0, 0.0, 4.0]
look_at = [0.0, 0.0, 0.0]
shutter_s = 0.01

[materials.black]
type = "lambertian"
albedo = [0.0, 0.0, 0.0]

[[object]]
name = "panel"
type = "quad"
size = [1.4, 0.9]
rotate_deg = [0.0, 0.0, 17.0]
material = "black"
emission_nits = 300.0
"#;

#[test]
fn hough_recovers_the_rendered_edges_of_a_quad() {
    let dir = tempfile::tempdir().unwrap();
    render(QUAD, dir.path());
    let r = eval("lines", dir.path());
    let (p, rec) = (
        r.metrics["precision"].as_f64().unwrap(),
        r.metrics["recall"].as_f64().unwrap(),
    );
    assert_eq!(r.metrics["truth_lines"].as_u64(), Some(4), "{:?}", r.table);
    assert!(p == 1.0 && rec == 1.0, "precision {p}, recall {rec}: {:?}", r.table);
}

/// The textured plane seen by a camera panning sideways: the plane moves by a pure
/// translation in the image, what a translation-only template matcher models.
fn panning_plane() -> String {
    PLANE.replace(
        "{ time_s = 1.0, position = [0.1, 0.05, 3.0], look_at = [0.1, 0.05, 0.0], up = [0.342, 0.94, 0.0] }",
        "{ time_s = 1.0, position = [0.23, -0.11, 4.0], look_at = [0.23, -0.11, 0.0], up = [0.0, 1.0, 0.0] }",
    )
}

#[test]
fn ncc_finds_patches_under_a_brightness_change() {
    let dir = tempfile::tempdir().unwrap();
    let ds = render(&panning_plane(), dir.path());
    let a = FrameData::load(&ds.frames[0]).unwrap();
    let b = FrameData::load(&ds.frames[1]).unwrap();
    // Frame b under an affine brightness change: half the gain and an offset, as a change of
    // exposure and black level would give.
    let dim = b.gray.map(|v| 0.5 * v + 0.3);
    let ncc = TemplateMatchOptions {
        method: MatchMethod::ZeroMeanNormalisedCorrelation,
        ..Default::default()
    };
    let ssd = TemplateMatchOptions {
        method: MatchMethod::SumSquaredDifference,
        ..Default::default()
    };
    let (mut n, mut ssd_hits) = (0, 0);
    for (x, y) in [
        (40i64, 40i64),
        (120, 40),
        (200, 40),
        (40, 90),
        (120, 90),
        (200, 90),
        (40, 140),
        (120, 140),
        (200, 140),
    ] {
        let (tx, ty) = a
            .forward_map(glam::vec2(x as f32, y as f32))
            .expect("the plane stays in view")
            .into();
        let patch = camsim::vision::gray::GrayImage::from_fn(31, 31, |i, j| {
            a.gray.get((x - 15 + i as i64) as usize, (y - 15 + j as i64) as usize)
        });
        let m = best_match(&dim, &patch, &ncc).expect("a match");
        let e = (m.x_px - tx).hypot(m.y_px - ty);
        // The plane moves by about (-13.4, 6.4) px: a sub-pixel truth, found by the parabolic peak.
        assert!(
            e <= 0.5,
            "patch at ({x}, {y}): NCC found ({}, {}), truth ({tx}, {ty}), error {e} px",
            m.x_px,
            m.y_px
        );
        let s = best_match(&dim, &patch, &ssd).expect("a match");
        ssd_hits += usize::from((s.x_px - tx).hypot(s.y_px - ty) <= 0.5);
        n += 1;
    }
    assert!(
        ssd_hits < n,
        "SSD is not invariant to the brightness change, yet found all {n}"
    );
}
