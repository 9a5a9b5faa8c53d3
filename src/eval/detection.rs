//! `camsim eval detection`: object detection scored as detection papers score it, against
//! camsim's exact COCO boxes, with breakdowns by the physical causes of failure.
//!
//! - **Truth**: the sequences' `annotations.json` merged into one COCO file
//!   ([`crate::frame::coco_merge`]: images numbered in frame-key order, categories by name,
//!   the background classes `ground` and `distractor` left out), written as
//!   `ground_truth.json` so pycocotools reads exactly what camsim scored.
//! - **Predictions**: camsim's sliding-window detector with the `--model` file that
//!   `camsim train` wrote (HOG + linear SVM root filters, or the part-based model), written as
//!   `detections.json` (COCO results); or `--predictions FILE`, any detector's COCO results
//!   JSON (`image_id`, `category_id`, `bbox` `[x, y, w, h]`, `score`) against
//!   `ground_truth.json`'s ids.
//! - **Scores**: COCO's 12 numbers with `COCOeval`'s rules ([`crate::metrics::detection`]),
//!   overall and per category; PASCAL VOC all-point AP at IoU 0.5; AP and recall binned by
//!   visible fraction, size, motion blur, circle of confusion and SNR
//!   ([`super::detection_physics`]); the Hoiem et al. error analysis; PR curves and the
//!   breakdowns as PNG plots; overlays of hits, misses and false alarms at the
//!   F1-maximising score.

use std::collections::HashMap;
use std::path::Path;

use serde_json::json;

use super::coco_results::{coco_params, read_coco_results, truth_objects, write_coco_results};
use super::dataset::{EvalDataset, EvalFrame, FrameData};
use super::detection_physics::{CameraFacts, ObjectPhysics, object_physics};
use super::detection_plots::{BREAKDOWNS, write_breakdown_plot, write_pr_plot};
use super::predictions::bad_prediction;
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::{Error, Result};
use crate::frame::coco::{CocoFile, write_coco};
use crate::frame::coco_merge::{MergeFrame, merge_annotations};
use crate::frame::names::{CAMERA_JSON, IRRADIANCE_EXR};
use crate::metrics::detection::{DetectionResult, GtObject, evaluate};
use crate::metrics::detection_breakdown::{ap_by_bins, error_analysis};
use crate::metrics::detection_voc::voc_ap;
use crate::report::overlay::{FALSE_ALARM, HIT, MISS, Overlay};
use crate::vision::detect::detector::DetectOptions;
use crate::vision::detect::loaded::LoadedDetector;

/// The ground-truth file written beside `metrics.json`.
pub const GROUND_TRUTH_JSON: &str = "ground_truth.json";
/// camsim's own detections, as COCO results.
pub const DETECTIONS_JSON: &str = "detections.json";

/// `camsim eval detection`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Detection;

/// A frame kept for its overlay.
#[derive(Debug)]
struct OverlayFrame {
    key: String,
    image_id: u64,
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

/// The running state of [`Detection`].
#[derive(Default)]
pub struct DetectionState {
    truth: CocoFile,
    /// Category id by name.
    category_ids: HashMap<String, u32>,
    /// Another tool's detections (`--predictions`), or camsim's, filled frame by frame.
    detections: Vec<DetectionResult>,
    from_file: bool,
    detector: Option<LoadedDetector>,
    /// Physics per (image id, instance id).
    physics: HashMap<(u64, u32), ObjectPhysics>,
    overlays: Vec<OverlayFrame>,
    frames_without_physics: usize,
}

impl std::fmt::Debug for DetectionState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DetectionState")
            .field("detections", &self.detections.len())
            .field("from_file", &self.from_file)
            .finish_non_exhaustive()
    }
}

/// The merged truth of `dataset` ([`merge_annotations`] over its frames).
pub fn dataset_truth(dataset: &EvalDataset) -> Result<CocoFile> {
    let frames: Vec<MergeFrame> = dataset
        .frames
        .iter()
        .map(|f| MergeFrame {
            key: f.key.clone(),
            sequence_key: f.key.rsplit_once('/').map_or("", |(s, _)| s).to_string(),
        })
        .collect();
    merge_annotations(&dataset.root, &frames)
}

