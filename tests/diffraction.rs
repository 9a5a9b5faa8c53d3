//! Diffraction by a circular aperture (camera::diffraction): the Airy pattern
//! `I(r) = [2 J1(x) / x]^2`, `x = pi r / (lambda N)` (Born & Wolf, "Principles of Optics", 8.5.2),
//! checked against known answers: tabulated Bessel values, the first dark ring at
//! `1.21967 lambda N` (PHYSICS.md's Airy disk diameter 2.44 lambda N = 10.7 um at f/8, 550 nm),
//! Rayleigh's encircled energy (83.8 % inside the first dark ring), the blur's linear scaling with
//! the f-number and the wavelength, and the convolution's conservation of flux and of constants.

use camsim::camera::diffraction::{
    KERNEL_ENERGY_TARGET, MAX_KERNEL_RADIUS_PX, PsfKernel, WAVELENGTH_B_NM, WAVELENGTH_G_NM, WAVELENGTH_R_NM,
    airy_encircled_energy, airy_intensity, airy_kernel, convolve, diffract_rgb,
};
use camsim::camera::optics;
use camsim::camera::special::{bessel_j0, bessel_j1};
use camsim::math::Vec3;
use common::compare::{max_abs_diff, max_rel_err};
use std::f64::consts::PI;
use std::time::Instant;

mod common;

/// The first zero of J1 (Abramowitz & Stegun, table 9.5): the first dark ring is at
/// `x = 3.8317`, `r = 3.8317 / pi lambda N = 1.21967 lambda N`.
const J1_ZERO_1: f64 = 3.831_705_970_207_512;

/// `J_n(x) = (1 / pi) int_0^pi cos(n t - x sin t) dt` (Bessel's integral, A&S 9.1.21) by the
/// trapezoidal rule over the full period, which converges geometrically for this periodic
/// integrand: an independent reference, exact to ~1e-15 for `x < 200` with 1024 points.
fn bessel_reference(n: i32, x: f64) -> f64 {
    let m = 1024;
    let sum: f64 = (0..m)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / m as f64;
            (n as f64 * t - x * t.sin()).cos()
        })
        .sum();
    sum / m as f64
}

#[test]
fn bessel_j1_matches_known_values() {
    // Tabulated values (A&S table 9.1; mpmath to 10 digits).
    let known = [
        (1.0, 0.440_050_585_7),
        (J1_ZERO_1, 0.0),
        (10.0, 0.043_472_746_2),
        (0.5, 0.242_268_457_7),
        (8.0, 0.234_636_346_9),
        (20.0, 0.066_833_124_2),
        (-1.0, -0.440_050_585_7),
        (11.71, -0.233_302_569_1),
        (-50.0, 0.097_511_828_1),
    ];
    for (x, j1) in known {
        let got = bessel_j1(x);
        assert!((got - j1).abs() < 1e-7, "J1({x}) = {got}, expected {j1}");
    }
    assert_eq!(bessel_j1(0.0), 0.0);
    // J0 (used by the encircled energy): J0(1), J0(10), and its value at J1's first zero.
    for (x, j0) in [
        (0.0, 1.0),
        (1.0, 0.765_197_686_6),
        (10.0, -0.245_935_764_5),
        (J1_ZERO_1, -0.402_759_395_7),
    ] {
        assert!(
            (bessel_j0(x) - j0).abs() < 1e-7,
            "J0({x}) = {}, expected {j0}",
            bessel_j0(x)
        );
    }
    // Everywhere on [0, 150] (both branches of the approximation, and the seam at x = 8).
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..=15_000 {
        let x = i as f64 * 0.01;
        let e = (bessel_j1(x) - bessel_reference(1, x))
            .abs()
            .max((bessel_j0(x) - bessel_reference(0, x)).abs());
        if e > worst.0 {
            worst = (e, x);
        }
    }
    assert!(worst.0 < 1e-7, "worst Bessel error {:.2e} at x = {}", worst.0, worst.1);
}

