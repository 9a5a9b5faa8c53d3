//! How the defaults of camsim's line detector (`camsim eval lines`, [`LineDetectorOptions`])
//! were chosen: a grid search over Canny's scale and thresholds, the Hough vote threshold,
//! non-maximum suppression radius and gap limit, scored on a training set of generated datasets, the winner then reported on held-out
//! datasets. The procedure and its figures are in docs/evaluation.md ("How the line
//! detector's defaults were chosen").
//!
//! ```sh
//! for f in scenes/lines/*.toml; do
//!   camsim generate $f --out target/lines/$(basename $f .toml) --quiet
//! done
//! camsim render scenes/eval.toml --out target/lines/eval --quiet
//! cargo bench --profile ci --bench tune_lines -- \
//!   --train target/lines/train_outdoor,target/lines/train_indoor,target/lines/train_noisy,target/lines/train_textured \
//!   --test target/lines/test_boxes,target/lines/test_noisy,target/lines/test_wide,target/lines/test_mixed \
//!   --also target/lines/eval
//! ```
//!
//! The objective is the mean over the training datasets of each dataset's F (counts pooled
//! over its frames), so that no single dataset decides; ties go to the first setting of the
//! grid. The scoring is `camsim eval lines`' own ([`evaluate_lines`] on [`truth_segments`]),
//! and the detector is the one it runs ([`detect_lines_in_edges`]), so the figures printed
//! here are the ones `camsim eval lines` reports. Prints the best settings and the current
//! defaults on every dataset (`--also`: reported, in neither mean's group). Threads: rayon's
//! default (all cores), or `RAYON_NUM_THREADS`.

use std::path::PathBuf;

use camsim::eval::dataset::{EvalDataset, FrameData};
use camsim::eval::lines::{LineDetectorOptions, detect_lines_in_edges, truth_segments};
use camsim::metrics::lines::{LineMatchOptions, evaluate_lines};
use camsim::metrics::pr::PrCounts;
use camsim::vision::canny::{CannyOptions, canny};
use rayon::prelude::*;

/// One point of the grid.
#[derive(Clone, Copy, Debug)]
struct Setting {
    sigma: f32,
    high: f32,
    low_ratio: f32,
    votes: f32,
    nms: usize,
    gap: Option<f32>,
}

impl Setting {
    fn options(&self) -> LineDetectorOptions {
        let mut o = LineDetectorOptions::default();
        o.canny = CannyOptions {
            sigma_px: self.sigma,
            high_threshold: self.high,
            low_threshold: self.high * self.low_ratio,
            ..o.canny
        };
        o.votes_at_320x240 = self.votes;
        o.hough.nms_radius_bins = self.nms;
        o.hough.max_gap_px = self.gap;
        o
    }

    fn of(o: &LineDetectorOptions) -> Setting {
        Setting {
            sigma: o.canny.sigma_px,
            high: o.canny.high_threshold,
            low_ratio: o.canny.low_threshold / o.canny.high_threshold,
            votes: o.votes_at_320x240,
            nms: o.hough.nms_radius_bins,
            gap: o.hough.max_gap_px,
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "sigma {:.1} px, Canny {:.3}/{:.3} grey/px, {:>2} votes at 320x240, NMS radius {}, max gap {}",
            self.sigma,
            self.high * self.low_ratio,
            self.high,
            self.votes,
            self.nms,
            self.gap.map_or("none".to_string(), |g| format!("{g} px"))
        )
    }
}

const SIGMAS: [f32; 4] = [1.0, 1.5, 2.0, 3.0];
const HIGHS: [f32; 7] = [0.01, 0.015, 0.02, 0.03, 0.05, 0.07, 0.1];
const LOW_RATIOS: [f32; 2] = [0.4, 0.5];
const VOTES: [f32; 6] = [15.0, 20.0, 25.0, 30.0, 40.0, 50.0];
const NMS: [usize; 2] = [2, 4];
const GAPS: [Option<f32>; 3] = [None, Some(3.0), Some(6.0)];

/// A dataset's frames, loaded once: `(grey image, truth segments)`.
struct Set {
    name: String,
    frames: Vec<(camsim::vision::gray::GrayImage, Vec<camsim::metrics::lines::Segment>)>,
}

fn load(dir: &str) -> Set {
    let ds = EvalDataset::open(&PathBuf::from(dir)).unwrap_or_else(|e| panic!("{dir}: {e}"));
    let frames = ds
        .frames
        .iter()
        .map(|f| {
            let d = FrameData::load(f).unwrap_or_else(|e| panic!("{}: {e}", f.key));
            let segs = truth_segments(&d);
            (d.gray, segs)
        })
        .collect();
    let name = PathBuf::from(dir)
        .file_name()
        .map_or(dir.to_string(), |n| n.to_string_lossy().into_owned());
    Set { name, frames }
}

