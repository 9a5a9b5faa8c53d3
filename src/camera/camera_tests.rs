//! Tests of [`super::Camera`]: projection and ray generation round trips, the thin lens,
//! distortion, the field of view and the intrinsics.

use super::*;

fn camera() -> Camera {
    let lens = Pinhole {
        focal_length_mm: 50.0,
        sensor_width_mm: 36.0,
        sensor_height_mm: 24.0,
    };
    let r = Camera::look_at_rotation(Vec3::new(1.0, 2.0, 5.0), Vec3::ZERO, Vec3::Y).unwrap();
    Camera::new(600, 400, lens, Vec3::new(1.0, 2.0, 5.0), r)
}

#[test]
fn projection_inverts_ray_generation() {
    let cam = camera();
    for &(u, v) in &[(0.0, 0.0), (599.0, 399.0), (123.4, 321.9), (299.5, 199.5)] {
        let (o, d) = cam.generate_ray(Vec2::new(u, v));
        let p = cam.project(o + d * 3.7).unwrap();
        assert!((p - Vec2::new(u, v)).length() < 1e-3, "{p} vs ({u},{v})");
    }
}

#[test]
fn thin_lens_rays_meet_on_the_focus_plane_and_project_back() {
    let tl = ThinLens {
        focus_distance_m: 3.0,
        aperture: ApertureShape::Round,
    };
    let cam = camera()
        .with_thin_lens(tl)
        .with_principal_point_offset(Vec2::new(3.5, -2.0));
    let (r, t) = cam.extrinsics();
    for &(u, v) in &[(10.0, 20.0), (300.0, 200.0), (590.5, 5.25)] {
        let pixel = Vec2::new(u, v);
        let (o0, d0) = cam.generate_ray(pixel);
        let chief = o0 + d0 * (3.0 / (r * d0).z);
        for &(a, b) in &[(0.1, 0.9), (0.7, 0.3), (0.5, 0.5)] {
            let (o, d) = cam.sample_ray(pixel, Vec2::new(a, b), 2.0);
            let o_cam = r * o + t;
            assert!(
                o_cam.z.abs() < 1e-5 && o_cam.truncate().length() <= 0.0125 + 1e-6,
                "starts on the aperture"
            );
            let d_cam = r * d;
            let p = o + d * ((3.0 - o_cam.z) / d_cam.z);
            assert!((p - chief).length() < 1e-4, "meets the chief ray on the focus plane");
        }
        assert!((cam.project(chief).unwrap() - pixel).length() < 1e-3);
    }
    // The sensor sits at s_i = f S / (S - f): fx grows by S / (S - f).
    assert!((cam.fx / camera().fx - 3000.0 / 2950.0).abs() < 1e-5);
    assert!((cam.cx - (299.5 + 3.5)).abs() < 1e-5);
}

#[test]
fn rays_through_the_settings_f_number_round_it_to_f32_once() {
    let tl = ThinLens {
        focus_distance_m: 3.0,
        aperture: ApertureShape::Blades {
            blades: 6,
            rotation_rad: 0.2,
        },
    };
    let cam = camera().with_thin_lens(tl);
    let (r, t) = cam.extrinsics();
    for &(u, v, a, b) in &[
        (10.0, 20.0, 0.1, 0.9),
        (300.0, 200.0, 0.7, 0.3),
        (590.5, 5.25, 0.5, 0.5),
    ] {
        let (pixel, u_lens) = (Vec2::new(u, v), Vec2::new(a, b));
        // The f64 setting 2.8 and its f32 rounding give the same ray, bit for bit (the
        // f-number enters the f32 ray arithmetic through `aperture_radius_m`).
        let want = cam.sample_ray_at(pixel, u_lens, 0.0, 2.8);
        assert_eq!(cam.sample_ray_at(pixel, u_lens, 0.0, 2.8f32 as f64), want);
        assert_eq!(cam.sample_ray(pixel, u_lens, 2.8), want, "no motion: the static pose");
        let radius = (r * want.0 + t).length();
        let circumradius = lens::aperture_radius_m(50.0, 2.8);
        assert!(radius <= circumradius * (1.0 + 1e-5), "{radius} within {circumradius}");
        // Stopped down two stops the lens point is half as far from the centre.
        let (o, _) = cam.sample_ray_at(pixel, u_lens, 0.0, 5.6);
        let near = (r * o + t).length();
        assert!((near - 0.5 * radius).abs() < 1e-5, "{near} vs {radius}");
    }
    let pinhole = camera();
    let p = Vec2::new(5.0, 7.0);
    assert_eq!(
        pinhole.sample_ray_at(p, Vec2::splat(0.3), 0.0, 2.0),
        pinhole.generate_ray(p)
    );
}

