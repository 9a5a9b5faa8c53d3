//! The sensor's parameters and the predictions of the EMVA 1288 linear camera model: mean
//! signal, temporal variance, signal-to-noise ratio, saturation and dynamic range.
//!
//! Reference: EMVA Standard 1288, "Standard for Characterization of Image Sensors and
//! Cameras", Release 4.0 Linear (European Machine Vision Association, 2021), the linear signal
//! and noise model: `mu_y = mu_y.dark + K eta mu_p`,
//! `sigma_y^2 = K^2 sigma_d^2 + sigma_q^2 + K (mu_y - mu_y.dark)`, where `sigma_d^2` is the
//! variance of every noise source in the dark, in electrons (read noise and the shot noise of
//! the dark current), `sigma_q^2 = 1/12 DN^2` the quantisation noise, `K` the system gain in
//! DN/e- and `eta` the quantum efficiency. The dark current doubles every
//! `dark_doubling_c` degrees (the standard's temperature model); DSNU and PRNU are the
//! standard's fixed-pattern (spatial) non-uniformities, not part of the temporal variance.
//!
//! Units: photons and electrons are counts per pixel and frame, signals in DN (digital
//! numbers), times in seconds, temperatures in degrees Celsius, pitch in micrometres, ISO the
//! arithmetic ISO speed. The simulation of a frame is in [`crate::sensor::noise`].

use crate::camera::exposure::{ISO_12232_SATURATION_CONSTANT, PHOTONS_PER_UM2_PER_LUX_S_555NM};

/// Why [`SensorParams::validate`] refused a parameter set: the first invalid parameter and
/// its value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InvalidSensorParams {
    /// The pixel pitch (µm) is not positive and finite.
    #[error("pixel_pitch_um must be > 0 (got {0})")]
    PixelPitch(f64),
    /// A quantum efficiency is outside [0, 1].
    #[error("quantum_efficiency must be in [0, 1] (got {0})")]
    QuantumEfficiency(f64),
    /// A parameter outside its range (not finite, negative, or zero where it must be positive).
    #[error("{name} is out of range (got {value})")]
    OutOfRange {
        /// The field's name, e.g. `full_well_e`.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The ADC resolution is not 1..=16 bits.
    #[error("bits must be 1..=16 (got {0})")]
    Bits(u32),
    /// The black level (DN) is not below the largest output value `2^bits - 1`.
    #[error("black_level_dn must be below the maximum DN {max_dn} (got {black_level_dn})")]
    BlackLevel {
        /// `2^bits - 1`, DN.
        max_dn: f64,
        /// The black level, DN.
        black_level_dn: f64,
    },
    /// The hot, dead and stuck pixel rates are not each in [0, 1] with a sum of at most 1.
    #[error("defect rates must be in [0, 1] and sum to <= 1 (got {0:?})")]
    DefectRates([f64; 3]),
}

