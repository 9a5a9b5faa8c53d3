//! Automatic exposure: the choice of settings a camera's exposure modes make from a metered
//! luminance (aperture and shutter priority, program, auto ISO), after the ISO 2720 meter
//! equation with compensation, `t S / N^2 = K 2^c / L`.

use super::formulas::METER_CONSTANT_K;
use super::positive_finite;
use super::series::{
    EPS, F_NUMBERS_THIRD_STOPS, ISO_THIRD_STOPS, SHUTTER_MAX_S, SHUTTER_MIN_S, SHUTTER_THIRD_STOPS_S, on_marking,
    series_ceil, series_floor, snap_f_number, snap_iso, snap_shutter_s,
};
use super::settings::{ExposureMode, ExposureSettings};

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
/// `slowest_shutter_s` or auto-ISO bound within [`MARKING_TOLERANCE`](super::MARKING_TOLERANCE) of a marking is that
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
    let (n_lo, n_hi) = sanitised_lens_limits(lens_limits);
    let (iso_lo, iso_hi) = (ISO_THIRD_STOPS[0], ISO_THIRD_STOPS[33]);
    let f_eq = positive_finite(f_eq_mm).unwrap_or(50.0);
    let given = ExposureSettings {
        f_number: kept_f_number(given.f_number, lens_limits),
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

/// The f-number [`choose_exposure`] works with for a given f-number `given_n` on a lens of
/// limits `lens_limits` (`(min_n, max_n)`), sanitised as documented there: f/8 when `given_n`
/// is not positive and finite, then clamped to the (sanitised) limits. It is the chosen
/// f-number of the modes that keep it (manual and aperture priority), known before metering.
pub fn kept_f_number(given_n: f64, lens_limits: (f64, f64)) -> f64 {
    let (n_lo, n_hi) = sanitised_lens_limits(lens_limits);
    positive_finite(given_n).unwrap_or(8.0).clamp(n_lo, n_hi)
}

/// Lens limits as [`choose_exposure`] uses them: not positive and finite -> f/1 and f/64,
/// swapped if reversed, clamped to f/0.5 .. f/128.
fn sanitised_lens_limits(lens_limits: (f64, f64)) -> (f64, f64) {
    let lo = positive_finite(lens_limits.0).unwrap_or(F_NUMBERS_THIRD_STOPS[0]);
    let hi = positive_finite(lens_limits.1).unwrap_or(F_NUMBERS_THIRD_STOPS[36]);
    (
        lo.min(hi).clamp(LENS_N_MIN, LENS_N_MAX),
        lo.max(hi).clamp(LENS_N_MIN, LENS_N_MAX),
    )
}

/// The widest f-number `choose_exposure` accepts as a lens limit: f/0.5, the limit of an
/// aplanatic lens in air (`N = 1 / (2 sin u)`, `u` <= 90°).
const LENS_N_MIN: f64 = 0.5;
/// The narrowest f-number `choose_exposure` accepts as a lens limit.
const LENS_N_MAX: f64 = 128.0;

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

    /// The settings of f-number `n` and ISO `s` with the shutter time they need (snapped to
    /// a marking when `snap`).
    fn with_shutter(&self, n: f64, s: f64, snap: bool) -> ExposureSettings {
        let t = self.t_for(n, s);
        let t = if snap { self.snap_t(t) } else { t };
        ExposureSettings {
            f_number: n,
            shutter_s: t,
            iso: s,
        }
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
                self.with_shutter(n, s, snap)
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
                self.with_shutter(n, s, snap)
            }
        }
    }
}
