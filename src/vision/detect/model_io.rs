//! A [`DetectorModel`] as a safetensors file (Hugging Face's format: an 8-byte header length,
//! a JSON header, raw little-endian tensors), readable from Python with
//! `safetensors.numpy.load_file`.
//!
//! Tensors, per model `<c>`: the class name for a category's first aspect component,
//! `<class>.component<k>` for its component `k >= 1` ([`model_key`]):
//! - `<c>.root`: f32, shape `(h_blocks, w_blocks, block_dims)`, the root filter in the HOG
//!   map's layout ([`LinearFilter`]);
//! - `<c>.bias`: f32, shape `(1,)`, added to the filter's score;
//! - `<c>.platt`: f64, shape `(2,)`, the sigmoid `(a, b)` of `p = 1 / (1 + exp(a s + b))`;
//! - optional, when training kept a box regressor ([`BoxRegressor`]):
//!   `<c>.box_regression` f32 `(4, h_blocks * w_blocks * block_dims)` and
//!   `<c>.box_regression_bias` f32 `(4,)`, the deltas `(dx, dy, ln dw, ln dh)` from the
//!   window's descriptor.
//!
//! Metadata (the header's `__metadata__` string map; values are JSON): `format` =
//! `camsim-detector`, `version` = `1`, `categories` (class names in model order, one per
//! component), `components` (each model's component index; absent in files written before
//! components existed: all 0), `hog` (the HOG
//! options), `pyramid` (`scale_step`, `upsample`), `windows` (per category `w_cells`,
//! `h_cells`, `context_fraction`) and `training` (per category the [`TrainingFacts`]). A
//! model part-based files extend may add keys; unknown keys are ignored.
//!
//! **Part-based files** (`kind` = `dpm`; root-only files have `kind` = `hog-svm` or, written
//! before the key existed, none) hold the root detector above, which [`load_model`] reads
//! unchanged, plus per category `<c>` the [`PartModel`] latent training produced:
//! - `<c>.parts.root`: f32 `(h_blocks, w_blocks, block_dims)`, the part model's own root filter
//!   (latent training changes it);
//! - `<c>.parts.bias`: f32 `(1,)`; `<c>.parts.platt`: f64 `(2,)` as above;
//! - per part `k` (from 0): `<c>.part<k>.filter` f32 `(h_blocks, w_blocks, block_dims)` at twice
//!   the root's resolution, `<c>.part<k>.anchor` i32 `(2,)` = `[x, y]` part-level blocks, and
//!   `<c>.part<k>.deformation` f32 `(4,)` = `[dx, dx2, dy, dy2]` ([`Deformation`]);
//!
//! and metadata `parts` = a JSON array, one `{category, component, w_cells, h_cells,
//! context_fraction, parts}` per part model in model order (its window, context and part count). Written by
//! [`save_dpm`], read with [`parse_parts`].

use std::collections::HashMap;
use std::path::Path;

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde_json::{Value, json};

use super::box_regressor::BoxRegressor;
use super::filter::LinearFilter;
use super::parts::{Part, PartModel};
use super::pyramid::PyramidOptions;
use super::window_model::{CategoryModel, DetectorModel, TrainingFacts, WindowShape, model_key};
use crate::error::{Error, Result};
use crate::learn::platt::PlattScaling;
use crate::learn::ridge::RidgeRegression;
use crate::vision::distance_transform::Deformation;
use crate::vision::hog::HogOptions;

/// The `format` metadata value.
pub const FORMAT: &str = "camsim-detector";

/// The `kind` metadata value of a root-filter (Dalal-Triggs) file.
pub const KIND_HOG_SVM: &str = "hog-svm";

/// The `kind` metadata value of a part-based (Felzenszwalb et al.) file.
pub const KIND_DPM: &str = "dpm";

/// A tensor to write: name, type, shape, little-endian bytes.
type Buffer = (String, Dtype, Vec<usize>, Vec<u8>);

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn encode_error(m: String) -> Error {
    Error::Encode {
        path: Path::new("detector.safetensors").to_path_buf(),
        message: m,
    }
}

