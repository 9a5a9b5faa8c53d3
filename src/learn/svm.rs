//! Linear support vector machine trained by dual coordinate descent (C.-J. Hsieh, K.-W. Chang,
//! C.-J. Lin, S. S. Keerthi and S. Sundararajan, "A Dual Coordinate Descent Method for
//! Large-scale Linear SVM", ICML 2008), as liblinear's `solve_l2r_l1l2_svc` does (solver types
//! 3, L1-loss = hinge, and 1, L2-loss = squared hinge, both on the dual).
//!
//! **Problem** (liblinear's, with its bias handling): every row `x_i` (`dims` values) is
//! extended by one constant feature `B` ([`SvmOptions::bias`], liblinear's `-B`), `x~_i =
//! [x_i, B]`, and the solver minimises over `w~ = [w, w_b]`
//!
//! ```text
//! P(w~) = 0.5 |w~|^2 + sum_i C_i max(0, 1 - y_i w~.x~_i)        (hinge, SvmLoss::Hinge)
//! P(w~) = 0.5 |w~|^2 + sum_i C_i max(0, 1 - y_i w~.x~_i)^2      (SvmLoss::SquaredHinge)
//! ```
//!
//! with `C_i = C * positive_weight` for positives and `C` for negatives (liblinear's `-wi`).
//! **The bias is regularised** (its `w_b^2` is in `|w~|^2`), exactly as in liblinear: the
//! decision is `f(x) = w.x + b` with `b = w_b B`, so a larger `B` regularises `b` less. `B = 0`
//! trains a classifier through the origin.
//!
//! **Dual**: `min_a 0.5 a^T Q a - sum a_i`, `0 <= a_i <= U_i`, `Q_ij = y_i y_j x~_i.x~_j +
//! D_ii delta_ij`, with `U_i = C_i, D_ii = 0` (hinge) or `U_i = inf, D_ii = 1 / (2 C_i)`
//! (squared hinge); `w~ = sum a_i y_i x~_i` is kept up to date so that one coordinate step
//! costs two passes over one contiguous row. Rows are visited in a random order drawn anew
//! every epoch from [`crate::random::RandomStream::seeded`]`(seed)`: training is deterministic
//! (bit-identical for the same inputs). `w~` is held in `f64`, the rows stay `f32`.
//!
//! **Stopping** (liblinear's): the projected gradient `PG_i` of each visited coordinate; stop
//! when `max PG - min PG <= tolerance` over an epoch (liblinear's `eps`, 0.1 by default), or
//! after `max_epochs` epochs. With shrinking (liblinear's default) bound variables whose
//! gradient points outward by more than the last epoch's extremes are left out of later
//! epochs, and the full set is checked again before stopping.
//!
//! **Warm starts** come from a previous solution's dual variables, never from a bare weight
//! vector: a `w` alone does not give a feasible `a` with `w~ = sum a_i y_i x~_i` on new data,
//! and dual descent from an inconsistent `w~` would converge to the wrong point. Hard-negative
//! mining keeps the rows of the previous round (possibly with rows whose `a_i = 0` removed,
//! which leaves `w~` unchanged) first and appends the new ones; [`LinearSvm::train_warm`]
//! starts their `a_i` from the previous values (clipped to the new bounds) and `w~` is
//! recomputed from them, so the warm start is exact whatever changed.

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::random::RandomStream;

/// What [`select_c`] returns: `(best C, its model, [(C, validation accuracy)] in grid order)`.
pub type SelectedC = (f64, LinearSvm, Vec<(f64, f64)>);

/// The C values [`select_c`] tries by default.
pub const DEFAULT_C_GRID: [f64; 5] = [0.001, 0.01, 0.1, 1.0, 10.0];

/// The loss of the primal problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SvmLoss {
    /// `max(0, 1 - y f)` (liblinear `-s 3`, L2-regularised L1-loss dual). The default.
    #[default]
    Hinge,
    /// `max(0, 1 - y f)^2` (liblinear `-s 1`, L2-regularised L2-loss dual).
    SquaredHinge,
}

