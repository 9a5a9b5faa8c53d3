//! `camsim eval matches`: feature matching between consecutive frames. A putative match
//! `(a, b)` is correct when the truth motion field carries `a` to within 3 px of `b` (through
//! `flow_fwd`, visible points only); a repeated match (the same two points, within 0.01 px)
//! counts once. Matching precision (HPatches' mean matching accuracy at 3 px) and recall
//! against the possible matches (the frame-`a` keypoints whose truth position has a frame-`b`
//! keypoint within 3 px). The plane homographies estimated from these matches are scored by
//! [`super::homography`].
//!
//! camsim's matcher is SIFT (Lowe 2004) with the nearest-neighbour ratio test at 0.8.

use std::path::Path;

use glam::Vec2;
use serde_json::json;

use super::dataset::{EvalFrame, FrameData, Visit};
use super::predictions::read_csv_columns;
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::Result;
use crate::metrics::geometry::{MatchEvalOptions, MatchScore, match_precision_recall};
use crate::report::overlay::{FALSE_ALARM, HIT, Overlay};
use crate::vision::matching::{MatchOptions, match_descriptors};
use crate::vision::sift::{SiftFeature, SiftOptions, sift};

/// camsim's SIFT features of a frame when camsim's matcher runs (the pairwise tasks run
/// SIFT once per frame, not once per pair the frame is in); none when scoring predictions.
pub(super) fn sift_features(cx: &Context<'_>, data: &FrameData) -> Vec<SiftFeature> {
    match cx.predictions() {
        None => sift(&data.gray, &SiftOptions::default()),
        Some(_) => Vec::new(),
    }
}

/// `camsim eval matches`: camsim's SIFT matches or `matches.csv` predictions against the
/// truth motion.
#[derive(Clone, Copy, Debug, Default)]
pub struct Matches;

/// The running totals of [`Matches`].
#[derive(Debug, Default)]
pub struct MatchesState {
    eval_options: MatchEvalOptions,
    total: MatchScore,
}

impl Task for Matches {
    type Frame = Vec<SiftFeature>;
    type State = MatchesState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "matches",
            summary: "Putative matches between consecutive frames vs the truth motion (matching precision)",
            algorithm: "sift + ratio test 0.8",
            prediction_file: "matches.csv",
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
        _: &mut MatchesState,
        _: usize,
        _: &EvalFrame,
        data: &FrameData,
    ) -> Result<Vec<SiftFeature>> {
        Ok(sift_features(cx, data))
    }

    fn pair(
        &self,
        cx: &mut Context<'_>,
        state: &mut MatchesState,
        index: usize,
        (fa, da, sa): Visit<'_, Vec<SiftFeature>>,
        (fb, db, sb): Visit<'_, Vec<SiftFeature>>,
    ) -> Result<()> {
        let pm = match cx.predictions() {
            None => Some(camsim_matches(sa, sb)),
            Some(pred) => predicted_matches(pred, &fa.key, &fb.key)?,
        };
        let mut overlay = cx
            .wants_overlay(index)
            .then(|| Overlay::from_rgb(db.width, db.height, &db.rgb));
        let eps_px = state.eval_options.eps_px;
        if let Some(pm) = &pm {
            let s = match_precision_recall(
                &pm.keypoints_a,
                &pm.keypoints_b,
                &pm.matches,
                |p| da.forward_map(p),
                &state.eval_options,
            );
            let total = &mut state.total;
            total.matches += s.matches;
            total.duplicates += s.duplicates;
            total.correct += s.correct;
            total.possible += s.possible;
            total.recalled += s.recalled;
            if let Some(o) = overlay.as_mut() {
                for &(i, j) in &pm.matches {
                    let (pa, pb) = (pm.keypoints_a[i], pm.keypoints_b[j]);
                    let ok = da
                        .forward_map(pa)
                        .is_some_and(|t| (t.x - pb.x).hypot(t.y - pb.y) as f64 <= eps_px);
                    o.line(pa, pb, if ok { HIT } else { FALSE_ALARM });
                }
            }
        } else {
            cx.missing();
        }
        if let Some(o) = overlay {
            cx.save_overlay(&fa.key, &o)?;
        }
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: MatchesState) -> Result<Scores> {
        let MatchesState { eval_options, total } = state;
        if total.duplicates > 0 {
            cx.note(format!(
                "{} repeated match(es) (the same pair of points again) counted once",
                total.duplicates
            ));
        }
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
        let table = vec![
            (
                format!("matching precision (correct within {} px)", eval_options.eps_px),
                fmt3(precision),
            ),
            ("matching recall (of possible matches)".into(), fmt3(recall)),
            (
                "matches / correct / possible".into(),
                format!("{} / {} / {}", total.matches, total.correct, total.possible),
            ),
        ];
        Ok(Scores {
            headline: Headline {
                name: "matching_precision".into(),
                value: precision,
                count: total.matches,
            },
            metrics: json!({"eps_px": eval_options.eps_px, "precision": precision, "recall": recall,
                            "matches": total.matches, "duplicates": total.duplicates, "correct": total.correct, "possible": total.possible, "recalled": total.recalled}),
            table,
        })
    }
}

