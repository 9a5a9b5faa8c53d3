//! The metrics' error type: the ways the inputs of a metric can disagree with each other (map
//! sizes, threshold lists, mask lengths). Displayed messages are the ones the metrics have
//! always reported, so a caller that prints them prints the same text.

/// Why a metric could not be computed from its inputs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// `width * height` overflows (or reaches `u32::MAX`, the pixel index type).
    #[error("image size {width}x{height} is too large")]
    ImageTooLarge {
        /// Image width, pixels.
        width: usize,
        /// Image height, pixels.
        height: usize,
    },
    /// The edge map or the truth map does not have `width * height` pixels.
    #[error("edge map has {map} and truth {truth} pixels, expected {width}x{height} = {expected}")]
    MapSize {
        /// Pixels in the edge map.
        map: usize,
        /// Pixels in the truth map.
        truth: usize,
        /// Image width, pixels.
        width: usize,
        /// Image height, pixels.
        height: usize,
        /// `width * height`.
        expected: usize,
    },
    /// A cause mask does not have `width * height` pixels.
    #[error("cause mask '{name}' has {len} pixels, expected {expected}")]
    CauseMaskSize {
        /// The cause's name.
        name: String,
        /// Pixels in its mask.
        len: usize,
        /// `width * height`.
        expected: usize,
    },
    /// A threshold list is empty, not finite or not strictly increasing.
    #[error("thresholds must be finite and increasing, got {0:?}")]
    Thresholds(Vec<f64>),
    /// The matching radius (from `max_dist_frac` and the image diagonal) is negative or not
    /// finite, px.
    #[error("matching radius {0} px is not valid")]
    Radius(f64),
    /// A per-image edge evaluation has a different number of thresholds or causes than the
    /// first one of the dataset (its index).
    #[error("edge evaluation {0} has a different shape than the first")]
    EdgeShape(usize),
    /// Estimated and true inlier masks differ in length.
    #[error("inlier masks differ in length: {estimated} estimated, {truth} true")]
    MaskLength {
        /// Length of the estimated mask.
        estimated: usize,
        /// Length of the true mask.
        truth: usize,
    },
}
