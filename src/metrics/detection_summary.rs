//! COCO's 12 summary numbers of a box evaluation ([`crate::metrics::detection::evaluate`]),
//! named as metrics.json writes them.

use serde::{Deserialize, Serialize};

/// COCO's 12 bounding-box summary numbers (`COCOeval.stats`, in that order), each a fraction
/// in `[0, 1]`, or -1 where pycocotools gives -1 (no truth in the category or area range).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CocoSummary {
    /// AP averaged over IoU 0.50:0.05:0.95, all areas, 100 detections per image.
    pub ap: f64,
    /// AP at IoU 0.5.
    pub ap50: f64,
    /// AP at IoU 0.75.
    pub ap75: f64,
    /// AP for small truths (area < 32^2 px).
    pub ap_small: f64,
    /// AP for medium truths (32^2 to 96^2 px).
    pub ap_medium: f64,
    /// AP for large truths (area > 96^2 px).
    pub ap_large: f64,
    /// Recall (averaged over IoU 0.50:0.95) with 1 detection per image.
    pub ar1: f64,
    /// Recall with 10 detections per image.
    pub ar10: f64,
    /// Recall with 100 detections per image.
    pub ar100: f64,
    /// Recall for small truths, 100 detections.
    pub ar_small: f64,
    /// Recall for medium truths, 100 detections.
    pub ar_medium: f64,
    /// Recall for large truths, 100 detections.
    pub ar_large: f64,
}

impl CocoSummary {
    /// The field names, in `COCOeval.stats` order.
    pub const NAMES: [&'static str; 12] = [
        "ap",
        "ap50",
        "ap75",
        "ap_small",
        "ap_medium",
        "ap_large",
        "ar1",
        "ar10",
        "ar100",
        "ar_small",
        "ar_medium",
        "ar_large",
    ];

    /// The numbers in `COCOeval.stats` order.
    pub fn to_array(&self) -> [f64; 12] {
        [
            self.ap,
            self.ap50,
            self.ap75,
            self.ap_small,
            self.ap_medium,
            self.ap_large,
            self.ar1,
            self.ar10,
            self.ar100,
            self.ar_small,
            self.ar_medium,
            self.ar_large,
        ]
    }

    pub(crate) fn from_array(s: [f64; 12]) -> Self {
        let [
            ap,
            ap50,
            ap75,
            ap_small,
            ap_medium,
            ap_large,
            ar1,
            ar10,
            ar100,
            ar_small,
            ar_medium,
            ar_large,
        ] = s;
        Self {
            ap,
            ap50,
            ap75,
            ap_small,
            ap_medium,
            ap_large,
            ar1,
            ar10,
            ar100,
            ar_small,
            ar_medium,
            ar_large,
        }
    }
}
