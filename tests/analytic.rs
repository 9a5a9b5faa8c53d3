//! Analytic scenes with known answers (pbrt-v4's habit): direct lighting of a Lambertian
//! plane by a point, a spot and a sun, and the furnace.

use camsim::accel::Bvh;
use camsim::integrator::path::PathTracer;
use camsim::math::{Vec2, Vec3};
use camsim::random::RandomStream;
use camsim::scene::Scene;
use common::scenes::load as scene;
use std::f32::consts::PI;

mod common;

const PLANE: &str = r#"
[camera]
position = [0.3, 2.5, 3.0]
look_at = [0.0, 0.0, 0.0]
resolution = [64, 48]
focal_length_mm = 35.0

[materials.grey]
type = "lambertian"
albedo = [0.7, 0.5, 0.3]

[[object]]
type = "plane"
size = [20.0, 20.0]
material = "grey"
"#;

/// Radiance at the centre of pixel (x, y) with one path sample (exact with NEE for delta lights:
/// the only random number is unused) and the world point it sees.
fn centre_sample(scene: &Scene, x: u32, y: u32) -> (Vec3, Vec3) {
    let bvh = Bvh::build(&scene.geometry);
    let tracer = PathTracer::new(scene, &bvh, 2);
    let (o, d) = scene.camera.generate_ray(Vec2::new(x as f32, y as f32));
    let hit = bvh.intersect(o, d, f32::INFINITY).expect("the plane fills the view");
    let mut sampler = RandomStream::pixel(0, y * scene.camera.width + x, 0);
    (tracer.li(o, d, 0.0, &mut sampler), o + d * hit.t)
}

fn assert_rel(got: Vec3, want: Vec3, rel: f32, what: &str) {
    for c in 0..3 {
        assert!(
            (got[c] - want[c]).abs() <= rel * want[c].abs(),
            "{what}: channel {c}: got {got}, want {want}"
        );
    }
}

const ALBEDO: Vec3 = Vec3::new(0.7, 0.5, 0.3);
const PIXELS: [(u32, u32); 5] = [(0, 0), (63, 47), (31, 23), (10, 40), (50, 5)];

#[test]
fn lambertian_plane_under_point_light() {
    let s = scene(&format!(
        "{PLANE}\n[[light]]\ntype = \"point\"\nposition = [0.4, 1.5, -0.2]\nintensity_cd = 250.0\n"
    ));
    let light = Vec3::new(0.4, 1.5, -0.2);
    for (x, y) in PIXELS {
        let (l, p) = centre_sample(&s, x, y);
        let d = light - p;
        let cos = d.normalize().y;
        // L = rho / pi * I cos(theta) / d^2 (white light: RGB intensity = 250 cd per channel).
        let want = ALBEDO / PI * 250.0 * cos / d.length_squared();
        assert_rel(l, want, 0.005, &format!("pixel ({x}, {y})"));
    }
}

#[test]
fn lambertian_plane_under_spot_light_inside_and_outside_the_cone() {
    let s = scene(&format!(
        "{PLANE}\n[[light]]\ntype = \"spot\"\nposition = [0.0, 2.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nintensity_cd = 400.0\ninner_angle_deg = 20.0\nouter_angle_deg = 30.0\n"
    ));
    let light = Vec3::new(0.0, 2.0, 0.0);
    let (mut inside, mut outside) = (0, 0);
    for y in (0..48).step_by(3) {
        for x in (0..64).step_by(3) {
            let (l, p) = centre_sample(&s, x, y);
            let d = light - p;
            let angle = d.normalize().dot(Vec3::Y).acos().to_degrees();
            if angle < 19.5 {
                let want = ALBEDO / PI * 400.0 * d.normalize().y / d.length_squared();
                assert_rel(l, want, 0.005, &format!("inside the cone at ({x}, {y})"));
                inside += 1;
            } else if angle > 30.5 {
                assert_eq!(l, Vec3::ZERO, "outside the cone at ({x}, {y})");
                outside += 1;
            } else if angle > 20.5 && angle < 29.5 {
                // Mitsuba's profile: linear in angle between the inner and outer cone.
                let falloff = (30.0 - angle) / 10.0;
                let want = ALBEDO / PI * 400.0 * falloff * d.normalize().y / d.length_squared();
                assert_rel(l, want, 0.01, &format!("in the falloff at ({x}, {y})"));
            }
        }
    }
    assert!(
        inside > 5 && outside > 5,
        "the test must see both sides of the cone ({inside}, {outside})"
    );
}

#[test]
fn lambertian_plane_under_the_sun() {
    let s = scene(&format!(
        "{PLANE}\n[[light]]\ntype = \"sun\"\ndirection = [0.3, -1.0, 0.2]\nilluminance_lux = 10000.0\n"
    ));
    let cos = Vec3::new(0.3, -1.0, 0.2).normalize().dot(-Vec3::Y);
    // L = rho / pi * E cos(theta), the same everywhere on the plane.
    let want = ALBEDO / PI * 10000.0 * cos;
    for (x, y) in PIXELS {
        assert_rel(centre_sample(&s, x, y).0, want, 0.005, &format!("pixel ({x}, {y})"));
    }
}

