//! Per-object labels of a frame: visible and amodal boxes, visible fraction, keypoints with
//! visibility, visible line segments and the homography of a planar object's plane to the
//! neighbouring frames.
//!
//! Coordinates are camsim's continuous pixel coordinates (the centre of the top-left pixel at
//! (0, 0), so pixel `(u, v)` is the square `[u - 0.5, u + 0.5] x [v - 0.5, v + 0.5]`). A box is
//! `[x_min, y_min, x_max, y_max]` in them, and both boxes are extents of a set of points:
//! - the **visible box** is the extent of the visible mask's pixel *squares*: a mask whose
//!   columns run from `u0` to `u1` gives `[u0 - 0.5, .., u1 + 0.5, ..]`, so its width is the
//!   column count (the COCO writer converts to COCO's corner-origin `[x, y, w, h]`);
//! - the **amodal box** is the exact extent of the whole projected mesh (its vertices and
//!   near-plane crossings, occluded parts included), not widened, clipped to the image
//!   `[-0.5, W - 0.5] x [-0.5, H - 0.5]` (with lens distortion, curved projected edges may
//!   bulge past it by a fraction of a pixel); `truncated` says whether the mesh reaches past
//!   the image border. A mask pixel counts when the object covers its centre, so the visible
//!   box can stick out of the amodal box by up to 0.5 px on a side, and the centres of its
//!   outermost pixels lie within the amodal box.
//!
//! With a rolling shutter and truth per row ([`Camera::truth_per_row`]), every label is taken
//! at the exposure time of the row it lands on: a keypoint (or a vertex, for the amodal box,
//! or a line sample) is projected at `t_k + camera.row_time_offset_s(v)` with `v` its own row,
//! found by fixed-point iteration; planar homographies are then not given (a rolling-shutter
//! image of a moving plane is not a homography of it).
//!
//! Keypoints are the mesh's corners ([`features`](super::features): box and polygon
//! corners) plus the points the scene file lists, in that order. A keypoint is *visible* when it projects into the
//! image and a ray from the centre of projection reaches it with nothing in between (a
//! relative 1e-4 short of the point, for the point's own surface).

use crate::camera::Camera;
use crate::geometry::Homography;
use crate::integrator::truth::{Truth, occluded_from_camera};
use crate::integrator::world::World;
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;
use crate::truth::features::{FeatureOptions, mesh_features};
use crate::truth::homography::{AffineMotion, PinholeView, fit_plane, plane_homography_map};
use crate::truth::lines::visible_segments;
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// What the meshes give once per scene: per instance, in the space its triangles are stored
/// in (world, or object space for a moving instance).
#[derive(Clone, Debug)]
pub struct SceneFeatures {
    /// Per instance: keypoints (mesh corners, then the scene file's).
    pub keypoints: Vec<Vec<Vec3>>,
    /// Per instance: sharp and boundary edges.
    pub edges: Vec<Vec<[Vec3; 2]>>,
    /// Per instance: its plane `n . x = d` when all its triangles lie in one (within 1e-6 of
    /// its size).
    pub plane: Vec<Option<(DVec3, f64)>>,
    /// Per instance: its skeleton, the feature edges that join two of its keypoints, as pairs
    /// of 1-based keypoint indices (COCO's `skeleton`), sorted.
    pub skeleton: Vec<Vec<[u32; 2]>>,
}

