//! The standard third-stop series of f-numbers (ISO 517 markings), shutter times and ISO
//! speeds (ISO 12232 / ISO 5800), and snapping a value to the nearest marking in stops.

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

/// Shortest time of [`SHUTTER_THIRD_STOPS_S`], seconds.
pub(super) const SHUTTER_MIN_S: f64 = 1.0 / 8000.0;
/// Longest time of [`SHUTTER_THIRD_STOPS_S`], seconds.
pub(super) const SHUTTER_MAX_S: f64 = 30.0;

/// Relative tolerance for "on the limit" comparisons.
pub(super) const EPS: f64 = 1e-9;

/// Relative tolerance within which a given limit is taken as the marking it is near: a
/// `slowest_shutter_s` of 0.016666666 (or 0.0167) is 1/60 s. Neighbouring third-stop
/// markings differ by 15 % or more, so 1 % never confuses two of them.
pub const MARKING_TOLERANCE: f64 = 0.01;

/// `x` replaced by the marking of `series` nearest to it when within [`MARKING_TOLERANCE`]
/// (relative), else `x` itself.
pub(super) fn on_marking(series: &[f64], x: f64) -> f64 {
    match snap_log_nearest(series, x) {
        Some(m) if (x / m - 1.0).abs() <= MARKING_TOLERANCE => m,
        _ => x,
    }
}

/// The smallest series value >= `x` (within EPS), or the largest value if none.
pub(super) fn series_ceil(series: &[f64], x: f64) -> f64 {
    series
        .iter()
        .copied()
        .find(|&v| v >= x * (1.0 - EPS))
        .unwrap_or(series[series.len() - 1])
}

/// The largest series value <= `x` (within EPS), or the smallest value if none.
pub(super) fn series_floor(series: &[f64], x: f64) -> f64 {
    series
        .iter()
        .rev()
        .copied()
        .find(|&v| v <= x * (1.0 + EPS))
        .unwrap_or(series[0])
}
