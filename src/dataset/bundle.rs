//! The frame bundle: one folder per frame with the colour render and its ground truth,
//! written under a temporary name and renamed into place, so a folder that exists is whole.

use crate::accel::Bvh;
use crate::camera::Camera;
use crate::dataset::coco::{
    CocoCategory, CocoFile, CocoImage, CocoInfo, ObjectLabels, annotations_for_frame, pad_keypoints_to_categories,
    write_coco,
};
use crate::error::{Error, Result};
use crate::image::layers::{Layers, write_layers_exr};
use crate::image::{flo, kitti};
use crate::integrator::truth::{MotionField, OUT_OF_VIEW, Truth, TruthOptions};
use crate::integrator::world::World;
use crate::math::Vec3;
use crate::scene::Scene;
use crate::truth::edges::{BoundaryMaps, BoundaryOptions, boundary_maps};
use crate::truth::labels::{ObjectTruth, SceneFeatures, frame_labels};
use std::path::{Path, PathBuf};

/// Renders frame `k` of `scene` and writes its bundle to `frame_dir` (which must not exist
/// yet): everything goes to a temporary sibling folder first, renamed when complete.
/// `progress` receives finished pixels of the colour render.
///
/// The bundle: the colour render's files (`image.png`, `radiance.exr`, `irradiance.exr`,
/// `camera.json`, and `raw.png` / `expected.exr` for a real sensor), `truth.exr` (every
/// ground-truth channel, see [`truth_layers`]), `flow_fwd.flo` / `flow_bwd.flo` (Middlebury)
/// and `flow_fwd_kitti.png` / `flow_bwd_kitti.png` (KITTI) to frames `k + 1` and `k - 1`,
/// `depth_mm.png` and `instance.png` (16-bit), and `labels.json` (per-object boxes,
/// keypoints, line segments and plane homographies).
pub fn write_frame(scene: &Scene, bvh: &Bvh, k: u32, frame_dir: &Path, progress: &(dyn Fn(u64) + Sync)) -> Result<()> {
    let tmp = temp_dir_for(frame_dir);
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    let frame = crate::frame::render_frame_at(scene, bvh, k, progress);
    let t_k = scene.render.frame_time_s(k);
    crate::cli::render::write_frame(&frame, &scene.sensor, &tmp, t_k)?;
    let world = World::new(scene, bvh);
    let labels = FrameTruth::render(scene, &world, &SceneFeatures::new(scene), &frame.camera, k);
    labels.write(scene, &tmp)?;
    std::fs::rename(&tmp, frame_dir).map_err(|e| Error::io(frame_dir, e))
}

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

    /// Writes the truth files of the bundle into `dir`.
    pub fn write(&self, _scene: &Scene, dir: &Path) -> Result<Vec<PathBuf>> {
        let (w, h) = (self.truth.width, self.truth.height);
        let mut files = Vec::new();
        let path = dir.join("truth.exr");
        write_layers_exr(&path, &truth_layers(self))?;
        files.push(path);
        for (name, field) in [("flow_fwd", &self.forward), ("flow_bwd", &self.backward)] {
            let path = dir.join(format!("{name}.flo"));
            // Middlebury's "unknown" for points behind the camera.
            let unknown = |x: f32| if x.is_finite() { x } else { 1e10 };
            let du: Vec<f32> = field.du.iter().map(|&x| unknown(x)).collect();
            let dv: Vec<f32> = field.dv.iter().map(|&x| unknown(x)).collect();
            flo::write_flo(&path, w, h, &du, &dv)?;
            files.push(path);
            // KITTI's valid bit: the point is in view at the other time (KITTI's "flow_occ":
            // occluded points keep their motion; the occlusion mask is in truth.exr), and the
            // writer also clears it where the flow is beyond the format's +/-512 px.
            let valid: Vec<bool> = field.occlusion.iter().map(|&o| o & OUT_OF_VIEW == 0).collect();
            let path = dir.join(format!("{name}_kitti.png"));
            kitti::write_kitti_flow(&path, w, h, &field.du, &field.dv, &valid)?;
            files.push(path);
        }
        let path = dir.join("depth_mm.png");
        kitti::write_depth_mm_png(&path, w, h, &self.truth.depth_z())?;
        files.push(path);
        let path = dir.join("instance.png");
        let ids: Vec<u16> = self
            .truth
            .pixels
            .iter()
            .map(|p| p.instance_id.min(65535) as u16)
            .collect();
        crate::image::io::write_png_gray16(&path, w, h, &ids)?;
        files.push(path);
        let path = dir.join("labels.json");
        let record = serde_json::json!({
            "frame": self.k,
            "time_s": self.truth.time_s,
            "image_size": [w, h],
            "objects": self.objects,
        });
        let text = serde_json::to_string_pretty(&record).map_err(|e| Error::Runtime(format!("labels.json: {e}")))?;
        crate::image::io::write_atomic(&path, text.as_bytes())?;
        files.push(path);
        Ok(files)
    }
}

