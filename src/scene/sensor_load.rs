//! The `[sensor]` table -> [`SensorConfig`]: a preset whose parameters any key overrides,
//! the colour filter array, demosaicing, development and the noise injectors.

use crate::error::Result;
use crate::math::Vec3;
use crate::scene::desc::{SensorDesc, Sp};
use crate::scene::validate::{Ctx, quoted};
use crate::sensor::SensorConfig;
use crate::sensor::cfa::{CfaPattern, Demosaic};
use crate::sensor::model::SensorParams;
use crate::sensor::noise::Injectors;
use crate::sensor::presets::{PRESET_NAMES, preset};
use crate::sensor::response::{Development, ToneCurve, WhiteBalance};

/// Builds the sensor of the `[sensor]` table (the ideal sensor without one). The keys are
/// checked in a fixed order (preset, parameters, CFA, demosaicing, development, injectors,
/// colour matrix), so a file with several problems always reports the same first one.
pub fn sensor(ctx: &Ctx, s: Option<&Sp<SensorDesc>>) -> Result<SensorConfig> {
    let Some(s) = s else { return Ok(SensorConfig::ideal()) };
    let d = s.get_ref();
    let name = match &d.preset {
        Some(p) => ctx.choice(p, "preset", PRESET_NAMES)?,
        None => "ideal",
    };
    let mut params = preset(name).expect("name checked above");
    electrical_params(ctx, d, &mut params)?;
    saturation_rule(ctx, s, &mut params)?;
    defect_params(ctx, d, &mut params)?;
    let cfa = match &d.cfa {
        Some(c) => match ctx.choice(c, "cfa", &["none", "rggb", "bggr", "grbg", "gbrg"])? {
            "none" => None,
            n => CfaPattern::from_name(n),
        },
        None => None,
    };
    let demosaic = match &d.demosaic {
        Some(m) => Demosaic::from_name(ctx.choice(m, "demosaic", &["malvar", "bilinear"])?).expect("checked"),
        None => Demosaic::MalvarHeCutler,
    };
    let white_balance = white_balance(ctx, d)?;
    let gamma = number(ctx, &d.gamma, "gamma", 0.1, 10.0)?.unwrap_or(2.2) as f32;
    let tone = match &d.tone_curve {
        Some(t) => {
            ToneCurve::from_name(ctx.choice(t, "tone_curve", &["srgb", "linear", "gamma"])?, gamma).expect("checked")
        }
        None => ToneCurve::Srgb,
    };
    let injectors = Injectors {
        gaussian_sigma_dn: number(ctx, &d.gaussian_noise_dn, "gaussian_noise_dn", 0.0, 1e5)?.unwrap_or(0.0),
        salt_pepper_rate: number(ctx, &d.salt_pepper_rate, "salt_pepper_rate", 0.0, 1.0)?.unwrap_or(0.0),
        impulse_rate: number(ctx, &d.impulse_rate, "impulse_rate", 0.0, 1.0)?.unwrap_or(0.0),
    };
    Ok(SensorConfig {
        name: name.to_string(),
        params,
        cfa,
        demosaic,
        development: Development {
            white_balance,
            color_matrix: color_matrix(ctx, d)?,
            tone,
        },
        injectors,
    })
}

/// An optional finite number in `[lo, hi]`.
fn number(ctx: &Ctx, v: &Option<Sp<f64>>, key: &str, lo: f64, hi: f64) -> Result<Option<f64>> {
    match v {
        None => Ok(None),
        Some(v) => {
            let x = *v.get_ref();
            if x.is_finite() && (lo..=hi).contains(&x) {
                Ok(Some(x))
            } else {
                Err(ctx.err(
                    v.span(),
                    format!("key `{key}`: expected a number in [{lo}, {hi}], got {x}"),
                ))
            }
        }
    }
}

