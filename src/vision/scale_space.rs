//! The Gaussian scale space in octaves used by SIFT (Lowe, "Distinctive Image Features from
//! Scale-Invariant Keypoints", IJCV 60(2), 2004, section 3; OpenCV's `buildGaussianPyramid` and
//! `buildDoGPyramid` in `modules/features2d/src/sift.dispatch.cpp` / `sift.simd.hpp`).
//!
//! Each octave holds `S + 3` Gaussian images of total blur `sigma0 2^(i / S)` (in that octave's
//! pixels) made by incremental blurs, and their `S + 2` differences. The first octave's base is
//! the input (or its x2 image), blurred from the assumed input blur up to `sigma0`; each next
//! octave starts from image `S` of the previous one (blur `2 sigma0`), halved.
//!
//! **Grids stay aligned.** The x2 image has size `(2w - 1) x (2h - 1)` and its pixel `(u, v)`
//! *is* the original point `(u / 2, v / 2)`; halving keeps every second pixel from 0 (size
//! `ceil(w / 2)`). So a point `p` of octave `o` (`o = -1` for the x2 image) is the original point
//! `2^o p`, exactly, in camsim's convention (pixel centres at integers, x right, y down). OpenCV
//! instead resizes with the half-pixel-centre convention (original `= u / 2 - 1/4`) yet scales
//! keypoints by `1/2`, so its upsampled-pyramid keypoints sit 0.25 px right of and below the
//! true position; here there is no such offset. On a `(2^n + 1)`-pixel square every octave grid
//! maps onto itself under 90-degree rotations and flips.
//!
//! Borders: blurs reflect-101 (OpenCV's default); the x2 image and the halving need none.

use rayon::prelude::*;

use super::filter::gaussian_kernel;
use super::gray::{Border, GrayImage};

/// Options of [`gaussian_octaves`]; the defaults are OpenCV's `SIFT` (Lowe's values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleSpaceOptions {
    /// Start from the x2 image (Lowe's section 3.3; OpenCV's `firstOctave = -1`). Default true.
    pub upsample: bool,
    /// Blur of each octave's first image, in that octave's pixels. Default 1.6.
    pub sigma0_px: f32,
    /// Blur the input is assumed to have already, pixels (the x2 image then has twice it).
    /// Default 0.5.
    pub assumed_blur_px: f32,
    /// Scales per octave `S` (`nOctaveLayers`), 1 to 64. Default 3.
    pub scales_per_octave: usize,
    /// Keep at most this many octaves (0: OpenCV's `round(log2(min(w, h)) - 2)`, plus one when
    /// upsampling). Default 0.
    pub max_octaves: usize,
}

impl Default for ScaleSpaceOptions {
    fn default() -> Self {
        Self {
            upsample: true,
            sigma0_px: 1.6,
            assumed_blur_px: 0.5,
            scales_per_octave: 3,
            max_octaves: 0,
        }
    }
}

/// One octave of the scale space.
#[derive(Clone, Debug, PartialEq)]
pub struct Octave {
    /// -1 for the x2 image, 0 for the input resolution, `o` for `2^-o`.
    pub index: i32,
    /// `S + 3` Gaussian images; image `i` has total blur `sigma0 2^(i / S)` octave pixels.
    pub gauss: Vec<GrayImage>,
    /// `S + 2` differences of Gaussians, `dog[i] = gauss[i + 1] - gauss[i]` (grey levels).
    pub dog: Vec<GrayImage>,
}

impl Octave {
    /// The size of one octave pixel in input pixels, `2^index`: octave point `p` is input point
    /// `2^index p`.
    pub fn to_image_scale(&self) -> f32 {
        2f32.powi(self.index)
    }
}

