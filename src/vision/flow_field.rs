//! A dense optical-flow field: one displacement per pixel of the first image, the output of
//! [`crate::vision::dense_lk`] and [`crate::vision::horn_schunck`].
//!
//! **Convention** (Middlebury's, Baker et al. 2011, and DESIGN.md's pixels): pixel `(x, y)` of
//! image A, centre at `(x, y)` with the top-left pixel's centre at `(0, 0)`, x right, y down, is
//! found at `(x + du, y + dv)` in image B. `du` and `dv` are in pixels (of this field's
//! resolution), `du` positive to the right, `dv` positive downwards, row-major with row 0 at
//! the top: the layout of [`crate::image::flo`].

use std::path::Path;

use rayon::prelude::*;

use super::gray::GrayImage;
use crate::error::Result;

/// A flow field from image A to image B (see the module for the convention).
#[derive(Clone, Debug, PartialEq)]
pub struct FlowField {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Horizontal displacement of each A pixel, pixels, positive right; `du[y * width + x]`.
    pub du: Vec<f32>,
    /// Vertical displacement of each A pixel, pixels, positive down; `dv[y * width + x]`.
    pub dv: Vec<f32>,
}

impl FlowField {
    /// The zero field of `width x height` pixels.
    pub fn zeros(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            du: vec![0.0; width * height],
            dv: vec![0.0; width * height],
        }
    }

    /// The field `(du, dv) = f(x, y)` (pixels) at every pixel centre `(x, y)`.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> (f32, f32)) -> Self {
        let mut field = Self::zeros(width, height);
        for y in 0..height {
            for x in 0..width {
                let (u, v) = f(x, y);
                field.du[y * width + x] = u;
                field.dv[y * width + x] = v;
            }
        }
        field
    }

    /// The displacement at pixel `(x, y)`, pixels (panics outside the field).
    #[inline]
    pub fn get(&self, x: usize, y: usize) -> (f32, f32) {
        let i = y * self.width + x;
        (self.du[i], self.dv[i])
    }

    /// Writes the field as a Middlebury `.flo` file, atomically, through
    /// [`crate::image::flo::write_flo`] (an `Error::Encode` for an empty or over-large field).
    pub fn write_flo(&self, path: &Path) -> Result<()> {
        crate::image::flo::write_flo(path, self.width as u32, self.height as u32, &self.du, &self.dv)
    }

    /// Reads a Middlebury `.flo` file ([`crate::image::flo::read_flo`]), values bit for bit.
    pub fn read_flo(path: &Path) -> Result<Self> {
        let (w, h, du, dv) = crate::image::flo::read_flo(path)?;
        Ok(Self {
            width: w as usize,
            height: h as usize,
            du,
            dv,
        })
    }

    /// The field one pyramid level finer, `width x height` pixels, for coarse-to-fine methods:
    /// fine pixel `(x, y)` reads this field bilinearly at `(x / 2, y / 2)` (edges replicated)
    /// and doubles it, the convention of [`crate::vision::pyramid`] (level `i + 1` pixel
    /// `(x, y)` sits at level `i` pixel `(2x, 2y)`; displacements scale with it). `None` if the
    /// size is not one [`crate::vision::pyramid::pyr_down`] halves to this field's
    /// (`width.div_ceil(2) == self.width`, likewise for the height), or this field is empty.
    pub fn upsample_to(&self, width: usize, height: usize) -> Option<FlowField> {
        if width.div_ceil(2) != self.width || height.div_ceil(2) != self.height || self.du.is_empty() {
            return None;
        }
        let u = GrayImage::from_vec(self.width, self.height, self.du.clone());
        let v = GrayImage::from_vec(self.width, self.height, self.dv.clone());
        let mut out = FlowField::zeros(width, height);
        out.du
            .par_chunks_mut(width)
            .zip(out.dv.par_chunks_mut(width))
            .enumerate()
            .for_each(|(y, (ru, rv))| {
                let cy = y as f32 * 0.5;
                for x in 0..width {
                    let cx = x as f32 * 0.5;
                    ru[x] = 2.0 * u.sample_bilinear(cx, cy);
                    rv[x] = 2.0 * v.sample_bilinear(cx, cy);
                }
            });
        Some(out)
    }

    /// Image B warped back onto A's grid by this field: pixel `(x, y)` of the result is
    /// `b` sampled bilinearly at `(x + du, y + dv)` (edges replicated outside `b`), so with the
    /// true flow the result equals A wherever brightness constancy holds. The result has this
    /// field's size; `b` should have it too.
    pub fn warp_back(&self, b: &GrayImage) -> GrayImage {
        let w = self.width;
        let mut out = GrayImage::new(w, self.height);
        if w == 0 || b.data.is_empty() {
            return out;
        }
        out.data.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
            for (x, o) in row.iter_mut().enumerate() {
                let i = y * w + x;
                *o = b.sample_bilinear(x as f32 + self.du[i], y as f32 + self.dv[i]);
            }
        });
        out
    }

    /// The endpoint error against `truth` at every pixel, `|(du, dv) - (du_t, dv_t)|`, pixels
    /// (Baker et al. 2011's EPE). Panics if the sizes differ (a programming error).
    pub fn endpoint_errors(&self, truth: &FlowField) -> Vec<f32> {
        assert_eq!(
            (self.width, self.height),
            (truth.width, truth.height),
            "flow field sizes"
        );
        (0..self.du.len())
            .map(|i| (self.du[i] - truth.du[i]).hypot(self.dv[i] - truth.dv[i]))
            .collect()
    }

    /// The mean endpoint error (pixels) against `truth` over the pixels at least `margin_px`
    /// from every border (NaN if none). Panics if the sizes differ.
    pub fn mean_epe_inside(&self, truth: &FlowField, margin_px: usize) -> f32 {
        let epe = self.endpoint_errors(truth);
        let (mut sum, mut n) = (0.0f64, 0usize);
        for y in margin_px..self.height.saturating_sub(margin_px) {
            for x in margin_px..self.width.saturating_sub(margin_px) {
                sum += epe[y * self.width + x] as f64;
                n += 1;
            }
        }
        (sum / n as f64) as f32
    }

    /// The largest finite displacement length `sqrt(du^2 + dv^2)`, pixels; `0` if none is finite.
    pub fn max_magnitude(&self) -> f32 {
        self.du
            .iter()
            .zip(&self.dv)
            .map(|(u, v)| u.hypot(*v))
            .filter(|m| m.is_finite())
            .fold(0.0, f32::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flo_round_trip_is_bit_exact() {
        let f = FlowField::from_fn(7, 5, |x, y| (x as f32 * 0.25 - 1.0, -(y as f32) / 3.0));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.flo");
        f.write_flo(&path).unwrap();
        assert_eq!(FlowField::read_flo(&path).unwrap(), f);
    }

    #[test]
    fn upsampling_doubles_a_constant_and_an_affine_field() {
        // A constant (1, -2) at level 1 is (2, -4) at level 0; an affine field u = 0.1 x at
        // level 1 is u = 0.1 x at level 0 too (x doubles, the value doubles): bilinear
        // interpolation is exact on affine functions away from the replicated last column.
        let c = FlowField::from_fn(4, 3, |x, _| (1.0 + 0.1 * x as f32, -2.0));
        let up = c.upsample_to(7, 6).unwrap();
        assert_eq!((up.width, up.height), (7, 6));
        for y in 0..6 {
            for x in 0..7 {
                let (u, v) = up.get(x, y);
                assert!(
                    (u - (2.0 + 0.1 * x as f32)).abs() < 1e-5 && v == -4.0,
                    "({x}, {y}): {u}, {v}"
                );
            }
        }
        assert!(c.upsample_to(9, 6).is_none());
    }

    #[test]
    fn warping_by_the_true_translation_gives_a_back() {
        // B(x) = A(x - (2, 1)) on a linear ramp: warping B by (2, 1) samples A exactly (bilinear
        // is exact on affine images) wherever x + d stays inside B.
        let b = GrayImage::from_fn(8, 6, |x, y| 0.01 * (x as f32 - 2.0) + 0.02 * (y as f32 - 1.0));
        let a = GrayImage::from_fn(8, 6, |x, y| 0.01 * x as f32 + 0.02 * y as f32);
        let f = FlowField::from_fn(8, 6, |_, _| (2.0, 1.0));
        let w = f.warp_back(&b);
        for y in 0..5 {
            for x in 0..6 {
                assert!((w.get(x, y) - a.get(x, y)).abs() < 1e-6);
            }
        }
    }
}
