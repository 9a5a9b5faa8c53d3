//! `camsim eval corners` and `camsim eval blobs`: point detections against the truth.
//!
//! - **Corners** are scored against the visible keypoints of `labels.json` (the meshes'
//!   corners and the scene file's keypoints): one-to-one matching within 1.5 and 3 px,
//!   precision, recall, F and the localisation error of the matches; and the repeatability of
//!   the detections between consecutive frames (Mikolajczyk et al. 2005, as HPatches measures
//!   it: correspondences within 3 px through the truth motion field, over the smaller number
//!   of detections seen in both frames).
//! - **Blobs** are scored against the disc-like objects of each frame (a visible, untruncated
//!   mask that fills its bounding ellipse within 10 % with an aspect ratio within 4:3): the
//!   mask's centroid and equivalent radius `sqrt(area / pi)`; a blob's radius is
//!   `sigma * sqrt(2)` (Lindeberg's characteristic scale of a disc). A blob corresponds to a
//!   disc when their circles overlap with IoU >= 0.5 (overlap error <= 50 %, Mikolajczyk et
//!   al. 2005): shading moves a sphere's LoG extremum a few pixels towards its lit side, so a
//!   fixed pixel radius would fail good detections of large blobs and pass poor small ones.
//!
//! Texture corners and texture blobs are real image features that the mesh truth does not
//! list, so detections on textured surfaces ([`FrameData::textured_mask`]) that match nothing
//! are left out of precision, as KITTI leaves out its `DontCare` regions.

use std::path::Path;

use serde_json::json;

use super::dataset::{EvalDataset, EvalFrame, FrameData, Visit};
use super::predictions::{input_error, read_csv_columns, read_csv_rows};
use super::report::{Headline, TaskReport, fmt3};
use super::{EvalOptions, overlay_file, progress, source};
use crate::error::Result;
use crate::metrics::features::{
    PointDetectionScore, PointMatchOptions, RepeatabilityOptions, repeatability, score_points,
};
use crate::metrics::matching::{UNMATCHED, match_points_within};
use crate::metrics::pr::PrCounts;
use crate::metrics::regions::{Circle, circle_iou, score_regions};
use crate::report::overlay::{FALSE_ALARM, HIT, MISS, Overlay};
use crate::report::plot::{Scale, Series, plot_png};
use crate::vision::blob::{BlobOptions, detect_blobs};
use crate::vision::harris::{HarrisOptions, detect_corners};

/// Which point task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointTask {
    /// Corners vs keypoints.
    Corners,
    /// Blobs vs disc-like objects.
    Blobs,
}

/// A truth disc: centre and radius, pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthDisc {
    /// Centroid of the mask.
    pub x: f32,
    /// Centroid of the mask.
    pub y: f32,
    /// Equivalent radius `sqrt(area / pi)`.
    pub radius_px: f32,
}

