//! `camsim meter SCENE`: what the camera's light meter sees and what each exposure mode would
//! choose. The frame pipeline's pre-render ([`camsim::frame::meter::pre_render`], the one a
//! frame meters when the exposure chooses a thin lens's f-number) is metered with every pattern
//! ([`camsim::camera::metering`]), then the scene's exposure program is run
//! ([`camsim::camera::program::ExposureProgram::choose`], which calls
//! [`camsim::camera::exposure::choose_exposure`]) in every mode, with auto ISO off and on.
//! This file only orchestrates and prints.

use super::render::shutter_label;
use camsim::accel::Bvh;
use camsim::camera::exposure::{AutoIso, ExposureChoice, ExposureMode};
use camsim::camera::metering::{MeteringPattern, image_center};
use camsim::camera::program::ExposureProgram;
use camsim::error::{Error, Result};
use camsim::frame::meter::{DEFAULT_SCALE, DEFAULT_SPP, PreRender, pre_render};
use camsim::scene::Scene;
use clap::Args;
use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;

/// The highest ISO of auto ISO when the scene does not turn it on: the scene loader's default
/// for `auto_iso_max`.
pub const DEFAULT_AUTO_ISO_MAX: f64 = 6400.0;

/// The exposure modes in the order they are printed.
const MODES: [ExposureMode; 4] = [
    ExposureMode::Manual,
    ExposureMode::AperturePriority,
    ExposureMode::ShutterPriority,
    ExposureMode::Program,
];

/// Arguments of `camsim meter`.
#[derive(Debug, Args)]
pub struct MeterArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Samples per pixel of the pre-render.
    #[arg(long, default_value_t = DEFAULT_SPP, value_parser = clap::value_parser!(u32).range(1..=1_048_576))]
    pub spp: u32,
    /// Pre-render resolution as a fraction of the scene's, in (0, 1] (each side at least 16 px).
    #[arg(long, default_value_t = DEFAULT_SCALE, allow_negative_numbers = true)]
    pub scale: f64,
}

/// Runs `camsim meter`: loads the scene, pre-renders frame 0 and prints [`report`].
pub fn run(args: &MeterArgs) -> Result<()> {
    if !(args.scale > 0.0 && args.scale <= 1.0) {
        return Err(Error::Usage(format!(
            "--scale {}: expected a fraction of the scene's resolution in (0, 1]",
            args.scale
        )));
    }
    let scene = camsim::scene::load(&args.scene)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let bvh = Bvh::build(&scene.geometry);
    let start = Instant::now();
    let pre = pre_render(&scene, &bvh, 0, args.spp, args.scale);
    print!("{}", report(&scene, &pre, start.elapsed().as_secs_f64()));
    Ok(())
}

/// An f-number as photographers write it: `f/2.8`, `f/8`, `f/11` (one decimal below 10, none
/// from 10 on, no trailing `.0`).
pub fn f_number_label(n: f64) -> String {
    if n >= 9.95 {
        format!("f/{n:.0}")
    } else {
        let s = format!("{n:.1}");
        format!("f/{}", s.strip_suffix(".0").unwrap_or(&s))
    }
}

/// A luminance with four significant digits (at least none after the point, at most six):
/// `8594`, `100.0`, `0.1621`.
pub fn luminance_label(l: f64) -> String {
    if !(l > 0.0 && l.is_finite()) {
        return format!("{l}");
    }
    // The decimal exponent after rounding to four digits (999.99 is 1.000e3).
    let sci = format!("{l:.3e}");
    let exponent: i32 = sci.rsplit_once('e').and_then(|(_, e)| e.parse().ok()).unwrap_or(0);
    let decimals = (3 - exponent).clamp(0, 6) as usize;
    format!("{l:.decimals$}")
}

/// The three patterns a camera offers, for a `width` x `height` image: average, the scene's
/// centre weighting (else the default) and the scene's spot (else the default spot at the
/// image centre).
pub fn patterns(scene_pattern: MeteringPattern, width: u32, height: u32) -> [MeteringPattern; 3] {
    let default = |name| MeteringPattern::from_name(name, width as usize, height as usize).expect("a pattern name");
    let center = match scene_pattern {
        p @ MeteringPattern::CenterWeighted { .. } => p,
        _ => default("center_weighted"),
    };
    let spot = match scene_pattern {
        p @ MeteringPattern::Spot { .. } => p,
        _ => default("spot"),
    };
    [MeteringPattern::Average, center, spot]
}

/// The auto ISO the "auto ISO on" rows use: the scene's, else from its given ISO up to
/// [`DEFAULT_AUTO_ISO_MAX`] with the `1 / f_eq` slowest-shutter rule (the loader's defaults).
pub fn auto_iso_for(program: &ExposureProgram) -> AutoIso {
    program.auto_iso.unwrap_or(AutoIso {
        min_iso: program.given.iso,
        max_iso: DEFAULT_AUTO_ISO_MAX.max(program.given.iso),
        slowest_shutter_s: None,
    })
}

