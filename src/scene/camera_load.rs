//! The `[camera]` table -> [`Camera`]: pose (static or keyframed), image, lens, distortion,
//! shutter and the exposure program, with every value validated and located.

use crate::camera::distortion::BrownConrady;
use crate::camera::exposure::{AutoIso, ExposureMode};
use crate::camera::lens::{FovAxis, Pinhole, SENSOR_FORMATS, focal_length_for_fov, sensor_format};
use crate::camera::metering::MeteringPattern;
use crate::camera::program::ExposureProgram;
use crate::camera::{ApertureShape, Camera, Shutter, ThinLens};
use crate::error::Result;
use crate::math::{Mat3, Quat, Vec3, rotation_from_euler_deg};
use crate::scene::desc::{CameraDesc, Sp};
use crate::scene::validate::Ctx;

/// Builds the camera of the `[camera]` table.
pub fn camera(ctx: &Ctx, c: &Sp<CameraDesc>) -> Result<Camera> {
    let span = c.span();
    let c = c.get_ref();
    let thin = match &c.model {
        Some(m) => ctx.choice(m, "model", &["pinhole", "thin_lens"])? == "thin_lens",
        None => false,
    };
    if !thin {
        for (v, k) in [
            (c.focus_distance_m.as_ref().map(|v| v.span()), "focus_distance_m"),
            (c.aperture_blades.as_ref().map(|v| v.span()), "aperture_blades"),
            (
                c.aperture_rotation_deg.as_ref().map(|v| v.span()),
                "aperture_rotation_deg",
            ),
        ] {
            if let Some(span) = v {
                return Err(ctx.err(span, format!("key `{k}` needs model = \"thin_lens\" in [camera]")));
            }
        }
    }
    let Some(res) = &c.resolution else {
        return Err(ctx.err(
            span,
            "[camera]: missing key `resolution` (expected [width, height] in pixels)",
        ));
    };
    let (w, h) = match res.get_ref().as_slice() {
        [w, h] if (1..=65536).contains(w) && (1..=65536).contains(h) => (*w as u32, *h as u32),
        _ => {
            return Err(ctx.err(
                res.span(),
                "key `resolution`: expected [width, height], two integers in [1, 65536]",
            ));
        }
    };
    if w as u64 * h as u64 > crate::camera::MAX_PIXELS {
        return Err(ctx.err(
            res.span(),
            format!(
                "key `resolution`: {w} x {h} exceeds the limit of {} pixels",
                crate::camera::MAX_PIXELS
            ),
        ));
    }

    // Sensor: a preset, explicit sizes, or full frame; square pixels fitted inside it.
    let mut sensor = (36.0f32, 24.0f32);
    if let Some(p) = &c.sensor {
        let names: Vec<&str> = SENSOR_FORMATS.iter().map(|f| f.name).collect();
        let f = sensor_format(ctx.choice(p, "sensor", &names)?).expect("name checked above");
        sensor = (f.width_mm, f.height_mm);
        if let Some(v) = c.sensor_width_mm.as_ref().or(c.sensor_height_mm.as_ref()) {
            return Err(ctx.err(
                v.span(),
                "give either `sensor` (a preset) or `sensor_width_mm`/`sensor_height_mm`, not both",
            ));
        }
    }
    match (&c.sensor_width_mm, &c.sensor_height_mm) {
        (Some(sw), Some(sh)) => {
            sensor = (
                ctx.positive(sw, "sensor_width_mm")?,
                ctx.positive(sh, "sensor_height_mm")?,
            )
        }
        (Some(sw), None) => {
            let sw = ctx.positive(sw, "sensor_width_mm")?;
            sensor = (sw, sw * h as f32 / w as f32);
        }
        (None, Some(sh)) => {
            let sh = ctx.positive(sh, "sensor_height_mm")?;
            sensor = (sh * w as f32 / h as f32, sh);
        }
        (None, None) => {}
    }
    let pitch_mm = (sensor.0 / w as f32).min(sensor.1 / h as f32);
    let (sensor_w, sensor_h) = (pitch_mm * w as f32, pitch_mm * h as f32);

    let focal_length_mm = match (&c.focal_length_mm, &c.fov_deg) {
        (Some(f), None) => {
            if let Some(a) = &c.fov_axis {
                return Err(ctx.err(a.span(), "key `fov_axis` only goes with `fov_deg`"));
            }
            ctx.positive(f, "focal_length_mm")?
        }
        (None, Some(fov)) => {
            let deg = ctx.finite(fov, "fov_deg")?;
            if !(deg > 0.0 && deg < 180.0) {
                return Err(ctx.err(
                    fov.span(),
                    format!("key `fov_deg`: expected a field of view in (0, 180) degrees, got {deg}"),
                ));
            }
            let Some(axis) = &c.fov_axis else {
                return Err(ctx.err(
                    fov.span(),
                    "key `fov_deg` needs `fov_axis` = \"x\", \"y\" or \"diagonal\"",
                ));
            };
            let axis = match ctx.choice(axis, "fov_axis", &["x", "y", "diagonal"])? {
                "x" => FovAxis::X,
                "y" => FovAxis::Y,
                _ => FovAxis::Diagonal,
            };
            let extent = match axis {
                FovAxis::X => sensor_w,
                FovAxis::Y => sensor_h,
                FovAxis::Diagonal => sensor_w.hypot(sensor_h),
            };
            // The view is honoured where the image is formed: a pinhole's sensor sits at f, a
            // thin lens's at the image distance s_i = f S / (S - f) of its focus plane, so
            // the requested view fixes s_i and the focal length is f = s_i S / (S + s_i).
            let sensor_distance_mm = focal_length_for_fov(extent, deg.to_radians());
            match (&c.focus_distance_m, thin) {
                (Some(s), true) => {
                    let focus_mm = ctx.positive(s, "focus_distance_m")? as f64 * 1000.0;
                    let s_i = sensor_distance_mm as f64;
                    (s_i * focus_mm / (focus_mm + s_i)) as f32
                }
                _ => sensor_distance_mm,
            }
        }
        (Some(f), Some(_)) => return Err(ctx.err(f.span(), "give either `focal_length_mm` or `fov_deg`, not both")),
        (None, None) => {
            return Err(ctx.err(
                span,
                "[camera]: missing key `focal_length_mm` (or `fov_deg` with `fov_axis`)",
            ));
        }
    };
    let lens = Pinhole {
        focal_length_mm,
        sensor_width_mm: sensor_w,
        sensor_height_mm: sensor_h,
    };

    let (position, rotation);
    let mut motion = None;
    match &c.keyframes {
        Some(keys) => {
            for (v, k) in [
                (c.position.as_ref().map(|v| v.span()), "position"),
                (c.translate.as_ref().map(|v| v.span()), "translate"),
                (c.look_at.as_ref().map(|v| v.span()), "look_at"),
                (c.rotate_deg.as_ref().map(|v| v.span()), "rotate_deg"),
                (c.up.as_ref().map(|v| v.span()), "up"),
            ] {
                if let Some(s) = v {
                    return Err(ctx.err(
                        s,
                        format!("[camera]: key `{k}` cannot go with `keyframes` (give the pose in each key)"),
                    ));
                }
            }
            // Keys given as position + look_at re-aim between keys (motion.rs) when all are.
            let mut aims = Vec::new();
            let k = ctx.keyframes(keys, |k| {
                let kd = k.get_ref();
                if let Some(s) = &kd.scale {
                    return Err(ctx.err(s.span(), "key `scale`: cameras do not scale"));
                }
                if let Some(t) = &kd.look_at {
                    let up = kd.up.as_ref().map_or(Ok(Vec3::Y), |u| ctx.vec3(u, "up"))?;
                    let target = ctx.vec3(t, "look_at")?;
                    aims.push((*kd.time_s.get_ref(), crate::motion::Aim { target, up }));
                }
                let (p, r) = pose(
                    ctx,
                    k.span(),
                    &kd.position,
                    &kd.look_at,
                    &kd.up,
                    &kd.translate,
                    &kd.rotate_deg,
                )?;
                Ok((p, Quat::from_mat3(&r), Vec3::ONE))
            })?;
            let n_keys = k.keys().len();
            let k = if aims.len() == n_keys {
                k.clone().with_aims(aims).unwrap_or(k)
            } else {
                k
            };
            let (p, r, _) = k.pose(k.keys()[0].time_s);
            (position, rotation) = (p, Mat3::from_quat(r));
            motion = Some(k);
        }
        None => {
            (position, rotation) = pose(
                ctx,
                span.clone(),
                &c.position,
                &c.look_at,
                &c.up,
                &c.translate,
                &c.rotate_deg,
            )?;
        }
    }
    let mut camera = Camera::new(w, h, lens, position, rotation);
    camera.motion = motion;
    camera.shutter = match &c.shutter {
        Some(s) if ctx.choice(s, "shutter", &["global", "rolling"])? == "rolling" => {
            let Some(r) = &c.row_readout_s else {
                return Err(ctx.err(
                    s.span(),
                    "key `shutter`: \"rolling\" needs `row_readout_s` (seconds between rows)",
                ));
            };
            let row_readout_s = *r.get_ref();
            if !(row_readout_s.is_finite() && row_readout_s > 0.0 && row_readout_s < 1.0) {
                return Err(ctx.err(
                    r.span(),
                    format!("key `row_readout_s`: expected a time in (0, 1) seconds, got {row_readout_s}"),
                ));
            }
            if let Some(t) = &c.truth_time {
                camera.truth_per_row = ctx.choice(t, "truth_time", &["frame", "row"])? == "row";
            }
            Shutter::Rolling { row_readout_s }
        }
        _ => {
            if let Some(r) = &c.row_readout_s {
                return Err(ctx.err(r.span(), "key `row_readout_s` needs shutter = \"rolling\""));
            }
            if let Some(t) = &c.truth_time {
                return Err(ctx.err(t.span(), "key `truth_time` needs shutter = \"rolling\""));
            }
            Shutter::Global
        }
    };
    camera.exposure = exposure_program(ctx, c, w, h)?;
    camera.diffraction = c.diffraction.as_ref().is_some_and(|d| *d.get_ref());
    if let Some(o) = &c.principal_point_offset_px {
        camera = camera.with_principal_point_offset(ctx.vec2(o, "principal_point_offset_px")?);
    }
    if thin {
        // The program chooses the f-number in shutter priority and program modes.
        let f_number = match &c.f_number {
            Some(n) => range64(ctx, n, "f_number", 0.5, 256.0)? as f32,
            None if camera.exposure.chooses_f_number() => camera.exposure.given.f_number as f32,
            None => {
                // Only an explicit mode keeps an f-number it was not given.
                let (at, mode) = match &c.exposure_mode {
                    Some(m) => (m.span(), m.get_ref().as_str()),
                    None => (span, camera.exposure.mode.name()),
                };
                return Err(ctx.err(
                    at,
                    format!(
                        "[camera]: model \"thin_lens\" with exposure_mode \"{mode}\" needs key `f_number` (0.5 … 256; the mode keeps the f-number), or exposure_mode \"program\" / \"shutter_priority\" to let the meter choose it"
                    ),
                ));
            }
        };
        let Some(s) = &c.focus_distance_m else {
            return Err(ctx.err(
                span,
                "[camera]: model \"thin_lens\" needs key `focus_distance_m` (metres)",
            ));
        };
        let focus_distance_m = ctx.positive(s, "focus_distance_m")?;
        if focus_distance_m * 1000.0 <= focal_length_mm * 1.0001 {
            return Err(ctx.err(
                s.span(),
                format!("key `focus_distance_m`: {focus_distance_m} m is not beyond the focal length ({focal_length_mm} mm): nothing can be in focus"),
            ));
        }
        let aperture = match &c.aperture_blades {
            Some(b) => {
                let blades = ctx.int_in(b, "aperture_blades", 3, 32)? as u32;
                let rotation = c
                    .aperture_rotation_deg
                    .as_ref()
                    .map_or(Ok(0.0), |r| ctx.finite(r, "aperture_rotation_deg"))?;
                ApertureShape::Blades {
                    blades,
                    rotation_rad: rotation.to_radians(),
                }
            }
            None => {
                if let Some(r) = &c.aperture_rotation_deg {
                    return Err(ctx.err(r.span(), "key `aperture_rotation_deg` needs `aperture_blades`"));
                }
                ApertureShape::Round
            }
        };
        camera = camera.with_thin_lens(ThinLens {
            f_number,
            focus_distance_m,
            aperture,
        });
    }
    if let Some(d) = &c.distortion {
        let dd = d.get_ref();
        let coef = |v: &Option<Sp<f64>>, key: &str| -> Result<f64> {
            match v {
                Some(v) if !v.get_ref().is_finite() || v.get_ref().abs() > 100.0 => Err(ctx.err(
                    v.span(),
                    format!(
                        "key `{key}`: expected a finite coefficient in [-100, 100], got {}",
                        v.get_ref()
                    ),
                )),
                Some(v) => Ok(*v.get_ref()),
                None => Ok(0.0),
            }
        };
        let bc = BrownConrady {
            k1: coef(&dd.k1, "k1")?,
            k2: coef(&dd.k2, "k2")?,
            k3: coef(&dd.k3, "k3")?,
            p1: coef(&dd.p1, "p1")?,
            p2: coef(&dd.p2, "p2")?,
        };
        camera = camera.with_distortion(bc).ok_or_else(|| {
            ctx.err(
                d.span(),
                "key `distortion`: these coefficients fold the image over (the distortion is not invertible inside the image): some pixels would have no ray",
            )
        })?;
    }
    Ok(camera)
}

