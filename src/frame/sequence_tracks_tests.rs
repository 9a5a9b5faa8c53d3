//! The sequence loop writes the sequence's track truth: `tracks.npz` beside the frames,
//! the same truth as [`crate::truth::tracks::track_truth`] computes directly.

use super::*;
use crate::accel::Bvh;
use crate::frame::names::TRACKS_NPZ;
use crate::truth::tracks::TrackTruthOptions;
use crate::truth::tracks::tests::{CROSSING, scene, tracks_of};

#[test]
fn a_rendered_sequence_writes_its_tracks_npz() {
    let mut scene = scene(CROSSING);
    // A tiny colour render: only the files matter here.
    scene.render.spp = 1;
    scene.render.frames = 3;
    let dir = tempfile::tempdir().unwrap();
    let options = SequenceOptions {
        truth: true,
        track_points: 12,
        ..Default::default()
    };
    let report = render_sequence(&scene, dir.path(), &options, &crate::progress::Silent).unwrap();
    let path = dir.path().join(TRACKS_NPZ);
    assert!(report.files.contains(&path));
    let back = crate::truth::tracks_npz::read_tracks_npz(&path).unwrap();
    assert_eq!((back.len(), back.frames()), (12, 3));
    // The same truth as computed directly with the sequence's seed and the shutter time its
    // frames were rendered with (the exposure program's, the same on every frame here).
    let shutter = crate::frame::render_frame_at(&scene, &Bvh::build(&scene.geometry), 0, &crate::progress::Silent)
        .imaging
        .settings
        .shutter_s;
    let direct = tracks_of(
        &scene,
        &TrackTruthOptions {
            points: 12,
            seed: scene.render.seed,
            ..Default::default()
        },
        shutter,
    );
    assert_eq!(back.query_points, direct.query_points);
    assert_eq!(back.tracks.occluded, direct.tracks.occluded);
}
