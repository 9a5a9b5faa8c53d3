//! The grey image every vision algorithm works on: one f32 plane, row-major, and the border
//! modes that say what lies outside it.
//!
//! Values are grey levels scaled to `[0, 1]` (an 8-bit level `g` reads as `g / 255`), so
//! thresholds are stated on that scale. Pixel `(x, y)` has its centre at `(x, y)`: the
//! top-left pixel's centre is `(0, 0)`, x to the right, y down, as in OpenCV and DESIGN.md.

use std::path::Path;

use crate::error::{Error, Result};

/// What a filter reads outside the image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Border {
    /// `gfedcb|abcdefgh|gfedcba`: mirrored without repeating the edge pixel (OpenCV's
    /// `BORDER_REFLECT_101`, its default).
    #[default]
    Reflect101,
    /// `fedcba|abcdefgh|hgfedcb`: mirrored, the edge pixel repeated (`BORDER_REFLECT`).
    Reflect,
    /// `aaaaaa|abcdefgh|hhhhhhh`: the edge pixel repeated (`BORDER_REPLICATE`).
    Replicate,
    /// `cdefgh|abcdefgh|abcdefg`: the image tiled (`BORDER_WRAP`).
    Wrap,
    /// A constant grey level outside (`BORDER_CONSTANT`).
    Constant(f32),
}

impl Border {
    /// The in-image index that index `i` of a line of `n` pixels reads, or `None` for a
    /// [`Border::Constant`] border (read the constant). `n` must be at least 1.
    #[inline]
    pub fn index(self, i: isize, n: usize) -> Option<usize> {
        let n_i = n as isize;
        if (0..n_i).contains(&i) {
            return Some(i as usize);
        }
        match self {
            Border::Constant(_) => None,
            Border::Replicate => Some(i.clamp(0, n_i - 1) as usize),
            Border::Wrap => Some(i.rem_euclid(n_i) as usize),
            Border::Reflect | Border::Reflect101 => {
                if n == 1 {
                    return Some(0);
                }
                // Period of the mirrored sequence: 2n (reflect) or 2n - 2 (reflect-101).
                let (period, shift) = match self {
                    Border::Reflect => (2 * n_i, 0),
                    _ => (2 * n_i - 2, 1),
                };
                let m = i.rem_euclid(period);
                Some(if m < n_i { m } else { period - m - 1 + shift } as usize)
            }
        }
    }
}

/// A single-channel f32 image, `width * height` values, row-major with row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct GrayImage {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Grey levels, `data[y * width + x]`.
    pub data: Vec<f32>,
}