/// The note's text after the count of pairs with no prediction file (matches and
/// homography alike).
pub(super) const MISSING_NOTE: &str = "pair(s) had no prediction file: scored as no matches / failed estimates";

/// Keypoints of both frames and matches as index pairs into them.
pub(super) struct PairMatches {
    /// Frame `a`'s keypoints (distinct positions), pixels.
    pub(super) keypoints_a: Vec<Vec2>,
    /// Frame `b`'s keypoints, pixels.
    pub(super) keypoints_b: Vec<Vec2>,
    /// `(index into keypoints_a, index into keypoints_b)`.
    pub(super) matches: Vec<(usize, usize)>,
}

/// The index of the point of `set` that `p` coincides with (within 0.01 px on both axes),
/// appending `p` when there is none: matches are scored by position, so two features at one
/// place (SIFT's extra orientations) are one keypoint, and a match between them counts once.
fn keypoint_index(set: &mut Vec<Vec2>, p: Vec2) -> usize {
    set.iter()
        .position(|q| (q.x - p.x).abs() < 0.01 && (q.y - p.y).abs() < 0.01)
        .unwrap_or_else(|| {
            set.push(p);
            set.len() - 1
        })
}

/// camsim's matches between two frames' SIFT features: nearest neighbours with the ratio test,
/// by position ([`keypoint_index`]), as predicted matches are read.
pub(super) fn camsim_matches(fa: &[SiftFeature], fb: &[SiftFeature]) -> PairMatches {
    let da: Vec<&[f32]> = fa.iter().map(|f| &f.descriptor[..]).collect();
    let db: Vec<&[f32]> = fb.iter().map(|f| &f.descriptor[..]).collect();
    let matches = match_descriptors(&da, &db, &MatchOptions::default());
    let (mut keypoints_a, mut keypoints_b) = (Vec::new(), Vec::new());
    let ia: Vec<usize> = fa
        .iter()
        .map(|f| keypoint_index(&mut keypoints_a, f.keypoint.position_px))
        .collect();
    let ib: Vec<usize> = fb
        .iter()
        .map(|f| keypoint_index(&mut keypoints_b, f.keypoint.position_px))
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
    let read_kp = |key: &str| -> Result<Option<Vec<Vec2>>> {
        Ok(
            read_csv_columns(&pred.join(key).join("keypoints.csv"), &["x", "y"], &[])?
                .map(|r| r.iter().map(|v| Vec2::new(v[0] as f32, v[1] as f32)).collect()),
        )
    };
    let ends_a: Vec<Vec2> = rows.iter().map(|v| Vec2::new(v[0] as f32, v[1] as f32)).collect();
    let ends_b: Vec<Vec2> = rows.iter().map(|v| Vec2::new(v[2] as f32, v[3] as f32)).collect();
    let (kp_a, kp_b) = (read_kp(key_a)?, read_kp(key_b)?);
    // Keypoints at one place (within 0.01 px) are one keypoint, as in camsim_matches.
    let dedup = |kp: Option<Vec<Vec2>>| {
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
