//! The exposure formulas: exposure value (APEX, ISO 2720), the camera equation (Ray, "Applied
//! Photographic Optics", section 14.2), photon counts, the reflected-light meter equation
//! `N^2 / t = L S / K`, ISO 12232 saturation, reciprocity, motion-blur streaks and
//! rolling-shutter skew.
//!
//! Units as in [`super`]: cd/m², lux, lux seconds, seconds, arithmetic ISO, radians; all `f64`.
//! The plain formulas expect positive, finite inputs; those that solve for a setting return
//! `None` where no positive finite setting exists.

use super::positive_finite;
use std::f64::consts::PI;

/// Reflected-light meter calibration constant `K`, cd s m⁻² (ISO 2720:1974, which allows
/// 10.6 to 13.4; Canon, Nikon and Sekonic use 12.5): `N^2 / t = L S / K`.
pub const METER_CONSTANT_K: f64 = 12.5;

/// The ISO 12232 saturation-based speed constant, lux s: `S_sat = 78 / H_sat`.
pub const ISO_12232_SATURATION_CONSTANT: f64 = 78.0;

/// The fraction of saturation an 18 % grey was *meant* to reach when ISO 12232 chose the
/// constant 78: `0.18 / sqrt(2)` = 0.1273 (18 % grey, half a stop of headroom for specular
/// highlights). 78 is the rounded `10 sqrt(2) / 0.18` = 78.57 with the ISO 12232 mean exposure
/// `H = 10 / S`; the camera equation with `K` = 12.5 gives
/// [`fraction_of_saturation_for_metered_grey`] = 0.1259 instead (see there).
pub const ISO_12232_DESIGN_GREY_FRACTION: f64 = 0.127_279_220_613_578_55;

/// Planck constant, J s (SI 2019 exact value).
pub const PLANCK_CONSTANT_J_S: f64 = 6.626_070_15e-34;

/// Speed of light in vacuum, m/s (SI exact value).
pub const SPEED_OF_LIGHT_M_S: f64 = 299_792_458.0;

/// Maximum luminous efficacy `K_m`, lm/W, at 540 THz (555.016 nm): the SI definition of the
/// candela. 1 lx of 555 nm light is 1/683 W/m².
pub const LUMINOUS_EFFICACY_LM_PER_W: f64 = 683.0;

/// Photons per µm² delivered by an exposure of 1 lux s of monochromatic 555 nm light:
/// `(1 / 683 W m⁻²) / (h c / 555 nm) * 1e-12 m²/µm²` = 4.0907e3 (computed from the SI
/// constants, photopic `V(555 nm)` = 1).
pub const PHOTONS_PER_UM2_PER_LUX_S_555NM: f64 =
    1.0 / LUMINOUS_EFFICACY_LM_PER_W / (PLANCK_CONSTANT_J_S * SPEED_OF_LIGHT_M_S / 555e-9) * 1e-12;

/// Photons per µm² per lux s of monochromatic light of `wavelength_nm` whose CIE photopic
/// luminous efficiency is `v_lambda` (1 at 555 nm): `(1 / (683 V)) / (h c / lambda) * 1e-12`.
/// `v_lambda > 0`.
pub fn photons_per_um2_per_lux_s(wavelength_nm: f64, v_lambda: f64) -> f64 {
    let joules_per_photon = PLANCK_CONSTANT_J_S * SPEED_OF_LIGHT_M_S / (wavelength_nm * 1e-9);
    1.0 / (LUMINOUS_EFFICACY_LM_PER_W * v_lambda) / joules_per_photon * 1e-12
}

/// Exposure value (APEX, at the ISO the setting is used with), `EV = log2(N^2 / t)`, for
/// f-number `n` and exposure time `t_s` seconds. f/16 at 1/125 s is EV 14.966.
pub fn ev(n: f64, t_s: f64) -> f64 {
    (n * n / t_s).log2()
}

