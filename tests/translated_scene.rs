//! Shading must not depend on where the world origin is (issue 12, item 1): a scene and its
//! copy translated by 100 m render the same within noise for point, spot, area and sun
//! lights, and a point light 0.1 m above a Lambertian floor 50 m from the origin matches the
//! closed form `L = rho / pi * I cos(theta) / d^2` within the render's standard error.
//!
//! Both tests judge differences by the per-pixel variance of the mean that the film records:
//! renders with different seeds are independent, so `z = (a - b) / sqrt(var_a + var_b)` is a
//! standard score per pixel. With 256 samples per pixel the estimated variances make `z`
//! Student-t distributed with `nu = 2 (256 - 1) = 510` degrees of freedom, whose square has
//! mean `nu / (nu - 2)` = 1.004 and variance `2 nu^2 (nu - 1) / ((nu - 2)^2 (nu - 4))` = 2.03;
//! the mean of `z^2` over `n` pixels must stay within 5 of its standard errors
//! `sqrt(2.03 / n)` of 1.004, and the summed difference over the image (and over each of its
//! blocks) within 5 standard errors of zero. `max_depth = 2` (direct light only) keeps the
//! per-pixel noise close to normal: pixel jitter, plus light sampling for the area light.

use camsim::accel::Bvh;
use camsim::film::Film;
use camsim::integrator::path::PathTracer;
use camsim::math::Vec2;
use camsim::scene::{RenderSettings, Scene};
use common::scenes::load as scene;

mod common;

/// Samples per pixel of every render here.
const SPP: u32 = 256;
/// Degrees of freedom of the two-render z score.
const NU: f64 = 2.0 * (SPP as f64 - 1.0);

fn render(scene: &Scene, seed: u64) -> Film {
    let bvh = Bvh::build(&scene.geometry);
    let tracer = PathTracer::new(scene, &bvh, 2);
    let settings = RenderSettings {
        spp: SPP,
        max_depth: 2,
        seed,
        ..RenderSettings::default()
    };
    tracer.render(&settings, &|_| {})
}

/// `[x, y, z]` shifted by `t`, as TOML.
fn at(p: [f64; 3], t: [f64; 3]) -> String {
    format!("[{}, {}, {}]", p[0] + t[0], p[1] + t[1], p[2] + t[2])
}

/// A 6 x 6 m grey floor with a box floating 0.4 m above it (it casts a shadow and is lit
/// from below by nothing at depth 2), seen from 3.6 m, and one light; everything moved by `t`.
fn lit_scene(light: &str, t: [f64; 3]) -> String {
    let light = light
        .replace("POS_POINT", &at([0.6, 1.0, 0.4], t))
        .replace("POS_SPOT", &at([-0.3, 1.6, 0.2], t))
        .replace("AIM_SPOT", &at([0.2, 0.0, -0.1], t))
        .replace("POS_AREA", &at([0.6, 0.35, 0.4], t));
    format!(
        r#"
[camera]
position = {cam}
look_at = {aim}
resolution = [48, 36]
focal_length_mm = 28.0

[materials.floor]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[materials.box]
type = "lambertian"
albedo = [0.7, 0.6, 0.4]

[[object]]
type = "plane"
size = [6.0, 6.0]
translate = {floor}
material = "floor"

[[object]]
type = "box"
size = [0.4, 0.3, 0.4]
translate = {cube}
rotate_deg = [0.0, 30.0, 0.0]
material = "box"

{light}
"#,
        cam = at([0.0, 2.2, 2.9], t),
        aim = at([0.0, 0.2, 0.0], t),
        floor = at([0.0, 0.0, 0.0], t),
        cube = at([-0.2, 0.55, 0.1], t),
    )
}

/// The z statistics of two independent renders of the same picture (green channel; the
/// channels of a grey scene are not independent).
struct Comparison {
    /// Pixels with noise in either render.
    n: usize,
    /// Mean of z^2 over them.
    mean_z2: f64,
    /// z of the image's summed difference.
    z_total: f64,
    /// Largest |z| of the summed difference over 12 x 12 pixel blocks.
    z_block: f64,
    /// Noise-free pixels (uniformly sunlit floor, emitters seen directly, black).
    exact: usize,
    /// Noise-free pixels whose values differ beyond f32 rounding (1e-5 relative).
    exact_mismatch: usize,
}

