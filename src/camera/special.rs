//! Special functions: the Bessel functions of the first kind of orders 0 and 1, and
//! `J1(x) / x` (the Airy amplitude's core), after Numerical Recipes' `bessj0` / `bessj1`
//! (Press et al., "Numerical Recipes in C", 2nd ed., section 6.5, after Hart et al.,
//! "Computer Approximations", 1968): rational approximations for `|x| < 8` and corrected
//! Hankel asymptotic forms beyond, about 1e-8 absolute.

use std::f64::consts::{FRAC_2_PI, FRAC_PI_4};

/// `J1(x) / x` for `|x| < 8`: the rational approximation of Numerical Recipes' `bessj1`
/// (Press et al., "Numerical Recipes in C", 2nd ed., section 6.5, after Hart et al., "Computer
/// Approximations", 1968), absolute error of `J1` below 1e-8 there. Finite at `x = 0` (1/2).
#[inline]
fn j1_over_x_small(x: f64) -> f64 {
    let y = x * x;
    let p = 72362614232.0
        + y * (-7895059235.0 + y * (242396853.1 + y * (-2972611.439 + y * (15704.48260 + y * -30.16036606))));
    let q = 144725228442.0 + y * (2300535178.0 + y * (18583304.74 + y * (99447.43394 + y * (376.9991397 + y))));
    p / q
}

/// `J1(x)` for `x >= 8`: Numerical Recipes' `bessj1` asymptotic form (Hankel's expansion with
/// fitted coefficients), `sqrt(2 / (pi x)) (P cos(x - 3 pi / 4) - (8 / x) Q sin(x - 3 pi / 4))`.
#[inline]
fn j1_large(ax: f64) -> f64 {
    let z = 8.0 / ax;
    let y = z * z;
    let xx = ax - 3.0 * FRAC_PI_4;
    let p = 1.0 + y * (0.183105e-2 + y * (-0.3516396496e-4 + y * (0.2457520174e-5 + y * -0.240337019e-6)));
    let q = 0.04687499995 + y * (-0.2002690873e-3 + y * (0.8449199096e-5 + y * (-0.88228987e-6 + y * 0.105787412e-6)));
    let (s, c) = xx.sin_cos();
    (FRAC_2_PI / ax).sqrt() * (c * p - z * s * q)
}

/// Bessel function of the first kind of order 1, `J1(x)`, to about 1e-8 absolute: Numerical
/// Recipes' `bessj1` (Press et al., "Numerical Recipes in C", 2nd ed., section 6.5), a rational
/// approximation for `|x| < 8` and a corrected Hankel asymptotic form beyond (with the phase
/// constants `3 pi / 4` and `2 / pi` at full `f64` precision). Odd: `J1(-x) = -J1(x)`.
pub fn bessel_j1(x: f64) -> f64 {
    let ax = x.abs();
    if ax < 8.0 {
        x * j1_over_x_small(x)
    } else if x < 0.0 {
        -j1_large(ax)
    } else {
        j1_large(ax)
    }
}

/// Bessel function of the first kind of order 0, `J0(x)`, to about 1e-8 absolute: Numerical
/// Recipes' `bessj0` (Press et al., "Numerical Recipes in C", 2nd ed., section 6.5). Even.
pub fn bessel_j0(x: f64) -> f64 {
    let ax = x.abs();
    if ax < 8.0 {
        let y = x * x;
        let p = 57568490574.0
            + y * (-13362590354.0 + y * (651619640.7 + y * (-11214424.18 + y * (77392.33017 + y * -184.9052456))));
        let q = 57568490411.0 + y * (1029532985.0 + y * (9494680.718 + y * (59272.64853 + y * (267.8532712 + y))));
        p / q
    } else {
        let z = 8.0 / ax;
        let y = z * z;
        let xx = ax - FRAC_PI_4;
        let p = 1.0 + y * (-0.1098628627e-2 + y * (0.2734510407e-4 + y * (-0.2073370639e-5 + y * 0.2093887211e-6)));
        let q = -0.1562499995e-1
            + y * (0.1430488765e-3 + y * (-0.6911147651e-5 + y * (0.7621095161e-6 - y * 0.934935152e-7)));
        let (s, c) = xx.sin_cos();
        (FRAC_2_PI / ax).sqrt() * (c * p - z * s * q)
    }
}

/// `J1(x) / x`, to about 1e-8 absolute: finite at `x = 0` (1/2), even. The Airy amplitude is
/// `2 J1(x) / x` ([`crate::camera::diffraction::airy_intensity`]).
#[inline]
pub fn bessel_j1_over_x(x: f64) -> f64 {
    let ax = x.abs();
    if ax < 8.0 {
        j1_over_x_small(x)
    } else {
        j1_large(ax) / ax
    }
}