/// Pooled counts per setting (grid order) for one dataset.
fn score_grid(set: &Set, grid: &[Setting]) -> Vec<PrCounts> {
    let match_options = LineMatchOptions::default();
    let per_frame: Vec<Vec<PrCounts>> = set
        .frames
        .par_iter()
        .map(|(gray, segs)| {
            let mut out = vec![PrCounts::default(); grid.len()];
            let mut edges_of: Vec<((u32, u32, u32), camsim::vision::gray::GrayImage)> = Vec::new();
            for (k, s) in grid.iter().enumerate() {
                let key = (s.sigma.to_bits(), s.high.to_bits(), s.low_ratio.to_bits());
                let o = s.options();
                let edges = match edges_of.iter().position(|(k2, _)| *k2 == key) {
                    Some(i) => &edges_of[i].1,
                    None => {
                        edges_of.push((key, canny(gray, &o.canny)));
                        &edges_of.last().unwrap().1
                    }
                };
                let lines = detect_lines_in_edges(edges, &o);
                out[k] = evaluate_lines(&lines, segs, &match_options).counts;
            }
            out
        })
        .collect();
    (0..grid.len())
        .map(|k| {
            let mut c = PrCounts::default();
            for f in &per_frame {
                c.add(&f[k]);
            }
            c
        })
        .collect()
}

fn arg_list(args: &[String], flag: &str) -> Vec<String> {
    args.iter()
        .position(|a| a == flag)
        .and_then(|i| args.get(i + 1))
        .map(|v| v.split(',').filter(|s| !s.is_empty()).map(str::to_string).collect())
        .unwrap_or_default()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (train, test, also) = (
        arg_list(&args, "--train"),
        arg_list(&args, "--test"),
        arg_list(&args, "--also"),
    );
    if train.is_empty() {
        eprintln!(
            "usage: cargo bench --profile ci --bench tune_lines -- --train DIR,DIR.. [--test DIR,DIR..] [--also DIR,..]"
        );
        return;
    }
    let mut grid = Vec::new();
    for &sigma in &SIGMAS {
        for &high in &HIGHS {
            for &low_ratio in &LOW_RATIOS {
                for &votes in &VOTES {
                    for &nms in &NMS {
                        for &gap in &GAPS {
                            grid.push(Setting {
                                sigma,
                                high,
                                low_ratio,
                                votes,
                                nms,
                                gap,
                            });
                        }
                    }
                }
            }
        }
    }
    let current = Setting::of(&LineDetectorOptions::default());
    grid.push(current);
    let train: Vec<Set> = train.iter().map(|d| load(d)).collect();
    let scores: Vec<Vec<PrCounts>> = train.iter().map(|s| score_grid(s, &grid)).collect();
    let objective = |k: usize| scores.iter().map(|c| c[k].score().f).sum::<f64>() / scores.len() as f64;
    let mut order: Vec<usize> = (0..grid.len()).collect();
    order.sort_by(|&a, &b| objective(b).total_cmp(&objective(a)).then(a.cmp(&b)));
    println!(
        "{} settings on {} training datasets; best 10 by mean F:",
        grid.len(),
        train.len()
    );
    for &k in order.iter().take(10) {
        println!("  mean F {:.3}  {}", objective(k), grid[k]);
    }
    let best = order[0];
    let chosen = [("best", grid[best]), ("current defaults", current)];
    let test: Vec<Set> = test.iter().map(|d| load(d)).collect();
    let also: Vec<Set> = also.iter().map(|d| load(d)).collect();
    for (label, s) in chosen {
        println!("\n{label}: {s}");
        println!(
            "  {:<16} {:>6} {:>6} {:>7} {:>7} {:>7}",
            "dataset", "truth", "pred", "P", "R", "F"
        );
        let mut means = Vec::new();
        for (part, sets) in [("train", &train), ("test", &test), ("other", &also)] {
            let mut fs = Vec::new();
            for set in sets.iter() {
                let c = score_grid(set, &[s])[0];
                let sc = c.score();
                println!(
                    "  {:<16} {:>6} {:>6} {:>7.3} {:>7.3} {:>7.3}",
                    set.name, c.truth, c.pred, sc.precision, sc.recall, sc.f
                );
                fs.push(sc.f);
            }
            if !fs.is_empty() {
                means.push(format!("{part} mean F {:.3}", fs.iter().sum::<f64>() / fs.len() as f64));
            }
        }
        println!("  {}", means.join(", "));
    }
}
