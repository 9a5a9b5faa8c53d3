//! `camsim render SCENE`: render a scene through its camera to `radiance.exr`,
//! `irradiance.exr`, `image.png` and `camera.json`.

use crate::accel::Bvh;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::image::{Image, display, io};
use crate::scene::Scene;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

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

/// What a render produced.
#[derive(Clone, Debug)]
pub struct RenderReport {
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Wall time of rendering the frames (path tracing, metering, sensor), seconds: not the
    /// loading, the BVH build, the truth pass or the file writes (as Mitsuba times `mi.render`).
    pub render_s: f64,
    /// Camera samples traced.
    pub samples: u64,
    /// The exposure the camera chose: (f-number, shutter s, ISO).
    pub exposure: (f64, f64, f64),
}

impl RenderReport {
    /// Throughput, millions of camera samples per second.
    pub fn msamples_per_s(&self) -> f64 {
        self.samples as f64 / self.render_s.max(1e-9) / 1e6
    }
}

/// Runs `camsim render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    let mut scene = crate::scene::load(&args.scene)?;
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Error::Runtime(format!("cannot start worker threads: {e}")))?;
    let report = pool.install(|| render_to(&scene, &out, !args.quiet, !args.no_truth))?;
    let (n, t, iso) = report.exposure;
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
/// [`crate::camera::MAX_PIXELS`].
pub fn apply_resolution(scene: &mut Scene, width: Option<u32>, height: Option<u32>) -> Result<()> {
    if let (Some(w), Some(h)) = (width, height) {
        if w as u64 * h as u64 > crate::camera::MAX_PIXELS {
            return Err(Error::Usage(format!(
                "--width {w} --height {h}: exceeds the limit of {} pixels",
                crate::camera::MAX_PIXELS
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

/// Renders `scene` through its camera into the folder `out`, with the ground truth of every
/// frame when `truth` is set (see [`crate::dataset::bundle`]).
pub fn render_to(scene: &Scene, out: &Path, progress: bool, truth: bool) -> Result<RenderReport> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let bvh = Bvh::build(&scene.geometry);
    let cam = &scene.camera;
    let pixels = cam.width as u64 * cam.height as u64;
    let bar = if progress {
        ProgressBar::new(pixels)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:32}] {percent:>3}% {elapsed_precise} eta {eta}")
            .expect("static template")
            .progress_chars("=> "),
    );
    let name = scene
        .source
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    bar.set_prefix(format!("rendering {name}"));
    let frames = scene.render.frames;
    bar.set_length(pixels * frames as u64);
    // What the truth of every frame shares: the moving instances' BVHs and the meshes' features.
    let truth_context = truth.then(|| {
        (
            crate::integrator::world::World::new(scene, &bvh),
            crate::truth::labels::SceneFeatures::new(scene),
        )
    });
    // Only the rendering is timed (as Mitsuba's `mi.render`), not the truth pass or the writes.
    let mut render_s = 0.0;
    let mut files = Vec::new();
    let mut exposure = (0.0, 0.0, 0.0);
    for k in 0..frames {
        let start = Instant::now();
        let frame = crate::frame::render_frame_at(scene, &bvh, k, &|n| bar.inc(n));
        render_s += start.elapsed().as_secs_f64();
        // One frame: files in `out`; a sequence: `out/frame_NNNNNN/`.
        let dir = if frames == 1 {
            out.to_path_buf()
        } else {
            out.join(format!("frame_{k:06}"))
        };
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        files.extend(write_frame(&frame, &scene.sensor, &dir, scene.render.frame_time_s(k))?);
        if let Some((world, features)) = &truth_context {
            let labels = crate::dataset::bundle::FrameTruth::render(scene, world, features, &frame.camera, k);
            files.extend(labels.write(scene, &dir)?);
        }
        let s = frame.imaging.settings;
        exposure = (s.f_number, s.shutter_s, s.iso);
    }
    bar.finish_and_clear();
    if truth {
        files.push(crate::dataset::bundle::write_annotations(scene, out, frames)?);
    }
    if frames > 1 {
        let mut seq = vec![out.join("frame_*/")];
        seq.extend(files.into_iter().filter(|f| f.parent() == Some(out)));
        files = seq;
    }
    Ok(RenderReport {
        files,
        render_s,
        samples: pixels * scene.render.spp as u64 * frames as u64,
        exposure,
    })
}

/// Writes the frame: `radiance.exr` (R, G, B in nits and their `variance.*`),
/// `irradiance.exr` (sensor-plane lux), `image.png` (exposure mapped linearly to white at the
/// ISO 12232 saturation exposure, then sRGB; provisional until the sensor model) and
/// `camera.json`.
pub fn write_frame(
    frame: &Frame,
    sensor: &crate::sensor::SensorConfig,
    out: &Path,
    frame_time_s: f64,
) -> Result<Vec<PathBuf>> {
    let film = &frame.film;
    let mut img = Image::new(film.width, film.height);
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        img.push_channel(*name, film.radiance.iter().map(|p| p[c]).collect());
        img.push_channel(format!("variance.{name}"), film.variance.iter().map(|p| p[c]).collect());
    }
    let radiance = out.join("radiance.exr");
    io::write_exr(&radiance, &img)?;
    let mut irr = Image::new(film.width, film.height);
    for (c, name) in ["R", "G", "B"].iter().enumerate() {
        irr.push_channel(*name, frame.irradiance.iter().map(|p| p[c]).collect());
    }
    let irradiance = out.join("irradiance.exr");
    io::write_exr(&irradiance, &irr)?;
    let png = out.join("image.png");
    let mut files = vec![radiance, irradiance];
    match &frame.raw {
        None => {
            let exposure = frame.imaging.exposure(&frame.irradiance);
            let scale = 1.0 / frame.imaging.saturation_exposure_lux_s() as f32;
            io::write_png_rgb8(&png, film.width, film.height, &display::to_srgb8(&exposure, scale))?;
        }
        Some(raw) => {
            io::write_png_rgb8(
                &png,
                film.width,
                film.height,
                &crate::sensor::pipeline::develop(sensor, raw),
            )?;
            let raw_png = out.join("raw.png");
            io::write_png_gray16(&raw_png, film.width, film.height, &raw.dn)?;
            let mut expected = Image::new(film.width, film.height);
            expected.push_channel("Y", raw.expected_dn.clone());
            let expected_exr = out.join("expected.exr");
            io::write_exr(&expected_exr, &expected)?;
            files.push(raw_png);
            files.push(expected_exr);
        }
    }
    let json = out.join("camera.json");
    let mut record = crate::camera::metadata::camera_json(&frame.camera, &frame.choice, &frame.imaging, frame_time_s);
    record["sensor"] = sensor_json(sensor, frame);
    if frame.raw.is_some() {
        // Where this sensor clips at this ISO (78 / ISO only at or above its base ISO).
        record["exposure"]["saturation_exposure_lux_s"] =
            serde_json::json!(crate::sensor::pipeline::saturation_exposure_lux_s(
                sensor,
                frame.camera.pixel_pitch_um() as f64,
                frame.imaging.settings.iso
            ));
    }
    let text = serde_json::to_string_pretty(&record).map_err(|e| Error::Runtime(format!("camera.json: {e}")))?;
    io::write_atomic(&json, text.as_bytes())?;
    files.push(png);
    files.push(json);
    Ok(files)
}

/// The sensor block of `camera.json`: every parameter on the camera's pixels, and the
/// derived system gain, saturation, SNR_max and dynamic range at the ISO in use.
fn sensor_json(sensor: &crate::sensor::SensorConfig, frame: &Frame) -> serde_json::Value {
    let iso = frame.imaging.settings.iso;
    let p = crate::sensor::pipeline::params_for_pixel(sensor, frame.camera.pixel_pitch_um() as f64);
    serde_json::json!({
        "preset": sensor.name,
        "ideal": sensor.is_ideal(),
        "cfa": sensor.cfa.map(|c| c.name()),
        "pixel_pitch_um": p.pixel_pitch_um,
        "quantum_efficiency": p.quantum_efficiency,
        "full_well_e": p.full_well_e,
        "read_noise_e": p.read_noise_e,
        "dark_current_e_per_s": p.dark_current_e_per_s,
        "temperature_c": p.temperature_c,
        "dsnu_e": p.dsnu_e,
        "prnu": p.prnu,
        "conversion_gain_dn_per_e": p.conversion_gain_dn_per_e,
        "base_iso": p.base_iso,
        "analog_gain": p.analog_gain(iso),
        "system_gain_dn_per_e": p.system_gain(iso),
        "saturation_e": p.saturation_e(iso),
        "saturation_dn": p.saturation_dn(iso),
        "snr_max": p.snr_max(iso),
        "dynamic_range_db": p.dynamic_range_db(iso),
        "black_level_dn": p.black_level_dn,
        "bits": p.bits,
        "hot_pixel_rate": p.hot_pixel_rate,
        "dead_pixel_rate": p.dead_pixel_rate,
        "stuck_pixel_rate": p.stuck_pixel_rate,
    })
}
