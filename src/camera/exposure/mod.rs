//! Photographic exposure: exposure value, the camera equation, photon counts, the
//! reflected-light meter, sensor saturation, the standard third-stop series and the automatic
//! exposure modes of a camera (aperture and shutter priority, program, auto ISO).
//!
//! Units: luminance in cd/m² (nits), illuminance in lux, exposure in lux seconds, time in
//! seconds, ISO speed as the arithmetic ISO number (ISO 12232 / ISO 5800 "S"), angles in
//! radians, f-numbers dimensionless. All math is `f64`.
//!
//! Standards: the exposure value follows APEX (ASA PH2.5-1960) and ISO 2720
//! (`N^2 / t = L S / K`, reflected-light meter constant `K` = 12.5 cd s/m²); the sensor-plane
//! illuminance follows the camera equation for a distant object and a thin lens in air (Ray,
//! "Applied Photographic Optics", 3rd ed., section 14.2; ISO 2720 annex); saturation follows
//! the ISO 12232 saturation-based speed `S_sat = 78 / H_sat`.
//!
//! Degenerate inputs: the plain formulas (`ev`, `camera_equation_lux`, ...) expect validated
//! positive, finite inputs and return finite values for them; functions that solve for a
//! setting return `Option` (`None` where no positive finite setting exists); the snapping
//! functions return `None` for NaN or non-positive values; [`choose_exposure`] sanitises
//! every input (documented there) and never returns NaN.
//!
//! One concept per file: [`formulas`] (the exposure value, the camera equation, the meter,
//! saturation and reciprocity), [`series`] (the third-stop markings and snapping),
//! [`settings`] (the three settings and the PASM modes) and [`auto`] (the automatic choice,
//! [`choose_exposure`]). Everything is re-exported here: `crate::camera::exposure::ev` and
//! `crate::camera::exposure::choose_exposure` are the paths to use.

pub mod auto;
pub mod formulas;
pub mod series;
pub mod settings;

pub use auto::*;
pub use formulas::*;
pub use series::*;
pub use settings::*;

/// `Some(x)` when `x` is positive and finite.
fn positive_finite(x: f64) -> Option<f64> {
    (x > 0.0 && x.is_finite()).then_some(x)
}
