//! Window-based object detection (the course's section 7.4): Dalal-Triggs HOG + linear SVM
//! sliding windows over an image pyramid with non-maximum suppression, and the star-shaped
//! part-based model of Felzenszwalb et al. (PAMI 2010). Boxes are COCO `[x, y, w, h]` with the
//! image's top-left *corner* at (0, 0), so detections are written as COCO results unchanged.

pub mod box_regression;
pub mod box_regressor;
pub mod crops;
pub mod detector;
pub mod filter;
pub mod latent;
pub mod loaded;
pub mod model_io;
pub mod nms;
pub mod parts;
pub mod pyramid;
pub mod train;
pub mod window_descriptor;
pub mod window_model;
