//! The `[camera]` table -> [`Camera`]: pose (static or keyframed), image, lens, distortion,
//! shutter and the exposure program, with every value validated and located.

use crate::camera::distortion::BrownConrady;
use crate::camera::lens::{FovAxis, Pinhole, SENSOR_FORMATS, focal_length_for_fov, sensor_format};
use crate::camera::program::ExposureProgram;
use crate::camera::{ApertureShape, Camera, Shutter, ThinLens};
use crate::error::Result;
use crate::math::{Mat3, Quat, Vec3, rotation_from_euler_deg};
use crate::scene::desc::{CameraDesc, KeyDesc, Sp};
use crate::scene::validate::Ctx;

#[path = "camera_exposure_load.rs"]
mod exposure_keys;
use exposure_keys::exposure_program;

/// Builds the camera of the `[camera]` table. The keys are checked in a fixed order (lens
/// model, resolution, sensor, focal length or view, pose, shutter, exposure, principal point,
/// thin lens, distortion), so a file with several problems always reports the same first one.
pub fn camera(ctx: &Ctx, c: &Sp<CameraDesc>) -> Result<Camera> {
    let span = c.span();
    let c = c.get_ref();
    let thin = lens_model(ctx, c)?;
    let (w, h) = resolution(ctx, c, &span)?;
    let (sensor_w, sensor_h) = sensor_size(ctx, c, w, h)?;
    let focal_length_mm = focal_length(ctx, c, &span, thin, (sensor_w, sensor_h))?;
    let lens = Pinhole {
        focal_length_mm,
        sensor_width_mm: sensor_w,
        sensor_height_mm: sensor_h,
    };
    let (position, rotation, motion) = camera_pose(ctx, c, &span)?;
    let mut camera = Camera::new(w, h, lens, position, rotation);
    camera.motion = motion;
    (camera.shutter, camera.truth_per_row) = shutter(ctx, c)?;
    camera.exposure = exposure_program(ctx, c, w, h)?;
    camera.diffraction = c.diffraction.as_ref().is_some_and(|d| *d.get_ref());
    if let Some(o) = &c.principal_point_offset_px {
        camera = camera.with_principal_point_offset(ctx.vec2(o, "principal_point_offset_px")?);
    }
    if thin {
        let lens = thin_lens(ctx, c, &span, &camera.exposure, focal_length_mm)?;
        camera = camera.with_thin_lens(lens);
    }
    distortion(ctx, c, camera)
}

/// `model`: whether the camera is a thin lens (else a pinhole, which refuses the thin-lens keys).
fn lens_model(ctx: &Ctx, c: &CameraDesc) -> Result<bool> {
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
    Ok(thin)
}

