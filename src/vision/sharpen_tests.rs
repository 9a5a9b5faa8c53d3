//! Tests of [`super`] (sharpening and second-derivative filters), kept in their own file.

use super::*;

fn impulse(n: usize) -> GrayImage {
    let mut img = GrayImage::new(n, n);
    img.set(n / 2, n / 2, 1.0);
    img
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn sharpen_3x3_by_hand() {
    // Impulse: centre 2 - 1/9 = 17/9, the 8 neighbours -1/9, nothing further out.
    let out = sharpen_3x3(&impulse(5), Border::Constant(0.0));
    for y in 0..5 {
        for x in 0..5 {
            let (dx, dy) = (x as i32 - 2, y as i32 - 2);
            let want = match (dx.abs().max(dy.abs()), dx == 0 && dy == 0) {
                (0, _) => 17.0 / 9.0,
                (1, _) => -1.0 / 9.0,
                _ => 0.0,
            };
            assert!(close(out.get(x, y), want, 1e-6), "({x}, {y}): {}", out.get(x, y));
        }
    }
    // A step 0 | 1 (columns 0..3 dark): at x = 2 the local mean is 1/3, so 2 * 0 - 1/3;
    // at x = 3 it is 2/3, so 2 - 2/3. Differences with the local average are doubled.
    let step = GrayImage::from_fn(6, 3, |x, _| if x < 3 { 0.0 } else { 1.0 });
    let out = sharpen_3x3(&step, Border::Reflect101);
    assert!(close(out.get(2, 1), -1.0 / 3.0, 1e-6) && close(out.get(3, 1), 4.0 / 3.0, 1e-6));
    assert!(close(out.get(0, 1), 0.0, 1e-6) && close(out.get(5, 1), 1.0, 1e-6));
    // A linear ramp equals its local mean: unchanged away from the borders.
    let ramp = GrayImage::from_fn(7, 5, |x, y| 0.1 * x as f32 + 0.05 * y as f32);
    let out = sharpen_3x3(&ramp, Border::Reflect101);
    assert!(close(out.get(3, 2), ramp.get(3, 2), 1e-6));
}

#[test]
fn unsharp_mask_by_hand() {
    let o = UnsharpOptions {
        sigma_px: 1.2,
        amount: 0.7,
        border: Border::Constant(0.0),
    };
    // Impulse centre: 1 + a (1 - g0^2), g0 the 1D kernel's centre weight (the 2D kernel's
    // centre is g0^2); a neighbour at (1, 0): -a g0 g1.
    let radius = crate::vision::filter::gaussian_radius(1.2);
    let g = gaussian_kernel(1.2, radius);
    let (g0, g1) = (g[radius], g[radius + 1]);
    let out = unsharp_mask(&impulse(15), &o);
    assert!(close(out.get(7, 7), 1.0 + 0.7 * (1.0 - g0 * g0), 1e-6));
    assert!(close(out.get(8, 7), -0.7 * g0 * g1, 1e-6));
    // A constant (reflecting border) and amount 0 leave the image unchanged.
    let flat = GrayImage::from_fn(9, 8, |_, _| 0.4);
    let same = unsharp_mask(&flat, &UnsharpOptions::default());
    assert!(same.data.iter().all(|&v| close(v, 0.4, 1e-6)));
    let step = GrayImage::from_fn(20, 4, |x, _| if x < 10 { 0.2 } else { 0.8 });
    let zero = UnsharpOptions {
        amount: 0.0,
        ..Default::default()
    };
    assert_eq!(unsharp_mask(&step, &zero).data, step.data);
    // A step overshoots symmetrically: as far above 0.8 on the bright side as below 0.2 on
    // the dark side (the blur of a step is odd-symmetric about it).
    let out = unsharp_mask(&step, &UnsharpOptions::default());
    let (dark, bright) = (out.get(9, 2), out.get(10, 2));
    assert!(dark < 0.2 - 0.05 && bright > 0.8 + 0.05, "{dark} {bright}");
    assert!(close(0.2 - dark, bright - 0.8, 1e-5));
}

#[test]
fn laplacian_by_hand() {
    let out = laplacian(&impulse(5), Border::Constant(0.0));
    assert_eq!(out.get(2, 2), -4.0);
    assert_eq!(
        (out.get(1, 2), out.get(3, 2), out.get(2, 1), out.get(2, 3)),
        (1.0, 1.0, 1.0, 1.0)
    );
    assert_eq!((out.get(1, 1), out.get(0, 2)), (0.0, 0.0));
    // [[1, 2], [3, 5]], corner (0, 0) with reflect-101: up and down read 3, left and right
    // read 2: 3 + 3 + 2 + 2 - 4 = 6.
    let img = GrayImage::from_vec(2, 2, vec![1.0, 2.0, 3.0, 5.0]);
    assert_eq!(laplacian(&img, Border::Reflect101).get(0, 0), 6.0);
    // Replicate: 1 + 3 + 1 + 2 - 4 = 3.
    assert_eq!(laplacian(&img, Border::Replicate).get(0, 0), 3.0);
    // Second differences of quadratics are exact: x^2 -> 2, x^2 + y^2 -> 4.
    let q = GrayImage::from_fn(9, 9, |x, y| {
        ((x as f32 - 4.0).powi(2) + (y as f32 - 4.0).powi(2)) / 16.0
    });
    assert!(close(laplacian(&q, Border::Reflect101).get(3, 5), 4.0 / 16.0, 1e-6));
}

#[test]
fn log_kernels_have_zero_sum_and_second_moment_two() {
    for sigma in [0.5f32, 1.0, 1.6, 3.0] {
        let (g, d2) = log_kernels(sigma);
        let r = (g.len() / 2) as f32;
        let sum: f32 = d2.iter().sum();
        let moment: f32 = d2.iter().enumerate().map(|(i, d)| (i as f32 - r).powi(2) * d).sum();
        assert!(
            sum.abs() < 1e-6 && close(moment, 2.0, 1e-5),
            "sigma {sigma}: {sum} {moment}"
        );
        assert!(close(g.iter().sum(), 1.0, 1e-6));
        // The centre of G'' is its minimum, about -1 / (sqrt(2 pi) sigma^3).
        let want = -1.0 / ((2.0 * std::f32::consts::PI).sqrt() * sigma.powi(3));
        assert!(
            sigma < 1.0 || close(d2[g.len() / 2], want, 0.05 * want.abs()),
            "sigma {sigma}"
        );
    }
}

#[test]
fn log_of_constants_and_quadratics() {
    for sigma in [1.0f32, 2.0] {
        let o = LogOptions {
            sigma_px: sigma,
            ..Default::default()
        };
        let flat = laplacian_of_gaussian(&GrayImage::from_fn(30, 25, |_, _| 0.6), &o);
        // Zero-sum kernels on a constant: rounding only (~1e-7 per tap).
        assert!(flat.data.iter().all(|v| v.abs() < 1e-6), "sigma {sigma}");
        // f = (x - 30)^2 / 100, LoG = 2 / 100 wherever the kernel (radius 4 sigma) stays
        // inside (the kernels' moments make it exact); values up to 13 in f32 (ulp 1e-6)
        // leave rounding of a few 1e-7 after the zero-sum weights cancel them.
        let (w, h) = (60, 40);
        type Quadratic = fn(f32, f32) -> f32;
        let quad = |fx: Quadratic| GrayImage::from_fn(w, h, |x, y| fx(x as f32 - 30.0, y as f32 - 20.0) / 100.0);
        let r = (4.0 * sigma).ceil() as usize;
        let cases: [(Quadratic, f32); 3] = [(|x, _| x * x, 0.02), (|x, y| x * x + y * y, 0.04), (|x, y| x * y, 0.0)];
        for (f, want) in cases {
            let out = laplacian_of_gaussian(&quad(f), &o);
            for y in r..h - r {
                for x in r..w - r {
                    assert!(
                        close(out.get(x, y), want, 5e-6),
                        "sigma {sigma} ({x}, {y}): {}",
                        out.get(x, y)
                    );
                }
            }
        }
    }
}

#[test]
fn log_of_a_gaussian_blob_matches_the_continuous_answer() {
    // I = exp(-r^2 / (2 s^2)); G_sigma * I = (s^2 / t) exp(-r^2 / (2 t)), t = s^2 + sigma^2,
    // whose Laplacian at the centre is -2 s^2 / t^2. Sampling and the moment correction of
    // the truncated kernels move it by about 0.25 % at sigma = 2; allow 1 %.
    let s = 3.0f32;
    let blob = GrayImage::from_fn(41, 41, |x, y| {
        let r2 = (x as f32 - 20.0).powi(2) + (y as f32 - 20.0).powi(2);
        (-r2 / (2.0 * s * s)).exp()
    });
    let centre = |sigma: f32, scale_normalised: bool| {
        let o = LogOptions {
            sigma_px: sigma,
            scale_normalised,
            border: Border::Reflect101,
        };
        laplacian_of_gaussian(&blob, &o).get(20, 20)
    };
    let t = s * s + 4.0;
    let want = -2.0 * s * s / (t * t);
    assert!(
        close(centre(2.0, false), want, 0.01 * want.abs()),
        "{} vs {want}",
        centre(2.0, false)
    );
    // Scale selection: sigma^2 LoG is most negative at sigma = s.
    let responses: Vec<f32> = [2.0, 2.5, 3.0, 3.5, 4.0].iter().map(|&g| centre(g, true)).collect();
    let best = (0..5).min_by(|&a, &b| responses[a].total_cmp(&responses[b])).unwrap();
    assert_eq!(best, 2, "{responses:?}");
}

#[test]
fn degenerate_parameters_do_not_panic() {
    let img = GrayImage::from_fn(4, 3, |x, y| (x + y) as f32 / 10.0);
    for sigma in [0.0f32, -1.0, f32::NAN] {
        let o = LogOptions {
            sigma_px: sigma,
            ..Default::default()
        };
        assert_eq!(laplacian_of_gaussian(&img, &o), laplacian(&img, Border::Reflect101));
        let u = UnsharpOptions {
            sigma_px: sigma,
            ..Default::default()
        };
        assert_eq!(unsharp_mask(&img, &u), img);
    }
    let empty = GrayImage::new(0, 0);
    assert!(sharpen_3x3(&empty, Border::Reflect101).data.is_empty());
    assert!(laplacian_of_gaussian(&empty, &LogOptions::default()).data.is_empty());
    // A LoG kernel far wider than a 1 x 1 image reads reflections and stays finite.
    let one = laplacian_of_gaussian(&GrayImage::from_fn(1, 1, |_, _| 0.5), &LogOptions::default());
    assert!(one.data[0].abs() < 1e-6);
}
