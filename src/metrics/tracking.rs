//! Point tracks against the tracks truth: TAP-Vid's metrics and the classic KLT figures.
//!
//! **TAP-Vid** ([`tapvid_metrics`]) follows Doersch et al., "TAP-Vid: A Benchmark for Tracking
//! Any Point in a Video" (NeurIPS 2022), as its reference code defines it (google-deepmind/tapnet,
//! `compute_tapvid_metrics` in `tapnet/evaluation_datasets.py`), where the two differ or the
//! paper is silent:
//!
//! - frames evaluated: in the "first" protocol ([`QueryMode::First`]) only the frames *after*
//!   the query frame; the query frame itself is excluded (the reference's
//!   `cumsum(eye) - eye`). "Strided" ([`QueryMode::Strided`]) evaluates every frame but the
//!   query frame.
//! - occlusion accuracy: the fraction of evaluated points whose predicted occlusion flag equals
//!   the truth's, over visible and occluded truth alike.
//! - position accuracy `< delta`: the fraction of evaluated points *visible in the truth* whose
//!   predicted position is strictly within `delta` px (squared distance `< delta^2`), whatever
//!   the predicted occlusion flag says; `delta_avg` is the mean over the thresholds.
//! - Jaccard at `delta`: TP / (TP + FP + FN) with TP = truth visible, predicted visible and
//!   within `delta`; FP = predicted visible and (truth occluded or not within `delta`); FN = truth
//!   visible and (predicted occluded or not within `delta`). A visible point predicted visible
//!   but too far is both an FP and an FN, as in the paper and the reference (whose denominator
//!   is "visible truth points + FP", the same number). `average_jaccard` is the mean over the
//!   thresholds.
//! - one call scores one video; the benchmark figure is the plain mean of the per-video figures
//!   ([`mean_over_videos`]), not a pooled count.
//! - thresholds are in pixels of the frame the coordinates are given in. The paper's numbers are
//!   for frames resized to 256 x 256; [`TapVidOptions::at_256`] scales both sides' coordinate
//!   differences to that grid so camsim's figures are comparable with published ones. Only
//!   differences of positions enter, so the pixel-centre convention (camsim's top-left centre at
//!   (0, 0) vs a half-pixel offset) does not matter.
//! - a ratio with a zero denominator is `None` (the reference yields NaN).
//!
//! **KLT figures** ([`klt_figures`]) are the classic long-track summaries, on the frames after
//! each track's query frame (`k = t - query >= 1` frames since seeding): the survival curve,
//! the median track length, drift and the false-track rate; see [`KltFigures`] for each
//! definition. They are in the frame's own pixels (no 256 x 256 scaling).
//!
//! Tracks are [`Tracks`]: `points[n][t]` (x, y) in pixels in DESIGN.md's convention (top-left
//! pixel centre at (0, 0), x right, y down) and `occluded[n][t]`, for `N` tracks of `T` frames;
//! the truth and the predictions have the same shape, and each track has one query frame.

use glam::Vec2;
use serde::Serialize;

/// TAP-Vid's position thresholds, pixels (of a 256 x 256 frame in the paper).
pub const TAPVID_THRESHOLDS_PX: [f32; 5] = [1.0, 2.0, 4.0, 8.0, 16.0];

/// The KLT figures' default loss threshold, pixels: a track farther than this from its truth
/// point is lost.
pub const KLT_LOST_THRESHOLD_PX: f32 = 3.0;

/// `N` point tracks over `T` frames: positions in pixels (x, y; top-left pixel centre at (0, 0))
/// and occlusion flags (`true` = occluded or out of view). Every track has `T` entries in both.
/// The position of an occluded point is not read by any metric except where stated.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tracks {
    /// `points[n][t]`: track `n`'s position on frame `t`, pixels.
    pub points: Vec<Vec<Vec2>>,
    /// `occluded[n][t]`: whether track `n`'s point is occluded (or out of view) on frame `t`.
    pub occluded: Vec<Vec<bool>>,
}

impl Tracks {
    /// Number of tracks `N`.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no tracks.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// Which frames of a track are scored, given its query frame (TAP-Vid's `query_mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum QueryMode {
    /// Frames strictly after the query frame (queries on the first visible frame).
    #[default]
    First,
    /// Every frame except the query frame (queries strided through the video).
    Strided,
}