impl GrayImage {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            data: vec![0.0; width * height],
        }
    }

    /// An image whose pixel `(x, y)` is `f(x, y)`.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> f32) -> Self {
        let mut data = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        Self { width, height, data }
    }

    /// Wraps a row-major buffer (panics if its length is not `width * height`: a programming
    /// error).
    pub fn from_vec(width: usize, height: usize, data: Vec<f32>) -> Self {
        assert_eq!(data.len(), width * height, "GrayImage buffer size");
        Self { width, height, data }
    }

    /// The value at pixel `(x, y)` (panics outside the image).
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> f32 {
        self.data[y * self.width + x]
    }

    /// Sets pixel `(x, y)`.
    #[inline]
    pub fn set(&mut self, x: usize, y: usize, value: f32) {
        self.data[y * self.width + x] = value;
    }

    /// Row `y`.
    #[inline]
    pub fn row(&self, y: usize) -> &[f32] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// The value at integer position `(x, y)`, which may lie outside, read through `border`.
    #[inline]
    pub fn get_border(&self, x: isize, y: isize, border: Border) -> f32 {
        match (border.index(x, self.width), border.index(y, self.height)) {
            (Some(x), Some(y)) => self.get(x, y),
            _ => match border {
                Border::Constant(c) => c,
                _ => unreachable!("only a constant border reads outside"),
            },
        }
    }

    /// Bilinear interpolation at the continuous position `(x, y)` (pixel centres at integers),
    /// edge pixels replicated outside.
    #[inline]
    pub fn sample_bilinear(&self, x: f32, y: f32) -> f32 {
        let x = x.clamp(0.0, (self.width - 1) as f32);
        let y = y.clamp(0.0, (self.height - 1) as f32);
        let x0 = x.floor() as usize;
        let y0 = y.floor() as usize;
        let x1 = (x0 + 1).min(self.width - 1);
        let y1 = (y0 + 1).min(self.height - 1);
        let fx = x - x0 as f32;
        let fy = y - y0 as f32;
        let top = self.get(x0, y0) * (1.0 - fx) + self.get(x1, y0) * fx;
        let bottom = self.get(x0, y1) * (1.0 - fx) + self.get(x1, y1) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// The largest difference between two images of the same size, `max |self - other|`
    /// over all pixels (the L-infinity norm of the difference, OpenCV's
    /// `cv::norm(a, b, NORM_INF)`); 0 for empty images, NaN if any pixel difference is NaN.
    /// Panics if the sizes differ, as `cv::norm` asserts equal sizes (a programming error).
    pub fn max_abs_diff(&self, other: &GrayImage) -> f32 {
        assert_eq!(
            (self.width, self.height),
            (other.width, other.height),
            "max_abs_diff: images of different sizes"
        );
        crate::math::max_abs_diff(&self.data, &other.data)
    }

    /// The image with `f` applied to every value.
    pub fn map(&self, f: impl Fn(f32) -> f32) -> Self {
        Self {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(|&v| f(v)).collect(),
        }
    }

    /// Grey from 8-bit sRGB-encoded RGB, as OpenCV's `imread(..., IMREAD_GRAYSCALE)` and
    /// `cvtColor(BGR2GRAY)` compute it: `Y' = 0.299 R' + 0.587 G' + 0.114 B'` on the encoded
    /// values (ITU-R BT.601) in OpenCV's 14-bit fixed point, rounded to 8 bits, then `/ 255`.
    /// So camsim and OpenCV start from the same grey levels.
    pub fn from_rgb8(width: usize, height: usize, rgb: &[u8]) -> Self {
        assert_eq!(rgb.len(), width * height * 3, "RGB buffer size");
        let data = rgb
            .chunks_exact(3)
            .map(|p| {
                let y = (p[0] as u32 * 4899 + p[1] as u32 * 9617 + p[2] as u32 * 1868 + (1 << 13)) >> 14;
                y as f32 / 255.0
            })
            .collect();
        Self { width, height, data }
    }

    /// Reads a PNG or JPEG as grey: colour through [`GrayImage::from_rgb8`], 8-bit grey as
    /// `g / 255`, 16-bit grey as `g / 65535`. The file is read through
    /// [`crate::input::read_bytes`]: a folder, a pipe, a device or a file over
    /// [`crate::input::BINARY_MAX_BYTES`] is a usage error (exit code 2).
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = crate::input::read_bytes(path, "PNG or JPEG image", crate::input::BINARY_MAX_BYTES)?;
        let decoded = image::load_from_memory(&bytes).map_err(|e| Error::Input {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot decode the image: {e}"),
        })?;
        let (w, h) = (decoded.width() as usize, decoded.height() as usize);
        Ok(match decoded {
            image::DynamicImage::ImageLuma8(g) => {
                Self::from_vec(w, h, g.into_raw().into_iter().map(|v| v as f32 / 255.0).collect())
            }
            image::DynamicImage::ImageLuma16(g) => {
                Self::from_vec(w, h, g.into_raw().into_iter().map(|v| v as f32 / 65535.0).collect())
            }
            other => Self::from_rgb8(w, h, other.to_rgb8().as_raw()),
        })
    }

    /// The image as 8-bit grey levels, `round(255 v)` clamped to `[0, 255]`.
    pub fn to_luma8(&self) -> Vec<u8> {
        self.data
            .iter()
            .map(|&v| (v * 255.0).round().clamp(0.0, 255.0) as u8)
            .collect()
    }

    /// Writes the image as an 8-bit grey PNG ([`GrayImage::to_luma8`]), atomically.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let mut bytes = Vec::new();
        let encoder = image::codecs::png::PngEncoder::new(&mut bytes);
        image::ImageEncoder::write_image(
            encoder,
            &self.to_luma8(),
            self.width as u32,
            self.height as u32,
            image::ExtendedColorType::L8,
        )
        .map_err(|e| Error::Encode {
            path: path.to_path_buf(),
            message: format!("cannot encode PNG: {e}"),
        })?;
        crate::image::io::write_atomic(path, &bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn border_modes_match_opencv_patterns() {
        // OpenCV's documentation patterns for a line "abcdefgh" (n = 8).
        let read = |b: Border, i: isize| b.index(i, 8).map(|k| (b'a' + k as u8) as char);
        let left = |b: Border| (-6..0).map(|i| read(b, i).unwrap()).collect::<String>();
        let right = |b: Border| (8..15).map(|i| read(b, i).unwrap()).collect::<String>();
        assert_eq!(left(Border::Reflect101), "gfedcb");
        assert_eq!(right(Border::Reflect101), "gfedcba");
        assert_eq!(left(Border::Reflect), "fedcba");
        assert_eq!(right(Border::Reflect), "hgfedcb");
        assert_eq!(left(Border::Replicate), "aaaaaa");
        assert_eq!(right(Border::Replicate), "hhhhhhh");
        assert_eq!(left(Border::Wrap), "cdefgh");
        assert_eq!(right(Border::Wrap), "abcdefg");
        assert_eq!(Border::Constant(0.5).index(-1, 8), None);
        // Far outside, reflect-101 keeps bouncing: period 14.
        assert_eq!(Border::Reflect101.index(-20, 8), Border::Reflect101.index(8, 8));
        assert_eq!(Border::Reflect101.index(5, 1), Some(0));
    }

    #[test]
    fn bilinear_hits_pixel_centres_and_interpolates_between() {
        let img = GrayImage::from_fn(3, 2, |x, y| (x + 10 * y) as f32);
        assert_eq!(img.sample_bilinear(2.0, 1.0), 12.0);
        assert!((img.sample_bilinear(0.5, 0.5) - 5.5).abs() < 1e-6);
        assert_eq!(img.sample_bilinear(-3.0, 0.0), 0.0);
    }

    #[test]
    fn grey_from_rgb_is_opencvs_bt601() {
        // cv2.cvtColor(np.uint8([[[B, G, R]]]), COLOR_BGR2GRAY) for (R, G, B) = (200, 100, 50): 124.
        let g = GrayImage::from_rgb8(1, 1, &[200, 100, 50]);
        assert_eq!(g.to_luma8(), vec![124]);
        assert_eq!(GrayImage::from_rgb8(1, 1, &[255, 255, 255]).data, vec![1.0]);
    }

    #[test]
    fn max_abs_diff_is_the_largest_pixel_difference() {
        let a = GrayImage::from_fn(3, 2, |x, y| (x + 10 * y) as f32);
        let mut b = a.clone();
        assert_eq!(a.max_abs_diff(&b), 0.0);
        b.set(1, 1, 11.0 - 0.75);
        b.set(2, 0, 2.5);
        assert_eq!((a.max_abs_diff(&b), b.max_abs_diff(&a)), (0.75, 0.75));
    }

    #[test]
    #[should_panic(expected = "different sizes")]
    fn max_abs_diff_panics_on_different_sizes() {
        GrayImage::new(3, 2).max_abs_diff(&GrayImage::new(2, 3));
    }
}
