//! Tests of [`super`] (Shi-Tomasi seeding), kept in their own file.

use super::*;
use crate::vision::lucas_kanade::LkStatus;
use crate::vision::pyramidal_lk::tests::blurred_noise;
use crate::vision::pyramidal_lk::{PyramidalLkOptions, track_points};

/// Square side of the checkerboard, pixels.
const SQUARE: f32 = 16.0;

/// A 128 x 128 checkerboard of 16 px squares, grey levels 0.1 and 0.9, with a smooth (tanh,
/// 1 px scale) transition across each edge so the corners are well sampled; the X-corners
/// lie on the integer pixels `(16 i, 16 j)`.
fn checkerboard() -> GrayImage {
    GrayImage::from_fn(128, 128, |x, y| {
        // Signed distance-like coordinates to the nearest line of each family.
        let s = |v: usize| {
            let u = v as f32 / SQUARE;
            let phase = (u - u.floor()) - 0.5; // -0.5..0.5 within a square
            // +1 in even squares, -1 in odd ones, smooth across the lines at integers.
            let parity = if (u.floor() as i64) % 2 == 0 { 1.0 } else { -1.0 };
            parity * ((0.5 - phase.abs()) * SQUARE).tanh()
        };
        0.5 + 0.4 * s(x) * s(y)
    })
}

#[test]
fn checkerboard_features_lie_on_its_corners_and_every_inner_corner_gets_one() {
    let image = checkerboard();
    let options = GoodFeaturesOptions::default();
    let features = good_features_to_track(&image, &options, &[]);
    // An X-corner's Shi-Tomasi response is symmetric about the vertex (a maximum there); the
    // straight edges between corners have lambda_min ~ 0 and the square interiors 0. So every
    // feature must sit on a vertex (integer positions: within 1 px), and each vertex at least
    // the 8 px margin inside the border must have one.
    let nearest = |p: Vec2| (p / SQUARE).round() * SQUARE;
    for &p in &features {
        assert!(p.distance(nearest(p)) <= 1.0, "feature {p} off the corners");
    }
    let mut inner = 0;
    for j in 1..8 {
        for i in 1..8 {
            let c = Vec2::new(i as f32, j as f32) * SQUARE;
            inner += 1;
            assert!(
                features.iter().any(|p| p.distance(c) <= 1.0),
                "no feature at corner {c}"
            );
        }
    }
    println!("checkerboard: {} features for {inner} inner corners", features.len());
    assert_eq!(features.len(), inner);
}

#[test]
fn a_flat_image_and_a_straight_edge_give_no_feature() {
    let options = GoodFeaturesOptions::default();
    let flat = GrayImage::from_fn(64, 64, |_, _| 0.5);
    assert!(good_features_to_track(&flat, &options, &[]).is_empty());
    // A vertical step (gy = 0: lambda_min = 0 exactly) and a smooth slanted edge (lambda_min
    // only rounding and the derivative filter's O(f''') error): the relative threshold alone
    // would accept that noise, the absolute one rejects it (the aperture problem).
    let step = GrayImage::from_fn(64, 64, |x, _| if x < 32 { 0.1 } else { 0.9 });
    assert!(good_features_to_track(&step, &options, &[]).is_empty());
    let n = Vec2::new(30f32.to_radians().cos(), 30f32.to_radians().sin());
    let slanted = GrayImage::from_fn(64, 64, |x, y| {
        0.5 + 0.4 * (n.dot(Vec2::new(x as f32 - 32.0, y as f32 - 32.0)) / 2.0).tanh()
    });
    let found = good_features_to_track(&slanted, &options, &[]);
    assert!(found.is_empty(), "{found:?}");
    // The tracker agrees: Lucas-Kanade's min-eigenvalue test rejects a window on that edge.
    let t = track_points(
        &slanted,
        &slanted,
        &[Vec2::new(32.0, 32.0)],
        None,
        &PyramidalLkOptions::default(),
    )
    .unwrap();
    assert_eq!(t[0].status, LkStatus::IllConditioned, "{t:?}");
    // Tiny, empty and NaN images.
    assert!(good_features_to_track(&GrayImage::new(10, 10), &options, &[]).is_empty());
    assert!(good_features_to_track(&GrayImage::new(0, 0), &options, &[]).is_empty());
    let nan = GrayImage::from_fn(64, 64, |_, _| f32::NAN);
    assert!(good_features_to_track(&nan, &options, &[]).is_empty());
}

#[test]
fn min_distance_max_features_and_exclusions_hold() {
    let image = blurred_noise(160, 120, 3, 2.5, Vec2::ZERO);
    let options = GoodFeaturesOptions::default();
    let all = good_features_to_track(&image, &options, &[]);
    assert!(all.len() > 50, "{}", all.len());
    for (i, p) in all.iter().enumerate() {
        assert!(p.x >= 8.0 && p.y >= 8.0 && p.x <= 151.0 && p.y <= 111.0, "{p}");
        for q in &all[i + 1..] {
            assert!(p.distance(*q) >= options.min_distance_px, "{p} {q}");
        }
    }
    // The first 20 of an uncapped run are the capped run (strongest first, greedy).
    let capped = GoodFeaturesOptions {
        max_features: 20,
        ..options
    };
    assert_eq!(good_features_to_track(&image, &capped, &[]), all[..20].to_vec());
    // Excluded points keep features away; the exclusions themselves are not returned.
    let exclude: Vec<Vec2> = all[..10].iter().map(|&p| p + Vec2::new(0.5, 0.5)).collect();
    let rest = good_features_to_track(&image, &options, &exclude);
    for p in &rest {
        assert!(exclude.iter().all(|q| p.distance(*q) >= options.min_distance_px), "{p}");
    }
    println!(
        "noise texture: {} features, {} with 10 exclusions",
        all.len(),
        rest.len()
    );
    // Any thread count, the same features.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    assert_eq!(pool.install(|| good_features_to_track(&image, &options, &[])), all);
}
