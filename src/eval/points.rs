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

use glam::Vec2;
use serde_json::json;

use super::dataset::{EvalFrame, FrameData, Visit};
use super::predictions::{input_error, read_csv_columns, read_csv_rows};
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::Result;
use crate::metrics::features::{
    PointDetectionScore, PointMatchOptions, RepeatabilityOptions, repeatability, score_points,
};
use crate::metrics::matching::{Matching, UNMATCHED, match_points_within};
use crate::metrics::pr::PrCounts;
use crate::metrics::regions::{Circle, circle_iou, score_regions};
use crate::report::overlay::{FALSE_ALARM, HIT, MISS, Overlay};
use crate::report::plot::{Scale, Series, plot_png};
use crate::vision::blob::{BlobOptions, detect_blobs};
use crate::vision::harris::{HarrisOptions, detect_keypoints};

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
    /// Centroid of the mask, pixels.
    pub centre_px: Vec2,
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
                centre_px: Vec2::new((sx / n as f64) as f32, (sy / n as f64) as f32),
                radius_px: (n as f64 / std::f64::consts::PI).sqrt() as f32,
            });
        }
    }
    out
}

/// One detection: position, and for blobs the radius (NaN for corners).
#[derive(Clone, Copy, Debug)]
struct Detection {
    position_px: Vec2,
    radius_px: f32,
}

