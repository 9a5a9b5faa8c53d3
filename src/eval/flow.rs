//! `camsim eval flow`: dense optical flow between consecutive frames against the truth motion
//! field (`flow_fwd` of the pair's first frame, carried by each pixel's surface point, not
//! estimated). Scored with [`crate::metrics::flow`]: endpoint error over all, non-occluded and
//! occluded pixels, KITTI 2015 Fl-all / Fl-noc, the Middlebury angular error, Sintel's speed
//! buckets and per-instance EPE, every figure pixel-weighted over the whole dataset (as the
//! Sintel and KITTI devkits sum over images).
//!
//! Truth pixels whose surface point leaves the view by the next frame are not scored (KITTI's
//! invalid pixels); pixels hidden in the next frame are scored as "occluded" with their surface
//! point's motion. Predictions: `PRED/KEY/flow.flo` (Middlebury) or `PRED/KEY/flow_kitti.png`
//! (KITTI 16-bit; its invalid pixels are scored as zero flow) in the pair's first frame's
//! folder; a pair with neither is scored as zero flow and counted missing. A prediction
//! without a finite value at a scored pixel is an error naming the file and the pixel.
//!
//! camsim's methods (`--method`): `lucas-kanade` (pyramidal dense Lucas-Kanade, the default)
//! and `horn-schunck` (Horn & Schunck 1981, coarse to fine).

use std::path::Path;

use serde_json::json;

use super::dataset::{EvalFrame, FrameData, Visit};
use super::predictions::{bad_prediction, input_error};
use super::report::{Headline, fmt3};
use super::task::{Context, MethodInfo, Scores, Task, TaskInfo, Walk};
use crate::error::Result;
use crate::image::flo::read_flo;
use crate::image::kitti::read_kitti_flow;
use crate::integrator::truth::{OCCLUDED, OUT_OF_VIEW};
use crate::metrics::flow::{FlowPlanes, FlowTotals, FlowTruth, epe_map};
use crate::report::flow_colour::{epe_map_rgb, flow_to_rgb};
use crate::report::overlay::Overlay;
use crate::report::plot::{Scale, Series, plot_png};
use crate::vision::dense_lk::{DenseLkOptions, dense_lucas_kanade};
use crate::vision::flow_field::FlowField;
use crate::vision::gray::GrayImage;
use crate::vision::horn_schunck::{HornSchunckOptions, horn_schunck};

/// The error maps' colour scale: EPE from 0 to this many pixels.
const EPE_MAP_MAX_PX: f32 = 5.0;

/// The EPE histogram's bin width and range, px.
const HISTOGRAM_BIN_PX: f64 = 0.25;
const HISTOGRAM_BINS: usize = 80;

/// `camsim eval flow`: camsim's dense flow or `flow.flo` predictions against the truth motion.
#[derive(Clone, Copy, Debug, Default)]
pub struct Flow;

/// The running totals of [`Flow`].
#[derive(Debug, Default)]
pub struct FlowState {
    totals: FlowTotals,
    per_pair: Vec<serde_json::Value>,
    histogram: Vec<u64>,
}

const METHODS: &[MethodInfo] = &[
    MethodInfo {
        name: "lucas-kanade",
        algorithm: "dense pyramidal lucas-kanade",
    },
    MethodInfo {
        name: "horn-schunck",
        algorithm: "horn-schunck (coarse to fine)",
    },
];

impl Task for Flow {
    /// The frame's grey image when camsim's method runs.
    type Frame = Option<GrayImage>;
    type State = FlowState;

    fn info(&self) -> TaskInfo {
        TaskInfo {
            name: "flow",
            summary: "Dense optical flow between consecutive frames vs the truth motion field (EPE, KITTI Fl, angular error)",
            algorithm: METHODS[0].algorithm,
            prediction_file: "flow.flo",
            alternative_files: &["flow_kitti.png"],
            missing_note: "pair(s) had no flow.flo or flow_kitti.png: scored as zero flow",
            walk: Walk::Pairs,
            one_file: false,
            methods: METHODS,
        }
    }

    fn frame(
        &self,
        cx: &mut Context<'_>,
        _: &mut FlowState,
        _: usize,
        _: &EvalFrame,
        data: &FrameData,
    ) -> Result<Option<GrayImage>> {
        Ok(cx.predictions().is_none().then(|| data.gray.clone()))
    }