/// The channels of `truth.exr`. f32: `depth_z`, `range` (metres, `+inf` for the
/// background), `position.X/Y/Z` (world, metres), `normal.X/Y/Z` (world), `normal_camera.X/Y/Z`
/// (OpenCV camera frame), `albedo.R/G/B`, `coverage`, `flow_fwd.U/V`, `flow_bwd.U/V` (pixels),
/// `scene_flow.X/Y/Z` (world metres to `t_{k+1}`). u32: `instance_id`, `class_id`,
/// `material_id`, `occlusion_fwd`, `occlusion_bwd` (bit 1 occluded, bit 2 out of view),
/// `boundary.depth/normal/instance/albedo/any` (0/1, see [`crate::truth::edges`]).
pub fn truth_layers(ft: &FrameTruth) -> Layers {
    let t = &ft.truth;
    let mut l = Layers::new(t.width, t.height);
    let f = |g: &dyn Fn(&crate::integrator::truth::PixelTruth) -> f32| t.pixels.iter().map(g).collect::<Vec<f32>>();
    l.push_f32("depth_z", f(&|p| p.depth_z));
    l.push_f32("range", f(&|p| p.range));
    for (c, name) in ["X", "Y", "Z"].iter().enumerate() {
        l.push_f32(format!("position.{name}"), f(&|p| p.position[c]));
        l.push_f32(format!("normal.{name}"), f(&|p| p.normal[c]));
        l.push_f32(
            format!("normal_camera.{name}"),
            t.normal_camera.iter().map(|n| n[c]).collect(),
        );
        l.push_f32(
            format!("scene_flow.{name}"),
            ft.forward.scene_flow.iter().map(|s| s[c]).collect(),
        );
    }
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        l.push_f32(format!("albedo.{name}"), f(&|p| p.albedo[c]));
    }
    l.push_f32("coverage", t.coverage.clone());
    for (name, field) in [("flow_fwd", &ft.forward), ("flow_bwd", &ft.backward)] {
        l.push_f32(format!("{name}.U"), field.du.clone());
        l.push_f32(format!("{name}.V"), field.dv.clone());
    }
    l.push_u32("occlusion_fwd", ft.forward.occlusion.clone());
    l.push_u32("occlusion_bwd", ft.backward.occlusion.clone());
    l.push_u32("instance_id", t.pixels.iter().map(|p| p.instance_id).collect());
    l.push_u32("class_id", t.pixels.iter().map(|p| p.class_id).collect());
    l.push_u32("material_id", t.pixels.iter().map(|p| p.material_id).collect());
    let b = &ft.boundaries;
    for (name, layer) in [
        ("depth", &b.depth),
        ("normal", &b.normal),
        ("instance", &b.instance),
        ("albedo", &b.albedo),
        ("any", &b.any),
    ] {
        l.push_u32(format!("boundary.{name}"), layer.iter().map(|&v| v as u32).collect());
    }
    l
}

