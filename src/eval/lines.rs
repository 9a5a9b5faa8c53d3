//! `camsim eval lines`: infinite lines against the visible straight edges of the truth.
//!
//! The truth lines are the supporting lines of the visible line segments of `labels.json`
//! (the meshes' feature edges, clipped by occlusion) that are at least 20 px long, collinear
//! segments merged into one line. A predicted line `x cos(theta) + y sin(theta) = rho` matches
//! a truth line one-to-one with `|dtheta| <= 1 deg` and `|drho| <= 2 px`: precision, recall,
//! F and the mean errors of the matches. camsim's detector ([`LineDetectorOptions`]) is its
//! Canny edges (sigma 1.5 px, hysteresis 0.01 / 0.02 grey levels per pixel) voting in its Hough
//! transform (1 px, 1 deg bins, non-maximum suppression over 9 x 9 cells), each peak's support
//! limited to its heaviest run of edge points with no gap over 3 px (as OpenCV's
//! `HoughLinesP` `maxLineGap`) and refined by a total-least-squares fit to that run, with the
//! vote threshold scaled with the image diagonal (40 votes at 320 x 240). The defaults were
//! chosen on four generated training datasets and checked on four held-out ones
//! (`bench/tune_lines.rs`, `docs/evaluation.md`).

use serde_json::json;

use super::dataset::{EvalFrame, FrameData};
use super::predictions::{LinesFile, read_json};
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::Result;
use crate::metrics::lines::{LineMatchOptions, PolarLine, Segment, evaluate_lines};
use crate::metrics::pr::PrCounts;
use crate::report::overlay::{FALSE_ALARM, HIT, MISS, Overlay, TRUTH};
use crate::vision::canny::{CannyOptions, canny};
use crate::vision::gray::GrayImage;
use crate::vision::hough::{HoughOptions, PeakRefinement, hough_lines};

/// Truth segments shorter than this are left out, pixels.
pub const MIN_SEGMENT_PX: f64 = 20.0;

/// Hough vote threshold at 320 x 240, scaled with the image diagonal (the default of
/// [`LineDetectorOptions::votes_at_320x240`]).
pub const VOTES_AT_320X240: f32 = 40.0;

/// camsim's line detector as `camsim eval lines` runs it: Canny, then the Hough transform with
/// the vote threshold scaled with the image diagonal. The defaults were chosen on a training
/// set of generated datasets and checked on held-out ones (`bench/tune_lines.rs`,
/// `docs/evaluation.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct LineDetectorOptions {
    /// Canny's options (sigma in px, thresholds in grey levels per pixel).
    pub canny: CannyOptions,
    /// Hough vote threshold at a 320 x 240 image (diagonal 400 px), scaled with the diagonal:
    /// `votes_at_320x240 * hypot(W, H) / 400` edge pixels.
    pub votes_at_320x240: f32,
    /// The Hough transform's other options (`vote_threshold` is set from the above).
    pub hough: HoughOptions,
}

impl Default for LineDetectorOptions {
    fn default() -> Self {
        Self {
            canny: CannyOptions {
                sigma_px: 1.5,
                low_threshold: 0.01,
                high_threshold: 0.02,
                ..Default::default()
            },
            votes_at_320x240: VOTES_AT_320X240,
            hough: HoughOptions {
                refinement: PeakRefinement::LeastSquares,
                nms_radius_bins: 4,
                max_gap_px: Some(3.0),
                ..Default::default()
            },
        }
    }
}

/// camsim's lines of a frame with the default [`LineDetectorOptions`].
pub fn camsim_lines(data: &FrameData) -> Vec<PolarLine> {
    detect_lines(&data.gray, &LineDetectorOptions::default())
}

/// Lines of a grey image (values in `[0, 1]`) with `options`.
pub fn detect_lines(gray: &GrayImage, options: &LineDetectorOptions) -> Vec<PolarLine> {
    let edges = canny(gray, &options.canny);
    detect_lines_in_edges(&edges, options)
}

/// The Hough step of [`detect_lines`] on a Canny edge map already computed with
/// `options.canny` (so a parameter search can reuse one edge map for many vote thresholds).
pub fn detect_lines_in_edges(edges: &GrayImage, options: &LineDetectorOptions) -> Vec<PolarLine> {
    let diagonal = (edges.width as f32).hypot(edges.height as f32);
    let hough = HoughOptions {
        vote_threshold: options.votes_at_320x240 * diagonal / 400.0,
        ..options.hough.clone()
    };
    hough_lines(edges, &hough)
        .into_iter()
        .map(|l| PolarLine {
            rho_px: l.rho_px as f64,
            theta_rad: l.theta_rad as f64,
        })
        .collect()
}

