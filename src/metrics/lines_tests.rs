//! Tests of [`super`] (infinite-line detections against truth segments), kept in their own file.

use super::*;

#[test]
fn segments_hold_two_endpoints() {
    let s = Segment::from([1.0, 2.0, 4.0, 6.0]);
    assert_eq!((s.a, s.b), (DVec2::new(1.0, 2.0), DVec2::new(4.0, 6.0)));
    assert_eq!(s.to_array(), [1.0, 2.0, 4.0, 6.0]);
    assert_eq!(s.length_px(), 5.0);
}

#[test]
fn segment_conversion_and_normalisation() {
    // Horizontal y = 5 in either direction: theta = 90 deg, rho = 5 (f64 trig: 1e-12).
    for s in [[0.0, 5.0, 10.0, 5.0], [10.0, 5.0, 0.0, 5.0]].map(Segment::from) {
        let l = segment_to_polar(s).unwrap();
        assert!((l.theta_rad - PI / 2.0).abs() < 1e-12 && (l.rho_px - 5.0).abs() < 1e-12);
    }
    // Vertical x = 7: theta = 0, rho = 7, from both directions.
    for s in [[7.0, 0.0, 7.0, 9.0], [7.0, 9.0, 7.0, 0.0]].map(Segment::from) {
        let l = segment_to_polar(s).unwrap();
        assert!(l.theta_rad.abs() < 1e-12 && (l.rho_px - 7.0).abs() < 1e-12, "{l:?}");
    }
    assert_eq!(segment_to_polar(Segment::from([1.0, 1.0, 1.0, 1.0])), None);
    // (rho, theta) = (3, -30 deg) is (-3, 150 deg); 2 pi - 1e-17 rounds to theta 0.
    let (r, t) = normalise_polar(3.0, (-30f64).to_radians());
    assert!((r + 3.0).abs() < 1e-12 && (t - 150f64.to_radians()).abs() < 1e-12);
    let (r, t) = normalise_polar(3.0, -1e-17);
    assert!((0.0..PI).contains(&t) && (r - 3.0).abs() < 1e-12);
}

#[test]
fn wrap_around_match_with_rho_sign_flip() {
    // Truth: the near-vertical line theta = 0.2 deg, rho = +10 (x ~ 10). Detection:
    // theta = 179.5 deg, rho = -10, the same family near x ~ 10 expressed across the wrap:
    // aligned it is (10, -0.5 deg), so |dtheta| = 0.7 deg <= 1 and |drho| = 0 <= 2.
    let th = 0.2f64.to_radians();
    let (n, d) = ((th.cos(), th.sin()), (-th.sin(), th.cos()));
    let p = |t: f64| (10.0 * n.0 + t * d.0, 10.0 * n.1 + t * d.1);
    let (a, b) = (p(0.0), p(400.0));
    let seg = Segment::from([a.0, a.1, b.0, b.1]);
    let det = PolarLine {
        rho_px: -10.0,
        theta_rad: 179.5f64.to_radians(),
    };
    let s = evaluate_lines(&[det], &[seg], &LineMatchOptions::default());
    assert_eq!(s.counts.matched_pred, 1);
    assert!((s.mean_dtheta_deg - 0.7).abs() < 1e-9, "{}", s.mean_dtheta_deg);
    assert!(s.mean_drho_px < 1e-9);
    // With rho of the same sign it is a different line (20 px away): no match.
    let wrong = PolarLine { rho_px: 10.0, ..det };
    let s = evaluate_lines(&[wrong], &[seg], &LineMatchOptions::default());
    assert_eq!(s.counts.matched_pred, 0);
}

