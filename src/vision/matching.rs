//! Descriptor matching by brute-force nearest neighbour in L2, with Lowe's ratio test (Lowe,
//! "Distinctive Image Features from Scale-Invariant Keypoints", IJCV 60(2), 2004, section 7.1)
//! and mutual (cross-check) filtering, as OpenCV's `BFMatcher(NORM_L2)` with `knnMatch(k = 2)`
//! or `crossCheck = true`; course notes section 4.1 (step 5, "match local descriptors").
//!
//! Distances are Euclidean (`sqrt` of the sum of squared differences, OpenCV's `DMatch::distance`
//! for `NORM_L2`); the search itself compares squared distances. Queries run in parallel (rayon).
//! Descriptors are any `AsRef<[f32]>` of one common length (e.g. SIFT's `[f32; 128]`); pairs of
//! different lengths compare over the shorter. No image borders are involved.

use rayon::prelude::*;

/// A match of query descriptor `query` to train descriptor `train`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Match {
    /// Index into the query descriptors.
    pub query: usize,
    /// Index into the train descriptors: the query's nearest neighbour.
    pub train: usize,
    /// L2 distance to the nearest train descriptor (descriptor units).
    pub distance: f32,
    /// L2 distance to the second-nearest train descriptor; `f32::INFINITY` when there is only
    /// one train descriptor.
    pub second_distance: f32,
}

/// Options of [`match_descriptors`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchOptions {
    /// Lowe's ratio test: keep a match only if `distance < ratio * second_distance`. `None`
    /// keeps every nearest neighbour. Default `Some(0.8)` (Lowe's section 7.1: rejects 90 % of
    /// false matches, 5 % of correct ones).
    pub ratio: Option<f32>,
    /// Keep only mutual nearest neighbours: the query is also the train descriptor's nearest
    /// query (OpenCV's `crossCheck`). Default false.
    pub cross_check: bool,
    /// Drop matches with `distance` above this (descriptor units). Default `None`.
    pub max_distance: Option<f32>,
}

impl Default for MatchOptions {
    fn default() -> Self {
        Self {
            ratio: Some(0.8),
            cross_check: false,
            max_distance: None,
        }
    }
}

/// Squared L2 distance, eight accumulators so the compiler vectorises it.
#[inline]
pub fn squared_distance(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            let d = x[k] - y[k];
            acc[k] += d * d;
        }
    }
    let tail: f32 = ra.iter().zip(rb).map(|(x, y)| (x - y) * (x - y)).sum();
    acc.iter().sum::<f32>() + tail
}

/// The nearest and second-nearest `(index, squared distance)` of `q` among `set`; NaN
/// distances never win. `None` when `set` is empty or every distance is NaN.
fn two_nearest<D: AsRef<[f32]>>(q: &[f32], set: &[D]) -> Option<((usize, f32), f32)> {
    let (mut best, mut best_d, mut second_d) = (usize::MAX, f32::INFINITY, f32::INFINITY);
    for (i, t) in set.iter().enumerate() {
        let d = squared_distance(q, t.as_ref());
        if d < best_d {
            second_d = best_d;
            best_d = d;
            best = i;
        } else if d < second_d {
            second_d = d;
        }
    }
    if best == usize::MAX {
        // Every distance was infinite or NaN; take an infinite one if there is one.
        let i = set
            .iter()
            .position(|t| squared_distance(q, t.as_ref()) == f32::INFINITY)?;
        return Some(((i, f32::INFINITY), f32::INFINITY));
    }
    Some(((best, best_d), second_d))
}

