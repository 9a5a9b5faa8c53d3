//! The exposure program of a camera as the scene file sets it: the mode (manual, aperture
//! or shutter priority, program), the given values, metering and auto ISO; and the step that
//! meters a rendered luminance image and decides the settings.

use crate::camera::Camera;
use crate::camera::exposure::{
    AutoIso, ExposureChoice, ExposureMode, ExposureSettings, choose_exposure, kept_f_number,
};
use crate::camera::imaging::Imaging;
use crate::camera::metering::{MeteringPattern, meter};
use crate::math::{Vec3, luminance};

/// Widest and narrowest f-number the simulated lens can be set to.
pub const LENS_LIMITS: (f64, f64) = (1.0, 64.0);

/// How a camera chooses its exposure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExposureProgram {
    /// The PASM mode.
    pub mode: ExposureMode,
    /// The given f-number, shutter time and ISO (those the mode keeps).
    pub given: ExposureSettings,
    /// Exposure compensation, EV (+1 doubles the exposure).
    pub compensation_ev: f64,
    /// The metering pattern, for the full-resolution image.
    pub metering: MeteringPattern,
    /// Automatic ISO, if on.
    pub auto_iso: Option<AutoIso>,
    /// Lens transmittance T in (0, 1].
    pub transmittance: f64,
    /// Whether natural vignetting (cos^4) applies.
    pub natural_vignetting: bool,
}

impl Default for ExposureProgram {
    /// Program mode, centre-weighted metering, ISO 100, no compensation, T = 1, vignetting on.
    fn default() -> Self {
        Self {
            mode: ExposureMode::Program,
            given: ExposureSettings {
                f_number: 8.0,
                shutter_s: 1.0 / 125.0,
                iso: 100.0,
            },
            compensation_ev: 0.0,
            metering: MeteringPattern::CenterWeighted {
                sigma_frac: crate::camera::metering::DEFAULT_CENTER_SIGMA_FRAC,
            },
            auto_iso: None,
            transmittance: 1.0,
            natural_vignetting: true,
        }
    }
}

impl ExposureProgram {
    /// Whether the mode chooses the f-number (so a thin lens's depth of field is known only
    /// after metering).
    pub fn chooses_f_number(&self) -> bool {
        matches!(self.mode, ExposureMode::ShutterPriority | ExposureMode::Program)
    }

    /// The f-number of the frame when the mode keeps it (manual, aperture priority): the
    /// given one as [`choose_exposure`] sanitises it (clamped to [`LENS_LIMITS`]), equal to the
    /// `settings.f_number` that [`ExposureProgram::choose`] returns, but known before metering,
    /// so that the ray generator can take it from the settings. `None` where the meter chooses
    /// it (shutter priority, program).
    pub fn kept_f_number(&self) -> Option<f64> {
        (!self.chooses_f_number()).then(|| kept_f_number(self.given.f_number, LENS_LIMITS))
    }

    /// The f-number known without metering: the kept one ([`ExposureProgram::kept_f_number`])
    /// where the mode keeps it, else the given one (f/8 unless the file set it). A frame
    /// (`frame::render_frame_at`) meters a pre-render instead where the mode chooses the
    /// f-number of a thin lens; this is the value for the uses that do not meter: a bare
    /// `PathTracer` and the Mitsuba export.
    pub fn unmetered_f_number(&self) -> f64 {
        self.kept_f_number().unwrap_or(self.given.f_number)
    }