/// Options of [`LinearSvm::train`]; defaults are liblinear's.
#[derive(Clone, Debug, PartialEq)]
pub struct SvmOptions {
    /// Cost `C` of a margin violation (> 0, finite). Default 1.
    pub c: f64,
    /// The constant feature `B` appended to every row (liblinear's `-B`; >= 0, finite; 0 = no
    /// bias). The bias weight is regularised like every other weight. Default 1.
    pub bias: f64,
    /// Stopping tolerance on the projected-gradient spread `max PG - min PG` of an epoch
    /// (liblinear's `-e`). Default 0.1.
    pub tolerance: f64,
    /// Most epochs (passes over the rows). Default 1000 (liblinear's limit).
    pub max_epochs: usize,
    /// Factor on `C` for the positives (`C_+ = C * positive_weight`, liblinear's `-w1`) for
    /// unbalanced data; > 0, finite. Default 1.
    pub positive_weight: f64,
    /// Seed of the per-epoch permutation. Default 0.
    pub seed: u64,
    /// The loss. Default [`SvmLoss::Hinge`].
    pub loss: SvmLoss,
    /// liblinear's shrinking heuristic. Default true.
    pub shrinking: bool,
    /// Record the primal objective `P(w~)` after every epoch in [`SvmReport::primal_per_epoch`]
    /// (one more pass over the data per epoch). Default false.
    pub record_objective: bool,
}

impl Default for SvmOptions {
    fn default() -> Self {
        Self {
            c: 1.0,
            bias: 1.0,
            tolerance: 0.1,
            max_epochs: 1000,
            positive_weight: 1.0,
            seed: 0,
            loss: SvmLoss::Hinge,
            shrinking: true,
            record_objective: false,
        }
    }
}

/// A linear classifier `f(x) = weights . x + bias`; positive `f` is the positive class.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSvm {
    /// `w`, one weight per feature.
    pub weights: Vec<f32>,
    /// `b = w_b B` (already multiplied by the bias feature).
    pub bias: f32,
}

/// How training went.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SvmReport {
    /// Epochs run.
    pub epochs: usize,
    /// Whether the stopping rule was met (false: `max_epochs` ran out).
    pub converged: bool,
    /// `max PG - min PG` of the last epoch (over all rows when converged).
    pub final_pg_gap: f64,
    /// Primal objective `P(w~)` of the returned solution (liblinear's problem, bias weight
    /// included).
    pub primal_objective: f64,
    /// Dual objective `D(a) = sum a_i - 0.5 a^T Q a` (<= primal; equal at the optimum).
    pub dual_objective: f64,
    /// Rows with `a_i > 0` (support vectors).
    pub support_vectors: usize,
    /// `P(w~)` before the first epoch and after each one, when
    /// [`SvmOptions::record_objective`] is set (empty otherwise).
    pub primal_per_epoch: Vec<f64>,
    /// `D(a)` before the first epoch and after each one, when
    /// [`SvmOptions::record_objective`] is set (empty otherwise). Non-decreasing: every
    /// coordinate step maximises `D` exactly along its coordinate.
    pub dual_per_epoch: Vec<f64>,
}

/// A trained model with its dual variables (for warm starts) and its [`SvmReport`].
#[derive(Clone, Debug, PartialEq)]
pub struct SvmSolution {
    /// The classifier.
    pub model: LinearSvm,
    /// The dual variables `a_i`, one per row.
    pub alphas: Vec<f64>,
    /// How training went.
    pub report: SvmReport,
}

impl LinearSvm {
    /// Trains on `n = y.len()` rows of `dims` features (`x` row-major, `n * dims` values) with
    /// labels `+1` / `-1`. Errors ([`Error::Usage`]) on empty data, `dims = 0`, mismatched
    /// lengths, labels other than +-1, non-finite features and options out of range.
    pub fn train(x: &[f32], dims: usize, y: &[i8], opts: &SvmOptions) -> Result<Self> {
        Ok(Self::train_warm(x, dims, y, opts, None)?.model)
    }

