//! `camsim eval homography`: the plane homographies between consecutive frames. For each
//! planar object with a truth `homography_to_next`, the homography estimated from the
//! matches on its visible mask (RANSAC, 3 px, normalised DLT refit), its mean corner error
//! over the corners of the object's visible box, and the fraction of (pair, object) cases
//! under 1, 3 and 5 px (the homography-estimation table of SuperPoint, DeTone et al. 2018).
//! For camsim's own estimate, RANSAC's inliers are also scored against the truth inlier set
//! (matches the truth homography carries to within 3 px).
//!
//! camsim's matches are those of [`super::matches`]: SIFT (Lowe 2004) with the
//! nearest-neighbour ratio test at 0.8.

use std::path::Path;

use glam::{DVec2, Vec2};
use serde_json::json;

use super::dataset::{EvalFrame, FrameData, Visit};
use super::matches::{MISSING_NOTE, PairMatches, camsim_matches, sift_features};
use super::predictions::{HomographyFile, read_json};
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::Result;
use crate::geometry::Homography as H;
use crate::metrics::geometry::{
    HomographyAccuracy, HomographyAccuracyOptions, MatchEvalOptions, corner_error, homography_accuracy, inlier_counts,
    seed_summary,
};
use crate::metrics::pr::PrCounts;
use crate::report::overlay::{FALSE_ALARM, HIT, Overlay, TRUTH};
use crate::report::plot::{Scale, Series, plot_png};
use crate::truth::labels::ObjectTruth;
use crate::vision::ransac::{PointMatch, RansacOptions, ransac};
use crate::vision::sift::SiftFeature;

/// RANSAC is rerun with this many seeds per case for its success rate.
pub const SEEDS: u64 = 20;

/// `camsim eval homography`: camsim's RANSAC homographies from its SIFT matches, or
/// `homography.json` predictions, against each planar object's truth homography.
#[derive(Clone, Copy, Debug, Default)]
pub struct Homography;

/// The running totals of [`Homography`].
#[derive(Debug, Default)]
pub struct HomographyState {
    eval_options: MatchEvalOptions,
    /// Mean corner error of each (pair, object) case, pixels (None: no estimate).
    corner_errors: Vec<Option<f64>>,
    /// RANSAC's inliers against the truth inliers (camsim's estimate only).
    inliers: PrCounts,
    /// RANSAC's iterations run and required, per case.
    ransac_iterations: Vec<(usize, usize)>,
    /// Corner errors of the reruns over [`SEEDS`] seeds, per case.
    seed_errors: Vec<Option<f64>>,
}

