//! Tests of [`super`] (TAP-Vid metrics and KLT figures) against hand-computed examples.

use super::*;

/// One track's pieces: truth points, truth flags, predicted points, predicted flags.
type Parts = (Vec<Vec2>, Vec<bool>, Vec<Vec2>, Vec<bool>);

/// One track of `occluded.len()` frames: the truth at (5 + t, 7), the prediction `err[t]` px to
/// the right of it (`None`: predicted occluded, placed 100 px off so a wrongly read position
/// would show).
fn track(occluded: &[bool], err: &[Option<f32>]) -> Parts {
    let truth: Vec<Vec2> = (0..occluded.len()).map(|t| Vec2::new(5.0 + t as f32, 7.0)).collect();
    let pred = truth
        .iter()
        .zip(err)
        .map(|(p, e)| *p + Vec2::new(e.unwrap_or(100.0), 0.0))
        .collect();
    (
        truth,
        occluded.to_vec(),
        pred,
        err.iter().map(Option::is_none).collect(),
    )
}

/// Truth and predicted [`Tracks`] from [`track`]'s pieces.
fn tracks(parts: Vec<Parts>) -> (Tracks, Tracks) {
    let (mut truth, mut pred) = (Tracks::default(), Tracks::default());
    for (tp, to, pp, po) in parts {
        truth.points.push(tp);
        truth.occluded.push(to);
        pred.points.push(pp);
        pred.occluded.push(po);
    }
    (truth, pred)
}

fn close(a: Option<f64>, b: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() < 1e-12)
}

const V: bool = false; // visible
const O: bool = true; // occluded

#[test]
fn tapvid_hand_example_with_occlusion_predictions() {
    // Two tracks of 4 frames, both queried on frame 0, so frames 1..=3 are scored (6 points).
    // Frame 0 is deliberately wrong (predicted occluded, 100 px off): it must not count.
    // A: truth visible throughout; predicted errors 0.5, 3, and "occluded" on frame 3.
    // B: truth visible on 1, occluded on 2 and 3; predicted 1.5 px off, visible on 2 (a false
    //    positive: predicted visible on an occluded truth), occluded on 3 (correct).
    let (truth, pred) = tracks(vec![
        track(&[V, V, V, V], &[None, Some(0.5), Some(3.0), None]),
        track(&[V, V, O, O], &[None, Some(1.5), Some(0.0), None]),
    ]);
    // The prediction of A on frame 3 is at 0 px although flagged occluded: pts_within reads it.
    let mut pred = pred;
    pred.points[0][3] = truth.points[0][3];
    let m = tapvid_metrics(&truth, &pred, &[0, 0], &TapVidOptions::default()).unwrap();
    assert_eq!((m.evaluated_points, m.visible_points), (6, 4));
    // Occlusion flags agree on A1, A2, B1, B3, disagree on A3 and B2: 4 / 6.
    assert!(close(m.occlusion_accuracy, 4.0 / 6.0), "{m:?}");
    // Visible-truth errors A1 0.5, A2 3, A3 0 (flag ignored), B1 1.5; strict "< delta":
    // delta 1: {A1, A3} 2/4; 2: {A1, A3, B1} 3/4; 4, 8, 16: 4/4. Mean 4.25 / 5 = 0.85.
    let within = [0.5, 0.75, 1.0, 1.0, 1.0];
    for (got, want) in m.pts_within.iter().zip(within) {
        assert!(close(*got, want), "{m:?}");
    }
    assert!(close(m.delta_avg, 0.85));
    // Predicted visible: A1 (0.5), A2 (3), B1 (1.5), B2 (truth occluded). A3 is a false
    // negative at every delta (visible truth predicted occluded); B2 a false positive at every
    // delta. Jaccard = TP / (visible truth + FP):
    // delta 1: TP {A1}, FP {A2, B1, B2} -> 1 / 7; delta 2: TP {A1, B1}, FP {A2, B2} -> 2 / 6;
    // delta 4, 8, 16: TP {A1, A2, B1}, FP {B2} -> 3 / 5. AJ = (1/7 + 1/3 + 3 * 3/5) / 5 = 239/525.
    let jaccard = [1.0 / 7.0, 1.0 / 3.0, 0.6, 0.6, 0.6];
    for (got, want) in m.jaccard.iter().zip(jaccard) {
        assert!(close(*got, want), "{m:?}");
    }
    assert!(close(m.average_jaccard, 239.0 / 525.0));
}