/// The safetensors bytes of `model` (see the module doc), `kind` = `hog-svm`.
pub fn model_bytes(model: &DetectorModel) -> Result<Vec<u8>> {
    let (buffers, meta) = root_tensors(model)?;
    serialize(&buffers, meta)
}

/// The root detector's tensors and metadata (module doc), `kind` = `hog-svm`.
fn root_tensors(model: &DetectorModel) -> Result<(Vec<Buffer>, HashMap<String, String>)> {
    let enc = encode_error;
    let mut buffers: Vec<Buffer> = Vec::new();
    let mut windows = serde_json::Map::new();
    let mut training = serde_json::Map::new();
    for c in &model.categories {
        let f = &c.root;
        let key = c.key();
        buffers.push((
            format!("{key}.root"),
            Dtype::F32,
            vec![f.h_blocks, f.w_blocks, f.dims],
            f32_bytes(&f.weights),
        ));
        buffers.push((format!("{key}.bias"), Dtype::F32, vec![1], f32_bytes(&[c.bias])));
        buffers.push((
            format!("{key}.platt"),
            Dtype::F64,
            vec![2],
            f64_bytes(&[c.platt.a, c.platt.b]),
        ));
        if let Some(r) = &c.regressor {
            buffers.push((
                format!("{key}.box_regression"),
                Dtype::F32,
                vec![r.ridge.outputs, r.ridge.dims],
                f32_bytes(&r.ridge.weights),
            ));
            buffers.push((
                format!("{key}.box_regression_bias"),
                Dtype::F32,
                vec![r.ridge.outputs],
                f32_bytes(&r.ridge.bias),
            ));
        }
        windows.insert(
            key.clone(),
            json!({"w_cells": c.shape.w_cells, "h_cells": c.shape.h_cells, "context_fraction": c.context_fraction}),
        );
        training.insert(key, serde_json::to_value(&c.facts).map_err(|e| enc(e.to_string()))?);
    }
    let h = &model.hog;
    let mut meta = HashMap::new();
    meta.insert("format".to_string(), FORMAT.to_string());
    meta.insert("version".to_string(), "1".to_string());
    let names: Vec<&str> = model.categories.iter().map(|c| c.name.as_str()).collect();
    meta.insert("categories".to_string(), json!(names).to_string());
    let components: Vec<usize> = model.categories.iter().map(|c| c.component).collect();
    meta.insert("components".to_string(), json!(components).to_string());
    meta.insert(
        "hog".to_string(),
        json!({"cell_px": h.cell_px, "block_cells": h.block_cells, "orientations": h.orientations,
               "interpolate": h.interpolate, "l2hys_clip": h.l2hys_clip as f64, "window_px": h.window_px})
        .to_string(),
    );
    meta.insert(
        "pyramid".to_string(),
        json!({"scale_step": model.pyramid.scale_step, "upsample": model.pyramid.upsample}).to_string(),
    );
    meta.insert("windows".to_string(), Value::Object(windows).to_string());
    meta.insert("training".to_string(), Value::Object(training).to_string());
    meta.insert("kind".to_string(), KIND_HOG_SVM.to_string());
    Ok((buffers, meta))
}

fn serialize(buffers: &[Buffer], meta: HashMap<String, String>) -> Result<Vec<u8>> {
    let enc = encode_error;
    let mut views = Vec::with_capacity(buffers.len());
    for (n, dtype, shape, bytes) in buffers {
        views.push((
            n.clone(),
            TensorView::new(*dtype, shape.clone(), bytes).map_err(|e| enc(e.to_string()))?,
        ));
    }
    safetensors::serialize(views, Some(meta)).map_err(|e| enc(e.to_string()))
}

/// Writes `model` to `path` as safetensors.
pub fn save_model(model: &DetectorModel, path: &Path) -> Result<()> {
    write_bytes(path, model_bytes(model))
}

