//! `camsim eval tracks`: point tracks through each sequence against the track truth that
//! `camsim render` and `camsim generate` write beside its frames (`tracks.npz`, TAP-Vid's
//! layout: each query point followed to every frame through its surface point, with occlusion
//! from a ray test; see `docs/ground-truth.md`).
//!
//! Scored with TAP-Vid's metrics ([`crate::metrics::tracking::tapvid_metrics`]: occlusion
//! accuracy, position accuracy within 1, 2, 4, 8, 16 px and their mean `delta_avg`, Average
//! Jaccard) in the "first" protocol (the frames after each query frame), in the frames' own
//! pixels and also on TAP-Vid's 256 x 256 grid, averaged over sequences as the benchmark does;
//! the classic KLT figures pooled over all tracks (survival curve, median track length, drift,
//! false-track rate); and position accuracy broken down by the point's image motion, its
//! motion-blur length and its distance from the camera (from the truth's `blur_px` and
//! `depth_m`).
//!
//! Predictions: `PRED/SEQUENCE/tracks.npz` with `tracks` [N, T, 2] (x, y in pixels, top-left
//! pixel centre at (0, 0)) and `occluded` [N, T] for the truth's N query points in its order
//! (TAP-Vid's prediction layout); a sequence without one is scored as every point lost.
//! camsim's method is the KLT tracker ([`crate::vision::klt::track_queries`]) started at each
//! query point.

use std::path::Path;

use glam::Vec2;
use serde_json::json;

use super::dataset::{EvalFrame, EvalSequence, FrameData};
use super::predictions::bad_prediction;
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::{Error, Result};
use crate::frame::names::TRACKS_NPZ;
use crate::metrics::tracking::{
    KLT_LOST_THRESHOLD_PX, KltOptions as KltScoring, KltTotals, TapVidMetrics, TapVidOptions, TrackError, Tracks,
    mean_over_videos, tapvid_metrics,
};
use crate::metrics::tracking_breakdown::{BucketAccuracy, BucketTotals, breakdown_options, image_speed_px};
use crate::report::overlay::{HIT, MISS, Overlay};
use crate::report::plot::{Scale, Series, plot_png};
use crate::truth::tracks::TrackTruth;
use crate::truth::tracks_npz::{read_predicted_tracks, read_tracks_npz};
use crate::vision::gray::GrayImage;
use crate::vision::klt::{KltOptions, track_queries};

/// Bucket edges of the breakdown by image motion, px/frame.
const MOTION_EDGES_PX: [f64; 3] = [1.0, 4.0, 16.0];
/// Bucket edges of the breakdown by motion-blur length over the exposure, px.
const BLUR_EDGES_PX: [f64; 3] = [0.5, 2.0, 8.0];
/// Bucket edges of the breakdown by planar depth, metres.
const DISTANCE_EDGES_M: [f64; 4] = [2.0, 5.0, 10.0, 20.0];

/// `camsim eval tracks`: camsim's KLT or `tracks.npz` predictions against the track truth.
#[derive(Clone, Copy, Debug, Default)]
pub struct TracksTask;

/// What the task keeps of a frame: its grey image (when camsim's tracker runs) and its
/// colours (for the overlay).
#[derive(Debug)]
pub struct TrackFrame {
    gray: Option<GrayImage>,
    rgb: Vec<u8>,
    width: usize,
    height: usize,
}

/// The running totals of [`TracksTask`].
#[derive(Debug)]
pub struct TracksState {
    videos: Vec<TapVidMetrics>,
    videos_256: Vec<TapVidMetrics>,
    klt: KltTotals,
    by_motion: BucketTotals,
    by_blur: BucketTotals,
    by_distance: BucketTotals,
    per_video: Vec<serde_json::Value>,
}

impl Default for TracksState {
    fn default() -> Self {
        let options = breakdown_options();
        Self {
            videos: Vec::new(),
            videos_256: Vec::new(),
            klt: KltTotals::new(&KltScoring::default()),
            by_motion: BucketTotals::new(&MOTION_EDGES_PX, &options),
            by_blur: BucketTotals::new(&BLUR_EDGES_PX, &options),
            by_distance: BucketTotals::new(&DISTANCE_EDGES_M, &options),
            per_video: Vec::new(),
        }
    }
}