#[test]
fn query_frame_and_earlier_frames_are_excluded() {
    // One track of 3 frames queried on frame 1: "first" scores frame 2 only. Frames 0 and 1 are
    // wrong (predicted occluded on visible truth), frame 2 exact -> every figure is 1.
    let (truth, pred) = tracks(vec![track(&[V, V, V], &[None, None, Some(0.0)])]);
    let m = tapvid_metrics(&truth, &pred, &[1], &TapVidOptions::default()).unwrap();
    assert_eq!(m.evaluated_points, 1);
    assert!(close(m.occlusion_accuracy, 1.0) && close(m.average_jaccard, 1.0) && close(m.delta_avg, 1.0));
    // "Strided" scores frames 0 and 2 (not 1): frame 0 is a false negative and an occlusion
    // mismatch, so OA = 1/2, Jaccard = 1 TP / (2 visible + 0 FP) = 1/2, and pts_within reads
    // frame 0's position (100 px off): 1/2 at every delta.
    let strided = TapVidOptions {
        query_mode: QueryMode::Strided,
        ..TapVidOptions::default()
    };
    let m = tapvid_metrics(&truth, &pred, &[1], &strided).unwrap();
    assert_eq!(m.evaluated_points, 2);
    assert!(close(m.occlusion_accuracy, 0.5) && close(m.average_jaccard, 0.5) && close(m.delta_avg, 0.5));
}

#[test]
fn thresholds_are_strict_and_scaled() {
    // An error of exactly 1 px is not "< 1" but is "< 2": pts_within = [0, 1, 1, 1, 1].
    let (truth, pred) = tracks(vec![track(&[V, V], &[None, Some(1.0)])]);
    let m = tapvid_metrics(&truth, &pred, &[0], &TapVidOptions::default()).unwrap();
    assert_eq!(
        m.pts_within,
        vec![Some(0.0), Some(1.0), Some(1.0), Some(1.0), Some(1.0)]
    );
    // A 3 px error in x on a 512 x 256 frame is 3 * 256/512 = 1.5 px on the 256 grid: < 2, not < 1.
    let (truth, pred) = tracks(vec![track(&[V, V], &[None, Some(3.0)])]);
    let opts = TapVidOptions::at_256(512, 256);
    assert_eq!(opts.scale, Vec2::new(0.5, 1.0));
    let m = tapvid_metrics(&truth, &pred, &[0], &opts).unwrap();
    assert_eq!(m.pts_within[..2], [Some(0.0), Some(1.0)]);
}

#[test]
fn empty_denominators_are_none_and_videos_average() {
    // All scored truth occluded and predicted occluded: OA 1, no visible points -> pts_within
    // None, and Jaccard's denominator 0 + 0 FP -> None.
    let (truth, pred) = tracks(vec![track(&[V, O], &[None, None])]);
    let m = tapvid_metrics(&truth, &pred, &[0], &TapVidOptions::default()).unwrap();
    assert!(close(m.occlusion_accuracy, 1.0) && m.delta_avg.is_none() && m.average_jaccard.is_none());
    // A perfect video (AJ 1) and one with the only visible point predicted occluded (AJ 0):
    // the benchmark mean is (1 + 0) / 2, the undefined AJ of the first video is skipped.
    let (t1, p1) = tracks(vec![track(&[V, V], &[None, Some(0.0)])]);
    let (t2, p2) = tracks(vec![track(&[V, V], &[None, None])]);
    let a = tapvid_metrics(&t1, &p1, &[0], &TapVidOptions::default()).unwrap();
    let b = tapvid_metrics(&t2, &p2, &[0], &TapVidOptions::default()).unwrap();
    let mean = mean_over_videos(&[a.clone(), b.clone()]).unwrap();
    assert!(close(mean.average_jaccard, 0.5) && close(mean.occlusion_accuracy, 0.5));
    assert!(close(mean_over_videos(&[m, a]).unwrap().average_jaccard, 1.0));
    assert_eq!(mean.evaluated_points, 2);
    assert!(mean_over_videos(&[]).is_none());
}