/// Exposure value normalised to ISO 100, `EV100 = log2(N^2 / t) - log2(S / 100)` (APEX
/// `Ev = Av + Tv`, `Sv` relative to ISO 100): the scene brightness a setting suits.
pub fn ev100(n: f64, t_s: f64, iso: f64) -> f64 {
    ev(n, t_s) - (iso / 100.0).log2()
}

/// Sensor-plane illuminance in lux from scene luminance `luminance_nits` (cd/m²): the camera
/// equation `E = (pi/4) L T cos^4(theta) / (N^2 (1 + m)^2)` (Ray, "Applied Photographic
/// Optics", section 14.2) with lens transmittance `transmittance` (0..1), off-axis angle
/// `off_axis_rad` (natural cos⁴ vignetting) and magnification `magnification` (the working
/// f-number `N (1 + m)` of a lens with unit pupil magnification; `m = 0` for a distant object,
/// which is what PHYSICS.md's numbers use). L = 1000, N = 4, T = 0.9 gives 44.18 lx on axis
/// and 24.85 lx at 30°.
pub fn camera_equation_lux(
    luminance_nits: f64,
    n: f64,
    transmittance: f64,
    off_axis_rad: f64,
    magnification: f64,
) -> f64 {
    let c2 = off_axis_rad.cos().powi(2);
    PI / 4.0 * luminance_nits * transmittance * c2 * c2 / (n * n * (1.0 + magnification).powi(2))
}

/// The on-axis sensor illuminance (lux) of ISETCam and the EMVA 1288 simulator,
/// `E = pi L T / (1 + 4 N^2)`: the exact irradiance of a Lambertian source through an exit
/// pupil of half-angle `u` with `tan u = 1 / (2N)` (`sin^2 u = 1 / (1 + 4N^2)`). At f/4, T = 1,
/// L = 1000 it gives 48.33 lx against the camera equation's 49.09 lx (1.6 % less).
pub fn camera_equation_isetcam_lux(luminance_nits: f64, n: f64, transmittance: f64) -> f64 {
    PI * luminance_nits * transmittance / (1.0 + 4.0 * n * n)
}

/// Photometric exposure `H = E t`, lux s, from illuminance `e_lux` and time `t_s` seconds.
pub fn exposure_lux_s(e_lux: f64, t_s: f64) -> f64 {
    e_lux * t_s
}

/// The sensor exposure (lux s) that saturates a sensor rated at ISO `iso` under ISO 12232
/// saturation-based speed, `H_sat = 78 / S`.
pub fn saturation_exposure_lux_s(iso: f64) -> f64 {
    ISO_12232_SATURATION_CONSTANT / iso
}

/// Luminance (cd/m²) of a Lambertian surface of reflectance `reflectance` (0..1) under
/// illuminance `illuminance_lux`: `L = rho E / pi`. An 18 % grey card in 55 850 lx sunlight
/// is 3200 cd/m².
pub fn lambertian_luminance_nits(reflectance: f64, illuminance_lux: f64) -> f64 {
    reflectance * illuminance_lux / PI
}

/// Exposure time (s) a reflected-light meter (ISO 2720, `N^2 / t = L S / K`) sets for
/// luminance `luminance_nits` at f-number `n` and ISO `iso`: `t = K N^2 / (L S)`. L = 100,
/// f/2.8, ISO 100 gives 0.0098 s. `None` when the result is not positive and finite (a black
/// or infinitely bright scene, or a NaN or non-positive input).
pub fn metered_shutter_s(luminance_nits: f64, n: f64, iso: f64) -> Option<f64> {
    positive_finite(METER_CONSTANT_K * n * n / (luminance_nits * iso)).filter(|_| n > 0.0)
}

/// f-number a reflected-light meter (ISO 2720) sets for luminance `luminance_nits`, exposure
/// time `t_s` and ISO `iso`: `N = sqrt(L S t / K)`. L = 1000, 1/60 s, ISO 100 gives 11.55.
/// `None` when the result is not positive and finite.
pub fn metered_f_number(luminance_nits: f64, t_s: f64, iso: f64) -> Option<f64> {
    let n2 = positive_finite(luminance_nits * iso * t_s / METER_CONSTANT_K)?;
    Some(n2.sqrt())
}

