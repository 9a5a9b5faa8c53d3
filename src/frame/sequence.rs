//! The sequence loop: every frame of a scene rendered, labelled and written, one frame folder
//! at a time. `camsim render`, `camsim generate` and the demo all write frames through
//! [`render_sequence`].
//!
//! Frame `k` goes to `OUT/frame_NNNNNN/`, written whole under a temporary name and renamed
//! into place ([`bundle::write_frame_folder`]); a one-frame sequence may instead be written
//! into `OUT` itself ([`SequenceOptions::single_frame_in_place`], as `camsim render` does),
//! each file atomically. With the ground truth, `OUT/annotations.json` (COCO) is built from
//! the frames' labels in memory ([`SequenceAnnotations`]).
//! With [`SequenceOptions::track_points`] > 0 and frame folders, `OUT/tracks.npz` holds the
//! sequence's point-track truth in the TAP-Vid layout ([`crate::truth::tracks_npz`]), written
//! atomically after the frames.

use super::annotations::SequenceAnnotations;
use super::bundle::{self, FrameFolder};
use super::names::{CAMERA_JSON, INSTANCE_ID, TRACKS_NPZ, frame_dir_name};
use super::truth::FrameTruth;
use crate::accel::Bvh;
use crate::camera::exposure::ExposureSettings;
use crate::error::{Error, Result};
use crate::integrator::world::World;
use crate::progress::{Progress, Silent};
use crate::scene::Scene;
use crate::truth::labels::SceneFeatures;
use crate::truth::tracks::{TrackTruthOptions, track_truth};
use crate::truth::tracks_npz::write_tracks_npz;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a sequence's progress reports count ([`Progress::advance`]); the caller calls
/// [`Progress::start`] and [`Progress::finish`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ProgressUnit {
    /// Finished pixels of the colour renders (`width * height` per frame).
    #[default]
    Pixels,
    /// Frames written.
    Frames,
}

/// How [`render_sequence`] writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SequenceOptions {
    /// Write every frame's ground truth and the sequence's `annotations.json`.
    pub truth: bool,
    /// Write a one-frame sequence into the output folder itself rather than `frame_000000/`.
    pub single_frame_in_place: bool,
    /// Keep the frame folders that already exist (a resumed run: a frame folder that exists
    /// is whole): they are not rendered again, and their labels are read back for
    /// `annotations.json`. Otherwise an existing frame folder is replaced.
    pub keep_existing: bool,
    /// What the progress reports count.
    pub progress: ProgressUnit,
    /// With the ground truth of a sequence in frame folders: the query points of its
    /// `tracks.npz` ([`crate::truth::tracks`], seeded by the scene's render seed); 0 writes
    /// none (the default here; `camsim render` and `camsim generate` pass
    /// [`crate::truth::tracks::TrackTruthOptions::default`]'s 256).
    pub track_points: usize,
}

/// What [`render_sequence`] did.
#[derive(Clone, Debug, Default)]
pub struct SequenceReport {
    /// Files written, frame by frame (colour, then truth), then `annotations.json`.
    pub files: Vec<PathBuf>,
    /// Frames rendered (not those kept).
    pub frames_rendered: u32,
    /// Wall time of rendering the frames (path tracing, metering, sensor), seconds: not the
    /// BVH build, the truth pass or the file writes (as Mitsuba times `mi.render`).
    pub render_s: f64,
    /// Camera samples traced.
    pub samples: u64,
    /// The exposure the camera chose for the last frame rendered.
    pub exposure: Option<ExposureSettings>,
}

impl SequenceReport {
    /// Throughput, millions of camera samples per second.
    pub fn msamples_per_s(&self) -> f64 {
        self.samples as f64 / self.render_s.max(1e-9) / 1e6
    }
}

/// Renders frames `0..scene.render.frames` of `scene` into the folder `out` (created if
/// needed) as [`SequenceOptions`] says. `progress` receives finished pixels or frames
/// ([`SequenceOptions::progress`]).
pub fn render_sequence(
    scene: &Scene,
    out: &Path,
    options: &SequenceOptions,
    progress: &dyn Progress,
) -> Result<SequenceReport> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let bvh = Bvh::build(&scene.geometry);
    let frames = scene.render.frames;
    let in_place = frames == 1 && options.single_frame_in_place;
    // What the truth of every frame shares: the moving instances' BVHs and the meshes' features.
    let labeller = options
        .truth
        .then(|| (World::new(scene, &bvh), SceneFeatures::new(scene)));
    let mut coco = labeller.as_ref().map(|(_, features)| {
        let name = out.file_name().map(|s| s.to_string_lossy().into_owned());
        SequenceAnnotations::new(scene, features, &name.unwrap_or_default())
    });
    let pixel_progress: &dyn Progress = match options.progress {
        ProgressUnit::Pixels => progress,
        ProgressUnit::Frames => &Silent,
    };
    let mut report = SequenceReport::default();
    // The shutter time of each frame rendered now (kept frames: read back for the tracks).
    let mut shutters: Vec<Option<f64>> = vec![None; frames as usize];
    for k in 0..frames {
        let (dir, prefix) = if in_place {
            (out.to_path_buf(), String::new())
        } else {
            (out.join(frame_dir_name(k)), format!("{}/", frame_dir_name(k)))
        };
        if options.keep_existing && !in_place && dir.is_dir() {
            if let Some(coco) = &mut coco {
                let folder = FrameFolder::new(&dir);
                let ids = folder.truth()?.u32(INSTANCE_ID)?.to_vec();
                coco.add_labels(&prefix, &folder.labels()?, &ids);
            }
            continue;
        }
        let truth = labeller.as_ref().map(|(world, features)| (world, features));
        let written = if in_place {
            write_frame(scene, &bvh, k, truth, &dir, pixel_progress)?
        } else {
            let mut w =
                bundle::write_frame_folder(&dir, |tmp| write_frame(scene, &bvh, k, truth, tmp, pixel_progress))?;
            w.files = moved(&w.files, &dir);
            w
        };
        if let (Some(coco), Some(ft)) = (&mut coco, &written.truth) {
            coco.add(&prefix, ft);
        }
        shutters[k as usize] = Some(written.exposure.shutter_s);
        report.files.extend(written.files);
        report.render_s += written.render_s;
        report.exposure = Some(written.exposure);
        report.frames_rendered += 1;
        report.samples += scene.camera.width as u64 * scene.camera.height as u64 * scene.render.spp as u64;
        if options.progress == ProgressUnit::Frames {
            progress.advance(1);
        }
    }
    if let Some((world, features)) = &labeller
        && options.track_points > 0
        && !in_place
    {
        report.files.push(write_tracks(
            scene,
            world,
            features,
            out,
            &shutters,
            options.track_points,
        )?);
    }
    if let Some(coco) = coco {
        report.files.push(coco.write(out)?);
    }
    Ok(report)
}

