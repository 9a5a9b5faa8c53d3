use super::*;
use crate::vision::detect::detector::tests::{target_image, template_model};
use crate::vision::detect::detector::{DetectOptions, detect};

fn trained_looking_model() -> DetectorModel {
    let mut m = template_model();
    let c = &mut m.categories[0];
    c.bias = -0.123_456_7;
    c.platt = PlattScaling {
        a: -2.345_678_901_234_5,
        b: 0.987_654_321,
    };
    c.facts.positives = 17;
    c.facts.c_scores = vec![(0.01, 0.5), (0.1, 0.75)];
    m.pyramid.scale_step = 2f64.powf(0.1);
    m
}

/// `model` written to a temporary file and read back.
fn saved_and_loaded(model: &DetectorModel) -> DetectorModel {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    save_model(model, &path).unwrap();
    load_model(&path).unwrap()
}

#[test]
fn save_then_load_gives_the_same_model_and_the_same_detections() {
    let model = trained_looking_model();
    let back = saved_and_loaded(&model);
    // Bit-exact: f32 tensors are raw bytes, f64 metadata numbers go through shortest
    // round-trip decimal (serde_json's ryu).
    assert_eq!(back, model);
    let img = target_image(160, 120, &[(40.0, 40.0, 40.0)], 3);
    let opts = DetectOptions::default();
    assert_eq!(detect(&back, &img, &opts), detect(&model, &img, &opts));
}

#[test]
fn tensors_have_the_documented_names_shapes_and_types() {
    let bytes = model_bytes(&trained_looking_model()).unwrap();
    let st = SafeTensors::deserialize(&bytes).unwrap();
    let root = st.tensor("target.root").unwrap();
    assert_eq!((root.dtype(), root.shape()), (Dtype::F32, &[6usize, 6, 36][..]));
    assert_eq!(st.tensor("target.bias").unwrap().shape(), &[1]);
    let platt = st.tensor("target.platt").unwrap();
    assert_eq!((platt.dtype(), platt.shape()), (Dtype::F64, &[2usize][..]));
}

#[test]
fn load_errors_name_the_file_and_the_problem() {
    let path = Path::new("broken.safetensors");
    let err = parse_model(path, b"not a model at all").unwrap_err().to_string();
    assert!(err.starts_with("broken.safetensors: not a safetensors file"), "{err}");
    // Drop the root tensor but keep the metadata.
    let bytes = model_bytes(&trained_looking_model()).unwrap();
    let (_, header) = SafeTensors::read_metadata(&bytes).unwrap();
    let st = SafeTensors::deserialize(&bytes).unwrap();
    let kept: Vec<(String, TensorView)> = st.tensors().into_iter().filter(|(n, _)| n != "target.root").collect();
    let without = safetensors::serialize(kept, header.metadata().clone()).unwrap();
    let err = parse_model(path, &without).unwrap_err().to_string();
    assert_eq!(err, "broken.safetensors: no tensor `target.root`");
    // A safetensors file of something else.
    let other = safetensors::serialize(Vec::<(String, TensorView)>::new(), None).unwrap();
    let err = parse_model(path, &other).unwrap_err().to_string();
    assert!(err.contains("metadata `format`"), "{err}");
    assert!(matches!(parse_model(path, &other), Err(Error::Format { .. })));
}

/// The template model's category with two parts initialised from its root filter (FGMR
/// section 5.2) and a trained-looking bias, calibration and deformation.
pub(crate) fn dpm_parts(root: &DetectorModel) -> Vec<PartModel> {
    use crate::vision::detect::latent::root_part_model;
    use crate::vision::detect::parts::{PartInitOptions, init_parts};
    let cat = &root.categories[0];
    let mut m = root_part_model(cat);
    m.parts = init_parts(
        &cat.root,
        &PartInitOptions {
            parts: Some(2),
            ..Default::default()
        },
    );
    m.parts[1].deformation = Deformation {
        dx: 0.013,
        dx2: 0.071,
        dy: -0.02,
        dy2: 0.33,
    };
    m.parts[0].anchor[0] += 1;
    m.root.weights[5] += 0.25;
    m.bias = -0.777;
    m.platt = PlattScaling { a: -1.5, b: 0.25 };
    vec![m]
}

#[test]
fn dpm_file_round_trips_bit_exactly_and_keeps_the_root_model() {
    let root = trained_looking_model();
    let parts = dpm_parts(&root);
    assert_eq!(parts[0].parts.len(), 2);
    let bytes = dpm_bytes(&root, &parts).unwrap();
    let path = Path::new("dpm.safetensors");
    assert_eq!(file_kind(path, &bytes).unwrap(), KIND_DPM);
    assert_eq!(file_kind(path, &model_bytes(&root).unwrap()).unwrap(), KIND_HOG_SVM);
    // The root-only reader sees the root detector unchanged.
    assert_eq!(parse_model(path, &bytes).unwrap(), root);
    // f32/i32 tensors are raw bytes and the f64 Platt pair too: bit-exact.
    assert_eq!(parse_parts(path, &bytes, &root.hog).unwrap(), parts);
    let st = SafeTensors::deserialize(&bytes).unwrap();
    let f = st.tensor("target.part1.filter").unwrap();
    assert_eq!((f.dtype(), f.shape()[2]), (Dtype::F32, 36));
    let a = st.tensor("target.part0.anchor").unwrap();
    assert_eq!((a.dtype(), a.shape()), (Dtype::I32, &[2usize][..]));
    assert_eq!(st.tensor("target.part1.deformation").unwrap().shape(), &[4]);
    assert_eq!(st.tensor("target.parts.root").unwrap().shape(), &[6, 6, 36]);
    // A hog-svm file has no part models.
    let err = parse_parts(path, &model_bytes(&root).unwrap(), &root.hog).unwrap_err();
    assert!(matches!(err, Error::Format { .. }), "{err}");
}

