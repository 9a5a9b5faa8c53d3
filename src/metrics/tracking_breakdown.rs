//! Point-tracking accuracy broken down by a per-point, per-frame quantity that camsim's truth
//! knows and an image benchmark does not: the point's image motion (px/frame), its motion-blur
//! length over the exposure (px) or its distance from the camera (m). No benchmark defines
//! these; the figure per bucket is TAP-Vid's position accuracy (the fraction of evaluated,
//! truth-visible points within each threshold, and their mean `delta_avg`; see
//! [`super::tracking`]) over the points whose quantity falls in the bucket, pooled over videos.

use serde::Serialize;

use super::tracking::{QueryMode, TapVidOptions, TrackError, Tracks, check_tracks, scaled_dist2};

/// One bucket `[lower, upper)` of a breakdown.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BucketAccuracy {
    /// Lower edge, in the quantity's unit (inclusive).
    pub lower: f64,
    /// Upper edge (exclusive; `None` for the last, unbounded bucket).
    pub upper: Option<f64>,
    /// Evaluated truth-visible points in the bucket.
    pub points: usize,
    /// Fraction within each threshold of the options (`pts_within`), None when empty.
    pub pts_within: Vec<Option<f64>>,
    /// The mean of `pts_within`.
    pub delta_avg: Option<f64>,
}

/// The running counts of one breakdown: bucket edges, thresholds and per-bucket counts.
#[derive(Clone, Debug)]
pub struct BucketTotals {
    edges: Vec<f64>,
    options: TapVidOptions,
    points: Vec<usize>,
    within: Vec<Vec<usize>>,
}

impl BucketTotals {
    /// Buckets split at the increasing `edges` (`k` edges give `k + 1` buckets, the first from
    /// 0), scored with the thresholds, scale and query protocol of `options`.
    pub fn new(edges: &[f64], options: &TapVidOptions) -> Self {
        let buckets = edges.len() + 1;
        Self {
            edges: edges.to_vec(),
            options: options.clone(),
            points: vec![0; buckets],
            within: vec![vec![0; options.thresholds_px.len()]; buckets],
        }
    }

    /// Adds one video: `value[n][t]` is the quantity of point `n` on frame `t` (NaN: not
    /// known, left out). Points are those the query protocol evaluates and the truth shows.
    pub fn add(
        &mut self,
        truth: &Tracks,
        pred: &Tracks,
        query: &[usize],
        value: &[Vec<f32>],
    ) -> Result<(), TrackError> {
        let frames = check_tracks(truth, pred, query)?;
        if value.len() != truth.len() || value.iter().any(|v| v.len() != frames) {
            return Err(TrackError::Shape(format!(
                "the breakdown's values are not [{}][{frames}]",
                truth.len()
            )));
        }
        let limits: Vec<f64> = self
            .options
            .thresholds_px
            .iter()
            .map(|&d| f64::from(d).powi(2))
            .collect();
        for (n, &q) in query.iter().enumerate() {
            for t in (0..frames).filter(|&t| self.options.query_mode.evaluates(q, t)) {
                let v = f64::from(value[n][t]);
                if truth.occluded[n][t] || !v.is_finite() {
                    continue;
                }
                let b = self.edges.iter().filter(|&&e| v >= e).count();
                self.points[b] += 1;
                let d2 = scaled_dist2(pred.points[n][t], truth.points[n][t], self.options.scale);
                for (k, &limit) in limits.iter().enumerate() {
                    self.within[b][k] += usize::from(d2 < limit);
                }
            }
        }
        Ok(())
    }

    /// The accuracy of every bucket.
    pub fn buckets(&self) -> Vec<BucketAccuracy> {
        (0..self.points.len())
            .map(|b| {
                let n = self.points[b];
                let pts_within: Vec<Option<f64>> = self.within[b]
                    .iter()
                    .map(|&w| (n > 0).then(|| w as f64 / n as f64))
                    .collect();
                let delta_avg = pts_within
                    .iter()
                    .copied()
                    .sum::<Option<f64>>()
                    .map(|s| s / pts_within.len() as f64);
                BucketAccuracy {
                    lower: if b == 0 { 0.0 } else { self.edges[b - 1] },
                    upper: self.edges.get(b).copied(),
                    points: n,
                    pts_within,
                    delta_avg,
                }
            })
            .collect()
    }
}

/// Image speed of every truth point, px/frame: `|x_t - x_{t-1}|` (frame 0 takes frame 1's
/// motion); NaN where either position is not finite.
pub fn image_speed_px(truth: &Tracks) -> Vec<Vec<f32>> {
    truth
        .points
        .iter()
        .map(|track| {
            (0..track.len())
                .map(|t| {
                    let (a, b) = if t == 0 {
                        (0, 1.min(track.len() - 1))
                    } else {
                        (t - 1, t)
                    };
                    let d = track[b].distance(track[a]);
                    if d.is_finite() { d } else { f32::NAN }
                })
                .collect()
        })
        .collect()
}

/// The default protocol of the breakdowns: TAP-Vid's thresholds, frame pixels, "first".
pub fn breakdown_options() -> TapVidOptions {
    TapVidOptions {
        query_mode: QueryMode::First,
        ..TapVidOptions::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    /// Two points over three frames, queried at frame 0: point 0 moves 1 px/frame and is
    /// predicted 0.5 px off (within every threshold), point 1 moves 10 px/frame and is
    /// predicted 3 px off (within 4, 8, 16 but not 1, 2). Edges [5]: bucket 0 holds point 0's
    /// two evaluated frames, bucket 1 point 1's.
    #[test]
    fn buckets_split_points_by_their_value_and_score_each() {
        let truth = Tracks {
            points: vec![
                (0..3).map(|t| Vec2::new(t as f32, 0.0)).collect(),
                (0..3).map(|t| Vec2::new(10.0 * t as f32, 5.0)).collect(),
            ],
            occluded: vec![vec![false; 3]; 2],
        };
        let mut pred = truth.clone();
        for t in 1..3 {
            pred.points[0][t].x += 0.5;
            pred.points[1][t].y += 3.0;
        }
        let speed = image_speed_px(&truth);
        assert_eq!(speed[1], vec![10.0; 3]);
        let mut totals = BucketTotals::new(&[5.0], &breakdown_options());
        totals.add(&truth, &pred, &[0, 0], &speed).unwrap();
        let b = totals.buckets();
        assert_eq!((b[0].points, b[1].points), (2, 2));
        assert_eq!(b[0].delta_avg, Some(1.0));
        assert_eq!(
            b[1].pts_within,
            vec![Some(0.0), Some(0.0), Some(1.0), Some(1.0), Some(1.0)]
        );
        assert!((b[1].delta_avg.unwrap() - 0.6).abs() < 1e-12);
        assert_eq!((b[1].lower, b[1].upper), (5.0, None));
        // An occluded truth point is not scored, and a shape mismatch is an error.
        let mut hidden = truth.clone();
        hidden.occluded[1][2] = true;
        let mut totals = BucketTotals::new(&[5.0], &breakdown_options());
        totals.add(&hidden, &pred, &[0, 0], &speed).unwrap();
        assert_eq!(totals.buckets()[1].points, 1);
        assert!(totals.add(&truth, &pred, &[0, 0], &speed[..1]).is_err());
    }
}
