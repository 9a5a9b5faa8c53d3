//! `camsim train --model hog-svm|dpm|window-svm`: trains a detector on a generated dataset
//! (`hog-svm`: the Dalal-Triggs root-filter detector, [`camsim::vision::detect::train`];
//! `dpm`: the part-based model on top of it, [`camsim::vision::detect::latent`]) or a window
//! classifier on exported crops (`window-svm`, [`super::train_window`]). Writes the model
//! (safetensors) and MODEL.json beside it with the per-category summary it prints.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};

use super::progress::{ITEMS_TEMPLATE, TerminalBar};
use camsim::error::{Error, Result};
use camsim::eval::labelled_images::read_labelled_images;
use camsim::vision::detect::detector::{DetectOptions, detect, match_detections};
use camsim::vision::detect::model_io::save_model;
use camsim::vision::detect::train::{TrainOptions, train_detector};
use camsim::vision::detect::window_model::{DetectorModel, model_key};

/// Which model `camsim train` trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelKind {
    /// Dalal-Triggs: HOG root filter per category, linear SVM, hard negatives, Platt scores.
    HogSvm,
    /// Felzenszwalb et al.'s star-shaped part-based model (root + parts, latent SVM).
    Dpm,
    /// A window classifier on the crops of `camsim crops` (needs --crops).
    WindowSvm,
}

/// Arguments of `camsim train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The model to train.
    #[arg(long, value_enum)]
    pub model: ModelKind,
    /// The generated dataset (frames with image.png + labels.json); hog-svm and dpm.
    #[arg(long)]
    pub dataset: Option<PathBuf>,
    /// The crops folder of `camsim crops` (window-svm).
    #[arg(long)]
    pub crops: Option<PathBuf>,
    /// The model file to write (MODEL.safetensors; MODEL.json is written beside it).
    #[arg(long)]
    pub out: PathBuf,
    /// Hard-negative mining rounds.
    #[arg(long, default_value_t = 5)]
    pub mining_rounds: usize,
    /// Fraction of the sequences used for validation (C, calibration).
    #[arg(long, default_value_t = 0.25)]
    pub val_fraction: f64,
    /// Seed of the split and the random negatives.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Window area in cells, 9 ... 4096 (the aspect comes from the data).
    #[arg(long, default_value_t = 80)]
    pub window_cells: usize,
    /// Aspect components per category (root filters with their own windows; fewer when a
    /// category has under 12 positives per component).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub components: u32,
    /// No box regression (detections keep their windows' fixed-aspect boxes).
    #[arg(long)]
    pub no_box_regression: bool,
    /// A held-out dataset to report recall at IoU 0.5 and false alarms per image on.
    #[arg(long)]
    pub held_out: Option<PathBuf>,
    /// Worker threads (default: all cores). The model is identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `camsim train`.
pub fn run(args: &TrainArgs) -> Result<()> {
    if args.model == ModelKind::WindowSvm {
        let crops = args
            .crops
            .clone()
            .ok_or_else(|| Error::Usage("--model window-svm needs --crops DIR (from `camsim crops`)".into()))?;
        return super::train_window::run_window_svm(&super::train_window::TrainWindowArgs {
            crops,
            out: args.out.clone(),
            c_grid: Vec::new(),
            threads: args.threads,
            quiet: args.quiet,
        });
    }
    let dataset = args
        .dataset
        .as_ref()
        .ok_or_else(|| Error::Usage(format!("--model {:?} needs --dataset DIR", args.model)))?;
    if !(0.0..1.0).contains(&args.val_fraction) || args.val_fraction == 0.0 {
        return Err(Error::Usage(format!(
            "--val-fraction {}: expected a number in (0, 1)",
            args.val_fraction
        )));
    }
    // 4096 cells = 64 x 64 (512 px windows at 8-px cells): larger windows only make every
    // crop and filter slower, never find an object a smaller window misses.
    if !(9..=4096).contains(&args.window_cells) {
        return Err(Error::Usage(format!(
            "--window-cells {}: expected 9 ... 4096",
            args.window_cells
        )));
    }
    let pool = super::thread_pool(args.threads)?;
    pool.install(|| {
        let t0 = Instant::now();
        let images = read_labelled_images(dataset)?;
        let read_s = t0.elapsed().as_secs_f64();
        let opts = TrainOptions {
            mining_rounds: args.mining_rounds,
            val_fraction: args.val_fraction,
            seed: args.seed,
            window_area_cells: args.window_cells,
            components: args.components as usize,
            regression: if args.no_box_regression {
                None
            } else {
                Some(Default::default())
            },
            crops: camsim::vision::detect::crops::CropOptions {
                seed: args.seed,
                ..Default::default()
            },
            ..Default::default()
        };
        let bar = TerminalBar::new(args.quiet, ITEMS_TEMPLATE);
        let t1 = Instant::now();
        let model = train_detector(&images, &opts, &bar)?;
        let train_s = t1.elapsed().as_secs_f64();
        if args.model == ModelKind::Dpm {
            return run_dpm(&images, &model, args, read_s, train_s);
        }
        save_model(&model, &args.out)?;
        let held_out = match &args.held_out {
            Some(dir) => Some(held_out_figures(&model, dir)?),
            None => None,
        };
        let summary = summary_json(&model, images.len(), read_s, train_s, args, held_out.as_ref());
        let json_path = args.out.with_extension("json");
        let text = serde_json::to_string_pretty(&summary).expect("JSON values serialise");
        std::fs::write(&json_path, text + "\n").map_err(|e| Error::io(&json_path, e))?;
        print_summary(&model, &args.out, &json_path, train_s, held_out.as_ref());
        Ok(())
    })
}

