//! `camsim generate`'s work: render this shard's sequences of a dataset into `DIR`, resumably.
//!
//! Per sequence `i` (in `DIR/sequence_NNNNNN/`): `scene.toml` (the generated scene), its
//! frames through the frame pipeline ([`render_sequence`]: a frame folder that exists is
//! complete and kept), with `annotations.json`, then `manifest.json` and last the `DONE`
//! marker. A run that finds every sequence of the dataset done writes the top-level
//! `DIR/manifest.json`. Only a sequence's COCO records are kept while it renders, nothing from
//! one sequence to the next, so memory stays constant over a long run.

use crate::dataset::generate::{sequence_dir_name, sequence_scene};
use crate::dataset::lock::{RunLock, sequence_lock_path, shard_lock_path};
use crate::dataset::manifest::{self, DATASET_COPY, DONE};
use crate::dataset::shard::Shard;
use crate::dataset::spec::DatasetSpec;
use crate::error::{Error, Result};
use crate::frame::names::frame_dir_name;
use crate::frame::sequence::{ProgressUnit, SequenceOptions, render_sequence};
use crate::progress::Progress;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
#[derive(Clone, Debug)]
pub struct GenerateOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Continue an interrupted run (skip done sequences, keep finished frames).
    pub resume: bool,
    /// The shard to render.
    pub shard: Shard,
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct GenerateReport {
    /// Sequences of this shard.
    pub shard_sequences: u32,
    /// Sequences this run finished.
    pub finished: u32,
    /// Sequences of this shard already done before the run.
    pub already_done: u32,
    /// Frames rendered by this run.
    pub frames_rendered: u64,
    /// Sequences of the whole dataset done after the run.
    pub dataset_done: u32,
    /// The top-level manifest, when every sequence is done.
    pub manifest: Option<PathBuf>,
    /// Non-fatal findings (objects that did not fit), for the caller to show.
    pub warnings: Vec<String>,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// Whether sequence folder `dir` is done (has its `DONE` marker).
pub fn is_done(dir: &Path) -> bool {
    dir.join(DONE).is_file()
}

/// Renders the sequences of `opts.shard` of `spec` into `opts.out`. `progress` is told the
/// frames still to render ([`Progress::start`], labelled `generating` or `generating shard
/// I/N`), then each frame written.
pub fn generate(spec: &DatasetSpec, opts: &GenerateOptions, progress: &dyn Progress) -> Result<GenerateReport> {
    let start = Instant::now();
    let out = &opts.out;
    if out.exists() && !out.is_dir() {
        return Err(Error::Usage(format!(
            "--out {}: exists and is not a folder",
            out.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let what = if opts.shard.count == 1 {
        "the dataset".to_string()
    } else {
        format!("{} of the dataset", opts.shard.label())
    };
    let _shard_lock = RunLock::acquire(&shard_lock_path(out, opts.shard.index, opts.shard.count), &what)?;
    let mine: Vec<u32> = opts.shard.sequences(spec.sequences).collect();
    let started: Vec<String> = mine
        .iter()
        .map(|&i| sequence_dir_name(i))
        .filter(|n| out.join(n).exists())
        .collect();
    if !opts.resume && !started.is_empty() {
        return Err(Error::Usage(format!(
            "{} already holds {} sequence folder(s) of this {} ({}{}): pass --resume to continue that \
             run (done sequences are kept, unfinished ones completed), or choose another --out",
            out.display(),
            started.len(),
            if opts.shard.count == 1 {
                "dataset".to_string()
            } else {
                opts.shard.label()
            },
            started[0],
            if started.len() > 1 { ", ..." } else { "" }
        )));
    }
    check_or_write_copy(spec, out)?;

    // Frames still to render, for the progress bar.
    let m = spec.frames_per_sequence;
    let mut todo = 0u64;
    let mut report = GenerateReport {
        shard_sequences: mine.len() as u32,
        ..Default::default()
    };
    for &i in &mine {
        let dir = out.join(sequence_dir_name(i));
        if is_done(&dir) {
            report.already_done += 1;
        } else {
            todo += (0..m).filter(|&k| !dir.join(frame_dir_name(k)).is_dir()).count() as u64;
        }
    }
    let label = if opts.shard.count == 1 {
        "generating".to_string()
    } else {
        format!("generating {}", opts.shard.label())
    };
    progress.start(todo, &label);

    for &i in &mine {
        let name = sequence_dir_name(i);
        let dir = out.join(&name);
        let _lock = RunLock::acquire(&sequence_lock_path(out, &name), &name)?;
        if is_done(&dir) {
            // A done sequence is never rewritten, but a temporary that a crashed or
            // concurrent run left inside it is not part of it: remove it.
            if opts.resume {
                remove_temporaries(&dir)?;
            }
            continue;
        }
        let (frames, warnings) = sequence(spec, i, &dir, progress)?;
        report.warnings.extend(warnings);
        report.frames_rendered += frames;
        report.finished += 1;
    }
    progress.finish();

    report.dataset_done = (0..spec.sequences)
        .filter(|&i| is_done(&out.join(sequence_dir_name(i))))
        .count() as u32;
    if report.dataset_done == spec.sequences {
        report.manifest = Some(manifest::write_dataset_manifest(out, spec.sequences, m)?);
    }
    report.seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

/// `DIR/dataset.toml`: written once (atomically), and otherwise checked to be the same file.
fn check_or_write_copy(spec: &DatasetSpec, out: &Path) -> Result<()> {
    let copy = out.join(DATASET_COPY);
    // Read as a user's file: a pipe or a device in its place is refused, not read.
    match crate::input::read_bytes_optional(&copy, "dataset file copy", crate::input::TEXT_MAX_BYTES)? {
        Some(bytes) if bytes == spec.text.as_bytes() => Ok(()),
        Some(_) => Err(Error::Usage(format!(
            "{} differs from {}: the folder holds another dataset (or the dataset file was edited since); \
             use another --out, or generate with the file it was made from",
            copy.display(),
            spec.source.display()
        ))),
        None => crate::image::io::write_atomic(&copy, spec.text.as_bytes()),
    }
}

/// Renders (the rest of) sequence `i` into `dir` and finishes it; returns the frames rendered
/// and the generator's warnings.
fn sequence(spec: &DatasetSpec, i: u32, dir: &Path, progress: &dyn Progress) -> Result<(u64, Vec<String>)> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    remove_temporaries(dir)?;
    let generated = sequence_scene(spec, i);
    let scene_path = dir.join("scene.toml");
    let text = generated.toml();
    let scene = crate::scene::load_desc(&generated.desc, &scene_path, dir).map_err(|e| Error::Dataset {
        path: dir.to_path_buf(),
        message: format!(
            "sequence {i}: the generated scene is invalid (a bug in camsim's generator; please report it with \
             the dataset file): {e}"
        ),
    })?;
    match crate::input::read_bytes_optional(&scene_path, "generated scene file", crate::input::TEXT_MAX_BYTES)? {
        Some(old) if old == text.as_bytes() => {}
        Some(_) => {
            return Err(Error::Usage(format!(
                "{}: differs from the scene this camsim generates for sequence {i} (made by another camsim \
                 version?); remove the folder {} to render the sequence again",
                scene_path.display(),
                dir.display()
            )));
        }
        None => crate::image::io::write_atomic(&scene_path, text.as_bytes())?,
    }
    let options = SequenceOptions {
        truth: true,
        single_frame_in_place: false,
        keep_existing: true,
        progress: ProgressUnit::Frames,
        track_points: crate::truth::tracks::TrackTruthOptions::default().points,
    };
    let rendered = render_sequence(&scene, dir, &options, progress)?.frames_rendered;
    manifest::finish_sequence(dir, i, spec.frames_per_sequence)?;
    Ok((rendered as u64, generated.warnings))
}

/// Removes what an interrupted (or concurrent) run leaves in a sequence folder: partial frame
/// folders (`.frame_NNNNNN.partial`) and temporary files of atomic writes (`.NAME.tmp-*`),
/// every entry whose name starts with `.`, in the folder and in its frame folders (a
/// temporary can be caught inside a frame folder when it is renamed into place). No manifest
/// lists such a name. The caller holds the sequence's lock.
pub fn remove_temporaries(dir: &Path) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if !entry.file_name().to_string_lossy().starts_with('.') {
            if is_dir {
                remove_temporaries(&path)?;
            }
            continue;
        }
        let r = if is_dir {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        r.map_err(|e| Error::io(&path, e))?;
    }
    Ok(())
}
