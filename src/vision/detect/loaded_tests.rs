use super::*;
use crate::vision::detect::detector::tests::{target_image, template_model};
use crate::vision::detect::model_io::save_model;
use crate::vision::detect::model_io::tests::dpm_parts;

#[test]
fn a_saved_part_model_loads_and_gives_identical_detections() {
    let root = template_model();
    let parts = dpm_parts(&root);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dpm.safetensors");
    save_dpm(&path, &root, &parts).unwrap();
    let back = LoadedDetector::load(&path).unwrap();
    assert_eq!(back.kind(), "dpm");
    let original = LoadedDetector::Parts { root, parts };
    assert_eq!(back, original);
    // Two 42-pixel targets in a 200x150 image; a very low raw-score threshold so that the
    // comparison covers many placements, not just the best few.
    let img = target_image(200, 150, &[(40.0, 40.0, 42.0), (120.0, 70.0, 42.0)], 5);
    let opts = DetectOptions {
        min_raw_score: -1e9,
        ..Default::default()
    };
    let dets = back.detect(&img, &opts);
    assert!(!dets.is_empty());
    assert_eq!(dets, original.detect(&img, &opts));
}

#[test]
fn a_root_file_loads_as_hog_svm_and_detects_as_before() {
    let model = template_model();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("root.safetensors");
    save_model(&model, &path).unwrap();
    let back = LoadedDetector::load(&path).unwrap();
    assert_eq!(back.kind(), "hog-svm");
    let img = target_image(160, 120, &[(40.0, 40.0, 40.0)], 3);
    let opts = DetectOptions::default();
    assert_eq!(
        back.detect(&img, &opts),
        crate::vision::detect::detector::detect(&model, &img, &opts)
    );
}

#[test]
fn load_errors_are_io_or_format_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none.safetensors");
    assert!(matches!(LoadedDetector::load(&missing), Err(Error::Io { .. })));
    let junk = dir.path().join("junk.safetensors");
    std::fs::write(&junk, b"junk").unwrap();
    let err = LoadedDetector::load(&junk).unwrap_err();
    assert!(matches!(err, Error::Format { .. }));
    assert!(err.to_string().contains("junk.safetensors"), "{err}");
}
