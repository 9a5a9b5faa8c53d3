//! One-to-one matching of two sets: maximum-cardinality bipartite matching (Hopcroft & Karp,
//! "An n^{5/2} algorithm for maximum matchings in bipartite graphs", SIAM J. Comput. 1973),
//! seeded by a greedy matching over candidate pairs in the caller's preference order (nearest
//! first), plus a grid search for point pairs within a radius.
//!
//! Why this and not BSDS's assignment: the Berkeley benchmark's `correspondPixels` solves a
//! min-cost assignment (Goldberg's CSA) in which an unmatched pixel costs `100 x max_dist`, far
//! more than any pair within the radius costs, so its optimum first maximises the number of
//! matched pairs and only then minimises their total distance. A maximum-cardinality matching
//! therefore gives the same counts (it ignores the distance tie-break among maximum matchings).
//! The greedy nearest-first seed and the nearest-first adjacency order make the matching prefer
//! near pairs; Hopcroft-Karp augmentations never unmatch a vertex, so the seed's matched
//! vertices stay matched. Pure data: no images, no borders.

use glam::Vec2;

/// Marker of an unmatched vertex in [`Matching`].
pub const UNMATCHED: u32 = u32::MAX;

/// A one-to-one matching between `left` and `right` items (indices into the caller's sets).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Matching {
    /// For each left item, the matched right item or [`UNMATCHED`].
    pub left_to_right: Vec<u32>,
    /// For each right item, the matched left item or [`UNMATCHED`].
    pub right_to_left: Vec<u32>,
    /// Number of matched pairs.
    pub pairs: usize,
}

/// Maximum-cardinality one-to-one matching over `candidates` (pairs `(left, right)` that may be
/// matched), listed in preference order, most preferred (nearest) first.
///
/// The candidates are first matched greedily in the given order, then Hopcroft-Karp augments to
/// a maximum matching, trying each left item's candidates in the given order. Pairs with an
/// index out of range (`left >= n_left` or `right >= n_right`) are ignored. `O(E sqrt(V))`.
pub fn match_candidates(n_left: usize, n_right: usize, candidates: &[(u32, u32)]) -> Matching {
    let mut ml = vec![UNMATCHED; n_left];
    let mut mr = vec![UNMATCHED; n_right];
    let mut offsets = vec![0usize; n_left + 1];
    for &(l, r) in candidates {
        let (lu, ru) = (l as usize, r as usize);
        if lu < n_left && ru < n_right {
            offsets[lu + 1] += 1;
            if ml[lu] == UNMATCHED && mr[ru] == UNMATCHED {
                ml[lu] = r;
                mr[ru] = l;
            }
        }
    }
    for i in 0..n_left {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut targets = vec![0u32; offsets[n_left]];
    for &(l, r) in candidates {
        let (lu, ru) = (l as usize, r as usize);
        if lu < n_left && ru < n_right {
            targets[fill[lu]] = r;
            fill[lu] += 1;
        }
    }
    hopcroft_karp(&offsets, &targets, &mut ml, &mut mr);
    let pairs = ml.iter().filter(|&&r| r != UNMATCHED).count();
    Matching {
        left_to_right: ml,
        right_to_left: mr,
        pairs,
    }
}

const INF: u32 = u32::MAX;

/// Augments the matching `(ml, mr)` to maximum cardinality over the CSR graph
/// `targets[offsets[u]..offsets[u + 1]]`. Iterative DFS (augmenting paths can be as long as the
/// sets, e.g. along a shifted boundary, so recursion could overflow the stack).
fn hopcroft_karp(offsets: &[usize], targets: &[u32], ml: &mut [u32], mr: &mut [u32]) {
    let n = ml.len();
    let mut dist = vec![INF; n];
    let mut queue: Vec<u32> = Vec::with_capacity(n);
    let mut it = vec![0usize; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut via: Vec<u32> = Vec::new();
    loop {
        // BFS layers from the free left vertices that have any edge.
        queue.clear();
        for u in 0..n {
            if ml[u] == UNMATCHED && offsets[u] < offsets[u + 1] {
                dist[u] = 0;
                queue.push(u as u32);
            } else {
                dist[u] = INF;
            }
        }
        let mut limit = INF;
        let mut head = 0;
        while head < queue.len() {
            let u = queue[head] as usize;
            head += 1;
            if dist[u] >= limit {
                continue;
            }
            for &v in &targets[offsets[u]..offsets[u + 1]] {
                let w = mr[v as usize];
                if w == UNMATCHED {
                    if limit == INF {
                        limit = dist[u] + 1;
                    }
                } else if dist[w as usize] == INF {
                    dist[w as usize] = dist[u] + 1;
                    queue.push(w);
                }
            }
        }
        if limit == INF {
            return;
        }
        // DFS along the layers, vertex-disjoint shortest augmenting paths.
        it[..n].copy_from_slice(&offsets[..n]);
        let mut augmented = false;
        for root in 0..n {
            if ml[root] != UNMATCHED || dist[root] != 0 {
                continue;
            }
            stack.clear();
            via.clear();
            stack.push(root as u32);
            while let Some(&top) = stack.last() {
                let u = top as usize;
                if it[u] == offsets[u + 1] {
                    dist[u] = INF;
                    stack.pop();
                    via.pop();
                    continue;
                }
                let v = targets[it[u]];
                it[u] += 1;
                let w = mr[v as usize];
                if w == UNMATCHED {
                    if dist[u] + 1 == limit {
                        via.push(v);
                        for (&x, &y) in stack.iter().zip(via.iter()) {
                            ml[x as usize] = y;
                            mr[y as usize] = x;
                        }
                        augmented = true;
                        break;
                    }
                } else if dist[u] + 1 < limit && dist[w as usize] == dist[u] + 1 {
                    stack.push(w);
                    via.push(v);
                }
            }
        }
        if !augmented {
            return;
        }
    }
}

/// Candidate pairs `(i, j, distance_px)` between points `a[i]` and `b[j]` with Euclidean
/// distance `<= radius_px`, sorted by increasing distance (ties by `i`, then `j`).
///
/// Points are pixels (f32, distances computed in f64). Non-finite points never pair; a negative or non-finite radius
/// gives no pairs; a radius of 0 pairs only coincident points. Uses a uniform grid of cell size
/// `radius_px` over `b`, so the cost is about `O((|a| + |b|) log |b| + pairs)`.
pub fn point_candidates(a: &[Vec2], b: &[Vec2], radius_px: f64) -> Vec<(u32, u32, f64)> {
    let mut out = Vec::new();
    if !(radius_px >= 0.0 && radius_px.is_finite()) || a.is_empty() || b.is_empty() {
        return out;
    }
    let cell = if radius_px > 0.0 { radius_px } else { 1.0 };
    let key = |p: Vec2| -> (i64, i64) { ((p.y as f64 / cell).floor() as i64, (p.x as f64 / cell).floor() as i64) };
    let finite = |p: Vec2| p.is_finite();
    let mut grid: Vec<((i64, i64), u32)> = b
        .iter()
        .enumerate()
        .filter(|(_, p)| finite(**p))
        .map(|(j, &p)| (key(p), j as u32))
        .collect();
    grid.sort_unstable();
    let r2 = radius_px * radius_px;
    for (i, &p) in a.iter().enumerate() {
        if !finite(p) {
            continue;
        }
        let (cy, cx) = key(p);
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let k = (cy.saturating_add(dy), cx.saturating_add(dx));
                let start = grid.partition_point(|e| e.0 < k);
                for &(kk, j) in &grid[start..] {
                    if kk != k {
                        break;
                    }
                    let q = b[j as usize];
                    let (ex, ey) = (q.x as f64 - p.x as f64, q.y as f64 - p.y as f64);
                    let d2 = ex * ex + ey * ey;
                    if d2 <= r2 {
                        out.push((i as u32, j, d2.sqrt()));
                    }
                }
            }
        }
    }
    out.sort_by(|x, y| x.2.total_cmp(&y.2).then(x.0.cmp(&y.0)).then(x.1.cmp(&y.1)));
    out
}