    /// As [`LinearSvm::train`], starting from the dual variables `init_alphas` of a previous
    /// solution for the first `init_alphas.len()` rows (`<= n`; the rest start at 0), clipped
    /// to `[0, U_i]`. `w~` is recomputed from them, so the start is feasible and exact (see the
    /// module notes). Returns the solution with its alphas and report.
    pub fn train_warm(
        x: &[f32],
        dims: usize,
        y: &[i8],
        opts: &SvmOptions,
        init_alphas: Option<&[f64]>,
    ) -> Result<SvmSolution> {
        validate(x, dims, y, opts)?;
        if let Some(a) = init_alphas {
            if a.len() > y.len() {
                return Err(Error::Usage(format!(
                    "SVM warm start: {} alphas for {} rows",
                    a.len(),
                    y.len()
                )));
            }
            if a.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(Error::Usage("SVM warm start: alphas must be finite and >= 0".into()));
            }
        }
        Ok(solve(x, dims, y, opts, init_alphas.unwrap_or(&[])))
    }

    /// The decision value `w.x + b` of one row (`row.len()` must equal `weights.len()`; extra
    /// values are ignored, missing ones count as 0).
    pub fn decision(&self, row: &[f32]) -> f32 {
        (dot(row, &self.weights) + self.bias as f64) as f32
    }

    /// The predicted label, `+1` where `decision > 0`, else `-1`.
    pub fn predict(&self, row: &[f32]) -> i8 {
        if self.decision(row) > 0.0 { 1 } else { -1 }
    }

    /// `0.5 |w|^2 + c sum_i max(0, 1 - y_i f(x_i))` over the rows of `x`: the textbook SVM
    /// primal with an unregularised bias (`|w|^2` over the feature weights only) and one cost
    /// for both classes. The solver's own objective (bias weight regularised, per-class
    /// costs) is [`LinearSvm::primal_objective`].
    pub fn hinge_objective(&self, x: &[f32], dims: usize, y: &[i8], c: f64) -> f64 {
        let ww: f64 = self.weights.iter().map(|&v| v as f64 * v as f64).sum();
        0.5 * ww + c * loss_sum(self, x, dims, y, SvmLoss::Hinge, 1.0)
    }

    /// The objective `P(w~)` the solver minimises under `opts` (module notes): the bias weight
    /// `w_b = b / B` enters `|w~|^2` (for `B = 0` the bias must be 0 and adds nothing), costs
    /// are per class, the loss is `opts.loss`.
    pub fn primal_objective(&self, x: &[f32], dims: usize, y: &[i8], opts: &SvmOptions) -> f64 {
        let mut ww: f64 = self.weights.iter().map(|&v| v as f64 * v as f64).sum();
        if opts.bias > 0.0 {
            let wb = self.bias as f64 / opts.bias;
            ww += wb * wb;
        }
        0.5 * ww + opts.c * loss_sum(self, x, dims, y, opts.loss, opts.positive_weight)
    }

    /// Fraction of rows whose [`LinearSvm::predict`] equals the label (0 for no rows).
    pub fn accuracy(&self, x: &[f32], dims: usize, y: &[i8]) -> f64 {
        if y.is_empty() || dims == 0 {
            return 0.0;
        }
        let hits = x
            .chunks_exact(dims)
            .zip(y)
            .filter(|(row, yi)| self.predict(row) == **yi)
            .count();
        hits as f64 / y.len() as f64
    }
}

/// Trains one SVM per `C` of `grid` (`opts.c` is replaced) on the training rows and keeps the
/// one with the best accuracy on the validation rows; ties go to the smaller `C`. Returns
/// `(C, model, [(C, validation accuracy)] in grid order)`. Errors as [`LinearSvm::train`] for
/// either set, and on an empty grid or a `C` that is not finite and > 0.
pub fn select_c(
    train_x: &[f32],
    train_y: &[i8],
    val_x: &[f32],
    val_y: &[i8],
    dims: usize,
    grid: &[f64],
    opts: &SvmOptions,
) -> Result<SelectedC> {
    if grid.is_empty() {
        return Err(Error::Usage("select_c: empty C grid".into()));
    }
    validate(train_x, dims, train_y, opts)?;
    validate(val_x, dims, val_y, opts)?;
    // The C values train independently (in parallel; each run is deterministic).
    let trained: Vec<(f64, f64, LinearSvm)> = grid
        .par_iter()
        .map(|&c| {
            let o = SvmOptions { c, ..opts.clone() };
            let model = LinearSvm::train(train_x, dims, train_y, &o)?;
            Ok((c, model.accuracy(val_x, dims, val_y), model))
        })
        .collect::<Result<_>>()?;
    let scores = trained.iter().map(|t| (t.0, t.1)).collect();
    let mut best: Option<(f64, f64, LinearSvm)> = None;
    for (c, acc, model) in trained {
        let better = match &best {
            None => true,
            Some((bc, ba, _)) => acc > *ba || (acc == *ba && c < *bc),
        };
        if better {
            best = Some((c, acc, model));
        }
    }
    let Some((c, _, model)) = best else {
        return Err(Error::Usage("select_c: empty C grid".into()));
    };
    Ok((c, model, scores))
}