/// The keys of the signal chain over the preset's values: quantum efficiency, full well,
/// read noise, dark current, temperature, DSNU, PRNU, conversion gain, base ISO, black level
/// and ADC bits.
fn electrical_params(ctx: &Ctx, d: &SensorDesc, params: &mut SensorParams) -> Result<()> {
    if let Some(v) = &d.quantum_efficiency {
        match v.get_ref().as_slice() {
            [r, g, b] if [r, g, b].iter().all(|q| q.is_finite() && **q > 0.0 && **q <= 1.0) => {
                params.quantum_efficiency = [*r, *g, *b];
            }
            _ => return Err(ctx.err(v.span(), "key `quantum_efficiency`: expected [r, g, b], each in (0, 1]")),
        }
    }
    for (v, key, lo, hi, field) in [
        (&d.full_well_e, "full_well_e", 1.0, 1e8, &mut params.full_well_e),
        (&d.read_noise_e, "read_noise_e", 0.0, 1e4, &mut params.read_noise_e),
        (
            &d.dark_current_e_per_s,
            "dark_current_e_per_s",
            0.0,
            1e8,
            &mut params.dark_current_e_per_s,
        ),
        (
            &d.temperature_c,
            "temperature_c",
            -273.15,
            200.0,
            &mut params.temperature_c,
        ),
        (&d.dsnu_e, "dsnu_e", 0.0, 1e5, &mut params.dsnu_e),
        (&d.prnu, "prnu", 0.0, 1.0, &mut params.prnu),
        (
            &d.conversion_gain_dn_per_e,
            "conversion_gain_dn_per_e",
            1e-6,
            1e3,
            &mut params.conversion_gain_dn_per_e,
        ),
        (&d.base_iso, "base_iso", 1.0, 1e6, &mut params.base_iso),
        (
            &d.black_level_dn,
            "black_level_dn",
            0.0,
            65535.0,
            &mut params.black_level_dn,
        ),
    ] {
        if let Some(x) = number(ctx, v, key, lo, hi)? {
            *field = x;
        }
    }
    if let Some(b) = &d.bits {
        params.bits = ctx.int_in(b, "bits", 8, 16)? as u32;
    }
    Ok(())
}

/// One rule for the base ISO (unity analog gain): the `base_iso` key, else the ISO 12232
/// saturation-based speed at unity gain, as every preset has it; so a key that moves the
/// saturation point re-derives it. Then the black level must leave a range below
/// `2^bits - 1`.
fn saturation_rule(ctx: &Ctx, s: &Sp<SensorDesc>, params: &mut SensorParams) -> Result<()> {
    let d = s.get_ref();
    let moves_saturation = d.quantum_efficiency.is_some()
        || d.full_well_e.is_some()
        || d.conversion_gain_dn_per_e.is_some()
        || d.black_level_dn.is_some()
        || d.bits.is_some();
    if d.base_iso.is_none() && moves_saturation && params.black_level_dn < params.max_dn() {
        params.base_iso = params.saturation_based_iso();
    }
    if params.black_level_dn >= ((1u64 << params.bits) - 1) as f64 {
        let span = d.black_level_dn.as_ref().map_or(s.span(), |v| v.span());
        return Err(ctx.err(
            span,
            format!(
                "key `black_level_dn`: {} leaves no range below 2^{} - 1",
                params.black_level_dn, params.bits
            ),
        ));
    }
    Ok(())
}

/// The defect rates, the dark current's temperature model and the fixed-pattern seed.
fn defect_params(ctx: &Ctx, d: &SensorDesc, params: &mut SensorParams) -> Result<()> {
    for (v, key, field) in [
        (&d.hot_pixel_rate, "hot_pixel_rate", &mut params.hot_pixel_rate),
        (&d.dead_pixel_rate, "dead_pixel_rate", &mut params.dead_pixel_rate),
        (&d.stuck_pixel_rate, "stuck_pixel_rate", &mut params.stuck_pixel_rate),
    ] {
        if let Some(x) = number(ctx, v, key, 0.0, 1.0)? {
            *field = x;
        }
    }
    if let Some(x) = number(ctx, &d.dark_doubling_c, "dark_doubling_c", 0.1, 100.0)? {
        params.dark_doubling_c = x;
    }
    if let Some(x) = number(
        ctx,
        &d.reference_temperature_c,
        "reference_temperature_c",
        -273.15,
        200.0,
    )? {
        params.reference_temperature_c = x;
    }
    if let Some(v) = &d.sensor_seed {
        params.sensor_seed = ctx.int_in(v, "sensor_seed", 0, i64::MAX)? as u64;
    }
    Ok(())
}

