//! `camsim hog`: the HOG descriptor of a whole image ([`camsim::vision::hog`]) written as a
//! NumPy `.npy` array in scikit-image's `feature_vector=False` layout, so that
//! scripts/hog_check.py can compare it with `skimage.feature.hog`; with `--repeat`, a timing
//! of the feature computation (bench/hog_speed.py).

use std::io::Cursor;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use ndarray_npy::WriteNpyExt;

use camsim::error::{Error, Result};
use camsim::vision::hog::{HogFeatureMap, HogOptions};
use camsim::vision::rgb::RgbImage32;

/// Arguments of `camsim hog`.
#[derive(Debug, Args)]
pub struct HogArgs {
    /// Input image (PNG or JPEG; 8-bit values read as v / 255, no sRGB decoding).
    pub image: PathBuf,
    /// Output: float32 .npy of shape (n_blocks_row, n_blocks_col, b, b, orientations),
    /// b = 2 cells per block side (skimage.feature.hog with feature_vector=False).
    #[arg(long)]
    pub out: PathBuf,
    /// scikit-image's hard binning (no trilinear interpolation), to compare with it.
    #[arg(long)]
    pub no_interpolation: bool,
    /// Cell side, pixels.
    #[arg(long, default_value_t = 8)]
    pub cell_px: usize,
    /// Compute the features N more times and print the mean time per image, ms (the image
    /// already decoded: the feature computation alone, as the benchmarks time skimage's).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub repeat: Option<u32>,
    /// Worker threads (default: all cores). Output is identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
}

/// Runs `camsim hog`.
pub fn run(args: &HogArgs) -> Result<()> {
    let opts = HogOptions {
        cell_px: args.cell_px,
        interpolate: !args.no_interpolation,
        ..Default::default()
    };
    if !(1..=256).contains(&args.cell_px) {
        return Err(Error::Usage(format!("--cell-px {}: expected 1 ... 256", args.cell_px)));
    }
    // The default 64 x 128 window is irrelevant to a whole-image descriptor: validate the
    // rest with a window of one block.
    HogOptions {
        window_px: [opts.block_cells * opts.cell_px; 2],
        ..opts.clone()
    }
    .validate()?;
    let image = RgbImage32::read_png(&args.image)?;
    let block_px = opts.block_cells * opts.cell_px;
    if image.width < block_px || image.height < block_px {
        return Err(Error::Input {
            file: args.image.clone(),
            line: 0,
            column: 0,
            message: format!(
                "{} x {} px is smaller than one HOG block ({block_px} x {block_px} px)",
                image.width, image.height
            ),
        });
    }
    let pool = super::thread_pool(args.threads)?;
    let map = pool.install(|| HogFeatureMap::compute(&image, &opts));
    if let Some(n) = args.repeat {
        let start = Instant::now();
        pool.install(|| {
            for _ in 0..n {
                std::hint::black_box(HogFeatureMap::compute(std::hint::black_box(&image), &opts));
            }
        });
        let ms = start.elapsed().as_secs_f64() * 1e3 / n as f64;
        println!(
            "hog: {} x {} px, {} x {} blocks, {} threads: {ms:.3} ms per image (mean of {n})",
            image.width,
            image.height,
            map.blocks_x,
            map.blocks_y,
            pool.current_num_threads()
        );
    }
    let b = opts.block_cells;
    let shape = (map.blocks_y, map.blocks_x, b, b, opts.orientations);
    let encode = |message: String| Error::Encode {
        path: args.out.clone(),
        message,
    };
    let array = ndarray::Array::from_shape_vec(shape, map.data).map_err(|e| encode(e.to_string()))?;
    let mut bytes = Cursor::new(Vec::new());
    array
        .write_npy(&mut bytes)
        .map_err(|e| encode(format!("cannot encode .npy: {e}")))?;
    camsim::image::io::write_atomic(&args.out, bytes.get_ref())?;
    println!("wrote {}", args.out.display());
    Ok(())
}
