//! Diffraction blur of the sensor-plane image by the lens aperture: the Airy pattern.
//!
//! The Fraunhofer diffraction pattern of a uniformly illuminated circular pupil, imaged at
//! f-number `N` and wavelength `lambda`, has the irradiance point spread function (Born & Wolf,
//! "Principles of Optics", 7th ed., section 8.5.2; Goodman, "Introduction to Fourier Optics",
//! 3rd ed., section 4.4.2)
//!
//! ```text
//! I(r) = I0 [2 J1(x) / x]^2,   x = pi r / (lambda N)
//! ```
//!
//! with `r` the radius on the sensor and `J1` the Bessel function of the first kind of order 1.
//! Its first dark ring is at `x = 3.8317`, `r = 1.21967 lambda N` (PHYSICS.md's Airy disk
//! diameter `2.44 lambda N`, 10.7 um at f/8 and 550 nm), and the energy inside radius `r` is
//! Rayleigh's `E(x) = 1 - J0(x)^2 - J1(x)^2` (Born & Wolf, eq. 8.5.24): 83.8 % inside the first
//! dark ring, 93.8 % inside the third. The integral of `I` over the plane is `4 (lambda N)^2 / pi`
//! times `I0`.
//!
//! Model and simplifications: an aberration-free lens focused at infinity (for close focus pass
//! the working f-number `N (1 + m)`), the on-axis PSF used across the whole field (space
//! invariant), incoherent imaging (the PSF convolves irradiance), a round pupil (the polygonal
//! aperture of [`super::ApertureShape::Blades`] is not modelled here), and one wavelength per
//! colour channel ([`WAVELENGTH_R_NM`], [`WAVELENGTH_G_NM`], [`WAVELENGTH_B_NM`]) instead of an
//! integral over the channel's spectral band, so the rings are sharper than a broadband
//! channel's.
//!
//! Units follow the crate conventions: wavelengths in nanometres, radii and pixel pitch in
//! micrometres.

use super::fft::{Complex, Fft2};
use super::special::{bessel_j0, bessel_j1, bessel_j1_over_x};
use crate::math::Vec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Wavelength of the red channel, nanometres.
pub const WAVELENGTH_R_NM: f64 = 610.0;
/// Wavelength of the green channel, nanometres.
pub const WAVELENGTH_G_NM: f64 = 550.0;
/// Wavelength of the blue channel, nanometres.
pub const WAVELENGTH_B_NM: f64 = 465.0;

/// The fraction of the PSF's energy that [`airy_kernel`] sizes its kernel to hold (unless capped
/// at [`MAX_KERNEL_RADIUS_PX`]).
pub const KERNEL_ENERGY_TARGET: f64 = 0.995;

/// The largest kernel radius [`airy_kernel`] builds, pixels (a 129 x 129 kernel).
pub const MAX_KERNEL_RADIUS_PX: usize = 64;

/// Kernels up to this many taps across (`2 r + 1`) are convolved directly; larger ones by FFT.
/// The measured crossover (640 x 480 and 1024 x 1024 planes, 2 cores, x86-64 baseline SIMD):
/// direct is faster up to 7 x 7 (1.5 vs 3.5 ms at 5 x 5 on 640 x 480), even at 9 x 9, and 3x
/// slower at 15 x 15 (10.7 vs 3.8 ms). (Measured with the crate's former radix-2 FFT; rustfft,
/// [`super::fft`], is faster still, so the crossover is not later.)
const DIRECT_MAX_SIDE: usize = 7;

/// The Airy amplitude `2 J1(x) / x` (1 at `x = 0`).
#[inline]
fn airy_amplitude(x: f64) -> f64 {
    2.0 * bessel_j1_over_x(x)
}

/// `x = pi r / (lambda N)` per micrometre of radius: `pi / (lambda N)` with lambda in um.
#[inline]
fn x_per_um(wavelength_nm: f64, n: f64) -> f64 {
    PI / (wavelength_nm * 1e-3 * n)
}

/// Airy PSF value (unnormalised, 1 at r = 0) at radius `r_um` micrometres for the wavelength
/// `wavelength_nm` nanometres and f-number `n`: `[2 J1(x) / x]^2`, `x = pi r / (lambda N)`
/// (Born & Wolf, "Principles of Optics", section 8.5.2). Its integral over the plane is
/// `4 (lambda N)^2 / pi` square micrometres.
pub fn airy_intensity(r_um: f64, wavelength_nm: f64, n: f64) -> f64 {
    let a = airy_amplitude(r_um * x_per_um(wavelength_nm, n));
    a * a
}