/// The luminance (cd/m²) for which a reflected-light meter (ISO 2720) gives the setting
/// `n`, `t_s`, `iso`: `L = K N^2 / (t S)`. Sunny 16 (f/16, t = 1/S) is `K N^2` = 3200 cd/m².
pub fn metered_luminance_nits(n: f64, t_s: f64, iso: f64) -> f64 {
    METER_CONSTANT_K * n * n / (t_s * iso)
}

/// Fraction of ISO 12232 saturation (`H / H_sat`, `H_sat = 78 / S`) reached by a surface of
/// luminance `luminance_nits` photographed at `n`, `t_s`, `iso` through an ideal lens (camera
/// equation on axis, T = 1, distant object).
pub fn fraction_of_saturation(luminance_nits: f64, n: f64, t_s: f64, iso: f64) -> f64 {
    exposure_lux_s(camera_equation_lux(luminance_nits, n, 1.0, 0.0, 0.0), t_s) / saturation_exposure_lux_s(iso)
}

/// Fraction of ISO 12232 saturation reached by whatever a reflected-light meter metered
/// (an 18 % grey card, or any surface: the meter maps the metered luminance to the same
/// exposure), derived from first principles: the meter sets `L t / N^2 = K / S`, the camera
/// equation (on axis, T = 1, distant object) gives `H = (pi/4) L t / N^2 = (pi/4) K / S`, and
/// `H / H_sat = (pi/4) K / 78 = (pi/4) 12.5 / 78` = 0.125865.
///
/// PHYSICS.md states 12.7 %: that is the ISO 12232 design intent `0.18 / sqrt(2)` = 0.12728
/// ([`ISO_12232_DESIGN_GREY_FRACTION`]), which the rounded constant 78 only approximates; no
/// combination of `K` = 12.5, T, cos⁴ or the 18 % reflectance reproduces it (T < 1 or
/// off-axis only lower the value, the reflectance cancels because the meter reads the card
/// itself). The first-principles value is 1.1 % (0.016 stop) below 12.7 %.
pub fn fraction_of_saturation_for_metered_grey() -> f64 {
    PI / 4.0 * METER_CONSTANT_K / ISO_12232_SATURATION_CONSTANT
}

/// Relative exposure of a setting, `t / N^2` (s): by reciprocity (Bunsen-Roscoe; an ideal
/// linear sensor) the response depends only on this. f/2.8 1/100 against f/4 1/50 is 0.980
/// (nominal markings are rounded).
pub fn relative_exposure(n: f64, t_s: f64) -> f64 {
    t_s / (n * n)
}

/// Length in pixels of the motion-blur streak of a point moving at `speed_m_s` perpendicular
/// to the optical axis at distance `distance_m`, imaged with focal length `f_mm` and pixel
/// pitch `pixel_pitch_um` during exposure `t_s`: `(f v / Z) t / pitch` (pinhole projection).
/// 10 m/s at 20 m, 50 mm, 5 µm, 1/250 s gives 20 px.
pub fn motion_blur_streak_px(f_mm: f64, speed_m_s: f64, distance_m: f64, t_s: f64, pixel_pitch_um: f64) -> f64 {
    f_mm * 1000.0 * speed_m_s / distance_m * t_s / pixel_pitch_um
}

/// Rolling-shutter skew in pixels per row, `u_dot * t_row`, for image motion `u_dot_px_s`
/// (pixels per second along the row) and row readout time `row_time_s` (seconds). 5000 px/s
/// and 10 µs rows give 0.05 px/row.
pub fn rolling_shutter_skew_px_per_row(u_dot_px_s: f64, row_time_s: f64) -> f64 {
    u_dot_px_s * row_time_s
}
