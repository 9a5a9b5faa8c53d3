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

/// Nominal f-number markings in third stops, f/1 to f/64 (ISO 517 / camera markings; the exact
/// values are `2^(k/6)`, k = 0..36).
pub const F_NUMBERS_THIRD_STOPS: [f64; 37] = [
    1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.5, 2.8, 3.2, 3.5, 4.0, 4.5, 5.0, 5.6, 6.3, 7.1, 8.0, 9.0, 10.0, 11.0,
    13.0, 14.0, 16.0, 18.0, 20.0, 22.0, 25.0, 29.0, 32.0, 36.0, 40.0, 45.0, 51.0, 57.0, 64.0,
];

/// Nominal shutter-speed markings in third stops, seconds, 1/8000 s to 30 s (camera markings
/// after ISO 2720's series; the exact values are `2^(k/3)` s, k = -39..15).
pub const SHUTTER_THIRD_STOPS_S: [f64; 55] = [
    1.0 / 8000.0,
    1.0 / 6400.0,
    1.0 / 5000.0,
    1.0 / 4000.0,
    1.0 / 3200.0,
    1.0 / 2500.0,
    1.0 / 2000.0,
    1.0 / 1600.0,
    1.0 / 1250.0,
    1.0 / 1000.0,
    1.0 / 800.0,
    1.0 / 640.0,
    1.0 / 500.0,
    1.0 / 400.0,
    1.0 / 320.0,
    1.0 / 250.0,
    1.0 / 200.0,
    1.0 / 160.0,
    1.0 / 125.0,
    1.0 / 100.0,
    1.0 / 80.0,
    1.0 / 60.0,
    1.0 / 50.0,
    1.0 / 40.0,
    1.0 / 30.0,
    1.0 / 25.0,
    1.0 / 20.0,
    1.0 / 15.0,
    1.0 / 13.0,
    1.0 / 10.0,
    1.0 / 8.0,
    1.0 / 6.0,
    1.0 / 5.0,
    1.0 / 4.0,
    0.3,
    0.4,
    0.5,
    0.6,
    0.8,
    1.0,
    1.3,
    1.6,
    2.0,
    2.5,
    3.2,
    4.0,
    5.0,
    6.0,
    8.0,
    10.0,
    13.0,
    15.0,
    20.0,
    25.0,
    30.0,
];

/// ISO speed markings in third stops, ISO 50 to ISO 102400 (ISO 12232 / ISO 5800 series; the
/// exact values are `100 * 2^(k/3)`, k = -3..30).
pub const ISO_THIRD_STOPS: [f64; 34] = [
    50.0, 64.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 320.0, 400.0, 500.0, 640.0, 800.0, 1000.0, 1250.0, 1600.0,
    2000.0, 2500.0, 3200.0, 4000.0, 5000.0, 6400.0, 8000.0, 10000.0, 12800.0, 16000.0, 20000.0, 25600.0, 32000.0,
    40000.0, 51200.0, 64000.0, 80000.0, 102400.0,
];

/// The value of the ascending `series` nearest to `x` in log space (i.e. in stops); a tie
/// (within 1e-12 in natural log) goes to the smaller value. `+inf` snaps to the largest value.
/// `None` for NaN, `x <= 0` or an empty series.
pub fn snap_log_nearest(series: &[f64], x: f64) -> Option<f64> {
    if x.is_nan() || x <= 0.0 {
        return None;
    }
    if x.is_infinite() {
        return series.last().copied();
    }
    let lx = x.ln();
    let mut best: Option<(f64, f64)> = None;
    for &v in series {
        let d = (v.ln() - lx).abs();
        match best {
            Some((_, bd)) if d >= bd - 1e-12 => {}
            _ => best = Some((v, d)),
        }
    }
    best.map(|(v, _)| v)
}

/// The nearest third-stop f-number marking ([`F_NUMBERS_THIRD_STOPS`]) in stops; ties go to
/// the smaller (faster, wider) f-number. `None` for NaN or `n <= 0`.
pub fn snap_f_number(n: f64) -> Option<f64> {
    snap_log_nearest(&F_NUMBERS_THIRD_STOPS, n)
}

/// The nearest third-stop shutter marking ([`SHUTTER_THIRD_STOPS_S`]) in stops, seconds; ties
/// go to the shorter (faster) time. `None` for NaN or `t_s <= 0`.
pub fn snap_shutter_s(t_s: f64) -> Option<f64> {
    snap_log_nearest(&SHUTTER_THIRD_STOPS_S, t_s)
}