/// Fraction of the Airy pattern's energy inside the radius `r_um` micrometres: Rayleigh's
/// `1 - J0(x)^2 - J1(x)^2`, `x = pi r / (lambda N)` (Born & Wolf, eq. 8.5.24). 0.838 at the first
/// dark ring, 0.910 at the second, 0.938 at the third; `1 - 2 / (pi x)` for large `x`, so 99.5 %
/// needs `r = 40.5 lambda N`. Increasing in `r`.
pub fn airy_encircled_energy(r_um: f64, wavelength_nm: f64, n: f64) -> f64 {
    let x = r_um * x_per_um(wavelength_nm, n);
    let (j0, j1) = (bessel_j0(x), bessel_j1(x));
    1.0 - j0 * j0 - j1 * j1
}

/// A 2-D convolution kernel on the pixel grid: `(2 radius_px + 1)^2` taps, row-major, the centre
/// tap at `(radius_px, radius_px)`; tap `(ky, kx)` weighs the input at offset
/// `(kx - radius_px, ky - radius_px)` pixels (x right, y down) from the output pixel's source,
/// i.e. `out(x, y) = sum taps[ky][kx] in(x - (kx - r), y - (ky - r))` (a true convolution).
#[derive(Clone, Debug, PartialEq)]
pub struct PsfKernel {
    /// Half-width, pixels: the kernel is `2 radius_px + 1` taps across.
    pub radius_px: usize,
    /// `(2 radius_px + 1)^2` weights, row-major; those of [`airy_kernel`] sum to 1.
    pub taps: Vec<f32>,
    /// The fraction of the PSF's total energy that fell on these pixels before the taps were
    /// renormalised to sum to 1 (the truncation: 1 - this is the energy of the cut tail, which
    /// the renormalisation spreads over the kernel in proportion to the taps).
    pub energy_fraction: f64,
}

impl PsfKernel {
    /// Taps across, `2 radius_px + 1`.
    pub fn side(&self) -> usize {
        2 * self.radius_px + 1
    }

    /// The tap at offset `(dx, dy)` pixels from the centre (`|dx|, |dy| <= radius_px`).
    pub fn tap(&self, dx: isize, dy: isize) -> f32 {
        let r = self.radius_px as isize;
        self.taps[((dy + r) * (2 * r + 1) + dx + r) as usize]
    }
}

