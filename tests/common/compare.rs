//! Comparing numbers, arrays and images in tests: largest absolute difference, relative
//! error, means (of a whole array or of a rectangle of an image) and "these images are
//! equal", whose failure names the first pixel that differs. Images are row-major slices of
//! `width` pixels per row.

use std::fmt::Debug;
use std::ops::Range;

/// Asserts `|a - b| <= tol` (an absolute tolerance).
#[track_caller]
pub fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b} (tolerance {tol})");
}

/// Asserts `|a - b| <= rel |b|` (a tolerance relative to the expected `b`).
#[track_caller]
pub fn rel(a: f64, b: f64, rel: f64) {
    assert!((a - b).abs() <= rel * b.abs(), "{a} vs {b} (relative tolerance {rel})");
}

/// The relative error `|got - want| / |want|`.
pub fn rel_err(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// The largest `|a[i] - b[i]|`, in f64 (0 for empty slices). Panics when the lengths differ.
pub fn max_abs_diff<A: Copy + Into<f64>, B: Copy + Into<f64>>(a: &[A], b: &[B]) -> f64 {
    assert_eq!(a.len(), b.len(), "compared arrays differ in length");
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (x.into() - y.into()).abs())
        .fold(0.0, f64::max)
}

/// The largest `|got[i] - want[i]| / max(|want[i]|, floor)`: the relative error, taken as
/// absolute where the expected value is below `floor` in magnitude. Panics when the lengths
/// differ.
pub fn max_rel_err<A: Copy + Into<f64>, B: Copy + Into<f64>>(got: &[A], want: &[B], floor: f64) -> f64 {
    assert_eq!(got.len(), want.len(), "compared arrays differ in length");
    got.iter()
        .zip(want)
        .map(|(&g, &e)| {
            let (g, e) = (g.into(), e.into());
            (g - e).abs() / e.abs().max(floor)
        })
        .fold(0.0, f64::max)
}

/// The mean of `values` in f64, summed in order (NaN when there are none).
pub fn mean<T: Into<f64>>(values: impl IntoIterator<Item = T>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v.into();
        n += 1;
    }
    sum / n as f64
}

/// The mean of the pixels of `image` (`width` per row) in columns `xs` and rows `ys`.
pub fn mean_over<T: Copy + Into<f64>>(image: &[T], width: usize, xs: Range<usize>, ys: Range<usize>) -> f64 {
    mean(ys.flat_map(|y| xs.clone().map(move |x| image[y * width + x])))
}

/// The index of the first element where `a` and `b` differ, or the shorter length when one
/// is a prefix of the other; `None` when they are equal.
pub fn first_difference<T: PartialEq>(a: &[T], b: &[T]) -> Option<usize> {
    match a.iter().zip(b).position(|(x, y)| x != y) {
        Some(i) => Some(i),
        None if a.len() != b.len() => Some(a.len().min(b.len())),
        None => None,
    }
}

/// Asserts that two images of `width` pixels per row are equal, pixel for pixel; the failure
/// names `what`, the first differing pixel (column, row) and both values.
#[track_caller]
pub fn assert_images_equal<T: PartialEq + Debug>(a: &[T], b: &[T], width: usize, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: the images differ in size");
    if let Some(i) = first_difference(a, b) {
        panic!(
            "{what}: first difference at pixel ({}, {}): {:?} vs {:?}",
            i % width,
            i / width,
            a[i],
            b[i]
        );
    }
}

/// Asserts that two byte strings (file contents) are equal; the failure names `what`, the
/// lengths and the first differing byte offset.
#[track_caller]
pub fn assert_same_bytes(a: &[u8], b: &[u8], what: &str) {
    if let Some(i) = first_difference(a, b) {
        panic!(
            "{what}: first difference at byte {i} (lengths {} and {})",
            a.len(),
            b.len()
        );
    }
}
