//! Generalised distance transform of a sampled function under a separable quadratic cost
//! (P. F. Felzenszwalb and D. P. Huttenlocher, "Distance Transforms of Sampled Functions",
//! Theory of Computing 8, 2012, section 3: the lower envelope of parabolas), in the max form
//! that part-based models score with (P. F. Felzenszwalb, R. B. Girshick, D. McAllester and
//! D. Ramanan, "Object Detection with Discriminatively Trained Part-Based Models", PAMI 2010,
//! eq. 4 and section 3.2):
//!
//! ```text
//! D(p) = max_q [ s(q) - cost(q - p) ],
//! cost(ddx, ddy) = dx ddx + dx2 ddx^2 + dy ddy + dy2 ddy^2,
//! ```
//!
//! over every cell `q` of the map, with the maximising `q` (where a part goes when the root
//! is at `p`). The cost separates in x and y, so `D` is two 1-D transforms, rows then columns,
//! each O(n) by the lower envelope of the parabolas `-s(q) + cost(q - p)` in `p` (all of the
//! same curvature `dx2` or `dy2`).
//!
//! **Layout**: maps are row-major, `width` cells per row, cell `(x, y)` at `y * width + x`,
//! x right and y down (DESIGN.md); displacements in cells.
//!
//! **Special values**: a score of `-inf` (or NaN, read as `-inf`) is a cell that can never
//! be chosen; `+inf` is read as `f32::MAX`. Where no finite cell exists in reach, the value is
//! `-inf` and the argmax is `p` itself. Where two cells tie exactly, either may be returned
//! (the value is the same).
//!
//! **Precision**: the envelope is built in f64, and each value is evaluated afresh as
//! `s(q) - cost(q - p)` in f64 at the chosen `q` and rounded once to f32: it equals the brute
//! force maximum (in f64, rounded) wherever the maximiser is unique beyond round-off.
//!
//! A cost with `dx2 <= 0` or `dy2 <= 0` (or non-finite coefficients) has no parabola
//! envelope; that axis is then transformed by brute force, O(n^2) per row or column, with the
//! same result definition.

/// Deformation cost coefficients of a part (FGMR's `d_i`, per cell of displacement):
/// `cost(ddx, ddy) = dx ddx + dx2 ddx^2 + dy ddy + dy2 ddy^2` for a displacement
/// `(ddx, ddy) = q - p` (x right, y down). `dx2, dy2 > 0` for the O(n) algorithm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deformation {
    /// Linear cost per cell of x displacement.
    pub dx: f32,
    /// Quadratic cost per squared cell of x displacement (> 0).
    pub dx2: f32,
    /// Linear cost per cell of y displacement.
    pub dy: f32,
    /// Quadratic cost per squared cell of y displacement (> 0).
    pub dy2: f32,
}

impl Default for Deformation {
    /// Zero linear terms and quadratic terms of 0.1 per squared cell: a mild, symmetric
    /// starting cost for a new part.
    fn default() -> Self {
        Self {
            dx: 0.0,
            dx2: 0.1,
            dy: 0.0,
            dy2: 0.1,
        }
    }
}

impl Deformation {
    /// The cost of a displacement `(ddx, ddy) = q - p` in cells, in f64.
    pub fn cost(&self, ddx: f64, ddy: f64) -> f64 {
        self.dx as f64 * ddx + self.dx2 as f64 * ddx * ddx + self.dy as f64 * ddy + self.dy2 as f64 * ddy * ddy
    }
}

/// The transformed map: `values[y * width + x] = D(x, y)`, reached from the cell
/// `(arg_x[i], arg_y[i])`.
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceTransform {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `D(p)`, row-major.
    pub values: Vec<f32>,
    /// x of the maximising cell `q`, row-major.
    pub arg_x: Vec<u32>,
    /// y of the maximising cell `q`, row-major.
    pub arg_y: Vec<u32>,
}