impl SceneFeatures {
    /// Finds the corners, feature edges and planes of every instance of `scene`.
    pub fn new(scene: &Scene) -> Self {
        let g = &scene.geometry;
        let (mut keypoints, mut edges, mut plane, mut skeleton) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for inst in &scene.instances {
            let tris: Vec<[u32; 3]> = g.triangles[inst.triangles.start as usize..inst.triangles.end as usize]
                .iter()
                .map(|t| t.vertices)
                .collect();
            let f = mesh_features(&g.positions, &tris, &FeatureOptions::default());
            let mut kp = f.corners;
            kp.extend_from_slice(&inst.keypoints);
            // Feature edges end bit-exactly on the corners they join (features.rs).
            let index = |p: Vec3| kp.iter().position(|&q| q == p).map(|i| i as u32 + 1);
            let mut bones: Vec<[u32; 2]> = f
                .edges
                .iter()
                .filter_map(|e| Some([index(e[0])?, index(e[1])?]))
                .filter(|[a, b]| a != b)
                .map(|[a, b]| [a.min(b), a.max(b)])
                .collect();
            bones.sort_unstable();
            bones.dedup();
            skeleton.push(bones);
            keypoints.push(kp);
            edges.push(f.edges);
            let pts: Vec<Vec3> = tris.iter().flatten().map(|&v| g.positions[v as usize]).collect();
            let (lo, hi) = pts
                .iter()
                .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), p| (l.min(*p), h.max(*p)));
            let size = (hi - lo).length() as f64;
            plane.push(
                fit_plane(&pts)
                    .filter(|&(_, _, res)| res <= 1e-6 * size.max(1e-9))
                    .map(|(n, d, _)| (n, d)),
            );
        }
        Self {
            keypoints,
            edges,
            plane,
            skeleton,
        }
    }
}

/// A keypoint of one frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Keypoint {
    /// World position at the frame time, metres.
    pub position: [f32; 3],
    /// Pixel coordinates (`None` behind the camera).
    pub pixel: Option<[f32; 2]>,
    /// Planar depth, metres (negative behind the camera).
    pub depth_z: f32,
    /// Inside the image `[-0.5, W - 0.5] x [-0.5, H - 0.5]`.
    pub in_view: bool,
    /// In view and not occluded.
    pub visible: bool,
}

/// The labels of one object in one frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectTruth {
    /// Instance id.
    pub instance_id: u32,
    /// Class id.
    pub class_id: u32,
    /// Object name from the scene file.
    pub name: String,
    /// Class name.
    pub class: String,
    /// Pixels whose centre sees the object.
    pub visible_px: u64,
    /// Pixels whose chief ray meets the object anywhere (visible or hidden).
    pub amodal_px: u64,
    /// `visible_px / amodal_px` (0 when the object is out of view).
    pub visible_fraction: f64,
    /// Box of the visible mask: the extent of its pixel squares, `[x_min, y_min, x_max,
    /// y_max]` in pixels (a mask from column `u0` to `u1` spans `u0 - 0.5 ..= u1 + 0.5`).
    pub bbox_visible: Option<[f32; 4]>,
    /// Box of the whole projected mesh (occluded parts included): its exact extent, not
    /// widened, `[x_min, y_min, x_max, y_max]` in pixels, clipped to the image
    /// `[-0.5, W - 0.5] x [-0.5, H - 0.5]` like KITTI's boxes of truncated objects.
    pub bbox_amodal: Option<[f32; 4]>,
    /// The projected mesh reaches past the image border (KITTI's "truncated").
    pub truncated: bool,
    /// Keypoints: mesh corners, then the scene file's.
    pub keypoints: Vec<Keypoint>,
    /// Visible parts of the sharp edges, `[[u0, v0], [u1, v1]]` pixels.
    pub lines: Vec<[[f32; 2]; 2]>,
    /// For a planar object: the homography taking its pixels in this frame to the next
    /// frame's (written row-major, `H[2][2] = 1`); valid without lens distortion.
    pub homography_to_next: Option<Homography>,
    /// The same to the previous frame.
    pub homography_to_prev: Option<Homography>,
}

/// Object-to-world transform of instance `i` at `time_s` (identity when static).
fn object_transform(scene: &Scene, i: usize, time_s: f64) -> crate::math::Transform {
    match &scene.instances[i].motion {
        Some(m) => m.transform(time_s),
        None => crate::math::Transform::new(crate::math::Mat4::IDENTITY),
    }
}

/// The pinhole view of `camera` at `time_s`, f64.
fn view_at(camera: &Camera, time_s: f64) -> PinholeView {
    let (r, t) = camera.extrinsics_at(time_s);
    let k = DMat3::from_cols(
        DVec3::new(camera.fx as f64, 0.0, 0.0),
        DVec3::new(0.0, camera.fy as f64, 0.0),
        DVec3::new(camera.cx as f64, camera.cy as f64, 1.0),
    );
    PinholeView::from_extrinsics(k, r.as_dmat3(), t.as_dvec3())
}