/// The radius (um) of the minimum of `airy_intensity` in `[lo, hi]` by golden-section search.
fn intensity_minimum(lo: f64, hi: f64, wavelength_nm: f64, n: f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if airy_intensity(c, wavelength_nm, n) < airy_intensity(d, wavelength_nm, n) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

#[test]
fn airy_first_dark_ring_is_at_1_22_lambda_n() {
    for (wavelength, n) in [(550.0, 8.0), (610.0, 2.8), (465.0, 16.0)] {
        let lambda_n = wavelength * 1e-3 * n;
        // 1 at the centre (to the 3e-10 of the rational approximation's J1(x) / x at 0).
        assert!((airy_intensity(0.0, wavelength, n) - 1.0).abs() < 1e-9);
        let r0 = intensity_minimum(0.8 * lambda_n, 1.6 * lambda_n, wavelength, n);
        let expected = J1_ZERO_1 / PI * lambda_n;
        assert!(
            ((r0 - expected) / expected).abs() < 1e-3,
            "first zero {r0} um, expected {expected}"
        );
        assert!((r0 / lambda_n - 1.21967).abs() < 1.21967e-3);
        assert!(airy_intensity(r0, wavelength, n) < 1e-12, "dark at the ring");
        // The first bright ring: 1.75 % of the peak at x = 5.1356 (Born & Wolf, table 8.2).
        let r1 = 5.1356 / PI * lambda_n;
        assert!((airy_intensity(r1, wavelength, n) - 0.0175).abs() < 2e-4);
    }
    // PHYSICS.md: Airy disk diameter 2.44 lambda N = 10.7 um at f/8, 550 nm.
    let d = 2.0 * intensity_minimum(4.0, 6.5, 550.0, 8.0);
    assert!((d - 10.7).abs() < 0.05, "Airy disk diameter {d} um");
    let physics = optics::airy_disk_diameter_um(550.0, 8.0);
    assert!((physics - 10.736).abs() < 1e-9);
    assert!(
        ((d - physics) / physics).abs() < 1e-3,
        "{d} vs 2.44 lambda N = {physics}"
    );
    assert!(
        (optics::airy_first_dark_ring_radius_um(550.0, 8.0) - d / 2.0).abs() / (d / 2.0) < 1e-3,
        "optics' 1.22 lambda N"
    );
}

/// Sum of `kernel` taps whose pixel centres lie strictly within `r_px` of the centre.
fn energy_within(kernel: &PsfKernel, r_px: f64) -> f64 {
    let r = kernel.radius_px as isize;
    let mut sum = 0.0;
    for dy in -r..=r {
        for dx in -r..=r {
            if ((dx * dx + dy * dy) as f64).sqrt() < r_px {
                sum += kernel.tap(dx, dy) as f64;
            }
        }
    }
    sum
}

#[test]
fn kernel_conserves_energy_and_matches_rayleighs_encircled_energy() {
    // Every kernel sums to 1 (energy is conserved by the renormalisation).
    for (wavelength, n, pitch) in [
        (550.0, 8.0, 5.0),
        (465.0, 1.4, 1.4),
        (610.0, 16.0, 5.0),
        (550.0, 8.0, 0.55),
    ] {
        let k = airy_kernel(wavelength, n, pitch);
        assert_eq!(k.taps.len(), k.side() * k.side());
        let sum: f64 = k.taps.iter().map(|&t| t as f64).sum();
        assert!((sum - 1.0).abs() < 1e-6, "taps sum to {sum}");
        // The square of taps holds more than its inscribed disk, less than its circumscribed one.
        let half = (k.radius_px as f64 + 0.5) * pitch;
        let (inner, outer) = (
            airy_encircled_energy(half, wavelength, n),
            airy_encircled_energy(half * 2f64.sqrt(), wavelength, n),
        );
        assert!(
            inner - 1e-6 <= k.energy_fraction && k.energy_fraction <= outer + 1e-6,
            "kernel energy {} outside [{inner}, {outer}]",
            k.energy_fraction
        );
        // The radius is the smallest that holds 99.5 % (by the inscribed disk), unless capped.
        if k.radius_px < MAX_KERNEL_RADIUS_PX {
            assert!(inner >= KERNEL_ENERGY_TARGET && k.energy_fraction >= KERNEL_ENERGY_TARGET);
            let smaller = airy_encircled_energy(half - pitch, wavelength, n);
            assert!(smaller < KERNEL_ENERGY_TARGET, "radius {} is not minimal", k.radius_px);
        }
        // At least three dark rings (x = 10.17) fit inside the kernel.
        assert!(half >= 10.1735 / PI * wavelength * 1e-3 * n || k.radius_px == MAX_KERNEL_RADIUS_PX);
    }

    // Each tap is the PSF integrated over its pixel: against a brute-force 800 x 800 midpoint
    // sum of airy_intensity over the pixel, divided by the PSF's total 4 (lambda N)^2 / pi.
    let (wavelength, n, pitch) = (550.0, 2.8, 5.0);
    let lambda_n = wavelength * 1e-3 * n;
    let k = airy_kernel(wavelength, n, pitch);
    for (dx, dy) in [(0isize, 0isize), (1, 0), (3, -2), (0, 7)] {
        let m = 800;
        let h = pitch / m as f64;
        let mut sum = 0.0;
        for j in 0..m {
            let y = (dy as f64 - 0.5) * pitch + (j as f64 + 0.5) * h;
            for i in 0..m {
                let x = (dx as f64 - 0.5) * pitch + (i as f64 + 0.5) * h;
                sum += airy_intensity(x.hypot(y), wavelength, n);
            }
        }
        let want = sum * h * h / (4.0 * lambda_n * lambda_n / PI);
        let got = k.tap(dx, dy) as f64 * k.energy_fraction;
        eprintln!("tap ({dx}, {dy}): {got:.7e} vs brute force {want:.7e}");
        assert!(((got - want) / want).abs() < 2e-5, "tap ({dx}, {dy}): {got} vs {want}");
    }

    // Finely sampled (pitch lambda N / 8): 83.8 % of the energy inside the first dark ring.
    let (wavelength, n) = (550.0, 8.0);
    let lambda_n = wavelength * 1e-3 * n;
    let k = airy_kernel(wavelength, n, lambda_n / 8.0);
    assert_eq!(k.radius_px, MAX_KERNEL_RADIUS_PX, "capped at 8 lambda N");
    // Rayleigh: 1 - J0(3.8317)^2 = 0.83778.
    let rayleigh = airy_encircled_energy(J1_ZERO_1 / PI * lambda_n, wavelength, n);
    assert!((rayleigh - 0.837_785).abs() < 1e-6);
    let first_ring = energy_within(&k, 8.0 * J1_ZERO_1 / PI) * k.energy_fraction;
    eprintln!(
        "pitch lambda N / 8: kernel holds {:.4}, first dark ring {first_ring:.5} (Rayleigh {rayleigh:.5})",
        k.energy_fraction
    );
    assert!(
        ((first_ring - 0.838) / 0.838).abs() < 5e-3,
        "{first_ring} of the energy inside the first dark ring"
    );
    assert!(
        (first_ring - rayleigh).abs() < 2e-3,
        "{first_ring} vs Rayleigh {rayleigh}"
    );
    // And the whole encircled-energy curve, at 1, 2, 3 and 5 lambda N.
    for r in [1.0, 2.0, 3.0, 5.0] {
        let got = energy_within(&k, 8.0 * r) * k.energy_fraction;
        let want = airy_encircled_energy(r * lambda_n, wavelength, n);
        assert!((got - want).abs() < 5e-3, "E({r} lambda N) = {got}, Rayleigh {want}");
    }
    // The renormalised kernel keeps the shape: the fraction of its own taps inside the ring.
    let own = energy_within(&k, 8.0 * J1_ZERO_1 / PI);
    assert!((own - rayleigh / k.energy_fraction).abs() < 2e-3);
}

/// Radially averaged profile of `img` about `(cx, cy)` in bins of `bin` pixels: (mean radius,
/// mean value) per bin.
fn radial_profile(img: &[f32], w: usize, h: usize, cx: f64, cy: f64, bin: f64, max_r: f64) -> Vec<(f64, f64)> {
    let nb = (max_r / bin).ceil() as usize;
    let mut acc = vec![(0.0f64, 0.0f64, 0usize); nb];
    for y in 0..h {
        for x in 0..w {
            let r = (x as f64 - cx).hypot(y as f64 - cy);
            let b = (r / bin) as usize;
            if b < nb {
                acc[b].0 += r;
                acc[b].1 += img[y * w + x] as f64;
                acc[b].2 += 1;
            }
        }
    }
    acc.into_iter()
        .filter(|a| a.2 > 0)
        .map(|(r, v, c)| (r / c as f64, v / c as f64))
        .collect()
}

/// Radius of the first minimum of a radial profile beyond `r_from`, refined by the vertex of the
/// parabola through the lowest bin and its neighbours.
fn first_minimum(profile: &[(f64, f64)], r_from: f64) -> f64 {
    let i = (1..profile.len() - 1)
        .find(|&i| profile[i].0 > r_from && profile[i].1 <= profile[i - 1].1 && profile[i].1 <= profile[i + 1].1)
        .expect("a minimum");
    let ((x0, y0), (x1, y1), (x2, y2)) = (profile[i - 1], profile[i], profile[i + 1]);
    let num = (x1 - x0).powi(2) * (y1 - y2) - (x1 - x2).powi(2) * (y1 - y0);
    let den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0);
    x1 - 0.5 * num / den
}