fn compare(a: &Film, b: &Film) -> Comparison {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let (mut n, mut sum_z2, mut exact, mut exact_mismatch) = (0usize, 0.0f64, 0usize, 0usize);
    let (mut d_total, mut v_total) = (0.0f64, 0.0f64);
    const BLOCK: u32 = 12;
    let (bw, bh) = (a.width.div_ceil(BLOCK), a.height.div_ceil(BLOCK));
    let mut blocks = vec![(0.0f64, 0.0f64); (bw * bh) as usize];
    for y in 0..a.height {
        for x in 0..a.width {
            let i = (y * a.width + x) as usize;
            let (ma, mb) = (a.radiance[i].y as f64, b.radiance[i].y as f64);
            let v = a.variance[i].y as f64 + b.variance[i].y as f64;
            if v == 0.0 {
                exact += 1;
                if (ma - mb).abs() > 1e-5 * ma.abs().max(mb.abs()) {
                    exact_mismatch += 1;
                }
                continue;
            }
            n += 1;
            sum_z2 += (ma - mb) * (ma - mb) / v;
            d_total += ma - mb;
            v_total += v;
            let blk = &mut blocks[((y / BLOCK) * bw + x / BLOCK) as usize];
            blk.0 += ma - mb;
            blk.1 += v;
        }
    }
    let z_block = blocks
        .iter()
        .filter(|b| b.1 > 0.0)
        .map(|b| (b.0 / b.1.sqrt()).abs())
        .fold(0.0, f64::max);
    Comparison {
        n,
        mean_z2: sum_z2 / n.max(1) as f64,
        z_total: d_total / v_total.sqrt(),
        z_block,
        exact,
        exact_mismatch,
    }
}

/// Mean of z^2 under the null hypothesis, and its standard deviation over `n` pixels.
fn z2_null(n: usize) -> (f64, f64) {
    let mean = NU / (NU - 2.0);
    let var = 2.0 * NU * NU * (NU - 1.0) / ((NU - 2.0) * (NU - 2.0) * (NU - 4.0));
    (mean, (var / n as f64).sqrt())
}

/// What is wrong with `c` as two renders of one picture (empty: nothing).
fn differences(what: &str, c: &Comparison) -> Vec<String> {
    let (mean, sd) = z2_null(c.n);
    let mut out = Vec::new();
    if c.n <= 50 {
        out.push(format!("{what}: only {} noisy pixels", c.n));
    }
    if c.exact_mismatch > 0 {
        out.push(format!("{what}: {} noise-free pixels differ", c.exact_mismatch));
    }
    if (c.mean_z2 - mean).abs() >= 5.0 * sd {
        out.push(format!(
            "{what}: mean z^2 = {:.3} over {} pixels, expected {mean:.3} +- {:.3} (5 sd)",
            c.mean_z2,
            c.n,
            5.0 * sd
        ));
    }
    if c.z_total.abs() >= 5.0 {
        out.push(format!("{what}: summed difference z = {:.2}", c.z_total));
    }
    if c.z_block >= 5.0 {
        out.push(format!("{what}: largest block difference z = {:.2}", c.z_block));
    }
    out
}

fn assert_same_within_noise(what: &str, c: &Comparison) {
    let d = differences(what, c);
    assert!(d.is_empty(), "{}", d.join("\n"));
}

const LIGHTS: [(&str, &str); 4] = [
    (
        "point",
        "[[light]]\ntype = \"point\"\nposition = POS_POINT\nintensity_cd = 10.0\n",
    ),
    (
        "spot",
        "[[light]]\ntype = \"spot\"\nposition = POS_SPOT\nlook_at = AIM_SPOT\nintensity_cd = 40.0\ninner_angle_deg = 40.0\nouter_angle_deg = 55.0\n",
    ),
    (
        "area",
        "[[light]]\ntype = \"area\"\nsize = [0.25, 0.25]\ntranslate = POS_AREA\nrotate_deg = [90.0, 0.0, 0.0]\nluminance_nits = 1000.0\n",
    ),
    (
        "sun",
        "[[light]]\ntype = \"sun\"\ndirection = [-0.3, -1.0, -0.45]\nilluminance_lux = 100.0\n",
    ),
];

/// The translation: 100 m, off every axis.
const SHIFT: [f64; 3] = [60.0, 0.0, -80.0];