    fn pair(
        &self,
        cx: &mut Context<'_>,
        state: &mut FlowState,
        index: usize,
        (fa, da, ga): Visit<'_, Option<GrayImage>>,
        (_, _, gb): Visit<'_, Option<GrayImage>>,
    ) -> Result<()> {
        let (w, h) = (da.width, da.height);
        let flow = match (ga, gb) {
            (Some(a), Some(b)) => camsim_flow(cx, a, b),
            _ => match read_predicted_flow(cx, &fa.key, w, h)? {
                Some(f) => f,
                None => {
                    cx.missing();
                    FlowField {
                        width: w,
                        height: h,
                        du: vec![0.0; w * h],
                        dv: vec![0.0; w * h],
                    }
                }
            },
        };
        let valid: Vec<bool> = da
            .occlusion_fwd
            .iter()
            .zip(da.flow_fwd.0.iter().zip(&da.flow_fwd.1))
            .map(|(&o, (u, v))| o & OUT_OF_VIEW == 0 && u.is_finite() && v.is_finite())
            .collect();
        let occluded: Vec<bool> = da.occlusion_fwd.iter().map(|&o| o & OCCLUDED != 0).collect();
        let truth = FlowTruth {
            flow: FlowPlanes {
                du: &da.flow_fwd.0,
                dv: &da.flow_fwd.1,
            },
            valid: &valid,
            occluded: &occluded,
            instance_id: Some(&da.instance_id),
        };
        let pred = FlowPlanes {
            du: &flow.du,
            dv: &flow.dv,
        };
        let source = predicted_file(cx, &fa.key);
        let located = |e: crate::metrics::flow::FlowError| {
            let at = match e {
                crate::metrics::flow::FlowError::NotFinite { index, .. } => {
                    format!(
                        " at pixel ({}, {}), which is scored (dense flow is expected)",
                        index % w,
                        index / w
                    )
                }
                _ => String::new(),
            };
            crate::error::Error::Usage(format!("{source}: {e}{at}"))
        };
        let mut one = FlowTotals::default();
        one.add(w, h, &pred, &truth).map_err(located)?;
        state.totals.add(w, h, &pred, &truth).map_err(located)?;
        let m = one.metrics();
        state
            .per_pair
            .push(json!({"key": fa.key, "epe": m.epe, "epe_noc": m.epe_noc, "fl_all": m.fl_all}));
        let errors = epe_map(&pred, &truth);
        if state.histogram.is_empty() {
            state.histogram = vec![0; HISTOGRAM_BINS + 1];
        }
        for e in errors.iter().filter(|e| e.is_finite()) {
            let bin = ((f64::from(*e) / HISTOGRAM_BIN_PX) as usize).min(HISTOGRAM_BINS);
            state.histogram[bin] += 1;
        }
        if cx.wants_overlay(index) {
            let sheet = flow_sheet(da, &flow, &errors, &valid);
            cx.save_overlay(&fa.key, &sheet)?;
        }
        Ok(())
    }

    fn finish(&self, cx: &mut Context<'_>, state: FlowState) -> Result<Scores> {
        let m = state.totals.metrics();
        if !state.histogram.is_empty() {
            let total: u64 = state.histogram.iter().sum();
            let points: Vec<(f64, f64)> = state
                .histogram
                .iter()
                .enumerate()
                .take(HISTOGRAM_BINS)
                .map(|(i, &n)| ((i as f64 + 0.5) * HISTOGRAM_BIN_PX, n as f64 / total.max(1) as f64))
                .collect();
            cx.write_file("epe_histogram.png", |p| plot_histogram(p, points))?;
            let beyond = state.histogram[HISTOGRAM_BINS] as f64 / total.max(1) as f64;
            cx.note(format!(
                "epe_histogram.png: {:.1} % of the scored pixels have an EPE beyond {} px (off the plot)",
                100.0 * beyond,
                HISTOGRAM_BINS as f64 * HISTOGRAM_BIN_PX
            ));
        }
        let opt = |v: Option<f64>| v.map_or_else(|| "n/a".to_string(), fmt3);
        let table = vec![
            ("EPE, all valid pixels (px)".to_string(), opt(m.epe)),
            ("EPE, non-occluded (px)".into(), opt(m.epe_noc)),
            ("EPE, occluded (px)".into(), opt(m.epe_occ)),
            ("KITTI Fl-all (fraction > 3 px and > 5 %)".into(), opt(m.fl_all)),
            ("KITTI Fl-noc".into(), opt(m.fl_noc)),
            ("angular error (deg)".into(), opt(m.angular_error_deg)),
            (
                "EPE s0-10 / s10-40 / s40+ (px)".into(),
                format!("{} / {} / {}", opt(m.s0_10), opt(m.s10_40), opt(m.s40_plus)),
            ),
            (
                "valid / occluded pixels".into(),
                format!("{} / {}", m.valid_pixels, m.occluded_pixels),
            ),
        ];
        let inliers = m.fl_all.map_or(0.0, |f| 1.0 - f);
        let mut metrics = serde_json::to_value(&m).unwrap_or_default();
        if let Some(o) = metrics.as_object_mut() {
            o.insert("pairs".into(), serde_json::Value::Array(state.per_pair));
            o.insert("epe_histogram_bin_px".into(), json!(HISTOGRAM_BIN_PX));
            o.insert("epe_histogram".into(), json!(state.histogram));
        }
        Ok(Scores {
            headline: Headline {
                name: "fl_all_inliers".into(),
                value: inliers,
                count: m.valid_pixels,
            },
            metrics,
            table,
        })
    }
}

