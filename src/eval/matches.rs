//! `camsim eval matches` and `camsim eval homography`: feature matching between consecutive
//! frames and the plane homographies estimated from it.
//!
//! - **Matches**: a putative match `(a, b)` is correct when the truth motion field carries
//!   `a` to within 3 px of `b` (through `flow_fwd`, visible points only); a repeated match
//!   (the same two points, within 0.01 px) counts once. Matching precision
//!   (HPatches' mean matching accuracy at 3 px) and recall against the possible matches (the
//!   frame-`a` keypoints whose truth position has a frame-`b` keypoint within 3 px).
//! - **Homography**: for each planar object with a truth `homography_to_next`, the homography
//!   estimated from the matches on its visible mask (RANSAC, 3 px, normalised DLT refit), its
//!   mean corner error over the corners of the object's visible box, and the fraction of
//!   (pair, object) cases under 1, 3 and 5 px (the homography-estimation table of SuperPoint,
//!   DeTone et al. 2018). For camsim's own estimate, RANSAC's inliers are also scored against
//!   the truth inlier set (matches the truth homography carries to within 3 px).
//!
//! camsim's matcher is SIFT (Lowe 2004) with the nearest-neighbour ratio test at 0.8.

use std::path::Path;

use serde_json::json;

use super::dataset::{EvalDataset, EvalFrame, FrameData, Visit};
use super::predictions::{HomographyFile, read_csv_columns, read_json};
use super::report::{Headline, TaskReport, fmt3};
use super::{EvalOptions, overlay_file, progress, source};
use crate::error::Result;
use crate::metrics::geometry::{
    HomographyAccuracyOptions, MatchEvalOptions, MatchScore, apply_homography, corner_error_px, homography_accuracy,
    inlier_precision_recall, match_precision_recall, seed_summary,
};
use crate::metrics::pr::PrCounts;
use crate::report::overlay::{FALSE_ALARM, HIT, Overlay, TRUTH};
use crate::report::plot::{Scale, Series, plot_png};
use crate::vision::fit::Homography;
use crate::vision::matching::{MatchOptions, match_descriptors};
use crate::vision::ransac::{PointMatch, RansacOptions, ransac};
use crate::vision::sift::{SiftFeature, SiftOptions, sift};

/// RANSAC is rerun with this many seeds per case for its success rate.
pub const SEEDS: u64 = 20;

/// Keypoints of both frames and matches as index pairs into them.
struct PairMatches {
    keypoints_a: Vec<(f32, f32)>,
    keypoints_b: Vec<(f32, f32)>,
    matches: Vec<(usize, usize)>,
}

/// The index of the point of `set` that `p` coincides with (within 0.01 px on both axes),
/// appending `p` when there is none: matches are scored by position, so two features at one
/// place (SIFT's extra orientations) are one keypoint, and a match between them counts once.
fn keypoint_index(set: &mut Vec<(f32, f32)>, p: (f32, f32)) -> usize {
    set.iter()
        .position(|q| (q.0 - p.0).abs() < 0.01 && (q.1 - p.1).abs() < 0.01)
        .unwrap_or_else(|| {
            set.push(p);
            set.len() - 1
        })
}

/// camsim's matches between two frames' SIFT features: nearest neighbours with the ratio test,
/// by position ([`keypoint_index`]), as predicted matches are read.
fn camsim_matches(fa: &[SiftFeature], fb: &[SiftFeature]) -> PairMatches {
    let da: Vec<&[f32]> = fa.iter().map(|f| &f.descriptor[..]).collect();
    let db: Vec<&[f32]> = fb.iter().map(|f| &f.descriptor[..]).collect();
    let matches = match_descriptors(&da, &db, &MatchOptions::default());
    let (mut keypoints_a, mut keypoints_b) = (Vec::new(), Vec::new());
    let ia: Vec<usize> = fa
        .iter()
        .map(|f| keypoint_index(&mut keypoints_a, (f.keypoint.x, f.keypoint.y)))
        .collect();
    let ib: Vec<usize> = fb
        .iter()
        .map(|f| keypoint_index(&mut keypoints_b, (f.keypoint.x, f.keypoint.y)))
        .collect();
    PairMatches {
        keypoints_a,
        keypoints_b,
        matches: matches.iter().map(|m| (ia[m.query], ib[m.train])).collect(),
    }
}