#[test]
fn a_scene_translated_by_100_m_renders_the_same_within_noise() {
    let mut failures = Vec::new();
    for (name, light) in LIGHTS {
        let here = render(&scene(&lit_scene(light, [0.0; 3])), 1);
        let there = render(&scene(&lit_scene(light, SHIFT)), 2);
        let c = compare(&here, &there);
        failures.extend(differences(&format!("{name} light, scene moved by 100 m"), &c));
        eprintln!(
            "{name}: {} noisy pixels, mean z^2 {:.3}, z_total {:.2}, z_block {:.2}; {} noise-free, {} differ",
            c.n, c.mean_z2, c.z_total, c.z_block, c.exact, c.exact_mismatch
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The test's power: two renders of the scene at the origin with different seeds pass, and
/// the same scene with the floor's albedo 1 % higher fails.
#[test]
fn the_comparison_passes_noise_and_catches_a_one_percent_change() {
    let (_, light) = LIGHTS[0];
    let text = lit_scene(light, [0.0; 3]);
    let a = render(&scene(&text), 1);
    let b = render(&scene(&text), 2);
    assert_same_within_noise("same scene, two seeds", &compare(&a, &b));
    let brighter = text.replace("albedo = [0.5, 0.5, 0.5]", "albedo = [0.505, 0.505, 0.505]");
    let c = compare(&a, &render(&scene(&brighter), 2));
    let (mean, sd) = z2_null(c.n);
    assert!(
        c.z_total.abs() > 5.0 || (c.mean_z2 - mean).abs() > 5.0 * sd,
        "a 1 % brighter floor went unnoticed: z_total {:.2}, mean z^2 {:.3}",
        c.z_total,
        c.mean_z2
    );
}

/// The issue's figure: a 10 cd point light 0.1 m above an albedo-0.5 floor at x = 50 m.
/// Each pixel's expected value is the closed form averaged over the pixel's square (the box
/// filter the renderer samples), by a 16 x 16 midpoint rule in f64 on the camera's own rays.
#[test]
fn point_light_over_a_floor_50_m_from_the_origin_matches_the_closed_form() {
    let (x0, h, intensity, rho) = (50.0f64, 0.1f64, 10.0f64, 0.5f64);
    let text = format!(
        r#"
[camera]
position = [{x0}, 0.6, 0.25]
look_at = [{x0}, 0.0, 0.0]
resolution = [48, 36]
focal_length_mm = 35.0

[materials.floor]
type = "lambertian"
albedo = [{rho}, {rho}, {rho}]

[[object]]
type = "plane"
size = [4.0, 4.0]
translate = [{x0}, 0.0, 0.0]
material = "floor"

[[light]]
type = "point"
position = [{x0}, {h}, 0.0]
intensity_cd = {intensity}
"#
    );
    let s = scene(&text);
    let film = render(&s, 7);
    let cam = &s.camera;
    const Q: u32 = 16;
    let (mut n, mut sum_z2, mut worst) = (0usize, 0.0f64, (0.0f64, 0u32, 0u32, 0.0f64));
    for py in 0..film.height {
        for px in 0..film.width {
            let mut expected = 0.0f64;
            for j in 0..Q * Q {
                let sub = Vec2::new(
                    px as f32 - 0.5 + ((j % Q) as f32 + 0.5) / Q as f32,
                    py as f32 - 0.5 + ((j / Q) as f32 + 0.5) / Q as f32,
                );
                let (o, d) = cam.generate_ray(sub);
                let (o, d) = (o.as_dvec3(), d.as_dvec3());
                assert!(d.y < 0.0, "every ray meets the floor");
                let p = o + d * (-o.y / d.y);
                let to_light = glam::DVec3::new(x0, h, 0.0) - p;
                let d2 = to_light.length_squared();
                expected += rho / std::f64::consts::PI * intensity * (h / d2.sqrt()) / d2;
            }
            expected /= (Q * Q) as f64;
            let i = (py * film.width + px) as usize;
            let (got, var) = (film.radiance[i].y as f64, film.variance[i].y as f64);
            assert!(var > 0.0, "pixel ({px}, {py}) has no noise");
            let z = (got - expected) / var.sqrt();
            n += 1;
            sum_z2 += z * z;
            if z.abs() > worst.0.abs() {
                worst = (z, px, py, got / expected - 1.0);
            }
        }
    }
    let (mean, sd) = {
        // One render against an exact value: t with SPP - 1 degrees of freedom.
        let nu = SPP as f64 - 1.0;
        (
            nu / (nu - 2.0),
            (2.0 * nu * nu * (nu - 1.0) / ((nu - 2.0) * (nu - 2.0) * (nu - 4.0)) / n as f64).sqrt(),
        )
    };
    let mean_z2 = sum_z2 / n as f64;
    eprintln!(
        "floor at x = 50 m: mean z^2 {mean_z2:.3} over {n} pixels; worst z {:.1} at ({}, {}), relative error {:+.2e}",
        worst.0, worst.1, worst.2, worst.3
    );
    assert!(
        (mean_z2 - mean).abs() < 5.0 * sd,
        "mean z^2 = {mean_z2:.3}, expected {mean:.3} +- {:.3}; worst pixel ({}, {}) z = {:.1}, off by {:+.3e}",
        5.0 * sd,
        worst.1,
        worst.2,
        worst.0,
        worst.3
    );
    // Bonferroni over the 1728 pixels at a 1e-6 family-wise level: |t_255| < 6.5
    // (two-sided p = 5.8e-10 per pixel: 6.19 for a normal, 6.43 for t_255).
    assert!(
        worst.0.abs() < 6.5,
        "pixel ({}, {}) z = {:.1}",
        worst.1,
        worst.2,
        worst.0
    );
}