impl QueryMode {
    /// Whether frame `t` of a track queried on frame `query` is scored.
    pub fn evaluates(self, query: usize, t: usize) -> bool {
        match self {
            QueryMode::First => t > query,
            QueryMode::Strided => t != query,
        }
    }
}

/// Options of [`tapvid_metrics`]; the default is the paper's protocol at the frame's own scale.
#[derive(Clone, Debug, PartialEq)]
pub struct TapVidOptions {
    /// Position thresholds `delta`, pixels (after `scale`); finite and positive. Default
    /// [`TAPVID_THRESHOLDS_PX`].
    pub thresholds_px: Vec<f32>,
    /// Factors applied to the x and y coordinate differences before thresholding. Default
    /// (1, 1); [`TapVidOptions::at_256`] sets the paper's 256 x 256 grid.
    pub scale: Vec2,
    /// Which frames are scored. Default [`QueryMode::First`].
    pub query_mode: QueryMode,
}

impl Default for TapVidOptions {
    fn default() -> Self {
        Self {
            thresholds_px: TAPVID_THRESHOLDS_PX.to_vec(),
            scale: Vec2::ONE,
            query_mode: QueryMode::First,
        }
    }
}

impl TapVidOptions {
    /// The paper's setting for frames of `width` x `height` pixels: differences scaled by
    /// `(256 / width, 256 / height)`, as TAP-Vid resizes every video to 256 x 256.
    pub fn at_256(width: u32, height: u32) -> Self {
        Self {
            scale: Vec2::new(256.0 / width as f32, 256.0 / height as f32),
            ..Self::default()
        }
    }
}

/// TAP-Vid's figures for one video; fractions in [0, 1] (the paper prints them x 100). `None`
/// where the denominator is zero.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TapVidMetrics {
    /// Fraction of evaluated points whose predicted occlusion flag matches the truth.
    pub occlusion_accuracy: Option<f64>,
    /// The thresholds `delta`, pixels, that `pts_within` and `jaccard` are listed for.
    pub thresholds_px: Vec<f32>,
    /// Per threshold: fraction of evaluated truth-visible points predicted within `delta`.
    pub pts_within: Vec<Option<f64>>,
    /// Mean of `pts_within` over the thresholds (TAP-Vid's `< delta^x_avg`).
    pub delta_avg: Option<f64>,
    /// Per threshold: Jaccard TP / (TP + FP + FN).
    pub jaccard: Vec<Option<f64>>,
    /// Mean of `jaccard` over the thresholds.
    pub average_jaccard: Option<f64>,
    /// Points (track, frame) scored.
    pub evaluated_points: usize,
    /// Scored points visible in the truth.
    pub visible_points: usize,
}

/// Options of [`klt_figures`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KltOptions {
    /// A track is lost on the first frame where its error reaches this many pixels (or where it
    /// or its truth point is occluded). Default [`KLT_LOST_THRESHOLD_PX`] = 3.
    pub lost_threshold_px: f32,
}

impl Default for KltOptions {
    fn default() -> Self {
        Self {
            lost_threshold_px: KLT_LOST_THRESHOLD_PX,
        }
    }
}

/// The classic KLT figures, indexed by `k` = frames since the query (seeding) frame. Entry `i`
/// of every per-`k` list is for `k = frames_since_query[i] = i + 1`.
///
/// A track is *tracked* on frame `q + k` when it is predicted visible, its truth point is
/// visible and its error is strictly below the loss threshold; it is *alive* at `k` when it was
/// tracked on every frame `q + 1 ..= q + k`. So a point that becomes hidden ends its track even
/// when the tracker reports it hidden (a KLT track cannot come back); `survival_ceiling` is the
/// best survival the truth allows.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct KltFigures {
    /// `k` for each entry of the per-`k` lists: 1, 2, ..., the longest `T - 1 - query`.
    pub frames_since_query: Vec<usize>,
    /// Tracks whose video has frame `q + k` (the denominator of `survival`).
    pub tracks_at: Vec<usize>,
    /// Fraction of those tracks alive at `k`.
    pub survival: Vec<Option<f64>>,
    /// Fraction of those tracks whose truth point is visible on every frame `q + 1 ..= q + k`.
    pub survival_ceiling: Vec<Option<f64>>,
    /// Median over tracks of the track length: the number of frames after the query before the
    /// first loss (tracks never lost count to the end of the video, `T - 1 - q`). The mean of
    /// the two middle lengths for an even number of tracks. Frames.
    pub median_track_length: Option<f64>,
    /// Mean error, pixels, over tracks predicted visible and visible in the truth on frame
    /// `q + k`, whether or not the track was lost before (drift is the error's growth).
    pub drift_px: Vec<Option<f64>>,
    /// Points averaged in each `drift_px` entry.
    pub drift_points: Vec<usize>,
    /// Fraction of predicted-visible points (frames after the query) whose truth point is
    /// occluded: tracks still reported after their point is hidden.
    pub false_track_rate: Option<f64>,
}