/// Every parameter of the simulated sensor, with units.
///
/// The ISO scales the analog gain: `K(iso) = conversion_gain_dn_per_e * iso / base_iso`, with
/// the read noise constant in electrons (input-referred) at every gain. This is the one rule
/// `camsim emva` and the frame pipeline both use; every preset's `base_iso` is its ISO 12232
/// saturation-based speed at unity gain ([`SensorParams::saturation_based_iso`]), so at and
/// above the base ISO a pixel saturates at `78 / iso` lux s; below it, once the full well
/// fills before the ADC's range, at the full well's exposure whatever the ISO
/// ([`SensorParams::saturation_exposure_lux_s`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SensorParams {
    /// Pixel pitch, µm (square pixels).
    pub pixel_pitch_um: f64,
    /// Quantum efficiency `eta` (0..1) per channel (R, G, B) at the channel's wavelength,
    /// colour filter included; a monochrome sensor has three equal values.
    pub quantum_efficiency: [f64; 3],
    /// Full-well capacity, electrons.
    pub full_well_e: f64,
    /// Read noise `sigma_d` (without the dark current's shot noise), electrons rms, Gaussian.
    pub read_noise_e: f64,
    /// Mean dark current `mu_I` at `reference_temperature_c`, electrons per second.
    pub dark_current_e_per_s: f64,
    /// The dark current doubles every this many degrees Celsius (> 0; typically 6-8).
    pub dark_doubling_c: f64,
    /// Sensor temperature, degrees Celsius.
    pub temperature_c: f64,
    /// Temperature at which `dark_current_e_per_s` holds, degrees Celsius.
    pub reference_temperature_c: f64,
    /// Dark signal non-uniformity: the standard deviation over pixels of a fixed, zero-mean
    /// Gaussian offset, electrons (the same in every frame).
    pub dsnu_e: f64,
    /// Photo response non-uniformity: the relative standard deviation over pixels of a fixed
    /// Gaussian gain `1 + prnu z` on the photo-electrons (0.01 = 1 %).
    pub prnu: f64,
    /// System gain `K` at the base ISO (unity analog gain), DN per electron.
    pub conversion_gain_dn_per_e: f64,
    /// ISO at unity analog gain.
    pub base_iso: f64,
    /// Black level (offset added before quantisation), DN.
    pub black_level_dn: f64,
    /// ADC resolution, bits (1..=16): output values are 0 ..= 2^bits - 1.
    pub bits: u32,
    /// Fraction of pixels that are hot (always read the maximum DN).
    pub hot_pixel_rate: f64,
    /// Fraction of pixels that are dead (always read the black level).
    pub dead_pixel_rate: f64,
    /// Fraction of pixels that are stuck at a fixed random value (uniform over 0 ..= max DN).
    pub stuck_pixel_rate: f64,
    /// Seeds the fixed patterns (DSNU, PRNU, defects): identical across frames, ISO and
    /// exposure time for a given sensor.
    pub sensor_seed: u64,
    /// Whether the temporal noise (photon and dark shot noise, read noise) is simulated. With
    /// `false` a capture is the expected value (fixed patterns and defects still apply, and the
    /// integer output is the nearest DN).
    pub temporal_noise: bool,
}

impl SensorParams {
    /// A noise-free sensor: no shot or read noise, no dark current, no fixed pattern, no
    /// defects; quantum efficiency 1, `K` = 1 DN/e- at ISO 100, 16 bits, black level 0, a full
    /// well of 65 535 e- (so the sensor and the ADC saturate together), 4.5 µm pixels. Its
    /// capture is the expected value: the `f32` plane of
    /// [`crate::sensor::noise::capture`] is unquantised (`K` times the mean electrons), the
    /// `u16` plane its nearest integer.
    pub fn ideal() -> Self {
        Self {
            pixel_pitch_um: 4.5,
            quantum_efficiency: [1.0; 3],
            full_well_e: 65_535.0,
            read_noise_e: 0.0,
            dark_current_e_per_s: 0.0,
            dark_doubling_c: 6.0,
            temperature_c: 25.0,
            reference_temperature_c: 25.0,
            dsnu_e: 0.0,
            prnu: 0.0,
            conversion_gain_dn_per_e: 1.0,
            base_iso: 100.0,
            black_level_dn: 0.0,
            bits: 16,
            hot_pixel_rate: 0.0,
            dead_pixel_rate: 0.0,
            stuck_pixel_rate: 0.0,
            sensor_seed: 0,
            temporal_noise: false,
        }
    }

