//! The COCO results format for detections (cocodataset.org "Results Format"; what pycocotools'
//! `COCO.loadRes` reads): a JSON array of `{"image_id": int, "category_id": int,
//! "bbox": [x, y, w, h], "score": float}`, boxes in COCO coordinates (top-left corner of the
//! image at (0, 0), pixels). Other keys of an entry (`segmentation`, `area`, `id`, ...) are
//! ignored, so any detector's output file is read as it is.

use crate::error::{Error, Result};
use crate::image::io::write_atomic;
use crate::metrics::detection::{CocoParams, DetectionResult, GtObject};
use serde_json::Value;
use std::path::Path;

/// Reads a COCO results file. Every problem is an [`Error::Format`] naming the file, the entry
/// (0-based index in the array), the key and what was expected: a file that is not a JSON
/// array, an entry that is not an object, a missing key, an id that is not a non-negative
/// integer (integral floats such as `3.0` are accepted), a `bbox` that is not four finite
/// numbers with `w, h >= 0`, a score that is not a finite number.
pub fn read_coco_results(path: &Path) -> Result<Vec<DetectionResult>> {
    let bytes = crate::input::read_bytes(path, "COCO results file", crate::input::TEXT_MAX_BYTES)?;
    parse_coco_results(path, &bytes)
}

/// [`read_coco_results`] on the bytes of `path` already in memory.
pub fn parse_coco_results(path: &Path, bytes: &[u8]) -> Result<Vec<DetectionResult>> {
    let bad = |message: String| Error::Format {
        path: path.to_path_buf(),
        message,
    };
    let value: Value = serde_json::from_slice(bytes).map_err(|e| bad(format!("not valid JSON: {e}")))?;
    let Value::Array(entries) = value else {
        return Err(bad(format!(
            "a COCO results file is a JSON array of detections, found {}",
            kind(&value)
        )));
    };
    entries
        .iter()
        .enumerate()
        .map(|(i, entry)| parse_entry(entry).map_err(|m| bad(format!("entry {i}: {m}"))))
        .collect()
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn parse_entry(entry: &Value) -> std::result::Result<DetectionResult, String> {
    let Value::Object(map) = entry else {
        return Err(format!(
            "expected an object with image_id, category_id, bbox and score, found {}",
            kind(entry)
        ));
    };
    let get = |key: &str| map.get(key).ok_or_else(|| format!("missing key \"{key}\""));
    let id = |key: &str, max: u64| -> std::result::Result<u64, String> {
        let v = get(key)?;
        let n = v.as_u64().or_else(|| {
            v.as_f64()
                .filter(|f| f.is_finite() && *f >= 0.0 && f.fract() == 0.0 && *f <= u64::MAX as f64)
                .map(|f| f as u64)
        });
        n.filter(|&n| n <= max)
            .ok_or_else(|| format!("\"{key}\": expected a non-negative integer up to {max}, found {v}"))
    };
    let image_id = id("image_id", u64::MAX)?;
    let category_id = id("category_id", u32::MAX as u64)? as u32;
    let b = get("bbox")?;
    let nums: Option<Vec<f64>> = b.as_array().and_then(|a| a.iter().map(Value::as_f64).collect());
    let bbox: [f64; 4] = match nums.as_deref() {
        Some(&[x, y, w, h]) if [x, y, w, h].iter().all(|v| v.is_finite()) && w >= 0.0 && h >= 0.0 => [x, y, w, h],
        _ => {
            return Err(format!(
                "\"bbox\": expected [x, y, w, h], four finite numbers with w >= 0 and h >= 0, found {b}"
            ));
        }
    };
    let s = get("score")?;
    let score = s
        .as_f64()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("\"score\": expected a finite number, found {s}"))?;
    Ok(DetectionResult {
        image_id,
        category_id,
        bbox,
        score,
    })
}

