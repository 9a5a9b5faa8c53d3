//! `camsim eval edges`: edge maps against the boundary truth with the BSDS benchmark
//! (Martin, Fowlkes & Malik 2004; ODS / OIS / AP as Arbeláez et al. 2011), per boundary cause.
//!
//! camsim's own map is Canny's with its hysteresis at a ladder of thresholds: a pixel's value
//! is the highest high threshold (with low = high / 2) at which it is still an edge, scaled so
//! that 1 is a gradient of 0.5 grey levels per pixel. Thresholding the map at `t` therefore
//! gives Canny at `high = 0.5 t`, and the sweep is over Canny's own operating points, the way
//! `scripts/opencv_baseline.py` builds OpenCV's map.
//!
//! A predicted `edges.png` is swept over its own levels ([`level_thresholds`]): with at most
//! [`THRESHOLDS`] distinct non-zero levels over the dataset each level is a threshold (a binary
//! map, 0/1 or 0/255, is one operating point), with more the thresholds are `k / 100` of the
//! largest level. Thresholds at `k / 100` of full scale would score a 0/1 map, or a 16-bit map
//! below level 655, as empty.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde_json::json;

use super::dataset::{EvalDataset, EvalFrame, FrameData};
use super::predictions::read_edge_png;
use super::report::{Headline, fmt3};
use super::task::{Context, Scores, Task, TaskInfo, Walk};
use crate::error::{Error, Result};
use crate::metrics::edge_summary::{EdgeBenchmark, edge_benchmark};
use crate::metrics::edges::{
    CauseMask, EdgeBenchmarkOptions, EdgeImageEval, correspond_pixels, level_thresholds, max_dist_px, soft_edge_eval,
    soft_edge_eval_at,
};
use crate::metrics::thin::thin_mask;
use crate::report::overlay::{FALSE_ALARM, HIT, MISS, Overlay};
use crate::report::plot::{Scale, Series, plot_png};
use crate::vision::canny::{CannyOptions, canny_soft, hysteresis};
use crate::vision::gray::GrayImage;

/// The gradient magnitude that maps to 1 in camsim's edge map, grey levels per pixel (an
/// ideal unit step blurred by sigma = 1 peaks at 0.40).
pub const EDGE_MAP_FULL_SCALE: f32 = 0.5;

/// Number of thresholds of the sweep (BSDS's `nthresh`).
pub const THRESHOLDS: usize = 99;

/// camsim's soft edge map of `image`: Canny with hysteresis at the `THRESHOLDS` operating
/// points `high = EDGE_MAP_FULL_SCALE * k / (THRESHOLDS + 1)`, `low = high / 2`; each pixel
/// holds `k / (THRESHOLDS + 1)` of the highest one that keeps it, 0 if none does.
pub fn canny_ladder(image: &GrayImage, options: &CannyOptions) -> GrayImage {
    let soft = canny_soft(image, options);
    let levels: Vec<(f32, GrayImage)> = (1..=THRESHOLDS)
        .into_par_iter()
        .map(|k| {
            let t = k as f32 / (THRESHOLDS + 1) as f32;
            let high = EDGE_MAP_FULL_SCALE * t;
            (t, hysteresis(&soft, 0.5 * high, high))
        })
        .collect();
    let mut out = GrayImage::new(image.width, image.height);
    for (t, edges) in &levels {
        for (o, &e) in out.data.iter_mut().zip(&edges.data) {
            if e > 0.0 {
                *o = *t;
            }
        }
    }
    out
}

/// `camsim eval edges`: camsim's Canny ladder ([`canny_ladder`]) or `edges.png` predictions
/// against the boundary truth.
#[derive(Clone, Copy, Debug, Default)]
pub struct Edges;

/// The running totals of [`Edges`].
pub struct EdgesState {
    bench: EdgeBenchmarkOptions,
    canny: CannyOptions,
    /// The thresholds of the predictions' sweep (None: camsim's own map, `k / 100`).
    sweep: Option<Vec<f64>>,
    per_image: Vec<EdgeImageEval>,
    /// The dataset folder (named by an error of the summary).
    root: PathBuf,
    /// The frames that get an overlay, with their maps (drawn at the ODS threshold).
    kept: Vec<(String, FrameData, GrayImage)>,
}

impl Default for EdgesState {
    /// camsim's own map (no sweep), nothing scored yet, no dataset folder.
    fn default() -> Self {
        Self {
            bench: EdgeBenchmarkOptions {
                normalise_by_max: false,
                thresholds: THRESHOLDS,
                ..Default::default()
            },
            canny: CannyOptions::default(),
            sweep: None,
            per_image: Vec::new(),
            root: PathBuf::new(),
            kept: Vec::new(),
        }
    }
}