/// `white_balance`: "none", "grey_world", "illuminant" (resolved once the lights are known,
/// see [`resolve_illuminant`]) or three positive gains `[r, g, b]`.
fn white_balance(ctx: &Ctx, d: &SensorDesc) -> Result<WhiteBalance> {
    let Some(v) = &d.white_balance else {
        return Ok(WhiteBalance::None);
    };
    Ok(match v.get_ref() {
        toml::Value::String(s) if s == "none" => WhiteBalance::None,
        toml::Value::String(s) if s == "grey_world" => WhiteBalance::GreyWorld,
        // Resolved once the lights are known (see `resolve_illuminant`).
        toml::Value::String(s) if s == "illuminant" => WhiteBalance::Gains(Vec3::ZERO),
        toml::Value::Array(a) if a.len() == 3 => {
            let g: Option<Vec<f64>> = a
                .iter()
                .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                .collect();
            match g {
                Some(g) if g.iter().all(|x| x.is_finite() && *x > 0.0) => {
                    WhiteBalance::Gains(Vec3::new(g[0] as f32, g[1] as f32, g[2] as f32))
                }
                _ => return Err(ctx.err(v.span(), "key `white_balance`: gains must be three positive numbers")),
            }
        }
        _ => {
            return Err(ctx.err(
                v.span(),
                format!(
                    "key `white_balance`: expected {} or three gains [r, g, b]",
                    quoted(&["none", "grey_world", "illuminant"])
                ),
            ));
        }
    })
}

/// `color_matrix`: three rows of three finite numbers (camera RGB -> output RGB, rows as
/// written); the identity without it.
fn color_matrix(ctx: &Ctx, d: &SensorDesc) -> Result<crate::math::Mat3> {
    let Some(m) = &d.color_matrix else {
        return Ok(crate::math::Mat3::IDENTITY);
    };
    let rows = m.get_ref();
    if rows.len() != 3 || rows.iter().any(|r| r.len() != 3 || r.iter().any(|x| !x.is_finite())) {
        return Err(ctx.err(
            m.span(),
            "key `color_matrix`: expected three rows of three finite numbers",
        ));
    }
    // The rows as written; glam stores columns.
    Ok(crate::math::Mat3::from_cols_array_2d(&[
        [rows[0][0], rows[1][0], rows[2][0]],
        [rows[0][1], rows[1][1], rows[2][1]],
        [rows[0][2], rows[1][2], rows[2][2]],
    ]))
}

/// A warning when the camera's ISO is below the sensor's base ISO and its pixels clip
/// before `78 / iso` lux s (the full well fills before the ADC's range): the meter, which
/// exposes for the ISO set (an extended "L" ISO of a real camera), then leaves that much
/// less headroom. `None` for the ideal sensor, or where the sensor saturates at `78 / iso`.
pub fn iso_warning(camera: &crate::camera::Camera, sensor: &SensorConfig) -> Option<String> {
    let iso = camera.exposure.given.iso;
    let base = sensor.params.base_iso;
    if sensor.is_ideal() || iso >= base * (1.0 - 1e-9) {
        return None;
    }
    let pitch = camera.pixel_pitch_um() as f64;
    let h = crate::sensor::pipeline::saturation_exposure_lux_s(sensor, pitch, iso);
    let h_iso = crate::camera::exposure::saturation_exposure_lux_s(iso);
    if h >= h_iso * (1.0 - 1e-6) {
        return None;
    }
    Some(format!(
        "[camera] iso = {iso} is below the base ISO {base:.1} of sensor \"{}\": the pixels clip at the full well at {h:.4} lux s, {:.2} EV before the 78 / ISO = {h_iso:.4} lux s the meter assumes (set iso >= {base:.1} for the full range)",
        sensor.name,
        (h_iso / h).log2()
    ))
}

/// `white_balance = "illuminant"`: gains that neutralise the colour of the scene's
/// brightest light (by luminous power); no balance without lights.
pub fn resolve_illuminant(
    sensor: &mut SensorConfig,
    lights: &[crate::light::Light],
    emitters: &[crate::light::EmissiveTriangle],
    radius: f32,
) {
    if sensor.development.white_balance != WhiteBalance::Gains(Vec3::ZERO) {
        return;
    }
    let mut best: Option<(f32, Vec3)> = None;
    let mut consider = |power: f32, color: Vec3| {
        if best.is_none_or(|(p, _)| power > p) {
            best = Some((power, color));
        }
    };
    for l in lights {
        let color = match *l {
            crate::light::Light::Point { intensity, .. } | crate::light::Light::Spot { intensity, .. } => intensity,
            crate::light::Light::Sun { irradiance, .. } => irradiance,
            crate::light::Light::Environment { radiance } => radiance,
        };
        consider(l.power(radius), color);
    }
    for e in emitters {
        consider(e.power(), e.radiance);
    }
    sensor.development.white_balance = match best {
        Some((_, c)) => WhiteBalance::for_illuminant(c),
        None => WhiteBalance::None,
    };
}
