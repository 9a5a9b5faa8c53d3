//! `camsim export-mitsuba SCENE --out DIR`: write the scene as a Mitsuba 3 scene
//! (`DIR/scene.xml`, meshes, textures, `export.json`) that renders camsim's `radiance.exr`.

use camsim::error::Result;
use camsim::export::{ExportOptions, export_mitsuba};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `camsim export-mitsuba`.
#[derive(Debug, Args)]
pub struct ExportMitsubaArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Output folder (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// Samples per pixel written as the scene's `spp` default (default: [render] spp).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_048_576))]
    pub spp: Option<u32>,
    /// Maximum path segments written as `max_depth` (default: [render] max_depth).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub max_depth: Option<u32>,
    /// Image width in pixels (with --height; keeps the horizontal field of view).
    #[arg(long, requires = "height", value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub width: Option<u32>,
    /// Image height in pixels (with --width).
    #[arg(long, requires = "width", value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub height: Option<u32>,
    /// The frame exported (moving objects and the camera are placed at its time).
    #[arg(long, default_value_t = 0)]
    pub frame: u32,
}

/// Runs `camsim export-mitsuba`.
pub fn run(args: &ExportMitsubaArgs) -> Result<()> {
    let mut scene = camsim::scene::load(&args.scene)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    super::render::apply_resolution(&mut scene, args.width, args.height)?;
    let options = ExportOptions {
        spp: args.spp,
        max_depth: args.max_depth,
        frame: args.frame,
        ..ExportOptions::default()
    };
    let report = export_mitsuba(&scene, &args.out, &options)?;
    println!(
        "wrote {} files to {} ({} shapes): {}",
        report.files.len(),
        args.out.display(),
        report.shapes.len(),
        args.out.join("scene.xml").display()
    );
    for f in &report.files {
        println!("  {}", f.display());
    }
    for b in &report.baked {
        println!("baked: {b}");
    }
    for n in &report.not_exported {
        println!("not exported: {n}");
    }
    Ok(())
}
