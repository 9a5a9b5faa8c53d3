//! The KLT point tracker over a sequence (C. Tomasi and T. Kanade, "Detection and Tracking of
//! Point Features", CMU-CS-91-132, 1991; J. Shi and C. Tomasi, "Good Features to Track", CVPR
//! 1994; the course notes, section 6), with the forward-backward check of Z. Kalal, K.
//! Mikolajczyk and J. Matas ("Forward-Backward Error: Automatic Detection of Tracking
//! Failures", ICPR 2010).
//!
//! Each frame gets one [`LkPyramid`], built once. Between consecutive frames every live point
//! is tracked by pyramidal Lucas-Kanade ([`crate::vision::pyramidal_lk`]) in one parallel
//! call, then judged, in this order (the first failure names the end, [`TrackEnd`]):
//!
//! 1. **Lucas-Kanade status**: an ill-conditioned window at level 0 ends the track; one that
//!    used all its iterations is kept (as OpenCV keeps it; steps 2 and 3 judge it); a window
//!    that leaves the image, or a position outside `[0, w - 1] x [0, h - 1]`, ends the track
//!    as [`TrackEnd::LeftImage`].
//! 2. **Forward-backward**: the new position is tracked back to the previous frame (from no
//!    guess, so the return is independent); a return that fails (ill-conditioned or out of
//!    the image) or misses the start by more than [`KltOptions::forward_backward_max_px`]
//!    ends the track.
//! 3. **Appearance** ([`crate::vision::klt_appearance`]): the window at the new position is
//!    registered to the track's first window under an affine warp (started from the previous
//!    frame's fit) and the track ends when `1 - NCC` exceeds the threshold.
//!
//! [`track_sequence`] seeds Shi-Tomasi features in frame 0 and re-seeds after every frame
//! where fewer than `max_features` tracks live, at least `min_distance_px` from every live
//! track ([`crate::vision::good_features`]). [`track_queries`] follows given query points
//! forward and backward from their query frames (TAP-Vid's protocol), without re-seeding.
//! Positions are pixels, the top-left pixel's centre at `(0, 0)`, x right, y down
//! (DESIGN.md). All parallel work is per point and collected in order: the results do not
//! depend on the thread count.

use glam::{Mat2, Vec2};
use rayon::prelude::*;

use super::good_features::{GoodFeaturesOptions, good_features_to_track};
use super::gray::GrayImage;
use super::klt_appearance::{AppearanceOptions, Patch, fit_affine};
use super::lucas_kanade::LkStatus;
use super::pyramidal_lk::{LkPyramid, PointTrack, PyramidalLkOptions, track_point};

/// Options of [`track_sequence`] and [`track_queries`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KltOptions {
    /// Pyramidal Lucas-Kanade. Default: [`PyramidalLkOptions::default`] with the border
    /// replicated at level 0 too and OpenCV's eigenvalue threshold (see [`KltOptions::default`]).
    pub pyramid: PyramidalLkOptions,
    /// Shi-Tomasi seeding and re-seeding ([`track_sequence`] only). Default
    /// [`GoodFeaturesOptions::default`] (400 features, quality 0.01, 7 px apart).
    pub features: GoodFeaturesOptions,
    /// Drop a point whose forward-then-backward track misses its start by more than this,
    /// pixels. Default `1.0` (Kalal et al.'s tracker and common KLT practice; a correct track
    /// returns within a few hundredths). `f32::INFINITY` disables the check (and the backward
    /// tracking).
    pub forward_backward_max_px: f32,
    /// The affine appearance check against each track's first window; `None` disables it.
    /// Default `None` (see [`KltOptions::default`]); [`KltOptions::with_appearance_check`]
    /// turns it on (`1 - NCC` at most 0.2).
    pub appearance: Option<AppearanceOptions>,
    /// Whether [`track_sequence`] re-seeds below `features.max_features` live tracks.
    /// Default `true`.
    pub reseed: bool,
}