/// True when nothing lies between the camera centre at `time_s` and the world point `p`
/// (the truth pass's occlusion test, [`occluded_from_camera`]).
pub fn point_visible(world: &World, camera: &Camera, p: Vec3, time_s: f64) -> bool {
    occluded_from_camera(world, camera, p, time_s) == Some(false)
}

/// The homography of instance `i`'s plane from `ta` to `tb`, if the instance is planar.
fn homography(
    scene: &Scene,
    features: &SceneFeatures,
    camera: &Camera,
    i: usize,
    ta: f64,
    tb: f64,
) -> Option<Homography> {
    let (n_obj, d_obj) = features.plane[i]?;
    let (ma, mb) = (object_transform(scene, i, ta), object_transform(scene, i, tb));
    let (ma, mb) = (ma.matrix.as_dmat4(), mb.matrix.as_dmat4());
    let la = DMat3::from_mat4(ma);
    // The plane at ta in world coordinates: normals go by the inverse transpose.
    let n = (la.inverse().transpose() * n_obj).normalize();
    let d = n.dot(ma.transform_point3(n_obj * d_obj));
    let motion = AffineMotion::between(la, ma.w_axis.truncate(), DMat3::from_mat4(mb), mb.w_axis.truncate())?;
    Some(plane_homography_map(
        &view_at(camera, ta),
        &view_at(camera, tb),
        n,
        d,
        &motion,
    ))
}

/// Where the point `local` of instance `i` (in the space its triangles are stored in) appears
/// in the image of frame time `time_s`: `(pixel, world point, time)`. With truth per row the
/// time is that of the row the point lands on, `time_s + camera.row_time_offset_s(v)`, by
/// fixed-point iteration from the centre row, whose offset is 0 ([`Camera::at_own_row_time`]);
/// else `time_s`.
fn project_local(scene: &Scene, camera: &Camera, i: usize, local: Vec3, time_s: f64) -> (Option<Vec2>, Vec3, f64) {
    let centre_row = (camera.height as f64 - 1.0) * 0.5;
    camera.at_own_row_time(time_s, centre_row, |t| {
        let p = object_transform(scene, i, t).point(local);
        let pixel = camera.project_at(p, t);
        ((pixel, p, t), pixel.map(|q| q.y as f64))
    })
}

/// Extent of the instance's projected triangles at `time_s` (with truth per row, each vertex
/// at its row's time), continuous pixel coordinates, not widened, clipped at a near plane 1 mm
/// in front of the camera.
fn amodal_box(scene: &Scene, camera: &Camera, i: usize, time_s: f64) -> Option<[f32; 4]> {
    let inst = &scene.instances[i];
    let m = object_transform(scene, i, time_s);
    let (c, rot) = camera.pose_at(time_s);
    let to_cam = rot.transpose();
    let near = 1e-3;
    let (mut lo, mut hi) = (Vec2::INFINITY, Vec2::NEG_INFINITY);
    let mut add = |q: Option<Vec2>| {
        if let Some(q) = q {
            lo = lo.min(q);
            hi = hi.max(q);
        }
    };
    let at_frame_time = |p_cam: Vec3| camera.project_at(c + rot * p_cam, time_s);
    for t in inst.triangles.clone() {
        let local = scene.geometry.triangle_positions(t as usize);
        let p = local.map(|p| to_cam * (m.point(p) - c));
        for j in 0..3 {
            let (a, b) = (p[j], p[(j + 1) % 3]);
            if a.z >= near {
                if camera.truth_per_row {
                    // The vertex where the rolling image shows it (in front of the camera then
                    // too: `project_at` gives `None` behind it).
                    add(project_local(scene, camera, i, local[j], time_s).0);
                } else {
                    add(at_frame_time(a));
                }
            }
            if (a.z - near) * (b.z - near) < 0.0 {
                add(at_frame_time(a + (b - a) * ((near - a.z) / (b.z - a.z))));
            }
        }
    }
    (lo.x <= hi.x).then_some([lo.x, lo.y, hi.x, hi.y])
}

