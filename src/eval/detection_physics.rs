//! The physical causes a detection can fail on, per truth object: how much of it is visible,
//! how large it is, how far it is smeared by motion over the shutter, how large its circle of
//! confusion is, and the signal-to-noise ratio of its pixels. camsim knows each exactly from
//! the frame's truth and `camera.json`; `camsim eval detection` bins AP and recall by them.
//!
//! Definitions (per object, over the pixels of its visible mask):
//! - `visible_fraction`: visible / amodal pixels (labels.json).
//! - `size_px`: `sqrt(area)`, area = visible mask pixels (COCO's `area`; COCO's small /
//!   medium / large split at 32 and 96).
//! - `blur_px`: the median over the mask of the motion-blur length `|flow_fwd| * shutter_s /
//!   frame_interval_s` (the image motion over the exposure, assuming constant velocity across
//!   the frame interval; a rolling shutter's row skew is not added).
//! - `coc_px`: the thin-lens circle of confusion (`camera::optics::circle_of_confusion_mm`)
//!   at the median planar depth of the mask, over the pixel pitch; 0 for a pinhole.
//! - `snr`: the EMVA 1288 linear model's SNR at the mask's mean sensor-plane exposure
//!   (`irradiance.exr`'s G channel, lux, times `shutter_s`): `mu_e = eta mu_p`,
//!   `SNR = mu_e / sqrt(sigma_read^2 + I_dark t + mu_e)`, capped at `sqrt(saturation_e)`;
//!   `None` for the noise-free ideal sensor.

use std::path::Path;

use serde::Serialize;

use super::dataset::FrameData;
use crate::camera::optics::circle_of_confusion_mm;
use crate::error::{Error, Result};
use crate::sensor::model::photons_per_pixel;

/// What `camera.json` says that the physics needs.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraFacts {
    /// Exposure time, seconds.
    pub shutter_s: f64,
    /// Time between the sequence's frames (the motion fields' span), seconds; None in files
    /// written before camsim recorded it.
    pub frame_interval_s: Option<f64>,
    /// Focal length, millimetres.
    pub focal_length_mm: f64,
    /// f-number.
    pub f_number: f64,
    /// Focus distance for a thin lens, metres; None for a pinhole.
    pub focus_distance_m: Option<f64>,
    /// Pixel pitch, micrometres.
    pub pixel_pitch_um: f64,
    /// True for the noise-free ideal sensor.
    pub ideal_sensor: bool,
    /// Quantum efficiency of the G channel.
    pub quantum_efficiency_g: f64,
    /// Read noise, electrons.
    pub read_noise_e: f64,
    /// Dark current, electrons per second.
    pub dark_current_e_per_s: f64,
    /// Saturation capacity, electrons.
    pub saturation_e: f64,
}

impl CameraFacts {
    /// Reads the facts from a frame's `camera.json`; errors name the file and the key.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Format {
            path: path.to_path_buf(),
            message: format!("not JSON: {e}"),
        })?;
        let num = |ptr: &str| -> Result<f64> {
            v.pointer(ptr).and_then(|x| x.as_f64()).ok_or_else(|| Error::Format {
                path: path.to_path_buf(),
                message: format!("key {ptr}: expected a number"),
            })
        };
        let thin = v.pointer("/lens/model").and_then(|m| m.as_str()) == Some("thin_lens");
        Ok(Self {
            shutter_s: num("/exposure/shutter_s")?,
            frame_interval_s: v.get("frame_interval_s").and_then(|x| x.as_f64()),
            focal_length_mm: num("/focal_length_mm")?,
            f_number: num("/exposure/f_number")?,
            focus_distance_m: if thin {
                Some(num("/lens/focus_distance_m")?)
            } else {
                None
            },
            pixel_pitch_um: num("/pixel_pitch_um")?,
            ideal_sensor: v.pointer("/sensor/ideal").and_then(|x| x.as_bool()).unwrap_or(false),
            quantum_efficiency_g: num("/sensor/quantum_efficiency/1")?,
            read_noise_e: num("/sensor/read_noise_e")?,
            dark_current_e_per_s: num("/sensor/dark_current_e_per_s")?,
            saturation_e: num("/sensor/saturation_e")?,
        })
    }

    /// The EMVA 1288 SNR at a sensor-plane illuminance of `illuminance_lux` (see the module
    /// docs); None for the ideal sensor.
    pub fn snr_at(&self, illuminance_lux: f64) -> Option<f64> {
        if self.ideal_sensor || illuminance_lux.is_nan() || illuminance_lux < 0.0 {
            return None;
        }
        let mu_e = self.quantum_efficiency_g * photons_per_pixel(illuminance_lux * self.shutter_s, self.pixel_pitch_um);
        let noise = (self.read_noise_e.powi(2) + self.dark_current_e_per_s * self.shutter_s + mu_e).sqrt();
        if noise <= 0.0 {
            return None;
        }
        Some((mu_e / noise).min(self.saturation_e.max(0.0).sqrt()))
    }

    /// The circle of confusion in pixels of a point at planar depth `depth_m`: 0 for a
    /// pinhole, None where the thin-lens formula is undefined.
    pub fn coc_px(&self, depth_m: f64) -> Option<f64> {
        match self.focus_distance_m {
            None => Some(0.0),
            Some(focus) => circle_of_confusion_mm(self.focal_length_mm, self.f_number, focus, depth_m)
                .map(|c| c / (self.pixel_pitch_um * 1e-3)),
        }
    }
}

