//! Tests of [`super`] (plane homographies and plane fitting), kept in their own file.

use super::*;

fn normalise(h: DMat3) -> DMat3 {
    Homography::from_dmat3(h).normalised_or_unit_norm().to_dmat3()
}
use glam::Vec3;

/// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG, Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn vec3(&mut self) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next())
    }

    fn rotation(&mut self, max_angle: f64) -> DMat3 {
        DMat3::from_axis_angle(self.vec3().normalize(), max_angle * self.next())
    }
}

fn intrinsics(fx: f64, fy: f64, cx: f64, cy: f64) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(fx, 0.0, 0.0),
        DVec3::new(0.0, fy, 0.0),
        DVec3::new(cx, cy, 1.0),
    )
}

/// World-to-camera rotation looking from `eye` at `target` (OpenCV axes, world +y up).
fn look_at(eye: DVec3, target: DVec3) -> DMat3 {
    let f = (target - eye).normalize();
    let right = f.cross(DVec3::Y).normalize();
    let down = f.cross(right);
    DMat3::from_cols(right, down, f).transpose()
}

fn max_abs_diff(a: &DMat3, b: &DMat3) -> f64 {
    crate::math::max_abs_diff_f64(&a.to_cols_array(), &b.to_cols_array())
}

#[test]
fn maps_moving_plane_points_between_random_views() {
    let mut rng = Lcg(0x5eed);
    for _case in 0..8 {
        let n = rng.vec3().normalize();
        let d = 3.0 * rng.next();
        let (e1, e2) = n.any_orthonormal_pair();
        let p0 = n * d + e1 * rng.next() + e2 * rng.next();
        let scale = 1.0 + 0.2 * rng.next();
        let motion = AffineMotion {
            linear: rng.rotation(0.5) * scale,
            translation: 0.3 * rng.vec3(),
        };
        let c_a = p0 + 4.0 * n + rng.vec3();
        let c_b = motion.apply(p0) + 4.0 * (motion.linear * n).normalize() + rng.vec3();
        let a = PinholeView {
            k: intrinsics(800.0 + 50.0 * rng.next(), 780.0, 319.5, 239.5),
            r: rng.rotation(0.1) * look_at(c_a, p0),
            centre: c_a,
        };
        let b = PinholeView {
            k: intrinsics(600.0, 610.0 + 20.0 * rng.next(), 399.5 + rng.next(), 299.5),
            r: rng.rotation(0.1) * look_at(c_b, motion.apply(p0)),
            centre: c_b,
        };
        let h = plane_homography_map(&a, &b, n, d, &motion);
        assert!((h.0[2][2] - 1.0).abs() < 1e-15);
        for _pt in 0..6 {
            let x = p0 + e1 * rng.next() + e2 * rng.next();
            assert!((n.dot(x) - d).abs() < 1e-12);
            let xa = a.project(x).expect("in front of a");
            let xb = b.project(motion.apply(x)).expect("in front of b");
            let got = h.apply(xa).unwrap();
            assert!(got.distance(xb) < 1e-9, "{got} vs {xb}");
        }
    }
}

#[test]
fn identity_when_nothing_moves() {
    let c = DVec3::new(1.0, 2.0, 3.0);
    let view = PinholeView {
        k: intrinsics(500.0, 500.0, 319.5, 239.5),
        r: look_at(c, DVec3::ZERO),
        centre: c,
    };
    let h = plane_homography_map(&view, &view, DVec3::Y, -0.5, &AffineMotion::IDENTITY).to_dmat3();
    assert!(max_abs_diff(&h, &DMat3::IDENTITY) < 1e-12, "{h}");
}

#[test]
fn pure_camera_rotation_is_the_infinite_homography_for_any_plane() {
    let mut rng = Lcg(42);
    let c = DVec3::new(0.5, 1.5, 4.0);
    let a = PinholeView {
        k: intrinsics(700.0, 690.0, 320.0, 240.0),
        r: rng.rotation(1.0),
        centre: c,
    };
    let b = PinholeView {
        k: intrinsics(900.0, 910.0, 300.0, 250.0),
        r: rng.rotation(1.0),
        centre: c,
    };
    let want = normalise(b.k * b.r * a.r.transpose() * a.k.inverse());
    for (n, d) in [(DVec3::Y, 0.0), (DVec3::new(1.0, 2.0, -2.0) / 3.0, 7.0)] {
        let h = plane_homography_map(&a, &b, n, d, &AffineMotion::IDENTITY).to_dmat3();
        assert!(max_abs_diff(&h, &want) < 1e-12, "{h} vs {want}");
    }
}

