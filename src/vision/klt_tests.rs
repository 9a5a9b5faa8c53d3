//! Tests of [`super`] (the KLT tracker over a sequence), kept in their own file.

use super::*;
use crate::vision::good_features::GoodFeaturesOptions;
use crate::vision::pyramidal_lk::tests::blurred_noise;

const W: usize = 160;
const H: usize = 120;
/// The texture's blur, pixels (a correlation length of a few pixels).
const SIGMA_PX: f32 = 2.5;

/// `frames` frames of one texture translated by `velocity` pixels per frame: frame `t` is
/// the texture moved by `t * velocity`, exact to f32 rounding at any sub-pixel shift.
fn translated(seed: u64, velocity: Vec2, frames: usize) -> Vec<GrayImage> {
    (0..frames)
        .map(|t| blurred_noise(W, H, seed, SIGMA_PX, velocity * t as f32))
        .collect()
}

/// A grid of query points, `(frame, position)`, on frames 0, 3 and 7 in turn, placed so that
/// their windows stay inside the image over the whole motion (`|v| * 7 < 6` px per axis).
fn grid_queries(velocity: Vec2) -> Vec<(usize, Vec2)> {
    let mut queries = Vec::new();
    let mut k = 0;
    for y in (16..=104).step_by(11) {
        for x in (16..=144).step_by(16) {
            let frame = [0, 3, 7][k % 3];
            k += 1;
            // Position at the query frame: the frame-0 grid point moved with the texture.
            let p = Vec2::new(x as f32 + 0.3, y as f32 + 0.7) + velocity * frame as f32;
            queries.push((frame, p));
        }
    }
    queries
}

#[test]
fn a_sub_pixel_translation_is_tracked_within_a_tenth_of_a_pixel_at_every_frame() {
    // Tolerance: each frame-to-frame step is one pyramidal registration of a shifted copy
    // (bilinear interpolation's bias, a few hundredths of a pixel per step, see the
    // Lucas-Kanade sub-pixel test), and the errors of the up to 7 chained steps partly
    // cancel (the sub-pixel fraction of the position changes every frame); 0.1 px is the
    // issue's figure for a sub-pixel motion.
    let v = Vec2::new(0.63, -0.41);
    let frames = translated(31, v, 8);
    let queries = grid_queries(v);
    let options = KltOptions::default();
    let out = track_queries(&frames, &queries, &options);
    assert_eq!((out.points_px.len(), out.lost.len()), (queries.len(), queries.len()));
    let mut worst = 0.0f32;
    let mut sum = 0.0f32;
    let mut count = 0;
    for (i, &(f, q)) in queries.iter().enumerate() {
        assert_eq!(out.points_px[i][f], q);
        for t in 0..frames.len() {
            assert!(!out.lost[i][t], "query {i} ({f}, {q}) lost at frame {t}");
            let truth = q + v * (t as f32 - f as f32);
            let err = out.points_px[i][t].distance(truth);
            assert!(err < 0.1, "query {i} ({f}, {q}) at frame {t}: error {err} px");
            worst = worst.max(err);
            sum += err;
            count += 1;
        }
    }
    println!(
        "{} queries x 8 frames: mean error {:.4} px, worst {worst:.4} px",
        queries.len(),
        sum / count as f32
    );
    // The same motion through the self-seeded tracker: every track lives to the end, on the
    // truth within the same bound.
    let tracks = track_sequence(&frames, &KltOptions::default());
    let seeded: Vec<&KltTrack> = tracks.tracks.iter().filter(|t| t.start_frame == 0).collect();
    assert!(seeded.len() > 50, "{}", seeded.len());
    let mut worst_seeded = 0.0f32;
    for track in &seeded {
        let p0 = track.positions_px[0];
        let window_inside = |p: Vec2| p.x >= 8.0 && p.y >= 8.0 && p.x <= W as f32 - 9.0 && p.y <= H as f32 - 9.0;
        if !(0..8).all(|t| window_inside(p0 + v * t as f32)) {
            continue; // a seed that leaves the strict level-0 border during the motion
        }
        assert_eq!(track.end, None, "{track:?}");
        for t in 0..8 {
            let err = track.positions_px[t].distance(p0 + v * t as f32);
            worst_seeded = worst_seeded.max(err);
            assert!(err < 0.1, "seeded track from {p0} at frame {t}: error {err}");
        }
    }
    println!("{} seeded tracks: worst error {worst_seeded:.4} px", seeded.len());
}