/// The nearest third-stop ISO marking ([`ISO_THIRD_STOPS`]) in stops; ties go to the lower
/// ISO. `None` for NaN or `iso <= 0`.
pub fn snap_iso(iso: f64) -> Option<f64> {
    snap_log_nearest(&ISO_THIRD_STOPS, iso)
}

/// The camera's exposure modes (the PASM dial).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExposureMode {
    /// All three settings as given (auto ISO, if on, sets the ISO).
    Manual,
    /// The f-number is given; the meter sets the shutter time (Av / A).
    AperturePriority,
    /// The shutter time is given; the meter sets the f-number (Tv / S).
    ShutterPriority,
    /// The meter sets both along the program line of [`choose_exposure`] (P).
    Program,
}

impl ExposureMode {
    /// Parses a scene-file name: "manual", "aperture_priority", "shutter_priority",
    /// "program". `None` for anything else.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "manual" => Some(Self::Manual),
            "aperture_priority" => Some(Self::AperturePriority),
            "shutter_priority" => Some(Self::ShutterPriority),
            "program" => Some(Self::Program),
            _ => None,
        }
    }

    /// The scene-file name (the inverse of [`ExposureMode::from_name`]).
    pub fn name(self) -> &'static str {
        match self {
            Self::Manual => "manual",
            Self::AperturePriority => "aperture_priority",
            Self::ShutterPriority => "shutter_priority",
            Self::Program => "program",
        }
    }
}

/// The three exposure settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExposureSettings {
    /// f-number (dimensionless, `f / A`).
    pub f_number: f64,
    /// Exposure time, seconds.
    pub shutter_s: f64,
    /// ISO speed (arithmetic, ISO 12232).
    pub iso: f64,
}

impl ExposureSettings {
    /// EV100 of these settings (see [`ev100`]).
    pub fn ev100(&self) -> f64 {
        ev100(self.f_number, self.shutter_s, self.iso)
    }

    /// `t S / N^2` (s): the quantity a reflected-light meter fixes (`= K / L`); twice as large
    /// is one stop more exposure.
    pub fn exposure_index(&self) -> f64 {
        self.shutter_s * self.iso / (self.f_number * self.f_number)
    }
}

/// Automatic ISO: the range it may use and the slowest shutter time it accepts before it
/// raises the ISO.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutoIso {
    /// Lowest ISO (used whenever light allows).
    pub min_iso: f64,
    /// Highest ISO.
    pub max_iso: f64,
    /// The slowest shutter time, seconds, before the ISO goes up; `None` = the `1 / f_eq`
    /// hand-holding rule (f_eq the 35 mm-equivalent focal length in millimetres).
    pub slowest_shutter_s: Option<f64>,
}

/// What [`choose_exposure`] decided, and what it computed before snapping to the series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExposureChoice {
    /// The settings, on the third-stop series (the lens limits themselves also count as
    /// settable f-numbers; manual mode keeps the given values).
    pub settings: ExposureSettings,
    /// The metered luminance used, cd/m² (after sanitising, see [`choose_exposure`]).
    pub metered_luminance_nits: f64,
    /// EV100 the meter asks for including the compensation: `log2(100 L / K) - compensation`.
    pub ev100: f64,
    /// The same decision with continuous settings (no snapping; the same limits and clamps).
    pub exact_before_snapping: ExposureSettings,
    /// `log2` of the chosen exposure over the metered-and-compensated target: 0 for a
    /// correct exposure, positive for brighter (from snapping, or a limit that was hit).
    pub exposure_error_ev: f64,
}

/// The lowest metered luminance [`choose_exposure`] uses, cd/m² (a black frame is metered as
/// this: every setting then sits at its dark limit).
pub const MIN_METERED_LUMINANCE_NITS: f64 = 1e-6;

/// The highest metered luminance [`choose_exposure`] uses, cd/m² (the sun's disk is 1.6e9).
pub const MAX_METERED_LUMINANCE_NITS: f64 = 1e12;