/// A closed cube of inward-facing emitting quads around the camera.
fn furnace(le: f32, albedo: Vec3, spp: u32) -> Scene {
    let mut t = format!(
        "[render]\nspp = {spp}\nmax_depth = 200\nseed = 11\n\n[camera]\nposition = [0.1, -0.2, 0.05]\nlook_at = [0.5, 0.3, -1.0]\nresolution = [24, 16]\nfocal_length_mm = 20.0\n\n\
         [materials.wall]\ntype = \"lambertian\"\nalbedo = [{}, {}, {}]\n",
        albedo.x, albedo.y, albedo.z
    );
    // Quads face +z locally; these rotations turn each to face the cube's centre.
    let faces = [
        ([0.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, 180.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 90.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0, -90.0, 0.0], [1.0, 0.0, 0.0]),
        ([-90.0, 0.0, 0.0], [0.0, -1.0, 0.0]),
        ([90.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    for (r, tr) in faces {
        t += &format!(
            "\n[[object]]\ntype = \"quad\"\nsize = [2.0, 2.0]\nrotate_deg = {r:?}\ntranslate = {tr:?}\nmaterial = \"wall\"\nemission_nits = {le}\n"
        );
    }
    scene(&t)
}

#[test]
fn furnace_sees_le_over_one_minus_albedo() {
    let (le, albedo) = (3.0, Vec3::new(0.5, 0.3, 0.8));
    let s = furnace(le, albedo, 64);
    // Every face must face inwards, or the camera would see black.
    let film = common::scenes::film(&s, s.render.max_depth);
    let want = Vec3::splat(le) / (Vec3::ONE - albedo);
    let n = film.radiance.len() as f32;
    let mean = film.radiance.iter().copied().sum::<Vec3>() / n;
    // The image mean's standard error from the per-pixel variance estimates.
    let se = (film.variance.iter().copied().sum::<Vec3>()).powf(0.5) / n;
    for c in 0..3 {
        assert!(se[c] > 0.0, "the variance estimate must be positive");
        assert!(
            (mean[c] - want[c]).abs() < 3.0 * se[c],
            "channel {c}: mean {} want {} (se {})",
            mean[c],
            want[c],
            se[c]
        );
    }
    // Per pixel, |error| > 3 sigma happens with probability 0.27 % for a Gaussian mean;
    // allow 2 % of pixels (the per-pixel estimate at 64 spp is itself noisy).
    let mut outliers = 0;
    for (m, v) in film.radiance.iter().zip(&film.variance) {
        for c in 0..3 {
            if (m[c] - want[c]).abs() > 3.0 * v[c].sqrt() {
                outliers += 1;
            }
        }
    }
    assert!(
        (outliers as f32) < 0.02 * 3.0 * n,
        "{outliers} channel-pixels beyond 3 sigma"
    );
}

#[test]
fn furnace_without_albedo_is_exactly_the_emission() {
    // rho = 0: only the directly seen emitter contributes, with no variance at all.
    let s = furnace(5.0, Vec3::ZERO, 4);
    let film = common::scenes::film(&s, s.render.max_depth);
    for p in &film.radiance {
        assert_rel(*p, Vec3::splat(5.0), 1e-6, "emission only");
    }
}

#[test]
fn several_delta_lights_are_each_sampled_exactly() {
    // With a point, a spot and a sun, one sample at the pixel centre must still equal the sum
    // of the three analytic terms: delta lights are all sampled at every vertex, not chosen
    // at random (which made spot-lit regions speckled).
    let s = scene(&format!(
        "{PLANE}\n[[light]]\ntype = \"point\"\nposition = [0.4, 1.5, -0.2]\nintensity_cd = 250.0\n\
         [[light]]\ntype = \"spot\"\nposition = [0.0, 2.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nintensity_cd = 400.0\ninner_angle_deg = 60.0\nouter_angle_deg = 70.0\n\
         [[light]]\ntype = \"sun\"\ndirection = [0.3, -1.0, 0.2]\nilluminance_lux = 100.0\n"
    ));
    for (x, y) in [(31, 23), (20, 30), (40, 15)] {
        let (l, p) = centre_sample(&s, x, y);
        let to_point = Vec3::new(0.4, 1.5, -0.2) - p;
        let to_spot = Vec3::new(0.0, 2.0, 0.0) - p;
        assert!(
            to_spot.normalize().y > 60f32.to_radians().cos(),
            "inside the spot's inner cone"
        );
        let sun_cos = Vec3::new(0.3, -1.0, 0.2).normalize().dot(-Vec3::Y);
        let want = ALBEDO / PI
            * (250.0 * to_point.normalize().y / to_point.length_squared()
                + 400.0 * to_spot.normalize().y / to_spot.length_squared()
                + 100.0 * sun_cos);
        assert_rel(l, want, 0.005, &format!("pixel ({x}, {y})"));
    }
}

#[test]
fn furnace_inside_a_flipped_sphere() {
    // The camera inside a closed sphere turned inside out (its front side and emission face
    // inwards) of emission Le and albedo rho sees Le / (1 - rho) everywhere.
    let (le, rho) = (2.0f32, 0.6f32);
    let s = scene(&format!(
        "[render]\nspp = 64\nmax_depth = 200\nseed = 3\n\n[camera]\nposition = [0.2, 0.1, -0.3]\nlook_at = [1.0, 0.5, 1.0]\n\
         resolution = [24, 16]\nfocal_length_mm = 18.0\n\n[materials.wall]\ntype = \"lambertian\"\nalbedo = [{rho}, {rho}, {rho}]\n\n\
         [[object]]\ntype = \"sphere\"\nradius = 2.0\nsegments = 48\nrings = 24\nflip_normals = true\nmaterial = \"wall\"\nemission_nits = {le}\n"
    ));
    let film = common::scenes::film(&s, s.render.max_depth);
    let want = le / (1.0 - rho);
    let n = film.radiance.len() as f32;
    let mean = film.radiance.iter().map(|p| p.y).sum::<f32>() / n;
    let se = film.variance.iter().map(|v| v.y).sum::<f32>().sqrt() / n;
    assert!(se > 0.0);
    assert!((mean - want).abs() < 3.0 * se, "mean {mean} want {want} (se {se})");
}