/// The physical figures of one truth object in one frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ObjectPhysics {
    /// Its instance id.
    pub instance_id: u32,
    /// Visible / amodal pixels.
    pub visible_fraction: f64,
    /// `sqrt` of the visible mask's pixel count, pixels.
    pub size_px: f64,
    /// Median motion-blur length over the mask, pixels.
    pub blur_px: Option<f64>,
    /// Circle of confusion at the mask's median depth, pixels.
    pub coc_px: Option<f64>,
    /// EMVA SNR at the mask's mean exposure (None: noise-free sensor).
    pub snr: Option<f64>,
    /// Median planar depth, metres.
    pub depth_m: Option<f64>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    v.select_nth_unstable_by(mid, f64::total_cmp);
    Some(v[mid])
}

/// The figures of every labelled object of `data`, with `illuminance_g` the frame's
/// `irradiance.exr` G channel (lux; None skips the SNR) and `camera` its `camera.json`.
pub fn object_physics(data: &FrameData, illuminance_g: Option<&[f32]>, camera: &CameraFacts) -> Vec<ObjectPhysics> {
    let blur_per_flow_px = camera
        .frame_interval_s
        .filter(|&t| t > 0.0)
        .map(|t| camera.shutter_s / t);
    data.objects
        .iter()
        .map(|o| {
            let pixels: Vec<usize> = (0..data.instance_id.len())
                .filter(|&i| data.instance_id[i] == o.instance_id)
                .collect();
            let blur_px = blur_per_flow_px.and_then(|k| {
                median(
                    pixels
                        .iter()
                        .map(|&i| k * f64::from(data.flow_fwd.0[i].hypot(data.flow_fwd.1[i])))
                        .filter(|b| b.is_finite())
                        .collect(),
                )
            });
            let depth_m = median(
                pixels
                    .iter()
                    .map(|&i| f64::from(data.depth_z[i]))
                    .filter(|d| d.is_finite())
                    .collect(),
            );
            let snr = illuminance_g.filter(|_| !pixels.is_empty()).and_then(|e| {
                let mean = pixels.iter().map(|&i| f64::from(e[i])).sum::<f64>() / pixels.len() as f64;
                camera.snr_at(mean)
            });
            ObjectPhysics {
                instance_id: o.instance_id,
                visible_fraction: o.visible_fraction,
                size_px: (pixels.len() as f64).sqrt(),
                blur_px,
                coc_px: depth_m.and_then(|d| camera.coc_px(d)),
                snr,
                depth_m,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn facts() -> CameraFacts {
        CameraFacts {
            shutter_s: 0.01,
            frame_interval_s: Some(1.0 / 30.0),
            focal_length_mm: 50.0,
            f_number: 2.0,
            focus_distance_m: Some(2.0),
            pixel_pitch_um: 5.0,
            ideal_sensor: false,
            quantum_efficiency_g: 0.5,
            read_noise_e: 3.0,
            dark_current_e_per_s: 0.0,
            saturation_e: 20_000.0,
        }
    }

    #[test]
    fn snr_follows_the_emva_model_and_saturates() {
        let f = facts();
        // 1 lx for 10 ms on 5 um pixels: 0.01 * 25 * 4090.7 = 1022.7 photons, 511.3 e-,
        // SNR = 511.3 / sqrt(9 + 511.3) = 22.41.
        let snr = f.snr_at(1.0).unwrap();
        let mu_e = 0.5 * photons_per_pixel(0.01, 5.0);
        assert!((mu_e - 511.34).abs() < 0.01, "{mu_e}");
        assert!((snr - mu_e / (9.0 + mu_e).sqrt()).abs() < 1e-9);
        assert!((snr - 22.41).abs() < 0.01, "{snr}");
        // Far above saturation the SNR is capped at sqrt(20 000) = 141.4.
        assert!((f.snr_at(1e6).unwrap() - 20_000f64.sqrt()).abs() < 1e-9);
        assert_eq!(
            CameraFacts {
                ideal_sensor: true,
                ..f
            }
            .snr_at(1.0),
            None
        );
    }

    #[test]
    fn coc_is_zero_in_focus_and_for_a_pinhole() {
        let f = facts();
        assert!(f.coc_px(2.0).unwrap().abs() < 1e-12);
        // At 4 m: A = 25 mm, c = 25 * 2000 / 4000 * 50 / 1950 = 0.3205 mm = 64.1 px of 5 um.
        let c = f.coc_px(4.0).unwrap();
        assert!((c - 0.320_51 / 0.005).abs() < 0.01, "{c}");
        let pinhole = CameraFacts {
            focus_distance_m: None,
            ..f
        };
        assert_eq!(pinhole.coc_px(4.0), Some(0.0));
    }
}