    /// Meters `radiance` (RGB nits, `width` x `height`, which may be a smaller pre-render of
    /// `camera`'s image: a spot is scaled to it) and decides the settings.
    pub fn choose(&self, camera: &Camera, radiance: &[Vec3], width: u32, height: u32) -> ExposureChoice {
        let lum: Vec<f32> = radiance.iter().map(|c| luminance(*c)).collect();
        let pattern = match self.metering {
            MeteringPattern::Spot { center, diameter_frac } if (width, height) != (camera.width, camera.height) => {
                // Same normalised image position in the pre-render: (c - c_full) s + c_pre, with
                // s the pixel scale (square pixels; the aspect ratio may differ).
                let s = width as f64 / camera.width as f64;
                let pre = camera.with_resolution(width, height);
                let (cx, cy) = (camera.cx as f64, camera.cy as f64);
                MeteringPattern::Spot {
                    center: ((center.0 - cx) * s + pre.cx as f64, (center.1 - cy) * s + pre.cy as f64),
                    diameter_frac,
                }
            }
            p => p,
        };
        let metered = meter(&lum, width as usize, height as usize, pattern);
        let f_eq = camera.lens.focal_length_35mm_equiv() as f64;
        choose_exposure(
            self.mode,
            metered,
            self.compensation_ev,
            self.given,
            self.auto_iso,
            f_eq,
            LENS_LIMITS,
        )
    }

    /// The image formation that `settings` give with this program's lens properties.
    pub fn imaging(&self, settings: ExposureSettings) -> Imaging {
        Imaging {
            settings,
            transmittance: self.transmittance,
            natural_vignetting: self.natural_vignetting,
            close_focus_correction: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Pinhole;
    use crate::math::{Mat3, Vec3};

    #[test]
    fn kept_f_number_is_the_chosen_one_before_metering() {
        let lens = Pinhole {
            focal_length_mm: 50.0,
            sensor_width_mm: 36.0,
            sensor_height_mm: 24.0,
        };
        let mut cam = Camera::new(8, 8, lens, Vec3::ZERO, Mat3::IDENTITY);
        for mode in [
            ExposureMode::Manual,
            ExposureMode::AperturePriority,
            ExposureMode::ShutterPriority,
            ExposureMode::Program,
        ] {
            // Inside the lens limits, below and above them (the loader takes 0.5 .. 256).
            for n in [2.8, 0.7, 200.0] {
                cam.exposure.mode = mode;
                cam.exposure.given.f_number = n;
                let kept = cam.exposure.kept_f_number();
                assert_eq!(kept.is_none(), cam.exposure.chooses_f_number(), "{mode:?}");
                for nits in [1e-3, 50.0, 1e6] {
                    let c = cam.exposure.choose(&cam, &[Vec3::splat(nits as f32); 64], 8, 8);
                    if let Some(k) = kept {
                        assert_eq!(c.settings.f_number, k, "{mode:?} f/{n} at {nits} nits");
                    }
                }
            }
        }
        cam.exposure.mode = ExposureMode::Manual;
        cam.exposure.given.f_number = 0.7;
        assert_eq!(cam.exposure.kept_f_number(), Some(1.0), "clamped to the lens limit f/1");
        assert_eq!(cam.exposure.unmetered_f_number(), 1.0);
        cam.exposure.mode = ExposureMode::Program;
        assert_eq!(
            cam.exposure.unmetered_f_number(),
            0.7,
            "the given one where the meter chooses it"
        );
    }

    #[test]
    fn spot_keeps_its_image_position_in_a_pre_render_of_another_aspect() {
        let lens = Pinhole {
            focal_length_mm: 50.0,
            sensor_width_mm: 36.0,
            sensor_height_mm: 27.0,
        };
        let mut cam = Camera::new(64, 48, lens, Vec3::ZERO, Mat3::IDENTITY);
        // Spot on the image centre; a 16 x 16 pre-render of the same horizontal view.
        cam.exposure.metering = MeteringPattern::Spot {
            center: (31.5, 23.5),
            diameter_frac: 0.05,
        };
        cam.exposure.mode = ExposureMode::AperturePriority;
        // A bright pixel where the spot lands (the centre) and dark elsewhere.
        let mut img = vec![Vec3::splat(1.0); 16 * 16];
        img[7 * 16 + 7] = Vec3::splat(100.0);
        img[7 * 16 + 8] = Vec3::splat(100.0);
        img[8 * 16 + 7] = Vec3::splat(100.0);
        img[8 * 16 + 8] = Vec3::splat(100.0);
        let c = cam.exposure.choose(&cam, &img, 16, 16);
        assert!(
            c.metered_luminance_nits > 50.0,
            "the spot meters the centre: {}",
            c.metered_luminance_nits
        );
    }
}