    /// Checks every parameter; `Err` names the first invalid one. Rates are in [0, 1] and sum
    /// to at most 1; the black level lies in [0, 2^bits - 1).
    pub fn validate(&self) -> Result<(), InvalidSensorParams> {
        let finite_ge0 = |v: f64| v.is_finite() && v >= 0.0;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.pixel_pitch_um) {
            return Err(InvalidSensorParams::PixelPitch(self.pixel_pitch_um));
        }
        if let Some(q) = self
            .quantum_efficiency
            .iter()
            .find(|q| !(q.is_finite() && (0.0..=1.0).contains(*q)))
        {
            return Err(InvalidSensorParams::QuantumEfficiency(*q));
        }
        let checks = [
            ("full_well_e", self.full_well_e, positive(self.full_well_e)),
            ("read_noise_e", self.read_noise_e, finite_ge0(self.read_noise_e)),
            (
                "dark_current_e_per_s",
                self.dark_current_e_per_s,
                finite_ge0(self.dark_current_e_per_s),
            ),
            ("dark_doubling_c", self.dark_doubling_c, positive(self.dark_doubling_c)),
            ("temperature_c", self.temperature_c, self.temperature_c.is_finite()),
            (
                "reference_temperature_c",
                self.reference_temperature_c,
                self.reference_temperature_c.is_finite(),
            ),
            ("dsnu_e", self.dsnu_e, finite_ge0(self.dsnu_e)),
            ("prnu", self.prnu, finite_ge0(self.prnu)),
            (
                "conversion_gain_dn_per_e",
                self.conversion_gain_dn_per_e,
                positive(self.conversion_gain_dn_per_e),
            ),
            ("base_iso", self.base_iso, positive(self.base_iso)),
            ("black_level_dn", self.black_level_dn, finite_ge0(self.black_level_dn)),
        ];
        if let Some(&(name, value, _)) = checks.iter().find(|c| !c.2) {
            return Err(InvalidSensorParams::OutOfRange { name, value });
        }
        if !(1..=16).contains(&self.bits) {
            return Err(InvalidSensorParams::Bits(self.bits));
        }
        if self.black_level_dn >= self.max_dn() {
            return Err(InvalidSensorParams::BlackLevel {
                max_dn: self.max_dn(),
                black_level_dn: self.black_level_dn,
            });
        }
        let rates = [self.hot_pixel_rate, self.dead_pixel_rate, self.stuck_pixel_rate];
        if rates.iter().any(|r| !(r.is_finite() && (0.0..=1.0).contains(r))) || rates.iter().sum::<f64>() > 1.0 {
            return Err(InvalidSensorParams::DefectRates(rates));
        }
        Ok(())
    }

    /// The largest output value, `2^bits - 1` DN.
    pub fn max_dn(&self) -> f64 {
        ((1u64 << self.bits) - 1) as f64
    }

    /// Analog gain at `iso`: `iso / base_iso`.
    pub fn analog_gain(&self, iso: f64) -> f64 {
        iso / self.base_iso
    }

    /// System gain `K` at `iso`, DN/e-: conversion gain times analog gain.
    pub fn system_gain(&self, iso: f64) -> f64 {
        self.conversion_gain_dn_per_e * self.analog_gain(iso)
    }

    /// Mean dark current at the sensor temperature, e-/s:
    /// `mu_I(T) = mu_I(T_ref) 2^((T - T_ref) / T_d)`.
    pub fn dark_current_at_temperature_e_per_s(&self) -> f64 {
        self.dark_current_e_per_s * ((self.temperature_c - self.reference_temperature_c) / self.dark_doubling_c).exp2()
    }

    /// Mean dark electrons of an exposure of `exposure_time_s` seconds, `mu_I(T) t`.
    pub fn dark_electrons(&self, exposure_time_s: f64) -> f64 {
        self.dark_current_at_temperature_e_per_s() * exposure_time_s
    }

    /// Saturation capacity `mu_e.sat` at `iso`, electrons: whichever clips first, the full well
    /// or the ADC, `min(full_well, (2^bits - 1 - black) / K)`.
    pub fn saturation_e(&self, iso: f64) -> f64 {
        self.full_well_e
            .min((self.max_dn() - self.black_level_dn) / self.system_gain(iso))
    }

    /// The DN at which the output saturates at `iso` (the plateau of an overexposed pixel):
    /// `min(black + K mu_e.sat, 2^bits - 1)`.
    pub fn saturation_dn(&self, iso: f64) -> f64 {
        (self.black_level_dn + self.system_gain(iso) * self.saturation_e(iso)).min(self.max_dn())
    }

    /// The sensor-plane exposure (lux s, at 555 nm) that saturates a pixel of quantum
    /// efficiency `eta` at `iso`: `mu_e.sat / (eta pitch^2 4.09e3)`, the dark signal aside.
    /// At or above the base ISO of a preset it is `78 / iso`; below it, where the full well
    /// clips before the ADC, it stays at the full well's exposure.
    pub fn saturation_exposure_lux_s(&self, iso: f64, eta: f64) -> f64 {
        self.saturation_e(iso) / (eta * photons_per_pixel(1.0, self.pixel_pitch_um))
    }

    /// The linear model's mean signal, DN, of a pixel receiving `photons` mean photons on
    /// channel `channel` (0..3) at `iso` for `exposure_time_s`:
    /// `mu_y = black + K (eta mu_p + mu_I(T) t)`. Not clipped (the linear model); see
    /// [`SensorParams::expected_dn`] for the clipped value a capture reports.
    pub fn mean_dn(&self, photons: f64, channel: usize, iso: f64, exposure_time_s: f64) -> f64 {
        let k = self.system_gain(iso);
        self.black_level_dn + k * (self.quantum_efficiency[channel] * photons + self.dark_electrons(exposure_time_s))
    }

    /// The noise-free expected signal a capture reports, DN:
    /// `clip(K min(eta mu_p + mu_d, mu_e.sat) + black, 0, 2^bits - 1)` (the clipped mean,
    /// not the mean of the clipped distribution).
    pub fn expected_dn(&self, photons: f64, channel: usize, iso: f64, exposure_time_s: f64) -> f64 {
        let e = self.quantum_efficiency[channel] * photons + self.dark_electrons(exposure_time_s);
        (self.system_gain(iso) * e.min(self.saturation_e(iso)) + self.black_level_dn).clamp(0.0, self.max_dn())
    }

    /// The linear model's temporal variance, DN²:
    /// `sigma_y^2 = K^2 (sigma_d^2 + mu_I t) + 1/12 + K^2 eta mu_p` (read noise, dark shot
    /// noise, quantisation, photon shot noise). Fixed-pattern noise is spatial and not
    /// included; without `temporal_noise` only the quantisation term remains.
    pub fn variance_dn2(&self, photons: f64, channel: usize, iso: f64, exposure_time_s: f64) -> f64 {
        let k = self.system_gain(iso);
        let shot = if self.temporal_noise {
            self.quantum_efficiency[channel] * photons
        } else {
            0.0
        };
        self.dark_variance_dn2(iso, exposure_time_s) + k * k * shot
    }

    /// Temporal variance in the dark, DN²: `K^2 (sigma_d^2 + mu_I t) + 1/12`.
    pub fn dark_variance_dn2(&self, iso: f64, exposure_time_s: f64) -> f64 {
        let k = self.system_gain(iso);
        let dark_e2 = if self.temporal_noise {
            self.read_noise_e * self.read_noise_e + self.dark_electrons(exposure_time_s)
        } else {
            0.0
        };
        k * k * dark_e2 + 1.0 / 12.0
    }

    /// Signal-to-noise ratio of the linear model, `K eta mu_p / sigma_y`, i.e.
    /// `eta mu_p / sqrt(sigma_d^2 + mu_I t + sigma_q^2 / K^2 + eta mu_p)`.
    pub fn snr(&self, photons: f64, channel: usize, iso: f64, exposure_time_s: f64) -> f64 {
        let k = self.system_gain(iso);
        k * self.quantum_efficiency[channel] * photons
            / self.variance_dn2(photons, channel, iso, exposure_time_s).sqrt()
    }

    /// Maximum SNR, `sqrt(mu_e.sat)` (photon-noise limited at saturation).
    pub fn snr_max(&self, iso: f64) -> f64 {
        self.saturation_e(iso).sqrt()
    }

    /// Absolute sensitivity threshold `mu_e.min`, electrons, in the form EMVA 1288 and its
    /// reference implementation (the `emva1288` Python package) use:
    /// `sigma_y.dark / K + 1/2`, the large-noise approximation of the exact `SNR = 1` root
    /// [`SensorParams::sensitivity_threshold_exact_e`]. `sigma_y.dark` is the dark noise at
    /// zero exposure time (read noise and quantisation; no dark current).
    pub fn sensitivity_threshold_e(&self, iso: f64) -> f64 {
        (self.dark_variance_dn2(iso, 0.0)).sqrt() / self.system_gain(iso) + 0.5
    }

    /// The exact root of `SNR = 1`: `sqrt(sigma_y.dark^2 / K^2 + 1/4) + 1/2` electrons (dark noise
    /// at zero exposure time). For PHYSICS.md's example it is 2.863 e- against 2.809 e- from
    /// [`SensorParams::sensitivity_threshold_e`].
    pub fn sensitivity_threshold_exact_e(&self, iso: f64) -> f64 {
        let k = self.system_gain(iso);
        (self.dark_variance_dn2(iso, 0.0) / (k * k) + 0.25).sqrt() + 0.5
    }

    /// Dynamic range in dB, `20 log10(mu_e.sat / mu_e.min)` (EMVA 1288: the ratio of the
    /// saturation capacity to the absolute sensitivity threshold; `eta` cancels between photons
    /// and electrons), with [`SensorParams::sensitivity_threshold_e`]. PHYSICS.md's example gives
    /// 75.18 dB (75.0 dB with the exact threshold).
    pub fn dynamic_range_db(&self, iso: f64) -> f64 {
        20.0 * (self.saturation_e(iso) / self.sensitivity_threshold_e(iso)).log10()
    }

    /// The ISO 12232 saturation-based speed of the sensor at unity analog gain,
    /// `S = 78 / H_sat`, where `H_sat` (lux s) is the sensor-plane exposure that saturates the
    /// channel with the highest quantum efficiency (the first to clip under grey light):
    /// `H_sat = mu_e.sat / (eta_max * pitch^2 * 4.09e3 photons/µm²/(lux s))`. Presets of real
    /// sensors use it as their base ISO, so that an exposure chosen for ISO `S` by
    /// [`crate::camera::exposure`] saturates where ISO 12232 says it does.
    pub fn saturation_based_iso(&self) -> f64 {
        let sat_e = self
            .full_well_e
            .min((self.max_dn() - self.black_level_dn) / self.conversion_gain_dn_per_e);
        let eta = self.quantum_efficiency.iter().copied().fold(0.0, f64::max);
        let h_sat = sat_e / (eta * photons_per_pixel(1.0, self.pixel_pitch_um));
        ISO_12232_SATURATION_CONSTANT / h_sat
    }
}

/// Mean photons per pixel from a sensor-plane exposure `exposure_lux_s` (lux s) on pixels of
/// pitch `pixel_pitch_um` (µm): `mu_p = H * pitch^2 * 4.0907e3`
/// ([`PHOTONS_PER_UM2_PER_LUX_S_555NM`]).
///
/// Simplification: camsim's RGB values are luminance-scaled (see `crate` docs), and each
/// channel's photon count is computed from its own value as if it were light of 555 nm (the
/// photopic peak, where 1 lux s is 4.09e3 photons/µm²); the channel's spectral response is
/// folded into its quantum efficiency.
pub fn photons_per_pixel(exposure_lux_s: f64, pixel_pitch_um: f64) -> f64 {
    exposure_lux_s * pixel_pitch_um * pixel_pitch_um * PHOTONS_PER_UM2_PER_LUX_S_555NM
}