#[test]
fn distorted_projection_inverts_ray_generation_to_a_thousandth_of_a_pixel() {
    let sets = [
        distortion::BrownConrady {
            k1: -0.28,
            k2: 0.07,
            k3: 0.0,
            p1: 1e-3,
            p2: -5e-4,
        },
        distortion::BrownConrady {
            k1: 0.1,
            k2: 0.02,
            k3: -0.004,
            p1: 0.0,
            p2: 0.0,
        },
        distortion::BrownConrady {
            k1: -0.05,
            k2: 0.0,
            k3: 0.0,
            p1: 0.004,
            p2: 0.003,
        },
    ];
    for d in sets {
        let cam = camera().with_distortion(d).expect("invertible over the image");
        let mut worst = 0.0f32;
        for v in (0..400).step_by(7) {
            for u in (0..600).step_by(7) {
                let px = Vec2::new(u as f32 + 0.25, v as f32 + 0.75);
                let (o, dir) = cam.generate_ray(px);
                worst = worst.max((cam.project(o + dir * 5.0).unwrap() - px).length());
            }
        }
        assert!(worst < 1e-3, "{d:?}: worst round trip {worst} px");
    }
    let folded = distortion::BrownConrady {
        k1: -3.0,
        ..Default::default()
    };
    assert!(
        camera().with_distortion(folded).is_none(),
        "a fold inside the image is refused"
    );
}

#[test]
fn field_of_view_comes_from_k_and_includes_the_thin_lens_image_distance() {
    // tests/data/good/thin_lens.toml's optics: f = 50 mm, 320 x 240 px on the 32 x 24 mm
    // used of a full-frame sensor (0.1 mm pitch), focused at 2 m, principal point offset.
    let lens = Pinhole {
        focal_length_mm: 50.0,
        sensor_width_mm: 32.0,
        sensor_height_mm: 24.0,
    };
    let pinhole = Camera::new(320, 240, lens, Vec3::ZERO, Mat3::IDENTITY);
    // 2 atan(16 / 50) = 35.489 deg; 2 atan(12 / 50) = 26.992 deg; 2 atan(20 / 50) = 43.603 deg.
    assert!((pinhole.fov_deg(FovAxis::X) - 35.489).abs() < 1e-3);
    assert!((pinhole.fov_deg(FovAxis::Y) - 26.992).abs() < 1e-3);
    assert!((pinhole.fov_deg(FovAxis::Diagonal) - 43.603).abs() < 1e-3);
    let thin = pinhole.clone().with_thin_lens(ThinLens {
        focus_distance_m: 2.0,
        aperture: ApertureShape::Round,
    });
    // s_i = 50 * 2000 / 1950 = 51.282 mm: 2 atan(16 / 51.282) = 34.656 deg.
    let want = 2.0 * (16.0f64 / (50.0 * 2000.0 / 1950.0)).atan().to_degrees();
    assert!((want - 34.656).abs() < 1e-3);
    assert!(
        (thin.fov_deg(FovAxis::X) - want).abs() < 1e-4,
        "{}",
        thin.fov_deg(FovAxis::X)
    );
    // An off-centre principal point: the two half-angles differ, their sum is the view.
    let off = thin.with_principal_point_offset(Vec2::new(2.0, -1.5));
    let fx = off.fx as f64;
    let want = ((off.cx as f64 + 0.5) / fx).atan() + ((319.5 - off.cx as f64) / fx).atan();
    assert!((off.fov_deg(FovAxis::X) - want.to_degrees()).abs() < 1e-6);
    assert!(off.fov_deg(FovAxis::X) < 34.656, "an offset narrows the total view");
}

#[test]
fn focal_length_in_pixels_is_f_over_pitch() {
    let cam = camera();
    // 36 mm / 600 px = 60 um; 50 mm / 60 um = 833.33 px.
    assert!((cam.fx - 833.3333).abs() < 1e-2);
    assert!((cam.pixel_pitch_um() - 60.0).abs() < 1e-4);
    let (r, t) = cam.extrinsics();
    assert!((r * cam.position + t).length() < 1e-5, "the centre maps to the origin");
}
