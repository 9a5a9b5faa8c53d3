use super::*;
use crate::random::RandomStream;

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

fn project(h: &Homography, pts: &[DVec2]) -> Vec<DVec2> {
    pts.iter().map(|&p| h.apply_guarded(p).unwrap()).collect()
}

/// A perspective map of a 640x480 image: mild rotation, shear and keystone.
fn truth_homography() -> Homography {
    Homography([[0.9, -0.12, 35.0], [0.08, 1.05, -20.0], [2.0e-4, -1.5e-4, 1.0]])
}

#[test]
fn dlt_recovers_a_homography_exactly_without_noise() {
    let h = truth_homography();
    let corners = [v(0.0, 0.0), v(639.0, 0.0), v(639.0, 479.0), v(0.0, 479.0)];
    let mut rng = RandomStream::seeded(3);
    let many: Vec<DVec2> = (0..50)
        .map(|_| v(640.0 * rng.next_f64(), 480.0 * rng.next_f64()))
        .collect();
    for src in [&corners[..], &many[..]] {
        let fit = Homography::from_dlt(src, &project(&h, src)).unwrap();
        assert_eq!(fit.0[2][2], 1.0);
        for (a, b) in fit.0.iter().flatten().zip(h.0.iter().flatten()) {
            assert!((a - b).abs() < 1e-9 * b.abs().max(1e-3), "{fit:?}");
        }
    }
    let inv = h.inverse().unwrap();
    let q = h.apply_guarded(v(100.0, 200.0)).unwrap();
    let back = inv.apply_guarded(q).unwrap();
    assert!((back.x - 100.0).abs() < 1e-9 && (back.y - 200.0).abs() < 1e-9);
    // A point on the vanishing line 2e-4 x - 1.5e-4 y + 1 = 0 has no finite image.
    assert_eq!(h.apply_guarded(v(0.0, 1.0 / 1.5e-4)), None);
}

#[test]
fn dlt_error_matches_the_noise_level() {
    // Noise sigma = 0.5 px on the destination points only. For the ML estimate of a model
    // with d = 8 parameters from 2n measurements, Hartley & Zisserman (result 5.2) give an
    // expected RMS residual sigma sqrt(1 - d / 2n) and an RMS estimation error (fit vs
    // truth at the data) sigma sqrt(d / 2n); the normalised DLT is close to ML here.
    let h = truth_homography();
    let sigma = 0.5;
    let mut rng = RandomStream::seeded(11);
    let n = 100;
    let src: Vec<DVec2> = (0..n)
        .map(|_| v(640.0 * rng.next_f64(), 480.0 * rng.next_f64()))
        .collect();
    let clean = project(&h, &src);
    let noisy: Vec<DVec2> = clean
        .iter()
        .map(|p| v(p.x + sigma * rng.normal(), p.y + sigma * rng.normal()))
        .collect();
    let fit = Homography::from_dlt(&src, &noisy).unwrap();
    let est = project(&fit, &src);
    let rms = |a: &[DVec2], b: &[DVec2]| {
        (a.iter()
            .zip(b)
            .map(|(p, q)| (p.x - q.x).powi(2) + (p.y - q.y).powi(2))
            .sum::<f64>()
            / (2 * a.len()) as f64)
            .sqrt()
    };
    let residual = rms(&est, &noisy);
    let expected = sigma * (1.0 - 8.0 / (2.0 * n as f64)).sqrt();
    // 192 residual dof: the RMS has relative SD 1 / sqrt(2 * 192) = 5 %; 20 % is 4 SD.
    assert!(
        (residual / expected - 1.0).abs() < 0.2,
        "residual {residual} vs {expected}"
    );
    // Given this draw's noise RMS, the residual's mean square loses the noise's projection
    // on the 8-dimensional model tangent (sigma^2 chi2_8 / 2n, mean 8 sigma^2 / 2n, SD
    // 4 sigma^2 / 2n: 1.3 % of the RMS here), so 5 % is ~4 SD.
    let noise = rms(&clean, &noisy);
    let conditional = (noise * noise - 8.0 * sigma * sigma / (2 * n) as f64).sqrt();
    assert!(
        (residual / conditional - 1.0).abs() < 0.05,
        "{residual} vs {conditional}"
    );
    // Error vs truth: sigma sqrt(8 / 200) = 0.1 px expected; sqrt(chi2_8 / 8) < 1.81 with
    // probability 0.999, so 0.2 px = 0.4 sigma bounds it.
    let error = rms(&est, &clean);
    assert!(error < 0.4 * sigma && error > 0.0, "estimation error {error}");
    // Four noisy points: the DLT interpolates them exactly (zero residual, 8 equations, 8
    // unknowns); at the quad's centre the error is ~ the mean of the four corner errors
    // (SD sigma / 2 per axis for a near-affine map), so 3 sigma is > 6 SD.
    let quad = [v(50.0, 40.0), v(600.0, 60.0), v(580.0, 450.0), v(30.0, 420.0)];
    let quad_noisy: Vec<DVec2> = project(&h, &quad)
        .iter()
        .map(|p| v(p.x + sigma * rng.normal(), p.y + sigma * rng.normal()))
        .collect();
    let fit4 = Homography::from_dlt(&quad, &quad_noisy).unwrap();
    assert!(rms(&project(&fit4, &quad), &quad_noisy) < 1e-9);
    let c = fit4.apply_guarded(v(320.0, 240.0)).unwrap();
    let t = h.apply_guarded(v(320.0, 240.0)).unwrap();
    assert!(c.distance(t) < 3.0 * sigma, "centre error {}", c.distance(t));
}