/// Writes `bytes` to `path`, naming `path` in an encoding error.
fn write_bytes(path: &Path, bytes: Result<Vec<u8>>) -> Result<()> {
    let bytes = bytes.map_err(|e| match e {
        Error::Encode { message, .. } => Error::Encode {
            path: path.to_path_buf(),
            message,
        },
        other => other,
    })?;
    std::fs::write(path, bytes).map_err(|e| Error::io(path, e))
}

/// Reads a model written by [`save_model`]. Errors: [`Error::Io`] when the file cannot be
/// read, [`Error::Format`] naming the file and what is wrong (not safetensors, a missing or
/// malformed metadata key or tensor, a shape that disagrees with the options).
pub fn load_model(path: &Path) -> Result<DetectorModel> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_model(path, &bytes)
}

/// Parses safetensors `bytes` as a model; `path` names the file in errors.
pub fn parse_model(path: &Path, bytes: &[u8]) -> Result<DetectorModel> {
    let bad = |m: String| Error::Format {
        path: path.to_path_buf(),
        message: m,
    };
    let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| bad(format!("not a safetensors file: {e}")))?;
    let tensors = SafeTensors::deserialize(bytes).map_err(|e| bad(format!("not a safetensors file: {e}")))?;
    let meta = header.metadata().clone().unwrap_or_default();
    let key = |k: &str| -> Result<Value> {
        let text = meta.get(k).ok_or_else(|| bad(format!("metadata has no `{k}`")))?;
        serde_json::from_str(text).map_err(|e| bad(format!("metadata `{k}` is not JSON: {e}")))
    };
    match meta.get("format") {
        Some(f) if f == FORMAT => {}
        other => return Err(bad(format!("metadata `format` is {other:?}, expected `{FORMAT}`"))),
    }
    let uint = |v: &Value, what: &str| -> Result<usize> {
        v.as_u64()
            .map(|u| u as usize)
            .ok_or_else(|| bad(format!("metadata {what} is not a whole number")))
    };
    let num = |v: &Value, what: &str| -> Result<f64> {
        v.as_f64()
            .ok_or_else(|| bad(format!("metadata {what} is not a number")))
    };
    let hog_v = key("hog")?;
    let hog = HogOptions {
        cell_px: uint(&hog_v["cell_px"], "hog.cell_px")?,
        block_cells: uint(&hog_v["block_cells"], "hog.block_cells")?,
        orientations: uint(&hog_v["orientations"], "hog.orientations")?,
        interpolate: hog_v["interpolate"]
            .as_bool()
            .ok_or_else(|| bad("metadata hog.interpolate is not a boolean".into()))?,
        l2hys_clip: num(&hog_v["l2hys_clip"], "hog.l2hys_clip")? as f32,
        window_px: [
            uint(&hog_v["window_px"][0], "hog.window_px")?,
            uint(&hog_v["window_px"][1], "hog.window_px")?,
        ],
    };
    hog.validate().map_err(|e| bad(format!("metadata hog: {e}")))?;
    let pyr_v = key("pyramid")?;
    let pyramid = PyramidOptions {
        scale_step: num(&pyr_v["scale_step"], "pyramid.scale_step")?,
        upsample: pyr_v["upsample"]
            .as_bool()
            .ok_or_else(|| bad("metadata pyramid.upsample is not a boolean".into()))?,
        ..PyramidOptions::default()
    };
    if !(pyramid.scale_step > 1.0 && pyramid.scale_step.is_finite()) {
        return Err(bad(format!(
            "metadata pyramid.scale_step {} is not > 1",
            pyramid.scale_step
        )));
    }
    let names: Vec<String> =
        serde_json::from_value(key("categories")?).map_err(|e| bad(format!("metadata `categories`: {e}")))?;
    let components: Vec<usize> = match meta.get("components") {
        None => vec![0; names.len()],
        Some(text) => serde_json::from_str(text).map_err(|e| bad(format!("metadata `components`: {e}")))?,
    };
    if components.len() != names.len() {
        return Err(bad(format!(
            "metadata `components` has {} entries for {} categories",
            components.len(),
            names.len()
        )));
    }
    let windows = key("windows")?;
    let training = meta
        .get("training")
        .and_then(|t| serde_json::from_str::<Value>(t).ok())
        .unwrap_or(Value::Null);
    let tensor = |name: &str, dtype: Dtype, shape: &[usize]| -> Result<Vec<u8>> {
        let t = tensors.tensor(name).map_err(|_| bad(format!("no tensor `{name}`")))?;
        if t.dtype() != dtype || t.shape() != shape {
            return Err(bad(format!(
                "tensor `{name}` is {:?} {:?}, expected {dtype:?} {shape:?}",
                t.dtype(),
                t.shape()
            )));
        }
        Ok(t.data().to_vec())
    };
    let f32s = |b: Vec<u8>| -> Vec<f32> {
        b.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    };
    let mut categories = Vec::with_capacity(names.len());
    for (category, component) in names.into_iter().zip(components) {
        let name = model_key(&category, component);
        let w = &windows[&name];
        let shape = WindowShape {
            w_cells: uint(&w["w_cells"], &format!("windows.{name}.w_cells"))?,
            h_cells: uint(&w["h_cells"], &format!("windows.{name}.h_cells"))?,
        };
        let context_fraction = num(&w["context_fraction"], &format!("windows.{name}.context_fraction"))?;
        let [wb, hb] = shape.blocks(hog.block_cells);
        if wb == 0 || hb == 0 {
            return Err(bad(format!("window of `{name}` is smaller than a block")));
        }
        let dims = hog.block_dims();
        let weights = f32s(tensor(&format!("{name}.root"), Dtype::F32, &[hb, wb, dims])?);
        let bias = f32s(tensor(&format!("{name}.bias"), Dtype::F32, &[1])?)[0];
        let p: Vec<f64> = tensor(&format!("{name}.platt"), Dtype::F64, &[2])?
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        let facts: TrainingFacts = serde_json::from_value(training[&name].clone()).unwrap_or_default();
        let regressor = if tensors.tensor(&format!("{name}.box_regression")).is_ok() {
            let n = hb * wb * dims;
            Some(BoxRegressor {
                ridge: RidgeRegression {
                    dims: n,
                    outputs: 4,
                    weights: f32s(tensor(&format!("{name}.box_regression"), Dtype::F32, &[4, n])?),
                    bias: f32s(tensor(&format!("{name}.box_regression_bias"), Dtype::F32, &[4])?),
                },
            })
        } else {
            None
        };
        categories.push(CategoryModel {
            name: category,
            component,
            shape,
            context_fraction,
            root: LinearFilter {
                w_blocks: wb,
                h_blocks: hb,
                dims,
                weights,
            },
            bias,
            platt: PlattScaling { a: p[0], b: p[1] },
            regressor,
            facts,
        });
    }
    Ok(DetectorModel {
        hog,
        pyramid,
        categories,
    })
}