/// The detections of a frame: camsim's detector, or the prediction file of `key` in `pred`
/// (`Ok(None)` when it is missing).
fn detect(task: PointTask, data: &FrameData, key: &str, pred: Option<&Path>) -> Result<Option<Vec<Detection>>> {
    match (pred, task) {
        (None, PointTask::Corners) => Ok(Some(
            detect_keypoints(&data.gray, &HarrisOptions::default())
                .into_iter()
                .map(|c| Detection {
                    position_px: c.position_px,
                    radius_px: f32::NAN,
                })
                .collect(),
        )),
        (None, PointTask::Blobs) => Ok(Some(
            detect_blobs(&data.gray, &BlobOptions::default())
                .into_iter()
                .map(|b| Detection {
                    position_px: b.position_px,
                    radius_px: b.radius_px,
                })
                .collect(),
        )),
        (Some(pred), PointTask::Corners) => {
            let rows = read_csv_columns(&pred.join(key).join("corners.csv"), &["x", "y"], &["score"])?;
            Ok(rows.map(|r| {
                r.iter()
                    .map(|v| Detection {
                        position_px: Vec2::new(v[0] as f32, v[1] as f32),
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
                        position_px: Vec2::new(v[0] as f32, v[1] as f32),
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
        .filter(|d| !data.at(textured, d.position_px) || matches_truth(d))
        .collect()
}

/// A blob corresponds to a truth disc when their circles overlap with IoU at least this
/// (overlap error at most 50 %, Mikolajczyk et al. 2005).
pub const BLOB_MIN_IOU: f64 = 0.5;

fn circle(centre_px: Vec2, radius_px: f32) -> Circle {
    Circle {
        centre_px: centre_px.as_dvec2(),
        radius_px: radius_px as f64,
    }
}

/// `camsim eval corners` and `camsim eval blobs` (see the module docs): camsim's Harris or
/// LoG detector, or `corners.csv` / `blobs.csv` predictions.
#[derive(Clone, Copy, Debug)]
pub struct Points {
    /// Which of the two.
    pub kind: PointTask,
}

impl Points {
    /// `camsim eval corners`.
    pub const CORNERS: Points = Points {
        kind: PointTask::Corners,
    };
    /// `camsim eval blobs`.
    pub const BLOBS: Points = Points { kind: PointTask::Blobs };
}

/// The running totals of [`Points`].
#[derive(Debug, Default)]
pub struct PointsState {
    match_options: PointMatchOptions,
    rep_options: RepeatabilityOptions,
    /// Detection scores per matching radius of `match_options`.
    totals: Vec<PointDetectionScore>,
    /// Blobs: relative radius errors, centre errors over the radius and IoUs of the matches.
    scale_errors: Vec<f64>,
    centre_errors: Vec<f64>,
    ious: Vec<f64>,
    region_counts: PrCounts,
    /// Detections on textured surfaces left out of precision.
    ignored: usize,
    /// Repeatability: correspondences, the sum of the smaller visible counts, per-pair values.
    corr: usize,
    denom: usize,
    rep_values: Vec<f64>,
}

impl Task for Points {
    type Frame = Vec<Vec2>;
    type State = PointsState;

    fn info(&self) -> TaskInfo {
        match self.kind {
            PointTask::Corners => TaskInfo {
                name: "corners",
                summary: "Corner detections vs the visible keypoints (precision, recall, repeatability)",
                algorithm: "harris",
                prediction_file: "corners.csv",
                missing_note: "frame(s) had no corners file: scored as no detections",
                walk: Walk::FramesAndPairs,
                one_file: false,
                methods: &[],
                alternative_files: &[],
            },
            PointTask::Blobs => TaskInfo {
                name: "blobs",
                summary: "Blob detections vs disc-like objects (position and scale)",
                algorithm: "blob (scale-normalised LoG)",
                prediction_file: "blobs.csv",
                missing_note: "frame(s) had no blobs file: scored as no detections",
                walk: Walk::FramesAndPairs,
                one_file: false,
                methods: &[],
                alternative_files: &[],
            },
        }
    }

    fn frame(
        &self,
        cx: &mut Context<'_>,
        state: &mut PointsState,
        index: usize,
        frame: &EvalFrame,
        data: &FrameData,
    ) -> Result<Vec<Vec2>> {
        let task = self.kind;
        let dets = detect(task, data, &frame.key, cx.predictions())?.unwrap_or_else(|| {
            cx.missing();
            Vec::new()
        });
        let (truth, truth_radius): (Vec<Vec2>, Vec<f32>) = match task {
            PointTask::Corners => data.visible_keypoints().into_iter().map(|p| (p, f32::NAN)).unzip(),
            PointTask::Blobs => truth_discs(data)
                .into_iter()
                .map(|d| (d.centre_px, d.radius_px))
                .unzip(),
        };
        let textured = data.textured_mask();
        let radius_max = *state.match_options.radii_px.last().unwrap_or(&3.0) as f32;
        let truth_circles: Vec<Circle> = truth.iter().zip(&truth_radius).map(|(t, r)| circle(*t, *r)).collect();
        let kept = match task {
            PointTask::Corners => scorable(&dets, &textured, data, |d| {
                truth
                    .iter()
                    .any(|t| (t.x - d.position_px.x).hypot(t.y - d.position_px.y) <= radius_max)
            }),
            PointTask::Blobs => scorable(&dets, &textured, data, |d| {
                truth_circles
                    .iter()
                    .any(|t| circle_iou(circle(d.position_px, d.radius_px), *t) >= BLOB_MIN_IOU)
            }),
        };
        state.ignored += dets.len() - kept.len();
        let points: Vec<Vec2> = kept.iter().map(|d| d.position_px).collect();
        for (k, &r) in state.match_options.radii_px.iter().enumerate() {
            let s = score_points(&points, &truth, r, &state.match_options.histogram_edges_px);
            if state.totals.len() <= k {
                state.totals.push(s);
            } else {
                state.totals[k].merge(&s);
            }
        }
        let m = match task {
            PointTask::Corners => match_points_within(&points, &truth, radius_max as f64).0,
            PointTask::Blobs => {
                let circles: Vec<Circle> = kept.iter().map(|d| circle(d.position_px, d.radius_px)).collect();
                let r = score_regions(&circles, &truth_circles, BLOB_MIN_IOU);
                state.region_counts.add(&r.counts);
                for &(p, t, iou) in &r.pairs {
                    let rt = truth_radius[t];
                    state.scale_errors.push(((kept[p].radius_px - rt) / rt) as f64);
                    let (pp, tp) = (kept[p].position_px, truth[t]);
                    state
                        .centre_errors
                        .push((pp.x - tp.x).hypot(pp.y - tp.y) as f64 / rt as f64);
                    state.ious.push(iou);
                }
                r.matching
            }
        };
        if cx.wants_overlay(index) {
            let o = overlay(data, &truth, &truth_radius, &kept, &m);
            cx.save_overlay(&frame.key, &o)?;
        }
        Ok(dets.iter().map(|d| d.position_px).collect())
    }

    fn pair(
        &self,
        _: &mut Context<'_>,
        state: &mut PointsState,
        _: usize,
        (_, da, pa): Visit<'_, Vec<Vec2>>,
        (_, db, pb): Visit<'_, Vec<Vec2>>,
    ) -> Result<()> {
        let r = repeatability(
            pa,
            pb,
            (da.width, da.height),
            (db.width, db.height),
            |p| da.forward_map(p),
            |p| db.backward_map(p),
            &state.rep_options,
        );
        state.corr += r.correspondences;
        state.denom += r.visible_a.min(r.visible_b);
        state.rep_values.push(r.repeatability);
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: PointsState) -> Result<Scores> {
        let name = Task::info(self).name;
        let ignored = state.ignored;
        cx.note(format!(
            "{ignored} detection(s) on textured surfaces matched no truth point and were left out of precision (texture features are not in the mesh truth)"
        ));
        let repeat = if state.denom > 0 {
            state.corr as f64 / state.denom as f64
        } else {
            f64::NAN
        };
        let at3 = state.totals.iter().find(|s| (s.radius_px - 3.0).abs() < 1e-9);
        let mut table = detection_rows(&state.totals);
        if let Some(s) = at3 {
            let hist: Vec<(f64, f64)> = s
                .histogram
                .iter()
                .enumerate()
                .map(|(i, &c)| (0.5 * (s.histogram_edges_px[i] + s.histogram_edges_px[i + 1]), c as f64))
                .collect();
            if hist.iter().any(|h| h.1 > 0.0) {
                cx.write_file("error_histogram.png", |path| plot_histogram(path, name, hist))?;
            }
        }
        let rep_pairs = state.rep_values.len();
        table.push((
            format!(
                "repeatability within {} px ({rep_pairs} pairs)",
                state.rep_options.eps_px
            ),
            fmt3(repeat),
        ));
        let region = state.region_counts.score();
        if self.kind == PointTask::Blobs {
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
                    fmt3(mean_abs(&state.ious)),
                    fmt3(mean_abs(&state.scale_errors)),
                    fmt3(mean_abs(&state.centre_errors))
                ),
            ));
        }
        let headline = match self.kind {
            PointTask::Corners => {
                let s = at3.cloned().unwrap_or_default();
                Headline {
                    name: "f_at_3px".into(),
                    value: s.f,
                    count: s.counts.truth.max(s.counts.pred),
                }
            }
            PointTask::Blobs => Headline {
                name: "f_at_iou_0.5".into(),
                value: region.f,
                count: state.region_counts.truth.max(state.region_counts.pred),
            },
        };
        Ok(Scores {
            headline,
            metrics: metrics(&state, repeat),
            table,
        })
    }
}

/// The overlay of a frame: truth points (circles) green when found, red when missed;
/// scored detections (crosses, and circles for blobs) green when matched, yellow otherwise.
fn overlay(data: &FrameData, truth: &[Vec2], truth_radius: &[f32], kept: &[Detection], m: &Matching) -> Overlay {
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
        o.cross(d.position_px, 2.0, color);
        if d.radius_px.is_finite() {
            o.circle(d.position_px, d.radius_px, color);
        }
    }
    o
}

/// The table rows of the detection scores: precision / recall / F per radius, then at 3 px
/// the localisation error and the counts.
fn detection_rows(totals: &[PointDetectionScore]) -> Vec<(String, String)> {
    let mut table = Vec::new();
    for s in totals {
        table.push((
            format!("precision / recall / F within {} px", s.radius_px),
            format!("{} / {} / {}", fmt3(s.precision), fmt3(s.recall), fmt3(s.f)),
        ));
    }
    if let Some(s) = totals.iter().find(|s| (s.radius_px - 3.0).abs() < 1e-9) {
        table.push((
            "localisation error of matches within 3 px: mean / RMS (px)".into(),
            format!("{} / {}", fmt3(s.mean_error_px), fmt3(s.rms_error_px)),
        ));
        table.push((
            "truth points / detections scored".into(),
            format!("{} / {}", s.counts.truth, s.counts.pred),
        ));
    }
    table
}

/// `error_histogram.png`: the localisation errors of the matches within 3 px.
fn plot_histogram(path: &Path, name: &str, hist: Vec<(f64, f64)>) -> Result<()> {
    plot_png(
        path,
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
    )
}

/// The mean of `|v|`, NaN for none.
fn mean_abs(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().map(|e| e.abs()).sum::<f64>() / v.len() as f64
    }
}

/// `metrics.json`'s figures (`repeat`: the repeatability over all pairs).
fn metrics(state: &PointsState, repeat: f64) -> serde_json::Value {
    let (region_counts, rep_options) = (&state.region_counts, &state.rep_options);
    let region = region_counts.score();
    json!({
        "radii": state.totals.iter().map(|s| json!({
            "radius_px": s.radius_px, "precision": s.precision, "recall": s.recall, "f": s.f,
            "matched": s.counts.matched_pred, "detections": s.counts.pred, "truth": s.counts.truth,
            "mean_error_px": s.mean_error_px, "rms_error_px": s.rms_error_px,
            "histogram_edges_px": s.histogram_edges_px, "histogram": s.histogram,
        })).collect::<Vec<_>>(),
        "ignored_on_texture": state.ignored,
        "repeatability": {"eps_px": rep_options.eps_px, "value": repeat, "pairs": state.rep_values.len(), "per_pair": state.rep_values, "correspondences": state.corr},
        "scale_error": {"mean_abs_relative": mean_abs(&state.scale_errors), "matches": state.scale_errors.len()},
        "regions": {"min_iou": BLOB_MIN_IOU, "precision": region.precision, "recall": region.recall, "f": region.f,
                    "matched": region_counts.matched_pred, "detections": region_counts.pred, "truth": region_counts.truth,
                    "mean_iou": mean_abs(&state.ious), "mean_centre_error_over_radius": mean_abs(&state.centre_errors)},
    })
}