/// The nearest train descriptor of every query (brute force, L2), filtered by the ratio test,
/// the cross-check and the distance cap of `options`. One match at most per query, in query
/// order. Empty when either set is empty.
pub fn match_descriptors<Q, T>(query: &[Q], train: &[T], options: &MatchOptions) -> Vec<Match>
where
    Q: AsRef<[f32]> + Sync,
    T: AsRef<[f32]> + Sync,
{
    if query.is_empty() || train.is_empty() {
        return Vec::new();
    }
    let reverse: Option<Vec<usize>> = options.cross_check.then(|| {
        train
            .par_iter()
            .map(|t| two_nearest(t.as_ref(), query).map_or(usize::MAX, |((i, _), _)| i))
            .collect()
    });
    query
        .par_iter()
        .enumerate()
        .filter_map(|(qi, q)| {
            let ((ti, d2), second2) = two_nearest(q.as_ref(), train)?;
            let m = Match {
                query: qi,
                train: ti,
                distance: d2.sqrt(),
                second_distance: second2.sqrt(),
            };
            // Each test written so that NaN (a NaN ratio or cap) rejects.
            let ratio_ok = options.ratio.is_none_or(|ratio| d2 < ratio * ratio * second2);
            let distance_ok = options.max_distance.is_none_or(|max| m.distance <= max);
            let mutual = reverse.as_ref().is_none_or(|rev| rev[ti] == qi);
            if !(ratio_ok && distance_ok && mutual) {
                return None;
            }
            Some(m)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_neighbour_and_distances_by_hand() {
        let train = [[0.0f32, 0.0], [3.0, 4.0], [10.0, 0.0]];
        let query = [[3.0f32, 3.0], [9.0, 1.0]];
        let all = match_descriptors(
            &query,
            &train,
            &MatchOptions {
                ratio: None,
                ..Default::default()
            },
        );
        assert_eq!(all.len(), 2);
        // (3, 3): to (3, 4) 1, to (0, 0) sqrt 18.
        assert_eq!((all[0].query, all[0].train), (0, 1));
        assert!((all[0].distance - 1.0).abs() < 1e-6);
        assert!((all[0].second_distance - 18f32.sqrt()).abs() < 1e-6);
        // (9, 1): to (10, 0) sqrt 2, to (3, 4) sqrt 45.
        assert_eq!(all[1].train, 2);
        assert!((all[1].distance - 2f32.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn ratio_test_rejects_ambiguous_queries() {
        // The query sits between two near-equal train points: ratio 1.02 / 1 > 0.8.
        let train = [[1.0f32, 0.0], [-1.02, 0.0], [0.0, 30.0]];
        let query = [[0.0f32, 0.0], [0.0, 29.0]];
        let m = match_descriptors(&query, &train, &MatchOptions::default());
        assert_eq!(m.len(), 1);
        assert_eq!((m[0].query, m[0].train), (1, 2));
        // Ratio 1.0 keeps the nearer of the two (1 < 1.02).
        let loose = match_descriptors(
            &query,
            &train,
            &MatchOptions {
                ratio: Some(1.0),
                ..Default::default()
            },
        );
        assert_eq!(loose.len(), 2);
    }

    #[test]
    fn cross_check_keeps_only_mutual_neighbours() {
        // Both queries' nearest train is 0; train 0's nearest query is query 1.
        let train = [[0.0f32], [100.0]];
        let query = [[2.0f32], [1.0]];
        let m = match_descriptors(
            &query,
            &train,
            &MatchOptions {
                ratio: None,
                cross_check: true,
                max_distance: None,
            },
        );
        assert_eq!(m.len(), 1);
        assert_eq!((m[0].query, m[0].train), (1, 0));
        let capped = match_descriptors(
            &query,
            &train,
            &MatchOptions {
                ratio: None,
                cross_check: false,
                max_distance: Some(1.5),
            },
        );
        assert_eq!(capped.len(), 1);
    }

    #[test]
    fn empty_single_and_nan_inputs() {
        let none: [[f32; 4]; 0] = [];
        let one = [[1.0f32, 2.0, 3.0, 4.0]];
        assert!(match_descriptors(&none, &one, &MatchOptions::default()).is_empty());
        assert!(match_descriptors(&one, &none, &MatchOptions::default()).is_empty());
        // One train descriptor: second distance infinite, so the ratio test passes.
        let m = match_descriptors(&one, &one, &MatchOptions::default());
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].second_distance, f32::INFINITY);
        let nan = [[f32::NAN; 4]];
        assert!(match_descriptors(&nan, &one, &MatchOptions::default()).is_empty());
        // Long descriptors (remainder path) agree with the plain sum.
        let a: Vec<f32> = (0..131).map(|i| i as f32 * 0.1).collect();
        let b: Vec<f32> = (0..131).map(|i| (i as f32 * 0.37).sin()).collect();
        let plain: f32 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
        assert!((squared_distance(&a, &b) - plain).abs() < 1e-3 * plain);
    }
}