/// Writes `annotations.json` (COCO; see [`crate::dataset::coco`]) for frames `0..frames` of
/// a sequence folder, built from each frame's `labels.json` and `instance.png`. A sequence's
/// frames are `frame_NNNNNN/`; a single frame (`frames == 1`) may sit in the folder itself.
/// Image ids are `k + 1`; categories are the scene's classes (id = class id), each with its
/// keypoint names, skeleton ([`SceneFeatures::skeleton`] of its instance with the most
/// keypoints) and OKS sigmas for a per-category keypoint evaluation.
pub fn write_annotations(scene: &Scene, sequence_dir: &Path, frames: u32) -> Result<PathBuf> {
    let features = SceneFeatures::new(scene);
    let mut file = CocoFile {
        info: CocoInfo {
            // The file name only: the same sequence written to another folder is the same file.
            description: format!(
                "camsim ground truth of {}",
                scene
                    .source
                    .file_name()
                    .map(|s| s.to_string_lossy())
                    .unwrap_or_default()
            ),
            version: env!("CARGO_PKG_VERSION").into(),
            ..Default::default()
        },
        categories: scene
            .classes
            .iter()
            .enumerate()
            .map(|(i, name)| CocoCategory {
                id: i as u32 + 1,
                name: name.clone(),
                skeleton: class_skeleton(scene, &features, i as u32 + 1),
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    };
    let sequence = sequence_dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    for k in 0..frames {
        let single = frames == 1 && !sequence_dir.join(frame_dir_name(k)).exists();
        let (dir, prefix) = if single {
            (sequence_dir.to_path_buf(), String::new())
        } else {
            (sequence_dir.join(frame_dir_name(k)), format!("{}/", frame_dir_name(k)))
        };
        let labels_path = dir.join("labels.json");
        let text = std::fs::read_to_string(&labels_path).map_err(|e| Error::io(&labels_path, e))?;
        let labels: FrameLabelsFile =
            serde_json::from_str(&text).map_err(|e| Error::Runtime(format!("{}: {e}", labels_path.display())))?;
        let (w, h, ids) = kitti::read_png_gray16(&dir.join("instance.png"))?;
        let ids: Vec<u32> = ids.into_iter().map(u32::from).collect();
        let image_id = k as u64 + 1;
        file.images.push(CocoImage {
            id: image_id,
            file_name: format!("{prefix}image.png"),
            width: w,
            height: h,
            sequence: Some(sequence.clone()),
            frame: Some(k),
            time_s: Some(labels.time_s),
        });
        let objects: Vec<ObjectLabels> = labels.objects.iter().map(coco_object).collect();
        let first = file.annotations.len() as u64 + 1;
        file.annotations
            .extend(annotations_for_frame(image_id, first, w, h, &ids, &objects));
    }
    pad_keypoints_to_categories(&mut file);
    let path = sequence_dir.join("annotations.json");
    write_coco(&path, &file)?;
    Ok(path)
}

/// The COCO skeleton of class `class_id`: that of its instance with the most keypoints (the
/// first such in file order), whose count names the category's keypoints.
fn class_skeleton(scene: &Scene, features: &SceneFeatures, class_id: u32) -> Vec<[u32; 2]> {
    let mut best: Option<usize> = None;
    for (i, inst) in scene.instances.iter().enumerate() {
        if inst.class_id == class_id && best.is_none_or(|b| features.keypoints[i].len() > features.keypoints[b].len()) {
            best = Some(i);
        }
    }
    best.map(|i| features.skeleton[i].clone()).unwrap_or_default()
}

/// The part of `labels.json` the COCO writer reads.
#[derive(serde::Deserialize)]
struct FrameLabelsFile {
    time_s: f64,
    objects: Vec<ObjectTruth>,
}

/// One object's labels in the COCO writer's terms: boxes from pixel edges to COCO's corner
/// origin (`x = u + 0.5`), visibility 2 visible, 1 in view but occluded, 0 out of view.
fn coco_object(o: &ObjectTruth) -> ObjectLabels {
    let amodal_bbox = o.bbox_amodal.map_or([0.0; 4], |[x0, y0, x1, y1]| {
        [x0 as f64 + 0.5, y0 as f64 + 0.5, (x1 - x0) as f64, (y1 - y0) as f64]
    });
    ObjectLabels {
        instance_id: o.instance_id,
        class_id: o.class_id,
        amodal_bbox,
        amodal_area_px: o.amodal_px,
        keypoints_px: o
            .keypoints
            .iter()
            .map(|kp| {
                let [u, v] = kp.pixel.unwrap_or([-1.0, -1.0]);
                let vis = if kp.visible {
                    2
                } else if kp.in_view {
                    1
                } else {
                    0
                };
                ([u as f64, v as f64], kp.depth_z as f64, vis)
            })
            .collect(),
    }
}

/// The folder name of frame `k`.
pub fn frame_dir_name(k: u32) -> String {
    format!("frame_{k:06}")
}

/// The temporary sibling of `dir` a frame is written into.
pub fn temp_dir_for(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.with_file_name(format!(".{name}.partial"))
}

/// Writes `truth_sheet.png` into a frame folder: the image beside its depth, normals,
/// instances, forward flow and labels (boxes, lines, keypoints), read back from the folder's
/// `image.png`, `truth.exr` and `labels.json` (see [`crate::report::contact_sheet`]).
pub fn write_truth_sheet(frame_dir: &Path, title: &str) -> Result<PathBuf> {
    let image_path = frame_dir.join("image.png");
    let img = image::open(&image_path)
        .map_err(|e| Error::Runtime(format!("{}: {e}", image_path.display())))?
        .to_rgb8();
    let layers = crate::image::layers::read_layers_exr(&frame_dir.join("truth.exr"))?;
    let missing = |n: &str| Error::Runtime(format!("{}: truth.exr has no channel {n}", frame_dir.display()));
    let f = |n: &str| layers.f32(n).map(|p| p.to_vec()).ok_or_else(|| missing(n));
    let (nx, ny, nz) = (f("normal_camera.X")?, f("normal_camera.Y")?, f("normal_camera.Z")?);
    let normal: Vec<Vec3> = (0..nx.len()).map(|i| Vec3::new(nx[i], ny[i], nz[i])).collect();
    let ids = layers
        .u32("instance_id")
        .ok_or_else(|| missing("instance_id"))?
        .to_vec();
    let labels_path = frame_dir.join("labels.json");
    let text = std::fs::read_to_string(&labels_path).map_err(|e| Error::io(&labels_path, e))?;
    let labels: FrameLabelsFile =
        serde_json::from_str(&text).map_err(|e| Error::Runtime(format!("{}: {e}", labels_path.display())))?;
    let boxes: Vec<([f32; 4], u32)> = labels
        .objects
        .iter()
        .filter_map(|o| o.bbox_visible.map(|b| (b, o.instance_id)))
        .collect();
    let keypoints: Vec<([f32; 2], bool)> = labels
        .objects
        .iter()
        .flat_map(|o| o.keypoints.iter())
        .filter(|k| k.in_view)
        .filter_map(|k| k.pixel.map(|p| (p, k.visible)))
        .collect();
    let lines: Vec<[[f32; 2]; 2]> = labels.objects.iter().flat_map(|o| o.lines.iter().copied()).collect();
    let (depth, u, v) = (f("depth_z")?, f("flow_fwd.U")?, f("flow_fwd.V")?);
    let inputs = crate::report::contact_sheet::SheetInputs {
        width: img.width(),
        height: img.height(),
        image_rgb8: img.as_raw(),
        depth_z: &depth,
        normal_camera: &normal,
        instance_id: &ids,
        flow_u: &u,
        flow_v: &v,
        boxes: &boxes,
        keypoints: &keypoints,
        lines: &lines,
    };
    let (w, h, rgb) = crate::report::contact_sheet::contact_sheet(&inputs, title);
    let path = frame_dir.join("truth_sheet.png");
    crate::image::io::write_png_rgb8(&path, w, h, &rgb)?;
    Ok(path)
}