/// Reads `matches.csv` (and `keypoints.csv` of both frames when present) of a pair; the match
/// endpoints are the keypoints when no keypoint file is given.
fn predicted_matches(pred: &Path, key_a: &str, key_b: &str) -> Result<Option<PairMatches>> {
    let Some(rows) = read_csv_columns(
        &pred.join(key_a).join("matches.csv"),
        &["x_a", "y_a", "x_b", "y_b"],
        &[],
    )?
    else {
        return Ok(None);
    };
    let read_kp = |key: &str| -> Result<Option<Vec<(f32, f32)>>> {
        Ok(
            read_csv_columns(&pred.join(key).join("keypoints.csv"), &["x", "y"], &[])?
                .map(|r| r.iter().map(|v| (v[0] as f32, v[1] as f32)).collect()),
        )
    };
    let ends_a: Vec<(f32, f32)> = rows.iter().map(|v| (v[0] as f32, v[1] as f32)).collect();
    let ends_b: Vec<(f32, f32)> = rows.iter().map(|v| (v[2] as f32, v[3] as f32)).collect();
    let (kp_a, kp_b) = (read_kp(key_a)?, read_kp(key_b)?);
    // Keypoints at one place (within 0.01 px) are one keypoint, as in camsim_matches.
    let dedup = |kp: Option<Vec<(f32, f32)>>| {
        let mut set = Vec::new();
        for p in kp.unwrap_or_default() {
            keypoint_index(&mut set, p);
        }
        set
    };
    let mut out = PairMatches {
        keypoints_a: dedup(kp_a),
        keypoints_b: dedup(kp_b),
        matches: Vec::new(),
    };
    // Each match endpoint is the keypoint it coincides with (within 0.01 px), else appended.
    for (pa, pb) in ends_a.into_iter().zip(ends_b) {
        let ia = keypoint_index(&mut out.keypoints_a, pa);
        let ib = keypoint_index(&mut out.keypoints_b, pb);
        out.matches.push((ia, ib));
    }
    Ok(Some(out))
}

