//! The star-shaped part-based model of P. Felzenszwalb, R. Girshick, D. McAllester and
//! D. Ramanan ("Object Detection with Discriminatively Trained Part-Based Models", PAMI 2010,
//! FGMR below): a root filter, `n` part filters at twice the root's resolution, each with an
//! anchor and a quadratic deformation cost, and a bias. Scored with the generalised distance
//! transform ([`distance_transform`]); parts initialised from the root filter (FGMR section
//! 5.2); trained by latent SVM in [`super::latent`].
//!
//! **Features.** camsim's models score the Dalal-Triggs 2x2-cell blocks of [`HogFeatureMap`]
//! (36 values per block position, stride one cell), not FGMR's 31-dimensional cell features;
//! every position, size and displacement below is in *blocks* (= cells, since blocks step by
//! one cell) of the level concerned.
//!
//! **Score** (FGMR eq. 2 and 8). A root placement is a level `l` of a [`HogPyramid`] and the
//! root's top-left block `(bx, by)` there. Part `i` is scored at level `l - levels_per_octave`
//! (twice the resolution); its anchor `v_i` is its top-left block relative to `2 (bx, by)`,
//! and placing it at `q = 2 (bx, by) + v_i + d` costs `deformation.cost(d)` with
//! `cost(dx, dy) = a_x dx + b_x dx^2 + a_y dy + b_y dy^2` ([`Deformation`]). The placement's
//! score is
//!
//! ```text
//! score(l, bx, by) = R_l(bx, by) + sum_i max_d [P_i(2 (bx, by) + v_i + d) - cost_i(d)] + bias
//! ```
//!
//! with `R_l` the root's and `P_i` part `i`'s [`correlate`] response. The max over `d` for all
//! placements at once is the distance transform of `P_i`, whose argmax gives each part's
//! position (reported and used for the latent feature vector). Parts range over every position
//! where they fit inside the part level's map (FGMR pad their maps instead; camsim does not).
//! Levels `l < levels_per_octave`, whose part level does not exist, have no placements.
//!
//! **Why 2b + v.** Root block `b` covers root-level cells `b, b + 1`, i.e. 2x-level cells
//! `2b .. 2b + 3`; so the root's footprint at the part level starts at block `2b` and spans
//! `2 w + 1` blocks for a root `w` blocks wide ([`interpolate_root`]).

use rayon::prelude::*;

use crate::learn::platt::PlattScaling;
use crate::vision::detect::crops::window_object;
use crate::vision::detect::detector::{DetectOptions, WindowScorer};
use crate::vision::detect::filter::{LinearFilter, ScoreMap, correlate};
use crate::vision::detect::nms::Detection;
use crate::vision::detect::pyramid::HogPyramid;
use crate::vision::detect::window_model::{WindowShape, clip_box};
use crate::vision::distance_transform::{Deformation, distance_transform};
use crate::vision::hog::HogFeatureMap;

/// One part of a [`PartModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The part's filter, scored at twice the root's resolution.
    pub filter: LinearFilter,
    /// The part's top-left block at the part level relative to `2 x` the root's top-left
    /// block, `[x, y]` in part-level blocks (FGMR's `v_i`).
    pub anchor: [i32; 2],
    /// Cost of displacing the part by `d` part-level blocks from its anchor (FGMR's `d_i`).
    pub deformation: Deformation,
}

/// A star-shaped part-based model of one category (module doc): root filter, parts, bias,
/// and the root model's window and calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct PartModel {
    /// Category (class name).
    pub name: String,
    /// The aspect component of the root model it grew from (see
    /// [`CategoryModel::component`](super::window_model::CategoryModel::component)).
    pub component: usize,
    /// The root window in cells (the root filter has `shape.blocks()` blocks).
    pub shape: WindowShape,
    /// Context margin per side as a fraction of the window: a placement claims the object
    /// box [`window_object`] gives.
    pub context_fraction: f64,
    /// The root filter, at the placement's level.
    pub root: LinearFilter,
    /// The parts, at twice the root's resolution.
    pub parts: Vec<Part>,
    /// Added to every placement's score.
    pub bias: f32,
    /// Raw score to probability.
    pub platt: PlattScaling,
}

/// The scores of every root placement at one pyramid level, with the parts' best positions.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelScores {
    /// The root's level.
    pub level: usize,
    /// The parts' level (`level - levels_per_octave`; equal to `level` for a model without
    /// parts).
    pub part_level: usize,
    /// `score(level, bx, by)` at `data[by * width + bx]` (module doc), bias included.
    pub scores: ScoreMap,
    /// Per part, per root placement (same indexing as `scores`): the part's top-left block
    /// `[x, y]` at `part_level` that attains the max.
    pub part_positions: Vec<Vec<[u32; 2]>>,
}

