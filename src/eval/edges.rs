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

use std::path::Path;

use rayon::prelude::*;
use serde_json::json;

use super::dataset::{EvalDataset, FrameData};
use super::predictions::read_edge_png;
use super::report::{Headline, TaskReport, fmt3};
use super::{EvalOptions, overlay_file, progress, source};
use crate::error::{Error, Result};
use crate::metrics::edge_summary::aggregate_edges;
use crate::metrics::edges::{
    CauseMask, EdgeBenchmarkOptions, correspond_pixels, evaluate_soft_edges, evaluate_soft_edges_at, level_thresholds,
    max_dist_px,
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

/// Scores edge maps over `dataset` (camsim's Canny, or `edges.png` predictions).
pub fn evaluate(dataset: &EvalDataset, out: &Path, options: &EvalOptions) -> Result<TaskReport> {
    let bench = EdgeBenchmarkOptions {
        normalise_by_max: false,
        thresholds: THRESHOLDS,
        ..Default::default()
    };
    let canny_options = CannyOptions::default();
    let bar = progress(dataset.frames.len(), "eval edges", options.quiet);
    let mut per_image = Vec::new();
    let mut kept = Vec::new();
    let mut notes = Vec::new();
    let mut missing = 0;
    // Predictions: a first pass over the maps collects their levels, which set the sweep.
    let sweep = match &options.predictions {
        None => None,
        Some(pred) => {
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
                (_, None) => notes.push("every edges.png is empty (no non-zero pixel): nothing is predicted".into()),
                (n, Some(_)) if n <= THRESHOLDS => notes.push(format!(
                    "edges.png: {n} distinct non-zero level(s) over the dataset, each one a threshold"
                )),
                (n, Some(_)) => notes.push(format!(
                    "edges.png: {n} distinct non-zero levels over the dataset; thresholds k/{} of the largest, {}",
                    THRESHOLDS + 1,
                    fmt3(levels[n - 1] as f64)
                )),
            }
            // An all-empty dataset still gets one curve point (nothing predicted).
            Some(if thresholds.is_empty() { vec![1.0] } else { thresholds })
        }
    };
    for frame in &dataset.frames {
        let data = FrameData::load(frame)?;
        let map = match &options.predictions {
            None => canny_ladder(&data.gray, &canny_options),
            Some(pred) => {
                let path = pred.join(&frame.key).join("edges.png");
                match read_edge_png(&path, data.width, data.height)? {
                    Some(m) => m,
                    None => {
                        missing += 1;
                        GrayImage::new(data.width, data.height)
                    }
                }
            }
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
        let eval = match &sweep {
            None => evaluate_soft_edges(&map.data, &b.any, &causes, data.width, data.height, &bench),
            Some(t) => evaluate_soft_edges_at(&map.data, &b.any, &causes, data.width, data.height, &bench, t),
        }
        .map_err(|e| Error::Runtime(format!("{}: {e}", frame.key)))?;
        per_image.push(eval);
        if kept.len() < options.overlays {
            kept.push((frame.key.clone(), data, map));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    if missing > 0 {
        notes.push(format!("{missing} frame(s) had no edges.png: scored as empty maps"));
    }
    let summary = aggregate_edges(&per_image).map_err(Error::Runtime)?;

    let mut files = Vec::new();
    let curve: Vec<(f64, f64)> = summary.curve.iter().map(|p| (p.recall, p.precision)).collect();
    let pr_path = out.join("pr_curve.png");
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
    if summary.counts.iter().any(|c| c.pred > 0) {
        plot_png(
            &pr_path,
            "Boundary precision-recall (BSDS)",
            "recall",
            "precision",
            &series,
            Scale::Linear,
            Scale::Linear,
            (640, 480),
        )?;
        files.push("pr_curve.png".to_string());
    }
    // Overlays at the ODS threshold: matched prediction green, unmatched yellow, missed truth red
    // (both thinned, as scored).
    for (key, data, map) in &kept {
        let t = summary.ods.threshold as f32;
        let mut predicted: Vec<bool> = map.data.iter().map(|&v| v > 0.0 && v >= t).collect();
        let mut truth = data.boundary.any.clone();
        thin_mask(&mut predicted, data.width, data.height);
        thin_mask(&mut truth, data.width, data.height);
        let radius = max_dist_px(data.width, data.height, bench.max_dist_frac);
        if let Some(c) = correspond_pixels(&predicted, &truth, data.width, data.height, radius) {
            let mut o = Overlay::from_rgb(data.width, data.height, &data.rgb);
            let missed: Vec<bool> = truth.iter().zip(&c.truth_matched).map(|(t, m)| *t && !m).collect();
            let false_alarm: Vec<bool> = predicted.iter().zip(&c.pred_matched).map(|(p, m)| *p && !m).collect();
            o.mask(&missed, MISS);
            o.mask(&false_alarm, FALSE_ALARM);
            o.mask(&c.pred_matched, HIT);
            let name = overlay_file(key);
            o.save(&out.join(&name))?;
            files.push(name);
        }
    }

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
        "threshold_rule": if sweep.is_some() { "levels of edges.png (each level, or k/100 of the largest when more than 99)" } else { "k/100 of the map's full scale" },
        "curve": summary.curve.iter().map(|p| json!({"threshold": p.threshold, "precision": p.precision, "recall": p.recall, "f": p.f})).collect::<Vec<_>>(),
        "causes": summary.causes.iter().map(|c| json!({"name": c.name, "truth_pixels": c.truth_pixels, "recall_at_ods": c.recall_at_ods})).collect::<Vec<_>>(),
        "truth_pixels": truth_pixels,
    });
    Ok(TaskReport {
        task: String::new(),
        source: source(options, "canny (hysteresis ladder)"),
        dataset: String::new(),
        frames: dataset.frames.len(),
        pairs: 0,
        headline: Headline {
            name: "ods_f".into(),
            value: summary.ods.f,
            count: truth_pixels,
        },
        metrics,
        table,
        files,
        notes,
    })
}

/// Reads an `edges.png` whatever its size (the first pass only collects levels; the scoring
/// pass checks the size against the frame's).
fn read_edge_png_any_size(path: &Path) -> Result<Option<GrayImage>> {
    if !path.exists() {
        return Ok(None);
    }
    GrayImage::load(path).map(Some)
}