impl Default for KltOptions {
    /// OpenCV `calcOpticalFlowPyrLK`'s behaviour, so the two score alike on the same points:
    /// 4 levels, 15 x 15 windows, 30 iterations to 0.01 px, windows partly outside the image
    /// allowed on every level (replicated border), and OpenCV's `minEigThreshold = 1e-4` on
    /// camsim's gradient scale (`1.6e-6` (grey/px)^2, see
    /// [`crate::vision::lucas_kanade::LucasKanadeOptions::min_eigenvalue`]); the
    /// forward-backward check at 1 px; no appearance check.
    ///
    /// Why the appearance check is off by default: on `scenes/tracking.toml` (3 sequences of 8
    /// frames, 4 spp) it ends good tracks far more often than drifted ones. TAP-Vid's Average
    /// Jaccard was 0.501 without it, and 0.264 / 0.396 / 0.435 with it at
    /// `1 - NCC <= 0.2 / 0.5 / 0.7`: on short, noisy sequences the registered window differs
    /// from the first one by noise and shading more than by drift. It is meant for long tracks
    /// ([`KltOptions::with_appearance_check`]).
    fn default() -> Self {
        let mut pyramid = PyramidalLkOptions {
            replicate_border_at_level_0: true,
            ..PyramidalLkOptions::default()
        };
        pyramid.lk.min_eigenvalue = OPENCV_MIN_EIGENVALUE;
        Self {
            pyramid,
            features: GoodFeaturesOptions::default(),
            forward_backward_max_px: 1.0,
            appearance: None,
            reseed: true,
        }
    }
}

/// OpenCV's default `minEigThreshold` (`1e-4` on Scharr derivatives of 8-bit levels times
/// `2^-20`) on camsim's scale of central differences of `[0, 1]` grey levels: `1e-4 / 63.5`,
/// (grey/px)^2.
pub const OPENCV_MIN_EIGENVALUE: f32 = 1.6e-6;

impl KltOptions {
    /// The defaults plus the course's affine appearance check against each track's first
    /// window (Shi & Tomasi 1994, `1 - NCC <= 0.2`), for long tracks.
    pub fn with_appearance_check() -> Self {
        Self {
            appearance: Some(AppearanceOptions::default()),
            ..Self::default()
        }
    }
}

/// Why a track ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TrackEnd {
    /// Lucas-Kanade did not converge or the window became ill-conditioned (the status).
    Lost(LkStatus),
    /// The forward-backward error exceeded [`KltOptions::forward_backward_max_px`] (or the
    /// backward track failed).
    ForwardBackward,
    /// The affine appearance check failed.
    Appearance,
    /// The window or the position left the image.
    LeftImage,
}

/// One track of [`track_sequence`].
#[derive(Clone, Debug, PartialEq)]
pub struct KltTrack {
    /// The frame it was seeded in.
    pub start_frame: usize,
    /// Position per frame of the sequence, pixels (length = frame count): the seed before and
    /// at `start_frame`, the last good estimate after the track ended.
    pub positions_px: Vec<Vec2>,
    /// Whether the track is alive (tracked and passing every check) at each frame.
    pub alive: Vec<bool>,
    /// The first frame where the track failed and why; `None` when it lasted to the end.
    pub end: Option<(usize, TrackEnd)>,
}

/// The result of [`track_sequence`].
#[derive(Clone, Debug, PartialEq)]
pub struct KltTracks {
    /// Frames in the sequence.
    pub frame_count: usize,
    /// Every track ever seeded, in seeding order (frame 0's strongest first).
    pub tracks: Vec<KltTrack>,
}

impl KltTracks {
    /// Tracks alive at `frame`.
    pub fn alive_at(&self, frame: usize) -> usize {
        self.tracks
            .iter()
            .filter(|t| t.alive.get(frame).copied().unwrap_or(false))
            .count()
    }
}

/// The result of [`track_queries`], in TAP-Vid's layout.
#[derive(Clone, Debug, PartialEq)]
pub struct QueryTracks {
    /// `[N][T]` positions, pixels: the query itself at its frame, the last good estimate where
    /// lost.
    pub points_px: Vec<Vec<Vec2>>,
    /// `[N][T]`: whether the tracker lost the point at that frame (once lost in a direction,
    /// lost for the rest of it; never at the query frame).
    pub lost: Vec<Vec<bool>>,
}

/// A live point: where it is, its first window, and its appearance warp.
struct Live {
    position: Vec2,
    template: Option<Patch>,
    matrix: Mat2,
}

impl Live {
    fn new(image: &GrayImage, position: Vec2, options: &KltOptions) -> Self {
        let template = options
            .appearance
            .and_then(|a| Patch::sample(image, position, a.half_window_px));
        Self {
            position,
            template,
            matrix: Mat2::IDENTITY,
        }
    }
}

