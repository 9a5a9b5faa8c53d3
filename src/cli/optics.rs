//! `camsim optics`: a thin-lens calculator (field of view, depth of field, circle of confusion,
//! diffraction) for a focal length, f-number, focus distance and sensor format. The math lives
//! in [`camsim::camera::optics`].

use camsim::camera::lens::{SENSOR_FORMATS, sensor_format};
use camsim::camera::optics;
use camsim::error::{Error, Result};
use clap::Args;
use std::fmt::Write;

/// The wavelength the Airy disk is reported at, nanometres (the photopic middle of the visible).
pub const AIRY_WAVELENGTH_NM: f64 = 550.0;

/// The image width assumed for pixel figures when neither --pixel-pitch-um nor --width-px is
/// given, pixels.
pub const DEFAULT_WIDTH_PX: u32 = 6000;

/// Arguments of `camsim optics`.
#[derive(Debug, Args)]
pub struct OpticsArgs {
    /// Focal length, millimetres.
    #[arg(long, allow_negative_numbers = true)]
    pub focal_length: f64,
    /// f-number N (focal length / aperture diameter).
    #[arg(long, allow_negative_numbers = true)]
    pub f_number: f64,
    /// Focus distance from the lens, metres ("inf" for infinity).
    #[arg(long, allow_negative_numbers = true)]
    pub focus: f64,
    /// Sensor format: full-frame, aps-c, micro-four-thirds, one-inch, one-over-2-3-inch, phone
    /// (hyphens or underscores), or WIDTHxHEIGHT in millimetres (e.g. 36x24).
    #[arg(long, default_value = "full_frame")]
    pub sensor: String,
    /// Acceptable circle of confusion, millimetres (default: sensor diagonal / 1442, rounded to
    /// 0.1 um: 0.030 mm for full frame).
    #[arg(long, allow_negative_numbers = true)]
    pub coc: Option<f64>,
    /// Distance of a point to report the circle of confusion for, metres ("inf" allowed).
    #[arg(long, allow_negative_numbers = true)]
    pub distance: Option<f64>,
    /// Pixel pitch, micrometres (for the pixel figures).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "width_px")]
    pub pixel_pitch_um: Option<f64>,
    /// Image width in pixels: the pitch is the sensor width / this (default 6000).
    #[arg(long, allow_negative_numbers = true)]
    pub width_px: Option<i64>,
}

/// Runs `camsim optics`: validates the flags and prints [`report`].
pub fn run(args: &OpticsArgs) -> Result<()> {
    print!("{}", report(args)?);
    Ok(())
}

/// A positive, finite flag value, or the usage error naming `flag`.
fn positive(flag: &str, v: f64, unit: &str) -> Result<f64> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(Error::Usage(format!(
            "{flag} {v}: expected a positive, finite number ({unit})"
        )))
    }
}

/// The sensor `(name, width_mm, height_mm)` for a --sensor value: a preset name (hyphens and
/// underscores alike, any case) or `WxH` in millimetres.
pub fn parse_sensor(s: &str) -> Result<(String, f64, f64)> {
    let key = s.trim().to_ascii_lowercase().replace('-', "_");
    if let Some(f) = sensor_format(&key) {
        return Ok((f.name.to_string(), f64::from(f.width_mm), f64::from(f.height_mm)));
    }
    if let Some((w, h)) = key.split_once('x')
        && let (Ok(w), Ok(h)) = (w.trim().parse::<f64>(), h.trim().parse::<f64>())
    {
        if w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite() {
            return Ok((format!("{w}x{h} mm"), w, h));
        }
        return Err(Error::Usage(format!(
            "--sensor {s}: expected a positive width and height in millimetres (e.g. 36x24)"
        )));
    }
    let names: Vec<String> = SENSOR_FORMATS.iter().map(|f| f.name.replace('_', "-")).collect();
    Err(Error::Usage(format!(
        "--sensor {s}: unknown sensor format; expected one of {} or WIDTHxHEIGHT in millimetres",
        names.join(", ")
    )))
}

/// Formats a distance in metres, "infinity" for an infinite one.
fn metres(v: f64) -> String {
    if v.is_infinite() {
        "infinity".into()
    } else {
        format!("{v:.3} m")
    }
}

