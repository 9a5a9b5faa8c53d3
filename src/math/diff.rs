//! The largest element-wise difference between two equal-length buffers, the L-infinity
//! norm of `a - b` (OpenCV's `cv::norm(a, b, NORM_INF)`, which likewise asserts that both
//! inputs have the same size). Tests compare images, kernels and matrices with it.
//!
//! A NaN difference is kept (the result is NaN), so `max_abs_diff(a, b) < tol` fails on it
//! just as an element-by-element `(x - y).abs() < tol` check would.

/// `max_i |a[i] - b[i]|` for f32 buffers; 0 for empty ones, NaN if any difference is NaN.
/// Panics if the lengths differ (a programming error).
pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len(), "max_abs_diff: buffers of different lengths");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, nan_max_f32)
}

/// `max_i |a[i] - b[i]|` for f64 buffers, as [`max_abs_diff`].
pub fn max_abs_diff_f64(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "max_abs_diff_f64: buffers of different lengths");
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, nan_max_f64)
}

fn nan_max_f32(m: f32, d: f32) -> f32 {
    if d > m || d.is_nan() { d } else { m }
}

fn nan_max_f64(m: f64, d: f64) -> f64 {
    if d > m || d.is_nan() { d } else { m }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn largest_difference_either_sign_and_nan_kept() {
        assert_eq!(max_abs_diff(&[], &[]), 0.0);
        assert_eq!(max_abs_diff(&[1.0, -2.0, 3.0], &[1.5, 1.0, 3.0]), 3.0);
        assert!(max_abs_diff(&[f32::NAN, 0.0], &[0.0, 5.0]).is_nan());
        assert!(max_abs_diff(&[0.0, f32::NAN], &[5.0, 0.0]).is_nan());
        assert_eq!(max_abs_diff_f64(&[0.25, 4.0], &[0.0, 4.0]), 0.25);
        assert!(max_abs_diff_f64(&[f64::NAN], &[0.0]).is_nan());
    }

    #[test]
    #[should_panic(expected = "different lengths")]
    fn different_lengths_panic() {
        max_abs_diff(&[1.0], &[1.0, 2.0]);
    }
}