fn validate(x: &[f32], dims: usize, y: &[i8], opts: &SvmOptions) -> Result<()> {
    let bad = |m: String| Err(Error::Usage(format!("SVM: {m}")));
    if y.is_empty() {
        return bad("no training rows".into());
    }
    if dims == 0 {
        return bad("dims must be > 0".into());
    }
    if x.len() != y.len().saturating_mul(dims) {
        return bad(format!("{} values for {} rows of {dims} features", x.len(), y.len()));
    }
    if let Some(l) = y.iter().find(|&&l| l != 1 && l != -1) {
        return bad(format!("label {l}: labels must be +1 or -1"));
    }
    if x.iter().any(|v| !v.is_finite()) {
        return bad("non-finite feature value".into());
    }
    if !(opts.c.is_finite() && opts.c > 0.0) {
        return bad(format!("C = {} must be finite and > 0", opts.c));
    }
    if !(opts.positive_weight.is_finite() && opts.positive_weight > 0.0) {
        return bad(format!(
            "positive_weight = {} must be finite and > 0",
            opts.positive_weight
        ));
    }
    if !(opts.bias.is_finite() && opts.bias >= 0.0) {
        return bad(format!("bias = {} must be finite and >= 0", opts.bias));
    }
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0) {
        return bad(format!("tolerance = {} must be finite and > 0", opts.tolerance));
    }
    Ok(())
}

/// `sum_i C_i/C * loss(y_i f(x_i))` with the class weight on positives.
fn loss_sum(m: &LinearSvm, x: &[f32], dims: usize, y: &[i8], loss: SvmLoss, pos_weight: f64) -> f64 {
    if dims == 0 {
        return 0.0;
    }
    x.chunks_exact(dims)
        .zip(y)
        .map(|(row, &yi)| {
            let f = dot(row, &m.weights) + m.bias as f64;
            let h = (1.0 - yi as f64 * f).max(0.0);
            let l = match loss {
                SvmLoss::Hinge => h,
                SvmLoss::SquaredHinge => h * h,
            };
            if yi > 0 { pos_weight * l } else { l }
        })
        .sum()
}