/// The truth segments of a frame, at least [`MIN_SEGMENT_PX`] long.
pub fn truth_segments(data: &FrameData) -> Vec<Segment> {
    data.objects
        .iter()
        .flat_map(|o| o.lines.iter())
        .map(|[[x1, y1], [x2, y2]]| Segment::from([*x1 as f64, *y1 as f64, *x2 as f64, *y2 as f64]))
        .filter(|s| s.length_px() >= MIN_SEGMENT_PX)
        .collect()
}

/// `camsim eval lines`: camsim's line detector ([`camsim_lines`]) or `lines.json`
/// predictions against the truth lines ([`truth_segments`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Lines;

/// The running totals of [`Lines`].
#[derive(Debug, Default)]
pub struct LinesState {
    match_options: LineMatchOptions,
    counts: PrCounts,
    /// Sums of |dtheta| (deg) and |drho| (px) over the matches, and their number.
    dtheta_sum: f64,
    drho_sum: f64,
    matches: usize,
}

impl Task for Lines {
    type Frame = ();
    type State = LinesState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "lines",
            summary: "Infinite lines vs the visible straight edges (precision, recall)",
            algorithm: "canny + hough",
            prediction_file: "lines.json",
            missing_note: "frame(s) had no lines.json: scored as no lines",
            walk: Walk::Frames,
            one_file: false,
            methods: &[],
            alternative_files: &[],
        }
    }

    fn frame(
        &self,
        cx: &mut Context<'_>,
        state: &mut LinesState,
        index: usize,
        frame: &EvalFrame,
        data: &FrameData,
    ) -> Result<()> {
        let predicted = match cx.prediction_path(&frame.key, "lines.json") {
            None => camsim_lines(data),
            Some(path) => {
                let file: Option<LinesFile> = read_json(&path, "a lines file")?;
                if file.is_none() {
                    cx.missing();
                }
                file.map(|f| {
                    f.lines
                        .iter()
                        .map(|l| PolarLine {
                            rho_px: l.rho_px,
                            theta_rad: l.theta_rad,
                        })
                        .collect()
                })
                .unwrap_or_default()
            }
        };
        let segments = truth_segments(data);
        let score = evaluate_lines(&predicted, &segments, &state.match_options);
        state.counts.add(&score.counts);
        state.dtheta_sum += score.mean_dtheta_deg * score.counts.matched_pred as f64;
        state.drho_sum += score.mean_drho_px * score.counts.matched_pred as f64;
        state.matches += score.counts.matched_pred;
        if cx.wants_overlay(index) {
            let mut o = Overlay::from_rgb(data.width, data.height, &data.rgb);
            let hit_pred: Vec<bool> = (0..predicted.len())
                .map(|i| score.pairs.iter().any(|p| p.0 == i))
                .collect();
            let hit_truth: Vec<bool> = (0..score.truth_lines.len())
                .map(|t| score.pairs.iter().any(|p| p.1 == t))
                .collect();
            for (l, hit) in predicted.iter().zip(&hit_pred) {
                o.hough_line(
                    l.rho_px as f32,
                    l.theta_rad as f32,
                    if *hit { HIT } else { FALSE_ALARM },
                );
            }
            for (t, found) in score.truth_lines.iter().zip(&hit_truth) {
                for &si in &t.segments {
                    let s = segments[si];
                    o.line(s.a.as_vec2(), s.b.as_vec2(), if *found { TRUTH } else { MISS });
                }
            }
            cx.save_overlay(&frame.key, &o)?;
        }
        Ok(())
    }

    fn finish(&self, _: &mut Context<'_>, state: LinesState) -> Result<Scores> {
        let LinesState {
            match_options,
            counts,
            dtheta_sum,
            drho_sum,
            matches,
        } = state;
        let s = counts.score();
        let mean = |sum: f64| if matches > 0 { sum / matches as f64 } else { f64::NAN };
        let table = vec![
            (
                "precision / recall / F".to_string(),
                format!("{} / {} / {}", fmt3(s.precision), fmt3(s.recall), fmt3(s.f)),
            ),
            (
                "truth lines / predicted lines / matched".into(),
                format!("{} / {} / {}", counts.truth, counts.pred, counts.matched_pred),
            ),
            (
                "mean |dtheta| (deg) / mean |drho| (px) of matches".into(),
                format!("{} / {}", fmt3(mean(dtheta_sum)), fmt3(mean(drho_sum))),
            ),
        ];
        let metrics = json!({
            "precision": s.precision, "recall": s.recall, "f": s.f,
            "truth_lines": counts.truth, "predicted_lines": counts.pred, "matched": counts.matched_pred,
            "mean_dtheta_deg": mean(dtheta_sum), "mean_drho_px": mean(drho_sum),
            "max_dtheta_deg": match_options.max_dtheta_deg, "max_drho_px": match_options.max_drho_px,
            "min_segment_px": MIN_SEGMENT_PX,
        });
        Ok(Scores {
            headline: Headline {
                name: "f".into(),
                value: s.f,
                count: counts.truth.max(counts.pred),
            },
            metrics,
            table,
        })
    }
}