#[test]
fn from_extrinsics_and_motion_between() {
    let mut rng = Lcg(7);
    let (r, t) = (rng.rotation(2.0), rng.vec3());
    let view = PinholeView::from_extrinsics(DMat3::IDENTITY, r, t);
    assert!((r * view.centre + t).length() < 1e-15);

    let (l_a, t_a, l_b, t_b) = (rng.rotation(2.0) * 1.5, rng.vec3(), rng.rotation(2.0) * 0.7, rng.vec3());
    let m = AffineMotion::between(l_a, t_a, l_b, t_b).unwrap();
    let x = rng.vec3();
    assert!((m.apply(l_a * x + t_a) - (l_b * x + t_b)).length() < 1e-14);
    assert!(AffineMotion::between(DMat3::ZERO, t_a, l_b, t_b).is_none());
}

#[test]
fn apply_and_normalisation_edge_cases() {
    let h = Homography::from_dmat3(DMat3::from_cols(DVec3::X, DVec3::Y, DVec3::new(0.0, 0.0, 2.0)));
    assert_eq!(h.apply(DVec2::new(4.0, 6.0)), Some(DVec2::new(2.0, 3.0)));
    let at_infinity = Homography::from_dmat3(DMat3::from_cols(DVec3::new(1.0, 0.0, 1.0), DVec3::Y, DVec3::ZERO));
    assert_eq!(at_infinity.apply(DVec2::ZERO), None);
    let h = normalise(DMat3::from_cols(
        DVec3::new(3.0, 0.0, 0.0),
        DVec3::new(0.0, 4.0, 0.0),
        DVec3::ZERO,
    ));
    let want = DMat3::from_cols(DVec3::new(0.6, 0.0, 0.0), DVec3::new(0.0, 0.8, 0.0), DVec3::ZERO);
    assert!(max_abs_diff(&h, &want) < 1e-15, "{h}");
}

#[test]
fn fit_plane_recovers_an_exact_plane() {
    // Integer points on x + y + z = 3 (exact in f32), far from the origin in-plane.
    let mut pts = Vec::new();
    for i in -3..=3 {
        for j in -2..=4 {
            let (x, y) = (100.0 + i as f32, -50.0 + j as f32);
            pts.push(Vec3::new(x, y, 3.0 - x - y));
        }
    }
    let (n, d, res) = fit_plane(&pts).unwrap();
    let want = DVec3::ONE / 3f64.sqrt();
    assert!((n - want).length() < 1e-12, "{n}");
    assert!((d - 3f64.sqrt()).abs() < 1e-10, "{d}");
    assert!(res < 1e-10, "{res}");
}

#[test]
fn fit_plane_reports_the_residual_of_non_planar_points() {
    // Two pairs at heights ±0.1 about z = 0: the best plane is z = 0 (normal +z), residual 0.1.
    let pts = [
        Vec3::new(1.0, 0.0, 0.1),
        Vec3::new(-1.0, 0.0, 0.1),
        Vec3::new(0.0, 1.0, -0.1),
        Vec3::new(0.0, -1.0, -0.1),
    ];
    let (n, d, res) = fit_plane(&pts).unwrap();
    assert!((n - DVec3::Z).length() < 1e-12 && d.abs() < 1e-12, "{n} {d}");
    assert!((res - 0.1).abs() < 1e-7, "{res}");
    // A plane with negative-dominant normal is reported with the flipped (positive) normal.
    let pts = [
        Vec3::new(0.0, 0.0, -2.0),
        Vec3::new(1.0, 0.0, -2.0),
        Vec3::new(0.0, 1.0, -2.0),
    ];
    let (n, d, _) = fit_plane(&pts).unwrap();
    assert_eq!((n, d), (DVec3::Z, -2.0));
}

#[test]
fn fit_plane_rejects_degenerate_sets() {
    assert!(fit_plane(&[Vec3::ZERO, Vec3::X]).is_none());
    assert!(fit_plane(&[Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::X * 5.0]).is_none());
    assert!(fit_plane(&[Vec3::ONE; 5]).is_none());
    assert!(fit_plane(&[Vec3::ZERO, Vec3::X, Vec3::new(0.0, f32::NAN, 0.0)]).is_none());
}

#[test]
fn jacobi_eigenpairs_satisfy_the_definition() {
    let m = [[4.0, 1.0, -2.0], [1.0, 3.0, 0.5], [-2.0, 0.5, 1.0]];
    let (vals, vecs) = symmetric_eigen(m);
    let mat = DMat3::from_cols_array_2d(&m); // symmetric, so layout does not matter
    for (l, v) in vals.iter().zip(vecs) {
        assert!((v.length() - 1.0).abs() < 1e-12);
        assert!((mat * v - v * *l).length() < 1e-12, "{l} {v}");
    }
    assert!((vals.iter().sum::<f64>() - 8.0).abs() < 1e-12);
}