/// One root placement with its parts' positions.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    /// The root's pyramid level.
    pub level: usize,
    /// The root's top-left block `[bx, by]` at `level`.
    pub root: [usize; 2],
    /// Each part's top-left block `[x, y]` at `level - levels_per_octave`.
    pub parts: Vec<[usize; 2]>,
    /// The placement's score (module doc).
    pub score: f32,
}

impl PartModel {
    /// The level `l - levels_per_octave` where parts of a root at `level` are scored, `None`
    /// when that level does not exist (or `Some(level)` for a model without parts).
    pub fn part_level(&self, pyr: &HogPyramid, level: usize) -> Option<usize> {
        if self.parts.is_empty() {
            return (level < pyr.levels.len()).then_some(level);
        }
        let pl = level.checked_sub(pyr.levels_per_octave)?;
        (level < pyr.levels.len()).then_some(pl)
    }

    /// Scores of every root placement at `level` (module doc), `None` where the root does
    /// not fit, the part level does not exist, or a part filter does not fit in the part
    /// level's map. Anchors that fall outside the part map (a block or so at the far edge,
    /// from the rounding of level sizes) still get the best position inside it.
    pub fn score_level(&self, pyr: &HogPyramid, level: usize) -> Option<LevelScores> {
        let part_level = self.part_level(pyr, level)?;
        let root = correlate(&pyr.levels[level].map, &self.root);
        if root.width == 0 || root.height == 0 {
            return None;
        }
        let mut scores = root.clone();
        for s in &mut scores.data {
            *s += self.bias;
        }
        let mut part_positions = Vec::with_capacity(self.parts.len());
        for part in &self.parts {
            let response = correlate(&pyr.levels[part_level].map, &part.filter);
            if response.width == 0 || response.height == 0 {
                return None;
            }
            let best = best_part_positions(&response, part, root.width, root.height);
            for (s, (v, _)) in scores.data.iter_mut().zip(&best) {
                *s += *v;
            }
            part_positions.push(best.into_iter().map(|(_, q)| q).collect());
        }
        Some(LevelScores {
            level,
            part_level,
            scores,
            part_positions,
        })
    }

    /// [`PartModel::score_level`] at every level where the model has placements.
    pub fn score_pyramid(&self, pyr: &HogPyramid) -> Vec<LevelScores> {
        (0..pyr.levels.len()).filter_map(|l| self.score_level(pyr, l)).collect()
    }

    /// The root's footprint `[w, h]` in blocks: its own size. The image box of a placement
    /// is `pyr.block_to_image_box(level, bx, by, w, h)`.
    pub fn root_blocks(&self) -> [usize; 2] {
        [self.root.w_blocks, self.root.h_blocks]
    }
}

impl WindowScorer for PartModel {
    fn category(&self) -> &str {
        &self.name
    }

    /// Every placement with a raw score above `opts.min_raw_score` at the levels that have
    /// part levels, as the object box its root window claims (clipped to the image), best
    /// `opts.max_candidates` raw scores first (stable: ties keep level, row, column order).
    fn detect(&self, pyr: &HogPyramid, opts: &DetectOptions) -> Vec<Detection> {
        let window_px = self.shape.window_px(pyr.cell_px);
        let [rw, rh] = self.root_blocks();
        let per_level: Vec<Vec<(f64, [f64; 4])>> = (0..pyr.levels.len())
            .into_par_iter()
            .map(|level| {
                let Some(ls) = self.score_level(pyr, level) else {
                    return Vec::new();
                };
                let mut out = Vec::new();
                for by in 0..ls.scores.height {
                    for bx in 0..ls.scores.width {
                        let raw = ls.scores.get(bx, by) as f64;
                        if raw > opts.min_raw_score {
                            let window = pyr.block_to_image_box(level, bx, by, rw, rh);
                            let object = window_object(window, window_px, self.context_fraction);
                            out.push((raw, clip_box(object, pyr.image_width, pyr.image_height)));
                        }
                    }
                }
                out
            })
            .collect();
        let mut all: Vec<(f64, [f64; 4])> = per_level.into_iter().flatten().collect();
        all.sort_by(|a, b| b.0.total_cmp(&a.0));
        all.truncate(opts.max_candidates);
        all.into_iter()
            .filter(|(_, b)| b[2] > 0.0 && b[3] > 0.0)
            .map(|(raw, bbox)| Detection {
                category: self.name.clone(),
                bbox,
                score: self.platt.probability(raw),
                raw_score: raw,
            })
            .collect()
    }
}

impl LevelScores {
    /// The placement at root block `(bx, by)` (inside `scores`).
    pub fn placement(&self, bx: usize, by: usize) -> Placement {
        let i = by * self.scores.width + bx;
        Placement {
            level: self.level,
            root: [bx, by],
            parts: self
                .part_positions
                .iter()
                .map(|p| [p[i][0] as usize, p[i][1] as usize])
                .collect(),
            score: self.scores.data[i],
        }
    }
}

