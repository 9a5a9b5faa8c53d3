//! The exposure keys of the `[camera]` table -> [`ExposureProgram`]: the mode, the given
//! f-number, shutter time and ISO (only those the mode keeps), compensation, metering, auto
//! ISO, lens transmittance and natural vignetting. A child of `camera_load`.

use super::range64;
use crate::camera::exposure::{AutoIso, ExposureMode, ExposureSettings};
use crate::camera::metering::MeteringPattern;
use crate::camera::program::ExposureProgram;
use crate::error::Result;
use crate::scene::desc::CameraDesc;
use crate::scene::validate::Ctx;

/// The `[camera]` exposure keys: mode, given values, metering, auto ISO, lens transmittance.
pub(super) fn exposure_program(ctx: &Ctx, c: &CameraDesc, w: u32, h: u32) -> Result<ExposureProgram> {
    let mut p = ExposureProgram {
        mode: exposure_mode(ctx, c)?,
        ..Default::default()
    };
    p.given = given_settings(ctx, c, p.mode, p.given)?;
    if let Some(e) = &c.exposure_compensation_ev {
        p.compensation_ev = range64(ctx, e, "exposure_compensation_ev", -10.0, 10.0)?;
    }
    if let Some(m) = metering(ctx, c, w, h)? {
        p.metering = m;
    }
    p.auto_iso = auto_iso(ctx, c, p.given.iso)?;
    if let Some(t) = &c.transmittance {
        p.transmittance = ctx.in_range(t, "transmittance", 1e-3, 1.0)? as f64;
    }
    if let Some(v) = &c.natural_vignetting {
        p.natural_vignetting = *v.get_ref();
    }
    Ok(p)
}

/// `exposure_mode`; without it, the mode follows from what the file fixes: an f-number gives
/// aperture priority, a shutter time shutter priority, both manual, neither program.
fn exposure_mode(ctx: &Ctx, c: &CameraDesc) -> Result<ExposureMode> {
    Ok(match (&c.exposure_mode, c.f_number.is_some(), c.shutter_s.is_some()) {
        (Some(m), _, _) => {
            let name = ctx.choice(
                m,
                "exposure_mode",
                &["program", "aperture_priority", "shutter_priority", "manual"],
            )?;
            ExposureMode::from_name(name).expect("name checked above")
        }
        (None, true, true) => ExposureMode::Manual,
        (None, true, false) => ExposureMode::AperturePriority,
        (None, false, true) => ExposureMode::ShutterPriority,
        (None, false, false) => ExposureMode::Program,
    })
}

/// The given f-number, shutter time and ISO over `defaults`: a mode may be given only the
/// values it keeps (the others it chooses, so giving them is an error).
fn given_settings(
    ctx: &Ctx,
    c: &CameraDesc,
    mode: ExposureMode,
    defaults: ExposureSettings,
) -> Result<ExposureSettings> {
    let mut given = defaults;
    let name = mode.name();
    let (keeps_n, keeps_t) = match mode {
        ExposureMode::Manual => (true, true),
        ExposureMode::AperturePriority => (true, false),
        ExposureMode::ShutterPriority => (false, true),
        ExposureMode::Program => (false, false),
    };
    let thin = c.model.as_ref().is_some_and(|m| m.get_ref() == "thin_lens");
    if let Some(n) = &c.f_number {
        if !keeps_n {
            return Err(ctx.err(n.span(), format!("key `f_number`: exposure_mode \"{name}\" chooses the f-number; use \"manual\" or \"aperture_priority\" to set it")));
        }
        given.f_number = range64(ctx, n, "f_number", 0.5, 256.0)?;
    } else if keeps_n && !thin {
        given.f_number = 8.0;
    }
    if let Some(t) = &c.shutter_s {
        if !keeps_t {
            return Err(ctx.err(t.span(), format!("key `shutter_s`: exposure_mode \"{name}\" chooses the shutter time; use \"manual\" or \"shutter_priority\" to set it")));
        }
        given.shutter_s = range64(ctx, t, "shutter_s", 1e-6, 3600.0)?;
    }
    if let Some(s) = &c.iso {
        given.iso = range64(ctx, s, "iso", 1.0, 1e7)?;
    }
    Ok(given)
}

/// `metering` and the spot keys (`metering_spot_px` on the `w` x `h` image,
/// `metering_spot_diameter`), which need `metering = "spot"`; `None` keeps the default.
fn metering(ctx: &Ctx, c: &CameraDesc, w: u32, h: u32) -> Result<Option<MeteringPattern>> {
    let mut pattern = match &c.metering {
        Some(m) => {
            let name = ctx.choice(m, "metering", &["center_weighted", "average", "spot"])?;
            Some(MeteringPattern::from_name(name, w as usize, h as usize).expect("name checked above"))
        }
        None => None,
    };
    let is_spot = matches!(pattern, Some(MeteringPattern::Spot { .. }));
    for (v, k) in [
        (c.metering_spot_px.as_ref().map(|v| v.span()), "metering_spot_px"),
        (
            c.metering_spot_diameter.as_ref().map(|v| v.span()),
            "metering_spot_diameter",
        ),
    ] {
        if let Some(span) = v
            && !is_spot
        {
            return Err(ctx.err(span, format!("key `{k}` needs metering = \"spot\"")));
        }
    }
    if let Some(MeteringPattern::Spot { center, diameter_frac }) = &mut pattern {
        if let Some(v) = &c.metering_spot_px {
            let s = ctx.vec2(v, "metering_spot_px")?;
            if s.x < -0.5 || s.y < -0.5 || s.x > w as f32 - 0.5 || s.y > h as f32 - 0.5 {
                return Err(ctx.err(
                    v.span(),
                    format!(
                        "key `metering_spot_px`: [{}, {}] is outside the {w} x {h} image",
                        s.x, s.y
                    ),
                ));
            }
            *center = (s.x as f64, s.y as f64);
        }
        if let Some(d) = &c.metering_spot_diameter {
            *diameter_frac = ctx.in_range(d, "metering_spot_diameter", 1e-4, 1.0)? as f64;
        }
    }
    Ok(pattern)
}

/// `auto_iso = true` with `auto_iso_max` (from `min_iso`, the given ISO) and
/// `slowest_shutter_s`, which need it.
fn auto_iso(ctx: &Ctx, c: &CameraDesc, min_iso: f64) -> Result<Option<AutoIso>> {
    let auto = c.auto_iso.as_ref().is_some_and(|a| *a.get_ref());
    for (v, k) in [
        (c.auto_iso_max.as_ref().map(|v| v.span()), "auto_iso_max"),
        (c.slowest_shutter_s.as_ref().map(|v| v.span()), "slowest_shutter_s"),
    ] {
        if let Some(span) = v
            && !auto
        {
            return Err(ctx.err(span, format!("key `{k}` needs auto_iso = true")));
        }
    }
    if !auto {
        return Ok(None);
    }
    let max_iso = c
        .auto_iso_max
        .as_ref()
        .map_or(Ok(6400.0), |v| range64(ctx, v, "auto_iso_max", min_iso, 1e7))?;
    let slowest = c
        .slowest_shutter_s
        .as_ref()
        .map(|v| range64(ctx, v, "slowest_shutter_s", 1e-6, 3600.0))
        .transpose()?;
    Ok(Some(AutoIso {
        min_iso,
        max_iso,
        slowest_shutter_s: slowest,
    }))
}
