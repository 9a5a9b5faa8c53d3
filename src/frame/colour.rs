//! The colour side of a frame as the images and records the frame folder stores: radiance and
//! sensor-plane irradiance as EXR images, the developed 8-bit image, a real sensor's expected
//! digital numbers, and the `camera.json` record. Nothing here touches the disk; the writer
//! is [`super::bundle::write_colour`].

use super::Frame;
use super::names::{EXPECTED_Y, RADIANCE_VARIANCE, RGB};
use crate::image::{Image, display};
use crate::sensor::SensorConfig;
use crate::sensor::pipeline::Raw;

/// `radiance.exr`: R, G, B in nits, each followed by its `variance.*` (per-pixel variance of
/// the mean, nits²).
pub fn radiance_image(frame: &Frame) -> Image<f32> {
    let film = &frame.film;
    let mut img = Image::new(film.width, film.height);
    for c in 0..3 {
        img.push_channel(RGB[c], film.radiance.iter().map(|p| p[c]).collect());
        img.push_channel(RADIANCE_VARIANCE[c], film.variance.iter().map(|p| p[c]).collect());
    }
    img
}

/// `irradiance.exr`: sensor-plane R, G, B scaled so that luminance is in lux.
pub fn irradiance_image(frame: &Frame) -> Image<f32> {
    let film = &frame.film;
    let mut img = Image::new(film.width, film.height);
    for (c, name) in RGB.iter().enumerate() {
        img.push_channel(*name, frame.irradiance.iter().map(|p| p[c]).collect());
    }
    img
}

/// `image.png`, 8-bit sRGB, row-major RGB: for the ideal sensor the exposure mapped linearly
/// to white at the ISO 12232 saturation exposure, then sRGB; for a real sensor its raw
/// digital numbers developed ([`crate::sensor::pipeline::develop`]).
pub fn display_rgb8(frame: &Frame, sensor: &SensorConfig) -> Vec<u8> {
    match &frame.raw {
        None => {
            let exposure = frame.imaging.exposure(&frame.irradiance);
            let scale = 1.0 / frame.imaging.saturation_exposure_lux_s() as f32;
            display::to_srgb8(&exposure, scale)
        }
        Some(raw) => crate::sensor::pipeline::develop(sensor, raw),
    }
}

/// `expected.exr`: a real sensor's noise-free expected digital numbers, channel `Y`.
pub fn expected_image(raw: &Raw, width: u32, height: u32) -> Image<f32> {
    let mut expected = Image::new(width, height);
    expected.push_channel(EXPECTED_Y, raw.expected_dn.clone());
    expected
}

/// The `camera.json` record of `frame` at `frame_time_s` ([`crate::camera::metadata`]), with
/// the time between the sequence's frames (`frame_interval_s`, the interval the motion
/// fields `flow_fwd` / `flow_bwd` span: a pixel moving `d` px per frame is blurred over
/// `d * shutter_s / frame_interval_s` px), the sensor block ([`sensor_record`]) and, for a real
/// sensor, where it clips at this ISO.
pub fn camera_record(
    frame: &Frame,
    sensor: &SensorConfig,
    frame_time_s: f64,
    frame_interval_s: f64,
) -> serde_json::Value {
    let mut record = crate::camera::metadata::camera_json(&frame.camera, &frame.choice, &frame.imaging, frame_time_s);
    record["frame_interval_s"] = serde_json::json!(frame_interval_s);
    record["sensor"] = sensor_record(sensor, frame);
    if frame.raw.is_some() {
        // Where this sensor clips at this ISO (78 / ISO only at or above its base ISO).
        record["exposure"]["saturation_exposure_lux_s"] =
            serde_json::json!(crate::sensor::pipeline::saturation_exposure_lux_s(
                sensor,
                frame.camera.pixel_pitch_um() as f64,
                frame.imaging.settings.iso
            ));
    }
    record
}

/// The sensor block of `camera.json`: every parameter on the camera's pixels, and the
/// derived system gain, saturation, SNR_max and dynamic range at the ISO in use (EMVA 1288
/// terms).
pub fn sensor_record(sensor: &SensorConfig, frame: &Frame) -> serde_json::Value {
    let iso = frame.imaging.settings.iso;
    let p = crate::sensor::pipeline::params_for_pixel(sensor, frame.camera.pixel_pitch_um() as f64);
    serde_json::json!({
        "preset": sensor.name,
        "ideal": sensor.is_ideal(),
        "cfa": sensor.cfa.map(|c| c.name()),
        "pixel_pitch_um": p.pixel_pitch_um,
        "quantum_efficiency": p.quantum_efficiency,
        "full_well_e": p.full_well_e,
        "read_noise_e": p.read_noise_e,
        "dark_current_e_per_s": p.dark_current_e_per_s,
        "temperature_c": p.temperature_c,
        "dsnu_e": p.dsnu_e,
        "prnu": p.prnu,
        "conversion_gain_dn_per_e": p.conversion_gain_dn_per_e,
        "base_iso": p.base_iso,
        "analog_gain": p.analog_gain(iso),
        "system_gain_dn_per_e": p.system_gain(iso),
        "saturation_e": p.saturation_e(iso),
        "saturation_dn": p.saturation_dn(iso),
        "snr_max": p.snr_max(iso),
        "dynamic_range_db": p.dynamic_range_db(iso),
        "black_level_dn": p.black_level_dn,
        "bits": p.bits,
        "hot_pixel_rate": p.hot_pixel_rate,
        "dead_pixel_rate": p.dead_pixel_rate,
        "stuck_pixel_rate": p.stuck_pixel_rate,
    })
}
