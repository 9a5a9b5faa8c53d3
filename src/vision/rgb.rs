//! The colour image that HOG and the window detectors work on: three f32 planes interleaved,
//! row-major, and the resampling a detector needs (an antialiased resize for the image
//! pyramid, a box crop resized to the window for training crops).
//!
//! Values are the file's stored values scaled to `[0, 1]` (an 8-bit value `v` reads as
//! `v / 255`), with no sRGB decoding: HOG works on the stored values, as Dalal & Triggs
//! (2005) and scikit-image's `hog` do. Pixel `(x, y)` has its centre at `(x, y)` (DESIGN.md);
//! boxes handed to [`RgbImage32::crop_resized`] are in COCO corner coordinates, where the
//! top-left pixel's top-left corner is `(0, 0)`, so camsim `x` = COCO `x - 0.5`.

use std::path::Path;

use rayon::prelude::*;

use super::gray::GrayImage;
use crate::error::{Error, Result};

/// Output pixels (width x height) from which [`RgbImage32::resize`] and
/// [`RgbImage32::crop_resized`] split their rows over rayon's pool; smaller outputs run on
/// the calling thread (the task overhead would exceed the work).
const PARALLEL_MIN_PIXELS: usize = 160 * 120;

/// An RGB image of f32 values, `width * height` pixels, row-major with row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage32 {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// `[r, g, b]` of pixel `(x, y)` at `data[y * width + x]`, the stored values scaled to
    /// `[0, 1]` (linear in the file's values, not in light).
    pub data: Vec<[f32; 3]>,
}