/// Validates the flags and builds the printed report (one `label: value` line per figure).
pub fn report(args: &OpticsArgs) -> Result<String> {
    let f = positive("--focal-length", args.focal_length, "millimetres")?;
    let n = positive("--f-number", args.f_number, "the f-number, e.g. 8")?;
    let focus = args.focus;
    if focus.is_nan() || focus * 1000.0 <= f {
        return Err(Error::Usage(format!(
            "--focus {focus}: expected a distance in metres beyond the focal length ({} m), or inf",
            f / 1000.0
        )));
    }
    let (sensor_name, sw, sh) = parse_sensor(&args.sensor)?;
    let diag = sw.hypot(sh);
    let (coc, coc_note) = match args.coc {
        Some(c) => (positive("--coc", c, "millimetres")?, "given"),
        None => (optics::default_coc_mm(sw, sh), "sensor diagonal / 1442"),
    };
    let distance = match args.distance {
        Some(d) if d > 0.0 => Some(d),
        Some(d) => {
            return Err(Error::Usage(format!(
                "--distance {d}: expected a positive distance in metres, or inf"
            )));
        }
        None => None,
    };
    let (pitch_um, pitch_note) = match (args.pixel_pitch_um, args.width_px) {
        (Some(p), _) => (positive("--pixel-pitch-um", p, "micrometres")?, "given".to_string()),
        (None, Some(w)) if w >= 1 => (sw * 1000.0 / w as f64, format!("{w} px wide")),
        (None, Some(w)) => {
            return Err(Error::Usage(format!(
                "--width-px {w}: expected a whole number of pixels >= 1"
            )));
        }
        (None, None) => (
            sw * 1000.0 / f64::from(DEFAULT_WIDTH_PX),
            format!("{DEFAULT_WIDTH_PX} px wide, default"),
        ),
    };
    let invalid = |what: &str| Error::Usage(format!("--focus {focus}: {what} is undefined for these values"));
    let fov = optics::field_of_view(f, sw, sh);
    let m = optics::magnification(f, focus).ok_or_else(|| invalid("the magnification"))?;
    let dof = optics::depth_of_field(f, n, focus, coc).ok_or_else(|| invalid("the depth of field"))?;
    let airy = optics::airy_disk_diameter_um(AIRY_WAVELENGTH_NM, n);

    let mut s = String::new();
    let _ = writeln!(s, "sensor: {sensor_name}, {sw:.3} x {sh:.3} mm (diagonal {diag:.3} mm)");
    let _ = writeln!(s, "field of view horizontal: {:.3} deg", fov.horizontal_deg);
    let _ = writeln!(s, "field of view vertical: {:.3} deg", fov.vertical_deg);
    let _ = writeln!(s, "field of view diagonal: {:.3} deg", fov.diagonal_deg);
    let _ = writeln!(
        s,
        "35 mm-equivalent focal length: {:.3} mm",
        optics::equivalent_focal_length_mm(f, sw, sh)
    );
    let _ = writeln!(s, "aperture diameter: {:.3} mm", optics::aperture_diameter_mm(f, n));
    let _ = writeln!(s, "magnification: {m:.6}");
    let _ = writeln!(s, "circle of confusion limit: {coc:.4} mm ({coc_note})");
    let _ = writeln!(s, "hyperfocal distance: {}", metres(dof.hyperfocal_m));
    let _ = writeln!(s, "near limit: {}", metres(dof.near_m));
    let _ = writeln!(s, "far limit: {}", metres(dof.far_m));
    let _ = writeln!(s, "depth of field: {}", metres(dof.total_m()));
    let _ = writeln!(s, "pixel pitch: {pitch_um:.4} um ({pitch_note})");
    if let Some(d) = distance {
        let c = optics::circle_of_confusion_mm(f, n, focus, d).ok_or_else(|| invalid("the circle of confusion"))?;
        let at = if d.is_infinite() {
            "infinity".to_string()
        } else {
            format!("{d} m")
        };
        let _ = writeln!(s, "circle of confusion at {at}: {c:.5} mm");
        let _ = writeln!(
            s,
            "circle of confusion at {at} in pixels: {:.2} px",
            c * 1000.0 / pitch_um
        );
    }
    let _ = writeln!(s, "airy disk diameter at 550 nm: {airy:.3} um");
    let _ = writeln!(s, "airy disk diameter at 550 nm in pixels: {:.2} px", airy / pitch_um);
    Ok(s)
}
