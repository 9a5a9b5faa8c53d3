//! Ground truth of point tracks, from the scene itself (not by chaining flow), as
//! TAP-Vid-Kubric builds it (Doersch et al., "TAP-Vid: A Benchmark for Tracking Any Point in
//! a Video", NeurIPS 2022, section 4.1): query points are drawn on frames of the sequence, and
//! each follows the surface point it shows through every frame.
//!
//! A query point at continuous pixel `p` of frame `q` is traced by the truth pass's chief ray
//! ([`trace_pixel`]) at the time that pixel shows (`t_q`, or its row's time with truth per row)
//! into an [`Anchor`](crate::integrator::truth::Anchor): the hit point in its instance's own
//! space. At each frame `k` the anchor is carried by its instance's motion and projected by the
//! camera at `t_k` ([`pixel_motion`], or [`pixel_motion_rolling`] when
//! [`Camera::truth_per_row`]: where the rolling image of `t_k` shows it), and a ray test from
//! the centre of projection says whether it is hidden ([`OCCLUDED`]); it is out of view
//! ([`OUT_OF_VIEW`]) when it projects outside `[-0.5, W - 0.5] x [-0.5, H - 0.5]` or lies
//! behind the camera. TAP-Vid's `occluded` is "hidden or out of view".
//!
//! Queries (see [`TrackTruthOptions`]): on the frames [`QueryFrames`] names, points in equal
//! shares; per frame, up to a `keypoint_fraction` of them at the visible projected keypoints
//! of the labels ([`SceneFeatures::keypoints`]: mesh corners and the scene file's points), the
//! rest at uniformly random pixel positions that see a *textured* surface: never the
//! background, all eight neighbours at `texture_radius_px` see the same instance, and the
//! albedo varies among them by more than `texture_contrast` in some channel (the points a
//! tracker can follow). Candidates are drawn at most `64` times per point wanted; fewer points
//! than asked come back where too few textured pixels are seen. Everything is deterministic
//! from the seed ([`RandomStream`]).
//!
//! Pixel coordinates are camsim's (DESIGN.md): the centre of the top-left pixel at (0, 0),
//! x right, y down. Frame `k` is at `t_k = k / frame_rate`.

use crate::camera::Camera;
use crate::integrator::truth::{
    OCCLUDED, OUT_OF_VIEW, PixelTruth, anchor_position, pixel_motion, pixel_motion_rolling, trace_pixel,
};
use crate::integrator::world::World;
use crate::math::Vec2;
use crate::metrics::tracking::Tracks;
use crate::random::RandomStream;
use crate::scene::Scene;
use crate::truth::labels::SceneFeatures;
use rayon::prelude::*;

/// Candidate draws per query point wanted before a frame gives up on textured pixels.
const ATTEMPTS_PER_POINT: usize = 64;

/// On which frames query points are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QueryFrames {
    /// `count` frames spread evenly over the sequence: `floor(j T / count)` for
    /// `j = 0..count` (frames 0, T/4, T/2, 3T/4 for 4), each getting an equal share of the
    /// points (the first frames one more when they do not divide evenly). `count` is clamped
    /// to `1..=T`.
    Spread {
        /// Number of query frames.
        count: usize,
    },
    /// Every query on frame 0 (TAP-Vid's "first" protocol from the start of the video).
    First,
    /// Each query on a uniformly random frame (from the seed), as TAP-Vid-Kubric samples.
    Random,
}

/// Settings of [`track_truth`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackTruthOptions {
    /// Query points wanted per sequence (default 256; 0 = none).
    pub points: usize,
    /// Draw queries at the visible projected keypoints of the labels (default true).
    pub include_keypoints: bool,
    /// Largest fraction of each frame's queries put on keypoints (default 0.25).
    pub keypoint_fraction: f32,
    /// Which frames the queries are on (default [`QueryFrames::Spread`] over 4 frames).
    pub query_frames: QueryFrames,
    /// Distance of the eight neighbours of the texture test, pixels (default 2).
    pub texture_radius_px: f32,
    /// Smallest albedo difference (any channel, linear reflectance) among the neighbours that
    /// makes a pixel textured (default 0.05).
    pub texture_contrast: f32,
    /// Seed of the draws (the sequence's render seed, by default 0).
    pub seed: u64,
}