/// The `[camera]` exposure keys: mode, given values, metering, auto ISO, lens transmittance.
fn exposure_program(ctx: &Ctx, c: &CameraDesc, w: u32, h: u32) -> Result<ExposureProgram> {
    // Without `exposure_mode`, the mode follows from what the file fixes: an f-number gives
    // aperture priority, a shutter time shutter priority, both manual, neither program.
    let mode = match (&c.exposure_mode, c.f_number.is_some(), c.shutter_s.is_some()) {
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
    };
    let mut p = ExposureProgram {
        mode,
        ..Default::default()
    };
    let mode = p.mode.name();
    // Which given values the mode keeps (the others it chooses, so giving them is an error).
    let (keeps_n, keeps_t) = match p.mode {
        ExposureMode::Manual => (true, true),
        ExposureMode::AperturePriority => (true, false),
        ExposureMode::ShutterPriority => (false, true),
        ExposureMode::Program => (false, false),
    };
    let thin = c.model.as_ref().is_some_and(|m| m.get_ref() == "thin_lens");
    if let Some(n) = &c.f_number {
        if !keeps_n {
            return Err(ctx.err(n.span(), format!("key `f_number`: exposure_mode \"{mode}\" chooses the f-number; use \"manual\" or \"aperture_priority\" to set it")));
        }
        p.given.f_number = range64(ctx, n, "f_number", 0.5, 256.0)?;
    } else if keeps_n && !thin {
        p.given.f_number = 8.0;
    }
    if let Some(t) = &c.shutter_s {
        if !keeps_t {
            return Err(ctx.err(t.span(), format!("key `shutter_s`: exposure_mode \"{mode}\" chooses the shutter time; use \"manual\" or \"shutter_priority\" to set it")));
        }
        p.given.shutter_s = range64(ctx, t, "shutter_s", 1e-6, 3600.0)?;
    }
    if let Some(s) = &c.iso {
        p.given.iso = range64(ctx, s, "iso", 1.0, 1e7)?;
    }
    if let Some(e) = &c.exposure_compensation_ev {
        p.compensation_ev = range64(ctx, e, "exposure_compensation_ev", -10.0, 10.0)?;
    }
    if let Some(m) = &c.metering {
        let name = ctx.choice(m, "metering", &["center_weighted", "average", "spot"])?;
        p.metering = MeteringPattern::from_name(name, w as usize, h as usize).expect("name checked above");
    }
    let is_spot = matches!(p.metering, MeteringPattern::Spot { .. });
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
    if let MeteringPattern::Spot { center, diameter_frac } = &mut p.metering {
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
    if auto {
        let max_iso = c
            .auto_iso_max
            .as_ref()
            .map_or(Ok(6400.0), |v| range64(ctx, v, "auto_iso_max", p.given.iso, 1e7))?;
        let slowest = c
            .slowest_shutter_s
            .as_ref()
            .map(|v| range64(ctx, v, "slowest_shutter_s", 1e-6, 3600.0))
            .transpose()?;
        p.auto_iso = Some(AutoIso {
            min_iso: p.given.iso,
            max_iso,
            slowest_shutter_s: slowest,
        });
    }
    if let Some(t) = &c.transmittance {
        p.transmittance = ctx.in_range(t, "transmittance", 1e-3, 1.0)? as f64;
    }
    if let Some(v) = &c.natural_vignetting {
        p.natural_vignetting = *v.get_ref();
    }
    Ok(p)
}

/// A finite number in `[lo, hi]`, kept in double precision: exposure settings are written
/// back to `camera.json` as given (`shutter_s = 0.01` stays 0.01, not 0.0099999998).
fn range64(ctx: &Ctx, v: &Sp<f64>, key: &str, lo: f64, hi: f64) -> Result<f64> {
    let x = *v.get_ref();
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x)
    } else if !x.is_finite() {
        Err(ctx.err(v.span(), format!("key `{key}`: expected a finite number, got {x}")))
    } else {
        Err(ctx.err(
            v.span(),
            format!("key `{key}`: expected a number in [{lo}, {hi}], got {x}"),
        ))
    }
}