impl Task for Edges {
    type Frame = ();
    type State = EdgesState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "edges",
            summary: "Edge maps vs the boundary truth (BSDS: ODS, OIS, AP)",
            algorithm: "canny (hysteresis ladder)",
            prediction_file: "edges.png",
            missing_note: "frame(s) had no edges.png: scored as empty maps",
            walk: Walk::Frames,
            one_file: false,
            methods: &[],
            alternative_files: &[],
        }
    }

    fn start(&self, dataset: &EvalDataset, cx: &mut Context<'_>) -> Result<EdgesState> {
        let sweep = match cx.predictions() {
            None => None,
            Some(pred) => Some(prediction_sweep(dataset, pred, cx)?),
        };
        Ok(EdgesState {
            sweep,
            root: dataset.root.clone(),
            ..EdgesState::default()
        })
    }

    fn frame(
        &self,
        cx: &mut Context<'_>,
        state: &mut EdgesState,
        index: usize,
        frame: &EvalFrame,
        data: &FrameData,
    ) -> Result<()> {
        let map = match cx.prediction_path(&frame.key, "edges.png") {
            None => canny_ladder(&data.gray, &state.canny),
            Some(path) => match read_edge_png(&path, data.width, data.height)? {
                Some(m) => m,
                None => {
                    cx.missing();
                    GrayImage::new(data.width, data.height)
                }
            },
        };
        let b = &data.boundary;
        let causes = [
            CauseMask {
                name: "depth",
                mask: &b.depth,
            },
            CauseMask {
                name: "normal",
                mask: &b.normal,
            },
            CauseMask {
                name: "instance",
                mask: &b.instance,
            },
            CauseMask {
                name: "albedo",
                mask: &b.albedo,
            },
        ];
        let (w, h, bench) = (data.width, data.height, &state.bench);
        let eval = match &state.sweep {
            None => soft_edge_eval(&map.data, &b.any, &causes, w, h, bench),
            Some(t) => soft_edge_eval_at(&map.data, &b.any, &causes, w, h, bench, t),
        }
        .map_err(|e| Error::Dataset {
            path: PathBuf::from(&frame.key),
            message: e.to_string(),
        })?;
        state.per_image.push(eval);
        if cx.wants_overlay(index) {
            state.kept.push((frame.key.clone(), data.clone(), map));
        }
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: EdgesState) -> Result<Scores> {
        let summary = edge_benchmark(&state.per_image).map_err(|e| Error::Dataset {
            path: state.root.clone(),
            message: e.to_string(),
        })?;
        if summary.counts.iter().any(|c| c.pred > 0) {
            cx.write_file("pr_curve.png", |path| plot_curve(path, &summary))?;
        }
        save_overlays(cx, &state, summary.ods.threshold as f32)?;
        Ok(scores(&summary, &state.bench, state.sweep.is_some()))
    }
}

/// The thresholds of a predictions sweep: a first pass over the `edges.png` maps collects
/// their levels ([`level_thresholds`]); notes how many there were.
fn prediction_sweep(dataset: &EvalDataset, pred: &Path, cx: &mut Context<'_>) -> Result<Vec<f64>> {
    let mut levels = std::collections::BTreeSet::new();
    for frame in &dataset.frames {
        let path = pred.join(&frame.key).join("edges.png");
        if let Some(m) = read_edge_png_any_size(&path)? {
            levels.extend(
                m.data
                    .iter()
                    .filter(|v| v.is_finite() && **v > 0.0)
                    .map(|v| v.to_bits()),
            );
        }
    }
    let levels: Vec<f32> = levels.into_iter().map(f32::from_bits).collect();
    let thresholds = level_thresholds(&levels, THRESHOLDS);
    match (levels.len(), thresholds.first()) {
        (_, None) => cx.note("every edges.png is empty (no non-zero pixel): nothing is predicted"),
        (n, Some(_)) if n <= THRESHOLDS => cx.note(format!(
            "edges.png: {n} distinct non-zero level(s) over the dataset, each one a threshold"
        )),
        (n, Some(_)) => cx.note(format!(
            "edges.png: {n} distinct non-zero levels over the dataset; thresholds k/{} of the largest, {}",
            THRESHOLDS + 1,
            fmt3(levels[n - 1] as f64)
        )),
    }
    // An all-empty dataset still gets one curve point (nothing predicted).
    Ok(if thresholds.is_empty() { vec![1.0] } else { thresholds })
}