/// 4-point Gauss-Legendre nodes and weights on [-1, 1] (Abramowitz & Stegun, table 25.4).
const GAUSS4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// The Airy PSF of wavelength `wavelength_nm` at f-number `n` integrated over the pixels of a
/// sensor of pitch `pixel_pitch_um`: tap `(dx, dy)` is the fraction of the PSF's energy falling
/// on the pixel square centred `(dx, dy)` pitches from the PSF's centre (a point source on a pixel
/// centre), renormalised so that the taps sum to 1 (energy is conserved).
///
/// Integration: each pixel is cut into `s x s` square cells no wider than `lambda N / 2` (half a
/// ring spacing) and each cell integrated by the 4 x 4-point Gauss-Legendre product rule, which
/// is accurate to about 1e-5 of a tap on a cell that wide (the PSF is smooth: it is an entire
/// function of `r^2`); the taps are computed on one octant and mirrored (the kernel has the
/// square grid's 8-fold symmetry).
///
/// Radius and truncation: the smallest radius whose `(2r + 1)^2` pixel square holds at least
/// [`KERNEL_ENERGY_TARGET`] (99.5 %) of the energy, judged conservatively by the inscribed disk
/// of radius `(r + 1/2)` pitches and [`airy_encircled_energy`]. Because the Airy tail holds
/// `2 / (pi x)` of the energy beyond `x`, that radius is about `40 lambda N` (it always includes at
/// least the first three dark rings, which hold 93.8 %); it is capped at [`MAX_KERNEL_RADIUS_PX`],
/// where the kernel holds less (e.g. 97.7 % at `lambda N / 8` pixels). The tail beyond the
/// kernel is dropped and the remaining taps renormalised; [`PsfKernel::energy_fraction`] records
/// what the taps held before.
///
/// Degenerate case: when even the central pixel's inscribed disk holds 99.5 % (pitch at least
/// `81 lambda N`) the kernel is the single tap `[1]` and nothing is integrated;
/// `energy_fraction` is then that disk's energy (a lower bound for the pixel's).
///
/// Panics unless `wavelength_nm`, `n` and `pixel_pitch_um` are positive and finite.
pub fn airy_kernel(wavelength_nm: f64, n: f64, pixel_pitch_um: f64) -> PsfKernel {
    let ok = |v: f64| v > 0.0 && v.is_finite();
    assert!(
        ok(wavelength_nm) && ok(n) && ok(pixel_pitch_um),
        "airy_kernel: wavelength {wavelength_nm} nm, f-number {n}, pitch {pixel_pitch_um} um must be positive and finite"
    );
    let p = pixel_pitch_um;
    let lambda_n = wavelength_nm * 1e-3 * n;
    let ee = |r_px: f64| airy_encircled_energy(r_px * p, wavelength_nm, n);
    let mut radius = 0usize;
    while radius < MAX_KERNEL_RADIUS_PX && ee(radius as f64 + 0.5) < KERNEL_ENERGY_TARGET {
        radius += 1;
    }
    if radius == 0 {
        return PsfKernel {
            radius_px: 0,
            taps: vec![1.0],
            energy_fraction: ee(0.5),
        };
    }

    // Cells per pixel side and the Gauss-Legendre points of one pixel, relative to its centre,
    // in units of x = pi r / (lambda N); weights include the cell area in um^2 divided by the
    // PSF's total `4 (lambda N)^2 / pi`, so that the taps are energy fractions.
    let cells = (2.0 * p / lambda_n).ceil().max(1.0) as usize;
    let h = p / cells as f64;
    let k = x_per_um(wavelength_nm, n);
    let area_norm = (h * 0.5) * (h * 0.5) * PI / (4.0 * lambda_n * lambda_n);
    let mut nodes: Vec<(f64, f64)> = Vec::with_capacity(cells * 4);
    for c in 0..cells {
        let centre = -0.5 * p + (c as f64 + 0.5) * h;
        for &(t, w) in &GAUSS4 {
            nodes.push(((centre + 0.5 * h * t) * k, w));
        }
    }
    let octant: Vec<(usize, usize)> = (0..=radius).flat_map(|i| (0..=i).map(move |j| (i, j))).collect();
    let values: Vec<f64> = octant
        .par_iter()
        .map(|&(i, j)| {
            let (cx, cy) = (i as f64 * p * k, j as f64 * p * k);
            let mut sum = 0.0;
            for &(ty, wy) in &nodes {
                let y = cy + ty;
                let mut row = 0.0;
                for &(tx, wx) in &nodes {
                    let a = airy_amplitude((cx + tx).hypot(y));
                    row += wx * a * a;
                }
                sum += wy * row;
            }
            sum * area_norm
        })
        .collect();

    let side = 2 * radius + 1;
    let mut raw = vec![0.0f64; side * side];
    for (&(i, j), &v) in octant.iter().zip(&values) {
        let (i, j, r) = (i as isize, j as isize, radius as isize);
        for (a, b) in [(i, j), (j, i)] {
            for (sx, sy) in [(1, 1), (1, -1), (-1, 1), (-1, -1)] {
                raw[((sy * b + r) * side as isize + sx * a + r) as usize] = v;
            }
        }
    }
    let energy: f64 = raw.iter().sum();
    PsfKernel {
        radius_px: radius,
        taps: raw.iter().map(|&v| (v / energy) as f32).collect(),
        energy_fraction: energy,
    }
}

/// Convolves one channel plane (row-major, `width x height`) with `kernel`:
/// `out(x, y) = sum_{dx, dy} kernel.tap(dx, dy) in(x - dx, y - dy)`.
///
/// Border: clamp-to-edge, i.e. the image is extended by repeating its outermost pixels (a
/// constant image stays constant; flux near the border is not exactly conserved).
///
/// Method: kernels up to 7 x 7 taps are applied directly, rows in parallel with rayon, each
/// output row accumulated in `f64` one tap at a time over a clamped line buffer (vectorised
/// multiply-adds); larger ones (the Airy kernel is not separable) by FFT, tiled overlap-save:
/// the image is cut into tiles of a power-of-two size of about 8 radii (smaller for a small
/// image), each read with its clamped `radius`-pixel apron, transformed by a complex FFT
/// ([`super::fft::Fft2`], rustfft) in `f64` two tiles at a time (one in the real, one in the imaginary part: the kernel is real),
/// multiplied by the kernel's spectrum and transformed back, tiles in parallel. Both give the
/// same result to about 1e-7 relative; results do not depend on the thread count. A
/// single-tap kernel is a plain scale.
///
/// Inputs must be finite: in the FFT path a NaN or infinity spreads over its whole tile (and the
/// tile it is paired with), not only over the kernel's reach.
///
/// Panics when `plane.len() != width * height` or `kernel.taps.len() != (2 r + 1)^2`.
pub fn convolve(plane: &[f32], width: usize, height: usize, kernel: &PsfKernel) -> Vec<f32> {
    let side = kernel.side();
    assert_eq!(plane.len(), width * height, "convolve: plane is not width x height");
    assert_eq!(
        kernel.taps.len(),
        side * side,
        "convolve: kernel is not (2r + 1)^2 taps"
    );
    if plane.is_empty() {
        return Vec::new();
    }
    if kernel.radius_px == 0 {
        let t = kernel.taps[0];
        return if t == 1.0 {
            plane.to_vec()
        } else {
            plane.iter().map(|&v| v * t).collect()
        };
    }
    if side <= DIRECT_MAX_SIDE {
        convolve_direct(plane, width, height, kernel)
    } else {
        convolve_fft(plane, width, height, kernel)
    }
}