/// `D(p) = max_q [s(q) - cost(q - p)]` over a `width x height` map `scores` (row-major) and
/// the maximising cells (module notes). Missing values (`scores` shorter than
/// `width * height`) count as `-inf`; extra values are ignored.
pub fn distance_transform(scores: &[f32], width: usize, height: usize, def: &Deformation) -> DistanceTransform {
    let n = width * height;
    let read = |i: usize| -> f64 {
        match scores.get(i) {
            Some(&v) if v.is_nan() => f64::NEG_INFINITY,
            Some(&v) if v == f32::INFINITY => f32::MAX as f64,
            Some(&v) => v as f64,
            None => f64::NEG_INFINITY,
        }
    };
    let mut out = DistanceTransform {
        width,
        height,
        values: vec![f32::NEG_INFINITY; n],
        arg_x: vec![0; n],
        arg_y: vec![0; n],
    };
    if n == 0 {
        return out;
    }
    let mut env = Envelope::default();
    // Pass 1: along each row, m(x, y) = max_qx [s(qx, y) - cx(qx - x)], argmax ax(x, y).
    let mut row_val = vec![f64::NEG_INFINITY; n];
    let mut row_arg = vec![0u32; n];
    let mut f = vec![0.0f64; width.max(height)];
    for y in 0..height {
        for (x, fx) in f[..width].iter_mut().enumerate() {
            *fx = read(y * width + x);
        }
        let r = y * width..(y + 1) * width;
        env.transform(
            &f[..width],
            def.dx as f64,
            def.dx2 as f64,
            &mut row_val[r.clone()],
            &mut row_arg[r],
        );
    }
    // Pass 2: along each column of m, D(x, y) = max_qy [m(x, qy) - cy(qy - y)].
    let mut col_val = vec![0.0f64; height];
    let mut col_arg = vec![0u32; height];
    for x in 0..width {
        for (y, fy) in f[..height].iter_mut().enumerate() {
            *fy = row_val[y * width + x];
        }
        env.transform(&f[..height], def.dy as f64, def.dy2 as f64, &mut col_val, &mut col_arg);
        for y in 0..height {
            let i = y * width + x;
            if col_val[y] == f64::NEG_INFINITY {
                out.arg_x[i] = x as u32;
                out.arg_y[i] = y as u32;
                continue;
            }
            let qy = col_arg[y] as usize;
            let qx = row_arg[qy * width + x] as usize;
            out.arg_x[i] = qx as u32;
            out.arg_y[i] = qy as u32;
            let v = read(qy * width + qx) - def.cost(qx as f64 - x as f64, qy as f64 - y as f64);
            out.values[i] = v as f32;
        }
    }
    out
}

/// Work space of the 1-D transform (reused across rows and columns).
#[derive(Default)]
struct Envelope {
    /// Locations of the parabolas of the lower envelope (the first `k + 1` are in use).
    v: Vec<usize>,
    /// `z[j]..z[j + 1]` is where parabola `v[j]` is lowest.
    z: Vec<f64>,
    /// `F(q) = -f(q) + a q + b q^2`.
    big_f: Vec<f64>,
}

impl Envelope {
    /// `out[p] = max_q [f(q) - a (q - p) - b (q - p)^2]` and its `q`, for `p, q` in `0..n`
    /// (Felzenszwalb & Huttenlocher's algorithm 1 on the negated function).
    fn transform(&mut self, f: &[f64], a: f64, b: f64, out: &mut [f64], arg: &mut [u32]) {
        let n = f.len();
        if !(b > 0.0 && b.is_finite() && a.is_finite()) {
            brute_force_1d(f, a, b, out, arg);
            return;
        }
        // Minimise h_q(p) = -f(q) + a (q - p) + b (q - p)^2: parabolas r < q cross at
        // p = (F(q) - F(r)) / (2 b (q - r)). Cells at -inf have no parabola.
        self.big_f.clear();
        self.big_f.extend(f.iter().enumerate().map(|(q, &fq)| {
            let q = q as f64;
            -fq + a * q + b * q * q
        }));
        self.v.resize(n, 0);
        self.z.resize(n + 1, 0.0);
        let Some(first) = f.iter().position(|&v| v > f64::NEG_INFINITY) else {
            for p in 0..n {
                out[p] = f64::NEG_INFINITY;
                arg[p] = p as u32;
            }
            return;
        };
        let (v, z, big_f) = (&mut self.v, &mut self.z, &self.big_f);
        let mut k = 0;
        v[0] = first;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in first + 1..n {
            if f[q] == f64::NEG_INFINITY {
                continue;
            }
            loop {
                let r = v[k];
                // Finite (every F here is finite), so z[0] = -inf is never passed.
                let s = (big_f[q] - big_f[r]) / (2.0 * b * (q - r) as f64);
                if k > 0 && s <= z[k] {
                    k -= 1;
                    continue;
                }
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
        }
        let mut j = 0;
        for p in 0..n {
            while z[j + 1] < p as f64 {
                j += 1;
            }
            let q = v[j];
            let d = q as f64 - p as f64;
            out[p] = f[q] - a * d - b * d * d;
            arg[p] = q as u32;
        }
    }
}

/// The 1-D transform by trying every `q` (any cost, O(n^2)); ties go to the smaller `q`.
fn brute_force_1d(f: &[f64], a: f64, b: f64, out: &mut [f64], arg: &mut [u32]) {
    for p in 0..f.len() {
        let (mut best, mut best_q) = (f64::NEG_INFINITY, p);
        for (q, &fq) in f.iter().enumerate() {
            if fq == f64::NEG_INFINITY {
                continue;
            }
            let d = q as f64 - p as f64;
            let v = fq - a * d - b * d * d;
            if v > best {
                (best, best_q) = (v, q);
            }
        }
        out[p] = best;
        arg[p] = best_q as u32;
    }
}

#[cfg(test)]
#[path = "distance_transform_tests.rs"]
mod tests;