/// A camera pose from `position` + `look_at` (+ `up`) or `translate` (+ `rotate_deg`):
/// (centre of projection, camera-to-world rotation of the OpenCV frame).
fn pose(
    ctx: &Ctx,
    span: std::ops::Range<usize>,
    position: &Option<Sp<Vec<f32>>>,
    look_at: &Option<Sp<Vec<f32>>>,
    up: &Option<Sp<Vec<f32>>>,
    translate: &Option<Sp<Vec<f32>>>,
    rotate_deg: &Option<Sp<Vec<f32>>>,
) -> Result<(Vec3, Mat3)> {
    Ok(match (position, translate) {
        (Some(p), None) => {
            for (v, k) in [(rotate_deg, "rotate_deg")] {
                if let Some(v) = v {
                    return Err(ctx.err(
                        v.span(),
                        format!("key `{k}` goes with `translate`, not with `position`/`look_at`"),
                    ));
                }
            }
            let position = ctx.vec3(p, "position")?;
            let Some(t) = look_at else {
                return Err(ctx.err(
                    p.span(),
                    "[camera]: `position` needs `look_at` (the point the camera looks at)",
                ));
            };
            let target = ctx.vec3(t, "look_at")?;
            let up = match up {
                Some(u) => ctx.vec3(u, "up")?,
                None => Vec3::Y,
            };
            let Some(r) = Camera::look_at_rotation(position, target, up) else {
                return Err(ctx.err(
                    t.span(),
                    "key `look_at`: must differ from `position` and not lie along `up` from it",
                ));
            };
            (position, r)
        }
        (None, Some(t)) => {
            for (v, k) in [(look_at, "look_at"), (up, "up")] {
                if let Some(v) = v {
                    return Err(ctx.err(
                        v.span(),
                        format!("key `{k}` goes with `position`, not with `translate`"),
                    ));
                }
            }
            let r = match rotate_deg {
                Some(r) => rotation_from_euler_deg(ctx.vec3(r, "rotate_deg")?),
                None => Default::default(),
            };
            (ctx.vec3(t, "translate")?, Mat3::from_quat(r))
        }
        (Some(p), Some(_)) => {
            return Err(ctx.err(
                p.span(),
                "give either `position` + `look_at` or `translate` + `rotate_deg`, not both",
            ));
        }
        (None, None) => {
            return Err(ctx.err(
                span,
                "[camera]: missing key `position` (with `look_at`), or `translate`",
            ));
        }
    })
}