/// Why tracks could not be scored: their shapes disagree.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// Truth, predictions and query frames list different numbers of tracks.
    #[error("{truth} truth tracks, {predicted} predicted tracks and {queries} query frames")]
    TrackCount {
        /// Truth tracks.
        truth: usize,
        /// Predicted tracks.
        predicted: usize,
        /// Query frames.
        queries: usize,
    },
    /// A track's points or occlusion flags do not have the `T` frames of the first truth track.
    #[error("track {track} has {len} {what}, expected {frames} frames")]
    FrameCount {
        /// The track's index.
        track: usize,
        /// Which list: "truth points", "truth flags", "predicted points", "predicted flags".
        what: &'static str,
        /// Its length.
        len: usize,
        /// `T`.
        frames: usize,
    },
    /// A query frame is not a frame of the video.
    #[error("track {track} is queried on frame {query} of a {frames}-frame video")]
    QueryFrame {
        /// The track's index.
        track: usize,
        /// Its query frame.
        query: usize,
        /// `T`.
        frames: usize,
    },
    /// The thresholds list is empty, or a threshold is not finite and positive, px.
    #[error("thresholds must be finite and positive, got {0:?}")]
    Thresholds(Vec<f32>),
    /// A per-point list beside the tracks does not have their shape.
    #[error("{0}")]
    Shape(String),
}

/// Checks that `truth`, `pred` and `query` describe the same `N` tracks of one `T`; returns `T`
/// (0 when there are no tracks).
pub fn check_tracks(truth: &Tracks, pred: &Tracks, query: &[usize]) -> Result<usize, TrackError> {
    let n = truth.points.len();
    let counts = [
        truth.occluded.len(),
        pred.points.len(),
        pred.occluded.len(),
        query.len(),
    ];
    if counts.iter().any(|&c| c != n) {
        return Err(TrackError::TrackCount {
            truth: n,
            predicted: pred.points.len(),
            queries: query.len(),
        });
    }
    let frames = truth.points.first().map_or(0, Vec::len);
    for (track, &q) in query.iter().enumerate() {
        let lens = [
            ("truth points", truth.points[track].len()),
            ("truth flags", truth.occluded[track].len()),
            ("predicted points", pred.points[track].len()),
            ("predicted flags", pred.occluded[track].len()),
        ];
        if let Some(&(what, len)) = lens.iter().find(|(_, len)| *len != frames) {
            return Err(TrackError::FrameCount {
                track,
                what,
                len,
                frames,
            });
        }
        if q >= frames {
            return Err(TrackError::QueryFrame {
                track,
                query: q,
                frames,
            });
        }
    }
    Ok(frames)
}

/// `num / den`, `None` when `den` is 0.
fn fraction(num: usize, den: usize) -> Option<f64> {
    (den > 0).then(|| num as f64 / den as f64)
}

/// The mean of `values`, `None` if it is empty or any value is `None`.
fn mean_of(values: &[Option<f64>]) -> Option<f64> {
    let sum = values.iter().copied().sum::<Option<f64>>()?;
    (!values.is_empty()).then(|| sum / values.len() as f64)
}

/// Squared distance between two points after scaling their difference by `scale`, px^2 (f64).
pub(crate) fn scaled_dist2(a: Vec2, b: Vec2, scale: Vec2) -> f64 {
    let dx = f64::from(a.x - b.x) * f64::from(scale.x);
    let dy = f64::from(a.y - b.y) * f64::from(scale.y);
    dx * dx + dy * dy
}