/// Clamps `i` into `0..n` (`n > 0`).
#[inline]
fn clamp_index(i: isize, n: usize) -> usize {
    i.clamp(0, n as isize - 1) as usize
}

/// Direct convolution, rows in parallel.
fn convolve_direct(plane: &[f32], width: usize, height: usize, kernel: &PsfKernel) -> Vec<f32> {
    let r = kernel.radius_px;
    let side = kernel.side();
    let taps: Vec<f64> = kernel.taps.iter().map(|&t| t as f64).collect();
    let mut out = vec![0.0f32; width * height];
    out.par_chunks_mut(width).enumerate().for_each_init(
        || (vec![0.0f64; width + 2 * r], vec![0.0f64; width]),
        |(line, acc), (y, out_row)| {
            acc.fill(0.0);
            for ky in 0..side {
                // Source row y - dy with dy = ky - r; line[i] = row[clamp(i - r)].
                let sy = clamp_index(y as isize + r as isize - ky as isize, height);
                let row = &plane[sy * width..(sy + 1) * width];
                let (left, rest) = line.split_at_mut(r);
                let (mid, right) = rest.split_at_mut(width);
                left.fill(row[0] as f64);
                for (l, &v) in mid.iter_mut().zip(row) {
                    *l = v as f64;
                }
                right.fill(row[width - 1] as f64);
                for kx in 0..side {
                    let w = taps[ky * side + kx];
                    if w == 0.0 {
                        continue;
                    }
                    // in(x - dx) with dx = kx - r is line[x + 2r - kx].
                    let src = &line[2 * r - kx..2 * r - kx + width];
                    for (a, &s) in acc.iter_mut().zip(src) {
                        *a += w * s;
                    }
                }
            }
            for (o, &a) in out_row.iter_mut().zip(acc.iter()) {
                *o = a as f32;
            }
        },
    );
    out
}

