//! The camsim side of `bench/opencv_speed.py`: times each vision algorithm on one image and
//! writes the median seconds per operation as JSON, for the script to set beside OpenCV's
//! timings of the same operations on the same image, in one run.
//!
//! `cargo bench --bench vision_speed -- --image IMG.png --json OUT.json [--runs N]`
//! (without --image it times a 640 x 480 synthetic texture). Threads: rayon's default (all
//! cores), or `RAYON_NUM_THREADS`.
//!
//! `--tracking [--image2 NEXT.png]` times the tracking and dense-flow ops instead, from
//! `--image` to `--image2` (default: the image shifted by (7, 3) px), for
//! `bench/opencv_tracking_speed.py`:
//!
//! * `good_features`: [`good_features_to_track`], default options (400 features, quality
//!   0.01, 7 px apart);
//! * `klt`: [`track_sequence`] over the pair with `reseed: false` (its own 400 Shi-Tomasi
//!   seeds, 4-level pyramids of both frames, pyramidal LK 15 x 15, forward-backward check,
//!   affine appearance check); `klt_no_appearance`: the same without the appearance check
//!   (OpenCV's recipe: seeds, LK forward and back);
//! * `dense_lk`: [`dense_lucas_kanade`], `horn_schunck`: [`horn_schunck`], default options.

use std::time::Instant;

/// The allocator of the `camsim` binary (see src/main.rs), so the timings are the CLI's.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use camsim::geometry::Homography;
use camsim::vision::dense_lk::{DenseLkOptions, dense_lucas_kanade};
use camsim::vision::good_features::{GoodFeaturesOptions, good_features_to_track};
use camsim::vision::gray::{Border, GrayImage};
use camsim::vision::horn_schunck::{HornSchunckOptions, horn_schunck};
use camsim::vision::klt::{KltOptions, track_sequence};
use camsim::vision::{canny, filter, harris, hough, matching, median, ransac, sift, template};

/// A timer of one named operation: `(op, runs, work)` to median seconds (NaN when skipped).
type Timer<'a> = &'a dyn Fn(&str, usize, &mut dyn FnMut()) -> f64;

/// Keeps a result alive so the optimiser cannot drop the work.
fn keep<T>(value: T) {
    std::hint::black_box(value);
}

fn median_seconds(runs: usize, f: &mut dyn FnMut()) -> f64 {
    f(); // warm-up
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[t.len() / 2]
}

fn synthetic(width: usize, height: usize) -> GrayImage {
    // A smooth random texture: sums of sinusoids at incommensurate frequencies.
    GrayImage::from_fn(width, height, |x, y| {
        let (x, y) = (x as f32, y as f32);
        let v = (0.031 * x + 0.017 * y).sin()
            + (0.053 * x - 0.041 * y).sin() * 0.7
            + (0.11 * x + 0.09 * y).sin() * 0.4
            + ((0.007 * x * y).sin() * 0.3);
        0.5 + 0.2 * v
    })
}

/// The `--tracking` ops (module docs) from `a` to `b`.
fn tracking_ops(a: &GrayImage, b: &GrayImage, runs: usize, time: Timer<'_>) -> Vec<(&'static str, f64)> {
    let features = GoodFeaturesOptions::default();
    let pair = [a.clone(), b.clone()];
    let klt = KltOptions {
        reseed: false,
        ..KltOptions::default()
    };
    let plain = KltOptions {
        appearance: None,
        ..klt
    };
    let (lk, hs) = (DenseLkOptions::default(), HornSchunckOptions::default());
    vec![
        (
            "good_features",
            time("good_features", runs, &mut || {
                keep(good_features_to_track(a, &features, &[]))
            }),
        ),
        ("klt", time("klt", runs, &mut || keep(track_sequence(&pair, &klt)))),
        (
            "klt_no_appearance",
            time("klt_no_appearance", runs, &mut || keep(track_sequence(&pair, &plain))),
        ),
        (
            "dense_lk",
            time("dense_lk", runs, &mut || keep(dense_lucas_kanade(a, b, &lk))),
        ),
        (
            "horn_schunck",
            time("horn_schunck", runs, &mut || keep(horn_schunck(a, b, &hs))),
        ),
    ]
}