/// Checks that every prediction names an image and a category of `truth`.
fn check_predictions(path: &Path, dets: &[DetectionResult], truth: &CocoFile) -> Result<()> {
    let images: std::collections::HashSet<u64> = truth.images.iter().map(|i| i.id).collect();
    let cats: std::collections::HashSet<u32> = truth.categories.iter().map(|c| c.id).collect();
    for (i, d) in dets.iter().enumerate() {
        if !images.contains(&d.image_id) {
            return Err(Error::Usage(format!(
                "{}: entry {i}: image_id {} is not an image of the dataset (ids 1..={} in {GROUND_TRUTH_JSON}, \
                 frames in key order)",
                path.display(),
                d.image_id,
                truth.images.len()
            )));
        }
        if !cats.contains(&d.category_id) {
            let known: Vec<String> = truth
                .categories
                .iter()
                .map(|c| format!("{} {}", c.id, c.name))
                .collect();
            return Err(Error::Usage(format!(
                "{}: entry {i}: category_id {} is not a category of the dataset (expected one of: {})",
                path.display(),
                d.category_id,
                known.join(", ")
            )));
        }
    }
    Ok(())
}

/// The physics of a frame's objects, or None when `camera.json` lacks what it needs.
fn frame_physics(frame: &EvalFrame, data: &FrameData) -> Option<Vec<ObjectPhysics>> {
    let camera = CameraFacts::read(&frame.dir.join(CAMERA_JSON)).ok()?;
    let irradiance = crate::image::io::read_exr(&frame.dir.join(IRRADIANCE_EXR)).ok();
    let g = irradiance.as_ref().and_then(|im| im.channel("G"));
    Some(object_physics(data, g, &camera))
}

/// IoU of two COCO boxes.
fn iou(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let iw = (a[0] + a[2]).min(b[0] + b[2]) - a[0].max(b[0]);
    let ih = (a[1] + a[3]).min(b[1] + b[3]) - a[1].max(b[1]);
    if iw <= 0.0 || ih <= 0.0 {
        return 0.0;
    }
    let inter = iw * ih;
    inter / (a[2] * a[3] + b[2] * b[3] - inter)
}

/// Greedy matching at IoU 0.5 of one image's detections (decreasing score) to its truths of
/// the same category: one flag per detection and one per truth.
fn match_image(dets: &[&DetectionResult], gts: &[&GtObject]) -> (Vec<bool>, Vec<bool>) {
    let mut order: Vec<usize> = (0..dets.len()).collect();
    order.sort_by(|&a, &b| dets[b].score.total_cmp(&dets[a].score));
    let mut det_hit = vec![false; dets.len()];
    let mut gt_hit = vec![false; gts.len()];
    for i in order {
        let best = (0..gts.len())
            .filter(|&j| !gt_hit[j] && gts[j].category_id == dets[i].category_id)
            .map(|j| (j, iou(&dets[i].bbox, &gts[j].bbox)))
            .filter(|&(_, v)| v >= 0.5)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((j, _)) = best {
            det_hit[i] = true;
            gt_hit[j] = true;
        }
    }
    (det_hit, gt_hit)
}

/// The score threshold maximising F1 at IoU 0.5 over the whole dataset (detections at or
/// above it count), with its precision, recall and F1.
fn best_f1_threshold(gts: &[GtObject], dets: &[DetectionResult]) -> (f64, f64, f64, f64) {
    let mut by_image: HashMap<u64, (Vec<&DetectionResult>, Vec<&GtObject>)> = HashMap::new();
    for d in dets {
        by_image.entry(d.image_id).or_default().0.push(d);
    }
    for g in gts {
        by_image.entry(g.image_id).or_default().1.push(g);
    }
    let mut flagged: Vec<(f64, bool)> = Vec::new();
    for (ds, gs) in by_image.values() {
        let (hit, _) = match_image(ds, gs);
        flagged.extend(ds.iter().zip(hit).map(|(d, h)| (d.score, h)));
    }
    flagged.sort_by(|a, b| b.0.total_cmp(&a.0));
    let total = gts.len().max(1) as f64;
    let (mut tp, mut best) = (0usize, (f64::INFINITY, 0.0, 0.0, 0.0));
    for (i, &(score, hit)) in flagged.iter().enumerate() {
        tp += usize::from(hit);
        // Only at the end of a run of equal scores is the threshold well defined.
        if flagged.get(i + 1).is_some_and(|n| n.0 == score) {
            continue;
        }
        let (p, r) = (tp as f64 / (i + 1) as f64, tp as f64 / total);
        let f = if p + r > 0.0 { 2.0 * p * r / (p + r) } else { 0.0 };
        if f > best.3 {
            best = (score, p, r, f);
        }
    }
    best
}

fn draw_box(o: &mut Overlay, b: &[f64; 4], colour: [u8; 3]) {
    // COCO corner coordinates to camsim pixel centres: the box's edge pixels.
    let (x0, y0) = (b[0] as f32, b[1] as f32);
    let (x1, y1) = ((b[0] + b[2]) as f32 - 1.0, (b[1] + b[3]) as f32 - 1.0);
    let c = |x, y| crate::math::Vec2::new(x, y);
    o.line(c(x0, y0), c(x1, y0), colour);
    o.line(c(x1, y0), c(x1, y1), colour);
    o.line(c(x1, y1), c(x0, y1), colour);
    o.line(c(x0, y1), c(x0, y0), colour);
}