/// `pr_curve.png`: the precision-recall curve of the sweep and its ODS point.
fn plot_curve(path: &Path, summary: &EdgeBenchmark) -> Result<()> {
    let curve: Vec<(f64, f64)> = summary.curve.iter().map(|p| (p.recall, p.precision)).collect();
    let series = vec![
        Series {
            name: format!("ODS F = {:.3}", summary.ods.f),
            points: curve,
            color: (30, 90, 200),
            line: true,
        },
        Series {
            name: "ODS".into(),
            points: vec![(summary.ods.recall, summary.ods.precision)],
            color: (220, 40, 40),
            line: false,
        },
    ];
    plot_png(
        path,
        "Boundary precision-recall (BSDS)",
        "recall",
        "precision",
        &series,
        Scale::Linear,
        Scale::Linear,
        (640, 480),
    )
}

/// Overlays at the ODS threshold `t`: matched prediction green, unmatched yellow, missed
/// truth red (both thinned, as scored).
fn save_overlays(cx: &mut Context<'_>, state: &EdgesState, t: f32) -> Result<()> {
    for (key, data, map) in &state.kept {
        let mut predicted: Vec<bool> = map.data.iter().map(|&v| v > 0.0 && v >= t).collect();
        let mut truth = data.boundary.any.clone();
        thin_mask(&mut predicted, data.width, data.height);
        thin_mask(&mut truth, data.width, data.height);
        let radius = max_dist_px(data.width, data.height, state.bench.max_dist_frac);
        if let Some(c) = correspond_pixels(&predicted, &truth, data.width, data.height, radius) {
            let mut o = Overlay::from_rgb(data.width, data.height, &data.rgb);
            let missed: Vec<bool> = truth.iter().zip(&c.truth_matched).map(|(t, m)| *t && !m).collect();
            let false_alarm: Vec<bool> = predicted.iter().zip(&c.pred_matched).map(|(p, m)| *p && !m).collect();
            o.mask(&missed, MISS);
            o.mask(&false_alarm, FALSE_ALARM);
            o.mask(&c.pred_matched, HIT);
            cx.save_overlay(key, &o)?;
        }
    }
    Ok(())
}

/// The report's figures of the benchmark `summary` (`levels`: the sweep is over the
/// predictions' levels).
fn scores(summary: &EdgeBenchmark, bench: &EdgeBenchmarkOptions, levels: bool) -> Scores {
    let mut table = vec![
        ("ODS F".to_string(), fmt3(summary.ods.f)),
        (
            "ODS precision / recall".into(),
            format!("{} / {}", fmt3(summary.ods.precision), fmt3(summary.ods.recall)),
        ),
        ("ODS threshold".into(), fmt3(summary.ods.threshold)),
        ("OIS F".into(), fmt3(summary.ois.f)),
        ("AP".into(), fmt3(summary.ap)),
    ];
    for c in &summary.causes {
        table.push((
            format!("recall at ODS, {} boundaries ({} px)", c.name, c.truth_pixels),
            fmt3(c.recall_at_ods),
        ));
    }
    let truth_pixels: usize = summary.counts.first().map_or(0, |c| c.truth);
    let metrics = json!({
        "ods": {"threshold": summary.ods.threshold, "precision": summary.ods.precision, "recall": summary.ods.recall, "f": summary.ods.f},
        "ois": {"precision": summary.ois.precision, "recall": summary.ois.recall, "f": summary.ois.f},
        "ap": summary.ap,
        "max_dist_frac": bench.max_dist_frac,
        "thresholds": summary.curve.iter().map(|p| p.threshold).collect::<Vec<_>>(),
        "threshold_rule": if levels { "levels of edges.png (each level, or k/100 of the largest when more than 99)" } else { "k/100 of the map's full scale" },
        "curve": summary.curve.iter().map(|p| json!({"threshold": p.threshold, "precision": p.precision, "recall": p.recall, "f": p.f})).collect::<Vec<_>>(),
        "causes": summary.causes.iter().map(|c| json!({"name": c.name, "truth_pixels": c.truth_pixels, "recall_at_ods": c.recall_at_ods})).collect::<Vec<_>>(),
        "truth_pixels": truth_pixels,
    });
    Scores {
        headline: Headline {
            name: "ods_f".into(),
            value: summary.ods.f,
            count: truth_pixels,
        },
        metrics,
        table,
    }
}

/// Reads an `edges.png` whatever its size (the first pass only collects levels; the scoring
/// pass checks the size against the frame's).
fn read_edge_png_any_size(path: &Path) -> Result<Option<GrayImage>> {
    if !path.exists() {
        return Ok(None);
    }
    GrayImage::load(path).map(Some)
}