/// The safetensors bytes of a part-based detector (module doc, `kind` = `dpm`): `root`'s
/// tensors and metadata as [`model_bytes`] writes them, plus `parts`' tensors.
pub fn dpm_bytes(root: &DetectorModel, parts: &[PartModel]) -> Result<Vec<u8>> {
    let (mut buffers, mut meta) = root_tensors(root)?;
    let mut index = Vec::with_capacity(parts.len());
    for m in parts {
        let c = &model_key(&m.name, m.component);
        let filter = |name: String, f: &LinearFilter| -> Buffer {
            (
                name,
                Dtype::F32,
                vec![f.h_blocks, f.w_blocks, f.dims],
                f32_bytes(&f.weights),
            )
        };
        buffers.push(filter(format!("{c}.parts.root"), &m.root));
        buffers.push((format!("{c}.parts.bias"), Dtype::F32, vec![1], f32_bytes(&[m.bias])));
        buffers.push((
            format!("{c}.parts.platt"),
            Dtype::F64,
            vec![2],
            f64_bytes(&[m.platt.a, m.platt.b]),
        ));
        for (k, p) in m.parts.iter().enumerate() {
            buffers.push(filter(format!("{c}.part{k}.filter"), &p.filter));
            let anchor: Vec<u8> = p.anchor.iter().flat_map(|v| v.to_le_bytes()).collect();
            buffers.push((format!("{c}.part{k}.anchor"), Dtype::I32, vec![2], anchor));
            let d = &p.deformation;
            buffers.push((
                format!("{c}.part{k}.deformation"),
                Dtype::F32,
                vec![4],
                f32_bytes(&[d.dx, d.dx2, d.dy, d.dy2]),
            ));
        }
        index.push(
            json!({"category": m.name, "component": m.component, "w_cells": m.shape.w_cells, "h_cells": m.shape.h_cells,
                          "context_fraction": m.context_fraction, "parts": m.parts.len()}),
        );
    }
    meta.insert("parts".to_string(), Value::Array(index).to_string());
    meta.insert("kind".to_string(), KIND_DPM.to_string());
    serialize(&buffers, meta)
}