impl Task for Detection {
    type Frame = ();
    type State = DetectionState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "detection",
            summary: "Object detection against the COCO boxes (COCO AP 0.50:0.95, AP50, AR, VOC AP; \
                      breakdowns by occlusion, size, motion blur, defocus and SNR)",
            algorithm: "sliding-window HOG detector (the --model file of camsim train)",
            prediction_file: "COCO results JSON",
            alternative_files: &[],
            missing_note: "image(s) had no detection in the results file",
            walk: Walk::Frames,
            one_file: true,
            methods: &[],
        }
    }

    fn start(&self, dataset: &EvalDataset, cx: &mut Context<'_>) -> Result<DetectionState> {
        let truth = dataset_truth(dataset)?;
        cx.write_file(GROUND_TRUTH_JSON, |p| write_coco(p, &truth))?;
        let category_ids = truth.categories.iter().map(|c| (c.name.clone(), c.id)).collect();
        let mut state = DetectionState {
            category_ids,
            ..Default::default()
        };
        match (cx.predictions(), cx.model()) {
            (Some(path), _) => {
                let dets = read_coco_results(path).map_err(bad_prediction)?;
                check_predictions(path, &dets, &truth)?;
                state.detections = dets;
                state.from_file = true;
            }
            (None, Some(model)) => {
                state.detector = Some(LoadedDetector::load(model)?);
            }
            (None, None) => {
                return Err(Error::Usage(
                    "camsim eval detection needs --model MODEL (train one with `camsim train --model hog-svm \
                     --dataset TRAIN --out MODEL.safetensors`) or --predictions RESULTS.json (COCO results)"
                        .into(),
                ));
            }
        }
        state.truth = truth;
        Ok(state)
    }

    fn frame(
        &self,
        cx: &mut Context<'_>,
        state: &mut DetectionState,
        index: usize,
        frame: &EvalFrame,
        data: &FrameData,
    ) -> Result<()> {
        let image_id = index as u64 + 1;
        match frame_physics(frame, data) {
            Some(list) => state
                .physics
                .extend(list.into_iter().map(|p| ((image_id, p.instance_id), p))),
            None => state.frames_without_physics += 1,
        }
        if let Some(detector) = &state.detector {
            let image = crate::vision::rgb::RgbImage32::from_rgb8_raw(data.width, data.height, &data.rgb);
            for d in detector.detect(&image, &DetectOptions::default()) {
                if let Some(&category_id) = state.category_ids.get(&d.category) {
                    state.detections.push(DetectionResult {
                        image_id,
                        category_id,
                        bbox: d.bbox,
                        score: d.score,
                    });
                }
            }
        }
        if cx.wants_overlay(index) {
            state.overlays.push(OverlayFrame {
                key: frame.key.clone(),
                image_id,
                width: data.width,
                height: data.height,
                rgb: data.rgb.clone(),
            });
        }
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: DetectionState) -> Result<Scores> {
        let truth = &state.truth;
        let dets = &state.detections;
        if !state.from_file {
            cx.write_file(DETECTIONS_JSON, |p| write_coco_results(p, dets))?;
        }
        let gts = truth_objects(truth);
        let params = coco_params(truth);
        let eval = evaluate(&gts, dets, &params);
        let overall = eval.summary();
        let mut per_category = serde_json::Map::new();
        let mut table = vec![
            ("AP (IoU 0.50:0.95)".to_string(), fmt3(overall.ap)),
            ("AP50".to_string(), fmt3(overall.ap50)),
            ("AP75".to_string(), fmt3(overall.ap75)),
            (
                "AP small / medium / large".to_string(),
                format!(
                    "{} / {} / {}",
                    fmt3(overall.ap_small),
                    fmt3(overall.ap_medium),
                    fmt3(overall.ap_large)
                ),
            ),
            (
                "AR@1 / AR@10 / AR@100".to_string(),
                format!(
                    "{} / {} / {}",
                    fmt3(overall.ar1),
                    fmt3(overall.ar10),
                    fmt3(overall.ar100)
                ),
            ),
        ];
        let errors = error_analysis(&gts, dets, &params);
        let mut voc_sum = 0.0;
        for c in &truth.categories {
            let s = eval.summary_for(c.id);
            let voc = voc_ap(&gts, dets, c.id, 0.5);
            voc_sum += voc;
            let count = gts.iter().filter(|g| g.category_id == c.id).count();
            table.push((
                format!("{}: AP / AP50 / VOC AP ({} objects)", c.name, count),
                format!("{} / {} / {}", fmt3(s.ap), fmt3(s.ap50), fmt3(voc)),
            ));
            per_category.insert(
                c.name.clone(),
                json!({"id": c.id, "objects": count, "coco": s, "voc_ap50": voc, "errors": errors.per_category.get(&c.id)}),
            );
        }
        let voc_mean = if truth.categories.is_empty() {
            0.0
        } else {
            voc_sum / truth.categories.len() as f64
        };
        table.push(("VOC AP50 (mean over categories)".into(), fmt3(voc_mean)));

        // Breakdowns by the physical causes, from each truth's physics: the annotations and
        // `gts` are in the same order, so each truth is found by its image, class and box.
        type TruthKey = (u64, u32, [u64; 4]);
        let key = |g: &GtObject| -> TruthKey { (g.image_id, g.category_id, g.bbox.map(f64::to_bits)) };
        let physics_of: HashMap<TruthKey, &ObjectPhysics> = gts
            .iter()
            .zip(&truth.annotations)
            .filter_map(|(g, a)| Some((key(g), state.physics.get(&(a.image_id, a.camsim_instance_id))?)))
            .collect();
        let mut breakdowns = serde_json::Map::new();
        for b in BREAKDOWNS {
            let attribute = |g: &GtObject| -> Option<f64> { physics_of.get(&key(g)).and_then(|p| (b.value)(p)) };
            let bins = ap_by_bins(&gts, dets, &attribute, b.edges, &params);
            for bin in &bins {
                table.push((
                    format!("{} {}", b.label, b.bin_label(bin.lo, bin.hi)),
                    format!(
                        "AP50 {} · recall {} ({} objects)",
                        fmt3(bin.ap50),
                        fmt3(bin.recall50),
                        bin.count
                    ),
                ));
            }
            if bins.iter().any(|bin| bin.count > 0) {
                let name = format!("breakdown_{}.png", b.key);
                cx.write_file(&name, |p| write_breakdown_plot(p, &b, &bins))?;
            } else {
                cx.note(format!(
                    "no object has a known {}: {}",
                    b.label,
                    if b.key == "snr" {
                        "the ideal sensor is noise-free (use a real sensor preset for the SNR breakdown)"
                    } else {
                        "camera.json lacks what it needs"
                    }
                ));
            }
            breakdowns.insert(b.key.to_string(), serde_json::to_value(&bins).unwrap_or_default());
        }
        table.push((
            "false positives (top-ranked): localisation / confusion / background / duplicate".into(),
            format!(
                "{} / {} / {} / {}",
                errors.overall.localisation,
                errors.overall.confusion,
                errors.overall.background,
                errors.overall.duplicate
            ),
        ));
        let curves: Vec<(String, Vec<(f64, f64)>)> = std::iter::once(("all".to_string(), eval.pr_curve(0.5, None)))
            .chain(
                truth
                    .categories
                    .iter()
                    .map(|c| (c.name.clone(), eval.pr_curve(0.5, Some(c.id)))),
            )
            .collect();
        cx.write_file("pr_curves.png", |p| write_pr_plot(p, &curves))?;

        let (threshold, p, r, f) = best_f1_threshold(&gts, dets);
        for o in &state.overlays {
            let ds: Vec<&DetectionResult> = dets
                .iter()
                .filter(|d| d.image_id == o.image_id && d.score >= threshold)
                .collect();
            let gs: Vec<&GtObject> = gts.iter().filter(|g| g.image_id == o.image_id).collect();
            let (dh, gh) = match_image(&ds, &gs);
            let mut ov = Overlay::from_rgb(o.width, o.height, &o.rgb);
            for (g, hit) in gs.iter().zip(&gh) {
                if !hit {
                    draw_box(&mut ov, &g.bbox, MISS);
                }
            }
            for (d, hit) in ds.iter().zip(&dh) {
                draw_box(&mut ov, &d.bbox, if *hit { HIT } else { FALSE_ALARM });
            }
            cx.save_overlay(&o.key, &ov)?;
        }
        if state.frames_without_physics > 0 {
            cx.note(format!(
                "{} frame(s) had no usable camera.json: their objects are left out of the physical breakdowns",
                state.frames_without_physics
            ));
        }
        let truths = gts.iter().filter(|g| !g.iscrowd).count();
        Ok(Scores {
            headline: Headline {
                name: "ap50".into(),
                value: overall.ap50.max(0.0),
                count: truths,
            },
            metrics: json!({
                "coco": overall,
                "voc_ap50": voc_mean,
                "per_category": per_category,
                "breakdowns": breakdowns,
                "errors": errors.overall,
                "operating_point": {"score_threshold": threshold, "precision": p, "recall": r, "f1": f, "iou": 0.5},
                "truths": truths,
                "detections": dets.len(),
            }),
            table,
        })
    }
}