/// Tiled FFT convolution (see [`convolve`]).
fn convolve_fft(plane: &[f32], width: usize, height: usize, kernel: &PsfKernel) -> Vec<f32> {
    let r = kernel.radius_px;
    let side = kernel.side();
    // Tile size: about 8 radii (6 of them kept), but no larger than the image and its apron.
    let tile_for = |extent: usize| (8 * r).next_power_of_two().min((extent + 2 * r).next_power_of_two());
    let (tx, ty) = (tile_for(width), tile_for(height));
    let (bx, by) = (tx - 2 * r, ty - 2 * r);
    let plan = Fft2::new(tx, ty);

    // The kernel's spectrum, with the inverse transform's 1 / (tx ty) folded in.
    let mut kbuf = vec![Complex::default(); tx * ty];
    let mut spectrum = vec![Complex::default(); tx * ty];
    for ky in 0..side {
        for kx in 0..side {
            let (yy, xx) = ((ky + ty - r) % ty, (kx + tx - r) % tx);
            kbuf[yy * tx + xx].re = kernel.taps[ky * side + kx] as f64;
        }
    }
    plan.forward(&mut kbuf, &mut spectrum);
    let scale = 1.0 / (tx * ty) as f64;
    for s in &mut spectrum {
        s.re *= scale;
        s.im *= scale;
    }

    // Output tiles (origin x, origin y), taken two at a time.
    let tiles: Vec<(usize, usize)> = (0..height.div_ceil(by))
        .flat_map(|j| (0..width.div_ceil(bx)).map(move |i| (i * bx, j * by)))
        .collect();
    let blocks: Vec<[Vec<f32>; 2]> = tiles
        .par_chunks(2)
        .map_init(
            || (vec![Complex::default(); tx * ty], vec![Complex::default(); tx * ty]),
            |(buf, tmp), pair| {
                for (t, &(ox, oy)) in pair.iter().enumerate() {
                    let xs: Vec<usize> = (0..tx)
                        .map(|i| clamp_index((ox + i) as isize - r as isize, width))
                        .collect();
                    for (j, brow) in buf.chunks_exact_mut(tx).enumerate() {
                        let sy = clamp_index((oy + j) as isize - r as isize, height);
                        let row = &plane[sy * width..(sy + 1) * width];
                        for (b, &sx) in brow.iter_mut().zip(&xs) {
                            if t == 0 {
                                *b = Complex {
                                    re: row[sx] as f64,
                                    im: 0.0,
                                };
                            } else {
                                b.im = row[sx] as f64;
                            }
                        }
                    }
                }
                plan.forward(buf, tmp);
                for (a, &k) in tmp.iter_mut().zip(&spectrum) {
                    *a *= k;
                }
                plan.inverse(tmp, buf);
                let mut out: [Vec<f32>; 2] = [Vec::new(), Vec::new()];
                for (t, &(ox, oy)) in pair.iter().enumerate() {
                    let (w, h) = (bx.min(width - ox), by.min(height - oy));
                    let block = &mut out[t];
                    block.reserve(w * h);
                    for j in 0..h {
                        let brow = &buf[(j + r) * tx + r..(j + r) * tx + r + w];
                        block.extend(brow.iter().map(|c| (if t == 0 { c.re } else { c.im }) as f32));
                    }
                }
                out
            },
        )
        .collect();

    let mut out = vec![0.0f32; width * height];
    for (&(ox, oy), block) in tiles.iter().zip(blocks.iter().flatten()) {
        let w = bx.min(width - ox);
        for (j, src) in block.chunks_exact(w).enumerate() {
            let start = (oy + j) * width + ox;
            out[start..start + w].copy_from_slice(src);
        }
    }
    out
}

/// Applies per-channel Airy diffraction to an RGB sensor-plane image (row-major,
/// `width x height`) for a lens at f-number `n` on pixels of pitch `pixel_pitch_um`: red at
/// [`WAVELENGTH_R_NM`] (610 nm), green at [`WAVELENGTH_G_NM`] (550 nm), blue at
/// [`WAVELENGTH_B_NM`] (465 nm), each with its [`airy_kernel`] and [`convolve`] (clamp-to-edge
/// borders). A channel whose kernel is a single tap is copied untouched.
///
/// Panics when `image.len() != width * height` or the optics are not positive and finite.
pub fn diffract_rgb(image: &[Vec3], width: usize, height: usize, n: f64, pixel_pitch_um: f64) -> Vec<Vec3> {
    assert_eq!(image.len(), width * height, "diffract_rgb: image is not width x height");
    let mut out = image.to_vec();
    for (c, wavelength) in [WAVELENGTH_R_NM, WAVELENGTH_G_NM, WAVELENGTH_B_NM]
        .into_iter()
        .enumerate()
    {
        let kernel = airy_kernel(wavelength, n, pixel_pitch_um);
        if kernel.radius_px == 0 {
            continue;
        }
        let plane: Vec<f32> = image.iter().map(|v| v[c]).collect();
        for (o, b) in out.iter_mut().zip(convolve(&plane, width, height, &kernel)) {
            o[c] = b;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random plane in [0, 1).
    fn noise(len: usize, seed: u64) -> Vec<f32> {
        let mut s = seed;
        (0..len)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 40) as f32 / (1u64 << 24) as f32
            })
            .collect()
    }

    #[test]
    fn fft_matches_direct_on_an_asymmetric_kernel() {
        let (w, h) = (37, 23);
        let plane = noise(w * h, 7);
        for r in [1usize, 3, 9] {
            let side = 2 * r + 1;
            let taps = noise(side * side, r as u64);
            let kernel = PsfKernel {
                radius_px: r,
                taps,
                energy_fraction: 1.0,
            };
            let a = convolve_direct(&plane, w, h, &kernel);
            let b = convolve_fft(&plane, w, h, &kernel);
            let max = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs() / x.abs().max(1.0))
                .fold(0.0f32, f32::max);
            assert!(max < 2e-7, "radius {r}: max relative difference {max}");
        }
    }
}
