//! Named sensor presets.
//!
//! Sources: the datasheet-level figures collected in PHYSICS.md ("Real sensors" and the worked
//! example of the sensor section): full well, read noise, ADC bits, and for the IMX174 its
//! quantum efficiency, for the phone sensor its PRNU, black level and pitch; the pitches of the
//! IMX174 (5.86 µm) and IMX455 (3.76 µm) are Sony's published pixel sizes. Every other value
//! is an assumption of a plausible order of magnitude, marked "assumed" below, not a datasheet
//! figure: dark current, DSNU, the PRNU of the machine-vision sensors, quantum efficiencies
//! not in PHYSICS.md, and black levels (chosen well above the dark noise so the dark floor
//! does not clip at 0). Defect rates are 0: they belong to one unit, not to the model.
//!
//! The real sensors' conversion gain puts the ADC's range exactly at the full well at unity
//! analog gain, `K = (2^bits - 1 - black) / full_well`. Every preset's base ISO (unity analog
//! gain) is its ISO 12232 saturation-based speed ([`SensorParams::saturation_based_iso`]):
//! IMX174 about ISO 258, IMX455 about 71, the phone sensor about 62, `ideal` 98.6,
//! `emva_example` exactly 100 (its pitch is chosen for that). `camsim emva` and a render use
//! the same `base_iso` ([`SensorParams::system_gain`]).

use crate::sensor::model::SensorParams;

/// The names [`preset`] knows.
pub const PRESET_NAMES: &[&str] = &["ideal", "imx174", "imx455", "phone", "emva_example"];

/// The preset called `name` (see [`PRESET_NAMES`]), or `None`.
pub fn preset(name: &str) -> Option<SensorParams> {
    match name {
        "ideal" => Some(with_saturation_based_iso(SensorParams::ideal())),
        "imx174" => Some(imx174()),
        "imx455" => Some(imx455()),
        "phone" => Some(phone()),
        "emva_example" => Some(emva_example()),
        _ => None,
    }
}

/// `p` with its ISO 12232 saturation-based speed at unity gain as its base ISO.
fn with_saturation_based_iso(mut p: SensorParams) -> SensorParams {
    p.base_iso = p.saturation_based_iso();
    p
}

/// A sensor whose ADC range ends at the full well at unity gain, with its ISO 12232 base ISO.
fn real(mut p: SensorParams) -> SensorParams {
    p.conversion_gain_dn_per_e = (p.max_dn() - p.black_level_dn) / p.full_well_e;
    with_saturation_based_iso(p)
}

/// Common defaults of the real sensors: 25 °C, dark current doubling every 6 °C, temporal
/// noise on, no defects.
fn base() -> SensorParams {
    SensorParams {
        dark_doubling_c: 6.0,
        temperature_c: 25.0,
        reference_temperature_c: 25.0,
        temporal_noise: true,
        sensor_seed: 1,
        ..SensorParams::ideal()
    }
}

/// Sony IMX174 (1/1.2", global shutter, monochrome): full well 32.7 ke-, read noise 6.8 e-,
/// 12 bit, QE 77 % (PHYSICS.md; the peak QE, used for all three channels), 5.86 µm.
/// Assumed: dark current 5 e-/s, DSNU 1 e-, PRNU 0.5 %, black level 32 DN.
fn imx174() -> SensorParams {
    real(SensorParams {
        pixel_pitch_um: 5.86,
        quantum_efficiency: [0.77; 3],
        full_well_e: 32_700.0,
        read_noise_e: 6.8,
        dark_current_e_per_s: 5.0,
        dsnu_e: 1.0,
        prnu: 0.005,
        black_level_dn: 32.0,
        bits: 12,
        ..base()
    })
}