impl Default for TrackTruthOptions {
    fn default() -> Self {
        Self {
            points: 256,
            include_keypoints: true,
            keypoint_fraction: 0.25,
            query_frames: QueryFrames::Spread { count: 4 },
            texture_radius_px: 2.0,
            texture_contrast: 0.05,
            seed: 0,
        }
    }
}

/// A query point: where a track starts (TAP-Vid's `query_points` row, `(frame, y, x)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QueryPoint {
    /// The frame index `k` the point is queried on.
    pub frame: usize,
    /// Its position on that frame, pixels (x, y; top-left pixel centre at (0, 0)).
    pub position_px: Vec2,
}

/// The ground truth of `N` point tracks over the `T` frames of a sequence. Every per-frame
/// vector is `[N][T]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackTruth {
    /// Where each track is queried.
    pub query_points: Vec<QueryPoint>,
    /// Positions `[N][T]` (x, y pixels; NaN where the point is behind the camera) and
    /// `occluded [N][T]` = hidden or out of view, as TAP-Vid.
    pub tracks: Tracks,
    /// `[N][T]`: the point projects outside the image or lies behind the camera.
    pub out_of_view: Vec<Vec<bool>>,
    /// `[N][T]`: planar depth of the point along the optical axis at the time its frame shows
    /// it, metres (negative behind the camera; NaN where it cannot be projected).
    pub depth_m: Vec<Vec<f32>>,
    /// `[N][T]`: distance in pixels between the point's image at the shutter's opening and at
    /// its closing in frame `k` (the exposure interval of the row it is on,
    /// [`Camera::sample_time`] with `u = 0` and `1`); NaN where it is behind the camera then.
    pub blur_px: Vec<Vec<f32>>,
    /// `[N]`: instance id of the surface the point is on (never 0, the background).
    pub instance_id: Vec<u32>,
    /// `[N]`: the query was drawn at a keypoint of the labels.
    pub on_keypoint: Vec<bool>,
}

impl TrackTruth {
    /// Number of tracks `N`.
    pub fn len(&self) -> usize {
        self.query_points.len()
    }

    /// Whether there are no tracks.
    pub fn is_empty(&self) -> bool {
        self.query_points.is_empty()
    }

    /// Number of frames `T` (0 without tracks).
    pub fn frames(&self) -> usize {
        self.tracks.points.first().map_or(0, Vec::len)
    }
}

/// A query with what its chief ray saw.
struct Query {
    point: QueryPoint,
    seen: PixelTruth,
    on_keypoint: bool,
}

/// The time the chief ray of `pixel` shows in the truth of frame time `t` (its row's time with
/// truth per row).
fn pixel_time(camera: &Camera, pixel: Vec2, t: f64) -> f64 {
    t + camera.row_time_offset_s(pixel.y as f64)
}

/// Whether `p` (tracked) is visible on its own query frame: in view and not hidden, so that
/// the track and its query agree.
fn self_consistent(scene: &Scene, world: &World, camera: &Camera, seen: &PixelTruth, pixel: Vec2, t: f64) -> bool {
    let (d, _, bits) = motion(scene, world, camera, seen, pixel, t);
    bits == 0 && d.length() < 1e-3
}

/// Displacement, scene flow and occlusion bits of `seen` to frame time `t`.
fn motion(
    scene: &Scene,
    world: &World,
    camera: &Camera,
    seen: &PixelTruth,
    pixel: Vec2,
    t: f64,
) -> (Vec2, crate::math::Vec3, u32) {
    if camera.truth_per_row {
        pixel_motion_rolling(scene, world, camera, seen, pixel, t)
    } else {
        pixel_motion(scene, world, camera, seen, pixel, t)
    }
}

/// The frames the queries are on, one entry per query wanted, in order.
fn query_frame_list(options: &TrackTruthOptions, frames: usize, rng: &mut RandomStream) -> Vec<usize> {
    let n = options.points;
    match options.query_frames {
        QueryFrames::First => vec![0; n],
        QueryFrames::Random => (0..n).map(|_| rng.below(frames)).collect(),
        QueryFrames::Spread { count } => {
            let count = count.clamp(1, frames);
            (0..count)
                .flat_map(|j| {
                    let frame = j * frames / count;
                    let share = n / count + usize::from(j < n % count);
                    std::iter::repeat_n(frame, share)
                })
                .collect()
        }
    }
}

