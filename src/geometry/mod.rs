//! Plane (2-D) projective geometry shared by vision, metrics and truth: the one
//! [`Homography`] type (3x3, f64, row-major), the [`Affine2`] map, and the linear-algebra
//! helpers behind the normalised DLT.
//!
//! Conventions (camsim's pixel frame, the crate docs): points are [`glam::DVec2`] in pixels,
//! the top-left pixel's centre is `(0, 0)`, x right, y down. A map between two images `a` and
//! `b` takes pixel coordinates of `a` to pixel coordinates of `b` (`q = H (x, y, 1)^T`, then
//! divide by `q.z`). Everything is f64: homographies are ill-conditioned in f32 at image
//! scales (a keystone entry of `1e-4` against translations of hundreds of pixels).

pub mod affine;
pub mod homography;
pub(crate) mod linalg;

pub use affine::Affine2;
pub use homography::Homography;