impl Task for Homography {
    type Frame = Vec<SiftFeature>;
    type State = HomographyState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "homography",
            summary: "Plane homographies between consecutive frames (mean corner error)",
            algorithm: "sift + ratio test + ransac homography",
            prediction_file: "homography.json",
            missing_note: MISSING_NOTE,
            walk: Walk::Pairs,
            one_file: false,
            methods: &[],
            alternative_files: &[],
        }
    }

    fn frame(
        &self,
        cx: &mut Context<'_>,
        _: &mut HomographyState,
        _: usize,
        _: &EvalFrame,
        data: &FrameData,
    ) -> Result<Vec<SiftFeature>> {
        Ok(sift_features(cx, data))
    }

    fn pair(
        &self,
        cx: &mut Context<'_>,
        state: &mut HomographyState,
        index: usize,
        (fa, da, sa): Visit<'_, Vec<SiftFeature>>,
        (_, db, sb): Visit<'_, Vec<SiftFeature>>,
    ) -> Result<()> {
        let (pm, predicted) = match cx.prediction_path(&fa.key, "homography.json") {
            None => (Some(camsim_matches(sa, sb)), None),
            Some(path) => {
                let file: Option<HomographyFile> = read_json(&path, "a homography file")?;
                if file.is_none() {
                    cx.missing();
                }
                (None, file)
            }
        };
        let scoring_predictions = cx.predictions().is_some();
        let mut overlay = cx
            .wants_overlay(index)
            .then(|| Overlay::from_rgb(db.width, db.height, &db.rgb));
        for o in da
            .objects
            .iter()
            .filter(|o| o.homography_to_next.is_some() && o.visible_fraction > 0.0)
        {
            let (Some(truth), Some(bbox)) = (o.homography_to_next, o.bbox_visible) else {
                continue;
            };
            let corners = box_corners(bbox);
            let estimate: Option<H> = match (scoring_predictions, &pm) {
                (true, _) => predicted
                    .as_ref()
                    .and_then(|f| f.homographies.iter().find(|e| e.instance_id == o.instance_id))
                    .map(|e| e.h),
                (false, Some(pm)) => camsim_estimate(state, da, pm, o, &truth, &corners),
                (false, None) => None,
            };
            let error = estimate.as_ref().and_then(|h| corner_error(h, &truth, &corners));
            state.corner_errors.push(error);
            if let Some(ov) = overlay.as_mut() {
                draw_case(ov, &truth, estimate.as_ref(), error, &corners);
            }
        }
        if let Some(o) = overlay {
            cx.save_overlay(&fa.key, &o)?;
        }
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: HomographyState) -> Result<Scores> {
        let acc = homography_accuracy(&state.corner_errors, &HomographyAccuracyOptions::default());
        let table = table(&acc, &state, cx.predictions().is_none());
        if acc.pairs == 0 {
            cx.note(
                "no planar object with a truth homography in this dataset (quads, planes and flat meshes have one)",
            );
        }
        // On the log axis, errors below 0.001 px are drawn at 0.001 px.
        let errs: Vec<(f64, f64)> = state
            .corner_errors
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.map(|e| (i as f64, e.max(1e-3))))
            .collect();
        if !errs.is_empty() {
            cx.write_file("corner_errors.png", |path| plot_errors(path, errs))?;
        }
        let f3 = acc
            .thresholds_px
            .iter()
            .position(|&t| t == 3.0)
            .map_or(f64::NAN, |i| acc.fraction_correct[i]);
        let seeds = seed_summary(&state.seed_errors, 3.0);
        let inliers = &state.inliers;
        Ok(Scores {
            headline: Headline {
                name: "fraction_under_3px".into(),
                value: f3,
                count: acc.pairs,
            },
            metrics: json!({
                "thresholds_px": acc.thresholds_px, "fraction_correct": acc.fraction_correct,
                "cases": acc.pairs, "failures": acc.failures,
                "mean_error_px": acc.mean_error_px, "median_error_px": acc.median_error_px,
                "corner_errors_px": state.corner_errors,
                "ransac": {"inlier_precision": inliers.precision(), "inlier_recall": inliers.recall(),
                           "iterations_run_and_required": state.ransac_iterations,
                           "seeds_per_case": SEEDS, "success_rate": seeds.success_rate, "successes": seeds.successes, "runs": seeds.runs},
            }),
            table,
        })
    }
}

/// The four corners of a box given on pixel edges `[x0, y0, x1, y1]`, as pixel coordinates.
fn box_corners(b: [f32; 4]) -> [DVec2; 4] {
    let [x0, y0, x1, y1] = b.map(|v| v as f64);
    [
        DVec2::new(x0, y0),
        DVec2::new(x1, y0),
        DVec2::new(x1, y1),
        DVec2::new(x0, y1),
    ]
}

