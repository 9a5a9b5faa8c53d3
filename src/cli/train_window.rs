//! `camsim train --model window-svm --crops DIR --out MODEL.json`: the window classifier of
//! Dalal & Triggs (2005) on the crops `camsim crops` exported: per category, the HOG
//! descriptor ([`camsim::vision::hog::hog_descriptor`], default options at the crops' window
//! size) of every crop in `crops.csv`, a linear SVM on the hinge loss (liblinear's dual
//! coordinate descent, [`camsim::learn::svm`]) trained on the `train` split with C chosen on
//! the `val` split ([`camsim::learn::select_c`]), and the window accuracy on the held-out
//! `test` split with its binomial standard error `sqrt(p (1 - p) / n)`. MODEL.json holds the
//! classifiers, the accuracies and what produced them; scripts/window_check.py trains
//! scikit-learn's LinearSVC on skimage HOG of the same crops and compares.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::progress::{ITEMS_TEMPLATE, TerminalBar};
use camsim::error::{Error, Result};
use camsim::learn::{DEFAULT_C_GRID, SvmOptions, select_c};
use camsim::progress::Progress;
use camsim::vision::detect::crops::{CropRecord, Split, read_crops_csv};
use camsim::vision::hog::{HogOptions, hog_descriptor};
use camsim::vision::rgb::RgbImage32;

/// What `camsim train --model window-svm` needs.
#[derive(Clone, Debug)]
pub struct TrainWindowArgs {
    /// The folder `camsim crops` wrote (holding `crops.csv`).
    pub crops: PathBuf,
    /// The model file to write (JSON).
    pub out: PathBuf,
    /// The C values tried on the validation split (empty: [`DEFAULT_C_GRID`]).
    pub c_grid: Vec<f64>,
    /// Worker threads for the HOG features (None: all cores). Results are identical for any.
    pub threads: Option<u32>,
    /// No progress bar.
    pub quiet: bool,
}

/// A binomial proportion's estimate and standard error `sqrt(p (1 - p) / n)` (0 for n = 0).
fn accuracy_se(correct: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 0.0);
    }
    let p = correct as f64 / n as f64;
    (p, (p * (1.0 - p) / n as f64).sqrt())
}

/// HOG rows of `records` (row-major, `dims` each) and their labels (+1 / -1).
fn features(dir: &Path, records: &[&CropRecord], hog: &HogOptions, bar: &TerminalBar) -> Result<(Vec<f32>, Vec<i8>)> {
    let [w, h] = hog.window_px;
    let rows: Vec<Vec<f32>> = records
        .par_iter()
        .map(|r| {
            let path = dir.join(&r.file);
            let img = RgbImage32::read_png(&path)?;
            if (img.width, img.height) != (w, h) {
                return Err(Error::Dataset {
                    path,
                    message: format!(
                        "{}x{} but the crops' window is {w}x{h} (crops.json)",
                        img.width, img.height
                    ),
                });
            }
            let d = hog_descriptor(&img, hog);
            bar.advance(1);
            Ok(d)
        })
        .collect::<Result<_>>()?;
    let labels = records.iter().map(|r| if r.positive { 1 } else { -1 }).collect();
    Ok((rows.concat(), labels))
}

/// The crops' window size from `crops.json`.
fn crops_window(dir: &Path) -> Result<[usize; 2]> {
    let path = dir.join("crops.json");
    let text = camsim::input::read_text(&path, "camsim crops.json", camsim::input::TEXT_MAX_BYTES)?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Input {
        file: path.clone(),
        line: e.line(),
        column: e.column(),
        message: format!("not a camsim crops.json: {e}"),
    })?;
    let dim = |i: usize| v["window_px"][i].as_u64().filter(|&d| d >= 16 && d % 8 == 0);
    match (dim(0), dim(1)) {
        (Some(w), Some(h)) => Ok([w as usize, h as usize]),
        _ => Err(Error::Input {
            file: path,
            line: 1,
            column: 1,
            message: "`window_px`: expected [w, h], multiples of 8 and at least 16".into(),
        }),
    }
}

/// Counts of positives and negatives.
fn counts(y: &[i8]) -> serde_json::Value {
    let pos = y.iter().filter(|&&v| v > 0).count();
    serde_json::json!({ "positives": pos, "negatives": y.len() - pos })
}