/// Writes `out/tracks.npz` ([`TRACKS_NPZ`]): the track truth of the sequence with
/// `points` queries seeded by the scene's render seed. `shutters[k]` is frame `k`'s shutter
/// time when it was rendered now; a kept frame's is read from its `camera.json`.
fn write_tracks(
    scene: &Scene,
    world: &World,
    features: &SceneFeatures,
    out: &Path,
    shutters: &[Option<f64>],
    points: usize,
) -> Result<PathBuf> {
    let shutter_s = shutters
        .iter()
        .enumerate()
        .map(|(k, s)| match s {
            Some(s) => Ok(*s),
            None => kept_shutter_s(&out.join(frame_dir_name(k as u32)).join(CAMERA_JSON)),
        })
        .collect::<Result<Vec<f64>>>()?;
    let options = TrackTruthOptions {
        points,
        seed: scene.render.seed,
        ..Default::default()
    };
    let truth = track_truth(scene, world, features, &scene.camera, &shutter_s, &options);
    let path = out.join(TRACKS_NPZ);
    write_tracks_npz(&path, &truth)?;
    Ok(path)
}

/// `exposure.shutter_s` of a kept frame's `camera.json`.
fn kept_shutter_s(path: &Path) -> Result<f64> {
    let text = crate::input::read_text(path, "camera record", crate::input::TEXT_MAX_BYTES)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Format {
        path: path.to_path_buf(),
        message: format!("cannot parse JSON: {e}"),
    })?;
    value["exposure"]["shutter_s"].as_f64().ok_or_else(|| Error::Format {
        path: path.to_path_buf(),
        message: "key `exposure.shutter_s`: expected a number (seconds)".to_string(),
    })
}

/// Renders frame `k` of `scene` with its ground truth and writes its frame folder
/// `frame_dir` whole ([`bundle::write_frame_folder`]): the colour files, then the truth
/// files. Returns their paths. `progress` receives finished pixels of the colour render.
/// (A sequence shares the truth's world and features over its frames: [`render_sequence`].)
pub fn render_frame_folder(
    scene: &Scene,
    bvh: &Bvh,
    k: u32,
    frame_dir: &Path,
    progress: &dyn Progress,
) -> Result<Vec<PathBuf>> {
    let (world, features) = (World::new(scene, bvh), SceneFeatures::new(scene));
    let written = bundle::write_frame_folder(frame_dir, |tmp| {
        write_frame(scene, bvh, k, Some((&world, &features)), tmp, progress)
    })?;
    Ok(moved(&written.files, frame_dir))
}

/// `files`, written into a temporary folder, at their names in `dir`.
fn moved(files: &[PathBuf], dir: &Path) -> Vec<PathBuf> {
    files
        .iter()
        .filter_map(|f| f.file_name())
        .map(|n| dir.join(n))
        .collect()
}

/// One frame written by [`write_frame`].
struct WrittenFrame {
    files: Vec<PathBuf>,
    truth: Option<FrameTruth>,
    render_s: f64,
    exposure: ExposureSettings,
}

/// Renders frame `k` and writes its colour files, and its truth files when `truth` holds the
/// scene's world and features, into `dir`.
fn write_frame(
    scene: &Scene,
    bvh: &Bvh,
    k: u32,
    truth: Option<(&World, &SceneFeatures)>,
    dir: &Path,
    progress: &dyn Progress,
) -> Result<WrittenFrame> {
    // Only the rendering is timed (as Mitsuba's `mi.render`), not the truth pass or the writes.
    let start = Instant::now();
    let frame = super::render_frame_at(scene, bvh, k, progress);
    let render_s = start.elapsed().as_secs_f64();
    let mut files = bundle::write_colour(
        dir,
        &frame,
        &scene.sensor,
        scene.render.frame_time_s(k),
        1.0 / scene.render.frame_rate,
    )?;
    let truth = match truth {
        Some((world, features)) => {
            let ft = FrameTruth::render(scene, world, features, &frame.camera, k);
            files.extend(bundle::write_truth(dir, &ft)?);
            Some(ft)
        }
        None => None,
    };
    Ok(WrittenFrame {
        files,
        truth,
        render_s,
        exposure: frame.imaging.settings,
    })
}

#[cfg(test)]
#[path = "sequence_tracks_tests.rs"]
mod tracks_tests;
