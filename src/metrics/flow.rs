//! Dense optical flow against the flow truth: endpoint error, KITTI 2015 Fl, Middlebury angular
//! error, Sintel's speed buckets and per-instance endpoint error.
//!
//! Flow is in pixels, `(du, dv)` = the displacement of a pixel's surface point from this frame
//! to the next, u right and v down (DESIGN.md's pixel convention). Planes are row-major f32,
//! `width * height` values, index `v * width + u`. Only pixels where the truth is *valid* are
//! scored (KITTI's sparse truth, pixels that leave the view, ...); *occluded* pixels (visible in
//! this frame, hidden in the next) are a subset that is scored separately, and their truth is
//! still the surface point's motion. Every mean is over its pixel set and `None` when that set
//! is empty. Per-pixel errors are computed in f64 from the f32 planes.
//!
//! - Endpoint error (EPE): `|(du, dv) - (du_gt, dv_gt)|`, px; `epe` over valid pixels, `epe_noc`
//!   over valid non-occluded, `epe_occ` over valid occluded ones (Sintel's "all", "matched",
//!   "unmatched"; KITTI's "all" and "noc").
//! - Fl (Menze & Geiger, "Object Scene Flow for Autonomous Vehicles", CVPR 2015; the KITTI 2015
//!   devkit's `flow_error`): a pixel is an outlier when its EPE is > 3 px *and* > 5 % of the
//!   truth's magnitude (both strict, tested as `epe > 0.05 * |gt|`, so a zero truth with an
//!   EPE > 3 is an outlier, as the devkit's division by zero gives). `fl_all` is the outlier
//!   fraction over valid pixels, `fl_noc` over valid non-occluded ones; fractions in [0, 1]
//!   (KITTI prints percentages). KITTI's Fl-bg / Fl-fg need a foreground mask and are left to
//!   the caller ([`kitti_outlier`] per pixel).
//! - Angular error (Baker et al., "A Database and Evaluation Methodology for Optical Flow",
//!   IJCV 2011): the angle between the space-time vectors `(du, dv, 1)` and
//!   `(du_gt, dv_gt, 1)`, degrees, the cosine clamped to [-1, 1]; mean over valid pixels.
//! - Speed buckets (Butler et al., "A Naturalistic Open Source Movie for Optical Flow
//!   Evaluation", ECCV 2012, and the Sintel benchmark's s0-10 / s10-40 / s40+ columns): EPE over
//!   valid pixels whose *truth* speed `|gt|` is in [0, 10), [10, 40) and [40, inf) px/frame. The
//!   benchmark says "lower than 10", "between 10 and 40", "larger than 40"; a speed of exactly
//!   10 or 40 is put in the upper bucket (half-open intervals), the reading that makes the three
//!   buckets a partition.
//! - Per-instance EPE: EPE over the valid pixels of each instance id (camsim's `instance_id`
//!   plane, u32; every id present, background included), in increasing id order.

use std::collections::BTreeMap;

use glam::DVec2;
use serde::Serialize;

/// KITTI 2015's absolute outlier threshold, px.
pub const KITTI_OUTLIER_PX: f64 = 3.0;

/// KITTI 2015's relative outlier threshold, a fraction of the truth's magnitude.
pub const KITTI_OUTLIER_REL: f64 = 0.05;

/// Sintel's speed bucket edges, px/frame: s0-10 is `[0, 10)`, s10-40 `[10, 40)`, s40+ `[40, inf)`.
pub const SINTEL_SPEED_EDGES: [f64; 2] = [10.0, 40.0];

/// One flow field's two planes, pixels per frame, row-major (`v * width + u`).
#[derive(Clone, Copy, Debug)]
pub struct FlowPlanes<'a> {
    /// Horizontal displacement (right positive), px.
    pub du: &'a [f32],
    /// Vertical displacement (down positive), px.
    pub dv: &'a [f32],
}

/// The flow truth of one frame: the truth planes and the pixel masks that select what is scored.
#[derive(Clone, Copy, Debug)]
pub struct FlowTruth<'a> {
    /// Truth flow, px.
    pub flow: FlowPlanes<'a>,
    /// Pixels whose truth is defined; only these are scored.
    pub valid: &'a [bool],
    /// Pixels visible in this frame and hidden in the next.
    pub occluded: &'a [bool],
    /// Optional instance id per pixel (camsim's `instance_id` plane) for per-instance EPE.
    pub instance_id: Option<&'a [u32]>,
}

/// The EPE of one instance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct InstanceEpe {
    /// The instance id.
    pub id: u32,
    /// Its valid pixels.
    pub pixels: usize,
    /// Mean EPE over them, px.
    pub epe: f64,
}