/// `row . w` in f64 with four partial sums (so the compiler can vectorise).
#[inline]
fn dot<W: Copy + Into<f64>>(row: &[f32], w: &[W]) -> f64 {
    let n = row.len().min(w.len());
    let (r, w) = (&row[..n], &w[..n]);
    let mut acc = [0.0f64; 4];
    let mut rc = r.chunks_exact(4);
    let mut wc = w.chunks_exact(4);
    for (a, b) in (&mut rc).zip(&mut wc) {
        for k in 0..4 {
            acc[k] += a[k] as f64 * b[k].into();
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (a, b) in rc.remainder().iter().zip(wc.remainder()) {
        s += *a as f64 * (*b).into();
    }
    s
}

/// `w += d * row`.
#[inline]
fn axpy(w: &mut [f64], d: f64, row: &[f32]) {
    for (wi, &r) in w.iter_mut().zip(row) {
        *wi += d * r as f64;
    }
}

/// liblinear's `solve_l2r_l1l2_svc` on validated input.
fn solve(x: &[f32], dims: usize, y: &[i8], opts: &SvmOptions, init: &[f64]) -> SvmSolution {
    let n = y.len();
    let bias = opts.bias;
    let cost = |yi: i8| if yi > 0 { opts.c * opts.positive_weight } else { opts.c };
    let (diag, upper): (Vec<f64>, Vec<f64>) = y
        .iter()
        .map(|&yi| match opts.loss {
            SvmLoss::Hinge => (0.0, cost(yi)),
            SvmLoss::SquaredHinge => (0.5 / cost(yi), f64::INFINITY),
        })
        .unzip();
    let rows = |i: usize| &x[i * dims..(i + 1) * dims];
    // w~ = [w, w_b] held in f64; QD_i = |x~_i|^2 + D_ii.
    let mut w = vec![0.0f64; dims];
    let mut wb = 0.0f64;
    let mut alpha = vec![0.0f64; n];
    let mut qd = vec![0.0f64; n];
    for i in 0..n {
        let row = rows(i);
        qd[i] = dot(row, row) + bias * bias + diag[i];
        if let Some(&a0) = init.get(i) {
            alpha[i] = a0.min(upper[i]);
            if alpha[i] > 0.0 {
                let d = alpha[i] * y[i] as f64;
                axpy(&mut w, d, row);
                wb += d * bias;
            }
        }
    }
    let mut index: Vec<usize> = (0..n).collect();
    let mut active = n;
    let mut rng = RandomStream::seeded(opts.seed);
    let (mut pg_max_old, mut pg_min_old) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut report = SvmReport::default();
    let objective = |w: &[f64], wb: f64| {
        let m = to_model(w, wb, bias);
        m.primal_objective(x, dims, y, opts)
    };
    let dual_of = |w: &[f64], wb: f64, alpha: &[f64]| {
        let ww: f64 = w.iter().map(|v| v * v).sum::<f64>() + wb * wb;
        let mut dual = -0.5 * ww;
        for (a, d) in alpha.iter().zip(&diag) {
            dual += a - 0.5 * a * a * d;
        }
        dual
    };
    if opts.record_objective {
        report.primal_per_epoch.push(objective(&w, wb));
        report.dual_per_epoch.push(dual_of(&w, wb, &alpha));
    }
    let mut gap = f64::INFINITY;
    while report.epochs < opts.max_epochs {
        let (mut pg_max, mut pg_min) = (f64::NEG_INFINITY, f64::INFINITY);
        for s in (1..active).rev() {
            index.swap(s, rng.below(s + 1));
        }
        let mut s = 0;
        while s < active {
            let i = index[s];
            let yi = y[i] as f64;
            let row = rows(i);
            let g = yi * (dot(row, &w) + wb * bias) - 1.0 + alpha[i] * diag[i];
            let u = upper[i];
            let mut pg = 0.0;
            if alpha[i] == 0.0 {
                if opts.shrinking && g > pg_max_old {
                    active -= 1;
                    index.swap(s, active);
                    continue;
                } else if g < 0.0 {
                    pg = g;
                }
            } else if alpha[i] == u {
                if opts.shrinking && g < pg_min_old {
                    active -= 1;
                    index.swap(s, active);
                    continue;
                } else if g > 0.0 {
                    pg = g;
                }
            } else {
                pg = g;
            }
            pg_max = pg_max.max(pg);
            pg_min = pg_min.min(pg);
            if pg.abs() > 1e-12 {
                let old = alpha[i];
                // A zero row with B = 0 (QD = 0, hinge only) cannot move w: its best alpha is U.
                alpha[i] = if qd[i] > 0.0 {
                    (old - g / qd[i]).clamp(0.0, u)
                } else {
                    u
                };
                let d = (alpha[i] - old) * yi;
                if d != 0.0 {
                    axpy(&mut w, d, row);
                    wb += d * bias;
                }
            }
            s += 1;
        }
        report.epochs += 1;
        if opts.record_objective {
            report.primal_per_epoch.push(objective(&w, wb));
            report.dual_per_epoch.push(dual_of(&w, wb, &alpha));
        }
        gap = if pg_max >= pg_min { pg_max - pg_min } else { 0.0 };
        if gap <= opts.tolerance {
            if active == n {
                report.converged = true;
                break;
            }
            active = n;
            pg_max_old = f64::INFINITY;
            pg_min_old = f64::NEG_INFINITY;
            continue;
        }
        pg_max_old = if pg_max <= 0.0 { f64::INFINITY } else { pg_max };
        pg_min_old = if pg_min >= 0.0 { f64::NEG_INFINITY } else { pg_min };
    }
    report.final_pg_gap = gap;
    report.dual_objective = dual_of(&w, wb, &alpha);
    report.support_vectors = alpha.iter().filter(|&&a| a > 0.0).count();
    let model = to_model(&w, wb, bias);
    report.primal_objective = model.primal_objective(x, dims, y, opts);
    SvmSolution {
        model,
        alphas: alpha,
        report,
    }
}

fn to_model(w: &[f64], wb: f64, bias: f64) -> LinearSvm {
    LinearSvm {
        weights: w.iter().map(|&v| v as f32).collect(),
        bias: (wb * bias) as f32,
    }
}

#[cfg(test)]
#[path = "svm_tests.rs"]
mod tests;
