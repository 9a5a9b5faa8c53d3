//! `camsim eval template`: template matching between consecutive frames.
//!
//! The queries: for each pair `(k, k + 1)`, the `31 x 31` patch of frame `k` centred on each
//! object keypoint visible in frame `k` (rounded to its pixel centre) whose surface point is
//! visible in frame `k + 1`, the patch wholly inside frame `k` and its truth position at
//! least half a patch inside frame `k + 1`. The truth is that pixel's forward motion
//! (`flow_fwd`, exact for the pixel centre). They are written to `queries.json` for other
//! tools. The score: the hit rate within 1 px and the localisation error. camsim's matcher is
//! zero-mean normalised cross-correlation (OpenCV's `TM_CCOEFF_NORMED`), coarse to fine over
//! a Gaussian pyramid, with a parabolic sub-pixel peak.

use std::path::Path;

use glam::DVec2;
use serde::Serialize;
use serde_json::json;

use super::dataset::{EvalFrame, FrameData, Visit};
use super::predictions::{TemplateFile, read_json};
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::{Error, Result};
use crate::image::io::write_atomic;
use crate::math::Vec2;
use crate::report::overlay::{FALSE_ALARM, HIT, MISS, Overlay};
use crate::report::plot::{Scale, Series, plot_png};
use crate::vision::gray::GrayImage;
use crate::vision::template::{TemplateMatchOptions, best_match};

/// Side of the query patches, pixels.
pub const PATCH_PX: usize = 31;

/// Hits are within this distance of the truth, pixels.
pub const HIT_RADIUS_PX: f64 = 1.0;

/// One query of `queries.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Query {
    /// Index within its frame's queries (what `template.json` answers by).
    pub query: usize,
    /// Frame key of the patch.
    pub frame: String,
    /// Frame key to search.
    pub next: String,
    /// Patch centre, pixels (integer).
    pub x: i64,
    /// Patch centre, pixels (integer).
    pub y: i64,
    /// Patch side, pixels.
    pub size: usize,
    /// Truth position in `next`, pixels (not written: the file is what a tool is given).
    #[serde(skip)]
    pub truth_x: f64,
    /// Truth position in `next`, pixels (not written).
    #[serde(skip)]
    pub truth_y: f64,
}

/// The queries of the pair `(a, b)`.
pub fn queries(a: &FrameData, b: &FrameData, key_a: &str, key_b: &str) -> Vec<Query> {
    let half = (PATCH_PX / 2) as i64;
    let mut out: Vec<Query> = Vec::new();
    for p in a.visible_keypoints() {
        let (x, y) = (p.x.round() as i64, p.y.round() as i64);
        let inside_a = x - half >= 0 && y - half >= 0 && x + half < a.width as i64 && y + half < a.height as i64;
        if !inside_a || out.iter().any(|q| q.x == x && q.y == y) {
            continue;
        }
        let Some(Vec2 { x: tx, y: ty }) = a.forward_map(Vec2::new(x as f32, y as f32)) else {
            continue;
        };
        let margin = half as f32;
        if tx < margin || ty < margin || tx > b.width as f32 - 1.0 - margin || ty > b.height as f32 - 1.0 - margin {
            continue;
        }
        out.push(Query {
            query: out.len(),
            frame: key_a.to_string(),
            next: key_b.to_string(),
            x,
            y,
            size: PATCH_PX,
            truth_x: tx as f64,
            truth_y: ty as f64,
        });
    }
    out
}

fn patch(image: &GrayImage, x: i64, y: i64) -> GrayImage {
    let half = (PATCH_PX / 2) as i64;
    GrayImage::from_fn(PATCH_PX, PATCH_PX, |i, j| {
        image.get((x - half + i as i64) as usize, (y - half + j as i64) as usize)
    })
}

/// `camsim eval template`: camsim's ZNCC matcher or `template.json` predictions answering
/// the [`queries`] of each pair, written to `queries.json`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Template;

/// The running totals of [`Template`].
#[derive(Debug, Default)]
pub struct TemplateState {
    match_options: TemplateMatchOptions,
    queries: Vec<Query>,
    /// Localisation errors of the answered queries, pixels.
    errors: Vec<f64>,
    hits: usize,
    answered: usize,
}