/// The disc-like objects of a frame (see the module docs).
pub fn truth_discs(data: &FrameData) -> Vec<TruthDisc> {
    let mut out = Vec::new();
    for o in &data.objects {
        if o.truncated || o.visible_fraction < 0.95 || o.visible_px < 12 {
            continue;
        }
        let (mut n, mut sx, mut sy) = (0usize, 0f64, 0f64);
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for (i, _) in data
            .instance_id
            .iter()
            .enumerate()
            .filter(|(_, id)| **id == o.instance_id)
        {
            let (x, y) = (i % data.width, i / data.width);
            n += 1;
            sx += x as f64;
            sy += y as f64;
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
        if n == 0 {
            continue;
        }
        let (w, h) = ((x1 - x0 + 1) as f64, (y1 - y0 + 1) as f64);
        let fill = n as f64 / (std::f64::consts::PI * w * h / 4.0);
        let aspect = w / h;
        if (0.9..=1.1).contains(&fill) && (0.75..=4.0 / 3.0).contains(&aspect) {
            out.push(TruthDisc {
                x: (sx / n as f64) as f32,
                y: (sy / n as f64) as f32,
                radius_px: (n as f64 / std::f64::consts::PI).sqrt() as f32,
            });
        }
    }
    out
}

/// One detection: position, and for blobs the radius (NaN for corners).
#[derive(Clone, Copy, Debug)]
struct Detection {
    x: f32,
    y: f32,
    radius_px: f32,
}

fn detect(task: PointTask, data: &FrameData, key: &str, options: &EvalOptions) -> Result<Option<Vec<Detection>>> {
    match (&options.predictions, task) {
        (None, PointTask::Corners) => Ok(Some(
            detect_corners(&data.gray, &HarrisOptions::default())
                .into_iter()
                .map(|c| Detection {
                    x: c.x,
                    y: c.y,
                    radius_px: f32::NAN,
                })
                .collect(),
        )),
        (None, PointTask::Blobs) => Ok(Some(
            detect_blobs(&data.gray, &BlobOptions::default())
                .into_iter()
                .map(|b| Detection {
                    x: b.x,
                    y: b.y,
                    radius_px: b.radius_px,
                })
                .collect(),
        )),
        (Some(pred), PointTask::Corners) => {
            let rows = read_csv_columns(&pred.join(key).join("corners.csv"), &["x", "y"], &["score"])?;
            Ok(rows.map(|r| {
                r.iter()
                    .map(|v| Detection {
                        x: v[0] as f32,
                        y: v[1] as f32,
                        radius_px: f32::NAN,
                    })
                    .collect()
            }))
        }
        (Some(pred), PointTask::Blobs) => {
            let path = pred.join(key).join("blobs.csv");
            let Some(rows) = read_csv_rows(&path, &["x", "y", "sigma_px"], &["score"])? else {
                return Ok(None);
            };
            rows.iter()
                .map(|(line, v)| {
                    // A blob's scale is a positive length: zero or negative is a broken file,
                    // not a detection to score (its circle would have no area).
                    if v[2] <= 0.0 {
                        return Err(input_error(
                            &path,
                            *line,
                            format!("column `sigma_px`: expected a positive scale in pixels, found {}", v[2]),
                        ));
                    }
                    Ok(Detection {
                        x: v[0] as f32,
                        y: v[1] as f32,
                        radius_px: (v[2] * std::f64::consts::SQRT_2) as f32,
                    })
                })
                .collect::<Result<Vec<_>>>()
                .map(Some)
        }
    }
}

/// Detections that count for precision: those off textured surfaces, and those on them that
/// correspond to a truth item.
fn scorable(
    dets: &[Detection],
    textured: &[bool],
    data: &FrameData,
    matches_truth: impl Fn(&Detection) -> bool,
) -> Vec<Detection> {
    dets.iter()
        .copied()
        .filter(|d| !data.at(textured, d.x, d.y) || matches_truth(d))
        .collect()
}

/// A blob corresponds to a truth disc when their circles overlap with IoU at least this
/// (overlap error at most 50 %, Mikolajczyk et al. 2005).
pub const BLOB_MIN_IOU: f64 = 0.5;

fn circle(x: f32, y: f32, radius_px: f32) -> Circle {
    Circle {
        x: x as f64,
        y: y as f64,
        radius_px: radius_px as f64,
    }
}

/// Scores corner or blob detections over `dataset`.
pub fn evaluate(dataset: &EvalDataset, out: &Path, options: &EvalOptions, task: PointTask) -> Result<TaskReport> {
    let name = if task == PointTask::Corners { "corners" } else { "blobs" };
    let match_options = PointMatchOptions::default();
    let bar = progress(dataset.frames.len(), &format!("eval {name}"), options.quiet);
    let mut totals: Vec<PointDetectionScore> = Vec::new();
    let mut scale_errors = Vec::new();
    let mut centre_errors = Vec::new();
    let mut ious = Vec::new();
    let mut region_counts = PrCounts::default();
    let mut files = Vec::new();
    let mut notes = Vec::new();
    let mut missing = 0;
    let mut ignored = 0usize;
    // Repeatability over consecutive pairs, from the same detections.
    let rep_options = RepeatabilityOptions::default();
    let (mut corr, mut denom, mut rep_pairs) = (0usize, 0usize, 0usize);
    let mut rep_values = Vec::new();
    let per_frame = |fi: usize, frame: &EvalFrame, data: &FrameData| -> Result<Vec<(f32, f32)>> {
        let dets = detect(task, data, &frame.key, options)?.unwrap_or_else(|| {
            missing += 1;
            Vec::new()
        });
        let (truth, truth_radius): (Vec<(f32, f32)>, Vec<f32>) = match task {
            PointTask::Corners => data.visible_keypoints().into_iter().map(|p| (p, f32::NAN)).unzip(),
            PointTask::Blobs => truth_discs(data).into_iter().map(|d| ((d.x, d.y), d.radius_px)).unzip(),
        };
        let textured = data.textured_mask();
        let radius_max = *match_options.radii_px.last().unwrap_or(&3.0) as f32;
        let truth_circles: Vec<Circle> = truth
            .iter()
            .zip(&truth_radius)
            .map(|(t, r)| circle(t.0, t.1, *r))
            .collect();
        let kept = match task {
            PointTask::Corners => scorable(&dets, &textured, data, |d| {
                truth.iter().any(|t| (t.0 - d.x).hypot(t.1 - d.y) <= radius_max)
            }),
            PointTask::Blobs => scorable(&dets, &textured, data, |d| {
                truth_circles
                    .iter()
                    .any(|t| circle_iou(circle(d.x, d.y, d.radius_px), *t) >= BLOB_MIN_IOU)
            }),
        };
        ignored += dets.len() - kept.len();
        let points: Vec<(f32, f32)> = kept.iter().map(|d| (d.x, d.y)).collect();
        for (k, &r) in match_options.radii_px.iter().enumerate() {
            let s = score_points(&points, &truth, r, &match_options.histogram_edges_px);
            if totals.len() <= k {
                totals.push(s);
            } else {
                totals[k].merge(&s);
            }
        }
        let m = match task {
            PointTask::Corners => match_points_within(&points, &truth, radius_max as f64).0,
            PointTask::Blobs => {
                let circles: Vec<Circle> = kept.iter().map(|d| circle(d.x, d.y, d.radius_px)).collect();
                let r = score_regions(&circles, &truth_circles, BLOB_MIN_IOU);
                region_counts.add(&r.counts);
                for &(p, t, iou) in &r.pairs {
                    let rt = truth_radius[t];
                    scale_errors.push(((kept[p].radius_px - rt) / rt) as f64);
                    centre_errors.push((kept[p].x - truth[t].0).hypot(kept[p].y - truth[t].1) as f64 / rt as f64);
                    ious.push(iou);
                }
                r.matching
            }
        };
        if fi < options.overlays {
            let mut o = Overlay::from_rgb(data.width, data.height, &data.rgb);
            for (t, &tp) in truth.iter().enumerate() {
                let hit = m.right_to_left[t] != UNMATCHED;
                let r = if truth_radius[t].is_finite() {
                    truth_radius[t]
                } else {
                    4.0
                };
                o.circle(tp, r, if hit { HIT } else { MISS });
            }
            for (p, d) in kept.iter().enumerate() {
                let color = if m.left_to_right[p] != UNMATCHED {
                    HIT
                } else {
                    FALSE_ALARM
                };
                o.cross((d.x, d.y), 2.0, color);
                if d.radius_px.is_finite() {
                    o.circle((d.x, d.y), d.radius_px, color);
                }
            }
            let file = overlay_file(&frame.key);
            o.save(&out.join(&file))?;
            files.push(file);
        }
        bar.inc(1);
        Ok(dets.iter().map(|d| (d.x, d.y)).collect())
    };
    let per_pair = |_: usize, (_, da, pa): Visit<'_, Vec<(f32, f32)>>, (_, db, pb): Visit<'_, Vec<(f32, f32)>>| {
        let r = repeatability(
            pa,
            pb,
            (da.width, da.height),
            (db.width, db.height),
            |p| da.forward_map(p.0, p.1),
            |p| db.backward_map(p.0, p.1),
            &rep_options,
        );
        corr += r.correspondences;
        denom += r.visible_a.min(r.visible_b);
        rep_pairs += 1;
        rep_values.push(r.repeatability);
        Ok(())
    };
    dataset.walk(per_frame, per_pair)?;
    bar.finish_and_clear();
    let repeat = if denom > 0 {
        corr as f64 / denom as f64
    } else {
        f64::NAN
    };

    if missing > 0 {
        notes.push(format!(
            "{missing} frame(s) had no {name} file: scored as no detections"
        ));
    }
    notes.push(format!(
        "{ignored} detection(s) on textured surfaces matched no truth point and were left out of precision (texture features are not in the mesh truth)"
    ));
    let at = |r: f64| totals.iter().find(|s| (s.radius_px - r).abs() < 1e-9);
    let mut table = Vec::new();
    for s in &totals {
        table.push((
            format!("precision / recall / F within {} px", s.radius_px),
            format!("{} / {} / {}", fmt3(s.precision), fmt3(s.recall), fmt3(s.f)),
        ));
    }
    if let Some(s) = at(3.0) {
        table.push((
            "localisation error of matches within 3 px: mean / RMS (px)".into(),
            format!("{} / {}", fmt3(s.mean_error_px), fmt3(s.rms_error_px)),
        ));
        table.push((
            "truth points / detections scored".into(),
            format!("{} / {}", s.counts.truth, s.counts.pred),
        ));
        let hist: Vec<(f64, f64)> = s
            .histogram
            .iter()
            .enumerate()
            .map(|(i, &c)| (0.5 * (s.histogram_edges_px[i] + s.histogram_edges_px[i + 1]), c as f64))
            .collect();
        if hist.iter().any(|h| h.1 > 0.0) {
            plot_png(
                &out.join("error_histogram.png"),
                &format!("{name}: localisation error of matches"),
                "error (px)",
                "matches",
                &[Series {
                    name: "matches".into(),
                    points: hist,
                    color: (30, 90, 200),
                    line: true,
                }],
                Scale::Linear,
                Scale::Linear,
                (640, 400),
            )?;
            files.push("error_histogram.png".into());
        }
    }
    table.push((
        format!("repeatability within {} px ({rep_pairs} pairs)", rep_options.eps_px),
        fmt3(repeat),
    ));
    let mean = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().map(|e| e.abs()).sum::<f64>() / v.len() as f64
        }
    };
    let mean_abs_scale = mean(&scale_errors);
    let region = region_counts.score();
    if task == PointTask::Blobs {
        table.insert(
            0,
            (
                format!("precision / recall / F at IoU >= {BLOB_MIN_IOU}"),
                format!(
                    "{} / {} / {}",
                    fmt3(region.precision),
                    fmt3(region.recall),
                    fmt3(region.f)
                ),
            ),
        );
        table.push((
            "mean IoU / mean |radius error| / radius / mean centre error / radius, of matches".into(),
            format!(
                "{} / {} / {}",
                fmt3(mean(&ious)),
                fmt3(mean_abs_scale),
                fmt3(mean(&centre_errors))
            ),
        ));
    }
    let headline_score = at(3.0).cloned().unwrap_or_default();
    let metrics = json!({
        "radii": totals.iter().map(|s| json!({
            "radius_px": s.radius_px, "precision": s.precision, "recall": s.recall, "f": s.f,
            "matched": s.counts.matched_pred, "detections": s.counts.pred, "truth": s.counts.truth,
            "mean_error_px": s.mean_error_px, "rms_error_px": s.rms_error_px,
            "histogram_edges_px": s.histogram_edges_px, "histogram": s.histogram,
        })).collect::<Vec<_>>(),
        "ignored_on_texture": ignored,
        "repeatability": {"eps_px": rep_options.eps_px, "value": repeat, "pairs": rep_pairs, "per_pair": rep_values, "correspondences": corr},
        "scale_error": {"mean_abs_relative": mean_abs_scale, "matches": scale_errors.len()},
        "regions": {"min_iou": BLOB_MIN_IOU, "precision": region.precision, "recall": region.recall, "f": region.f,
                    "matched": region_counts.matched_pred, "detections": region_counts.pred, "truth": region_counts.truth,
                    "mean_iou": mean(&ious), "mean_centre_error_over_radius": mean(&centre_errors)},
    });
    let algorithm = if task == PointTask::Corners {
        "harris"
    } else {
        "blob (scale-normalised LoG)"
    };
    Ok(TaskReport {
        task: String::new(),
        source: source(options, algorithm),
        dataset: String::new(),
        frames: dataset.frames.len(),
        pairs: rep_pairs,
        headline: match task {
            PointTask::Corners => Headline {
                name: "f_at_3px".into(),
                value: headline_score.f,
                count: headline_score.counts.truth.max(headline_score.counts.pred),
            },
            PointTask::Blobs => Headline {
                name: "f_at_iou_0.5".into(),
                value: region.f,
                count: region_counts.truth.max(region_counts.pred),
            },
        },
        metrics,
        table,
        files,
        notes,
    })
}