/// `resolution`: `[width, height]` in pixels, each in 1 ..= 65536, at most
/// [`crate::camera::MAX_PIXELS`] in all.
fn resolution(ctx: &Ctx, c: &CameraDesc, span: &std::ops::Range<usize>) -> Result<(u32, u32)> {
    let Some(res) = &c.resolution else {
        return Err(ctx.err(
            span.clone(),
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
    Ok((w, h))
}

/// The sensor area the image uses, millimetres (width, height): a preset, explicit sizes, or
/// full frame, with square pixels of pitch `min(width / w, height / h)` fitted inside it.
fn sensor_size(ctx: &Ctx, c: &CameraDesc, w: u32, h: u32) -> Result<(f32, f32)> {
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
    Ok((pitch_mm * w as f32, pitch_mm * h as f32))
}

/// The focal length, millimetres: `focal_length_mm`, or the one that gives `fov_deg` along
/// `fov_axis` on the sensor area `sensor` (width, height in millimetres).
fn focal_length(
    ctx: &Ctx,
    c: &CameraDesc,
    span: &std::ops::Range<usize>,
    thin: bool,
    sensor: (f32, f32),
) -> Result<f32> {
    match (&c.focal_length_mm, &c.fov_deg) {
        (Some(f), None) => {
            if let Some(a) = &c.fov_axis {
                return Err(ctx.err(a.span(), "key `fov_axis` only goes with `fov_deg`"));
            }
            ctx.positive(f, "focal_length_mm")
        }
        (None, Some(fov)) => focal_length_for_view(ctx, c, fov, thin, sensor),
        (Some(f), Some(_)) => Err(ctx.err(f.span(), "give either `focal_length_mm` or `fov_deg`, not both")),
        (None, None) => Err(ctx.err(
            span.clone(),
            "[camera]: missing key `focal_length_mm` (or `fov_deg` with `fov_axis`)",
        )),
    }
}

/// The focal length (mm) that gives the view `fov` (degrees) along `fov_axis` where the image
/// is formed: a pinhole's sensor sits at f, a thin lens's at the image distance
/// `s_i = f S / (S - f)` of its focus plane, so the requested view fixes `s_i` and the focal
/// length is `f = s_i S / (S + s_i)`.
fn focal_length_for_view(ctx: &Ctx, c: &CameraDesc, fov: &Sp<f32>, thin: bool, sensor: (f32, f32)) -> Result<f32> {
    let (sensor_w, sensor_h) = sensor;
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
    let sensor_distance_mm = focal_length_for_fov(extent, deg.to_radians());
    Ok(match (&c.focus_distance_m, thin) {
        (Some(s), true) => {
            let focus_mm = ctx.positive(s, "focus_distance_m")? as f64 * 1000.0;
            let s_i = sensor_distance_mm as f64;
            (s_i * focus_mm / (focus_mm + s_i)) as f32
        }
        _ => sensor_distance_mm,
    })
}

/// The camera's pose at its first time (centre of projection, camera-to-world rotation) and
/// its keyframed motion, if `keyframes` is given.
fn camera_pose(
    ctx: &Ctx,
    c: &CameraDesc,
    span: &std::ops::Range<usize>,
) -> Result<(Vec3, Mat3, Option<crate::motion::Keyframes>)> {
    let Some(keys) = &c.keyframes else {
        let (position, rotation) = pose(
            ctx,
            span.clone(),
            &c.position,
            &c.look_at,
            &c.up,
            &c.translate,
            &c.rotate_deg,
        )?;
        return Ok((position, rotation, None));
    };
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
    let k = camera_keyframes(ctx, keys)?;
    let (p, r, _) = k.pose(k.keys()[0].time_s);
    Ok((p, Mat3::from_quat(r), Some(k)))
}

/// The camera's `keyframes`: each key a pose; keys given as position + look_at re-aim between
/// keys (motion.rs) when all are.
fn camera_keyframes(ctx: &Ctx, keys: &Sp<Vec<Sp<KeyDesc>>>) -> Result<crate::motion::Keyframes> {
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
    Ok(if aims.len() == k.keys().len() {
        k.clone().with_aims(aims).unwrap_or(k)
    } else {
        k
    })
}

/// `shutter` (global or rolling, with `row_readout_s`) and whether the truth is taken per row
/// (`truth_time = "row"`, rolling only).
fn shutter(ctx: &Ctx, c: &CameraDesc) -> Result<(Shutter, bool)> {
    match &c.shutter {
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
            let truth_per_row = match &c.truth_time {
                Some(t) => ctx.choice(t, "truth_time", &["frame", "row"])? == "row",
                None => false,
            };
            Ok((Shutter::Rolling { row_readout_s }, truth_per_row))
        }
        _ => {
            if let Some(r) = &c.row_readout_s {
                return Err(ctx.err(r.span(), "key `row_readout_s` needs shutter = \"rolling\""));
            }
            if let Some(t) = &c.truth_time {
                return Err(ctx.err(t.span(), "key `truth_time` needs shutter = \"rolling\""));
            }
            Ok((Shutter::Global, false))
        }
    }
}

/// The thin lens of `model = "thin_lens"`: its focus distance (beyond the focal length) and
/// aperture shape. Its f-number is not the lens's but the exposure program's (`program.given`,
/// read with the exposure keys): this only checks that a mode that keeps it was given one.
fn thin_lens(
    ctx: &Ctx,
    c: &CameraDesc,
    span: &std::ops::Range<usize>,
    program: &ExposureProgram,
    focal_length_mm: f32,
) -> Result<ThinLens> {
    // The program chooses the f-number in shutter priority and program modes.
    if c.f_number.is_none() && !program.chooses_f_number() {
        // Only an explicit mode keeps an f-number it was not given.
        let (at, mode) = match &c.exposure_mode {
            Some(m) => (m.span(), m.get_ref().as_str()),
            None => (span.clone(), program.mode.name()),
        };
        return Err(ctx.err(
            at,
            format!(
                "[camera]: model \"thin_lens\" with exposure_mode \"{mode}\" needs key `f_number` (0.5 … 256; the mode keeps the f-number), or exposure_mode \"program\" / \"shutter_priority\" to let the meter choose it"
            ),
        ));
    }
    let Some(s) = &c.focus_distance_m else {
        return Err(ctx.err(
            span.clone(),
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
    Ok(ThinLens {
        focus_distance_m,
        aperture: aperture_shape(ctx, c)?,
    })
}

/// The aperture: round, or `aperture_blades` (3 ..= 32) turned by `aperture_rotation_deg`.
fn aperture_shape(ctx: &Ctx, c: &CameraDesc) -> Result<ApertureShape> {
    match &c.aperture_blades {
        Some(b) => {
            let blades = ctx.int_in(b, "aperture_blades", 3, 32)? as u32;
            let rotation = c
                .aperture_rotation_deg
                .as_ref()
                .map_or(Ok(0.0), |r| ctx.finite(r, "aperture_rotation_deg"))?;
            Ok(ApertureShape::Blades {
                blades,
                rotation_rad: rotation.to_radians(),
            })
        }
        None => {
            if let Some(r) = &c.aperture_rotation_deg {
                return Err(ctx.err(r.span(), "key `aperture_rotation_deg` needs `aperture_blades`"));
            }
            Ok(ApertureShape::Round)
        }
    }
}

/// `camera` with the `[camera.distortion]` Brown-Conrady coefficients (each finite, within
/// ±100), refused where they fold the image over.
fn distortion(ctx: &Ctx, c: &CameraDesc, camera: Camera) -> Result<Camera> {
    let Some(d) = &c.distortion else { return Ok(camera) };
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
    camera.with_distortion(bc).ok_or_else(|| {
        ctx.err(
            d.span(),
            "key `distortion`: these coefficients fold the image over (the distortion is not invertible inside the image): some pixels would have no ray",
        )
    })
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
            let Some(r) = crate::motion::look_at_rotation(position, target, up) else {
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