/// camsim's estimate for object `o` of frame `da`: RANSAC over the matches that start on the
/// object's visible mask. Scores RANSAC's inliers against the truth inliers and reruns it over
/// [`SEEDS`] seeds for its success rate (an estimate within 3 px mean corner error).
fn camsim_estimate(
    state: &mut HomographyState,
    da: &FrameData,
    pm: &PairMatches,
    o: &ObjectTruth,
    truth: &H,
    corners: &[DVec2; 4],
) -> Option<H> {
    let data: Vec<PointMatch> = pm
        .matches
        .iter()
        .map(|&(i, j)| (pm.keypoints_a[i], pm.keypoints_b[j]))
        .filter(|(pa, _)| {
            da.nearest_pixel(*pa)
                .is_some_and(|i| da.instance_id[i] == o.instance_id)
        })
        .map(|(pa, pb)| PointMatch {
            src: pa.as_dvec2(),
            dst: pb.as_dvec2(),
        })
        .collect();
    let result = ransac::<H>(
        &data,
        &RansacOptions {
            threshold: 3.0,
            ..Default::default()
        },
    );
    if let Some(r) = &result {
        let eps_px = state.eval_options.eps_px;
        let truth_inliers: Vec<bool> = data
            .iter()
            .map(|m| {
                truth
                    .apply(m.src)
                    .is_some_and(|t| (t.x - m.dst.x).hypot(t.y - m.dst.y) <= eps_px)
            })
            .collect();
        if let Ok(c) = inlier_counts(&r.inliers, &truth_inliers) {
            state.inliers.add(&c);
        }
        state.ransac_iterations.push((r.iterations, r.required_iterations));
    }
    for seed in 1..=SEEDS {
        let options = RansacOptions {
            threshold: 3.0,
            seed,
            ..Default::default()
        };
        let e = ransac::<H>(&data, &options).and_then(|r| corner_error(&r.model, truth, corners));
        state.seed_errors.push(e);
    }
    result.map(|r| r.model)
}

/// Draws one case on the overlay: the box carried by the truth homography, and by the
/// estimate (green within 3 px mean corner error, yellow otherwise).
fn draw_case(ov: &mut Overlay, truth: &H, estimate: Option<&H>, error: Option<f64>, corners: &[DVec2; 4]) {
    let draw = |ov: &mut Overlay, h: &H, color| {
        let mapped: Vec<Option<Vec2>> = corners.iter().map(|&c| h.apply(c).map(|p| p.as_vec2())).collect();
        for k in 0..4 {
            if let (Some(p), Some(q)) = (mapped[k], mapped[(k + 1) % 4]) {
                ov.line(p, q, color);
            }
        }
    };
    draw(ov, truth, TRUTH);
    if let Some(h) = estimate {
        draw(
            ov,
            h,
            if error.is_some_and(|e| e <= 3.0) {
                HIT
            } else {
                FALSE_ALARM
            },
        );
    }
}

/// The rows of `metrics.md` (`own`: camsim's estimate, with RANSAC's figures).
fn table(acc: &HomographyAccuracy, state: &HomographyState, own: bool) -> Vec<(String, String)> {
    let mut table = Vec::new();
    for (t, f) in acc.thresholds_px.iter().zip(&acc.fraction_correct) {
        table.push((format!("fraction of cases with mean corner error <= {t} px"), fmt3(*f)));
    }
    table.push((
        "cases (pair, planar object) / failed estimates".into(),
        format!("{} / {}", acc.pairs, acc.failures),
    ));
    table.push((
        "mean / median corner error (px)".into(),
        format!("{} / {}", fmt3(acc.mean_error_px), fmt3(acc.median_error_px)),
    ));
    if own {
        let seeds = seed_summary(&state.seed_errors, 3.0);
        let (run, required): (Vec<f64>, Vec<f64>) = state
            .ransac_iterations
            .iter()
            .map(|&(a, b)| (a as f64, b as f64))
            .unzip();
        let mean = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        table.push((
            "RANSAC inlier precision / recall vs truth inliers".into(),
            format!("{} / {}", fmt3(state.inliers.precision()), fmt3(state.inliers.recall())),
        ));
        table.push((
            format!("RANSAC success rate over {SEEDS} seeds per case (<= 3 px)"),
            fmt3(seeds.success_rate),
        ));
        table.push((
            "RANSAC iterations run / N = log(1-p) / log(1-(1-e)^4) at the final e, mean".into(),
            format!("{:.1} / {:.1}", mean(&run), mean(&required)),
        ));
    }
    table
}

/// `corner_errors.png`: the mean corner error of each case on a log axis.
fn plot_errors(path: &Path, errs: Vec<(f64, f64)>) -> Result<()> {
    plot_png(
        path,
        "Mean corner error per case",
        "case",
        "error (px)",
        &[Series {
            name: "corner error".into(),
            points: errs,
            color: (30, 90, 200),
            line: false,
        }],
        Scale::Linear,
        Scale::Log,
        (640, 400),
    )
}
