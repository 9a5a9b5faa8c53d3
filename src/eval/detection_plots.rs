//! The physical breakdowns of `camsim eval detection` (which attribute, which bins) and its
//! plots: precision-recall curves at IoU 0.5 and AP50 / recall per bin of each attribute.

use std::path::Path;

use super::detection_physics::ObjectPhysics;
use crate::error::Result;
use crate::metrics::detection_breakdown::BinScore;
use crate::report::plot::{Scale, Series, plot_png};

/// One physical breakdown: an attribute of the truth objects and its bin edges.
#[derive(Clone, Copy, Debug)]
pub struct Breakdown {
    /// The key in `metrics.json`'s `breakdowns` and the plot's file name.
    pub key: &'static str,
    /// What the attribute is, with its unit.
    pub label: &'static str,
    /// Bin edges (increasing; the last bin includes its upper edge).
    pub edges: &'static [f64],
    /// The attribute of an object (None: unknown, left out).
    pub value: fn(&ObjectPhysics) -> Option<f64>,
}

impl Breakdown {
    /// `[lo, hi)` as the tables show it, `>= lo` for an infinite upper edge.
    pub fn bin_label(&self, lo: f64, hi: f64) -> String {
        if hi.is_infinite() {
            format!(">= {lo}")
        } else {
            format!("[{lo}, {hi})")
        }
    }
}

/// The breakdowns, in report order. Sizes split at COCO's 32 and 96 px (sqrt of the area);
/// blur and circle of confusion in octaves from 1 px (below 1 px neither matters to 8 x 8
/// HOG cells); SNR in octaves from 5 (Rose's criterion of visibility) to 40.
pub const BREAKDOWNS: [Breakdown; 5] = [
    Breakdown {
        key: "visible_fraction",
        label: "visible fraction",
        edges: &[0.0, 0.25, 0.5, 0.75, 1.0],
        value: |p| Some(p.visible_fraction),
    },
    Breakdown {
        key: "size_px",
        label: "size sqrt(area) px",
        edges: &[0.0, 16.0, 32.0, 64.0, 96.0, f64::INFINITY],
        value: |p| Some(p.size_px),
    },
    Breakdown {
        key: "blur_px",
        label: "motion blur px",
        edges: &[0.0, 1.0, 2.0, 4.0, 8.0, f64::INFINITY],
        value: |p| p.blur_px,
    },
    Breakdown {
        key: "coc_px",
        label: "circle of confusion px",
        edges: &[0.0, 1.0, 2.0, 4.0, 8.0, f64::INFINITY],
        value: |p| p.coc_px,
    },
    Breakdown {
        key: "snr",
        label: "SNR",
        edges: &[0.0, 5.0, 10.0, 20.0, 40.0, f64::INFINITY],
        value: |p| p.snr,
    },
];

const COLOURS: [(u8, u8, u8); 8] = [
    (30, 30, 30),
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
];

/// Precision against recall at IoU 0.5, one curve per `(name, points)` (the first is
/// usually `all`).
pub fn write_pr_plot(path: &Path, curves: &[(String, Vec<(f64, f64)>)]) -> Result<()> {
    let series: Vec<Series> = curves
        .iter()
        .enumerate()
        .map(|(i, (name, points))| Series {
            name: name.clone(),
            points: points.clone(),
            color: COLOURS[i % COLOURS.len()],
            line: true,
        })
        .collect();
    plot_png(
        path,
        "Precision-recall at IoU 0.5 (COCO interpolation)",
        "recall",
        "precision",
        &series,
        Scale::Linear,
        Scale::Linear,
        (720, 480),
    )
}

/// AP50 and recall at IoU 0.5 per bin of `breakdown`, at each bin's centre (an open last
/// bin at 1.5 x its lower edge); empty bins are left out.
pub fn write_breakdown_plot(path: &Path, breakdown: &Breakdown, bins: &[BinScore]) -> Result<()> {
    let centre = |b: &BinScore| {
        if b.hi.is_finite() {
            0.5 * (b.lo + b.hi)
        } else {
            1.5 * b.lo.max(1.0)
        }
    };
    let filled: Vec<&BinScore> = bins.iter().filter(|b| b.count > 0).collect();
    let series = [
        Series {
            name: "AP50".into(),
            points: filled.iter().map(|b| (centre(b), b.ap50.max(0.0))).collect(),
            color: COLOURS[1],
            line: true,
        },
        Series {
            name: "recall at IoU 0.5".into(),
            points: filled.iter().map(|b| (centre(b), b.recall50.max(0.0))).collect(),
            color: COLOURS[2],
            line: true,
        },
    ];
    plot_png(
        path,
        &format!("Detection vs {}", breakdown.label),
        breakdown.label,
        "AP50, recall",
        &series,
        Scale::Linear,
        Scale::Linear,
        (720, 480),
    )
}