/// `frames` of a texture moving by `v` per frame with a flat dark square (grey 0.05, side
/// [`SQ`]) whose left edge is at `SQ_X0 + SQ_V * t`, rows `SQ_Y0 .. SQ_Y0 + SQ`.
fn occluded(seed: u64, v: Vec2, frames: usize) -> Vec<GrayImage> {
    translated(seed, v, frames)
        .into_iter()
        .enumerate()
        .map(|(t, f)| {
            GrayImage::from_fn(W, H, |x, y| {
                if square_covers(t, Vec2::new(x as f32, y as f32), 0.0) {
                    0.05
                } else {
                    f.get(x, y)
                }
            })
        })
        .collect()
}

const SQ: f32 = 30.0;
const SQ_X0: f32 = 4.0;
const SQ_V: f32 = 6.0;
const SQ_Y0: f32 = 45.0;

/// Whether the square of frame `t`, grown by `grow` pixels, covers `p`.
fn square_covers(t: usize, p: Vec2, grow: f32) -> bool {
    let x0 = SQ_X0 + SQ_V * t as f32;
    p.x >= x0 - grow && p.x <= x0 + SQ + grow && p.y >= SQ_Y0 - grow && p.y <= SQ_Y0 + SQ + grow
}

#[test]
fn an_occluding_square_ends_exactly_the_tracks_it_covers() {
    // The square slides right at 6 px per frame over a texture moving (0.5, 0.2) per frame.
    // A track whose point the square covers at frame t must have ended by frame t (its window
    // became the flat square, or half of it: LK's status, the forward-backward error or the
    // appearance check). A track whose window (half side 7, plus 2 px for the bilinear and
    // gradient reads) never touches the square must live to the end, on the truth.
    // Tracks in between (the square's edge crossing the window's margin) are not asserted.
    let v = Vec2::new(0.5, 0.2);
    let n = 8;
    let frames = occluded(17, v, n);
    let mut queries = Vec::new();
    for y in (12..=104).step_by(8) {
        for x in (12..=140).step_by(8) {
            queries.push((0, Vec2::new(x as f32 + 0.4, y as f32 + 0.1)));
        }
    }
    // Frame 0's square is at x 4..34: only queries clear of it at frame 0.
    queries.retain(|&(_, q)| !square_covers(0, q, 9.0));
    for (label, options) in [
        ("all checks", KltOptions::with_appearance_check()),
        (
            "appearance only",
            KltOptions {
                forward_backward_max_px: f32::INFINITY,
                ..KltOptions::with_appearance_check()
            },
        ),
    ] {
        let out = track_queries(&frames, &queries, &options);
        let (mut covered, mut clear) = (0, 0);
        for (i, &(_, q)) in queries.iter().enumerate() {
            let truth = |t: usize| q + v * t as f32;
            if let Some(t) = (1..n).find(|&t| square_covers(t, truth(t), 0.0)) {
                covered += 1;
                assert!(
                    out.lost[i][t],
                    "{label}: query {q} covered at frame {t} but not lost: {:?}",
                    out.lost[i]
                );
            } else if (0..n).all(|t| !square_covers(t, truth(t), 9.0)) {
                clear += 1;
                for t in 0..n {
                    assert!(!out.lost[i][t], "{label}: clear query {q} lost at frame {t}");
                    assert!(
                        out.points_px[i][t].distance(truth(t)) < 0.1,
                        "{label}: query {q} frame {t}"
                    );
                }
            }
        }
        println!("{label}: {covered} covered queries all lost, {clear} clear queries all kept");
        assert!(covered >= 10 && clear >= 100, "{covered} {clear}");
    }
    // Why they ended, through the self-seeded tracker (no re-seeding).
    let options = KltOptions {
        reseed: false,
        ..Default::default()
    };
    let tracks = track_sequence(&frames, &options);
    let mut reasons = std::collections::BTreeMap::new();
    for track in &tracks.tracks {
        if let Some((_, e)) = track.end {
            *reasons.entry(format!("{e:?}")).or_insert(0) += 1;
        }
    }
    println!("track_sequence ends: {reasons:?}");
}