/// What `program` with `mode` and `auto_iso` chooses for the pre-render.
fn choose(scene: &Scene, pre: &PreRender, program: ExposureProgram) -> ExposureChoice {
    pre.choose(&program, &scene.camera)
}

/// The printed report: the metered luminance per pattern, then one row per exposure mode with
/// auto ISO off and on, for the scene's metering pattern. `*` marks the scene's choices.
/// `render_s` is the pre-render's wall time, seconds.
pub fn report(scene: &Scene, pre: &PreRender, render_s: f64) -> String {
    let cam = &scene.camera;
    let program = cam.exposure;
    let mut s = String::new();
    let _ = writeln!(s, "scene: {}", scene.source.display());
    let _ = writeln!(
        s,
        "camera: {}x{} px, {:.1} mm ({:.1} mm equivalent), {}, exposure mode {}, auto ISO {}",
        cam.width,
        cam.height,
        cam.lens.focal_length_mm,
        cam.lens.focal_length_35mm_equiv(),
        if cam.thin_lens.is_some() {
            "thin lens"
        } else {
            "pinhole"
        },
        program.mode.name(),
        if program.auto_iso.is_some() { "on" } else { "off" },
    );
    let _ = writeln!(
        s,
        "pre-render: {}x{} px pinhole, {} spp, max depth {}, {:.2} s",
        pre.film.width, pre.film.height, pre.spp, scene.render.max_depth, render_s
    );
    let _ = writeln!(s);
    let _ = writeln!(s, "metered luminance (cd/m²):");
    for p in patterns(program.metering, cam.width, cam.height) {
        let l = choose(scene, pre, ExposureProgram { metering: p, ..program }).metered_luminance_nits;
        let mark = if p == program.metering { '*' } else { ' ' };
        let detail = match p {
            MeteringPattern::Average => "every pixel alike".to_string(),
            MeteringPattern::CenterWeighted { sigma_frac } => {
                format!("Gaussian, sigma {:.1} % of the diagonal", sigma_frac * 100.0)
            }
            MeteringPattern::Spot { center, diameter_frac } => {
                let at = if center == image_center(cam.width as usize, cam.height as usize) {
                    " (image centre)"
                } else {
                    ""
                };
                format!(
                    "at ({:.1}, {:.1}) px{at}, diameter {:.1} % of the diagonal",
                    center.0,
                    center.1,
                    diameter_frac * 100.0
                )
            }
        };
        let _ = writeln!(s, "{mark} {:<16} {:>12}   {detail}", p.name(), luminance_label(l));
    }
    let _ = writeln!(s);
    let g = program.given;
    let auto = auto_iso_for(&program);
    let slowest = auto
        .slowest_shutter_s
        .map_or_else(|| "1/f_eq".to_string(), shutter_label);
    let target = choose(scene, pre, program);
    let _ = writeln!(
        s,
        "exposure with {} metering: the meter asks for EV100 {:.2} (compensation {:+.1} EV)",
        program.metering.name(),
        target.ev100,
        program.compensation_ev
    );
    let _ = writeln!(
        s,
        "given: {} {} ISO {:.0}; auto ISO {:.0} to {:.0}, slowest shutter {slowest}",
        f_number_label(g.f_number),
        shutter_label(g.shutter_s),
        g.iso,
        auto.min_iso,
        auto.max_iso
    );
    let _ = writeln!(
        s,
        "  {:<18} {:<9} {:<9} {:<10} {:>7} {:>7} {:>9}",
        "mode", "auto ISO", "f-number", "shutter", "ISO", "EV100", "error EV"
    );
    for mode in MODES {
        for auto_iso in [None, Some(auto)] {
            let c = choose(
                scene,
                pre,
                ExposureProgram {
                    mode,
                    auto_iso,
                    ..program
                },
            );
            let e = c.settings;
            let mark = if mode == program.mode && auto_iso.is_some() == program.auto_iso.is_some() {
                '*'
            } else {
                ' '
            };
            let _ = writeln!(
                s,
                "{mark} {:<18} {:<9} {:<9} {:<10} {:>7.0} {:>7.2} {:>+9.2}",
                mode.name(),
                if auto_iso.is_some() { "on" } else { "off" },
                f_number_label(e.f_number),
                shutter_label(e.shutter_s),
                e.iso,
                e.ev100(),
                c.exposure_error_ev
            );
        }
    }
    let _ = writeln!(
        s,
        "(* the scene's setting; error: chosen exposure over the metered target)"
    );
    s
}