/// Chooses exposure settings the way a camera's automatic exposure does, from the metered
/// luminance `metered_luminance_nits` (cd/m², e.g. from [`crate::camera::metering::meter`])
/// under the ISO 2720 meter equation with compensation: `t S / N^2 = K 2^c / L` (so +1 EV
/// doubles the exposure).
///
/// - `Manual`: `given` as it is; with `auto_iso` the ISO is solved for (snapped to the
///   nearest marking within `[min_iso, max_iso]`).
/// - `AperturePriority`: keeps `given.f_number` (clamped to `lens_limits`), solves `t` and
///   snaps it to the nearest marking. With `auto_iso`, ISO = `min_iso` unless `t` would be
///   slower than the slowest-shutter rule (`slowest_shutter_s`, default `1 / f_eq_mm`); then
///   the ISO rises to the lowest marking that keeps `t` within the rule (capped at `max_iso`,
///   beyond which `t` gets slower), and `t` is not snapped past the rule.
/// - `ShutterPriority`: keeps `given.shutter_s`, solves `N`, snaps it to the nearest marking
///   and clamps it to `lens_limits`. With `auto_iso`, the ISO rises above `min_iso` only when
///   `N` would have to be wider than the lens opens.
/// - `Program`: the APEX program line `Av = Tv = EV / 2` (`N^2 = 1 / t`: f/8 at 1/64 s for
///   EV 12), with `Av` clamped to the lens limits; where that `t` is slower than the
///   slowest-shutter rule the aperture opens (to the lens limit) to keep `t` at the rule, then
///   auto ISO rises as in aperture priority; where `t` would be faster than 1/8000 s the
///   aperture closes (to the lens limit). `N` is snapped first, then `t` is solved for the
///   snapped `N` and snapped, so the result exposes within half the widest shutter step
///   (< 1/3 stop) unless a limit is hit.
///
/// Without `auto_iso` the ISO is `given.iso`. Exposure times stay within the series range
/// 1/8000 s .. 30 s and f-numbers within `lens_limits` (`(min_n, max_n)`), so a limit can leave
/// the result over- or underexposed: see [`ExposureChoice::exposure_error_ev`].
///
/// Sanitising (never panics, never NaN): the luminance is clamped to
/// [`MIN_METERED_LUMINANCE_NITS`] .. [`MAX_METERED_LUMINANCE_NITS`] (NaN or <= 0 -> the
/// minimum); a NaN compensation is 0, and it is clamped to ±30 EV; lens limits that are not
/// positive and finite become f/1 and f/64 (swapped if reversed), and all are clamped to
/// f/0.5 (the aplanatic limit in air) .. f/128; a non-positive `f_eq_mm`
/// becomes 50 mm; given values that are not positive and finite become f/8, 1/125 s, ISO 100,
/// and given times and ISOs are clamped to the series ranges; auto-ISO bounds likewise
/// (swapped if reversed); a non-positive `slowest_shutter_s` means the `1 / f_eq` rule. A
/// `slowest_shutter_s` or auto-ISO bound within [`MARKING_TOLERANCE`] of a marking is that
/// marking (0.016666666 s is 1/60 s, which the rule then allows).
pub fn choose_exposure(
    mode: ExposureMode,
    metered_luminance_nits: f64,
    compensation_ev: f64,
    given: ExposureSettings,
    auto_iso: Option<AutoIso>,
    f_eq_mm: f64,
    lens_limits: (f64, f64),
) -> ExposureChoice {
    let l = if metered_luminance_nits.is_nan() {
        MIN_METERED_LUMINANCE_NITS
    } else {
        metered_luminance_nits.clamp(MIN_METERED_LUMINANCE_NITS, MAX_METERED_LUMINANCE_NITS)
    };
    let c = if compensation_ev.is_nan() {
        0.0
    } else {
        compensation_ev.clamp(-30.0, 30.0)
    };
    let (n_lo, n_hi) = {
        let lo = positive_finite(lens_limits.0).unwrap_or(F_NUMBERS_THIRD_STOPS[0]);
        let hi = positive_finite(lens_limits.1).unwrap_or(F_NUMBERS_THIRD_STOPS[36]);
        (
            lo.min(hi).clamp(LENS_N_MIN, LENS_N_MAX),
            lo.max(hi).clamp(LENS_N_MIN, LENS_N_MAX),
        )
    };
    let (iso_lo, iso_hi) = (ISO_THIRD_STOPS[0], ISO_THIRD_STOPS[33]);
    let f_eq = positive_finite(f_eq_mm).unwrap_or(50.0);
    let given = ExposureSettings {
        f_number: positive_finite(given.f_number).unwrap_or(8.0).clamp(n_lo, n_hi),
        shutter_s: positive_finite(given.shutter_s)
            .unwrap_or(1.0 / 125.0)
            .clamp(SHUTTER_MIN_S, SHUTTER_MAX_S),
        iso: positive_finite(given.iso).unwrap_or(100.0).clamp(iso_lo, iso_hi),
    };
    let auto = auto_iso.map(|a| {
        let lo = positive_finite(a.min_iso).unwrap_or(100.0).clamp(iso_lo, iso_hi);
        let hi = positive_finite(a.max_iso).unwrap_or(6400.0).clamp(iso_lo, iso_hi);
        let slowest = a.slowest_shutter_s.and_then(positive_finite).map_or_else(
            || (1.0 / f_eq).clamp(SHUTTER_MIN_S, SHUTTER_MAX_S),
            |t| on_marking(&SHUTTER_THIRD_STOPS_S, t.clamp(SHUTTER_MIN_S, SHUTTER_MAX_S)),
        );
        let (lo, hi) = (on_marking(&ISO_THIRD_STOPS, lo), on_marking(&ISO_THIRD_STOPS, hi));
        AutoLimits {
            iso_lo: lo.min(hi),
            iso_hi: lo.max(hi),
            slowest_s: slowest,
        }
    });
    let q = METER_CONSTANT_K * c.exp2() / l;
    let p = Problem {
        mode,
        q,
        given,
        auto,
        n_lo,
        n_hi,
        slowest_s: auto.map_or((1.0 / f_eq).clamp(SHUTTER_MIN_S, SHUTTER_MAX_S), |a| a.slowest_s),
    };
    let settings = p.solve(true);
    let exact = p.solve(false);
    ExposureChoice {
        settings,
        metered_luminance_nits: l,
        ev100: (100.0 * l / METER_CONSTANT_K).log2() - c,
        exact_before_snapping: exact,
        exposure_error_ev: (settings.exposure_index() / q).log2(),
    }
}

