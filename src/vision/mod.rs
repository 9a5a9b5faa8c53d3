//! Classical vision algorithms, one file per algorithm (imageproc's layout): each takes a
//! [`gray::GrayImage`] (f32 grey levels in `[0, 1]`, pixel centres at integer coordinates,
//! top-left pixel at `(0, 0)`) and an options struct with the usual defaults, and names the
//! paper or standard it follows.

pub mod blob;
pub mod canny;
pub mod corner_subpix;
pub mod dense_lk;
pub mod detect;
pub mod distance_transform;
pub mod filter;
pub mod fit;
pub mod flow_field;
pub mod ghough;
pub mod good_features;
pub mod gray;
pub mod harris;
pub mod hog;
pub mod horn_schunck;
pub mod hough;
pub mod keypoint;
pub mod klt;
pub mod klt_appearance;
pub mod lucas_kanade;
pub mod matching;
pub mod median;
pub mod pyramid;
pub mod pyramidal_lk;
pub mod ransac;
pub mod rgb;
pub mod scale_space;
pub mod sharpen;
pub mod sift;
pub mod sift_descriptor;
pub mod template;