/// Builds the octaves, finest first. Empty for an empty image or invalid options (non-finite or
/// non-positive `sigma0_px`, negative or non-finite `assumed_blur_px`, `scales_per_octave`
/// outside 1 to 64).
pub fn gaussian_octaves(image: &GrayImage, options: &ScaleSpaceOptions) -> Vec<Octave> {
    let (w, h) = (image.width, image.height);
    let o = options;
    let valid = o.sigma0_px.is_finite()
        && o.sigma0_px > 0.0
        && o.assumed_blur_px.is_finite()
        && o.assumed_blur_px >= 0.0
        && (1..=64).contains(&o.scales_per_octave);
    if w == 0 || h == 0 || image.data.len() != w * h || !valid {
        return Vec::new();
    }
    let s = options.scales_per_octave;
    let sigma0 = options.sigma0_px;
    let first: i32 = if options.upsample { -1 } else { 0 };
    let mut n_octaves = ((w.min(h) as f32).log2() - 2.0).round() as i32 - first;
    if options.max_octaves > 0 {
        n_octaves = n_octaves.min(options.max_octaves as i32);
    }
    if n_octaves < 1 {
        return Vec::new();
    }
    // Incremental blurs: image i has total blur sigma0 k^i.
    let k = 2f32.powf(1.0 / s as f32);
    let increments: Vec<f32> = (1..s + 3)
        .map(|i| {
            let prev = sigma0 * k.powi(i as i32 - 1);
            ((prev * k).powi(2) - prev * prev).sqrt()
        })
        .collect();
    let (start, blur_in) = if options.upsample {
        (upsample2(image), 2.0 * options.assumed_blur_px)
    } else {
        (image.clone(), options.assumed_blur_px)
    };
    // OpenCV's floor of 0.1 px when the input is assumed blurrier than sigma0.
    let base = gaussian_blur_4sigma(&start, (sigma0 * sigma0 - blur_in * blur_in).max(0.01).sqrt());
    let mut octaves: Vec<Octave> = Vec::with_capacity(n_octaves as usize);
    for o in 0..n_octaves {
        let first_image = match octaves.last() {
            None => base.clone(),
            Some(prev) => decimate2(&prev.gauss[s]),
        };
        let mut gauss = Vec::with_capacity(s + 3);
        gauss.push(first_image);
        for &sig in &increments {
            let next = gaussian_blur_4sigma(gauss.last().expect("at least one image"), sig);
            gauss.push(next);
        }
        let dog = gauss
            .par_windows(2)
            .map(|pair| {
                let data = pair[1].data.iter().zip(&pair[0].data).map(|(a, b)| a - b).collect();
                GrayImage::from_vec(pair[0].width, pair[0].height, data)
            })
            .collect();
        octaves.push(Octave {
            index: first + o,
            gauss,
            dog,
        });
    }
    octaves
}

