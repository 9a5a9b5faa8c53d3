//! `camera.json`: everything a vision user needs to reuse a frame's camera: intrinsics `K`,
//! distortion, OpenCV extrinsics `R | t`, field of view, lens, exposure and depth of field.
//! Distances in metres, focal lengths and sensor sizes in millimetres, pitch in micrometres,
//! angles in degrees; infinite distances are written as `null`.

use crate::camera::Camera;
use crate::camera::exposure::{ExposureChoice, ev};
use crate::camera::imaging::Imaging;
use crate::camera::lens::{ApertureShape, FovAxis};
use crate::camera::optics::{default_coc_mm, depth_of_field};
use serde_json::{Value, json};

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// The camera record of the frame at `frame_time_s` rendered through `camera` with
/// `choice` / `imaging`; the extrinsics are the camera's pose at the frame time (the middle
/// of the exposure).
pub fn camera_json(camera: &Camera, choice: &ExposureChoice, imaging: &Imaging, frame_time_s: f64) -> Value {
    let (position, rotation) = camera.pose_at(frame_time_s);
    let mut at_frame = camera.clone();
    at_frame.position = position;
    at_frame.camera_to_world = rotation;
    let (r, t) = at_frame.extrinsics();
    let rows = |m: crate::math::Mat3| -> Vec<Vec<f32>> { (0..3).map(|i| m.row(i).to_array().to_vec()).collect() };
    let lens = &camera.lens;
    let s = &imaging.settings;
    let coc_mm = default_coc_mm(lens.sensor_width_mm as f64, lens.sensor_height_mm as f64);
    let focus_m = camera.thin_lens.map_or(f64::INFINITY, |tl| tl.focus_distance_m as f64);
    let dof = if focus_m.is_finite() {
        depth_of_field(lens.focal_length_mm as f64, s.f_number, focus_m, coc_mm)
    } else {
        None
    };
    let hyperfocal = crate::camera::optics::hyperfocal_m(lens.focal_length_mm as f64, s.f_number, coc_mm);
    // The lens's f-number is the frame's (the settings are its one home); written in f32 as
    // the lens record always had it (1.4 reads 1.399999976158142), the aperture in f32 too.
    let lens_f_number = s.f_number as f32;
    let lens_json = match &camera.thin_lens {
        None => json!({ "model": "pinhole" }),
        Some(tl) => json!({
            "model": "thin_lens",
            "f_number": lens_f_number,
            "focus_distance_m": tl.focus_distance_m,
            "aperture_diameter_mm": lens.focal_length_mm / lens_f_number,
            "aperture": match tl.aperture {
                ApertureShape::Round => json!({ "shape": "round" }),
                ApertureShape::Blades { blades, rotation_rad } => json!({ "shape": "blades", "blades": blades, "rotation_deg": rotation_rad.to_degrees() }),
            },
            "image_distance_mm": tl.image_distance_mm(lens.focal_length_mm),
            "magnification": tl.magnification(lens.focal_length_mm),
        }),
    };
    json!({
        "image_size": [camera.width, camera.height],
        "K": camera.intrinsics(),
        "distortion": {
            "model": "brown_conrady",
            "k1": camera.distortion.k1,
            "k2": camera.distortion.k2,
            "k3": camera.distortion.k3,
            "p1": camera.distortion.p1,
            "p2": camera.distortion.p2,
            "opencv_dist_coeffs": [camera.distortion.k1, camera.distortion.k2, camera.distortion.p1, camera.distortion.p2, camera.distortion.k3],
        },
        "R": rows(r),
        "t": t.to_array(),
        "camera_position_m": position.to_array(),
        "frame_time_s": frame_time_s,
        "focal_length_mm": lens.focal_length_mm,
        "focal_length_35mm_equiv_mm": lens.focal_length_35mm_equiv(),
        "sensor_size_mm": [lens.sensor_width_mm, lens.sensor_height_mm],
        "pixel_pitch_um": camera.pixel_pitch_um(),
        // The view the image has, from K (a thin lens's sensor sits at s_i, not at f).
        "fov_deg": {
            "x": camera.fov_deg(FovAxis::X),
            "y": camera.fov_deg(FovAxis::Y),
            "diagonal": camera.fov_deg(FovAxis::Diagonal),
        },
        "lens": lens_json,
        "diffraction": camera.diffraction,
        "exposure": {
            "mode": camera.exposure.mode.name(),
            "metering": camera.exposure.metering.name(),
            "metered_luminance_nits": choice.metered_luminance_nits,
            "compensation_ev": camera.exposure.compensation_ev,
            "f_number": s.f_number,
            "shutter_s": s.shutter_s,
            "iso": s.iso,
            "ev": ev(s.f_number, s.shutter_s),
            "ev100": s.ev100(),
            "exposure_error_ev": choice.exposure_error_ev,
            "transmittance": imaging.transmittance,
            "natural_vignetting": imaging.natural_vignetting,
            "saturation_exposure_lux_s": imaging.saturation_exposure_lux_s(),
            "shutter": match camera.shutter {
                crate::camera::Shutter::Global => json!({ "type": "global" }),
                crate::camera::Shutter::Rolling { row_readout_s } => json!({
                    "type": "rolling",
                    "row_readout_s": row_readout_s,
                    "truth_time": if camera.truth_per_row { "row" } else { "frame" },
                }),
            },
        },
        "depth_of_field": {
            "coc_mm": coc_mm,
            "hyperfocal_m": hyperfocal,
            "near_m": dof.map_or(Value::Null, |d| finite_or_null(d.near_m)),
            "far_m": dof.map_or(Value::Null, |d| finite_or_null(d.far_m)),
        },
    })
}