/// Flow figures of one frame (see the module docs for each definition). Errors in px, angles in
/// degrees, Fl as a fraction; `None` where the pixel set is empty.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FlowMetrics {
    /// Mean EPE over valid pixels, px.
    pub epe: Option<f64>,
    /// Mean EPE over valid non-occluded pixels, px.
    pub epe_noc: Option<f64>,
    /// Mean EPE over valid occluded pixels, px.
    pub epe_occ: Option<f64>,
    /// KITTI 2015 outlier fraction over valid pixels.
    pub fl_all: Option<f64>,
    /// KITTI 2015 outlier fraction over valid non-occluded pixels.
    pub fl_noc: Option<f64>,
    /// Mean Middlebury angular error over valid pixels, degrees.
    pub angular_error_deg: Option<f64>,
    /// Sintel s0-10: mean EPE over valid pixels with truth speed in [0, 10) px.
    pub s0_10: Option<f64>,
    /// Sintel s10-40: mean EPE over valid pixels with truth speed in [10, 40) px.
    pub s10_40: Option<f64>,
    /// Sintel s40+: mean EPE over valid pixels with truth speed >= 40 px.
    pub s40_plus: Option<f64>,
    /// EPE per instance id, increasing ids; empty without an instance map.
    pub per_instance: Vec<InstanceEpe>,
    /// Valid pixels.
    pub valid_pixels: usize,
    /// Valid occluded pixels.
    pub occluded_pixels: usize,
}

/// Why a flow could not be scored.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FlowError {
    /// `width * height` overflows.
    #[error("image size {width}x{height} is too large")]
    ImageTooLarge {
        /// Width, px.
        width: usize,
        /// Height, px.
        height: usize,
    },
    /// A plane or mask does not have `width * height` values.
    #[error("{name} has {len} values, expected {expected}")]
    PlaneSize {
        /// Which plane: "du", "dv", "truth du", "truth dv", "valid", "occluded", "instance_id".
        name: &'static str,
        /// Its length.
        len: usize,
        /// `width * height`.
        expected: usize,
    },
    /// A predicted or truth value at a valid pixel is NaN or infinite (row-major index).
    #[error("{name} is not finite at pixel {index}")]
    NotFinite {
        /// "du", "dv", "truth du" or "truth dv".
        name: &'static str,
        /// The pixel's index `v * width + u`.
        index: usize,
    },
}

/// The endpoint error `|pred - truth|`, px.
pub fn endpoint_error(pred: DVec2, truth: DVec2) -> f64 {
    (pred - truth).length()
}

/// Whether a pixel is a KITTI 2015 outlier: EPE > 3 px and EPE > 5 % of the truth magnitude.
pub fn kitti_outlier(epe: f64, truth_magnitude: f64) -> bool {
    epe > KITTI_OUTLIER_PX && epe > KITTI_OUTLIER_REL * truth_magnitude
}

/// Middlebury's angular error between `(pred, 1)` and `(truth, 1)`, degrees in [0, 180).
pub fn angular_error_deg(pred: DVec2, truth: DVec2) -> f64 {
    let cos = (1.0 + pred.dot(truth)) / ((1.0 + pred.length_squared()) * (1.0 + truth.length_squared())).sqrt();
    cos.clamp(-1.0, 1.0).acos().to_degrees()
}

/// Sintel's speed bucket of a truth speed `|gt|`, px/frame: 0 for [0, 10), 1 for [10, 40),
/// 2 for [40, inf).
pub fn speed_bucket(speed: f64) -> usize {
    SINTEL_SPEED_EDGES.iter().filter(|&&edge| speed >= edge).count()
}

/// A running mean.
#[derive(Clone, Copy, Debug, Default)]
struct Mean {
    sum: f64,
    n: usize,
}

impl Mean {
    fn add(&mut self, x: f64) {
        self.sum += x;
        self.n += 1;
    }