/// Separable Gaussian blur of standard deviation `sigma_px`, kernel radius `ceil(4 sigma)`
/// (OpenCV's for float images; [`super::filter::gaussian_blur`] uses `ceil(3 sigma)`, whose
/// truncated kernel has up to 2.7 % less variance), reflect-101 borders. Each row is the vertical pass
/// into a padded per-thread buffer, then the horizontal pass, both using the kernel's symmetry.
/// `sigma_px <= 0` or not finite returns a copy.
pub fn gaussian_blur_4sigma(src: &GrayImage, sigma_px: f32) -> GrayImage {
    let sigma = sigma_px;
    if !(sigma.is_finite() && sigma > 0.0) || src.data.is_empty() {
        return src.clone();
    }
    let (w, h) = (src.width, src.height);
    let radius = ((4.0 * sigma).ceil() as usize).max(1);
    let k = gaussian_kernel(sigma, radius);
    let k = &k[radius..];
    let mut out = GrayImage::new(w, h);
    let border = Border::Reflect101;
    let pad: Vec<usize> = (0..radius)
        .map(|p| border.index(-(p as isize) - 1, w).unwrap_or(0))
        .chain((0..radius).map(|p| border.index((w + p) as isize, w).unwrap_or(0)))
        .collect();
    out.data.par_chunks_mut(w).enumerate().for_each_init(
        || vec![0.0f32; w + 2 * radius],
        |buf, (y, out_row)| {
            {
                let mid = &mut buf[radius..radius + w];
                for (m, s) in mid.iter_mut().zip(src.row(y)) {
                    *m = k[0] * s;
                }
                for (i, &kw) in k.iter().enumerate().skip(1) {
                    let above = src.row(border.index(y as isize - i as isize, h).unwrap_or(0));
                    let below = src.row(border.index((y + i) as isize, h).unwrap_or(0));
                    for ((m, a), b) in mid.iter_mut().zip(above).zip(below) {
                        *m += kw * (a + b);
                    }
                }
            }
            for p in 0..radius {
                buf[radius - 1 - p] = buf[radius + pad[p]];
                buf[radius + w + p] = buf[radius + pad[radius + p]];
            }
            for (o, c) in out_row.iter_mut().zip(&buf[radius..]) {
                *o = k[0] * c;
            }
            for (i, &kw) in k.iter().enumerate().skip(1) {
                let left = &buf[radius - i..radius - i + w];
                let right = &buf[radius + i..radius + i + w];
                for ((o, a), b) in out_row.iter_mut().zip(left).zip(right) {
                    *o += kw * (a + b);
                }
            }
        },
    );
    out
}

/// The x2 image of size `(2w - 1) x (2h - 1)` whose pixel `(u, v)` samples the bilinear
/// interpolation of `src` at `(u / 2, v / 2)`: even pixels copy, odd ones average their two or
/// four neighbours. Grids stay aligned (no half-pixel shift). Empty in, empty out.
pub fn upsample2(src: &GrayImage) -> GrayImage {
    let (w, h) = (src.width, src.height);
    if w == 0 || h == 0 {
        return GrayImage::new(0, 0);
    }
    let (uw, uh) = (2 * w - 1, 2 * h - 1);
    let mut out = GrayImage::new(uw, uh);
    let interpolate_row = |row: &[f32], out: &mut [f32]| {
        for x in 0..w {
            out[2 * x] = row[x];
            if x + 1 < w {
                out[2 * x + 1] = 0.5 * (row[x] + row[x + 1]);
            }
        }
    };
    out.data.par_chunks_mut(uw).enumerate().for_each(|(v, out_row)| {
        if v % 2 == 0 {
            interpolate_row(src.row(v / 2), out_row);
        } else {
            let (a, b) = (src.row(v / 2), src.row(v / 2 + 1));
            for x in 0..w {
                out_row[2 * x] = 0.5 * (a[x] + b[x]);
                if x + 1 < w {
                    out_row[2 * x + 1] = 0.25 * (a[x] + a[x + 1] + b[x] + b[x + 1]);
                }
            }
        }
    });
    out
}

/// Every second pixel from `(0, 0)` (OpenCV's `INTER_NEAREST` halving): size `ceil(w / 2) x
/// ceil(h / 2)`, pixel `(x, y)` is `src(2x, 2y)`.
pub fn decimate2(src: &GrayImage) -> GrayImage {
    let (w, h) = (src.width.div_ceil(2), src.height.div_ceil(2));
    GrayImage::from_fn(w, h, |x, y| src.get(2 * x, 2 * y))
}

/// Test images shared by the scale-space, SIFT and descriptor tests.
#[cfg(test)]
pub(crate) mod test_images {
    use super::*;
    use glam::Vec2;
    use std::f32::consts::PI;