/// For every root position `(bx, by)` in a `root_w x root_h` score map (row-major): the max
/// over displacements of `response(q) - cost(q - p)` with the anchor point
/// `p = 2 (bx, by) + anchor`, and the maximising `q`. The response is padded with `-inf` cells so that every
/// anchor point lies inside the transformed map (padded cells are never chosen).
fn best_part_positions(response: &ScoreMap, part: &Part, root_w: usize, root_h: usize) -> Vec<(f32, [u32; 2])> {
    let (w, h) = (response.width as i64, response.height as i64);
    let [ax, ay] = [part.anchor[0] as i64, part.anchor[1] as i64];
    let (min_x, max_x) = (ax, 2 * (root_w as i64 - 1) + ax);
    let (min_y, max_y) = (ay, 2 * (root_h as i64 - 1) + ay);
    let (left, top) = ((-min_x).max(0), (-min_y).max(0));
    let pw = left + w + (max_x - (w - 1)).max(0);
    let ph = top + h + (max_y - (h - 1)).max(0);
    let (pw_u, ph_u) = (pw as usize, ph as usize);
    let mut padded = vec![f32::NEG_INFINITY; pw_u * ph_u];
    for y in 0..h {
        let src = &response.data[(y * w) as usize..((y + 1) * w) as usize];
        let start = ((y + top) * pw + left) as usize;
        padded[start..start + w as usize].copy_from_slice(src);
    }
    let dt = distance_transform(&padded, pw_u, ph_u, &part.deformation);
    let mut out = Vec::with_capacity(root_w * root_h);
    for by in 0..root_h as i64 {
        for bx in 0..root_w as i64 {
            let px = (2 * bx + ax + left) as usize;
            let py = (2 * by + ay + top) as usize;
            let i = py * pw_u + px;
            let q = [(dt.arg_x[i] as i64 - left) as u32, (dt.arg_y[i] as i64 - top) as u32];
            out.push((dt.values[i], q));
        }
    }
    out
}

/// The window of `w x h` blocks at top-left block `(bx, by)` of `map`, appended to `out` in
/// [`LinearFilter`] order (rows of blocks top to bottom). The window must fit.
pub(crate) fn push_window(map: &HogFeatureMap, bx: usize, by: usize, w: usize, h: usize, out: &mut Vec<f32>) {
    let d = map.block_dims;
    for y in by..by + h {
        let start = (y * map.blocks_x + bx) * d;
        out.extend_from_slice(&map.data[start..start + w * d]);
    }
}

/// How [`init_parts`] chooses parts (FGMR section 5.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartInitOptions {
    /// Number of parts; `None` = 6 (FGMR's choice) where the parts can each be at least
    /// `min_part_blocks` large, fewer for a small root. Default `None`.
    pub parts: Option<usize>,
    /// Fraction of the interpolated root's area the parts cover together (FGMR: `6 a` is 80%
    /// of the root's area). Default `0.8`.
    pub coverage: f64,
    /// The smallest part area in part-level blocks when the number of parts is automatic.
    /// Default `9` (a 3x3-block part).
    pub min_part_blocks: usize,
    /// Initial deformation of every part. Default `(a_x, b_x, a_y, b_y) = (0, 0.1, 0, 0.1)`,
    /// FGMR's `d_i = (0, 0, .1, .1)` in their `(dx, dy, dx^2, dy^2)` order.
    pub deformation: Deformation,
}

impl Default for PartInitOptions {
    fn default() -> Self {
        Self {
            parts: None,
            coverage: 0.8,
            min_part_blocks: 9,
            deformation: Deformation {
                dx: 0.0,
                dx2: 0.1,
                dy: 0.0,
                dy2: 0.1,
            },
        }
    }
}

/// The root filter resampled to twice its resolution: `(2 w + 1) x (2 h + 1)` blocks, its
/// footprint at the part level (module doc). Part-level block `j` (relative to `2 b`) is
/// centred on root block coordinate `(j - 1) / 2`, and takes the bilinear interpolation of the
/// root's blocks there (clamped at the edges).
pub fn interpolate_root(root: &LinearFilter) -> LinearFilter {
    let (w2, h2, d) = (2 * root.w_blocks + 1, 2 * root.h_blocks + 1, root.dims);
    let mut out = LinearFilter::zeros(w2, h2, d);
    if root.is_empty() {
        return out;
    }
    let taps = |j: usize, n: usize| -> (usize, usize, f32) {
        let c = ((j as f32 - 1.0) * 0.5).clamp(0.0, (n - 1) as f32);
        let i0 = c.floor() as usize;
        let i1 = (i0 + 1).min(n - 1);
        (i0, i1, c - i0 as f32)
    };
    for y in 0..h2 {
        let (y0, y1, fy) = taps(y, root.h_blocks);
        for x in 0..w2 {
            let (x0, x1, fx) = taps(x, root.w_blocks);
            let dst = (y * w2 + x) * d;
            let (a, b, c, e) = (
                root.block(x0, y0),
                root.block(x1, y0),
                root.block(x0, y1),
                root.block(x1, y1),
            );
            for k in 0..d {
                let top = a[k] * (1.0 - fx) + b[k] * fx;
                let bottom = c[k] * (1.0 - fx) + e[k] * fx;
                out.weights[dst + k] = top * (1.0 - fy) + bottom * fy;
            }
        }
    }
    out
}