    fn get(self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
}

/// Checks every plane's length against `width * height` and returns it.
fn check_sizes(width: usize, height: usize, pred: &FlowPlanes, truth: &FlowTruth) -> Result<usize, FlowError> {
    let expected = width
        .checked_mul(height)
        .ok_or(FlowError::ImageTooLarge { width, height })?;
    let lens = [
        ("du", pred.du.len()),
        ("dv", pred.dv.len()),
        ("truth du", truth.flow.du.len()),
        ("truth dv", truth.flow.dv.len()),
        ("valid", truth.valid.len()),
        ("occluded", truth.occluded.len()),
        ("instance_id", truth.instance_id.map_or(expected, <[u32]>::len)),
    ];
    match lens.iter().find(|(_, len)| *len != expected) {
        Some(&(name, len)) => Err(FlowError::PlaneSize { name, len, expected }),
        None => Ok(expected),
    }
}

/// Reads pixel `i` of a flow as f64, failing on a non-finite value.
fn read(planes: &FlowPlanes, i: usize, names: [&'static str; 2]) -> Result<DVec2, FlowError> {
    let (u, v) = (planes.du[i], planes.dv[i]);
    for (name, x) in names.into_iter().zip([u, v]) {
        if !x.is_finite() {
            return Err(FlowError::NotFinite { name, index: i });
        }
    }
    Ok(DVec2::new(f64::from(u), f64::from(v)))
}

/// Scores a predicted flow of `width` x `height` pixels against the truth: EPE (all, noc, occ),
/// KITTI 2015 Fl (all, noc), Middlebury angular error, Sintel's speed buckets and, with an
/// instance map, per-instance EPE. Invalid truth pixels are skipped whatever their values; a
/// non-finite value at a valid pixel is an error (dense predictions are expected, as Sintel
/// does; KITTI's devkit would fill holes first).
pub fn flow_metrics(
    width: usize,
    height: usize,
    pred: &FlowPlanes,
    truth: &FlowTruth,
) -> Result<FlowMetrics, FlowError> {
    let mut totals = FlowTotals::default();
    totals.add(width, height, pred, truth)?;
    Ok(totals.metrics())
}

/// The running sums behind [`flow_metrics`] over any number of frames: every mean of the
/// result is over all the valid pixels of all the frames added (Sintel's and KITTI's dataset
/// figures are pixel-weighted the same way: the devkits sum errors and outliers over images).
#[derive(Clone, Debug, Default)]
pub struct FlowTotals {
    all: Mean,
    noc: Mean,
    occ: Mean,
    angular: Mean,
    fl_all: Mean,
    fl_noc: Mean,
    buckets: [Mean; 3],
    instances: BTreeMap<u32, Mean>,
}

impl FlowTotals {
    /// Adds one frame's prediction against its truth (see [`flow_metrics`]).
    pub fn add(&mut self, width: usize, height: usize, pred: &FlowPlanes, truth: &FlowTruth) -> Result<(), FlowError> {
        let pixels = check_sizes(width, height, pred, truth)?;
        for i in (0..pixels).filter(|&i| truth.valid[i]) {
            let p = read(pred, i, ["du", "dv"])?;
            let g = read(&truth.flow, i, ["truth du", "truth dv"])?;
            let epe = endpoint_error(p, g);
            let speed = g.length();
            let outlier = if kitti_outlier(epe, speed) { 1.0 } else { 0.0 };
            self.all.add(epe);
            self.fl_all.add(outlier);
            self.angular.add(angular_error_deg(p, g));
            self.buckets[speed_bucket(speed)].add(epe);
            if truth.occluded[i] {
                self.occ.add(epe);
            } else {
                self.noc.add(epe);
                self.fl_noc.add(outlier);
            }
            if let Some(ids) = truth.instance_id {
                self.instances.entry(ids[i]).or_default().add(epe);
            }
        }
        Ok(())
    }

    /// The figures over everything added.
    pub fn metrics(&self) -> FlowMetrics {
        let per_instance = self
            .instances
            .iter()
            .filter_map(|(&id, m)| {
                Some(InstanceEpe {
                    id,
                    pixels: m.n,
                    epe: m.get()?,
                })
            })
            .collect();
        FlowMetrics {
            epe: self.all.get(),
            epe_noc: self.noc.get(),
            epe_occ: self.occ.get(),
            fl_all: self.fl_all.get(),
            fl_noc: self.fl_noc.get(),
            angular_error_deg: self.angular.get(),
            s0_10: self.buckets[0].get(),
            s10_40: self.buckets[1].get(),
            s40_plus: self.buckets[2].get(),
            per_instance,
            valid_pixels: self.all.n,
            occluded_pixels: self.occ.n,
        }
    }
}

/// The endpoint error of every pixel, px (NaN where the truth is invalid or either flow is
/// not finite): the error map's values.
pub fn epe_map(pred: &FlowPlanes, truth: &FlowTruth) -> Vec<f32> {
    (0..truth.valid.len())
        .map(|i| {
            let (p, g) = (
                DVec2::new(f64::from(pred.du[i]), f64::from(pred.dv[i])),
                DVec2::new(f64::from(truth.flow.du[i]), f64::from(truth.flow.dv[i])),
            );
            if truth.valid[i] && p.is_finite() && g.is_finite() {
                endpoint_error(p, g) as f32
            } else {
                f32::NAN
            }
        })
        .collect()
}

#[cfg(test)]
#[path = "flow_tests.rs"]
mod tests;