/// Shortest time of [`SHUTTER_THIRD_STOPS_S`], seconds.
const SHUTTER_MIN_S: f64 = 1.0 / 8000.0;
/// Longest time of [`SHUTTER_THIRD_STOPS_S`], seconds.
const SHUTTER_MAX_S: f64 = 30.0;
/// The widest f-number `choose_exposure` accepts as a lens limit: f/0.5, the limit of an
/// aplanatic lens in air (`N = 1 / (2 sin u)`, `u` <= 90°).
const LENS_N_MIN: f64 = 0.5;
/// The narrowest f-number `choose_exposure` accepts as a lens limit.
const LENS_N_MAX: f64 = 128.0;
/// Relative tolerance for "on the limit" comparisons.
const EPS: f64 = 1e-9;

/// Relative tolerance within which a given limit is taken as the marking it is near: a
/// `slowest_shutter_s` of 0.016666666 (or 0.0167) is 1/60 s. Neighbouring third-stop
/// markings differ by 15 % or more, so 1 % never confuses two of them.
pub const MARKING_TOLERANCE: f64 = 0.01;

/// `x` replaced by the marking of `series` nearest to it when within [`MARKING_TOLERANCE`]
/// (relative), else `x` itself.
fn on_marking(series: &[f64], x: f64) -> f64 {
    match snap_log_nearest(series, x) {
        Some(m) if (x / m - 1.0).abs() <= MARKING_TOLERANCE => m,
        _ => x,
    }
}

fn positive_finite(x: f64) -> Option<f64> {
    (x > 0.0 && x.is_finite()).then_some(x)
}

/// Sanitised auto-ISO limits.
#[derive(Clone, Copy)]
struct AutoLimits {
    iso_lo: f64,
    iso_hi: f64,
    slowest_s: f64,
}

/// The sanitised inputs of [`choose_exposure`]; `q = t S / N^2` is the target.
struct Problem {
    mode: ExposureMode,
    q: f64,
    given: ExposureSettings,
    auto: Option<AutoLimits>,
    n_lo: f64,
    n_hi: f64,
    /// The slowest-shutter rule, seconds: the auto-ISO limit, else `1 / f_eq`.
    slowest_s: f64,
}

/// The smallest series value >= `x` (within EPS), or the largest value if none.
fn series_ceil(series: &[f64], x: f64) -> f64 {
    series
        .iter()
        .copied()
        .find(|&v| v >= x * (1.0 - EPS))
        .unwrap_or(series[series.len() - 1])
}

/// The largest series value <= `x` (within EPS), or the smallest value if none.
fn series_floor(series: &[f64], x: f64) -> f64 {
    series
        .iter()
        .rev()
        .copied()
        .find(|&v| v <= x * (1.0 + EPS))
        .unwrap_or(series[0])
}

