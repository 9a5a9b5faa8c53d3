//! Ridge regression (A. Hoerl and R. Kennard, Technometrics 1970): the linear map `y = W x + b`
//! minimising `sum_i |y_i - W x_i - b|^2 + lambda |W|_F^2` (the bias is not penalised), for
//! several outputs at once.
//!
//! It is solved in the dual, which suits few samples of many dimensions (e.g. a few hundred
//! HOG windows of thousands of features): with the features and targets centred on their
//! means, `W^T = Xc^T (Xc Xc^T + lambda I)^-1 Yc` (the representer form; J. Shawe-Taylor and
//! N. Cristianini, *Kernel Methods for Pattern Analysis*, 2004, section 2.2), the `n x n`
//! system by Cholesky factorisation in f64, and `b = mean(y) - W mean(x)`.

use rayon::prelude::*;

use crate::error::{Error, Result};

/// A fitted multi-output linear regression.
#[derive(Clone, Debug, PartialEq)]
pub struct RidgeRegression {
    /// Feature length.
    pub dims: usize,
    /// Outputs per sample.
    pub outputs: usize,
    /// Row-major `outputs x dims`: output `k`'s weights at `k * dims ..`.
    pub weights: Vec<f32>,
    /// Per output, the intercept.
    pub bias: Vec<f32>,
}

impl RidgeRegression {
    /// The outputs for the feature vector `x` (`dims` values).
    pub fn predict(&self, x: &[f32]) -> Vec<f64> {
        (0..self.outputs)
            .map(|k| {
                let w = &self.weights[k * self.dims..(k + 1) * self.dims];
                let dot: f64 = w.iter().zip(x).map(|(&a, &b)| a as f64 * b as f64).sum();
                dot + self.bias[k] as f64
            })
            .collect()
    }
}

/// Fits [`RidgeRegression`] to `n` samples: `x` holds `n * dims` features (row-major), `y`
/// `n * outputs` targets. Errors ([`Error::Usage`]) on no samples, inconsistent lengths, or
/// a `lambda` that is not finite and `> 0`.
pub fn fit_ridge(x: &[f32], dims: usize, y: &[f64], outputs: usize, lambda: f64) -> Result<RidgeRegression> {
    if dims == 0 || outputs == 0 || x.is_empty() || !x.len().is_multiple_of(dims) {
        return Err(Error::Usage(format!(
            "ridge regression: {} feature values are not whole rows of {dims}",
            x.len()
        )));
    }
    let n = x.len() / dims;
    if y.len() != n * outputs {
        return Err(Error::Usage(format!(
            "ridge regression: {} targets for {n} samples of {outputs} outputs",
            y.len()
        )));
    }
    if !(lambda.is_finite() && lambda > 0.0) {
        return Err(Error::Usage(format!("ridge regression: lambda {lambda} is not > 0")));
    }
    let mean_x: Vec<f64> = (0..dims)
        .map(|j| (0..n).map(|i| x[i * dims + j] as f64).sum::<f64>() / n as f64)
        .collect();
    let mean_y: Vec<f64> = (0..outputs)
        .map(|k| (0..n).map(|i| y[i * outputs + k]).sum::<f64>() / n as f64)
        .collect();
    let xc: Vec<f64> = (0..n * dims).map(|t| x[t] as f64 - mean_x[t % dims]).collect();
    // Gram matrix of the centred rows, plus lambda on the diagonal.
    let gram: Vec<f64> = (0..n)
        .into_par_iter()
        .flat_map_iter(|i| {
            let ri = &xc[i * dims..(i + 1) * dims];
            let xc = &xc;
            (0..n).map(move |j| {
                let rj = &xc[j * dims..(j + 1) * dims];
                let dot: f64 = ri.iter().zip(rj).map(|(a, b)| a * b).sum();
                if i == j { dot + lambda } else { dot }
            })
        })
        .collect();
    let l = cholesky(gram, n)
        .ok_or_else(|| Error::Usage("ridge regression: the system is not positive definite".into()))?;
    let mut weights = vec![0.0f32; outputs * dims];
    let mut bias = vec![0.0f32; outputs];
    for k in 0..outputs {
        let rhs: Vec<f64> = (0..n).map(|i| y[i * outputs + k] - mean_y[k]).collect();
        let alpha = cholesky_solve(&l, n, rhs);
        let mut w = vec![0.0f64; dims];
        for (i, a) in alpha.iter().enumerate() {
            for (wj, xj) in w.iter_mut().zip(&xc[i * dims..(i + 1) * dims]) {
                *wj += a * xj;
            }
        }
        let b = mean_y[k] - w.iter().zip(&mean_x).map(|(a, m)| a * m).sum::<f64>();
        for (dst, v) in weights[k * dims..(k + 1) * dims].iter_mut().zip(&w) {
            *dst = *v as f32;
        }
        bias[k] = b as f32;
    }
    Ok(RidgeRegression {
        dims,
        outputs,
        weights,
        bias,
    })
}

/// The lower Cholesky factor `L` (row-major, `L L^T = a`) of the symmetric `n x n` matrix
/// `a`; `None` when `a` is not positive definite.
pub fn cholesky(mut a: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
        for k in j + 1..n {
            a[j * n + k] = 0.0;
        }
    }
    Some(a)
}

/// Solves `L L^T x = b` for the factor of [`cholesky`].
pub fn cholesky_solve(l: &[f64], n: usize, mut b: Vec<f64>) -> Vec<f64> {
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i * n + k] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| l[k * n + i] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
    b
}

#[cfg(test)]
#[path = "ridge_tests.rs"]
mod tests;