/// `bytes` with tensor `name` dropped (`None`) or replaced.
fn with_tensor(bytes: &[u8], name: &str, replacement: Option<(Dtype, Vec<usize>, Vec<u8>)>) -> Vec<u8> {
    let (_, header) = SafeTensors::read_metadata(bytes).unwrap();
    let st = SafeTensors::deserialize(bytes).unwrap();
    let mut kept: Vec<(String, TensorView)> = st.tensors().into_iter().filter(|(n, _)| n != name).collect();
    if let Some((dtype, shape, data)) = &replacement {
        kept.push((name.to_string(), TensorView::new(*dtype, shape.clone(), data).unwrap()));
    }
    safetensors::serialize(kept, header.metadata().clone()).unwrap()
}

#[test]
fn missing_or_corrupted_part_tensors_are_located_format_errors() {
    let root = trained_looking_model();
    let bytes = dpm_bytes(&root, &dpm_parts(&root)).unwrap();
    let path = Path::new("dpm.safetensors");
    let err = |b: &[u8]| {
        let e = parse_parts(path, b, &root.hog).unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "{e}");
        e.to_string()
    };
    let missing = with_tensor(&bytes, "target.part1.filter", None);
    assert_eq!(err(&missing), "dpm.safetensors: no tensor `target.part1.filter`");
    let wrong_dims = with_tensor(
        &bytes,
        "target.part0.filter",
        Some((Dtype::F32, vec![2, 2, 35], vec![0; 2 * 2 * 35 * 4])),
    );
    assert!(err(&wrong_dims).contains("`target.part0.filter` has shape [2, 2, 35]"));
    let wrong_type = with_tensor(&bytes, "target.part0.anchor", Some((Dtype::F32, vec![2], vec![0; 8])));
    assert!(err(&wrong_type).contains("tensor `target.part0.anchor` is F32 [2], expected I32 [2]"));
    // A concave spring (dx2 = -1) would break the distance transform.
    let concave = [0.0f32, -1.0, 0.0, 0.1].iter().flat_map(|v| v.to_le_bytes()).collect();
    let concave = with_tensor(&bytes, "target.part1.deformation", Some((Dtype::F32, vec![4], concave)));
    assert!(err(&concave).contains("`target.part1.deformation`"));
    let no_root = with_tensor(&bytes, "target.parts.root", None);
    assert_eq!(err(&no_root), "dpm.safetensors: no tensor `target.parts.root`");
}

#[test]
fn components_and_box_regressors_round_trip() {
    use crate::learn::ridge::RidgeRegression;
    use crate::vision::detect::box_regressor::BoxRegressor;
    let mut model = trained_looking_model();
    let mut second = model.categories[0].clone();
    second.component = 1;
    second.bias = 0.25;
    let n = second.root.weights.len();
    second.regressor = Some(BoxRegressor {
        ridge: RidgeRegression {
            dims: n,
            outputs: 4,
            weights: (0..4 * n).map(|i| (i as f32 * 0.37).sin() * 1e-3).collect(),
            bias: vec![0.01, -0.02, 0.03, -0.04],
        },
    });
    second.facts.aspect_range = [Some(1.25), None];
    model.categories[0].facts.aspect_range = [None, Some(1.25)];
    model.categories.push(second);
    let bytes = model_bytes(&model).unwrap();
    let st = SafeTensors::deserialize(&bytes).unwrap();
    // Component 0 keeps the category's name; component 1 is `<c>.component1`.
    assert!(st.tensor("target.root").is_ok() && st.tensor("target.component1.root").is_ok());
    let reg = st.tensor("target.component1.box_regression").unwrap();
    assert_eq!((reg.dtype(), reg.shape()), (Dtype::F32, &[4usize, n][..]));
    assert!(st.tensor("target.box_regression").is_err(), "no regressor, no tensor");
    let back = saved_and_loaded(&model);
    assert_eq!(back, model);
    // Both components report one category; their detections share its NMS.
    let img = target_image(160, 120, &[(40.0, 40.0, 40.0)], 3);
    let dets = detect(&back, &img, &DetectOptions::default());
    assert!(dets.iter().all(|d| d.category == "target"));
    assert_eq!(dets, detect(&model, &img, &DetectOptions::default()));
}