/// Up to `wanted` queries at the visible projected keypoints of frame `k`.
#[allow(clippy::too_many_arguments)]
fn keypoint_queries(
    scene: &Scene,
    world: &World,
    features: &SceneFeatures,
    camera: &Camera,
    k: usize,
    t: f64,
    wanted: usize,
    rng: &mut RandomStream,
) -> Vec<Query> {
    let mut found = Vec::new();
    for (i, kps) in features.keypoints.iter().enumerate() {
        let inst = &scene.instances[i];
        for &local in kps {
            let anchor = crate::integrator::truth::Anchor::Surface {
                instance: i as u32,
                local,
            };
            // Where the rolling image (or the frame time's) shows the keypoint.
            let centre_row = (camera.height as f64 - 1.0) * 0.5;
            let pixel = camera.at_own_row_time(t, centre_row, |tp| {
                let q = anchor_position(scene, &anchor, tp)
                    .ok()
                    .and_then(|p| camera.project_at(p, tp));
                (q, q.map(|q| q.y as f64))
            });
            let Some(pixel) = pixel.filter(|&q| camera.in_image(q)) else {
                continue;
            };
            let seen = trace_pixel(scene, world, camera, pixel, pixel_time(camera, pixel, t));
            // The chief ray must meet the keypoint's own instance (a corner on a silhouette
            // may graze past it) and the point must pass the ray test.
            if seen.instance_id != inst.instance_id || !self_consistent(scene, world, camera, &seen, pixel, t) {
                continue;
            }
            found.push(Query {
                point: QueryPoint {
                    frame: k,
                    position_px: pixel,
                },
                seen,
                on_keypoint: true,
            });
        }
    }
    // A seeded partial Fisher-Yates shuffle picks which keypoints are kept.
    let keep = wanted.min(found.len());
    for j in 0..keep {
        let r = j + rng.below(found.len() - j);
        found.swap(j, r);
    }
    found.truncate(keep);
    found
}

/// Whether the surface seen at `pixel` is textured (see the module documentation).
fn textured(
    scene: &Scene,
    world: &World,
    camera: &Camera,
    seen: &PixelTruth,
    pixel: Vec2,
    t: f64,
    options: &TrackTruthOptions,
) -> bool {
    let r = options.texture_radius_px;
    let (mut lo, mut hi) = (seen.albedo, seen.albedo);
    for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
        let q = pixel + Vec2::new(dx as f32 * r, dy as f32 * r);
        let n = trace_pixel(scene, world, camera, q, pixel_time(camera, q, t));
        if n.instance_id != seen.instance_id {
            return false;
        }
        lo = lo.min(n.albedo);
        hi = hi.max(n.albedo);
    }
    (hi - lo).max_element() > options.texture_contrast
}

/// Up to `wanted` queries on textured surface pixels of frame `k`, uniformly drawn.
#[allow(clippy::too_many_arguments)]
fn texture_queries(
    scene: &Scene,
    world: &World,
    camera: &Camera,
    k: usize,
    t: f64,
    wanted: usize,
    options: &TrackTruthOptions,
    rng: &mut RandomStream,
) -> Vec<Query> {
    let (w, h) = (camera.width as f32, camera.height as f32);
    let mut found = Vec::with_capacity(wanted);
    for _ in 0..wanted * ATTEMPTS_PER_POINT {
        if found.len() == wanted {
            break;
        }
        let u = rng.next_2d();
        // Uniform over the image's area `[-0.5, W - 0.5) x [-0.5, H - 0.5)`.
        let pixel = Vec2::new(u.x * w - 0.5, u.y * h - 0.5);
        let seen = trace_pixel(scene, world, camera, pixel, pixel_time(camera, pixel, t));
        if seen.instance_id == 0
            || !textured(scene, world, camera, &seen, pixel, t, options)
            || !self_consistent(scene, world, camera, &seen, pixel, t)
        {
            continue;
        }
        found.push(Query {
            point: QueryPoint {
                frame: k,
                position_px: pixel,
            },
            seen,
            on_keypoint: false,
        });
    }
    found
}

/// One track row: per frame (position, occluded, out of view, depth, blur).
type TrackRow = Vec<(Vec2, bool, bool, f32, f32)>;