    /// A smooth random texture: `n` anisotropic Gaussian blobs (sigmas 1.5 to 8 px, aspect up
    /// to 3, random orientation and signed amplitude), point-sampled (the narrowest blob has
    /// sigma 1.5 px, so aliasing is negligible), scaled to `[0.1, 0.9]`. With `period` the
    /// blob offsets wrap, so the texture tiles with that period; `shift` (pixels) moves every
    /// blob.
    pub(crate) fn texture(w: usize, h: usize, seed: u64, n: usize, period: Option<f32>, shift: Vec2) -> GrayImage {
        let mut rng = crate::random::RandomStream::seeded(seed);
        let mut acc = vec![0.0f32; w * h];
        let (pw, ph) = period.map_or((w as f32, h as f32), |p| (p, p));
        for _ in 0..n {
            let (cx, cy) = (rng.next_f32() * pw + shift.x, rng.next_f32() * ph + shift.y);
            let s1 = 1.5 + 6.5 * rng.next_f32() * rng.next_f32();
            let s2 = s1 * (1.0 + 2.0 * rng.next_f32());
            let (sin, cos) = (rng.next_f32() * PI).sin_cos();
            let amp = 2.0 * rng.next_f32() - 1.0;
            let reach = 4.0 * s2;
            let box_x = (
                (cx - reach).max(0.0) as usize,
                ((cx + reach).max(0.0) as usize + 1).min(w),
            );
            let box_y = (
                (cy - reach).max(0.0) as usize,
                ((cy + reach).max(0.0) as usize + 1).min(h),
            );
            let (xs, ys) = if period.is_some() {
                ((0, w), (0, h))
            } else {
                (box_x, box_y)
            };
            for y in ys.0..ys.1 {
                for x in xs.0..xs.1 {
                    let (mut dx, mut dy) = (x as f32 - cx, y as f32 - cy);
                    if period.is_some() {
                        dx -= (dx / pw).round() * pw;
                        dy -= (dy / ph).round() * ph;
                    }
                    let (u, v) = (cos * dx + sin * dy, -sin * dx + cos * dy);
                    acc[y * w + x] += amp * (-0.5 * (u * u / (s1 * s1) + v * v / (s2 * s2))).exp();
                }
            }
        }
        let (lo, hi) = acc.iter().fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        GrayImage::from_vec(w, h, acc.iter().map(|v| 0.1 + 0.8 * (v - lo) / (hi - lo)).collect())
    }

    /// The image turned 90 degrees clockwise on screen: `(x, y)` lands on `(h - 1 - y, x)`
    /// and directions turn by +90 degrees (from +x towards +y).
    pub(crate) fn rot90(a: &GrayImage) -> GrayImage {
        GrayImage::from_fn(a.height, a.width, |x, y| a.get(y, a.height - 1 - x))
    }

