//! A frame's ground truth in memory ([`FrameTruth`]) and as the frame folder stores it: the
//! channels of `truth.exr` ([`truth_layers`]) and the record of `labels.json`
//! ([`FrameLabels`]). The writer and reader are in [`super::bundle`].

use super::names::*;
use crate::camera::Camera;
use crate::image::layers::Layers;
use crate::integrator::truth::{MotionField, PixelTruth, Truth, TruthOptions};
use crate::integrator::world::World;
use crate::math::Vec3;
use crate::scene::Scene;
use crate::truth::edges::{BoundaryMaps, BoundaryOptions, boundary_maps};
use crate::truth::labels::{ObjectTruth, SceneFeatures, frame_labels};

/// The ground truth of one frame of a sequence: the truth pass at `t_k`, and the motion
/// fields to `t_{k+1}` (forward) and `t_{k-1}` (backward). At the ends of a sequence these
/// refer to the times one frame beyond it, where every pose is held (keyframes clamp), so
/// every frame has both fields.
pub struct FrameTruth {
    /// Frame index.
    pub k: u32,
    /// The truth pass at `t_k`.
    pub truth: Truth,
    /// Motion field to `t_{k+1}`.
    pub forward: MotionField,
    /// Motion field to `t_{k-1}`.
    pub backward: MotionField,
    /// Per-object labels (boxes, keypoints, lines, homographies).
    pub objects: Vec<ObjectTruth>,
    /// Boundary maps for edge detectors.
    pub boundaries: BoundaryMaps,
}

impl FrameTruth {
    /// Runs the truth pass for frame `k` through `camera`; `world` and `features` are the
    /// scene's, built once for all its frames.
    pub fn render(scene: &Scene, world: &World, features: &SceneFeatures, camera: &Camera, k: u32) -> Self {
        let t = |k: i64| k as f64 / scene.render.frame_rate;
        let truth = Truth::render(scene, world, camera, t(k as i64), &TruthOptions::default());
        let forward = truth.motion_to(scene, world, camera, t(k as i64 + 1));
        let backward = truth.motion_to(scene, world, camera, t(k as i64 - 1));
        let objects = frame_labels(scene, world, camera, features, &truth, t(k as i64 + 1), t(k as i64 - 1));
        let albedo: Vec<Vec3> = truth.pixels.iter().map(|p| p.albedo).collect();
        let normal: Vec<Vec3> = truth.pixels.iter().map(|p| p.normal).collect();
        let boundaries = boundary_maps(
            &truth.depth_z(),
            &normal,
            &truth.instance_id(),
            &albedo,
            truth.width,
            truth.height,
            &BoundaryOptions::default(),
        );
        Self {
            k,
            truth,
            forward,
            backward,
            objects,
            boundaries,
        }
    }

    /// The record of `labels.json`.
    pub fn labels(&self) -> FrameLabels {
        FrameLabels {
            frame: self.k,
            image_size: [self.truth.width, self.truth.height],
            objects: self.objects.clone(),
            time_s: self.truth.time_s,
        }
    }
}

/// `labels.json`: the per-object labels of one frame. Written with its keys (and those of
/// every object) sorted by name, indented (`serde_json::to_string_pretty` of a JSON value).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrameLabels {
    /// Frame index `k` in its sequence.
    pub frame: u32,
    /// `[width, height]`, pixels.
    pub image_size: [u32; 2],
    /// Every object of the scene: boxes, keypoints, line segments, plane homographies.
    pub objects: Vec<ObjectTruth>,
    /// Frame time `t_k`, seconds from the sequence start.
    pub time_s: f64,
}

/// The channels of `truth.exr` (names in [`super::names`]). f32: `depth_z`, `range` (metres,
/// `+inf` for the background), `position.X/Y/Z` (world, metres), `normal.X/Y/Z` (world),
/// `normal_camera.X/Y/Z` (OpenCV camera frame), `albedo.R/G/B`, `coverage`, `flow_fwd.U/V`,
/// `flow_bwd.U/V` (pixels), `scene_flow.X/Y/Z` (world metres to `t_{k+1}`). u32:
/// `instance_id`, `class_id`, `material_id`, `occlusion_fwd`, `occlusion_bwd` (bit 1 occluded,
/// bit 2 out of view), `boundary.depth/normal/instance/albedo/any` (0/1, see
/// [`crate::truth::edges`]).
pub fn truth_layers(ft: &FrameTruth) -> Layers {
    let t = &ft.truth;
    let mut l = Layers::new(t.width, t.height);
    let f = |g: &dyn Fn(&PixelTruth) -> f32| t.pixels.iter().map(g).collect::<Vec<f32>>();
    l.push_f32(DEPTH_Z, f(&|p| p.depth_z));
    l.push_f32(RANGE, f(&|p| p.range));
    for c in 0..3 {
        l.push_f32(POSITION[c], f(&|p| p.position[c]));
        l.push_f32(NORMAL[c], f(&|p| p.normal[c]));
        l.push_f32(NORMAL_CAMERA[c], t.normal_camera.iter().map(|n| n[c]).collect());
        l.push_f32(SCENE_FLOW[c], ft.forward.scene_flow.iter().map(|s| s[c]).collect());
    }
    for (c, name) in ALBEDO.iter().enumerate() {
        l.push_f32(*name, f(&|p| p.albedo[c]));
    }
    l.push_f32(COVERAGE, t.coverage.clone());
    for (names, field) in [(FLOW_FWD, &ft.forward), (FLOW_BWD, &ft.backward)] {
        l.push_f32(names[0], field.du.clone());
        l.push_f32(names[1], field.dv.clone());
    }
    l.push_u32(OCCLUSION_FWD, ft.forward.occlusion.clone());
    l.push_u32(OCCLUSION_BWD, ft.backward.occlusion.clone());
    l.push_u32(INSTANCE_ID, t.pixels.iter().map(|p| p.instance_id).collect());
    l.push_u32(CLASS_ID, t.pixels.iter().map(|p| p.class_id).collect());
    l.push_u32(MATERIAL_ID, t.pixels.iter().map(|p| p.material_id).collect());
    let b = &ft.boundaries;
    for (name, layer) in BOUNDARY
        .iter()
        .zip([&b.depth, &b.normal, &b.instance, &b.albedo, &b.any])
    {
        l.push_u32(*name, layer.iter().map(|&v| v as u32).collect());
    }
    l
}
