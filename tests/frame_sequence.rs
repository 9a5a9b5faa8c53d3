//! The frame pipeline's sequence loop (`camsim::frame::sequence`): each frame folder is
//! written whole and replaces an earlier one, no temporary is left behind, and a resumed
//! sequence keeps its frames and rebuilds the same `annotations.json` from them.

use camsim::frame::bundle::{FrameFolder, is_frame_folder};
use camsim::frame::names::{ANNOTATIONS_JSON, frame_dir_name};
use camsim::frame::sequence::{ProgressUnit, SequenceOptions, render_sequence};
use camsim::scene::Scene;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

const SCENE: &str = r#"
[render]
spp = 1
max_depth = 2
frames = 2

[camera]
position = [0.0, 1.0, 4.0]
look_at = [0.0, 0.5, 0.0]
resolution = [16, 12]
focal_length_mm = 35.0

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
type = "sphere"
radius = 0.5
translate = [0.0, 0.5, 0.0]
material = "grey"
class = "ball"

[[light]]
type = "point"
position = [1.0, 3.0, 2.0]
intensity_cd = 100.0
"#;

mod common;

fn scene() -> Scene {
    common::scenes::load(SCENE)
}

/// Names in `dir` that start with `.` (temporaries), recursively.
fn hidden(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            out.push(name);
        } else if e.path().is_dir() {
            out.extend(hidden(&e.path()));
        }
    }
    out
}

#[test]
fn frame_folders_are_written_whole_and_replace_earlier_ones() {
    let scene = scene();
    let dir = tempfile::tempdir().unwrap();
    let stale = dir.path().join(frame_dir_name(0)).join("stale.txt");
    std::fs::create_dir_all(stale.parent().unwrap()).unwrap();
    std::fs::write(&stale, b"from an earlier render").unwrap();
    let pixels = AtomicU64::new(0);
    let count = |n: u64| {
        pixels.fetch_add(n, Ordering::Relaxed);
    };
    let options = SequenceOptions {
        truth: true,
        ..Default::default()
    };
    let report = render_sequence(&scene, dir.path(), &options, &count).unwrap();
    assert_eq!(report.frames_rendered, 2);
    assert_eq!(
        pixels.load(Ordering::Relaxed),
        2 * 16 * 12,
        "progress counts the pixels"
    );
    assert!(!stale.exists(), "the frame folder was replaced, not written into");
    assert!(
        hidden(dir.path()).is_empty(),
        "temporaries left: {:?}",
        hidden(dir.path())
    );
    for f in &report.files {
        assert!(f.is_file(), "{} is listed but not there", f.display());
    }
    for k in 0..2 {
        let frame = dir.path().join(frame_dir_name(k));
        assert!(is_frame_folder(&frame));
        assert_eq!(FrameFolder::new(&frame).labels().unwrap().frame, k);
    }
    assert_eq!(report.files.last().unwrap(), &dir.path().join(ANNOTATIONS_JSON));
}

#[test]
fn a_resumed_sequence_keeps_its_frames_and_rebuilds_the_same_annotations() {
    let scene = scene();
    let dir = tempfile::tempdir().unwrap();
    let options = SequenceOptions {
        truth: true,
        keep_existing: true,
        progress: ProgressUnit::Frames,
        ..Default::default()
    };
    render_sequence(&scene, dir.path(), &options, &|_| {}).unwrap();
    let first = std::fs::read(dir.path().join(ANNOTATIONS_JSON)).unwrap();
    // As if the run had stopped after frame 0: frame 1 and the annotations are missing.
    std::fs::remove_dir_all(dir.path().join(frame_dir_name(1))).unwrap();
    std::fs::remove_file(dir.path().join(ANNOTATIONS_JSON)).unwrap();
    let frames = AtomicU64::new(0);
    let count = |n: u64| {
        frames.fetch_add(n, Ordering::Relaxed);
    };
    let report = render_sequence(&scene, dir.path(), &options, &count).unwrap();
    assert_eq!(report.frames_rendered, 1, "frame 0 is kept");
    assert_eq!(frames.load(Ordering::Relaxed), 1, "progress counts the frames");
    assert_eq!(std::fs::read(dir.path().join(ANNOTATIONS_JSON)).unwrap(), first);
}