    /// OpenCV's `pyrDown`: `[1 4 6 4 1] / 16` in x and y (reflect-101), then every second pixel
    /// from 0, size `ceil(w / 2)`: small `(X, Y)` is big `(2X, 2Y)`. The binomial has variance
    /// 1 big px^2, i.e. sigma 0.5 small px: SIFT's assumed input blur.
    pub(crate) fn pyr_down(a: &GrayImage) -> GrayImage {
        let k = [1.0, 4.0, 6.0, 4.0, 1.0].map(|v: f32| v / 16.0);
        decimate2(&crate::vision::filter::correlate_separable(
            a,
            &k,
            &k,
            Border::Reflect101,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::test_images::texture;
    use super::*;
    use crate::vision::filter::correlate_separable;
    use glam::Vec2;

    /// Second moment about the centroid along x of an image's excess over `background`.
    fn variance_x(img: &GrayImage, background: f32) -> f32 {
        let (mut m0, mut m1, mut m2) = (0.0f64, 0.0f64, 0.0f64);
        for y in 0..img.height {
            for x in 0..img.width {
                let v = (img.get(x, y) - background) as f64;
                m0 += v;
                m1 += v * x as f64;
                m2 += v * (x * x) as f64;
            }
        }
        (m2 / m0 - (m1 / m0).powi(2)) as f32
    }

    #[test]
    fn octave_images_have_the_stated_blur() {
        // A Gaussian blob of sigma b blurred by s has variance b^2 + s^2. SIFT takes the input
        // as blurred by 0.5 already, so image i of octave o has variance, in input pixels,
        // b^2 + (sigma0 2^(o + i / S))^2 - 0.25, plus 1/8 px^2 from the x2 image's bilinear
        // interpolation (weights 1/4, 1/2, 1/4 at -1/2, 0, 1/2 px). The 4-sigma kernels keep
        // 99.9 % of each increment's variance and the blob's tails are far inside the image:
        // measured within 0.45 %, asserted 1 %.
        let b = 2.0f32;
        let img = GrayImage::from_fn(129, 129, |x, y| {
            let r2 = (x as f32 - 64.0).powi(2) + (y as f32 - 64.0).powi(2);
            (-r2 / (2.0 * b * b)).exp()
        });
        for upsample in [false, true] {
            let octaves = gaussian_octaves(
                &img,
                &ScaleSpaceOptions {
                    upsample,
                    ..Default::default()
                },
            );
            assert_eq!(octaves.len(), if upsample { 6 } else { 5 }, "round(log2 129 - 2) = 5");
            for octave in octaves.iter().take(3) {
                assert_eq!((octave.gauss.len(), octave.dog.len()), (6, 5));
                let scale = octave.to_image_scale();
                for (i, g) in octave.gauss.iter().enumerate() {
                    let total = 1.6 * 2f32.powf(octave.index as f32 + i as f32 / 3.0);
                    let expected = b * b + total * total - 0.25 + if upsample { 0.125 } else { 0.0 };
                    let measured = variance_x(g, 0.0) * scale * scale;
                    assert!(
                        (measured / expected - 1.0).abs() < 0.01,
                        "upsample {upsample} octave {} image {i}: {measured} vs {expected}",
                        octave.index
                    );
                }
                let d = &octave.dog[1];
                let (x, y) = (d.width / 2, d.height / 2);
                assert_eq!(d.get(x, y), octave.gauss[2].get(x, y) - octave.gauss[1].get(x, y));
            }
        }
        assert!(gaussian_octaves(&GrayImage::new(0, 0), &ScaleSpaceOptions::default()).is_empty());
        let bad = ScaleSpaceOptions {
            scales_per_octave: 0,
            ..Default::default()
        };
        assert!(gaussian_octaves(&img, &bad).is_empty());
    }

    #[test]
    fn grids_stay_aligned_and_the_blur_matches_the_reference() {
        // x2 of a linear ramp is the ramp at (u / 2, v / 2), exactly (bilinear is exact on
        // linear functions); decimation takes (2x, 2y).
        let ramp = GrayImage::from_fn(7, 5, |x, y| 0.1 * x as f32 + 0.03 * y as f32);
        let up = upsample2(&ramp);
        assert_eq!((up.width, up.height), (13, 9));
        for v in 0..9 {
            for u in 0..13 {
                let expected = 0.1 * u as f32 / 2.0 + 0.03 * v as f32 / 2.0;
                assert!((up.get(u, v) - expected).abs() < 1e-6);
            }
        }
        assert_eq!(decimate2(&up), ramp);
        let d = decimate2(&ramp);
        assert_eq!((d.width, d.height, d.get(3, 2)), (4, 3, ramp.get(6, 4)));
        let img = texture(37, 23, 1, 30, None, Vec2::ZERO);
        for sigma in [0.7f32, 1.6, 4.0, 12.0] {
            // Sigma 12 on a 23-row image: the kernel reflects more than once.
            let k = gaussian_kernel(sigma, (4.0 * sigma).ceil() as usize);
            let reference = correlate_separable(&img, &k, &k, Border::Reflect101);
            let fast = gaussian_blur_4sigma(&img, sigma);
            let worst = reference.max_abs_diff(&fast);
            assert!(worst < 1e-5, "sigma {sigma}: {worst}");
        }
    }
}