/// A `size x size` image, zero but for `1` at the centre pixel.
fn point_source(size: usize) -> Vec<f32> {
    let mut img = vec![0.0f32; size * size];
    img[(size / 2) * size + size / 2] = 1.0;
    img
}

#[test]
fn point_source_shows_the_first_dark_ring_and_keeps_its_flux() {
    // 0.5 um pixels, f/8, 550 nm: lambda N = 8.8 px, the first dark ring at 10.74 px.
    let (wavelength, n, pitch) = (550.0, 8.0, 0.5);
    let size = 257;
    let img = point_source(size);
    let k = airy_kernel(wavelength, n, pitch);
    let out = convolve(&img, size, size, &k);
    let flux: f64 = out.iter().map(|&v| v as f64).sum();
    assert!((flux - 1.0).abs() < 1e-5, "flux {flux}");
    // The response to a point is the kernel itself, centred.
    let c = (size / 2) as isize;
    let r = k.radius_px as isize;
    for (dy, dx) in [(0, 0), (0, 5), (-7, 3), (r, -r), (-r, 0)] {
        let v = out[((c + dy) * size as isize + c + dx) as usize];
        assert!(
            (v - k.tap(dx, dy)).abs() < 1e-7,
            "({dx}, {dy}): {v} vs tap {}",
            k.tap(dx, dy)
        );
    }
    let profile = radial_profile(&out, size, size, c as f64, c as f64, 0.5, 60.0);
    let lambda_n_px = wavelength * 1e-3 * n / pitch;
    let r_min = first_minimum(&profile, 0.5 * lambda_n_px);
    eprintln!(
        "point source: flux {flux:.9}, first minimum {r_min:.3} px = {:.4} lambda N",
        r_min / lambda_n_px
    );
    let expected = 1.22 * lambda_n_px;
    assert!(
        ((r_min - expected) / expected).abs() < 0.05,
        "first minimum at {r_min} px, expected {expected}"
    );
    // In fact much closer than the 5 %.
    assert!(
        ((r_min - J1_ZERO_1 / PI * lambda_n_px) / expected).abs() < 0.01,
        "{r_min} px"
    );
}

