//! Tests of [`super`] (the generalised Hough transform), kept in their own file.

use super::*;
use glam::vec2;
use std::f32::consts::PI;

/// A five-pointed star around `centre` (pixels), outer radius `r_out`, inner `r_in`, first tip
/// at angle `phase`.
fn star(centre: Vec2, r_out: f32, r_in: f32, phase: f32) -> Vec<Vec2> {
    (0..10)
        .map(|k| {
            let a = phase + k as f32 * PI / 5.0;
            let r = if k % 2 == 0 { r_out } else { r_in };
            Vec2::new(centre.x + r * a.cos(), centre.y + r * a.sin())
        })
        .collect()
}

/// Whether `p` lies inside the polygon `poly` (even-odd rule).
fn inside(poly: &[Vec2], p: Vec2) -> bool {
    let (x, y) = (p.x, p.y);
    let mut odd = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a.y > y) != (b.y > y) && x < a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x) {
            odd = !odd;
        }
    }
    odd
}

/// Paints `poly` with grey level `value` over `img`, anti-aliased by 4x4 supersampling.
fn fill(img: &mut GrayImage, poly: &[Vec2], value: f32) {
    for y in 0..img.height {
        for x in 0..img.width {
            let mut cover = 0.0;
            for sy in 0..4 {
                for sx in 0..4 {
                    let p = Vec2::new(x as f32 - 0.375 + sx as f32 * 0.25, y as f32 - 0.375 + sy as f32 * 0.25);
                    cover += if inside(poly, p) { 1.0 / 16.0 } else { 0.0 };
                }
            }
            let old = img.get(x, y);
            img.set(x, y, old + cover * (value - old));
        }
    }
}

fn template_table(options: &GhtOptions) -> RTable {
    let mut t = GrayImage::from_fn(64, 64, |_, _| 0.2);
    fill(&mut t, &star(Vec2::new(31.5, 31.5), 24.0, 10.0, -PI / 2.0), 0.8);
    RTable::from_template(&t, Vec2::new(31.5, 31.5), options)
}

/// The scene: background 0.2, a bright rectangle and a grey disc as clutter.
fn scene() -> GrayImage {
    let mut img = GrayImage::from_fn(220, 170, |_, _| 0.2);
    fill(
        &mut img,
        &[vec2(10.0, 10.0), vec2(60.0, 10.0), vec2(60.0, 50.0), vec2(10.0, 50.0)],
        0.7,
    );
    let disc: Vec<Vec2> = (0..48)
        .map(|k| {
            Vec2::new(
                40.0 + 18.0 * (k as f32 * TAU / 48.0).cos(),
                130.0 + 18.0 * (k as f32 * TAU / 48.0).sin(),
            )
        })
        .collect();
    fill(&mut img, &disc, 0.5);
    img
}

#[test]
fn star_is_found_at_its_translated_position() {
    // Sub-pixel translation (131.3, 77.6). Bilinear votes and the Gaussian vertex fit are
    // unbiased for a symmetric peak; what remains is how the thinned edge pixels sample the
    // outline at different sub-pixel phases (measured 0.06 px). The task's 1 px bound is
    // asserted, and 0.25 px as the tighter check.
    let opts = GhtOptions::default();
    let table = template_table(&opts);
    assert!(table.len() > 150, "{} template points", table.len());
    let mut img = scene();
    fill(&mut img, &star(Vec2::new(131.3, 77.6), 24.0, 10.0, -PI / 2.0), 0.8);
    let found = ght_detect(&img, &table, &opts);
    assert!(!found.is_empty());
    let d = &found[0];
    let err = (d.position_px.x - 131.3).hypot(d.position_px.y - 77.6);
    assert!(err < 0.25, "{d:?}: {err} px");
    assert!(d.score > 0.6, "{d:?}");
    // Clutter (rectangle, disc) stays below the score threshold: one detection.
    assert_eq!(found.len(), 1, "{found:?}");
    // Without the star, nothing.
    assert!(ght_detect(&scene(), &table, &opts).is_empty());
}

