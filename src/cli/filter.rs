//! `camsim filter`: applies one of the vision filters to an image and writes the result as a
//! single-channel float EXR, so the filters can be looked at and checked against other tools
//! (scripts/opencv_check.py compares them with OpenCV's). The filters live in
//! [`camsim::vision::filter`] and its siblings.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use camsim::error::{Error, Result};
use camsim::image::Image;
use camsim::image::io::write_exr;
use camsim::vision::filter;
use camsim::vision::gray::{Border, GrayImage};

/// The filters `camsim filter` applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FilterOp {
    /// Gaussian blur of standard deviation --sigma-px (radius ceil(3 sigma)).
    Gaussian,
    /// Mean over a (2 r + 1)^2 window, r = --radius-px.
    Box,
    /// Median over a (2 r + 1)^2 window, r = --radius-px.
    Median,
    /// Sobel x derivative (3x3, unnormalised: gain 8).
    SobelX,
    /// Sobel y derivative (3x3, unnormalised: gain 8).
    SobelY,
    /// Gradient magnitude of the Sobel derivatives.
    SobelMagnitude,
}

/// Arguments of `camsim filter`.
#[derive(Debug, Args)]
pub struct FilterArgs {
    /// The filter.
    #[arg(value_enum)]
    pub op: FilterOp,
    /// Input image (PNG or JPEG; colour is turned to grey as OpenCV's IMREAD_GRAYSCALE does).
    #[arg(long)]
    pub input: PathBuf,
    /// Output: a one-channel (`Y`) float EXR, grey levels scaled so that 8-bit level g is g / 255.
    #[arg(long)]
    pub output: PathBuf,
    /// Gaussian standard deviation, pixels.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub sigma_px: f32,
    /// Window radius, pixels (box and median).
    #[arg(long, default_value_t = 1)]
    pub radius_px: usize,
    /// Worker threads (default: all cores). Output is identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
}

/// Runs `camsim filter`.
pub fn run(args: &FilterArgs) -> Result<()> {
    if !(args.sigma_px.is_finite() && args.sigma_px > 0.0 && args.sigma_px <= 100.0) {
        return Err(Error::Usage(format!(
            "--sigma-px {}: expected a number in (0, 100]",
            args.sigma_px
        )));
    }
    if args.radius_px > 100 {
        return Err(Error::Usage(format!(
            "--radius-px {}: expected 0 ... 100",
            args.radius_px
        )));
    }
    let image = GrayImage::load(&args.input)?;
    let border = Border::Reflect101;
    let pool = super::thread_pool(args.threads)?;
    let out = pool.install(|| match args.op {
        FilterOp::Gaussian => filter::gaussian_blur(&image, args.sigma_px, border),
        FilterOp::Box => filter::box_filter(&image, args.radius_px, border),
        FilterOp::Median => camsim::vision::median::median_filter(
            &image,
            &camsim::vision::median::MedianOptions {
                radius_px: args.radius_px,
                ..Default::default()
            },
        ),
        FilterOp::SobelX => filter::sobel(&image, border).0,
        FilterOp::SobelY => filter::sobel(&image, border).1,
        FilterOp::SobelMagnitude => {
            let (gx, gy) = filter::sobel(&image, border);
            filter::magnitude_orientation(&gx, &gy).0
        }
    });
    let mut exr = Image::new(out.width as u32, out.height as u32);
    exr.push_channel("Y", out.data);
    write_exr(&args.output, &exr)?;
    println!("wrote {}", args.output.display());
    Ok(())
}
