//! Derived ground truth: what the truth pass's per-pixel channels and the scene's meshes
//! give beyond them: mesh corners and sharp edges ([`features`]) projected as keypoints and
//! visible line segments ([`lines`]), boundary maps for edge detectors ([`edges`]), plane
//! homographies between frames ([`homography`]), and per-object labels ([`labels`]).

pub mod edges;
pub mod features;
pub mod homography;
pub mod labels;
pub mod lines;
pub mod rle;
pub mod tracks;
pub mod tracks_npz;