#[test]
fn degenerate_homography_input_gives_none() {
    let h = truth_homography();
    // Three of four source points collinear (their images are collinear too).
    let src = [v(0.0, 0.0), v(100.0, 100.0), v(200.0, 200.0), v(300.0, 0.0)];
    assert_eq!(Homography::from_dlt(&src, &project(&h, &src)), None);
    // All points on one line.
    let line: Vec<DVec2> = (0..10).map(|i| v(i as f64 * 30.0, 5.0 + i as f64 * 10.0)).collect();
    assert_eq!(Homography::from_dlt(&line, &project(&h, &line)), None);
    // Three points only, coincident points, NaN, mismatched lengths.
    assert_eq!(Homography::from_dlt(&src[..3], &project(&h, &src[..3])), None);
    assert_eq!(Homography::from_dlt(&[v(1.0, 1.0); 4], &[v(2.0, 2.0); 4]), None);
    let mut bad = src;
    bad[3].x = f64::NAN;
    assert_eq!(Homography::from_dlt(&bad, &src), None);
    assert_eq!(Homography::from_dlt(&src, &src[..3]), None);
    // A singular matrix has no inverse.
    assert_eq!(
        Homography([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]).inverse(),
        None
    );
}

#[test]
fn plain_and_guarded_application_and_the_normalisations() {
    // Plain division: (8, 12, 2) -> (4, 6); w = 0 exactly -> None; NaN -> None.
    let h = Homography([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]);
    assert_eq!(h.apply(v(2.0, 3.0)), Some(v(4.0, 6.0)));
    let at_infinity = Homography([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]);
    assert_eq!(at_infinity.apply(DVec2::ZERO), None);
    assert_eq!(h.apply(v(f64::NAN, 0.0)), None);
    // Near (not at) the line at infinity: the plain map gives a huge finite point, the
    // guarded one refuses (|w| = 1e-14 of its terms).
    let near = Homography([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, -1.0 + 1e-14]]);
    assert!(near.apply(v(1.0, 0.0)).is_some());
    assert_eq!(near.apply_guarded(v(1.0, 0.0)), None);
    // Scale: x2 everywhere -> H22 = 1 again; H22 = 0 -> unit Frobenius norm.
    let scaled = Homography(h.0.map(|r| r.map(|x| 2.0 * x)));
    assert_eq!(scaled.normalised(), Some(h));
    let flat = Homography([[3.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 0.0]]);
    assert_eq!(flat.normalised(), None);
    assert_eq!(flat.normalised_or_unit_norm().0[1][1], 0.8);
    // glam round trip keeps the mathematical matrix (row r, column c).
    let t = truth_homography();
    assert_eq!(Homography::from_dmat3(t.to_dmat3()), t);
    assert_eq!(t.to_dmat3().row(0).z, 35.0);
    assert_eq!(Homography::default(), Homography::identity());
}

#[test]
fn serialises_as_the_row_major_array() {
    // labels.json and homography.json hold `[[h00, h01, h02], [h10, ...], ...]`: the type must
    // write exactly what the plain array wrote, and read it back.
    let m = [[0.95, -0.1, 30.0], [0.07, 1.02, -15.0], [1.5e-4, -1.0e-4, 1.0]];
    let text = serde_json::to_string(&Homography(m)).unwrap();
    assert_eq!(text, serde_json::to_string(&m).unwrap());
    assert_eq!(serde_json::from_str::<Homography>(&text).unwrap(), Homography(m));
    assert_eq!(
        serde_json::to_string(&Some(Homography::IDENTITY)).unwrap(),
        "[[1.0,0.0,0.0],[0.0,1.0,0.0],[0.0,0.0,1.0]]"
    );
}