#[test]
fn blur_grows_linearly_with_f_number_and_wavelength() {
    let pitch = 0.25;
    let size = 257;
    let c = (size / 2) as f64;
    let ring = |wavelength: f64, n: f64| {
        let k = airy_kernel(wavelength, n, pitch);
        let out = convolve(&point_source(size), size, size, &k);
        let lambda_n_px = wavelength * 1e-3 * n / pitch;
        first_minimum(&radial_profile(&out, size, size, c, c, 0.5, 64.0), 0.5 * lambda_n_px)
    };
    let (f8, f16) = (ring(550.0, 8.0), ring(550.0, 16.0));
    eprintln!("first minimum: f/8 {f8:.3} px, f/16 {f16:.3} px, ratio {:.4}", f16 / f8);
    assert!((f16 / f8 - 2.0).abs() < 0.1, "f/16 over f/8: {}", f16 / f8);

    // A white point through diffract_rgb: red blurs more than blue by 610 / 465.
    let mut img = vec![Vec3::ZERO; size * size];
    img[(size / 2) * size + size / 2] = Vec3::ONE;
    let out = diffract_rgb(&img, size, size, 8.0, pitch);
    let channel = |ch: usize, wavelength: f64| {
        let plane: Vec<f32> = out.iter().map(|v| v[ch]).collect();
        let flux: f64 = plane.iter().map(|&v| v as f64).sum();
        assert!((flux - 1.0).abs() < 1e-5, "channel {ch} flux {flux}");
        let lambda_n_px = wavelength * 1e-3 * 8.0 / pitch;
        first_minimum(&radial_profile(&plane, size, size, c, c, 0.5, 64.0), 0.5 * lambda_n_px)
    };
    let (r, g, b) = (
        channel(0, WAVELENGTH_R_NM),
        channel(1, WAVELENGTH_G_NM),
        channel(2, WAVELENGTH_B_NM),
    );
    eprintln!(
        "first minimum R {r:.3} G {g:.3} B {b:.3} px; R / B {:.4} (610 / 465 = {:.4})",
        r / b,
        610.0 / 465.0
    );
    assert!(
        ((r / b) / (610.0 / 465.0) - 1.0).abs() < 0.05,
        "red / blue ring radius {}",
        r / b
    );
    assert!(b < g && g < r, "{b} < {g} < {r}");
    assert!(((g - f8) / f8).abs() < 1e-3, "green is 550 nm");
    assert!(((r - 1.21967 * 610e-3 * 8.0 / pitch) / r).abs() < 0.02);
}