/// Moves every point of `live` from the frame of `from` to that of `to`, or says why it ended
/// (module steps 1 to 3). Positions and warps are updated in place for the survivors.
fn advance(from: &LkPyramid, to: &LkPyramid, live: &mut [Live], options: &KltOptions) -> Vec<Option<TrackEnd>> {
    let points: Vec<Vec2> = live.iter().map(|l| l.position).collect();
    let forward = track_all(from, to, &points, &options.pyramid);
    let fb = options.forward_backward_max_px;
    let backward = if fb.is_finite() || fb.is_nan() {
        let ahead: Vec<Vec2> = forward.iter().map(|t| t.position).collect();
        Some(track_all(to, from, &ahead, &options.pyramid))
    } else {
        None
    };
    let (w, h) = to.size();
    let current = &to.levels[0];
    let outcomes: Vec<(Option<TrackEnd>, Mat2)> = live
        .par_iter()
        .enumerate()
        .map(|(i, l)| {
            let f = &forward[i];
            let p = f.position;
            let inside = p.x >= 0.0 && p.y >= 0.0 && p.x <= w as f32 - 1.0 && p.y <= h as f32 - 1.0;
            // A window still moving by more than epsilon after the last iteration is kept, as
            // OpenCV's calcOpticalFlowPyrLK keeps it (status 1): on noisy frames the last
            // updates dither around the optimum, and the forward-backward and appearance
            // checks judge the result.
            match f.status {
                LkStatus::Converged | LkStatus::NotConverged if inside => {}
                LkStatus::OutOfImage | LkStatus::Converged | LkStatus::NotConverged => {
                    return (Some(TrackEnd::LeftImage), l.matrix);
                }
                s => return (Some(TrackEnd::Lost(s)), l.matrix),
            }
            if let Some(back) = &backward {
                let b = &back[i];
                // NaN thresholds fail every point (`!(x <= NaN)`).
                let returned = matches!(b.status, LkStatus::Converged | LkStatus::NotConverged);
                let close = (b.position - l.position).length() <= fb;
                if !returned || !close {
                    return (Some(TrackEnd::ForwardBackward), l.matrix);
                }
            }
            if let (Some(a), Some(t)) = (&options.appearance, &l.template) {
                let fit = fit_affine(t, current, p, l.matrix, a);
                if !fit.passes(a) {
                    return (Some(TrackEnd::Appearance), l.matrix);
                }
                return (None, fit.matrix);
            }
            (None, l.matrix)
        })
        .collect();
    for ((l, f), (end, m)) in live.iter_mut().zip(&forward).zip(&outcomes) {
        if end.is_none() {
            l.position = f.position;
            l.matrix = *m;
        }
    }
    outcomes.into_iter().map(|(e, _)| e).collect()
}

/// Pyramidal Lucas-Kanade of every point from no guess, in parallel, in order.
fn track_all(from: &LkPyramid, to: &LkPyramid, points: &[Vec2], options: &PyramidalLkOptions) -> Vec<PointTrack> {
    points
        .par_iter()
        .map(|&p| track_point(from, to, p, None, options))
        .collect()
}