#[test]
fn shape_errors_are_reported() {
    let (truth, pred) = tracks(vec![track(&[V, V], &[None, Some(0.0)])]);
    let opts = TapVidOptions::default();
    assert!(matches!(
        tapvid_metrics(&truth, &pred, &[0, 0], &opts),
        Err(TrackError::TrackCount { .. })
    ));
    assert!(matches!(
        tapvid_metrics(&truth, &pred, &[2], &opts),
        Err(TrackError::QueryFrame { query: 2, .. })
    ));
    let mut short = pred.clone();
    short.occluded[0].pop();
    let err = tapvid_metrics(&truth, &short, &[0], &opts).unwrap_err();
    assert_eq!(
        err,
        TrackError::FrameCount {
            track: 0,
            what: "predicted flags",
            len: 1,
            frames: 2
        }
    );
    let bad = TapVidOptions {
        thresholds_px: vec![0.0],
        ..opts
    };
    assert!(matches!(
        tapvid_metrics(&truth, &pred, &[0], &bad),
        Err(TrackError::Thresholds(_))
    ));
}

#[test]
fn klt_figures_hand_example() {
    // Five frames. Tracks 1-3 queried on frame 0 (k = 1..=4), track 4 on frame 2 (k = 1, 2).
    // The query frame's prediction is "occluded" and is never read.
    // 1: errors 0, 1, 2, 2.5 (all < 3): never lost, length 4.
    // 2: errors 1, 4, 1, 1: lost at k = 2 (4 >= 3) for good, length 1.
    // 3: truth occluded from frame 3; predicted 0, 0, visible on the hidden frame 3 (a false
    //    track), occluded on 4: lost at k = 3, length 2.
    // 4: error 0 on frame 3, predicted occluded on frame 4: length 1.
    let (truth, pred) = tracks(vec![
        track(&[V, V, V, V, V], &[None, Some(0.0), Some(1.0), Some(2.0), Some(2.5)]),
        track(&[V, V, V, V, V], &[None, Some(1.0), Some(4.0), Some(1.0), Some(1.0)]),
        track(&[V, V, V, O, O], &[None, Some(0.0), Some(0.0), Some(0.0), None]),
        track(&[V, V, V, V, V], &[None, None, None, Some(0.0), None]),
    ]);
    let f = klt_figures(&truth, &pred, &[0, 0, 0, 2], &KltOptions::default()).unwrap();
    assert_eq!(f.frames_since_query, vec![1, 2, 3, 4]);
    // Tracks with frame q + k: k = 1, 2: all four; k = 3, 4: tracks 1-3.
    assert_eq!(f.tracks_at, vec![4, 4, 3, 3]);
    // Alive: k=1 all 4 -> 1; k=2 tracks 1, 3 -> 2/4; k=3, 4 track 1 -> 1/3.
    assert_eq!(f.survival, vec![Some(1.0), Some(0.5), Some(1.0 / 3.0), Some(1.0 / 3.0)]);
    // Truth visible throughout: k = 1, 2 all; k = 3, 4 tracks 1, 2 of 3 -> 2/3.
    assert_eq!(
        f.survival_ceiling,
        vec![Some(1.0), Some(1.0), Some(2.0 / 3.0), Some(2.0 / 3.0)]
    );
    // Lengths 4, 1, 2, 1 -> sorted 1, 1, 2, 4 -> median (1 + 2) / 2.
    assert_eq!(f.median_track_length, Some(1.5));
    // Drift over predicted-visible points on visible truth: k=1 (0 + 1 + 0 + 0) / 4;
    // k=2 (1 + 4 + 0) / 3 (track 4 predicted occluded); k=3 (2 + 1) / 2 (track 3 hidden);
    // k=4 (2.5 + 1) / 2.
    assert_eq!(f.drift_points, vec![4, 3, 2, 2]);
    let drift = [0.25, 5.0 / 3.0, 1.5, 1.75];
    assert!(
        f.drift_px.iter().zip(drift).all(|(got, want)| close(*got, want)),
        "{f:?}"
    );
    // Predicted visible after the query: 4 + 4 + 3 + 1 = 12, one on hidden truth (track 3, frame 3).
    assert!(close(f.false_track_rate, 1.0 / 12.0));
}

#[test]
fn klt_figures_of_no_tracks() {
    let f = klt_figures(&Tracks::default(), &Tracks::default(), &[], &KltOptions::default()).unwrap();
    assert!(f.survival.is_empty() && f.median_track_length.is_none() && f.false_track_rate.is_none());
}
