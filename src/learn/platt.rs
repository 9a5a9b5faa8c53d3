//! Platt scaling: a sigmoid `p(y = +1 | s) = 1 / (1 + exp(a s + b))` fitted to classifier
//! scores `s` by maximum likelihood (J. Platt, "Probabilistic Outputs for Support Vector
//! Machines and Comparisons to Regularized Likelihood Methods", 1999), with the Newton method
//! and backtracking line search of H.-T. Lin, C.-J. Lin and R. C. Weng ("A note on Platt's
//! probabilistic outputs for support vector machines", Machine Learning 68, 2007; the
//! pseudo-code of their appendix, as libsvm's `sigmoid_train`).
//!
//! Platt's regularised targets replace the 0/1 labels: `t_+ = (N_+ + 1) / (N_+ + 2)` for
//! positives and `t_- = 1 / (N_- + 2)` for negatives, which keeps `a` finite on separable
//! scores. Fit on scores the classifier did not train on (a validation set), as Platt advises.

/// The fitted sigmoid `p = 1 / (1 + exp(a s + b))`; `a < 0` when larger scores mean
/// positives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlattScaling {
    /// Slope `a` (per score unit).
    pub a: f64,
    /// Offset `b`.
    pub b: f64,
}

impl Default for PlattScaling {
    /// `a = -1, b = 0`: the logistic function of the score.
    fn default() -> Self {
        Self { a: -1.0, b: 0.0 }
    }
}

/// Newton iterations at most (Lin, Lin & Weng's `maxiter`).
const MAX_ITERATIONS: usize = 100;
/// Smallest line-search step (`minstep`).
const MIN_STEP: f64 = 1e-10;
/// Added to the Hessian's diagonal so that it stays positive definite (`sigma`).
const SIGMA: f64 = 1e-12;
/// Gradient components below this end the iterations.
const GRADIENT_TOLERANCE: f64 = 1e-5;

impl PlattScaling {
    /// Fits `(a, b)` to `scores` with `labels` (true = positive). Pairs past the shorter of
    /// the two slices and pairs with a non-finite score are ignored. With no pairs the result
    /// is `a = 0, b = 0` (p = 0.5 everywhere); with one class only, `a = 0` and `b` gives that
    /// class's smoothed target.
    pub fn fit(scores: &[f64], labels: &[bool]) -> Self {
        let data: Vec<(f64, bool)> = scores
            .iter()
            .zip(labels)
            .filter(|(s, _)| s.is_finite())
            .map(|(&s, &l)| (s, l))
            .collect();
        let n_pos = data.iter().filter(|d| d.1).count() as f64;
        let n_neg = data.len() as f64 - n_pos;
        let hi = (n_pos + 1.0) / (n_pos + 2.0);
        let lo = 1.0 / (n_neg + 2.0);
        let t: Vec<f64> = data.iter().map(|d| if d.1 { hi } else { lo }).collect();
        let f = |a: f64, b: f64| -> f64 { data.iter().zip(&t).map(|(&(s, _), &ti)| nll(a * s + b, ti)).sum() };
        let mut a = 0.0;
        let mut b = ((n_neg + 1.0) / (n_pos + 1.0)).ln();
        let mut fval = f(a, b);
        for _ in 0..MAX_ITERATIONS {
            let (mut h11, mut h22, mut h21, mut g1, mut g2) = (SIGMA, SIGMA, 0.0, 0.0, 0.0);
            for (&(s, _), &ti) in data.iter().zip(&t) {
                let z = a * s + b;
                // p = 1 / (1 + e^z), q = 1 - p, both without overflow.
                let (p, q) = if z >= 0.0 {
                    let e = (-z).exp();
                    (e / (1.0 + e), 1.0 / (1.0 + e))
                } else {
                    let e = z.exp();
                    (1.0 / (1.0 + e), e / (1.0 + e))
                };
                let d2 = p * q;
                h11 += s * s * d2;
                h22 += d2;
                h21 += s * d2;
                let d1 = ti - p;
                g1 += s * d1;
                g2 += d1;
            }
            if g1.abs() < GRADIENT_TOLERANCE && g2.abs() < GRADIENT_TOLERANCE {
                break;
            }
            let det = h11 * h22 - h21 * h21;
            let da = -(h22 * g1 - h21 * g2) / det;
            let db = -(-h21 * g1 + h11 * g2) / det;
            let gd = g1 * da + g2 * db;
            let mut step = 1.0;
            while step >= MIN_STEP {
                let (na, nb) = (a + step * da, b + step * db);
                let nf = f(na, nb);
                if nf < fval + 1e-4 * step * gd {
                    (a, b, fval) = (na, nb, nf);
                    break;
                }
                step /= 2.0;
            }
            if step < MIN_STEP {
                break; // line search failed: (a, b) is as good as round-off allows
            }
        }
        Self { a, b }
    }

    /// `p(y = +1 | s) = 1 / (1 + exp(a s + b))`, in `[0, 1]`, evaluated without overflow.
    pub fn probability(&self, s: f64) -> f64 {
        let z = self.a * s + self.b;
        if z >= 0.0 {
            let e = (-z).exp();
            e / (1.0 + e)
        } else {
            1.0 / (1.0 + z.exp())
        }
    }
}

/// `-t log p - (1 - t) log(1 - p)` with `p = 1 / (1 + e^z)`, stable for any `z`.
fn nll(z: f64, t: f64) -> f64 {
    if z >= 0.0 {
        t * z + (-z).exp().ln_1p()
    } else {
        (t - 1.0) * z + z.exp().ln_1p()
    }
}

#[cfg(test)]
#[path = "platt_tests.rs"]
mod tests;