/// Tracks Shi-Tomasi features through `frames` (module): seeds in frame 0, follows every
/// track frame to frame with the checks, and re-seeds (when `options.reseed`) after each frame
/// where fewer than `options.features.max_features` tracks live, at least
/// `options.features.min_distance_px` from every live track. Each frame's pyramid is built
/// once (two held at a time). Frames are expected to have one size (a frame of another size
/// is tracked into all the same; positions are checked against the frame they are in).
pub fn track_sequence(frames: &[GrayImage], options: &KltOptions) -> KltTracks {
    let n = frames.len();
    let mut result = KltTracks {
        frame_count: n,
        tracks: Vec::new(),
    };
    let Some(first) = frames.first() else {
        return result;
    };
    // Live points and the index of their track in `result.tracks`.
    let mut live: Vec<Live> = Vec::new();
    let mut ids: Vec<usize> = Vec::new();
    let seed = |frame: usize, live: &mut Vec<Live>, ids: &mut Vec<usize>, result: &mut KltTracks| {
        let wanted = options.features.max_features.saturating_sub(live.len());
        if wanted == 0 {
            return;
        }
        let exclude: Vec<Vec2> = live.iter().map(|l| l.position).collect();
        let features = GoodFeaturesOptions {
            max_features: wanted,
            ..options.features
        };
        for p in good_features_to_track(&frames[frame], &features, &exclude) {
            let mut alive = vec![false; n];
            alive[frame] = true;
            ids.push(result.tracks.len());
            result.tracks.push(KltTrack {
                start_frame: frame,
                positions_px: vec![p; n],
                alive,
                end: None,
            });
            live.push(Live::new(&frames[frame], p, options));
        }
    };
    seed(0, &mut live, &mut ids, &mut result);
    let mut previous = LkPyramid::new(first, &options.pyramid);
    for (t, frame) in frames.iter().enumerate().take(n).skip(1) {
        let next = LkPyramid::new(frame, &options.pyramid);
        let ends = advance(&previous, &next, &mut live, options);
        let (mut kept_live, mut kept_ids) = (Vec::with_capacity(live.len()), Vec::with_capacity(ids.len()));
        for ((l, id), end) in live.into_iter().zip(ids).zip(ends) {
            let track = &mut result.tracks[id];
            // The survivor's new position, or the last good one, from here to the end.
            let p = if end.is_none() {
                l.position
            } else {
                track.positions_px[t - 1]
            };
            track.positions_px[t..].fill(p);
            match end {
                Some(e) => track.end = Some((t, e)),
                None => {
                    track.alive[t] = true;
                    kept_live.push(l);
                    kept_ids.push(id);
                }
            }
        }
        (live, ids) = (kept_live, kept_ids);
        if options.reseed {
            seed(t, &mut live, &mut ids, &mut result);
        }
        previous = next;
    }
    result
}

/// Tracks `queries` (`(frame, position in pixels)`) through `frames` by TAP-Vid's protocol:
/// each query forward from its frame to the last and backward to frame 0, with the same
/// checks as [`track_sequence`] (first windows taken at the query), no re-seeding. At the
/// query frame the position is the query and not lost; once lost in a direction a point stays
/// lost there, at its last good estimate. Every frame's pyramid is built once (all held, in
/// parallel over frames) and all points live at a frame are tracked in one parallel call. A
/// query on a frame outside the sequence is lost at every frame (at its query position).
pub fn track_queries(frames: &[GrayImage], queries: &[(usize, Vec2)], options: &KltOptions) -> QueryTracks {
    let n = frames.len();
    let mut out = QueryTracks {
        points_px: queries.iter().map(|&(_, p)| vec![p; n]).collect(),
        lost: queries.iter().map(|&(f, _)| vec![f >= n; n]).collect(),
    };
    if n == 0 || queries.is_empty() {
        return out;
    }
    let pyramids: Vec<LkPyramid> = frames.par_iter().map(|f| LkPyramid::new(f, &options.pyramid)).collect();
    // Forward (frames 0, 1, ..) then backward (frames n - 1, n - 2, ..): in each, a query
    // joins at its frame and leaves when lost.
    for forward in [true, false] {
        let order: Vec<usize> = if forward {
            (0..n).collect()
        } else {
            (0..n).rev().collect()
        };
        let mut live: Vec<Live> = Vec::new();
        let mut ids: Vec<usize> = Vec::new();
        for (k, &t) in order.iter().enumerate() {
            if k > 0 {
                let ends = advance(&pyramids[order[k - 1]], &pyramids[t], &mut live, options);
                let (mut kept_live, mut kept_ids) = (Vec::new(), Vec::new());
                for ((l, id), end) in live.into_iter().zip(ids).zip(ends) {
                    let rest = order[k..].iter();
                    if end.is_some() {
                        let last = out.points_px[id][order[k - 1]];
                        for &s in rest {
                            out.points_px[id][s] = last;
                            out.lost[id][s] = true;
                        }
                    } else {
                        for &s in rest {
                            out.points_px[id][s] = l.position;
                        }
                        kept_live.push(l);
                        kept_ids.push(id);
                    }
                }
                (live, ids) = (kept_live, kept_ids);
            }
            for (id, &(f, p)) in queries.iter().enumerate() {
                if f == t {
                    live.push(Live::new(&frames[t], p, options));
                    ids.push(id);
                }
            }
        }
    }
    out
}

#[cfg(test)]
#[path = "klt_tests.rs"]
mod tests;
