//! Readers of the prediction formats of `docs/evaluation.md`, so another tool's detections
//! can be scored like camsim's own. Every parse error names the file, the line and what was
//! expected (exit code 2); a missing file is "no prediction" (`Ok(None)`).

use std::path::Path;

use serde::de::DeserializeOwned;

use super::dataset::EvalDataset;
use super::task::{TaskInfo, Walk};
use crate::error::{Error, Result};
use crate::vision::gray::GrayImage;

/// An input error at 1-based `line` of the prediction file `path` (exit code 2).
pub fn input_error(path: &Path, line: usize, message: String) -> Error {
    Error::Input {
        file: path.to_path_buf(),
        line,
        column: 1,
        message,
    }
}

/// A prediction file that does not decode (a malformed `.flo`, npz or PNG) is bad input
/// (exit code 2), not a failure of camsim: its [`Error::Format`] becomes a usage error
/// naming the file; other errors pass unchanged.
pub fn bad_prediction(error: Error) -> Error {
    match error {
        Error::Format { path, message } => Error::Usage(format!("{}: {message}", path.display())),
        other => other,
    }
}

/// The text of the prediction file `path`, `Ok(None)` when it does not exist; read through
/// [`crate::input::read_text_optional`]: a folder, a pipe, a device, a file over
/// [`crate::input::TEXT_MAX_BYTES`] or invalid UTF-8 (located) is bad input, exit code 2.
fn read_prediction_text(path: &Path) -> Result<Option<String>> {
    let name = path
        .file_name()
        .map_or_else(|| "prediction".to_string(), |n| n.to_string_lossy().into_owned());
    crate::input::read_text_optional(path, &format!("{name} prediction file"), crate::input::TEXT_MAX_BYTES)
}

/// Reads a CSV of numbers with a header line. `required` columns must be in the header (in
/// any order); `optional` ones may be. Returns, per data line, the values of `required` then
/// `optional` (NaN for a missing optional column). Blank lines and lines starting with `#`
/// are skipped.
pub fn read_csv_columns(path: &Path, required: &[&str], optional: &[&str]) -> Result<Option<Vec<Vec<f64>>>> {
    Ok(read_csv_rows(path, required, optional)?.map(|rows| rows.into_iter().map(|(_, r)| r).collect()))
}

/// Rows of a prediction CSV, each with its 1-based line number in the file.
pub type NumberedRows = Vec<(usize, Vec<f64>)>;

/// [`read_csv_columns`], each row with its 1-based line number in the file (for errors a
/// caller finds in the values, such as a negative scale).
pub fn read_csv_rows(path: &Path, required: &[&str], optional: &[&str]) -> Result<Option<NumberedRows>> {
    let Some(text) = read_prediction_text(path)? else {
        return Ok(None);
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_no, header)) = lines.next() else {
        return Ok(Some(Vec::new()));
    };
    let names: Vec<&str> = header.split(',').map(|s| s.trim()).collect();
    let mut index = Vec::new();
    for r in required {
        let Some(i) = names.iter().position(|n| n == r) else {
            return Err(input_error(
                path,
                header_no + 1,
                format!(
                    "the header `{header}` has no column `{r}` (expected a header with {})",
                    required.join(",")
                ),
            ));
        };
        index.push(Some(i));
    }
    index.extend(optional.iter().map(|o| names.iter().position(|n| n == o)));
    let mut rows = Vec::new();
    for (no, line) in lines {
        let fields: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        let mut row = Vec::with_capacity(index.len());
        for (k, i) in index.iter().enumerate() {
            let name = if k < required.len() {
                required[k]
            } else {
                optional[k - required.len()]
            };
            let value = match i {
                None => f64::NAN,
                Some(i) => {
                    let field = fields.get(*i).ok_or_else(|| {
                        input_error(
                            path,
                            no + 1,
                            format!("missing column `{name}` (the line has {} fields)", fields.len()),
                        )
                    })?;
                    let v: f64 = field.parse().map_err(|_| {
                        input_error(
                            path,
                            no + 1,
                            format!("column `{name}`: expected a number, found `{field}`"),
                        )
                    })?;
                    if !v.is_finite() {
                        return Err(input_error(
                            path,
                            no + 1,
                            format!("column `{name}`: expected a finite number, found `{field}`"),
                        ));
                    }
                    v
                }
            };
            row.push(value);
        }
        rows.push((no + 1, row));
    }
    Ok(Some(rows))
}

/// Reads a JSON file into `T`; `Ok(None)` when it does not exist.
pub fn read_json<T: DeserializeOwned>(path: &Path, what: &str) -> Result<Option<T>> {
    let Some(text) = read_prediction_text(path)? else {
        return Ok(None);
    };
    serde_json::from_str(&text).map(Some).map_err(|e| Error::Input {
        file: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        message: format!("expected {what}: {e}"),
    })
}

/// Reads an edge-strength PNG (8- or 16-bit grey) as values in `[0, 1]` (level / max level);
/// `Ok(None)` when it does not exist. Errors when its size is not `width x height`.
pub fn read_edge_png(path: &Path, width: usize, height: usize) -> Result<Option<GrayImage>> {
    if !path.exists() {
        return Ok(None);
    }
    let map = GrayImage::load(path)?;
    if (map.width, map.height) != (width, height) {
        return Err(input_error(
            path,
            0,
            format!(
                "the edge map is {}x{}, expected the frame's {width}x{height}",
                map.width, map.height
            ),
        ));
    }
    Ok(Some(map))
}