impl Task for TracksTask {
    type Frame = TrackFrame;
    type State = TracksState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "tracks",
            summary: "Point tracks through each sequence vs the track truth (TAP-Vid Average Jaccard, delta_avg, occlusion accuracy; KLT survival)",
            algorithm: "klt (pyramidal lucas-kanade with a forward-backward check)",
            prediction_file: TRACKS_NPZ,
            alternative_files: &[],
            missing_note: "sequence(s) had no tracks.npz: scored as every point lost",
            walk: Walk::Sequences,
            one_file: false,
            methods: &[],
        }
    }

    fn frame(
        &self,
        cx: &mut Context<'_>,
        _: &mut TracksState,
        _: usize,
        _: &EvalFrame,
        data: &FrameData,
    ) -> Result<TrackFrame> {
        Ok(TrackFrame {
            gray: cx.predictions().is_none().then(|| data.gray.clone()),
            rgb: data.rgb.clone(),
            width: data.width,
            height: data.height,
        })
    }

    fn sequence(
        &self,
        cx: &mut Context<'_>,
        state: &mut TracksState,
        index: usize,
        sequence: &EvalSequence,
        frames: Vec<TrackFrame>,
    ) -> Result<()> {
        let truth_path = sequence.dir.join(TRACKS_NPZ);
        if !truth_path.exists() {
            return Err(Error::Usage(format!(
                "{}: no track truth (the sequence's {TRACKS_NPZ}, written by camsim render and camsim generate; \
                 render the sequence again to add it)",
                truth_path.display()
            )));
        }
        let truth = read_tracks_npz(&truth_path)?;
        let (n, t) = (truth.tracks.len(), frames.len());
        if truth.tracks.points.first().is_some_and(|p| p.len() != t) {
            return Err(Error::Format {
                path: truth_path.clone(),
                message: format!(
                    "`tracks` has {} frames but the sequence {} has {t}",
                    truth.tracks.points[0].len(),
                    sequence.display_key()
                ),
            });
        }
        let query: Vec<usize> = truth.query_points.iter().map(|q| q.frame).collect();
        let pred = predicted_tracks(cx, sequence, &truth, &frames)?;
        let located = |e: TrackError| Error::Usage(format!("{}: {e}", sequence.dir.display()));
        let (w, h) = (frames[0].width as u32, frames[0].height as u32);
        let video = tapvid_metrics(&truth.tracks, &pred, &query, &TapVidOptions::default()).map_err(located)?;
        let video_256 = tapvid_metrics(&truth.tracks, &pred, &query, &TapVidOptions::at_256(w, h)).map_err(located)?;
        state.klt.add(&truth.tracks, &pred, &query).map_err(located)?;
        let speed = image_speed_px(&truth.tracks);
        state
            .by_motion
            .add(&truth.tracks, &pred, &query, &speed)
            .map_err(located)?;
        state
            .by_blur
            .add(&truth.tracks, &pred, &query, &truth.blur_px)
            .map_err(located)?;
        state
            .by_distance
            .add(&truth.tracks, &pred, &query, &truth.depth_m)
            .map_err(located)?;
        state.per_video.push(json!({
            "sequence": sequence.display_key(),
            "points": n,
            "frames": t,
            "average_jaccard": video.average_jaccard,
            "delta_avg": video.delta_avg,
            "occlusion_accuracy": video.occlusion_accuracy,
        }));
        state.videos.push(video);
        state.videos_256.push(video_256);
        if cx.wants_overlay(index)
            && let Some(last) = frames.last()
        {
            let overlay = track_overlay(last, &truth, &pred);
            let key = if sequence.key.is_empty() {
                "sequence"
            } else {
                &sequence.key
            };
            cx.save_overlay(key, &overlay)?;
        }
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: TracksState) -> Result<Scores> {
        let empty = TapVidMetrics {
            occlusion_accuracy: None,
            thresholds_px: TapVidOptions::default().thresholds_px,
            pts_within: vec![None; 5],
            delta_avg: None,
            jaccard: vec![None; 5],
            average_jaccard: None,
            evaluated_points: 0,
            visible_points: 0,
        };
        let m = mean_over_videos(&state.videos).unwrap_or_else(|| empty.clone());
        let m256 = mean_over_videos(&state.videos_256).unwrap_or(empty);
        let klt = state.klt.figures();
        let breakdowns = [
            ("by_motion_px_per_frame", state.by_motion.buckets()),
            ("by_blur_px", state.by_blur.buckets()),
            ("by_distance_m", state.by_distance.buckets()),
        ];
        if !klt.frames_since_query.is_empty() {
            cx.write_file("survival.png", |p| plot_survival(p, &klt))?;
            cx.write_file("drift.png", |p| plot_drift(p, &klt))?;
        }
        if m.visible_points > 0 {
            cx.write_file("accuracy_vs_threshold.png", |p| plot_accuracy(p, &m, &m256))?;
        }
        let opt = |v: Option<f64>| v.map_or_else(|| "n/a".to_string(), fmt3);
        let mut table = vec![
            ("average_jaccard (TAP-Vid, first)".to_string(), opt(m.average_jaccard)),
            ("delta_avg (< 1, 2, 4, 8, 16 px)".into(), opt(m.delta_avg)),
            ("occlusion_accuracy".into(), opt(m.occlusion_accuracy)),
            (
                "average_jaccard / delta_avg at 256 x 256".into(),
                format!("{} / {}", opt(m256.average_jaccard), opt(m256.delta_avg)),
            ),
            (
                format!("survival at the last frame (within {KLT_LOST_THRESHOLD_PX} px)"),
                opt(klt.survival.last().copied().flatten()),
            ),
            ("median track length (frames)".into(), opt(klt.median_track_length)),
            ("false-track rate".into(), opt(klt.false_track_rate)),
            (
                "sequences / evaluated points".into(),
                format!("{} / {}", state.videos.len(), m.evaluated_points),
            ),
        ];
        for (name, buckets) in &breakdowns {
            table.push((format!("delta_avg {name}"), bucket_row(buckets)));
        }
        let mut metrics = json!({
            "average_jaccard": m.average_jaccard,
            "delta_avg": m.delta_avg,
            "occlusion_accuracy": m.occlusion_accuracy,
            "thresholds_px": m.thresholds_px,
            "pts_within": m.pts_within,
            "jaccard": m.jaccard,
            "evaluated_points": m.evaluated_points,
            "visible_points": m.visible_points,
            "at_256": {"average_jaccard": m256.average_jaccard, "delta_avg": m256.delta_avg,
                       "occlusion_accuracy": m256.occlusion_accuracy},
            "survival": klt.survival,
            "survival_ceiling": klt.survival_ceiling,
            "frames_since_query": klt.frames_since_query,
            "tracks_at": klt.tracks_at,
            "median_track_length": klt.median_track_length,
            "drift_px": klt.drift_px,
            "false_track_rate": klt.false_track_rate,
            "lost_threshold_px": KLT_LOST_THRESHOLD_PX,
            "sequences": state.per_video,
        });
        if let Some(o) = metrics.as_object_mut() {
            for (name, buckets) in breakdowns {
                o.insert(name.into(), serde_json::to_value(buckets).unwrap_or_default());
            }
        }
        Ok(Scores {
            headline: Headline {
                name: "average_jaccard".into(),
                value: m.average_jaccard.unwrap_or(0.0),
                count: m.evaluated_points,
            },
            metrics,
            table,
        })
    }
}

