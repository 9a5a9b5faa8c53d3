//! Learning on feature vectors (rows of `f32`), independent of images: the linear SVM of the
//! window detectors ([`svm`], dual coordinate descent as liblinear does) and the calibration
//! of its scores into probabilities ([`platt`]), and ridge regression ([`ridge`], the
//! detectors' box regression).

pub mod platt;
pub mod ridge;
pub mod svm;

pub use platt::PlattScaling;
pub use svm::{DEFAULT_C_GRID, LinearSvm, SelectedC, SvmLoss, SvmOptions, SvmReport, SvmSolution, select_c};
