//! Tests of [`super`] (dense flow metrics) against hand-computed examples.

use super::*;

/// Owned planes for a test: prediction, truth, masks and ids, one entry per pixel.
struct Case {
    pred: (Vec<f32>, Vec<f32>),
    truth: (Vec<f32>, Vec<f32>),
    valid: Vec<bool>,
    occluded: Vec<bool>,
    ids: Option<Vec<u32>>,
}

impl Case {
    /// Pixels as `(pred, truth, valid, occluded)`.
    fn new(pixels: &[([f32; 2], [f32; 2], bool, bool)]) -> Self {
        Case {
            pred: (
                pixels.iter().map(|p| p.0[0]).collect(),
                pixels.iter().map(|p| p.0[1]).collect(),
            ),
            truth: (
                pixels.iter().map(|p| p.1[0]).collect(),
                pixels.iter().map(|p| p.1[1]).collect(),
            ),
            valid: pixels.iter().map(|p| p.2).collect(),
            occluded: pixels.iter().map(|p| p.3).collect(),
            ids: None,
        }
    }

    /// Scores the case as a `width` x (pixels / width) image.
    fn score(&self, width: usize) -> Result<FlowMetrics, FlowError> {
        let pred = FlowPlanes {
            du: &self.pred.0,
            dv: &self.pred.1,
        };
        let truth = FlowTruth {
            flow: FlowPlanes {
                du: &self.truth.0,
                dv: &self.truth.1,
            },
            valid: &self.valid,
            occluded: &self.occluded,
            instance_id: self.ids.as_deref(),
        };
        flow_metrics(width, self.valid.len() / width, &pred, &truth)
    }
}

fn close(a: Option<f64>, b: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() < 1e-9)
}

#[test]
fn epe_over_all_noc_occ_and_instances() {
    // 2 x 2: EPE |(1,0)-(1,0)| = 0 (noc), |(3,4)-(0,0)| = 5 (noc), |(2,0)-(2,2)| = 2 (occluded);
    // pixel 3 invalid with a NaN prediction, which must be skipped.
    let mut case = Case::new(&[
        ([1.0, 0.0], [1.0, 0.0], true, false),
        ([3.0, 4.0], [0.0, 0.0], true, false),
        ([2.0, 0.0], [2.0, 2.0], true, true),
        ([f32::NAN, 0.0], [9.0, 9.0], false, false),
    ]);
    case.ids = Some(vec![7, 2, 7, 2]);
    let m = case.score(2).unwrap();
    // all: (0 + 5 + 2) / 3; noc: (0 + 5) / 2; occ: 2 / 1.
    assert!(
        close(m.epe, 7.0 / 3.0) && close(m.epe_noc, 2.5) && close(m.epe_occ, 2.0),
        "{m:?}"
    );
    assert_eq!((m.valid_pixels, m.occluded_pixels), (3, 1));
    // Instance 2: pixel 1 only (pixel 3 invalid): 5. Instance 7: pixels 0, 2: (0 + 2) / 2 = 1.
    let want = vec![
        InstanceEpe {
            id: 2,
            pixels: 1,
            epe: 5.0,
        },
        InstanceEpe {
            id: 7,
            pixels: 2,
            epe: 1.0,
        },
    ];
    assert_eq!(m.per_instance, want);
}

#[test]
fn kitti_outlier_needs_both_conditions() {
    assert!(!kitti_outlier(4.0, 100.0)); // > 3 px but 4 < 5 % of 100 = 5
    assert!(kitti_outlier(4.0, 10.0)); // > 3 px and 4 > 0.5
    assert!(!kitti_outlier(2.0, 0.0)); // > 5 % of 0 but not > 3 px
    assert!(!kitti_outlier(3.0, 0.0)); // exactly 3 px: not > 3
    assert!(kitti_outlier(3.5, 0.0)); // zero truth: the relative test always holds
    // Six pixels along x; EPE = pred - truth.
    // (100 -> 104) EPE 4 < 5: no; (10 -> 14) EPE 4 > 0.5: outlier; (0 -> 2) EPE 2: no;
    // (0 -> 3) EPE 3, not > 3: no; (80 -> 84) EPE 4 = 5 % of 80, not > 4: no;
    // (60 -> 63.5, occluded) EPE 3.5 > 3 = 5 % of 60: outlier.
    let case = Case::new(&[
        ([104.0, 0.0], [100.0, 0.0], true, false),
        ([14.0, 0.0], [10.0, 0.0], true, false),
        ([2.0, 0.0], [0.0, 0.0], true, false),
        ([3.0, 0.0], [0.0, 0.0], true, false),
        ([84.0, 0.0], [80.0, 0.0], true, false),
        ([63.5, 0.0], [60.0, 0.0], true, true),
    ]);
    let m = case.score(3).unwrap();
    // fl_all = 2 outliers / 6 valid; fl_noc = 1 / 5 (the occluded outlier left out).
    assert!(close(m.fl_all, 2.0 / 6.0) && close(m.fl_noc, 1.0 / 5.0), "{m:?}");
}