/// The predictions of `sequence`: the folder's `tracks.npz`, all lost when it has none, or
/// camsim's KLT from the truth's query points.
fn predicted_tracks(
    cx: &mut Context<'_>,
    sequence: &EvalSequence,
    truth: &TrackTruth,
    frames: &[TrackFrame],
) -> Result<Tracks> {
    let (n, t) = (truth.tracks.len(), frames.len());
    if let Some(path) = cx.prediction_path(&sequence.key, TRACKS_NPZ) {
        if !path.exists() {
            cx.missing();
            return Ok(Tracks {
                points: vec![vec![Vec2::NAN; t]; n],
                occluded: vec![vec![true; t]; n],
            });
        }
        return read_predicted_tracks(&path, n, t).map_err(bad_prediction);
    }
    let grays: Vec<GrayImage> = frames.iter().filter_map(|f| f.gray.clone()).collect();
    let queries: Vec<(usize, Vec2)> = truth.query_points.iter().map(|q| (q.frame, q.position_px)).collect();
    let tracked = track_queries(&grays, &queries, &KltOptions::default());
    Ok(Tracks {
        points: tracked.points_px,
        occluded: tracked.lost,
    })
}

/// The last frame with every track's path from its query frame: green where the track is
/// within [`KLT_LOST_THRESHOLD_PX`] of its truth point, red where it is lost (predicted hidden
/// while visible, or too far), and a circle at its last predicted-visible position.
fn track_overlay(last: &TrackFrame, truth: &TrackTruth, pred: &Tracks) -> Overlay {
    let mut o = Overlay::from_rgb(last.width, last.height, &last.rgb);
    let limit = KLT_LOST_THRESHOLD_PX;
    for (n, q) in truth.query_points.iter().enumerate() {
        let (p, gt) = (&pred.points[n], &truth.tracks.points[n]);
        let ok = |t: usize| !pred.occluded[n][t] && !truth.tracks.occluded[n][t] && p[t].distance(gt[t]) < limit;
        let mut previous: Option<usize> = (!pred.occluded[n][q.frame]).then_some(q.frame);
        for t in q.frame + 1..p.len() {
            if pred.occluded[n][t] || !p[t].is_finite() {
                continue;
            }
            if let Some(s) = previous {
                o.line(p[s], p[t], if ok(t) { HIT } else { MISS });
            }
            previous = Some(t);
        }
        if let Some(s) = previous {
            o.circle(p[s], 2.5, if ok(s) { HIT } else { MISS });
        }
    }
    o
}