/// One-to-one matching of points `a` to points `b` within `radius_px`: [`point_candidates`]
/// then [`match_candidates`] (nearest pairs preferred, maximum cardinality). Returns the
/// matching and the matched pairs `(i, j, distance_px)` in increasing `i`.
pub fn match_points_within(a: &[Vec2], b: &[Vec2], radius_px: f64) -> (Matching, Vec<(u32, u32, f64)>) {
    let cands = point_candidates(a, b, radius_px);
    let pairs: Vec<(u32, u32)> = cands.iter().map(|c| (c.0, c.1)).collect();
    let m = match_candidates(a.len(), b.len(), &pairs);
    let mut matched: Vec<(u32, u32, f64)> = Vec::with_capacity(m.pairs);
    for (i, &j) in m.left_to_right.iter().enumerate() {
        if j != UNMATCHED {
            let (p, q) = (a[i], b[j as usize]);
            let d = ((q.x as f64 - p.x as f64).powi(2) + (q.y as f64 - p.y as f64).powi(2)).sqrt();
            matched.push((i as u32, j, d));
        }
    }
    (m, matched)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn augmentation_beats_greedy() {
        // Greedy in the given order takes (0,0) first and leaves left 1 (only edge: right 0)
        // unmatched; the maximum matching is {(0,1), (1,0)}.
        let m = match_candidates(2, 2, &[(0, 0), (1, 0), (0, 1)]);
        assert_eq!(m.pairs, 2);
        assert_eq!(m.left_to_right, vec![1, 0]);
        assert_eq!(m.right_to_left, vec![1, 0]);
    }

    #[test]
    fn long_chain_needs_long_augmenting_path() {
        // Chain: left i + 1 may take right i (listed first, so greedy takes all of those) and
        // left i may take right i. Greedy leaves left 0 unmatched and right n - 1 free; the only
        // augmenting path runs through all 2n vertices (a recursive DFS of that depth could
        // overflow the stack). The maximum matching is left i -> right i for all i.
        let n = 200_000u32;
        let mut cands = Vec::new();
        for i in 0..n - 1 {
            cands.push((i + 1, i)); // greedy: left i+1 takes right i
        }
        for i in 0..n {
            cands.push((i, i)); // then left i's other option is right i
        }
        let m = match_candidates(n as usize, n as usize, &cands);
        assert_eq!(m.pairs, n as usize);
        assert!(m.left_to_right.iter().enumerate().all(|(i, &r)| r == i as u32));
    }

    #[test]
    fn point_pairs_within_radius() {
        let a = [(0.0, 0.0), (10.0, 10.0), (f32::NAN, 0.0)].map(Vec2::from);
        let b = [(0.5, 0.0), (10.0, 12.5), (3.0, 0.0)].map(Vec2::from);
        let c = point_candidates(&a, &b, 2.0);
        // Only (0,0)-(0.5,0) is within 2 px: (10,10)-(10,12.5) is 2.5 px, (0,0)-(3,0) is 3 px.
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].0, c[0].1), (0, 0));
        assert!((c[0].2 - 0.5).abs() < 1e-9);
        assert!(point_candidates(&a, &b, -1.0).is_empty());
        assert_eq!(point_candidates(&a, &b, 3.0).len(), 3);
    }
}