/// Recall at IoU 0.5 and false alarms per image on a held-out dataset, at calibrated score
/// thresholds 0 (every detection, up to 100 per image) and 0.5; plus seconds per image.
#[derive(Debug, Clone, serde::Serialize)]
struct HeldOut {
    images: usize,
    objects: usize,
    recall_all: f64,
    false_per_image_all: f64,
    recall_p50: f64,
    false_per_image_p50: f64,
    seconds_per_image: f64,
}

fn held_out_figures(model: &DetectorModel, dir: &Path) -> Result<HeldOut> {
    let images = read_labelled_images(dir)?;
    let t = Instant::now();
    let (mut objects, mut hit_all, mut fp_all, mut hit_50, mut fp_50) = (0, 0, 0, 0, 0);
    for img in &images {
        let dets = detect(model, &img.image, &DetectOptions::default());
        let mut names: Vec<&str> = model.categories.iter().map(|c| c.name.as_str()).collect();
        names.dedup(); // a category's components are adjacent
        for name in names {
            let mine: Vec<_> = dets.iter().filter(|d| d.category == name).cloned().collect();
            let (hit, n) = match_detections(&mine, &img.objects, name, 0.5);
            objects += n;
            hit_all += hit.iter().filter(|&&h| h).count();
            fp_all += hit.iter().filter(|&&h| !h).count();
            let strong: Vec<_> = mine.into_iter().filter(|d| d.score >= 0.5).collect();
            let (hit, _) = match_detections(&strong, &img.objects, name, 0.5);
            hit_50 += hit.iter().filter(|&&h| h).count();
            fp_50 += hit.iter().filter(|&&h| !h).count();
        }
    }
    let n = images.len().max(1) as f64;
    let o = objects.max(1) as f64;
    Ok(HeldOut {
        images: images.len(),
        objects,
        recall_all: hit_all as f64 / o,
        false_per_image_all: fp_all as f64 / n,
        recall_p50: hit_50 as f64 / o,
        false_per_image_p50: fp_50 as f64 / n,
        seconds_per_image: t.elapsed().as_secs_f64() / n,
    })
}

fn summary_json(
    model: &DetectorModel,
    frames: usize,
    read_s: f64,
    train_s: f64,
    args: &TrainArgs,
    held_out: Option<&HeldOut>,
) -> serde_json::Value {
    let cats: Vec<serde_json::Value> = model
        .categories
        .iter()
        .map(|c| {
            serde_json::json!({
                "category": c.name,
                "component": c.component,
                "window_cells": [c.shape.w_cells, c.shape.h_cells],
                "window_px": c.shape.window_px(model.hog.cell_px),
                "filter_blocks": [c.root.w_blocks, c.root.h_blocks],
                "platt": {"a": c.platt.a, "b": c.platt.b},
                "facts": c.facts,
            })
        })
        .collect();
    serde_json::json!({
        "model": "hog-svm",
        "dataset": args.dataset.as_ref().map(|d| d.display().to_string()),
        "frames": frames,
        "mining_rounds": args.mining_rounds,
        "val_fraction": args.val_fraction,
        "seed": args.seed,
        "window_area_cells": args.window_cells,
        "components": args.components,
        "box_regression": !args.no_box_regression,
        "read_seconds": read_s,
        "train_seconds": train_s,
        "categories": cats,
        "held_out": held_out,
    })
}