#[test]
fn reseeding_keeps_the_track_count_near_max_features_and_respects_min_distance() {
    // The texture moves 3 px per frame to the left: tracks leave the image on the left and
    // fresh texture enters on the right, so re-seeding must refill every frame.
    let v = Vec2::new(-3.0, 0.4);
    let frames = translated(41, v, 8);
    let options = KltOptions {
        features: GoodFeaturesOptions {
            max_features: 60,
            ..Default::default()
        },
        ..Default::default()
    };
    let tracks = track_sequence(&frames, &options);
    let counts: Vec<usize> = (0..8).map(|t| tracks.alive_at(t)).collect();
    println!("alive per frame: {counts:?}; {} tracks seeded", tracks.tracks.len());
    // The texture offers ~150 features at 7 px spacing, so every frame is refilled to 60.
    assert!(counts.iter().all(|&c| c == 60), "{counts:?}");
    assert!(
        tracks
            .tracks
            .iter()
            .any(|t| matches!(t.end, Some((_, TrackEnd::LeftImage))))
    );
    for (i, track) in tracks.tracks.iter().enumerate() {
        let s = track.start_frame;
        if s == 0 {
            continue;
        }
        // A re-seeded feature is at least min_distance from every track alive at its frame
        // that was seeded before it.
        for other in &tracks.tracks[..i] {
            if other.alive[s] && other.start_frame <= s {
                let d = other.positions_px[s].distance(track.positions_px[s]);
                assert!(d >= options.features.min_distance_px, "{d} px at frame {s}");
            }
        }
    }
    // Without re-seeding the count only falls.
    let none = track_sequence(
        &frames,
        &KltOptions {
            reseed: false,
            ..options
        },
    );
    let counts: Vec<usize> = (0..8).map(|t| none.alive_at(t)).collect();
    assert!(counts.windows(2).all(|w| w[1] <= w[0]) && counts[7] < 60, "{counts:?}");
}

#[test]
fn results_do_not_depend_on_the_thread_count_and_odd_inputs_do_not_panic() {
    let v = Vec2::new(0.63, -0.41);
    let frames = translated(31, v, 5);
    let mut queries = grid_queries(v);
    queries.retain(|q| q.0 < 5);
    queries.push((9, Vec2::new(50.0, 50.0))); // a frame outside the sequence
    queries.push((2, Vec2::NAN));
    let options = KltOptions::default();
    let reference = track_queries(&frames, &queries, &options);
    let sequence = track_sequence(&frames, &options);
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        // Compared as text: the NaN query's positions are NaN, which `==` never matches.
        let q = pool.install(|| track_queries(&frames, &queries, &options));
        assert_eq!(format!("{q:?}"), format!("{reference:?}"), "{threads} threads");
        assert_eq!(pool.install(|| track_sequence(&frames, &options)), sequence);
    }
    let k = queries.len();
    assert!(reference.lost[k - 2].iter().all(|&l| l));
    assert_eq!(reference.lost[k - 1], vec![true, true, false, true, true]);
    // No frames, no queries.
    let empty = track_queries(&[], &[(0, Vec2::ZERO)], &options);
    assert_eq!((empty.points_px, empty.lost), (vec![vec![]], vec![vec![]]));
    assert_eq!(track_sequence(&[], &options).tracks.len(), 0);
    assert!(track_queries(&frames, &[], &options).points_px.is_empty());
}