/// Writes a part-based detector ([`dpm_bytes`]) to `path`.
pub fn save_dpm(path: &Path, root: &DetectorModel, parts: &[PartModel]) -> Result<()> {
    write_bytes(path, dpm_bytes(root, parts))
}

/// The `kind` of a camsim detector file's bytes: [`KIND_HOG_SVM`] (also for files without
/// the key) or [`KIND_DPM`]. Errors: [`Error::Format`] for bytes that are not safetensors or
/// an unknown kind.
pub fn file_kind(path: &Path, bytes: &[u8]) -> Result<&'static str> {
    let bad = |m: String| Error::Format {
        path: path.to_path_buf(),
        message: m,
    };
    let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| bad(format!("not a safetensors file: {e}")))?;
    match header
        .metadata()
        .as_ref()
        .and_then(|m| m.get("kind"))
        .map(String::as_str)
    {
        None | Some(KIND_HOG_SVM) => Ok(KIND_HOG_SVM),
        Some(KIND_DPM) => Ok(KIND_DPM),
        Some(other) => Err(bad(format!(
            "metadata `kind` is `{other}`, expected `{KIND_HOG_SVM}` or `{KIND_DPM}`"
        ))),
    }
}

/// Parses the part models of a `dpm` file's `bytes` (module doc); `hog` is the file's root
/// detector's HOG settings (from [`parse_model`]), `path` names the file in errors. Errors:
/// [`Error::Format`] naming the file and the missing or malformed key or tensor (a wrong
/// type or shape, a filter whose blocks are not `hog.block_dims()` long, a non-positive or
/// non-finite quadratic deformation term), also when the file is not of kind `dpm`.
pub fn parse_parts(path: &Path, bytes: &[u8], hog: &HogOptions) -> Result<Vec<PartModel>> {
    let bad = |m: String| Error::Format {
        path: path.to_path_buf(),
        message: m,
    };
    if file_kind(path, bytes)? != KIND_DPM {
        return Err(bad(format!("metadata `kind` is not `{KIND_DPM}`: no part models")));
    }
    let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| bad(format!("not a safetensors file: {e}")))?;
    let tensors = SafeTensors::deserialize(bytes).map_err(|e| bad(format!("not a safetensors file: {e}")))?;
    let meta = header.metadata().clone().unwrap_or_default();
    let text = meta.get("parts").ok_or_else(|| bad("metadata has no `parts`".into()))?;
    let index: Value = serde_json::from_str(text).map_err(|e| bad(format!("metadata `parts` is not JSON: {e}")))?;
    let index = index
        .as_array()
        .ok_or_else(|| bad("metadata `parts` is not an array".into()))?;
    let dims = hog.block_dims();
    // A tensor's shape and bytes, checked against `dtype` and, for 1-D tensors, `len`.
    let get = |name: &str, dtype: Dtype, len: Option<usize>| -> Result<(Vec<usize>, Vec<u8>)> {
        let t = tensors.tensor(name).map_err(|_| bad(format!("no tensor `{name}`")))?;
        let ok = t.dtype() == dtype && len.is_none_or(|n| t.shape() == [n]);
        if !ok {
            let want = len.map(|n| format!("{dtype:?} [{n}]")).unwrap_or(format!("{dtype:?}"));
            return Err(bad(format!(
                "tensor `{name}` is {:?} {:?}, expected {want}",
                t.dtype(),
                t.shape()
            )));
        }
        Ok((t.shape().to_vec(), t.data().to_vec()))
    };
    let f32s = |b: &[u8]| -> Vec<f32> {
        b.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    };
    let filter = |name: &str| -> Result<LinearFilter> {
        let (shape, data) = get(name, Dtype::F32, None)?;
        match shape[..] {
            [h, w, d] if h > 0 && w > 0 && d == dims => Ok(LinearFilter {
                w_blocks: w,
                h_blocks: h,
                dims,
                weights: f32s(&data),
            }),
            _ => Err(bad(format!(
                "tensor `{name}` has shape {shape:?}, expected (h_blocks, w_blocks, {dims})"
            ))),
        }
    };
    let uint = |v: &Value, what: String| -> Result<usize> {
        v.as_u64()
            .map(|u| u as usize)
            .ok_or_else(|| bad(format!("metadata {what} is not a whole number")))
    };
    let mut out = Vec::with_capacity(index.len());
    for (i, entry) in index.iter().enumerate() {
        let category = entry["category"]
            .as_str()
            .ok_or_else(|| bad(format!("metadata parts[{i}].category is not a string")))?
            .to_string();
        let component = match entry.get("component") {
            None => 0,
            Some(v) => uint(v, format!("parts[{i}].component"))?,
        };
        let name = model_key(&category, component);
        let shape = WindowShape {
            w_cells: uint(&entry["w_cells"], format!("parts[{i}].w_cells"))?,
            h_cells: uint(&entry["h_cells"], format!("parts[{i}].h_cells"))?,
        };
        let context_fraction = entry["context_fraction"]
            .as_f64()
            .ok_or_else(|| bad(format!("metadata parts[{i}].context_fraction is not a number")))?;
        let n_parts = uint(&entry["parts"], format!("parts[{i}].parts"))?;
        let root = filter(&format!("{name}.parts.root"))?;
        if [root.w_blocks, root.h_blocks] != shape.blocks(hog.block_cells) {
            return Err(bad(format!(
                "tensor `{name}.parts.root` is {}x{} blocks, but its {}x{}-cell window has {:?}",
                root.w_blocks,
                root.h_blocks,
                shape.w_cells,
                shape.h_cells,
                shape.blocks(hog.block_cells)
            )));
        }
        let bias = f32s(&get(&format!("{name}.parts.bias"), Dtype::F32, Some(1))?.1)[0];
        let p: Vec<f64> = get(&format!("{name}.parts.platt"), Dtype::F64, Some(2))?
            .1
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        let mut parts = Vec::with_capacity(n_parts);
        for k in 0..n_parts {
            let filter = filter(&format!("{name}.part{k}.filter"))?;
            let a = get(&format!("{name}.part{k}.anchor"), Dtype::I32, Some(2))?.1;
            let anchor = [
                i32::from_le_bytes([a[0], a[1], a[2], a[3]]),
                i32::from_le_bytes([a[4], a[5], a[6], a[7]]),
            ];
            let dname = format!("{name}.part{k}.deformation");
            let d = f32s(&get(&dname, Dtype::F32, Some(4))?.1);
            let deformation = Deformation {
                dx: d[0],
                dx2: d[1],
                dy: d[2],
                dy2: d[3],
            };
            // The distance transform needs a convex cost: quadratic terms > 0.
            if !(d.iter().all(|v| v.is_finite()) && d[1] > 0.0 && d[3] > 0.0) {
                return Err(bad(format!(
                    "tensor `{dname}` is {d:?}: expected finite values with dx2 > 0 and dy2 > 0"
                )));
            }
            parts.push(Part {
                filter,
                anchor,
                deformation,
            });
        }
        out.push(PartModel {
            name: category,
            component,
            shape,
            context_fraction,
            root,
            parts,
            bias,
            platt: PlattScaling { a: p[0], b: p[1] },
        });
    }
    Ok(out)
}

#[cfg(test)]
#[path = "model_io_tests.rs"]
pub(crate) mod tests;