#[test]
fn collinear_segments_merge_and_one_to_one_matching() {
    // Two pieces of y = 50 and one of y = 60: two truth lines, the first of 2 segments.
    let segs = [
        [10.0, 50.0, 100.0, 50.0],
        [300.0, 50.0, 200.0, 50.0],
        [10.0, 60.0, 100.0, 60.0],
        [5.0, 5.0, 5.0, 5.0],
    ]
    .map(Segment::from);
    let opts = LineMatchOptions::default();
    let t = merge_truth_segments(&segs, &opts);
    assert_eq!(t.len(), 2);
    assert_eq!(t[0].segments, vec![0, 1]);
    assert!((t[0].length_px - 190.0).abs() < 1e-9);
    assert!((t[0].line.rho_px - 50.0).abs() < 1e-9);
    assert!((t[0].line.theta_rad - PI / 2.0).abs() < 1e-12);
    // Detections: y = 50.5 (0.5 px off) and y = 49.8 both near line 1 (only one counts),
    // y = 70 matches nothing. Line 2 (y = 60) is missed. P = 1/3, R = 1/2.
    let h = |y: f64| PolarLine {
        rho_px: y,
        theta_rad: PI / 2.0,
    };
    let s = evaluate_lines(&[h(50.5), h(49.8), h(70.0)], &segs, &opts);
    assert_eq!(
        s.counts,
        PrCounts {
            matched_pred: 1,
            pred: 3,
            matched_truth: 1,
            truth: 2
        }
    );
    // The nearer detection (0.2 px) wins the greedy order.
    assert_eq!(s.pairs, vec![(1, 0)]);
    assert!((s.mean_drho_px - 0.2).abs() < 1e-9);
    assert!((s.precision - 1.0 / 3.0).abs() < 1e-12 && (s.recall - 0.5).abs() < 1e-12);
    // A slightly tilted collinear pair still merges and the fit lies between them.
    let tilted = [[0.0, 0.0, 100.0, 1.0], [200.0, 2.5, 300.0, 3.5]].map(Segment::from);
    let m = merge_truth_segments(&tilted, &opts);
    assert_eq!(m.len(), 1);
    assert!((m[0].line.theta_rad.to_degrees() - 90.0).abs() < 1.0);
    let e = evaluate_lines(&[], &[], &opts);
    assert_eq!((e.precision, e.recall, e.mean_dtheta_deg), (0.0, 0.0, 0.0));
}

/// Segments of length `len` tangent to the circle of radius `r` about the origin at normal
/// angles `start + k step` degrees: consecutive ones differ by `step` in theta and 0 in rho.
fn arc(r: f64, start: f64, step: f64, n: usize, len: f64) -> Vec<Segment> {
    (0..n)
        .map(|k| {
            let t = (start + step * k as f64).to_radians();
            let (nx, ny) = (t.cos(), t.sin());
            let (cx, cy) = (r * nx, r * ny);
            Segment::from([
                cx + ny * len / 2.0,
                cy - nx * len / 2.0,
                cx - ny * len / 2.0,
                cy + nx * len / 2.0,
            ])
        })
        .collect()
}

#[test]
fn drifting_chains_are_split_so_the_truth_fed_back_is_all_recalled() {
    // Six 150 px tangents of a 10 000 px circle 0.9 deg apart: every neighbouring pair is
    // within 1 deg / 2 px, so merging close pairs transitively fitted one line to all six,
    // 0.45 to 2.25 deg from them in angle and 3.6 px in rho (its centroid lies inside the
    // circle): it matched none of them, and the segments given back as detections
    // recalled 0 of 1 truth line.
    let opts = LineMatchOptions::default();
    let segs = arc(10_000.0, 40.0, 0.9, 6, 150.0);
    let truth = merge_truth_segments(&segs, &opts);
    let tol_t = opts.merge_dtheta_deg.to_radians();
    for t in &truth {
        for &i in &t.segments {
            let (dt, dr) = polar_difference(t.line, segment_to_polar(segs[i]).unwrap());
            assert!(
                dt <= tol_t && dr <= opts.merge_drho_px,
                "segment {i}: {dt} rad, {dr} px"
            );
        }
    }
    assert!(truth.len() >= 2, "{truth:?}");
    let det: Vec<PolarLine> = segs.iter().map(|&s| segment_to_polar(s).unwrap()).collect();
    let s = evaluate_lines(&det, &segs, &opts);
    assert_eq!(s.counts.matched_truth, s.counts.truth);
    assert_eq!(s.recall, 1.0);
    // Collinear pieces still merge: three pieces of one line with 0.3 px jitter are one.
    let pieces = [
        [0.0, 10.0, 50.0, 10.3],
        [80.0, 10.2, 200.0, 10.0],
        [250.0, 10.1, 300.0, 10.4],
    ]
    .map(Segment::from);
    assert_eq!(merge_truth_segments(&pieces, &opts).len(), 1);
}