impl Task for Template {
    type Frame = ();
    type State = TemplateState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "template",
            summary: "Template matching between consecutive frames (hit rate within 1 px)",
            algorithm: "zncc over a pyramid",
            prediction_file: "template.json",
            missing_note: "pair(s) with queries had no template.json: scored as misses",
            walk: Walk::Pairs,
            one_file: false,
            methods: &[],
            alternative_files: &[],
        }
    }

    fn frame(&self, _: &mut Context<'_>, _: &mut TemplateState, _: usize, _: &EvalFrame, _: &FrameData) -> Result<()> {
        Ok(())
    }

    fn pair(
        &self,
        cx: &mut Context<'_>,
        state: &mut TemplateState,
        index: usize,
        (fa, da, _): Visit<'_, ()>,
        (fb, db, _): Visit<'_, ()>,
    ) -> Result<()> {
        let qs = queries(da, db, &fa.key, &fb.key);
        let found: Vec<Option<DVec2>> = match cx.prediction_path(&fa.key, "template.json") {
            None => qs
                .iter()
                .map(|q| {
                    best_match(&db.gray, &patch(&da.gray, q.x, q.y), &state.match_options)
                        .map(|m| DVec2::new(m.x_px as f64, m.y_px as f64))
                })
                .collect(),
            Some(path) => {
                let file: Option<TemplateFile> = read_json(&path, "a template file")?;
                if file.is_none() && !qs.is_empty() {
                    cx.missing();
                }
                let entries = file.map(|f| f.matches).unwrap_or_default();
                qs.iter()
                    .map(|q| {
                        entries
                            .iter()
                            .find(|e| e.query == q.query)
                            .map(|e| DVec2::new(e.x, e.y))
                    })
                    .collect()
            }
        };
        let mut overlay = cx
            .wants_overlay(index)
            .then(|| Overlay::from_rgb(db.width, db.height, &db.rgb));
        for (q, f) in qs.iter().zip(&found) {
            let error = f.map(|p| (p.x - q.truth_x).hypot(p.y - q.truth_y));
            if let Some(e) = error {
                state.answered += 1;
                state.errors.push(e);
                if e <= HIT_RADIUS_PX {
                    state.hits += 1;
                }
            }
            if let Some(o) = overlay.as_mut() {
                let t = Vec2::new(q.truth_x as f32, q.truth_y as f32);
                let hit = error.is_some_and(|e| e <= HIT_RADIUS_PX);
                o.circle(t, 3.0, if hit { HIT } else { MISS });
                if let Some(p) = f {
                    o.cross(p.as_vec2(), 3.0, if hit { HIT } else { FALSE_ALARM });
                }
            }
        }
        if let Some(o) = overlay {
            cx.save_overlay(&fa.key, &o)?;
        }
        state.queries.extend(qs);
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: TemplateState) -> Result<Scores> {
        let TemplateState {
            queries,
            mut errors,
            hits,
            answered,
            ..
        } = state;
        let text = serde_json::to_string_pretty(&json!({"patch_px": PATCH_PX, "queries": queries})).map_err(|e| {
            Error::Encode {
                path: "queries.json".into(),
                message: e.to_string(),
            }
        })?;
        cx.write_file("queries.json", |path| write_atomic(path, text.as_bytes()))?;
        let n = queries.len();
        let hit_rate = if n > 0 { hits as f64 / n as f64 } else { 0.0 };
        errors.sort_by(|a, b| a.total_cmp(b));
        let median = errors.get(errors.len() / 2).copied().unwrap_or(f64::NAN);
        let within: Vec<f64> = errors.iter().copied().filter(|&e| e <= HIT_RADIUS_PX).collect();
        let mean_hit = if within.is_empty() {
            f64::NAN
        } else {
            within.iter().sum::<f64>() / within.len() as f64
        };
        if !errors.is_empty() {
            cx.write_file("error_cdf.png", |path| plot_cdf(path, &errors, n))?;
        }
        let table = vec![
            (format!("hit rate within {HIT_RADIUS_PX} px"), fmt3(hit_rate)),
            ("queries / answered".to_string(), format!("{n} / {answered}")),
            (
                "median error (px) / mean error of hits (px)".into(),
                format!("{} / {}", fmt3(median), fmt3(mean_hit)),
            ),
        ];
        let metrics = json!({"hit_radius_px": HIT_RADIUS_PX, "hit_rate": hit_rate, "queries": n, "answered": answered,
                             "hits": hits, "median_error_px": median, "mean_error_of_hits_px": mean_hit, "patch_px": PATCH_PX});
        Ok(Scores {
            headline: Headline {
                name: "hit_rate_1px".into(),
                value: hit_rate,
                count: n,
            },
            metrics,
            table,
        })
    }
}

/// `error_cdf.png`: the cumulative distribution of the sorted `errors` over `n` queries.
fn plot_cdf(path: &Path, errors: &[f64], n: usize) -> Result<()> {
    let cdf: Vec<(f64, f64)> = errors
        .iter()
        .enumerate()
        .map(|(i, &e)| (e.max(1e-3), (i + 1) as f64 / n as f64))
        .collect();
    plot_png(
        path,
        "Template matching: cumulative error",
        "error (px)",
        "fraction of queries",
        &[Series {
            name: "queries".into(),
            points: cdf,
            color: (30, 90, 200),
            line: true,
        }],
        Scale::Log,
        Scale::Linear,
        (640, 400),
    )
}