#[test]
fn angular_error_of_known_pairs() {
    // (1,0,1) vs (0,0,1): cos = 1 / sqrt(2 * 1) -> 45 deg.
    assert!((angular_error_deg(DVec2::new(1.0, 0.0), DVec2::ZERO) - 45.0).abs() < 1e-12);
    // (1,0,1) vs (0,1,1): cos = 1 / sqrt(2 * 2) = 1/2 -> 60 deg.
    assert!((angular_error_deg(DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)) - 60.0).abs() < 1e-12);
    // Equal vectors: 0 (the clamp keeps rounding from giving NaN).
    let v = DVec2::new(0.3, -7.1);
    assert!(angular_error_deg(v, v).abs() < 1e-6);
    // The mean over those two pixels: (45 + 60) / 2.
    let case = Case::new(&[
        ([1.0, 0.0], [0.0, 0.0], true, false),
        ([1.0, 0.0], [0.0, 1.0], true, true),
    ]);
    assert!(close(case.score(2).unwrap().angular_error_deg, 52.5));
}

#[test]
fn speed_buckets_are_half_open() {
    assert_eq!(
        [0.0, 9.999, 10.0, 39.999, 40.0, 1e6].map(speed_bucket),
        [0, 0, 1, 1, 2, 2]
    );
    // Truth speeds |(6,8)| = 10 (s10-40), 0 (s0-10), |(24,32)| = 40 (s40+), |(3,4)| = 5 (s0-10),
    // with EPEs 1, 2, 3, 4 (offsets along x); a speed-50 pixel that is invalid is ignored.
    let case = Case::new(&[
        ([7.0, 8.0], [6.0, 8.0], true, false),
        ([2.0, 0.0], [0.0, 0.0], true, false),
        ([27.0, 32.0], [24.0, 32.0], true, false),
        ([7.0, 4.0], [3.0, 4.0], true, true),
        ([0.0, 0.0], [30.0, 40.0], false, false),
        ([0.0, 0.0], [0.0, 0.0], false, false),
    ]);
    let m = case.score(3).unwrap();
    // s0-10: (2 + 4) / 2 = 3; s10-40: 1; s40+: 3.
    assert!(
        close(m.s0_10, 3.0) && close(m.s10_40, 1.0) && close(m.s40_plus, 3.0),
        "{m:?}"
    );
}

#[test]
fn empty_sets_and_bad_inputs() {
    // No valid pixel: every mean is None and no instance is listed.
    let mut case = Case::new(&[
        ([1.0, 0.0], [0.0, 0.0], false, false),
        ([1.0, 0.0], [0.0, 0.0], false, true),
    ]);
    case.ids = Some(vec![1, 1]);
    let m = case.score(2).unwrap();
    assert!(m.epe.is_none() && m.fl_all.is_none() && m.s0_10.is_none() && m.per_instance.is_empty());
    // All valid and non-occluded: epe_occ is None, the rest defined.
    let case = Case::new(&[([1.0, 0.0], [0.0, 0.0], true, false)]);
    let m = case.score(1).unwrap();
    assert!(m.epe_occ.is_none() && close(m.epe, 1.0) && m.per_instance.is_empty());
    // A plane of the wrong length, an overflowing size, a NaN at a valid pixel.
    assert!(matches!(
        case.score(2),
        Err(FlowError::PlaneSize {
            name: "du",
            len: 1,
            expected: 0
        })
    ));
    let case = Case::new(&[([f32::INFINITY, 0.0], [0.0, 0.0], true, false)]);
    assert_eq!(case.score(1), Err(FlowError::NotFinite { name: "du", index: 0 }));
    let (du, valid) = (vec![0.0f32; 1], vec![true; 1]);
    let planes = FlowPlanes { du: &du, dv: &du };
    let truth = FlowTruth {
        flow: planes,
        valid: &valid,
        occluded: &valid,
        instance_id: None,
    };
    assert!(matches!(
        flow_metrics(usize::MAX, 2, &planes, &truth),
        Err(FlowError::ImageTooLarge { .. })
    ));
}
