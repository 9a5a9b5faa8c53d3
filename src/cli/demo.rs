//! `camsim demo`: renders the built-in scenes (embedded in the binary, so it runs from any
//! folder) into ./camsim-demo/ and prints a summary.

use camsim::error::{Error, Result};
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `camsim demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "camsim-demo")]
    pub out: PathBuf,
    /// Samples per pixel (default: each scene's own).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_048_576))]
    pub spp: Option<u32>,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// A file embedded in the binary: its path relative to `scenes/` and its bytes.
pub struct EmbeddedFile {
    /// Path under `scenes/`.
    pub path: &'static str,
    /// Contents.
    pub bytes: &'static [u8],
}

macro_rules! embed {
    ($($p:literal),* $(,)?) => { &[$(EmbeddedFile { path: $p, bytes: include_bytes!(concat!("../../scenes/", $p)) }),*] };
}

/// Every scene file and asset the demo needs.
pub const FILES: &[EmbeddedFile] = embed!(
    "cornell.toml",
    "spheres.toml",
    "crate.toml",
    "robot.toml",
    "dof.toml",
    "motion.toml",
    "sensor.toml",
    "labelled.toml",
    "assets/crate.obj",
    "assets/crate.mtl",
    "assets/crate_albedo.png",
    "assets/robot.gltf",
);

/// The scenes the demo renders, in order.
pub const SCENES: &[&str] = &[
    "cornell.toml",
    "spheres.toml",
    "crate.toml",
    "robot.toml",
    "dof.toml",
    "motion.toml",
];

/// The ISO series of the sensor demo: (ISO, f-number, shutter s), equal `t S / N^2` within
/// 0.06 EV on the standard series.
pub const ISO_SERIES: [(f64, f64, f64); 3] = [
    (100.0, 22.0, 1.0 / 125.0),
    (1600.0, 22.0, 1.0 / 2000.0),
    (12800.0, 45.0, 1.0 / 4000.0),
];

/// Writes the embedded scene files under `dir` (`dir/scenes/...`).
pub fn unpack(dir: &Path) -> Result<PathBuf> {
    let root = dir.join("scenes");
    for f in FILES {
        let path = root.join(f.path);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        camsim::image::io::write_atomic(&path, f.bytes)?;
    }
    Ok(root)
}

/// Runs `camsim demo`.
pub fn run(args: &DemoArgs) -> Result<()> {
    let root = unpack(&args.out)?;
    println!("camsim demo: {} scenes into {}/", SCENES.len(), args.out.display());
    let mut lines = Vec::new();
    for name in SCENES {
        let mut scene = camsim::scene::load(&root.join(name))?;
        if let Some(spp) = args.spp {
            scene.render.spp = spp;
        }
        let stem = name.trim_end_matches(".toml");
        let out = args.out.join(stem);
        let report = super::render::render_to(&scene, &out, !args.quiet, false)?;
        let cam = &scene.camera;
        let (n, t, iso) = super::render::exposure_of(&report);
        lines.push(format!(
            "  {stem:<8} {:>4}x{:<4} {:>4} spp {:>6} tris  f/{n:<4.1} {:>9} ISO {iso:<4.0} {:6.2} s {:5.2} Msamples/s -> {}",
            cam.width,
            cam.height,
            scene.render.spp,
            scene.geometry.triangles.len(),
            super::render::shutter_label(t),
            report.render_s,
            report.msamples_per_s(),
            out.join("image.png").display()
        ));
        println!("{}", lines.last().expect("just pushed"));
    }
    // The sensor at three ISOs with (nearly) equal exposure t S / N^2: the noise grows as
    // the photons per pixel fall.
    let mut iso_images = Vec::new();
    for (iso, f_number, shutter_s) in ISO_SERIES {
        let mut scene = camsim::scene::load(&root.join("sensor.toml"))?;
        if let Some(spp) = args.spp {
            scene.render.spp = spp;
        }
        scene.camera.exposure.mode = camsim::camera::exposure::ExposureMode::Manual;
        scene.camera.exposure.given = camsim::camera::exposure::ExposureSettings {
            f_number,
            shutter_s,
            iso,
        };
        let out = args.out.join(format!("iso_{iso}"));
        let report = super::render::render_to(&scene, &out, !args.quiet, false)?;
        println!(
            "  iso {iso:<6} f/{f_number:<4} {:>9}  {:6.2} s -> {}",
            super::render::shutter_label(shutter_s),
            report.render_s,
            out.join("image.png").display()
        );
        iso_images.push(out.join("image.png"));
    }
    contact_sheet(&iso_images, &args.out.join("iso_series.png"))?;
    // A short labelled sequence with its ground truth, and a sheet of frame 0's truth.
    let mut scene = camsim::scene::load(&root.join("labelled.toml"))?;
    if let Some(spp) = args.spp {
        scene.render.spp = spp;
    }
    let out = args.out.join("labelled");
    let report = super::render::render_to(&scene, &out, !args.quiet, true)?;
    let truth_sheet = camsim::frame::truth_sheet::write_truth_sheet(
        &out.join("frame_000000"),
        "labelled.toml, frame 0: ground truth",
    )?;
    println!(
        "  labelled {} frames with ground truth {:6.2} s -> {}/ (annotations.json, frame_*/truth.exr, ...); sheet {}",
        scene.render.frames,
        report.render_s,
        out.display(),
        truth_sheet.display()
    );
    // The classical detectors scored on that sequence: Canny against the boundary truth,
    // Harris against the projected corners, KLT against the track truth, with overlays of
    // hits and misses (and the tracks' survival plot).
    for task in [
        &camsim::eval::edges::Edges as &dyn camsim::eval::AnyTask,
        &camsim::eval::points::Points::CORNERS,
        &camsim::eval::tracks::TracksTask,
    ] {
        let name = task.describe().name;
        let eval_out = out.join("eval").join(name);
        let options = camsim::eval::EvalOptions {
            predictions: None,
            overlays: 3,
            threads: None,
            method: None,
            model: None,
        };
        let r = camsim::eval::run(
            task,
            &out,
            &eval_out,
            &options,
            &super::progress::TerminalBar::new(args.quiet, super::progress::ITEMS_TEMPLATE),
        )?;
        r.write(&eval_out)?;
        println!(
            "  eval {:<8} {} = {:.3} ({}) -> {}/ (metrics.md, overlay_*.png{})",
            name,
            r.headline.name,
            r.headline.value,
            r.table
                .iter()
                .find(|(k, _)| k.contains("3 px"))
                .or(r.table.first())
                .map(|(k, v)| format!("{k}: {v}"))
                .unwrap_or_default(),
            eval_out.display(),
            if r.files.iter().any(|f| f == "survival.png") {
                ", survival.png"
            } else {
                ""
            }
        );
    }
    // The EMVA 1288 measurement of the worked-example sensor, with its plots.
    println!("  emva: EMVA 1288 measurement of the emva_example sensor");
    super::emva::run(&super::emva::EmvaArgs {
        sensor: "emva_example".into(),
        iso: None,
        out: Some(args.out.join("emva")),
    })?;
    let sheet = args.out.join("overview.png");
    contact_sheet(
        &SCENES
            .iter()
            .map(|n| args.out.join(n.trim_end_matches(".toml")).join("image.png"))
            .collect::<Vec<_>>(),
        &sheet,
    )?;
    println!(
        "done: in {}/ each scene has image.png (exposed by its camera), radiance.exr (nits), irradiance.exr (lux) and camera.json; all images side by side: {} (the sensor at three ISOs: iso_series.png; EMVA 1288 plots in emva/; a labelled sequence with its ground truth in labelled/, its edge, corner and tracking evaluations in labelled/eval/)",
        args.out.display(),
        sheet.display()
    );
    Ok(())
}

/// Places the PNG images side by side, each scaled to a common height, in one PNG.
pub fn contact_sheet(images: &[PathBuf], out: &Path) -> Result<()> {
    const HEIGHT: u32 = 270;
    let mut tiles = Vec::new();
    for p in images {
        let img = image::open(p)
            .map_err(|e| Error::Format {
                path: p.clone(),
                message: e.to_string(),
            })?
            .to_rgb8();
        let w = (img.width() as u64 * HEIGHT as u64 / img.height().max(1) as u64).max(1) as u32;
        tiles.push(image::imageops::resize(
            &img,
            w,
            HEIGHT,
            image::imageops::FilterType::Triangle,
        ));
    }
    let width: u32 = tiles.iter().map(|t| t.width()).sum::<u32>() + 4 * tiles.len().saturating_sub(1) as u32;
    let mut sheet = image::RgbImage::from_pixel(width.max(1), HEIGHT, image::Rgb([255, 255, 255]));
    let mut x = 0;
    for t in &tiles {
        image::imageops::replace(&mut sheet, t, x as i64, 0);
        x += t.width() + 4;
    }
    camsim::image::io::write_png_rgb8(out, sheet.width(), sheet.height(), sheet.as_raw())
}
