//! Tests of [`super`] (the scale-normalised blob detector), kept in their own file.

use super::*;

#[test]
fn pruning_keeps_the_stronger_of_two_overlapping_blobs_and_distant_ones() {
    let b = |x: f32, r: f32, response: f32| Blob {
        position_px: Vec2::new(x, 0.0),
        sigma_px: r / std::f32::consts::SQRT_2,
        radius_px: r,
        response,
        polarity: Polarity::Bright,
    };
    // Radius 10 and 6, 3 px apart: the smaller lies wholly inside; radius 5 at 40 px: apart.
    let blobs = vec![b(0.0, 10.0, -0.9), b(3.0, 6.0, -0.5), b(40.0, 5.0, -0.3)];
    let kept = prune_overlapping(blobs.clone(), 0.5);
    assert_eq!(
        kept.iter().map(|k| k.position_px.x).collect::<Vec<_>>(),
        vec![0.0, 40.0]
    );
    assert_eq!(prune_overlapping(blobs, 1.0).len(), 3);
    // Two unit circles one radius apart share 2 pi / 3 - sqrt 3 / 2 = 1.228 (39 % of pi).
    let lens = circle_intersection(&b(0.0, 1.0, 1.0), &b(1.0, 1.0, 1.0));
    assert!((lens - (2.0 * std::f32::consts::PI / 3.0 - 3f32.sqrt() / 2.0)).abs() < 1e-5);
}

/// A mid-grey image with an anti-aliased bright disc (grey 1) and dark disc (grey 0) of radius
/// `r`, centres at sub-pixel positions; 8x8 supersampling per pixel (area error ~1/64 px^2
/// per boundary pixel, far below what moves a centre by 0.1 px).
fn two_discs(r: f32) -> (GrayImage, [Vec2; 2]) {
    let (w, h) = ((12.0 * r) as usize, (6.0 * r) as usize);
    let centres = [
        Vec2::new(3.0 * r + 0.3, 3.0 * r - 0.2),
        Vec2::new(9.0 * r - 0.4, 3.0 * r + 0.35),
    ];
    let n = 8;
    let img = GrayImage::from_fn(w, h, |x, y| {
        let mut acc = 0.0;
        for sy in 0..n {
            for sx in 0..n {
                let px = x as f32 - 0.5 + (sx as f32 + 0.5) / n as f32;
                let py = y as f32 - 0.5 + (sy as f32 + 0.5) / n as f32;
                let inside = |c: Vec2| (px - c.x).powi(2) + (py - c.y).powi(2) <= r * r;
                acc += if inside(centres[0]) {
                    1.0
                } else if inside(centres[1]) {
                    0.0
                } else {
                    0.5
                };
            }
        }
        acc / (n * n) as f32
    });
    (img, centres)
}

fn check_discs(method: BlobMethod, sigma_tolerance: f32) {
    for r in [4.0f32, 8.0, 16.0] {
        let (img, centres) = two_discs(r);
        // sigma_min off the r / sqrt 2 grid so the scale parabola is exercised. Threshold
        // 0.15: above the scale-normalised response of a straight edge of contrast 0.5
        // (0.242 * 0.5 = 0.121, the same at every scale), below the discs' 0.368.
        let options = BlobOptions {
            method,
            sigma_min_px: 1.3,
            sigma_max_px: 16.0,
            threshold: 0.15,
            ..BlobOptions::default()
        };
        let blobs = detect_blobs(&img, &options);
        // Exactly the two discs, nothing on their rims.
        assert_eq!(blobs.len(), 2, "{method:?} r = {r}: {blobs:?}");
        for (c, polarity) in centres.iter().zip([Polarity::Bright, Polarity::Dark]) {
            let b = blobs
                .iter()
                .find(|b| b.position_px.distance(*c) < 0.5)
                .unwrap_or_else(|| panic!("{method:?} r = {r}: no blob within 0.5 px of {c}: {blobs:?}"));
            // Centres are at sub-pixel positions; the symmetric peak's parabola is
            // accurate to a few hundredths of a pixel, so 0.1 px (tighter than 0.5) holds.
            assert!(b.position_px.distance(*c) < 0.1, "{method:?} r = {r}: {b:?} vs {c}");
            let expected = r / std::f32::consts::SQRT_2;
            let rel = (b.sigma_px - expected).abs() / expected;
            assert!(
                rel < sigma_tolerance,
                "{method:?} r = {r}: sigma {} vs {expected}",
                b.sigma_px
            );
            assert_eq!(b.polarity, polarity, "{method:?} r = {r}");
            assert!((b.radius_px - b.sigma_px * std::f32::consts::SQRT_2).abs() < 1e-5);
            // Contrast 0.5: the peak response is 0.736 * 0.5 = 0.368 in magnitude.
            assert!(
                (b.response.abs() - 0.368).abs() < 0.05,
                "{method:?} r = {r}: {}",
                b.response
            );
        }
    }
}