impl RgbImage32 {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            data: vec![[0.0; 3]; width * height],
        }
    }

    /// An image whose pixel `(x, y)` is `f(x, y)`.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> [f32; 3]) -> Self {
        let mut data = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        Self { width, height, data }
    }

    /// Row-major 8-bit RGB (3 bytes per pixel), each value `v` as `v / 255`. Panics if the
    /// buffer is not `width * height * 3` bytes (a programming error).
    pub fn from_rgb8_raw(width: usize, height: usize, rgb: &[u8]) -> Self {
        assert_eq!(rgb.len(), width * height * 3, "RgbImage32 RGB buffer size");
        let data = rgb
            .chunks_exact(3)
            .map(|p| [p[0] as f32 / 255.0, p[1] as f32 / 255.0, p[2] as f32 / 255.0])
            .collect();
        Self { width, height, data }
    }

    /// A grey image as three equal channels (HOG of it equals HOG of the grey image).
    pub fn from_gray(g: &GrayImage) -> Self {
        Self {
            width: g.width,
            height: g.height,
            data: g.data.iter().map(|&v| [v, v, v]).collect(),
        }
    }

    /// Reads a PNG (or JPEG): 8-bit values as `v / 255`, 16-bit as `v / 65535`, grey files as
    /// three equal channels, alpha dropped. The file is read through
    /// [`crate::input::read_bytes`]: a folder, a pipe or a file over
    /// [`crate::input::BINARY_MAX_BYTES`] is a usage error; an undecodable file is an
    /// [`Error::Input`] naming it (exit code 2).
    pub fn read_png(path: &Path) -> Result<Self> {
        let bytes = crate::input::read_bytes(path, "PNG image", crate::input::BINARY_MAX_BYTES)?;
        let decoded = image::load_from_memory(&bytes).map_err(|e| Error::Input {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot decode the image: {e}"),
        })?;
        let (w, h) = (decoded.width() as usize, decoded.height() as usize);
        let sixteen = matches!(
            decoded.color(),
            image::ColorType::L16 | image::ColorType::La16 | image::ColorType::Rgb16 | image::ColorType::Rgba16
        );
        Ok(if sixteen {
            let raw = decoded.to_rgb16().into_raw();
            let data = raw
                .chunks_exact(3)
                .map(|p| [p[0] as f32 / 65535.0, p[1] as f32 / 65535.0, p[2] as f32 / 65535.0])
                .collect();
            Self {
                width: w,
                height: h,
                data,
            }
        } else {
            Self::from_rgb8_raw(w, h, decoded.to_rgb8().as_raw())
        })
    }

    /// The value at pixel `(x, y)` (panics outside the image).
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.data[y * self.width + x]
    }

    /// Sets pixel `(x, y)`.
    #[inline]
    pub fn set(&mut self, x: usize, y: usize, value: [f32; 3]) {
        self.data[y * self.width + x] = value;
    }

    /// Row `y`.
    #[inline]
    pub fn row(&self, y: usize) -> &[[f32; 3]] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// The image resized to `width` x `height` pixels, the image's extent mapped onto the
    /// output's (pixel corners to corners: output pixel `u` samples input
    /// `x = (u + 0.5) * w_in / w_out - 0.5`). Each axis is shrunk with a Gaussian prefilter of
    /// `sigma = (1 / s - 1) / 2` input pixels for a scale `s = w_out / w_in < 1`
    /// (scikit-image's `resize(..., anti_aliasing=True)` rule), then sampled bilinearly;
    /// an enlarged axis is sampled bilinearly alone. Edge pixels are replicated outside. An
    /// empty image or a zero output size gives an empty image.
    pub fn resize(&self, width: usize, height: usize) -> Self {
        if self.width == 0 || self.height == 0 || width == 0 || height == 0 {
            return Self::new(width, height);
        }
        let step_x = self.width as f64 / width as f64;
        let step_y = self.height as f64 / height as f64;
        let tx = AxisTaps::new(self.width, width, 0.5 * step_x - 0.5, step_x, false);
        let ty = AxisTaps::new(self.height, height, 0.5 * step_y - 0.5, step_y, false);
        self.resample(&tx, &ty)
    }

    /// The box `[x0, x0 + w] x [y0, y0 + h]` (COCO corner coordinates: the image spans
    /// `[0, width] x [0, height]`) resampled to `out_w` x `out_h` pixels, mirrored left-right
    /// when `flip`. The box may extend past the image: edge pixels are replicated there.
    /// Output pixel `u` samples camsim `x = x0 + (u + 0.5) * w / out_w - 0.5` (before the
    /// flip), with the antialiasing of [`RgbImage32::resize`] when the box shrinks. A box of
    /// non-positive or non-finite size, or an empty image, gives a black image of the output
    /// size.
    #[allow(clippy::too_many_arguments)]
    pub fn crop_resized(&self, x0: f64, y0: f64, w: f64, h: f64, out_w: usize, out_h: usize, flip: bool) -> Self {
        let ok = [x0, y0, w, h].iter().all(|v| v.is_finite()) && w > 0.0 && h > 0.0;
        if !ok || self.width == 0 || self.height == 0 || out_w == 0 || out_h == 0 {
            return Self::new(out_w, out_h);
        }
        let step_x = w / out_w as f64;
        let step_y = h / out_h as f64;
        let tx = AxisTaps::new(self.width, out_w, x0 + 0.5 * step_x - 0.5, step_x, flip);
        let ty = AxisTaps::new(self.height, out_h, y0 + 0.5 * step_y - 0.5, step_y, false);
        self.resample(&tx, &ty)
    }

    /// Separable resampling: rows through `tx`, then columns through `ty`.
    fn resample(&self, tx: &AxisTaps, ty: &AxisTaps) -> Self {
        let (out_w, out_h) = (tx.len(), ty.len());
        let parallel = out_w * out_h >= PARALLEL_MIN_PIXELS;
        // Horizontal pass: every input row that a tap of `ty` reads (all of them, simply).
        let mut mid = vec![[0.0f32; 3]; out_w * self.height];
        let horizontal = |(y, out): (usize, &mut [[f32; 3]])| {
            let row = self.row(y);
            for (u, o) in out.iter_mut().enumerate() {
                *o = tx.apply(u, |i| row[i]);
            }
        };
        if parallel {
            mid.par_chunks_mut(out_w).enumerate().for_each(horizontal);
        } else {
            mid.chunks_mut(out_w).enumerate().for_each(horizontal);
        }
        let mut data = vec![[0.0f32; 3]; out_w * out_h];
        let vertical = |(v, out): (usize, &mut [[f32; 3]])| {
            let taps = ty.taps(v);
            out.fill([0.0; 3]);
            for &(i, wgt) in taps {
                let src = &mid[i * out_w..(i + 1) * out_w];
                for (o, s) in out.iter_mut().zip(src) {
                    o[0] += wgt * s[0];
                    o[1] += wgt * s[1];
                    o[2] += wgt * s[2];
                }
            }
        };
        if parallel {
            data.par_chunks_mut(out_w).enumerate().for_each(vertical);
        } else {
            data.chunks_mut(out_w).enumerate().for_each(vertical);
        }
        Self {
            width: out_w,
            height: out_h,
            data,
        }
    }
}

