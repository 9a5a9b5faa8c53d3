use super::*;
use ndarray::{Array2, Array3};

/// Two tracks over three frames with every field set to a distinct value.
fn sample() -> TrackTruth {
    TrackTruth {
        query_points: vec![
            QueryPoint {
                frame: 0,
                position_px: Vec2::new(1.25, 2.5),
            },
            QueryPoint {
                frame: 2,
                position_px: Vec2::new(10.0, 0.75),
            },
        ],
        tracks: Tracks {
            points: vec![
                vec![Vec2::new(1.25, 2.5), Vec2::new(2.0, 3.0), Vec2::new(f32::NAN, f32::NAN)],
                vec![Vec2::new(8.0, 0.5), Vec2::new(9.0, 0.625), Vec2::new(10.0, 0.75)],
            ],
            occluded: vec![vec![false, true, true], vec![true, false, false]],
        },
        out_of_view: vec![vec![false, false, true], vec![true, false, false]],
        depth_m: vec![vec![4.0, 4.5, f32::NAN], vec![-1.0, 2.0, 2.5]],
        blur_px: vec![vec![0.0, 0.5, f32::NAN], vec![1.0, 1.5, 2.0]],
        instance_id: vec![3, 70000],
        on_keypoint: vec![true, false],
    }
}

/// Equality with NaN equal to NaN (bit patterns of f32).
fn same(a: &TrackTruth, b: &TrackTruth) -> bool {
    let bits = |v: &TrackTruth| {
        let mut out: Vec<u32> = Vec::new();
        for r in &v.tracks.points {
            out.extend(r.iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]));
        }
        for r in v.depth_m.iter().chain(&v.blur_px) {
            out.extend(r.iter().map(|x| x.to_bits()));
        }
        out
    };
    a.query_points == b.query_points
        && a.tracks.occluded == b.tracks.occluded
        && a.out_of_view == b.out_of_view
        && a.instance_id == b.instance_id
        && a.on_keypoint == b.on_keypoint
        && bits(a) == bits(b)
}

#[test]
fn npz_round_trip_keeps_every_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tracks.npz");
    let t = sample();
    write_tracks_npz(&path, &t).unwrap();
    let back = read_tracks_npz(&path).unwrap();
    assert!(same(&t, &back), "{back:?}");
    // Atomic: nothing but the file is left in the folder.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["tracks.npz"]);
    // A prediction reads the same positions and flags.
    let p = read_predicted_tracks(&path, 2, 3).unwrap();
    assert_eq!(p.occluded, t.tracks.occluded);
    assert_eq!(p.points[1], t.tracks.points[1]);
    // No tracks: an empty file still round-trips.
    write_tracks_npz(&path, &TrackTruth::default()).unwrap();
    assert!(read_tracks_npz(&path).unwrap().is_empty());
}

/// An uncompressed archive (as `np.savez` writes) with float64 tracks and uint8 flags.
fn write_plain(path: &Path, tracks: &Array3<f64>, occluded: &Array2<u8>) {
    let mut npz = NpzWriter::new(std::fs::File::create(path).unwrap());
    npz.add_array("tracks", tracks).unwrap();
    npz.add_array("occluded", occluded).unwrap();
    npz.finish().unwrap();
}

#[test]
fn predictions_read_from_stored_archives_with_other_dtypes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pred.npz");
    let tracks = Array3::from_shape_fn((2, 3, 2), |(n, t, c)| (n * 100 + t * 10 + c) as f64 + 0.5);
    let occluded = Array2::from_shape_fn((2, 3), |(n, t)| ((n + t) % 2) as u8);
    write_plain(&path, &tracks, &occluded);
    let p = read_predicted_tracks(&path, 2, 3).unwrap();
    assert_eq!(p.points[1][2], Vec2::new(120.5, 121.5));
    assert_eq!(p.occluded, [[false, true, false], [true, false, true]]);
}

#[test]
fn reader_errors_name_the_file_the_key_and_the_shape() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pred.npz");
    write_plain(&path, &Array3::zeros((2, 4, 2)), &Array2::zeros((2, 3)));
    let e = read_predicted_tracks(&path, 2, 3).unwrap_err().to_string();
    assert!(
        e.contains("pred.npz") && e.contains("`tracks`") && e.contains("[2, 3, 2]") && e.contains("[2, 4, 2]"),
        "{e}"
    );
    write_plain(&path, &Array3::zeros((2, 3, 2)), &Array2::zeros((3, 2)));
    let e = read_predicted_tracks(&path, 2, 3).unwrap_err().to_string();
    assert!(e.contains("`occluded`") && e.contains("[2, 3]"), "{e}");
    // The truth reader asks for every key: a prediction file lacks `query_points`.
    let e = read_tracks_npz(&path).unwrap_err().to_string();
    assert!(e.contains("`query_points`") && e.contains("missing"), "{e}");
    // Not an archive at all; and no file.
    std::fs::write(&path, b"not a zip").unwrap();
    let e = read_predicted_tracks(&path, 2, 3).unwrap_err();
    assert!(
        matches!(e, Error::Format { .. }) && e.to_string().contains("pred.npz"),
        "{e}"
    );
    let e = read_tracks_npz(&dir.path().join("absent.npz")).unwrap_err();
    assert!(e.to_string().contains("absent.npz"), "{e}");
}