/// Follows one query through frames `0..shutter_s.len()`.
fn follow(scene: &Scene, world: &World, camera: &Camera, query: &Query, shutter_s: &[f64]) -> TrackRow {
    let frame_time = |k: usize| scene.render.frame_time_s(k as u32);
    let pixel = query.point.position_px;
    shutter_s
        .iter()
        .enumerate()
        .map(|(k, &shutter)| {
            let tk = frame_time(k);
            let (d, _, bits) = motion(scene, world, camera, &query.seen, pixel, tk);
            let q = pixel + d;
            let out_of_view = bits & OUT_OF_VIEW != 0;
            let occluded = out_of_view || bits & OCCLUDED != 0;
            // The time the frame shows the point: its row's time with truth per row.
            let shown = if q.y.is_finite() { pixel_time(camera, q, tk) } else { tk };
            let depth = match anchor_position(scene, &query.seen.anchor, shown) {
                Ok(p) if q.is_finite() => {
                    let (c, rot) = camera.pose_at(shown);
                    rot.z_axis.dot(p - c)
                }
                _ => f32::NAN,
            };
            // The exposure interval of the row the point is on in frame k.
            let row = if q.y.is_finite() {
                q.y
            } else {
                (camera.height as f32 - 1.0) * 0.5
            };
            let at = |u: f32| {
                let t = camera.sample_time(tk, shutter, row, u);
                anchor_position(scene, &query.seen.anchor, t)
                    .ok()
                    .and_then(|p| camera.project_at(p, t))
            };
            let blur = match (at(0.0), at(1.0)) {
                (Some(a), Some(b)) => (b - a).length(),
                _ => f32::NAN,
            };
            (q, occluded, out_of_view, depth, blur)
        })
        .collect()
}

/// The track truth of `scene`'s sequence of `T = shutter_s.len()` frames seen by `camera`
/// (frame `k` at `t_k = k / frame_rate`, exposed for `shutter_s[k]` seconds, the shutter time
/// the frame was rendered with: 0 for a still scene). `world` and `features` are the scene's
/// ([`World::new`], [`SceneFeatures::new`]). Queries as [`TrackTruthOptions`] says; tracks in
/// query order (frame by frame, keypoints first on each frame). Deterministic from
/// `options.seed`, whatever the thread count.
pub fn track_truth(
    scene: &Scene,
    world: &World,
    features: &SceneFeatures,
    camera: &Camera,
    shutter_s: &[f64],
    options: &TrackTruthOptions,
) -> TrackTruth {
    let frames = shutter_s.len();
    if frames == 0 || options.points == 0 {
        return TrackTruth::default();
    }
    let mut rng = RandomStream::seeded(options.seed ^ 0x7472_6163_6b73_0000);
    let mut list = query_frame_list(options, frames, &mut rng);
    list.sort_unstable();
    let mut queries: Vec<Query> = Vec::with_capacity(list.len());
    for run in list.chunk_by(|a, b| a == b) {
        let (k, wanted) = (run[0], run.len());
        let t = scene.render.frame_time_s(k as u32);
        let mut frame_rng = RandomStream::seeded(rng.next_u64());
        let n_kp = if options.include_keypoints {
            (options.keypoint_fraction.clamp(0.0, 1.0) as f64 * wanted as f64).round() as usize
        } else {
            0
        };
        let kp = keypoint_queries(scene, world, features, camera, k, t, n_kp, &mut frame_rng);
        let rest = wanted - kp.len();
        queries.extend(kp);
        queries.extend(texture_queries(
            scene,
            world,
            camera,
            k,
            t,
            rest,
            options,
            &mut frame_rng,
        ));
    }
    let rows: Vec<TrackRow> = queries
        .par_iter()
        .map(|q| follow(scene, world, camera, q, shutter_s))
        .collect();
    let mut out = TrackTruth {
        query_points: queries.iter().map(|q| q.point).collect(),
        instance_id: queries.iter().map(|q| q.seen.instance_id).collect(),
        on_keypoint: queries.iter().map(|q| q.on_keypoint).collect(),
        ..Default::default()
    };
    for row in rows {
        out.tracks.points.push(row.iter().map(|r| r.0).collect());
        out.tracks.occluded.push(row.iter().map(|r| r.1).collect());
        out.out_of_view.push(row.iter().map(|r| r.2).collect());
        out.depth_m.push(row.iter().map(|r| r.3).collect());
        out.blur_px.push(row.iter().map(|r| r.4).collect());
    }
    out
}

#[cfg(test)]
#[path = "tracks_tests.rs"]
pub(crate) mod tests;