/// The labels of every object in `truth` (the truth pass of `camera` at `truth.time_s`), with
/// homographies to `time_next_s` and `time_prev_s`.
pub fn frame_labels(
    scene: &Scene,
    world: &World,
    camera: &Camera,
    features: &SceneFeatures,
    truth: &Truth,
    time_next_s: f64,
    time_prev_s: f64,
) -> Vec<ObjectTruth> {
    let t = truth.time_s;
    let (w, h) = (truth.width, truth.height);
    let n = scene.instances.len();
    // Visible masks: pixel counts and extents in one pass.
    let mut count = vec![0u64; n];
    let mut ext = vec![(u32::MAX, u32::MAX, 0u32, 0u32); n];
    for (idx, p) in truth.pixels.iter().enumerate() {
        if p.instance_id == 0 {
            continue;
        }
        let i = (p.instance_id - 1) as usize;
        let (x, y) = (idx as u32 % w, idx as u32 / w);
        count[i] += 1;
        let e = &mut ext[i];
        *e = (e.0.min(x), e.1.min(y), e.2.max(x), e.3.max(y));
    }
    let in_view = |q: Vec2| camera.in_image(q);
    let per_row = camera.truth_per_row;
    (0..n)
        .map(|i| {
            let inst = &scene.instances[i];
            let m = object_transform(scene, i, t);
            let keypoints = features.keypoints[i]
                .iter()
                .map(|&local| {
                    // At the frame time, or at the time of the row the point lands on.
                    let (pixel, p, tp) = project_local(scene, camera, i, local, t);
                    let (c, rot) = camera.pose_at(tp);
                    let depth_z = rot.z_axis.dot(p - c);
                    let in_view = pixel.is_some_and(in_view);
                    Keypoint {
                        position: p.to_array(),
                        pixel: pixel.map(|q| q.to_array()),
                        depth_z,
                        in_view,
                        visible: in_view && point_visible(world, camera, p, tp),
                    }
                })
                .collect();
            let lines = features.edges[i]
                .iter()
                .flat_map(|e| {
                    if per_row {
                        // Sampled along the edge in the instance's own space, each sample
                        // projected and ray-tested at the time of its row.
                        visible_segments(
                            *e,
                            |l| project_local(scene, camera, i, l, t).0,
                            |l| {
                                let (_, p, tp) = project_local(scene, camera, i, l, t);
                                point_visible(world, camera, p, tp)
                            },
                            w,
                            h,
                            1.0,
                        )
                    } else {
                        visible_segments(
                            [m.point(e[0]), m.point(e[1])],
                            |p| camera.project_at(p, t),
                            |p| point_visible(world, camera, p, t),
                            w,
                            h,
                            1.0,
                        )
                    }
                })
                .map(|[a, b]| [a.to_array(), b.to_array()])
                .collect();
            let e = ext[i];
            let image = [-0.5, -0.5, w as f32 - 0.5, h as f32 - 0.5];
            let unclipped = amodal_box(scene, camera, i, t);
            let truncated =
                unclipped.is_some_and(|b| b[0] < image[0] || b[1] < image[1] || b[2] > image[2] || b[3] > image[3]);
            let bbox_amodal = unclipped
                .map(|b| {
                    [
                        b[0].max(image[0]),
                        b[1].max(image[1]),
                        b[2].min(image[2]),
                        b[3].min(image[3]),
                    ]
                })
                .filter(|b| b[0] < b[2] && b[1] < b[3]);
            let amodal_px = truth.amodal_px[i].max(count[i]);
            ObjectTruth {
                instance_id: inst.instance_id,
                class_id: inst.class_id,
                name: inst.name.clone(),
                class: inst.class.clone(),
                visible_px: count[i],
                amodal_px,
                visible_fraction: if amodal_px > 0 {
                    count[i] as f64 / amodal_px as f64
                } else {
                    0.0
                },
                bbox_visible: (count[i] > 0).then_some([
                    e.0 as f32 - 0.5,
                    e.1 as f32 - 0.5,
                    e.2 as f32 + 0.5,
                    e.3 as f32 + 0.5,
                ]),
                bbox_amodal,
                truncated,
                keypoints,
                lines,
                homography_to_next: homography(scene, features, camera, i, t, time_next_s).filter(|_| !per_row),
                homography_to_prev: homography(scene, features, camera, i, t, time_prev_s).filter(|_| !per_row),
            }
        })
        .collect()
}