#[test]
fn log_finds_discs_at_their_centres_with_sigma_r_over_sqrt2() {
    // Analytic peak sigma = r / sqrt 2; pixel area sampling shifts it by -1/(12 r^2)
    // relatively (0.5 % at r = 4) and the parabola in ln sigma through samples 19 % apart
    // errs by a few %: 10 % (the brief's bound) is loose, 4 % is what the analysis allows.
    check_discs(BlobMethod::Log, 0.04);
}

#[test]
fn dog_finds_discs_with_sigma_within_4_percent() {
    // With the geometric-mean label the DoG peaks 0.25 % above r / sqrt 2 (module docs);
    // the same sampling and parabola errors as the LoG apply.
    check_discs(BlobMethod::Dog, 0.04);
}

#[test]
fn dog_and_log_agree_on_the_characteristic_scale() {
    let (img, centres) = two_discs(8.0);
    let options = BlobOptions {
        sigma_min_px: 1.3,
        sigma_max_px: 16.0,
        threshold: 0.1,
        ..BlobOptions::default()
    };
    let log = detect_blobs(&img, &options);
    let dog = detect_blobs(
        &img,
        &BlobOptions {
            method: BlobMethod::Dog,
            ..options
        },
    );
    for c in centres {
        let near = |b: &&Blob| b.position_px.distance(c) < 0.5;
        let (l, d) = (log.iter().find(near).unwrap(), dog.iter().find(near).unwrap());
        // Second-order agreement: the central difference in ln sigma over one step
        // (k = 2^(1/4)) differs from the derivative by ~(ln k)^2 / 24 of the third
        // derivative, about 1 %: 2 % on sigma.
        assert!((l.sigma_px / d.sigma_px - 1.0).abs() < 0.02, "{l:?} vs {d:?}");
    }
}

#[test]
fn log_of_a_quadratic_is_its_laplacian_times_sigma_squared() {
    // f = x^2 + 3 y^2 has Laplacian 8: the normalised LoG is 8 sigma^2 at every interior
    // pixel far enough from the border for the kernel (the moment-corrected kernel makes
    // this exact up to f32 rounding).
    let img = GrayImage::from_fn(41, 41, |x, y| {
        let (u, v) = (x as f32 - 20.0, y as f32 - 20.0);
        (u * u + 3.0 * v * v) / 1000.0
    });
    let l = scale_normalised_log(&img, 2.0, Border::Reflect101);
    assert!((l.get(20, 20) - 8.0 * 4.0 / 1000.0).abs() < 1e-5, "{}", l.get(20, 20));
    assert!((l.get(15, 22) - 8.0 * 4.0 / 1000.0).abs() < 1e-5);
}

#[test]
fn flat_empty_and_invalid_inputs_give_no_blobs() {
    let opts = BlobOptions::default();
    assert!(detect_blobs(&GrayImage::new(0, 0), &opts).is_empty());
    assert!(detect_blobs(&GrayImage::new(2, 50), &opts).is_empty());
    let flat = GrayImage::from_fn(40, 40, |_, _| 0.7);
    assert!(detect_blobs(&flat, &opts).is_empty());
    let (img, _) = two_discs(4.0);
    for bad in [
        BlobOptions {
            sigma_min_px: 0.0,
            ..opts
        },
        BlobOptions {
            sigma_max_px: f32::NAN,
            ..opts
        },
        BlobOptions {
            scales_per_octave: 0,
            ..opts
        },
        BlobOptions {
            threshold: f32::NAN,
            ..opts
        },
    ] {
        assert!(detect_blobs(&img, &bad).is_empty());
    }
    let mut nan = img.clone();
    nan.data[10] = f32::NAN;
    let _ = detect_blobs(&nan, &opts);
    // Sigma series: 1 .. 32 at 4 per octave is 21 sigmas plus one on each side.
    let s = blob_sigmas(&opts);
    assert_eq!(s.len(), 23);
    assert!((s[1] - 1.0).abs() < 1e-6 && (s[21] - 32.0).abs() < 1e-4);
}