/// FGMR section 5.2's part initialisation: interpolate the root to twice its resolution
/// ([`interpolate_root`]); choose a part area `a` with `n a = coverage x` the interpolated
/// root's area; then `n` times greedily take the rectangle of about that area (every width,
/// with the height rounding `a / width`, aspect ratio at most 3) that holds the most positive
/// energy (sum of squared positive weights), set it as a part with the interpolated weights
/// there as its filter and its position as its anchor, and zero the energy there. Ties go to
/// the first shape (narrowest) and position (top, then left). Deterministic.
pub fn init_parts(root: &LinearFilter, opts: &PartInitOptions) -> Vec<Part> {
    let fine = interpolate_root(root);
    let (w2, h2, d) = (fine.w_blocks, fine.h_blocks, fine.dims);
    let area = (w2 * h2) as f64;
    if root.is_empty() {
        return Vec::new();
    }
    let n = match opts.parts {
        Some(n) => n,
        None => ((opts.coverage * area / opts.min_part_blocks.max(1) as f64).floor() as usize).clamp(1, 6),
    };
    if n == 0 {
        return Vec::new();
    }
    let a = (opts.coverage * area / n as f64).max(1.0);
    let mut shapes = Vec::new();
    for pw in 1..=w2 {
        let ph = ((a / pw as f64).round() as usize).clamp(1, h2);
        if pw.max(ph) as f64 <= 3.0 * pw.min(ph) as f64 && !shapes.contains(&(pw, ph)) {
            shapes.push((pw, ph));
        }
    }
    if shapes.is_empty() {
        let s = (a.sqrt().round() as usize).clamp(1, w2.min(h2));
        shapes.push((s, s));
    }
    let mut energy: Vec<f64> = fine
        .weights
        .chunks_exact(d)
        .map(|b| b.iter().map(|&v| (v.max(0.0) as f64).powi(2)).sum())
        .collect();
    let mut parts = Vec::with_capacity(n);
    for _ in 0..n {
        let sat = summed_area(&energy, w2, h2);
        let rect = |x: usize, y: usize, pw: usize, ph: usize| {
            sat[(y + ph) * (w2 + 1) + x + pw] - sat[y * (w2 + 1) + x + pw] - sat[(y + ph) * (w2 + 1) + x]
                + sat[y * (w2 + 1) + x]
        };
        let mut best = (-1.0, 0, 0, shapes[0].0, shapes[0].1);
        for &(pw, ph) in &shapes {
            for y in 0..=h2 - ph {
                for x in 0..=w2 - pw {
                    let e = rect(x, y, pw, ph);
                    if e > best.0 + 1e-12 * best.0 {
                        best = (e, x, y, pw, ph);
                    }
                }
            }
        }
        let (_, x, y, pw, ph) = best;
        let mut filter = LinearFilter::zeros(pw, ph, d);
        for yy in 0..ph {
            let src = ((y + yy) * w2 + x) * d;
            filter.weights[yy * pw * d..(yy + 1) * pw * d].copy_from_slice(&fine.weights[src..src + pw * d]);
            for e in &mut energy[(y + yy) * w2 + x..(y + yy) * w2 + x + pw] {
                *e = 0.0;
            }
        }
        parts.push(Part {
            filter,
            anchor: [x as i32, y as i32],
            deformation: opts.deformation,
        });
    }
    parts
}

/// Summed-area table of a `w x h` map, `(w + 1) x (h + 1)` with a zero first row and column.
fn summed_area(v: &[f64], w: usize, h: usize) -> Vec<f64> {
    let mut s = vec![0.0; (w + 1) * (h + 1)];
    for y in 0..h {
        let mut row = 0.0;
        for x in 0..w {
            row += v[y * w + x];
            s[(y + 1) * (w + 1) + x + 1] = s[y * (w + 1) + x + 1] + row;
        }
    }
    s
}

#[cfg(test)]
#[path = "parts_tests.rs"]
pub(crate) mod tests;