/// Writes `dets` as a COCO results file (compact JSON, in the order given), atomically. A
/// non-finite box value or score (JSON has none) is an [`Error::Encode`] naming the entry.
pub fn write_coco_results(path: &Path, dets: &[DetectionResult]) -> Result<()> {
    if let Some(i) = dets
        .iter()
        .position(|d| !d.score.is_finite() || d.bbox.iter().any(|v| !v.is_finite()))
    {
        return Err(Error::Encode {
            path: path.to_path_buf(),
            message: format!("detection {i}: a box value or the score is not finite (JSON has no NaN or infinity)"),
        });
    }
    let bytes = serde_json::to_vec(dets).map_err(|e| Error::Encode {
        path: path.to_path_buf(),
        message: format!("cannot encode COCO results: {e}"),
    })?;
    write_atomic(path, &bytes)
}

/// The truth objects of a COCO annotation file, in file order, as pycocotools reads them:
/// `ignore` is `false` (pycocotools overwrites a file's `ignore` with `iscrowd`), the crowd
/// flag is `iscrowd != 0`.
pub fn truth_objects(file: &crate::frame::coco::CocoFile) -> Vec<GtObject> {
    file.annotations
        .iter()
        .map(|a| GtObject {
            image_id: a.image_id,
            category_id: a.category_id,
            bbox: a.bbox,
            area: a.area,
            iscrowd: a.iscrowd != 0,
            ignore: false,
        })
        .collect()
}

/// COCO's default bbox parameters over `file`'s images and categories, as
/// `COCOeval(gt, dt, "bbox")` sets `params.imgIds` and `params.catIds` (images without
/// annotations included).
pub fn coco_params(file: &crate::frame::coco::CocoFile) -> CocoParams {
    CocoParams {
        image_ids: file.images.iter().map(|i| i.id).collect(),
        category_ids: file.categories.iter().map(|c| c.id).collect(),
        ..CocoParams::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_extra_keys() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.json");
        let dets = vec![
            DetectionResult {
                image_id: 3,
                category_id: 7,
                bbox: [1.5, 2.0, 10.25, 4.0],
                score: 0.875,
            },
            DetectionResult {
                image_id: 4,
                category_id: 1,
                bbox: [0.0, 0.0, 0.0, 1.0],
                score: -2.0,
            },
        ];
        write_coco_results(&path, &dets).unwrap();
        assert_eq!(read_coco_results(&path).unwrap(), dets);
        let text = br#"[{"image_id": 3.0, "category_id": 7, "bbox": [1, 2, 3, 4], "score": 0.5, "area": 12, "id": 9}]"#;
        let r = parse_coco_results(Path::new("r.json"), text).unwrap();
        assert_eq!(r[0].image_id, 3);
        assert_eq!(r[0].bbox, [1.0, 2.0, 3.0, 4.0]);
    }

    #[test]
    fn errors_name_the_entry_and_key() {
        let p = Path::new("r.json");
        let msg = |t: &str| parse_coco_results(p, t.as_bytes()).unwrap_err().to_string();
        assert!(msg(r#"{"a": 1}"#).contains("JSON array"), "{}", msg(r#"{"a": 1}"#));
        let ok = r#"{"image_id": 1, "category_id": 2, "bbox": [0, 0, 1, 1], "score": 0.5}"#;
        let m = msg(&format!(
            r#"[{ok}, {{"image_id": 1, "bbox": [0, 0, 1, 1], "score": 0.5}}]"#
        ));
        assert!(m.starts_with("r.json: entry 1: missing key \"category_id\""), "{m}");
        let m = msg(r#"[{"image_id": 1, "category_id": 2, "bbox": [0, 0, -1, 1], "score": 0.5}]"#);
        assert!(m.contains("entry 0: \"bbox\""), "{m}");
        let m = msg(r#"[{"image_id": -1, "category_id": 2, "bbox": [0, 0, 1, 1], "score": 0.5}]"#);
        assert!(m.contains("\"image_id\": expected a non-negative integer"), "{m}");
        let m = msg(r#"[{"image_id": 1, "category_id": 2, "bbox": [0, 0, 1, 1], "score": "high"}]"#);
        assert!(m.contains("\"score\": expected a finite number"), "{m}");
        assert!(msg("[1, 2").contains("not valid JSON"));
        let nan = DetectionResult {
            score: f64::NAN,
            ..DetectionResult::default()
        };
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            write_coco_results(&dir.path().join("x.json"), &[nan]),
            Err(Error::Encode { .. })
        ));
    }
}
