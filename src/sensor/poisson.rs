//! Exact Poisson variates for shot and dark noise: inversion (sequential search of the CDF,
//! one uniform) below a mean of [`POISSON_INVERSION_MAX_MEAN`] and Hörmann's transformed
//! rejection with squeeze PTRS ("The transformed rejection method for generating Poisson
//! random variables", Insurance: Mathematics and Economics 12, 1993), exact and valid for
//! means >= 10, above. Uniforms come from the crate's one stream ([`RandomStream`]).

use crate::random::RandomStream;

/// Means below this are sampled by inversion, at and above it by PTRS.
pub const POISSON_INVERSION_MAX_MEAN: f64 = 10.0;

/// A Poisson variate of mean `mean` (an integer, as `f64`); 0 for a mean <= 0 or NaN, and
/// the mean itself when it is infinite.
pub fn poisson(rng: &mut RandomStream, mean: f64) -> f64 {
    if mean.is_nan() || mean <= 0.0 {
        0.0
    } else if !mean.is_finite() {
        mean
    } else if mean < POISSON_INVERSION_MAX_MEAN {
        poisson_inversion(rng, mean)
    } else {
        poisson_ptrs(rng, mean)
    }
}

/// Inversion by sequential search: the smallest k with `F(k) >= u`.
fn poisson_inversion(rng: &mut RandomStream, mean: f64) -> f64 {
    let u = rng.next_f64();
    let mut k = 0u32;
    let mut p = (-mean).exp();
    let mut cdf = p;
    while u > cdf {
        k += 1;
        p *= mean / k as f64;
        if p == 0.0 {
            break; // the rounding of the CDF sum left u above it: the far tail, prob < 1e-15
        }
        cdf += p;
    }
    k as f64
}

/// Hörmann's PTRS (transformed rejection with squeeze), for `mean >= 10`.
fn poisson_ptrs(rng: &mut RandomStream, mean: f64) -> f64 {
    let slam = mean.sqrt();
    let loglam = mean.ln();
    let b = 0.931 + 2.53 * slam;
    let a = -0.059 + 0.02483 * b;
    let inv_alpha = 1.1239 + 1.1328 / (b - 3.4);
    let v_r = 0.9277 - 3.6224 / (b - 2.0);
    loop {
        let u = rng.next_f64() - 0.5;
        let v = rng.next_f64();
        let us = 0.5 - u.abs();
        let k = ((2.0 * a / us + b) * u + mean + 0.43).floor();
        if us >= 0.07 && v <= v_r {
            return k;
        }
        if k < 0.0 || (us < 0.013 && v > us) {
            continue;
        }
        if v.ln() + inv_alpha.ln() - (a / (us * us) + b).ln() <= -mean + k * loglam - ln_factorial(k) {
            return k;
        }
    }
}

/// `ln k!` for a non-negative integer `k` (as `f64`): exact summation below 10, Stirling's
/// series for `ln Gamma(k + 1)` to the `x^-7` term above (error < 1e-12).
fn ln_factorial(k: f64) -> f64 {
    if k < 10.0 {
        (2..=k as u32).map(|i| (i as f64).ln()).sum()
    } else {
        let x = k + 1.0;
        let x2 = x * x;
        (x - 0.5) * x.ln() - x
            + 0.5 * (std::f64::consts::TAU).ln()
            + (1.0 / 12.0 - (1.0 / 360.0 - (1.0 / 1260.0 - 1.0 / (1680.0 * x2)) / x2) / x2) / x
    }
}