/// camsim's flow from `a` to `b` by the chosen method.
fn camsim_flow(cx: &Context<'_>, a: &GrayImage, b: &GrayImage) -> FlowField {
    match cx.method().map(|m| m.name) {
        Some("horn-schunck") => horn_schunck(a, b, &HornSchunckOptions::default()),
        _ => dense_lucas_kanade(a, b, &DenseLkOptions::default()),
    }
}

/// What a scoring error names: the prediction file read for the pair starting at `key`, or
/// the pair itself when camsim's method ran.
fn predicted_file(cx: &Context<'_>, key: &str) -> String {
    match (
        cx.prediction_path(key, "flow.flo"),
        cx.prediction_path(key, "flow_kitti.png"),
    ) {
        (Some(flo), _) if flo.exists() => flo.display().to_string(),
        (_, Some(kitti)) if kitti.exists() => kitti.display().to_string(),
        _ => format!("the flow of the pair starting at {key}"),
    }
}

/// The predicted flow of the pair starting at frame `key`: `flow.flo`, else `flow_kitti.png`
/// (invalid pixels as zero flow); None when neither exists. Errors name the file when it is
/// malformed or not the frame's size; a `.flo` "unknown" value is read as NaN (an error
/// where the pixel is scored).
fn read_predicted_flow(cx: &Context<'_>, key: &str, width: usize, height: usize) -> Result<Option<FlowField>> {
    let (Some(flo), Some(kitti)) = (
        cx.prediction_path(key, "flow.flo"),
        cx.prediction_path(key, "flow_kitti.png"),
    ) else {
        return Ok(None);
    };
    let size_error = |path: &Path, w: u32, h: u32| {
        input_error(
            path,
            0,
            format!("the flow is {w}x{h}, expected the frame's {width}x{height}"),
        )
    };
    if flo.exists() {
        let (w, h, du, dv) = read_flo(&flo).map_err(bad_prediction)?;
        if (w as usize, h as usize) != (width, height) {
            return Err(size_error(&flo, w, h));
        }
        // Middlebury's "unknown" (> 1e9) becomes NaN: an error where the pixel is scored.
        let known = |x: f32| if x.abs() > 1e9 { f32::NAN } else { x };
        let (du, dv) = (du.into_iter().map(known).collect(), dv.into_iter().map(known).collect());
        return Ok(Some(FlowField { width, height, du, dv }));
    }
    if kitti.exists() {
        let k = read_kitti_flow(&kitti).map_err(bad_prediction)?;
        if (k.width as usize, k.height as usize) != (width, height) {
            return Err(size_error(&kitti, k.width, k.height));
        }
        return Ok(Some(FlowField {
            width,
            height,
            du: k.u,
            dv: k.v,
        }));
    }
    Ok(None)
}

/// A 2 x 2 sheet: the frame, the truth flow, the predicted flow (both in the Middlebury colour
/// code, scaled by the truth's largest valid motion) and the EPE map (0 to
/// [`EPE_MAP_MAX_PX`] px; grey where not scored).
fn flow_sheet(da: &FrameData, flow: &FlowField, errors: &[f32], valid: &[bool]) -> Overlay {
    let (w, h) = (da.width, da.height);
    let max = da
        .flow_fwd
        .0
        .iter()
        .zip(&da.flow_fwd.1)
        .zip(valid)
        .filter(|(_, v)| **v)
        .map(|((u, v), _)| u.hypot(*v))
        .fold(0.0f32, f32::max)
        .max(1e-3);
    let tiles = [
        da.rgb.clone(),
        flow_to_rgb(&da.flow_fwd.0, &da.flow_fwd.1, Some(max)),
        flow_to_rgb(&flow.du, &flow.dv, Some(max)),
        epe_map_rgb(errors, valid, EPE_MAP_MAX_PX),
    ];
    let mut rgb = vec![0u8; 4 * w * h * 3];
    for (t, tile) in tiles.iter().enumerate() {
        let (ox, oy) = ((t % 2) * w, (t / 2) * h);
        for y in 0..h {
            let dst = 3 * ((oy + y) * 2 * w + ox);
            rgb[dst..dst + 3 * w].copy_from_slice(&tile[3 * y * w..3 * (y + 1) * w]);
        }
    }
    Overlay {
        width: 2 * w,
        height: 2 * h,
        rgb,
    }
}

fn plot_histogram(path: &Path, points: Vec<(f64, f64)>) -> Result<()> {
    plot_png(
        path,
        "Endpoint error histogram",
        "endpoint error (px)",
        "fraction of scored pixels",
        &[Series {
            name: "EPE".into(),
            points,
            color: (30, 90, 200),
            line: true,
        }],
        Scale::Linear,
        Scale::Linear,
        (720, 480),
    )
}