/// Sony IMX455 (full frame, BSI): full well 51 ke-, 16 bit (PHYSICS.md), 3.76 µm. Read noise
/// 3.5 e-: PHYSICS.md gives 1-3.5 e- over the camera's gain modes, and the 51 ke- full well
/// is the lowest-gain mode, whose read noise is the top of that range (the ~1 e- modes have a
/// much smaller full well). Assumed: QE 80 % (all channels, monochrome), dark current
/// 0.5 e-/s at 25 °C, DSNU 0.5 e-, PRNU 0.5 %, black level 256 DN.
fn imx455() -> SensorParams {
    real(SensorParams {
        pixel_pitch_um: 3.76,
        quantum_efficiency: [0.80; 3],
        full_well_e: 51_000.0,
        read_noise_e: 3.5,
        dark_current_e_per_s: 0.5,
        dsnu_e: 0.5,
        prnu: 0.005,
        black_level_dn: 256.0,
        bits: 16,
        ..base()
    })
}

/// A phone sensor like the Sony IMX363 (PHYSICS.md): full well 6000 e-, read noise 5 e-,
/// 10 bit, PRNU 0.7 %, black level 64 DN, 1.4 µm. Assumed: QE behind the Bayer filters
/// R 0.50, G 0.60, B 0.45, dark current 10 e-/s, DSNU 1 e-.
fn phone() -> SensorParams {
    real(SensorParams {
        pixel_pitch_um: 1.4,
        quantum_efficiency: [0.50, 0.60, 0.45],
        full_well_e: 6_000.0,
        read_noise_e: 5.0,
        dark_current_e_per_s: 10.0,
        dsnu_e: 1.0,
        prnu: 0.007,
        black_level_dn: 64.0,
        bits: 10,
        ..base()
    })
}

/// PHYSICS.md's worked example: eta 0.6, K 0.25 DN/e- at ISO 100 (the base ISO), read noise
/// 2 e-, dark current 5 e-/s, full well 20 ke-, 12 bit, black level 64 DN; no fixed pattern,
/// no defects. The pitch is not part of the example, which is stated in photons per pixel: it
/// only converts an exposure in lux s to photons, and it is chosen so that ISO 100 is the
/// saturation-based speed, as for every preset: the ADC clips at `(4095 - 64) / 0.25 =
/// 16 124 e-`, which ISO 12232 puts at `78 / 100 = 0.78` lux s, so
/// `pitch = sqrt(16 124 / (0.6 * 0.78 * 4.09e3))` = 2.902 µm.
fn emva_example() -> SensorParams {
    let sat_e = (4095.0 - 64.0) / 0.25;
    let h_sat = crate::camera::exposure::ISO_12232_SATURATION_CONSTANT / 100.0;
    SensorParams {
        pixel_pitch_um: (sat_e / (0.6 * h_sat * crate::camera::exposure::PHOTONS_PER_UM2_PER_LUX_S_555NM)).sqrt(),
        quantum_efficiency: [0.6; 3],
        full_well_e: 20_000.0,
        read_noise_e: 2.0,
        dark_current_e_per_s: 5.0,
        conversion_gain_dn_per_e: 0.25,
        base_iso: 100.0,
        black_level_dn: 64.0,
        bits: 12,
        ..base()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_has_its_saturation_based_speed_as_base_iso() {
        for name in PRESET_NAMES {
            let p = preset(name).unwrap();
            let s = p.saturation_based_iso();
            assert!(
                (p.base_iso / s - 1.0).abs() < 1e-12,
                "{name}: base {} vs {s}",
                p.base_iso
            );
            // At the base ISO the pixel saturates at 78 / ISO lux s, the exposure the meter assumes.
            let eta = p.quantum_efficiency.iter().copied().fold(0.0, f64::max);
            let h = p.saturation_exposure_lux_s(p.base_iso, eta);
            assert!((h * p.base_iso / 78.0 - 1.0).abs() < 1e-12, "{name}: H_sat {h}");
        }
        let e = preset("emva_example").unwrap();
        assert_eq!(e.base_iso, 100.0);
        assert_eq!(e.system_gain(100.0), 0.25, "K = 0.25 DN/e- at ISO 100, as documented");
        assert!((e.pixel_pitch_um - 2.902).abs() < 1e-3, "{}", e.pixel_pitch_um);
    }
}