/// Which predictions of the task `info` the folder `pred` lacks for `dataset`: the keys of
/// the frames (or of the first frames of the pairs) with no `PRED/KEY/FILE`, in key order.
///
/// Errors (usage, exit code 2) when `pred` is not a folder, or when it holds the file for no
/// frame at all: that is a wrong path or layout, not a detector that found nothing, and
/// scoring it would report zeros as if they were a result.
pub fn missing_predictions(dataset: &EvalDataset, info: &TaskInfo, pred: &Path) -> Result<Vec<String>> {
    if info.one_file {
        if !pred.is_file() {
            return Err(Error::Usage(format!(
                "--predictions {}: {} (expected the {} file for the whole dataset, see docs/evaluation.md)",
                pred.display(),
                if pred.exists() { "not a file" } else { "no such file" },
                info.prediction_file
            )));
        }
        return Ok(Vec::new());
    }
    if !pred.is_dir() {
        return Err(Error::Usage(format!(
            "--predictions {}: {} (expected a folder that mirrors the dataset's frame folders, \
             see docs/evaluation.md)",
            pred.display(),
            if pred.exists() {
                "not a folder"
            } else {
                "no such folder"
            }
        )));
    }
    let file = info.prediction_file;
    let sequences = dataset.sequences();
    let (keys, items): (Vec<&str>, &str) = match info.walk {
        Walk::Pairs => (
            dataset
                .pairs()
                .iter()
                .map(|&(a, _)| dataset.frames[a].key.as_str())
                .collect(),
            "frame pairs",
        ),
        Walk::Sequences => (sequences.iter().map(|s| s.key.as_str()).collect(), "sequences"),
        Walk::Frames | Walk::FramesAndPairs => (dataset.frames.iter().map(|f| f.key.as_str()).collect(), "frames"),
    };
    let missing: Vec<String> = keys
        .iter()
        .filter(|k| !prediction_exists(&pred.join(k), info))
        .map(|k| if k.is_empty() { ".".to_string() } else { k.to_string() })
        .collect();
    if !keys.is_empty() && missing.len() == keys.len() {
        return Err(Error::Usage(format!(
            "--predictions {}: no {file} for any of the {} {} of {} (expected {}, as in \
             docs/evaluation.md)",
            pred.display(),
            keys.len(),
            items,
            dataset.root.display(),
            pred.join(keys[0]).join(file).display()
        )));
    }
    Ok(missing)
}

/// True when the folder `dir` holds the task's prediction file (or one of its alternatives).
fn prediction_exists(dir: &Path, info: &TaskInfo) -> bool {
    std::iter::once(info.prediction_file)
        .chain(info.alternative_files.iter().copied())
        .any(|f| std::fs::metadata(dir.join(f)).is_ok())
}

/// `homography.json`: per planar object, `H` from this frame's pixels to the next frame's.
#[derive(Clone, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct HomographyFile {
    /// One entry per object.
    pub homographies: Vec<HomographyEntry>,
}

/// One estimated homography.
#[derive(Clone, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct HomographyEntry {
    /// The object's instance id.
    pub instance_id: u32,
    /// Row-major 3x3, any scale.
    #[serde(rename = "H")]
    pub h: crate::geometry::Homography,
}

/// `lines.json`: infinite lines `x cos(theta) + y sin(theta) = rho`.
#[derive(Clone, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LinesFile {
    /// The lines, strongest first (order is not used).
    pub lines: Vec<LineEntry>,
}

/// One line in Hough normal form.
#[derive(Clone, Copy, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LineEntry {
    /// Signed distance from pixel (0, 0), pixels.
    pub rho_px: f64,
    /// Angle of the normal from +x towards +y, radians.
    pub theta_rad: f64,
}

/// `template.json`: where each query of this frame was found in the next.
#[derive(Clone, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TemplateFile {
    /// One entry per answered query.
    pub matches: Vec<TemplateEntry>,
}

/// One template match.
#[derive(Clone, Copy, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TemplateEntry {
    /// The query's index in `queries.json`.
    pub query: usize,
    /// Found centre, pixels.
    pub x: f64,
    /// Found centre, pixels.
    pub y: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_reader_names_the_line_and_column_of_a_bad_value() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("corners.csv");
        std::fs::write(&path, "y,x,score\n1,2,0.5\n\n3,4,1\n5,abc,1\n").unwrap();
        let err = read_csv_columns(&path, &["x", "y"], &["score"])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("corners.csv") && err.contains(":5") && err.contains("`x`") && err.contains("abc"),
            "{err}"
        );
        // A short line is an error too (the header promises a score).
        std::fs::write(&path, "y,x,score\n3,4\n").unwrap();
        assert!(
            read_csv_columns(&path, &["x", "y"], &["score"])
                .unwrap_err()
                .to_string()
                .contains(":2")
        );
        // Columns in any order; an optional column may be left out of the header.
        std::fs::write(&path, "y,x\n1,2\n3,4\n").unwrap();
        let rows = read_csv_columns(&path, &["x", "y"], &["score"]).unwrap().unwrap();
        assert_eq!(rows[0][..2], [2.0, 1.0]);
        assert!(rows[1][2].is_nan());
        std::fs::write(&path, "u,v\n1,2\n").unwrap();
        let err = read_csv_columns(&path, &["x", "y"], &[]).unwrap_err();
        assert!(matches!(err, Error::Usage(_) | Error::Input { .. }), "{err}");
        assert!(
            read_csv_columns(&dir.path().join("none.csv"), &["x"], &[])
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn json_reader_rejects_unknown_keys_with_a_position() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("lines.json");
        std::fs::write(&path, "{\"lines\": [\n {\"rho\": 1.0, \"theta_rad\": 0.0}]}").unwrap();
        let err = read_json::<LinesFile>(&path, "a lines file").unwrap_err().to_string();
        assert!(err.contains("lines.json:2") && err.contains("rho"), "{err}");
    }
}
