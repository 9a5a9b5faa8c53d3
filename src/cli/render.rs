//! `camsim render SCENE`: render a scene through its camera to `radiance.exr`,
//! `irradiance.exr`, `image.png` and `camera.json` (and its ground truth), through the frame
//! pipeline ([`camsim::frame::sequence::render_sequence`]). This file parses, shows progress
//! and prints.

use super::progress::{PIXELS_TEMPLATE, TerminalBar};
use camsim::error::{Error, Result};
use camsim::frame::sequence::{ProgressUnit, SequenceOptions, SequenceReport, render_sequence};
use camsim::progress::Progress;
use camsim::scene::Scene;
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `camsim render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Output folder (created if needed; default: ./render-<scene name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Samples per pixel (overrides [render] spp).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_048_576))]
    pub spp: Option<u32>,
    /// Maximum path segments (overrides [render] max_depth).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub max_depth: Option<u32>,
    /// Number of frames (overrides [render] frames): a sequence goes to `OUT/frame_NNNNNN/`.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub frames: Option<u32>,
    /// Random seed (overrides [render] seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Image width in pixels (with --height; keeps the horizontal field of view).
    #[arg(long, requires = "height", value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub width: Option<u32>,
    /// Image height in pixels (with --width).
    #[arg(long, requires = "width", value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub height: Option<u32>,
    /// Worker threads (default: all cores). Output is identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Skip the ground truth (truth.exr, flows, depth and instance PNGs, labels.json,
    /// annotations.json): colour only.
    #[arg(long)]
    pub no_truth: bool,
}

/// Runs `camsim render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    let mut scene = camsim::scene::load(&args.scene)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(v) = args.spp {
        scene.render.spp = v;
    }
    if let Some(v) = args.max_depth {
        scene.render.max_depth = v;
    }
    if let Some(v) = args.seed {
        scene.render.seed = v;
    }
    if let Some(v) = args.frames {
        scene.render.frames = v;
    }
    apply_resolution(&mut scene, args.width, args.height)?;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args
            .scene
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into());
        PathBuf::from(format!("render-{stem}"))
    });
    let report = super::thread_pool(args.threads)?.install(|| render_to(&scene, &out, !args.quiet, !args.no_truth))?;
    let (n, t, iso) = exposure_of(&report);
    let files: Vec<String> = report.files.iter().map(|f| f.display().to_string()).collect();
    println!(
        "wrote {} ({}x{}, {} spp, f/{n:.1} {} ISO {iso:.0}, {:.2} s, {:.2} Msamples/s)",
        files.join(", "),
        scene.camera.width,
        scene.camera.height,
        scene.render.spp,
        shutter_label(t),
        report.render_s,
        report.msamples_per_s()
    );
    Ok(())
}

/// Applies `--width W --height H` (both or neither; clap enforces that) to the scene's
/// camera, keeping the horizontal field of view; a usage error above
/// [`camsim::camera::MAX_PIXELS`].
pub fn apply_resolution(scene: &mut Scene, width: Option<u32>, height: Option<u32>) -> Result<()> {
    if let (Some(w), Some(h)) = (width, height) {
        if w as u64 * h as u64 > camsim::camera::MAX_PIXELS {
            return Err(Error::Usage(format!(
                "--width {w} --height {h}: exceeds the limit of {} pixels",
                camsim::camera::MAX_PIXELS
            )));
        }
        scene.camera = scene.camera.with_resolution(w, h);
    }
    Ok(())
}

/// A shutter time as photographers write it: `1/125 s` up to 1/3 s, `0.8 s` above.
pub fn shutter_label(t: f64) -> String {
    if t < 0.3 {
        format!("1/{:.0} s", 1.0 / t)
    } else {
        format!("{t:.1} s")
    }
}

/// The exposure of the last frame of `report`: (f-number, shutter s, ISO).
pub fn exposure_of(report: &SequenceReport) -> (f64, f64, f64) {
    report
        .exposure
        .map_or((0.0, 0.0, 0.0), |s| (s.f_number, s.shutter_s, s.iso))
}

/// Renders `scene` through its camera into the folder `out` (one frame into `out` itself, a
/// sequence into `out/frame_NNNNNN/`), with the ground truth of every frame when `truth` is
/// set, and a progress bar of its pixels when `progress` is set. The report's files list a
/// sequence's frame folders as `out/frame_*/`.
pub fn render_to(scene: &Scene, out: &Path, progress: bool, truth: bool) -> Result<SequenceReport> {
    let bar = TerminalBar::new(!progress, PIXELS_TEMPLATE);
    let cam = &scene.camera;
    let name = scene
        .source
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let frames = scene.render.frames;
    bar.start(
        cam.width as u64 * cam.height as u64 * frames as u64,
        &format!("rendering {name}"),
    );
    let options = SequenceOptions {
        truth,
        single_frame_in_place: true,
        keep_existing: false,
        progress: ProgressUnit::Pixels,
        track_points: camsim::truth::tracks::TrackTruthOptions::default().points,
    };
    let mut report = render_sequence(scene, out, &options, &bar)?;
    bar.finish();
    if frames > 1 {
        let mut files = vec![out.join("frame_*/")];
        files.extend(report.files.into_iter().filter(|f| f.parent() == Some(out)));
        report.files = files;
    }
    Ok(report)
}