/// Clamp-to-edge convolution by definition, in f64.
fn reference_convolution(plane: &[f32], w: usize, h: usize, kernel: &PsfKernel) -> Vec<f64> {
    let r = kernel.radius_px as isize;
    let clamp = |i: isize, n: usize| i.clamp(0, n as isize - 1) as usize;
    let mut out = vec![0.0; w * h];
    for y in 0..h as isize {
        for x in 0..w as isize {
            let mut s = 0.0;
            for dy in -r..=r {
                for dx in -r..=r {
                    s += kernel.tap(dx, dy) as f64 * plane[clamp(y - dy, h) * w + clamp(x - dx, w)] as f64;
                }
            }
            out[y as usize * w + x as usize] = s;
        }
    }
    out
}

#[test]
fn convolution_keeps_constants_and_matches_the_definition() {
    let (w, h) = (203, 151);
    // A constant stays constant with clamped borders, for a small (direct) and a large (FFT)
    // kernel and the degenerate single tap.
    let constant = vec![0.37f32; w * h];
    // Radii 3 (direct), 12 and 64 (FFT) and 0.
    for (wavelength, n, pitch) in [
        (465.0, 1.4, 8.0),
        (550.0, 2.8, 5.0),
        (610.0, 16.0, 5.0),
        (465.0, 1.4, 500.0),
    ] {
        let k = airy_kernel(wavelength, n, pitch);
        let out = convolve(&constant, w, h, &k);
        let worst = max_abs_diff(&out, &constant);
        assert!(worst < 1e-6, "radius {}: constant off by {worst}", k.radius_px);
    }
    // An asymmetric, unnormalised kernel on a ramp-and-noise image: direct (radius 3) and FFT
    // (radius 20) agree with the definition, orientation and clamped borders included.
    let mut s = 12345u64;
    let plane: Vec<f32> = (0..w * h)
        .map(|i| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            (i % w) as f32 * 0.01 + (s >> 41) as f32 / (1u64 << 23) as f32
        })
        .collect();
    for r in [3usize, 20] {
        let side = 2 * r + 1;
        let taps = (0..side * side)
            .map(|i| ((i * 7919) % 101) as f32 / 101.0 / (side * side) as f32)
            .collect();
        let k = PsfKernel {
            radius_px: r,
            taps,
            energy_fraction: 1.0,
        };
        let want = reference_convolution(&plane, w, h, &k);
        let got = convolve(&plane, w, h, &k);
        let worst = max_rel_err(&got, &want, 1.0);
        assert!(worst < 1e-6, "radius {r}: relative error {worst}");
    }
}