/// Prints the timings and writes them as JSON to `path` (when given).
fn report(image: &GrayImage, runs: usize, ops: &[(&str, f64)], path: Option<String>) {
    let json = format!(
        "{{\"image\": [{}, {}], \"threads\": {}, \"runs\": {runs}, \"ops\": {{{}}}}}",
        image.width,
        image.height,
        rayon::current_num_threads(),
        ops.iter()
            .map(|(k, v)| format!("\"{k}\": {v:.6e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for (k, v) in ops {
        println!("{k:>20}: {:9.3} ms", v * 1e3);
    }
    if let Some(path) = path {
        std::fs::write(&path, &json).unwrap_or_else(|e| {
            eprintln!("error: {path}: {e}");
            std::process::exit(1)
        });
        println!("wrote {path}");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let runs: usize = value("--runs").and_then(|v| v.parse().ok()).unwrap_or(10);
    // `--only OP` times that operation alone (e.g. under `perf record`).
    let only = value("--only");
    let wanted = |op: &str| only.as_deref().is_none_or(|o| o == op);
    let median_seconds =
        |op: &str, runs: usize, f: &mut dyn FnMut()| if wanted(op) { median_seconds(runs, f) } else { f64::NAN };
    let image = match value("--image") {
        Some(p) => GrayImage::load(std::path::Path::new(&p)).unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(2)
        }),
        None => synthetic(640, 480),
    };
    // The second image of the matching ops: the same image shifted by 7 px and 3 px.
    let shifted = GrayImage::from_fn(image.width, image.height, |x, y| {
        image.get(x.saturating_sub(7), y.saturating_sub(3))
    });
    if args.iter().any(|a| a == "--tracking") {
        let next = match value("--image2") {
            Some(p) => GrayImage::load(std::path::Path::new(&p)).unwrap_or_else(|e| {
                eprintln!("error: {e}");
                std::process::exit(2)
            }),
            None => shifted,
        };
        if (next.width, next.height) != (image.width, image.height) {
            eprintln!(
                "error: --image2 is {}x{}, --image {}x{}",
                next.width, next.height, image.width, image.height
            );
            std::process::exit(2)
        }
        let ops = tracking_ops(&image, &next, runs, &median_seconds);
        report(&image, runs, &ops, value("--json"));
        return;
    }
    let b = Border::Reflect101;
    let mut ops: Vec<(&str, f64)> = Vec::new();
    ops.push((
        "gaussian_sigma2",
        median_seconds("gaussian_sigma2", runs, &mut || {
            keep(filter::gaussian_blur(&image, 2.0, b))
        }),
    ));
    ops.push((
        "sobel_xy",
        median_seconds("sobel_xy", runs, &mut || keep(filter::sobel(&image, b))),
    ));
    for (name, r) in [("median5", 2usize), ("median15", 7)] {
        let o = median::MedianOptions {
            radius_px: r,
            ..Default::default()
        };
        ops.push((
            name,
            median_seconds(name, runs, &mut || keep(median::median_filter(&image, &o))),
        ));
    }
    let co = canny::CannyOptions::default();
    ops.push((
        "canny",
        median_seconds("canny", runs, &mut || keep(canny::canny(&image, &co))),
    ));
    // Canny's stages, to see where its time goes.
    let (cgx, cgy) = canny::gaussian_gradient(&image, co.sigma_px, b);
    ops.push((
        "canny_gradient",
        median_seconds("canny_gradient", runs, &mut || {
            keep(canny::gaussian_gradient(&image, co.sigma_px, b))
        }),
    ));
    ops.push((
        "canny_nms",
        median_seconds("canny_nms", runs, &mut || {
            keep(canny::non_maximum_suppression(&cgx, &cgy))
        }),
    ));
    let soft = canny::non_maximum_suppression(&cgx, &cgy);
    ops.push((
        "canny_hysteresis",
        median_seconds("canny_hysteresis", runs, &mut || {
            keep(canny::hysteresis(&soft, co.low_threshold, co.high_threshold))
        }),
    ));
    let ho = harris::HarrisOptions::default();
    ops.push((
        "harris",
        median_seconds("harris", runs, &mut || keep(harris::detect_keypoints(&image, &ho))),
    ));
    let so = sift::SiftOptions::default();
    ops.push((
        "sift",
        median_seconds("sift", runs, &mut || keep(sift::sift(&image, &so))),
    ));
    let fa = sift::sift(&image, &so);
    let fb = sift::sift(&shifted, &so);
    let da: Vec<&[f32]> = fa.iter().map(|f| &f.descriptor[..]).collect();
    let db: Vec<&[f32]> = fb.iter().map(|f| &f.descriptor[..]).collect();
    let mo = matching::MatchOptions::default();
    ops.push((
        "match",
        median_seconds("match", runs, &mut || keep(matching::match_descriptors(&da, &db, &mo))),
    ));
    let pairs: Vec<ransac::PointMatch> = matching::match_descriptors(&da, &db, &mo)
        .iter()
        .map(|m| ransac::PointMatch {
            src: fa[m.query].keypoint.position_px.as_dvec2(),
            dst: fb[m.train].keypoint.position_px.as_dvec2(),
        })
        .collect();
    let ro = ransac::RansacOptions::default();
    ops.push((
        "ransac_homography",
        median_seconds("ransac_homography", runs, &mut || {
            keep(ransac::ransac::<Homography>(&pairs, &ro))
        }),
    ));
    let edges = canny::canny(&image, &co);
    let hl = hough::HoughOptions::default();
    ops.push((
        "hough_lines",
        median_seconds("hough_lines", runs, &mut || keep(hough::hough_lines(&edges, &hl))),
    ));
    let (tx, ty) = (image.width / 2 - 15, image.height / 2 - 15);
    let patch = GrayImage::from_fn(31, 31, |x, y| image.get(tx + x, ty + y));
    let zncc = template::MatchMethod::ZeroMeanNormalisedCorrelation;
    ops.push((
        "template",
        median_seconds("template", runs, &mut || {
            keep(template::match_template(&shifted, &patch, zncc))
        }),
    ));
    let to = template::TemplateMatchOptions::default();
    ops.push((
        "template_pyramid",
        median_seconds("template_pyramid", runs, &mut || {
            keep(template::best_match(&shifted, &patch, &to))
        }),
    ));

    report(&image, runs, &ops, value("--json"));
}