#[test]
fn star_is_found_with_thirty_percent_of_its_outline_occluded() {
    // A grey wedge from the star's centre over 108 degrees starting at a tip covers 1.5 of
    // its 5 identical 72-degree sectors: 30 % of the outline (checked on the template's
    // edge points below), and adds its own edges as clutter.
    let opts = GhtOptions::default();
    let table = template_table(&opts);
    let (cx, cy) = (131.3, 77.6);
    let mut img = scene();
    fill(&mut img, &star(Vec2::new(cx, cy), 24.0, 10.0, -PI / 2.0), 0.8);
    let a0 = -PI / 2.0;
    let mut wedge = vec![Vec2::new(cx, cy)];
    wedge.extend((0..=18).map(|k| {
        let a = a0 + k as f32 * (0.6 * PI) / 18.0;
        Vec2::new(cx + 40.0 * a.cos(), cy + 40.0 * a.sin())
    }));
    fill(&mut img, &wedge, 0.5);
    // The fraction of template edge points that fall under the wedge.
    let mut covered = 0;
    for list in &table.bins {
        for d in list {
            covered += usize::from(inside(&wedge, Vec2::new(cx - d.x, cy - d.y)));
        }
    }
    let frac = covered as f32 / table.len() as f32;
    assert!((0.27..0.35).contains(&frac), "occluded fraction {frac}");
    let found = ght_detect(&img, &table, &opts);
    assert!(!found.is_empty());
    let d = &found[0];
    let err = (d.position_px.x - cx).hypot(d.position_px.y - cy);
    assert!(err < 0.25, "{d:?}: {err} px");
    // The score drops by about the occluded fraction (measured 0.72 for 29 % hidden).
    assert!(d.score > 0.55 && d.score < 0.85, "{d:?}");
}

#[test]
fn rotation_and_scale_loop_recovers_the_pose() {
    // Star rotated by 20 degrees and scaled by 1.2; search rotations -32..32 step 4 (the
    // star repeats every 72) and scales 0.8..1.3 step 0.1: the best pose is (20, 1.2) and
    // the reference point within 0.25 px (as for translation only; measured 0.04 px).
    let opts = GhtOptions {
        rotations_rad: (-8..=8).map(|k| (4.0 * k as f32).to_radians()).collect(),
        scales: (8..=13).map(|k| k as f32 / 10.0).collect(),
        ..Default::default()
    };
    let table = template_table(&opts);
    let mut img = scene();
    let (cx, cy) = (140.4, 85.2);
    fill(
        &mut img,
        &star(
            Vec2::new(cx, cy),
            24.0 * 1.2,
            10.0 * 1.2,
            -PI / 2.0 + 20f32.to_radians(),
        ),
        0.8,
    );
    let found = ght_detect(&img, &table, &opts);
    assert!(!found.is_empty());
    let d = &found[0];
    assert!(
        (d.rotation_rad.to_degrees() - 20.0).abs() < 0.1 && (d.scale - 1.2).abs() < 1e-6,
        "{d:?}"
    );
    assert!((d.position_px.x - cx).hypot(d.position_px.y - cy) < 0.25, "{d:?}");
}

#[test]
fn odd_input_gives_nothing() {
    let opts = GhtOptions::default();
    let table = template_table(&opts);
    assert!(ght_detect(&GrayImage::new(0, 0), &table, &opts).is_empty());
    assert!(ght_detect(&GrayImage::new(30, 30), &table, &opts).is_empty());
    let empty = RTable::from_edge_points(&[], Vec2::ZERO, 0);
    assert!(empty.is_empty());
    assert!(ght_detect(&scene(), &empty, &opts).is_empty());
    let nan = GrayImage::from_fn(40, 40, |_, _| f32::NAN);
    assert!(ght_detect(&nan, &table, &opts).is_empty());
    let bad = GhtOptions {
        scales: vec![f32::NAN, -1.0],
        ..Default::default()
    };
    assert!(ght_detect(&scene(), &table, &bad).is_empty());
}