#[test]
fn sub_pixel_airy_disk_is_a_single_tap() {
    // f/1.4 blue on 500 um pixels: the Airy pattern's 99.5 % radius (26 um) is inside the pixel.
    let k = airy_kernel(465.0, 1.4, 500.0);
    assert_eq!((k.radius_px, k.taps.clone()), (0, vec![1.0]));
    assert!(k.energy_fraction >= KERNEL_ENERGY_TARGET);
    let img: Vec<Vec3> = (0..12).map(|i| Vec3::new(i as f32, 2.0 * i as f32, 0.5)).collect();
    assert_eq!(diffract_rgb(&img, 4, 3, 1.4, 500.0), img);
    // One pitch finer and there are neighbours again: the tail is never truncated silently.
    let k = airy_kernel(465.0, 1.4, 20.0);
    assert!(k.radius_px >= 1 && k.tap(0, 0) > 0.9 && k.energy_fraction >= KERNEL_ENERGY_TARGET);
}

#[test]
fn timing_640x480_at_f16_with_5um_pixels() {
    let (w, h) = (640, 480);
    let t = Instant::now();
    let k = airy_kernel(WAVELENGTH_G_NM, 16.0, 5.0);
    let t_kernel = t.elapsed();
    let plane: Vec<f32> = (0..w * h).map(|i| ((i * 31) % 97) as f32).collect();
    let t = Instant::now();
    let out = convolve(&plane, w, h, &k);
    let t_conv = t.elapsed();
    let img: Vec<Vec3> = plane.iter().map(|&v| Vec3::splat(v)).collect();
    let t = Instant::now();
    let rgb = diffract_rgb(&img, w, h, 16.0, 5.0);
    let t_rgb = t.elapsed();
    eprintln!(
        "640x480, f/16, 5 um, 550 nm: kernel radius {} px ({}x{} taps, {:.2} % of the energy) built in {:.1} ms; \
         convolve {:.1} ms; diffract_rgb (3 kernels) {:.1} ms; {} threads",
        k.radius_px,
        k.side(),
        k.side(),
        100.0 * k.energy_fraction,
        t_kernel.as_secs_f64() * 1e3,
        t_conv.as_secs_f64() * 1e3,
        t_rgb.as_secs_f64() * 1e3,
        rayon::current_num_threads()
    );
    assert_eq!(out.len(), w * h);
    assert_eq!(rgb.len(), w * h);
    let flux = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>();
    // Clamped borders roughly keep the flux of an image that is statistically uniform.
    assert!((flux(&out) / flux(&plane) - 1.0).abs() < 1e-2);
}
