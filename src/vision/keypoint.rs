//! The common keypoint type of the point detectors: SIFT ([`super::sift`]) and Harris /
//! Shi-Tomasi ([`super::harris`]) today, KLT and HOG later. It carries what OpenCV's
//! `cv::KeyPoint` carries (position, scale, orientation, response, octave), with camsim's units
//! in the names.
//!
//! Position: pixels of the original image in camsim's frame (the top-left pixel's centre is
//! `(0, 0)`, x right, y down), sub-pixel, f32 (the detectors' precision).

use glam::Vec2;

/// A detected interest point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keypoint {
    /// Position, pixels of the original image (sub-pixel).
    pub position_px: Vec2,
    /// Detection scale, pixels of the original image: SIFT's DoG blur sigma (Lowe's labelling,
    /// the lower sigma of the difference; OpenCV's `KeyPoint::size` is `2 sigma_px`), the
    /// integration (window) sigma for Harris.
    pub sigma_px: f32,
    /// Dominant gradient orientation, radians in `(-pi, pi]` from +x towards +y, or `None` for
    /// detectors without one (OpenCV's `angle = -1`).
    pub angle_rad: Option<f32>,
    /// Detector response at the point (SIFT: `|D|` in grey levels on `[0, 1]`; Harris: the
    /// corner score), larger is stronger.
    pub response: f32,
    /// Pyramid octave: -1 for a x2 upsampled image, 0 for the original resolution, `o` for
    /// `2^-o`; 0 for single-scale detectors.
    pub octave: i32,
    /// Layer within the octave (SIFT: the DoG layer `1 ..= S`, whose Gaussian image the
    /// descriptor reads); 0 for single-scale detectors.
    pub layer: usize,
}

impl Keypoint {
    /// A single-scale keypoint without orientation (octave and layer 0).
    pub fn at(position_px: Vec2, sigma_px: f32, response: f32) -> Self {
        Self {
            position_px,
            sigma_px,
            angle_rad: None,
            response,
            octave: 0,
            layer: 0,
        }
    }

    /// The orientation, 0 where the detector gives none (the upright frame).
    pub fn angle_or_upright(&self) -> f32 {
        self.angle_rad.unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_scale_keypoints_are_upright() {
        let k = Keypoint::at(Vec2::new(3.5, 4.0), 1.5, 0.2);
        assert_eq!((k.octave, k.layer, k.angle_rad), (0, 0, None));
        assert_eq!(k.angle_or_upright(), 0.0);
        let oriented = Keypoint {
            angle_rad: Some(1.0),
            ..k
        };
        assert_eq!(oriented.angle_or_upright(), 1.0);
    }
}