/// TAP-Vid's occlusion accuracy, `< delta` position accuracy and Jaccard for one video (see the
/// module docs for each definition and the reference it follows). `query[n]` is track `n`'s
/// query frame (TAP-Vid's `query_points[n][0]`, already an integer).
pub fn tapvid_metrics(
    truth: &Tracks,
    pred: &Tracks,
    query: &[usize],
    options: &TapVidOptions,
) -> Result<TapVidMetrics, TrackError> {
    let frames = check_tracks(truth, pred, query)?;
    let thresholds = &options.thresholds_px;
    if thresholds.is_empty() || thresholds.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(TrackError::Thresholds(thresholds.clone()));
    }
    let limits: Vec<f64> = thresholds.iter().map(|&d| f64::from(d) * f64::from(d)).collect();
    let (mut evaluated, mut visible, mut occ_correct) = (0usize, 0usize, 0usize);
    let mut within = vec![0usize; limits.len()];
    let mut true_pos = vec![0usize; limits.len()];
    let mut false_pos = vec![0usize; limits.len()];
    for (n, &q) in query.iter().enumerate() {
        for t in (0..frames).filter(|&t| options.query_mode.evaluates(q, t)) {
            let vis = !truth.occluded[n][t];
            let pred_vis = !pred.occluded[n][t];
            evaluated += 1;
            visible += usize::from(vis);
            occ_correct += usize::from(vis == pred_vis);
            let d2 = scaled_dist2(pred.points[n][t], truth.points[n][t], options.scale);
            for (k, &limit) in limits.iter().enumerate() {
                // NaN predictions compare false: never within, so an FP when predicted visible.
                let close = d2 < limit;
                within[k] += usize::from(close && vis);
                true_pos[k] += usize::from(close && vis && pred_vis);
                false_pos[k] += usize::from(pred_vis && !(vis && close));
            }
        }
    }
    let pts_within: Vec<Option<f64>> = within.iter().map(|&w| fraction(w, visible)).collect();
    // TP + FN = the visible truth points, so the denominator is visible + FP (as the reference).
    let jaccard: Vec<Option<f64>> = true_pos
        .iter()
        .zip(&false_pos)
        .map(|(&tp, &fp)| fraction(tp, visible + fp))
        .collect();
    Ok(TapVidMetrics {
        occlusion_accuracy: fraction(occ_correct, evaluated),
        thresholds_px: thresholds.clone(),
        delta_avg: mean_of(&pts_within),
        average_jaccard: mean_of(&jaccard),
        pts_within,
        jaccard,
        evaluated_points: evaluated,
        visible_points: visible,
    })
}

/// The mean of per-video figures over videos, as TAP-Vid reports a benchmark (each video
/// weighs the same, whatever its number of points). Each figure is averaged over the videos
/// where it is defined (the reference's `np.mean` would give NaN if any video's were NaN); the
/// point counts are summed. `None` for no videos or videos with different thresholds.
pub fn mean_over_videos(videos: &[TapVidMetrics]) -> Option<TapVidMetrics> {
    let first = videos.first()?;
    if videos.iter().any(|v| v.thresholds_px != first.thresholds_px) {
        return None;
    }
    let mean = |get: &dyn Fn(&TapVidMetrics) -> Option<f64>| {
        let defined: Vec<f64> = videos.iter().filter_map(get).collect();
        (!defined.is_empty()).then(|| defined.iter().sum::<f64>() / defined.len() as f64)
    };
    let per_threshold = |get: &dyn Fn(&TapVidMetrics, usize) -> Option<f64>| {
        (0..first.thresholds_px.len())
            .map(|k| mean(&|v| get(v, k)))
            .collect::<Vec<_>>()
    };
    Some(TapVidMetrics {
        occlusion_accuracy: mean(&|v| v.occlusion_accuracy),
        thresholds_px: first.thresholds_px.clone(),
        pts_within: per_threshold(&|v, k| v.pts_within[k]),
        delta_avg: mean(&|v| v.delta_avg),
        jaccard: per_threshold(&|v, k| v.jaccard[k]),
        average_jaccard: mean(&|v| v.average_jaccard),
        evaluated_points: videos.iter().map(|v| v.evaluated_points).sum(),
        visible_points: videos.iter().map(|v| v.visible_points).sum(),
    })
}