/// `delta_avg` per bucket as one table cell: `[0, 1): 0.912 (n = 300); ...`.
fn bucket_row(buckets: &[BucketAccuracy]) -> String {
    buckets
        .iter()
        .map(|b| {
            let upper = b.upper.map_or_else(|| "inf".to_string(), |u| u.to_string());
            let v = b.delta_avg.map_or_else(|| "n/a".to_string(), fmt3);
            format!("[{}, {upper}): {v} (n = {})", b.lower, b.points)
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn per_k(k: &[usize], values: &[Option<f64>]) -> Vec<(f64, f64)> {
    k.iter()
        .zip(values)
        .filter_map(|(&k, v)| Some((k as f64, (*v)?)))
        .collect()
}

fn plot_survival(path: &Path, klt: &crate::metrics::tracking::KltFigures) -> Result<()> {
    plot_png(
        path,
        "Track survival",
        "frames since the query frame",
        &format!("fraction alive (within {KLT_LOST_THRESHOLD_PX} px)"),
        &[
            Series {
                name: "tracker".into(),
                points: per_k(&klt.frames_since_query, &klt.survival),
                color: (30, 90, 200),
                line: true,
            },
            Series {
                name: "truth visible throughout (ceiling)".into(),
                points: per_k(&klt.frames_since_query, &klt.survival_ceiling),
                color: (150, 150, 150),
                line: true,
            },
        ],
        Scale::Linear,
        Scale::Linear,
        (720, 480),
    )
}

fn plot_drift(path: &Path, klt: &crate::metrics::tracking::KltFigures) -> Result<()> {
    plot_png(
        path,
        "Drift",
        "frames since the query frame",
        "mean error of visible tracks (px)",
        &[Series {
            name: "mean error".into(),
            points: per_k(&klt.frames_since_query, &klt.drift_px),
            color: (200, 60, 40),
            line: true,
        }],
        Scale::Linear,
        Scale::Linear,
        (720, 480),
    )
}

fn plot_accuracy(path: &Path, m: &TapVidMetrics, m256: &TapVidMetrics) -> Result<()> {
    let series = |name: &str, v: &TapVidMetrics, color| Series {
        name: name.into(),
        points: v
            .thresholds_px
            .iter()
            .zip(&v.pts_within)
            .filter_map(|(&d, w)| Some((f64::from(d), (*w)?)))
            .collect(),
        color,
        line: true,
    };
    plot_png(
        path,
        "Position accuracy vs threshold",
        "threshold (px)",
        "fraction of visible points within",
        &[
            series("frame pixels", m, (30, 90, 200)),
            series("256 x 256 (TAP-Vid)", m256, (200, 120, 30)),
        ],
        Scale::Log,
        Scale::Linear,
        (720, 480),
    )
}