/// The input taps `(index, weight)` of every output sample along one axis: a Gaussian
/// prefilter (when shrinking) followed by linear interpolation, folded into one kernel per
/// output sample, indices clamped to the line (edge replicated).
struct AxisTaps {
    /// `starts[u]..starts[u + 1]` are output sample `u`'s taps.
    starts: Vec<usize>,
    taps: Vec<(usize, f32)>,
}

impl AxisTaps {
    /// `n_out` samples of a line of `n_in` pixels, sample `u` at input position
    /// `first + u * step` (pixel centres at integers); reversed order when `flip`.
    fn new(n_in: usize, n_out: usize, first: f64, step: f64, flip: bool) -> Self {
        // scikit-image's anti-aliasing sigma for a shrink by `1 / step`.
        let sigma = ((step - 1.0) / 2.0).max(0.0);
        let kernel: Vec<f64> = if sigma < 0.05 {
            vec![1.0]
        } else {
            let r = (3.0 * sigma).ceil() as isize;
            let g: Vec<f64> = (-r..=r).map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp()).collect();
            let total: f64 = g.iter().sum();
            g.into_iter().map(|v| v / total).collect()
        };
        let r = (kernel.len() / 2) as isize;
        let last = n_in as isize - 1;
        let mut starts = Vec::with_capacity(n_out + 1);
        let mut taps = Vec::new();
        for k in 0..n_out {
            let u = if flip { n_out - 1 - k } else { k };
            let p = first + u as f64 * step;
            let i0 = p.floor();
            let f = p - i0;
            let i0 = i0 as isize;
            starts.push(taps.len());
            for (j, &g) in kernel.iter().enumerate() {
                let i = i0 + j as isize - r;
                taps.push((i.clamp(0, last) as usize, (g * (1.0 - f)) as f32));
                if f > 0.0 {
                    taps.push(((i + 1).clamp(0, last) as usize, (g * f) as f32));
                }
            }
        }
        starts.push(taps.len());
        Self { starts, taps }
    }

    /// Output samples.
    fn len(&self) -> usize {
        self.starts.len() - 1
    }

    /// The taps of output sample `u`.
    #[inline]
    fn taps(&self, u: usize) -> &[(usize, f32)] {
        &self.taps[self.starts[u]..self.starts[u + 1]]
    }

    /// Output sample `u` of the line read by `at`.
    #[inline]
    fn apply(&self, u: usize, at: impl Fn(usize) -> [f32; 3]) -> [f32; 3] {
        let mut acc = [0.0f32; 3];
        for &(i, w) in self.taps(u) {
            let p = at(i);
            acc[0] += w * p[0];
            acc[1] += w * p[1];
            acc[2] += w * p[2];
        }
        acc
    }
}

#[cfg(test)]
#[path = "rgb_tests.rs"]
mod tests;