/// The median of `values` (mean of the two middle ones for an even count), `None` if empty.
fn median(mut values: Vec<usize>) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_unstable();
    let mid = values.len() / 2;
    Some(if values.len() % 2 == 1 {
        values[mid] as f64
    } else {
        (values[mid - 1] + values[mid]) as f64 / 2.0
    })
}

/// The classic KLT figures (survival curve, median track length, drift, false-track rate) of
/// predicted tracks against the truth, on the frames after each track's query frame `query[n]`;
/// distances in the frame's pixels. See [`KltFigures`] for the definitions.
pub fn klt_figures(
    truth: &Tracks,
    pred: &Tracks,
    query: &[usize],
    options: &KltOptions,
) -> Result<KltFigures, TrackError> {
    let mut totals = KltTotals::new(options);
    totals.add(truth, pred, query)?;
    Ok(totals.figures())
}

/// The counts behind [`klt_figures`], pooled over any number of videos (of any lengths): every
/// track of every video added counts once, as if they were one video's tracks.
#[derive(Clone, Debug, Default)]
pub struct KltTotals {
    limit_px: f64,
    at: Vec<usize>,
    alive_at: Vec<usize>,
    ceiling_at: Vec<usize>,
    drift_sum: Vec<f64>,
    drift_n: Vec<usize>,
    pred_visible: usize,
    false_tracks: usize,
    lengths: Vec<usize>,
}

impl KltTotals {
    /// Empty totals with the loss threshold of `options`.
    pub fn new(options: &KltOptions) -> Self {
        Self {
            limit_px: f64::from(options.lost_threshold_px),
            ..Self::default()
        }
    }

    /// Adds one video's tracks (see [`klt_figures`]).
    pub fn add(&mut self, truth: &Tracks, pred: &Tracks, query: &[usize]) -> Result<(), TrackError> {
        let frames = check_tracks(truth, pred, query)?;
        let horizon = query.iter().map(|&q| frames - 1 - q).max().unwrap_or(0);
        if horizon > self.at.len() {
            for list in [
                &mut self.at,
                &mut self.alive_at,
                &mut self.ceiling_at,
                &mut self.drift_n,
            ] {
                list.resize(horizon, 0);
            }
            self.drift_sum.resize(horizon, 0.0);
        }
        for (n, &q) in query.iter().enumerate() {
            let (mut alive, mut truth_alive, mut length) = (true, true, 0usize);
            for t in q + 1..frames {
                let i = t - q - 1;
                let vis = !truth.occluded[n][t];
                let pred_vis = !pred.occluded[n][t];
                let err = scaled_dist2(pred.points[n][t], truth.points[n][t], Vec2::ONE).sqrt();
                alive &= vis && pred_vis && err < self.limit_px;
                truth_alive &= vis;
                self.at[i] += 1;
                self.alive_at[i] += usize::from(alive);
                self.ceiling_at[i] += usize::from(truth_alive);
                length += usize::from(alive);
                if pred_vis {
                    self.pred_visible += 1;
                    self.false_tracks += usize::from(!vis);
                    if vis {
                        self.drift_sum[i] += err;
                        self.drift_n[i] += 1;
                    }
                }
            }
            self.lengths.push(length);
        }
        Ok(())
    }

    /// The figures over every video added.
    pub fn figures(&self) -> KltFigures {
        KltFigures {
            frames_since_query: (1..=self.at.len()).collect(),
            survival: self
                .alive_at
                .iter()
                .zip(&self.at)
                .map(|(&a, &n)| fraction(a, n))
                .collect(),
            survival_ceiling: self
                .ceiling_at
                .iter()
                .zip(&self.at)
                .map(|(&a, &n)| fraction(a, n))
                .collect(),
            tracks_at: self.at.clone(),
            median_track_length: median(self.lengths.clone()),
            drift_px: self
                .drift_sum
                .iter()
                .zip(&self.drift_n)
                .map(|(&s, &n)| (n > 0).then(|| s / n as f64))
                .collect(),
            drift_points: self.drift_n.clone(),
            false_track_rate: fraction(self.false_tracks, self.pred_visible),
        }
    }
}

#[cfg(test)]
#[path = "tracking_tests.rs"]
mod tests;