/// Runs `camsim train --model window-svm`.
pub fn run_window_svm(args: &TrainWindowArgs) -> Result<()> {
    let csv = args.crops.join("crops.csv");
    if !csv.is_file() {
        return Err(Error::Usage(format!(
            "--crops {}: no crops.csv (write one with `camsim crops --dataset DIR --out {}`)",
            args.crops.display(),
            args.crops.display()
        )));
    }
    let grid: Vec<f64> = if args.c_grid.is_empty() {
        DEFAULT_C_GRID.to_vec()
    } else {
        args.c_grid.clone()
    };
    if let Some(c) = grid.iter().find(|c| !(c.is_finite() && **c > 0.0)) {
        return Err(Error::Usage(format!("C grid value {c}: expected a finite number > 0")));
    }
    let records = read_crops_csv(&csv)?;
    let hog = HogOptions {
        window_px: crops_window(&args.crops)?,
        ..HogOptions::default()
    };
    let mut categories: Vec<String> = records.iter().map(|r| r.category.clone()).collect();
    categories.sort();
    categories.dedup();
    let svm = SvmOptions::default();
    let pool = super::thread_pool(args.threads)?;
    let bar = TerminalBar::new(args.quiet, ITEMS_TEMPLATE);
    let mut per_category = Vec::new();
    let (mut all_correct, mut all_n) = (0usize, 0usize);
    let mut table = Vec::new();
    for cat in &categories {
        let split =
            |s: Split| -> Vec<&CropRecord> { records.iter().filter(|r| &r.category == cat && r.split == s).collect() };
        let (train, val, test) = (split(Split::Train), split(Split::Validation), split(Split::Test));
        for (name, set) in [("train", &train), ("val", &val), ("test", &test)] {
            let pos = set.iter().filter(|r| r.positive).count();
            if pos == 0 || pos == set.len() {
                return Err(Error::Dataset {
                    path: csv.clone(),
                    message: format!(
                        "category {cat}: the {name} split has {pos} positives of {} crops; it needs \
                         both classes (export more frames or change --val-fraction/--test-fraction)",
                        set.len()
                    ),
                });
            }
        }
        bar.start((train.len() + val.len() + test.len()) as u64, &format!("hog {cat}"));
        let (tx, ty, vx, vy, sx, sy) = pool.install(|| -> Result<_> {
            let (tx, ty) = features(&args.crops, &train, &hog, &bar)?;
            let (vx, vy) = features(&args.crops, &val, &hog, &bar)?;
            let (sx, sy) = features(&args.crops, &test, &hog, &bar)?;
            Ok((tx, ty, vx, vy, sx, sy))
        })?;
        bar.finish();
        let dims = tx.len() / ty.len();
        let (c, model, val_scores) = select_c(&tx, &ty, &vx, &vy, dims, &grid, &svm)?;
        let correct = sx
            .chunks_exact(dims)
            .zip(&sy)
            .filter(|(row, y)| model.predict(row) == **y)
            .count();
        let (acc, se) = accuracy_se(correct, sy.len());
        all_correct += correct;
        all_n += sy.len();
        table.push(format!(
            "  {cat}: test accuracy {acc:.4} +- {se:.4} (n = {}), C = {c}, train {} / val {} crops",
            sy.len(),
            ty.len(),
            vy.len()
        ));
        per_category.push(serde_json::json!({
            "category": cat,
            "c": c,
            "val_accuracy_by_c": val_scores,
            "train": counts(&ty),
            "val": counts(&vy),
            "test": counts(&sy),
            "test_n": sy.len(),
            "test_correct": correct,
            "test_accuracy": acc,
            "test_accuracy_se": se,
            "bias": model.bias,
            "weights": model.weights,
        }));
    }
    let (acc, se) = accuracy_se(all_correct, all_n);
    let doc = serde_json::json!({
        "model": "window-svm",
        "crops": args.crops.display().to_string(),
        "hog": {
            "cell_px": hog.cell_px,
            "block_cells": hog.block_cells,
            "orientations": hog.orientations,
            "interpolate": hog.interpolate,
            "l2hys_clip": hog.l2hys_clip,
            "window_px": hog.window_px,
        },
        "svm": {
            "loss": "hinge",
            "bias": svm.bias,
            "tolerance": svm.tolerance,
            "max_epochs": svm.max_epochs,
            "positive_weight": svm.positive_weight,
            "seed": svm.seed,
        },
        "c_grid": grid,
        "categories": per_category,
        "overall": { "test_n": all_n, "test_correct": all_correct, "test_accuracy": acc, "test_accuracy_se": se },
    });
    let text = serde_json::to_string_pretty(&doc).map_err(|e| Error::Encode {
        path: args.out.clone(),
        message: e.to_string(),
    })?;
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    camsim::image::io::write_atomic(&args.out, text.as_bytes())?;
    for line in &table {
        println!("{line}");
    }
    println!(
        "camsim train window-svm: overall test accuracy {acc:.4} +- {se:.4} (n = {all_n}) over {} categories; wrote {}",
        categories.len(),
        args.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::accuracy_se;

    #[test]
    fn binomial_standard_error() {
        // 90 of 100: p = 0.9, se = sqrt(0.9 * 0.1 / 100) = 0.03.
        let (p, se) = accuracy_se(90, 100);
        assert!((p - 0.9).abs() < 1e-15 && (se - 0.03).abs() < 1e-12);
        assert_eq!(accuracy_se(0, 0), (0.0, 0.0));
        assert_eq!(accuracy_se(5, 5), (1.0, 0.0));
    }
}
