//! A detector read from a camsim model file of either kind ([`super::model_io`]): the
//! Dalal-Triggs root-filter detector (`hog-svm`) or the part-based model of Felzenszwalb et
//! al. (PAMI 2010) on top of it (`dpm`). Detection builds the image's HOG pyramid once with
//! the root detector's settings ([`DetectorModel::pyramid_options`], the settings the part
//! models were trained and calibrated with) and runs [`detect_with`] over the category
//! models of the kind loaded. Boxes are COCO `[x, y, w, h]` in the image's pixels, top-left
//! corner at (0, 0).

use std::path::Path;

use super::detector::{DetectOptions, WindowScorer, detect_with};
use super::model_io::{KIND_DPM, KIND_HOG_SVM, file_kind, parse_model, parse_parts, save_dpm};
use super::nms::Detection;
use super::parts::PartModel;
use super::pyramid::HogPyramid;
use super::window_model::DetectorModel;
use crate::error::{Error, Result};
use crate::vision::rgb::RgbImage32;

/// A detector of either kind, as read from its file.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadedDetector {
    /// A root-filter detector (`kind` = `hog-svm`).
    Root(DetectorModel),
    /// A part-based detector (`kind` = `dpm`): the root detector it was trained from (whose
    /// HOG and pyramid settings detection uses) and one part model per category.
    Parts {
        /// The root detector.
        root: DetectorModel,
        /// The part models, in the root's category order.
        parts: Vec<PartModel>,
    },
}

impl LoadedDetector {
    /// Reads a model file of either kind. Errors: [`Error::Io`] when the file cannot be
    /// read, [`Error::Format`] naming the file and what is wrong with it.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::parse(path, &bytes)
    }

    /// Parses a model file's `bytes`; `path` names the file in errors.
    pub fn parse(path: &Path, bytes: &[u8]) -> Result<Self> {
        let kind = file_kind(path, bytes)?;
        let root = parse_model(path, bytes)?;
        if kind == KIND_DPM {
            let parts = parse_parts(path, bytes, &root.hog)?;
            Ok(Self::Parts { root, parts })
        } else {
            Ok(Self::Root(root))
        }
    }

    /// The file kind: `"hog-svm"` or `"dpm"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Root(_) => KIND_HOG_SVM,
            Self::Parts { .. } => KIND_DPM,
        }
    }

    /// The root detector (both kinds have one).
    pub fn root(&self) -> &DetectorModel {
        match self {
            Self::Root(m) | Self::Parts { root: m, .. } => m,
        }
    }

    /// The category names the detector reports, in model order, each once (a category's
    /// aspect components share its name).
    pub fn categories(&self) -> Vec<&str> {
        let mut names: Vec<&str> = match self {
            Self::Root(m) => m.categories.iter().map(|c| c.name.as_str()).collect(),
            Self::Parts { parts, .. } => parts.iter().map(|p| p.name.as_str()).collect(),
        };
        let mut seen = std::collections::HashSet::new();
        names.retain(|n| seen.insert(*n));
        names
    }

    /// Detections in `image` (module doc): the pyramid once, then every category model of
    /// the kind loaded, NMS per category and the best `opts.max_detections`.
    pub fn detect(&self, image: &RgbImage32, opts: &DetectOptions) -> Vec<Detection> {
        let root = self.root();
        let pyr = HogPyramid::build(image, &root.hog, &root.pyramid_options());
        let scorers: Vec<&dyn WindowScorer> = match self {
            Self::Root(m) => m.categories.iter().map(|c| c as &dyn WindowScorer).collect(),
            Self::Parts { parts, .. } => parts.iter().map(|p| p as &dyn WindowScorer).collect(),
        };
        detect_with(&scorers, &pyr, opts)
    }

    /// Writes the detector to `path` in its kind's layout.
    pub fn save(&self, path: &Path) -> Result<()> {
        match self {
            Self::Root(m) => super::model_io::save_model(m, path),
            Self::Parts { root, parts } => save_dpm(path, root, parts),
        }
    }
}

#[cfg(test)]
#[path = "loaded_tests.rs"]
mod tests;