fn print_summary(model: &DetectorModel, out: &Path, json: &Path, train_s: f64, held_out: Option<&HeldOut>) {
    println!(
        "{:<20} {:>9} {:>8} {:>6} {:>6} {:>6} {:>7} {:>8} {:>9}",
        "model", "window", "px", "pos", "neg", "hard", "C", "val acc", "calib t/n"
    );
    for c in &model.categories {
        let f = &c.facts;
        let px = c.shape.window_px(model.hog.cell_px);
        println!(
            "{:<20} {:>9} {:>8} {:>6} {:>6} {:>6} {:>7} {:>8.4} {:>9}",
            c.key(),
            format!("{}x{}", c.shape.w_cells, c.shape.h_cells),
            format!("{}x{}", px[0], px[1]),
            f.positives,
            f.random_negatives,
            f.hard_negatives,
            f.c,
            f.validation_accuracy,
            format!("{}/{}", f.calibration_true, f.calibration_detections)
        );
    }
    if let Some(h) = held_out {
        println!(
            "held out: {} images, {} objects: recall@0.5 {:.3} ({:.2} false/image) all detections, {:.3} ({:.2}) at p >= 0.5; {:.3} s/image",
            h.images,
            h.objects,
            h.recall_all,
            h.false_per_image_all,
            h.recall_p50,
            h.false_per_image_p50,
            h.seconds_per_image
        );
    }
    println!(
        "trained in {train_s:.1} s; wrote {} and {}",
        out.display(),
        json.display()
    );
}

/// `--model dpm`: part models on top of the trained root detector `model` (same split and
/// seed), both written to `--out` (kind `dpm`), a per-category table printed and written to
/// MODEL.json.
fn run_dpm(
    images: &[camsim::vision::detect::crops::LabelledImage],
    model: &DetectorModel,
    args: &TrainArgs,
    read_s: f64,
    root_s: f64,
) -> Result<()> {
    use camsim::vision::detect::latent::{LatentOptions, train_part_models};
    let t = Instant::now();
    let trained = train_part_models(images, model, &LatentOptions::default(), args.val_fraction, args.seed)?;
    let parts_s = t.elapsed().as_secs_f64();
    let part_models: Vec<_> = trained.iter().map(|(m, _)| m.clone()).collect();
    camsim::vision::detect::model_io::save_dpm(&args.out, model, &part_models)?;
    println!(
        "{:<20} {:>6} {:>6} {:>8} {:>8} {:>9}",
        "model", "parts", "dims", "pos", "dropped", "seconds"
    );
    let mut cats = Vec::new();
    for (m, r) in &trained {
        let last = r.rounds.last();
        let (pos, dropped) = last.map_or((0, 0), |l| (l.positives, l.dropped));
        println!(
            "{:<20} {:>6} {:>6} {:>8} {:>8} {:>9.1}",
            model_key(&m.name, m.component),
            r.parts,
            r.dims,
            pos,
            dropped,
            r.seconds
        );
        let rounds: Vec<serde_json::Value> = r
            .rounds
            .iter()
            .map(|l| {
                serde_json::json!({"positives": l.positives, "dropped": l.dropped,
                    "mined_negatives": l.mined_negatives, "negatives": l.negatives, "seconds": l.seconds})
            })
            .collect();
        cats.push(serde_json::json!({
            "category": m.name,
            "component": m.component,
            "window_cells": [m.shape.w_cells, m.shape.h_cells],
            "parts": r.parts,
            "part_blocks": m.parts.iter().map(|p| [p.filter.w_blocks, p.filter.h_blocks]).collect::<Vec<_>>(),
            "dims": r.dims,
            "platt": {"a": m.platt.a, "b": m.platt.b},
            "rounds": rounds,
            "seconds": r.seconds,
        }));
    }
    let mut summary = summary_json(model, images.len(), read_s, root_s, args, None);
    summary["model"] = serde_json::json!("dpm");
    summary["root_train_seconds"] = serde_json::json!(root_s);
    summary["parts_train_seconds"] = serde_json::json!(parts_s);
    summary["part_models"] = serde_json::Value::Array(cats);
    let json_path = args.out.with_extension("json");
    let text = serde_json::to_string_pretty(&summary).expect("JSON values serialise");
    std::fs::write(&json_path, text + "\n").map_err(|e| Error::io(&json_path, e))?;
    println!(
        "root trained in {root_s:.1} s, parts in {parts_s:.1} s; wrote {} and {}",
        args.out.display(),
        json_path.display()
    );
    Ok(())
}