impl Problem {
    /// ISO that makes `t` equal `t_s` at `n`, clamped to the auto range; with `snap`, the
    /// lowest marking at or above it (so `t` does not exceed `t_s`), kept within the range.
    fn iso_for(&self, a: AutoLimits, n: f64, t_s: f64, snap: bool) -> f64 {
        let s = (self.q * n * n / t_s).clamp(a.iso_lo, a.iso_hi);
        if snap {
            series_ceil(&ISO_THIRD_STOPS, s).clamp(a.iso_lo, a.iso_hi)
        } else {
            s
        }
    }

    fn t_for(&self, n: f64, s: f64) -> f64 {
        (self.q * n * n / s).clamp(SHUTTER_MIN_S, SHUTTER_MAX_S)
    }

    fn n_for(&self, t: f64, s: f64) -> f64 {
        (t * s / self.q).sqrt().clamp(self.n_lo, self.n_hi)
    }

    /// Snaps `t` to the nearest marking, but not past the auto-ISO slowest-shutter rule when
    /// the unsnapped `t` keeps it.
    fn snap_t(&self, t: f64) -> f64 {
        let snapped = snap_shutter_s(t).unwrap_or(t);
        match self.auto {
            Some(a) if snapped > a.slowest_s * (1.0 + EPS) && t <= a.slowest_s * (1.0 + EPS) => {
                series_floor(&SHUTTER_THIRD_STOPS_S, a.slowest_s)
            }
            _ => snapped,
        }
    }

    fn solve(&self, snap: bool) -> ExposureSettings {
        let g = self.given;
        let base_iso = self.auto.map_or(g.iso, |a| a.iso_lo);
        match self.mode {
            ExposureMode::Manual => {
                let iso = match self.auto {
                    Some(a) => {
                        let s = (self.q * g.f_number * g.f_number / g.shutter_s).clamp(a.iso_lo, a.iso_hi);
                        if snap {
                            snap_iso(s).unwrap_or(s).clamp(a.iso_lo, a.iso_hi)
                        } else {
                            s
                        }
                    }
                    None => g.iso,
                };
                ExposureSettings { iso, ..g }
            }
            ExposureMode::AperturePriority => {
                let n = g.f_number;
                let mut s = base_iso;
                if let Some(a) = self.auto
                    && self.q * n * n / s > a.slowest_s * (1.0 + EPS)
                {
                    s = self.iso_for(a, n, a.slowest_s, snap);
                }
                let t = self.t_for(n, s);
                let t = if snap { self.snap_t(t) } else { t };
                ExposureSettings {
                    f_number: n,
                    shutter_s: t,
                    iso: s,
                }
            }
            ExposureMode::ShutterPriority => {
                let t = g.shutter_s;
                let mut s = base_iso;
                if let Some(a) = self.auto
                    && (t * s / self.q).sqrt() < self.n_lo * (1.0 - EPS)
                {
                    // The ISO that opens N to the lens limit: S = q N_lo^2 / t.
                    s = self.iso_for(a, self.n_lo, t, snap);
                }
                let n = self.n_for(t, s);
                let n = if snap {
                    snap_f_number(n).unwrap_or(n).clamp(self.n_lo, self.n_hi)
                } else {
                    n
                };
                ExposureSettings {
                    f_number: n,
                    shutter_s: t,
                    iso: s,
                }
            }
            ExposureMode::Program => {
                let mut s = base_iso;
                // EV = log2(N^2 / t) = log2(S / q); the APEX split Av = Tv = EV / 2 is N^2 = sqrt(S / q).
                let mut n = (s / self.q).sqrt().sqrt().clamp(self.n_lo, self.n_hi);
                if self.q * n * n / s > self.slowest_s * (1.0 + EPS) {
                    n = self.n_for(self.slowest_s, s);
                }
                if let Some(a) = self.auto
                    && self.q * n * n / s > a.slowest_s * (1.0 + EPS)
                {
                    s = self.iso_for(a, n, a.slowest_s, snap);
                }
                if self.q * n * n / s < SHUTTER_MIN_S {
                    n = self.n_for(SHUTTER_MIN_S, s);
                }
                if snap {
                    n = snap_f_number(n).unwrap_or(n).clamp(self.n_lo, self.n_hi);
                }
                let t = self.t_for(n, s);
                let t = if snap { self.snap_t(t) } else { t };
                ExposureSettings {
                    f_number: n,
                    shutter_s: t,
                    iso: s,
                }
            }
        }
    }
}
