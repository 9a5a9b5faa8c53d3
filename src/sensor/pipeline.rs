//! One frame through the sensor: sensor-plane exposure (lux s) -> photons per pixel and
//! channel -> the EMVA 1288 capture ([`super::noise::capture`]) -> raw digital numbers, and
//! their development (demosaicing, white balance, colour matrix, tone curve) to 8 bits.

use crate::math::{Vec3, luminance};
use crate::sensor::SensorConfig;
use crate::sensor::cfa::{demosaic, mosaic};
use crate::sensor::model::photons_per_pixel;
use crate::sensor::noise::{CaptureSettings, capture};

/// A captured frame.
#[derive(Clone, Debug)]
pub struct Raw {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Digital numbers (a mosaic where the sensor has a CFA), row-major.
    pub dn: Vec<u16>,
    /// The noise-free mean signal of each pixel, DN.
    pub expected_dn: Vec<f32>,
    /// The black level, DN.
    pub black_dn: f64,
    /// The DN at which the signal saturates (full well or ADC, whichever comes first).
    pub white_dn: f64,
}

/// The sensor's parameters on the camera's pixels. A render's pixels are rarely the
/// preset's size, so the same sensor technology is scaled to them: full well and dark
/// current grow with the pixel area (constant charge density), the conversion gain shrinks
/// with it (the same DN range), read noise stays per pixel. The base ISO is the sensor's own
/// (`K(iso) = K_unity iso / base_iso`, the rule `camsim emva` uses too): the scaling keeps
/// the saturation exposure in lux s, the saturation DN and so the saturation-based speed,
/// whatever the pitch.
pub fn params_for_pixel(config: &SensorConfig, pitch_um: f64) -> crate::sensor::model::SensorParams {
    let mut p = config.params.clone();
    let area_ratio = (pitch_um / p.pixel_pitch_um).powi(2);
    p.pixel_pitch_um = pitch_um;
    p.full_well_e *= area_ratio;
    p.conversion_gain_dn_per_e /= area_ratio;
    p.dark_current_e_per_s *= area_ratio;
    p
}

/// Quantum efficiency of the pixels that saturate first under grey light: the green one
/// of a monochrome sensor (which counts luminance photons, see [`capture_frame`]), the
/// highest of a CFA's.
pub fn first_to_saturate_eta(config: &SensorConfig) -> f64 {
    let q = config.params.quantum_efficiency;
    match config.cfa {
        None => q[1],
        Some(_) => q.iter().copied().fold(0.0, f64::max),
    }
}

/// The sensor-plane exposure (lux s) at which the camera's pixels (pitch `pitch_um`) saturate
/// at `iso`: `78 / iso` at or above the base ISO, the full-well clip point below it.
pub fn saturation_exposure_lux_s(config: &SensorConfig, pitch_um: f64, iso: f64) -> f64 {
    params_for_pixel(config, pitch_um).saturation_exposure_lux_s(iso, first_to_saturate_eta(config))
}

/// Captures `exposure` (RGB lux s per pixel, luminance-scaled) with `config` at `iso` and
/// exposure time `shutter_s`; `pitch_um` is the camera's pixel pitch.
pub fn capture_frame(
    config: &SensorConfig,
    exposure: &[Vec3],
    width: usize,
    height: usize,
    pitch_um: f64,
    settings: &CaptureSettings,
) -> Raw {
    let channel = |i: usize| config.cfa.map_or(1, |p| p.channel_at(i % width, i / width));
    let photons: Vec<f64> = match config.cfa {
        Some(p) => mosaic(exposure, width, height, p)
            .iter()
            .map(|h| photons_per_pixel(*h as f64, pitch_um))
            .collect(),
        None => exposure
            .iter()
            .map(|h| photons_per_pixel(luminance(*h) as f64, pitch_um))
            .collect(),
    };
    let params = params_for_pixel(config, pitch_um);
    let (dn, expected_dn) = capture(&photons, channel, width, height, &params, settings, &config.injectors);
    let white_dn = params.saturation_dn(settings.iso);
    Raw {
        width,
        height,
        dn,
        expected_dn,
        black_dn: params.black_level_dn,
        white_dn,
    }
}

/// The developed 8-bit RGB image of `raw` (3 bytes per pixel): black level removed,
/// normalised to the saturation level, demosaiced, then white balance, colour matrix and
/// tone curve.
pub fn develop(config: &SensorConfig, raw: &Raw) -> Vec<u8> {
    let range = (raw.white_dn - raw.black_dn).max(1.0);
    let linear: Vec<f32> = raw
        .dn
        .iter()
        .map(|d| ((*d as f64 - raw.black_dn) / range) as f32)
        .collect();
    let rgb = match config.cfa {
        Some(p) => demosaic(&linear, raw.width, raw.height, p, config.demosaic),
        None => linear.iter().map(|v| Vec3::splat(*v)).collect(),
    };
    config.development.develop(&rgb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_scaling_keeps_base_iso_saturation_exposure_and_plateau() {
        for name in crate::sensor::presets::PRESET_NAMES {
            let config = SensorConfig {
                params: crate::sensor::presets::preset(name).unwrap(),
                ..SensorConfig::ideal()
            };
            let own = &config.params;
            for pitch in [0.5, own.pixel_pitch_um, 12.0] {
                let p = params_for_pixel(&config, pitch);
                assert_eq!(p.base_iso, own.base_iso, "{name} at {pitch} um");
                for iso in [own.base_iso / 2.0, own.base_iso, own.base_iso * 4.0] {
                    let (a, b) = (p.saturation_dn(iso), own.saturation_dn(iso));
                    assert!(
                        (a / b - 1.0).abs() < 1e-12,
                        "{name} at {pitch} um, ISO {iso}: {a} vs {b} DN"
                    );
                    let h = saturation_exposure_lux_s(&config, pitch, iso);
                    let h0 = own.saturation_exposure_lux_s(iso, own.quantum_efficiency[1]);
                    assert!((h / h0 - 1.0).abs() < 1e-12, "{name}: {h} vs {h0} lux s");
                }
            }
        }
    }
}