/// The four corners of a box given on pixel edges `[x0, y0, x1, y1]`, as pixel coordinates.
fn box_corners(b: [f32; 4]) -> [(f64, f64); 4] {
    let [x0, y0, x1, y1] = b.map(|v| v as f64);
    [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
}

/// Scores matches (`homography == false`) or homographies over the pairs of `dataset`.
pub fn evaluate(dataset: &EvalDataset, out: &Path, options: &EvalOptions, homography: bool) -> Result<TaskReport> {
    let pairs = dataset.pairs();
    let name = if homography { "homography" } else { "matches" };
    let bar = progress(pairs.len(), &format!("eval {name}"), options.quiet);
    let eval_options = MatchEvalOptions::default();
    let mut total = MatchScore::default();
    let mut corner_errors: Vec<Option<f64>> = Vec::new();
    let mut inliers = PrCounts::default();
    let mut ransac_iterations = Vec::new();
    let mut seed_errors: Vec<Option<f64>> = Vec::new();
    let mut files = Vec::new();
    let mut notes = Vec::new();
    let mut missing = 0;
    // SIFT runs once per frame (camsim's own matcher only), not once per pair the frame is in.
    let per_frame = |_: usize, _: &EvalFrame, data: &FrameData| -> Result<Vec<SiftFeature>> {
        Ok(match options.predictions {
            None => sift(&data.gray, &SiftOptions::default()),
            Some(_) => Vec::new(),
        })
    };
    type Side<'a> = Visit<'a, Vec<SiftFeature>>;
    let per_pair = |pi: usize, (fa, da, sa): Side<'_>, (fb, db, sb): Side<'_>| -> Result<()> {
        let pm = match &options.predictions {
            None => Some(camsim_matches(sa, sb)),
            Some(pred) if !homography => predicted_matches(pred, &fa.key, &fb.key)?,
            Some(_) => None,
        };
        let mut overlay = (pi < options.overlays).then(|| Overlay::from_rgb(db.width, db.height, &db.rgb));
        if let Some(pm) = &pm
            && !homography
        {
            let s = match_precision_recall(
                &pm.keypoints_a,
                &pm.keypoints_b,
                &pm.matches,
                |p| da.forward_map(p.0, p.1),
                &eval_options,
            );
            total.matches += s.matches;
            total.duplicates += s.duplicates;
            total.correct += s.correct;
            total.possible += s.possible;
            total.recalled += s.recalled;
            if let Some(o) = overlay.as_mut() {
                for &(i, j) in &pm.matches {
                    let (pa, pb) = (pm.keypoints_a[i], pm.keypoints_b[j]);
                    let ok = da
                        .forward_map(pa.0, pa.1)
                        .is_some_and(|t| (t.0 - pb.0).hypot(t.1 - pb.1) as f64 <= eval_options.eps_px);
                    o.line(pa, pb, if ok { HIT } else { FALSE_ALARM });
                }
            }
        } else if pm.is_none() && !homography {
            missing += 1;
        }
        if homography {
            let predicted = match &options.predictions {
                Some(pred) => {
                    let file: Option<HomographyFile> =
                        read_json(&pred.join(&fa.key).join("homography.json"), "a homography file")?;
                    if file.is_none() {
                        missing += 1;
                    }
                    file
                }
                None => None,
            };
            for o in da
                .objects
                .iter()
                .filter(|o| o.homography_to_next.is_some() && o.visible_fraction > 0.0)
            {
                let (Some(truth), Some(bbox)) = (o.homography_to_next, o.bbox_visible) else {
                    continue;
                };
                let corners = box_corners(bbox);
                let estimate: Option<[[f64; 3]; 3]> = match (&options.predictions, &pm) {
                    (Some(_), _) => predicted
                        .as_ref()
                        .and_then(|f| f.homographies.iter().find(|e| e.instance_id == o.instance_id))
                        .map(|e| e.h),
                    (None, Some(pm)) => {
                        let data: Vec<PointMatch> = pm
                            .matches
                            .iter()
                            .map(|&(i, j)| (pm.keypoints_a[i], pm.keypoints_b[j]))
                            .filter(|(pa, _)| {
                                da.nearest_pixel(pa.0, pa.1)
                                    .is_some_and(|i| da.instance_id[i] == o.instance_id)
                            })
                            .map(|(pa, pb)| PointMatch {
                                src: (pa.0 as f64, pa.1 as f64),
                                dst: (pb.0 as f64, pb.1 as f64),
                            })
                            .collect();
                        let result = ransac::<Homography>(
                            &data,
                            &RansacOptions {
                                threshold: 3.0,
                                ..Default::default()
                            },
                        );
                        if let Some(r) = &result {
                            let truth_inliers: Vec<bool> = data
                                .iter()
                                .map(|m| {
                                    apply_homography(&truth, m.src)
                                        .is_some_and(|t| (t.0 - m.dst.0).hypot(t.1 - m.dst.1) <= eval_options.eps_px)
                                })
                                .collect();
                            if let Ok(c) = inlier_precision_recall(&r.inliers, &truth_inliers) {
                                inliers.add(&c);
                            }
                            ransac_iterations.push((r.iterations, r.required_iterations));
                        }
                        // RANSAC's success rate over seeds on this case: an estimate within
                        // 3 px mean corner error.
                        for seed in 1..=SEEDS {
                            let options = RansacOptions {
                                threshold: 3.0,
                                seed,
                                ..Default::default()
                            };
                            let e = ransac::<Homography>(&data, &options)
                                .and_then(|r| corner_error_px(&r.model.0, &truth, &corners));
                            seed_errors.push(e);
                        }
                        result.map(|r| r.model.0)
                    }
                    (None, None) => None,
                };
                let error = estimate.as_ref().and_then(|h| corner_error_px(h, &truth, &corners));
                corner_errors.push(error);
                if let Some(ov) = overlay.as_mut() {
                    let draw = |ov: &mut Overlay, h: &[[f64; 3]; 3], color| {
                        let mapped: Vec<Option<(f64, f64)>> = corners.iter().map(|&c| apply_homography(h, c)).collect();
                        for k in 0..4 {
                            if let (Some(p), Some(q)) = (mapped[k], mapped[(k + 1) % 4]) {
                                ov.line((p.0 as f32, p.1 as f32), (q.0 as f32, q.1 as f32), color);
                            }
                        }
                    };
                    draw(ov, &truth, TRUTH);
                    if let Some(h) = &estimate {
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
            }
        }
        if let Some(o) = overlay {
            let file = overlay_file(&fa.key);
            o.save(&out.join(&file))?;
            files.push(file);
        }
        bar.inc(1);
        Ok(())
    };
    dataset.walk(per_frame, per_pair)?;
    bar.finish_and_clear();
    if missing > 0 {
        notes.push(format!(
            "{missing} pair(s) had no prediction file: scored as no matches / failed estimates"
        ));
    }
    if total.duplicates > 0 {
        notes.push(format!(
            "{} repeated match(es) (the same pair of points again) counted once",
            total.duplicates
        ));
    }
    let mut table = Vec::new();
    let headline;
    let metrics;
    if homography {
        let acc = homography_accuracy(&corner_errors, &HomographyAccuracyOptions::default());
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
        let seeds = seed_summary(&seed_errors, 3.0);
        let (run, required): (Vec<f64>, Vec<f64>) =
            ransac_iterations.iter().map(|&(a, b)| (a as f64, b as f64)).unzip();
        let mean = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        if options.predictions.is_none() {
            table.push((
                "RANSAC inlier precision / recall vs truth inliers".into(),
                format!("{} / {}", fmt3(inliers.precision()), fmt3(inliers.recall())),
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
        if acc.pairs == 0 {
            notes.push(
                "no planar object with a truth homography in this dataset (quads, planes and flat meshes have one)"
                    .into(),
            );
        }
        // On the log axis, errors below 0.001 px are drawn at 0.001 px.
        let errs: Vec<(f64, f64)> = corner_errors
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.map(|e| (i as f64, e.max(1e-3))))
            .collect();
        if !errs.is_empty() {
            plot_png(
                &out.join("corner_errors.png"),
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
            )?;
            files.push("corner_errors.png".into());
        }
        let f3 = acc
            .thresholds_px
            .iter()
            .position(|&t| t == 3.0)
            .map_or(f64::NAN, |i| acc.fraction_correct[i]);
        headline = Headline {
            name: "fraction_under_3px".into(),
            value: f3,
            count: acc.pairs,
        };
        metrics = json!({
            "thresholds_px": acc.thresholds_px, "fraction_correct": acc.fraction_correct,
            "cases": acc.pairs, "failures": acc.failures,
            "mean_error_px": acc.mean_error_px, "median_error_px": acc.median_error_px,
            "corner_errors_px": corner_errors,
            "ransac": {"inlier_precision": inliers.precision(), "inlier_recall": inliers.recall(),
                       "iterations_run_and_required": ransac_iterations,
                       "seeds_per_case": SEEDS, "success_rate": seeds.success_rate, "successes": seeds.successes, "runs": seeds.runs},
        });
    } else {
        let precision = if total.matches > 0 {
            total.correct as f64 / total.matches as f64
        } else {
            0.0
        };
        let recall = if total.possible > 0 {
            total.recalled as f64 / total.possible as f64
        } else {
            0.0
        };
        table.push((
            format!("matching precision (correct within {} px)", eval_options.eps_px),
            fmt3(precision),
        ));
        table.push(("matching recall (of possible matches)".into(), fmt3(recall)));
        table.push((
            "matches / correct / possible".into(),
            format!("{} / {} / {}", total.matches, total.correct, total.possible),
        ));
        headline = Headline {
            name: "matching_precision".into(),
            value: precision,
            count: total.matches,
        };
        metrics = json!({"eps_px": eval_options.eps_px, "precision": precision, "recall": recall,
                         "matches": total.matches, "duplicates": total.duplicates, "correct": total.correct, "possible": total.possible, "recalled": total.recalled});
    }
    Ok(TaskReport {
        task: String::new(),
        source: source(
            options,
            if homography {
                "sift + ratio test + ransac homography"
            } else {
                "sift + ratio test 0.8"
            },
        ),
        dataset: String::new(),
        frames: dataset.frames.len(),
        pairs: pairs.len(),
        headline,
        metrics,
        table,
        files,
        notes,
    })
}
