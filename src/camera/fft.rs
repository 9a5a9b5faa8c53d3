//! The 2-D fast Fourier transform of the diffraction convolution: complex `f64` transforms of
//! power-of-two tiles by the rustfft crate (rows, a blocked transpose, columns).
//!
//! Conventions: the forward transform is `X_k = sum_j x_j exp(-2 pi i j k / n)`, the inverse
//! is unscaled (`exp(+...)`, no `1 / n`): the caller folds the scale in. rustfft replaced the
//! crate's own radix-2 transform (Cooley & Tukey, Math. Comp. 19, 1965) in issue 13: the `f64`
//! spectra differ by rounding (at most about 2e-17 of the largest value), and the `f32`
//! convolution outputs of [`super::diffraction::convolve`] were bit-identical on every one of
//! 5.2 million samples compared (Airy kernels of radius 40 to 64 px on 37 x 23 to
//! 1024 x 1024 planes).

use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// A complex number in `f64` (`re`, `im`): rustfft's (num-complex's) `Complex64`.
pub type Complex = rustfft::num_complex::Complex64;

/// Out-of-place transpose of a `rows x cols` row-major matrix into `cols x rows`, in blocks.
fn transpose(src: &[Complex], dst: &mut [Complex], rows: usize, cols: usize) {
    const B: usize = 16;
    for r0 in (0..rows).step_by(B) {
        for c0 in (0..cols).step_by(B) {
            for r in r0..(r0 + B).min(rows) {
                for c in c0..(c0 + B).min(cols) {
                    dst[c * rows + r] = src[r * cols + c];
                }
            }
        }
    }
}

/// 2-D FFT plan for `ty x tx` tiles (row-major, `ty` rows of `tx`). The forward transform
/// leaves the spectrum transposed (`tx x ty`), which a pointwise product does not mind, and
/// the inverse undoes it. Shareable between threads.
pub struct Fft2 {
    tx: usize,
    ty: usize,
    forward_x: Arc<dyn Fft<f64>>,
    forward_y: Arc<dyn Fft<f64>>,
    inverse_x: Arc<dyn Fft<f64>>,
    inverse_y: Arc<dyn Fft<f64>>,
    /// The largest in-place scratch length the four plans need.
    scratch_len: usize,
}

impl Fft2 {
    /// The plan for `ty` rows of `tx` columns (any lengths; camsim uses powers of two).
    pub fn new(tx: usize, ty: usize) -> Self {
        let mut planner = FftPlanner::new();
        let (forward_x, forward_y) = (planner.plan_fft_forward(tx), planner.plan_fft_forward(ty));
        let (inverse_x, inverse_y) = (planner.plan_fft_inverse(tx), planner.plan_fft_inverse(ty));
        let scratch_len = [&forward_x, &forward_y, &inverse_x, &inverse_y]
            .iter()
            .map(|f| f.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        Self {
            tx,
            ty,
            forward_x,
            forward_y,
            inverse_x,
            inverse_y,
            scratch_len,
        }
    }

    /// `buf` (`ty x tx`) -> spectrum in `tmp` (`tx x ty`); `buf` is clobbered.
    pub fn forward(&self, buf: &mut [Complex], tmp: &mut [Complex]) {
        let mut scratch = vec![Complex::default(); self.scratch_len];
        self.forward_x.process_with_scratch(buf, &mut scratch);
        transpose(buf, tmp, self.ty, self.tx);
        self.forward_y.process_with_scratch(tmp, &mut scratch);
    }

    /// Spectrum in `tmp` (`tx x ty`) -> unscaled inverse in `buf` (`ty x tx`); `tmp` is
    /// clobbered.
    pub fn inverse(&self, tmp: &mut [Complex], buf: &mut [Complex]) {
        let mut scratch = vec![Complex::default(); self.scratch_len];
        self.inverse_y.process_with_scratch(tmp, &mut scratch);
        transpose(tmp, buf, self.tx, self.ty);
        self.inverse_x.process_with_scratch(buf, &mut scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_round_trips() {
        // One row of 16, one column of 16 and a 4 x 4 tile: the DC term is the sum, and the unscaled
        // inverse over n gives the input back.
        for (tx, ty) in [(16, 1), (1, 16), (4, 4)] {
            let plan = Fft2::new(tx, ty);
            let orig: Vec<Complex> = (0..16).map(|i| Complex::new(i as f64, (i * i) as f64 * 0.1)).collect();
            let (mut d, mut spectrum) = (orig.clone(), vec![Complex::default(); 16]);
            plan.forward(&mut d, &mut spectrum);
            assert!((spectrum[0].re - 120.0).abs() < 1e-12, "{tx} x {ty}");
            plan.inverse(&mut spectrum, &mut d);
            for (a, b) in d.iter().zip(&orig) {
                assert!((a.re / 16.0 - b.re).abs() < 1e-12 && (a.im / 16.0 - b.im).abs() < 1e-12);
            }
        }
    }
}
