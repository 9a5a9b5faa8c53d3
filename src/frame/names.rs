//! The layout of a frame folder: every file name and EXR channel name the frame bundle
//! ([`super::bundle`]) writes and reads, in one place (see `docs/ground-truth.md`).
//!
//! A frame folder holds the colour render (`image.png`, `radiance.exr`, `irradiance.exr`,
//! `camera.json`, and `raw.png` / `expected.exr` for a real sensor) and, unless colour-only,
//! its ground truth (`truth.exr`, the flows, `depth_mm.png`, `instance.png`, `labels.json`).
//! A sequence's frames are folders `frame_NNNNNN/` beside its `annotations.json`.

/// The developed 8-bit sRGB image (what a detector sees).
pub const IMAGE_PNG: &str = "image.png";
/// Scene radiance through the lens: [`RGB`] in nits and [`RADIANCE_VARIANCE`].
pub const RADIANCE_EXR: &str = "radiance.exr";
/// Sensor-plane illuminance, RGB scaled so that luminance is in lux ([`RGB`]).
pub const IRRADIANCE_EXR: &str = "irradiance.exr";
/// A real sensor's digital numbers, 16-bit grey (absent for the ideal sensor).
pub const RAW_PNG: &str = "raw.png";
/// A real sensor's noise-free expected digital numbers, channel [`EXPECTED_Y`].
pub const EXPECTED_EXR: &str = "expected.exr";
/// The camera record: intrinsics, extrinsics, lens, exposure and sensor.
pub const CAMERA_JSON: &str = "camera.json";
/// Every ground-truth channel (see [`super::truth::truth_layers`] and the constants below).
pub const TRUTH_EXR: &str = "truth.exr";
/// Forward motion field to frame `k + 1`, Middlebury `.flo`.
pub const FLOW_FWD_FLO: &str = "flow_fwd.flo";
/// Backward motion field to frame `k - 1`, Middlebury `.flo`.
pub const FLOW_BWD_FLO: &str = "flow_bwd.flo";
/// Forward motion field, KITTI 16-bit PNG.
pub const FLOW_FWD_KITTI_PNG: &str = "flow_fwd_kitti.png";
/// Backward motion field, KITTI 16-bit PNG.
pub const FLOW_BWD_KITTI_PNG: &str = "flow_bwd_kitti.png";
/// Planar depth, millimetres, KITTI 16-bit PNG.
pub const DEPTH_MM_PNG: &str = "depth_mm.png";
/// Instance ids, 16-bit PNG (0 = background, ids above 65535 clamp).
pub const INSTANCE_PNG: &str = "instance.png";
/// Per-object labels: boxes, keypoints, line segments, plane homographies.
pub const LABELS_JSON: &str = "labels.json";
/// A sequence's COCO annotation file, beside its frame folders.
pub const ANNOTATIONS_JSON: &str = "annotations.json";
/// A sequence's point-track ground truth in the TAP-Vid layout, beside its frame folders
/// (see [`crate::truth::tracks_npz`]).
pub const TRACKS_NPZ: &str = "tracks.npz";
/// The picture of a frame's truth written by [`super::truth_sheet::write_truth_sheet`].
pub const TRUTH_SHEET_PNG: &str = "truth_sheet.png";
/// The files a folder needs to be read as a frame ([`super::bundle::is_frame_folder`]).
pub const REQUIRED_FILES: [&str; 3] = [IMAGE_PNG, TRUTH_EXR, LABELS_JSON];
/// The prefix of a frame folder's name (`frame_NNNNNN`).
pub const FRAME_DIR_PREFIX: &str = "frame_";

/// The colour channels of `radiance.exr` and `irradiance.exr`.
pub const RGB: [&str; 3] = ["R", "G", "B"];
/// The variance channels of `radiance.exr`, in the order of [`RGB`].
pub const RADIANCE_VARIANCE: [&str; 3] = ["variance.R", "variance.G", "variance.B"];
/// The one channel of `expected.exr`: expected digital numbers.
pub const EXPECTED_Y: &str = "Y";

/// `truth.exr`: planar depth along the optical axis, metres (`+inf` for the background).
pub const DEPTH_Z: &str = "depth_z";
/// `truth.exr`: distance from the camera centre, metres (`+inf` for the background).
pub const RANGE: &str = "range";
/// `truth.exr`: world position, metres (X, Y, Z).
pub const POSITION: [&str; 3] = ["position.X", "position.Y", "position.Z"];
/// `truth.exr`: world-frame normal (X, Y, Z).
pub const NORMAL: [&str; 3] = ["normal.X", "normal.Y", "normal.Z"];
/// `truth.exr`: normal in the OpenCV camera frame (X, Y, Z).
pub const NORMAL_CAMERA: [&str; 3] = ["normal_camera.X", "normal_camera.Y", "normal_camera.Z"];
/// `truth.exr`: world displacement to `t_{k+1}`, metres (X, Y, Z).
pub const SCENE_FLOW: [&str; 3] = ["scene_flow.X", "scene_flow.Y", "scene_flow.Z"];
/// `truth.exr`: surface albedo (R, G, B).
pub const ALBEDO: [&str; 3] = ["albedo.R", "albedo.G", "albedo.B"];
/// `truth.exr`: fraction of the pixel's area the surface covers.
pub const COVERAGE: &str = "coverage";
/// `truth.exr`: forward motion field to frame `k + 1`, pixels (U, V).
pub const FLOW_FWD: [&str; 2] = ["flow_fwd.U", "flow_fwd.V"];
/// `truth.exr`: backward motion field to frame `k - 1`, pixels (U, V).
pub const FLOW_BWD: [&str; 2] = ["flow_bwd.U", "flow_bwd.V"];
/// `truth.exr` (u32): forward occlusion flags, bit 1 occluded, bit 2 out of view.
pub const OCCLUSION_FWD: &str = "occlusion_fwd";
/// `truth.exr` (u32): backward occlusion flags, bit 1 occluded, bit 2 out of view.
pub const OCCLUSION_BWD: &str = "occlusion_bwd";
/// `truth.exr` (u32): instance id, 0 = background.
pub const INSTANCE_ID: &str = "instance_id";
/// `truth.exr` (u32): class id, 0 = background.
pub const CLASS_ID: &str = "class_id";
/// `truth.exr` (u32): material id.
pub const MATERIAL_ID: &str = "material_id";
/// `truth.exr` (u32, 0/1): boundary causes, in the order depth, normal, instance, albedo, any
/// (see [`crate::truth::edges`]).
pub const BOUNDARY: [&str; 5] = [
    BOUNDARY_DEPTH,
    BOUNDARY_NORMAL,
    BOUNDARY_INSTANCE,
    BOUNDARY_ALBEDO,
    BOUNDARY_ANY,
];
/// `truth.exr` (u32, 0/1): occlusion contours (depth jumps).
pub const BOUNDARY_DEPTH: &str = "boundary.depth";
/// `truth.exr` (u32, 0/1): creases within an object.
pub const BOUNDARY_NORMAL: &str = "boundary.normal";
/// `truth.exr` (u32, 0/1): object contours.
pub const BOUNDARY_INSTANCE: &str = "boundary.instance";
/// `truth.exr` (u32, 0/1): texture and material edges.
pub const BOUNDARY_ALBEDO: &str = "boundary.albedo";
/// `truth.exr` (u32, 0/1): the union of every cause.
pub const BOUNDARY_ANY: &str = "boundary.any";

/// The folder name of frame `k` of a sequence: `frame_NNNNNN`.
pub fn frame_dir_name(k: u32) -> String {
    format!("{FRAME_DIR_PREFIX}{k:06}")
}
