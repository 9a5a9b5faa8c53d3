//! `truth_sheet.png`: a picture of one frame folder's ground truth, read through the frame
//! bundle's reader ([`super::bundle::FrameFolder`]).

use super::bundle::FrameFolder;
use super::names::{DEPTH_Z, FLOW_FWD, INSTANCE_ID, NORMAL_CAMERA, TRUTH_SHEET_PNG};
use crate::error::Result;
use crate::math::Vec3;
use std::path::{Path, PathBuf};

/// Writes `truth_sheet.png` into a frame folder: the image beside its depth, normals,
/// instances, forward flow and labels (boxes, lines, keypoints), read back from the folder's
/// `image.png`, `truth.exr` and `labels.json` (see [`crate::report::contact_sheet`]), titled
/// `title`. Returns its path.
pub fn write_truth_sheet(frame_dir: &Path, title: &str) -> Result<PathBuf> {
    let folder = FrameFolder::new(frame_dir);
    let img = folder.image()?;
    let truth = folder.truth()?;
    let labels = folder.labels()?;
    let [nx, ny, nz] = NORMAL_CAMERA.map(|n| truth.f32(n));
    let (nx, ny, nz) = (nx?, ny?, nz?);
    let normal: Vec<Vec3> = (0..nx.len()).map(|i| Vec3::new(nx[i], ny[i], nz[i])).collect();
    let boxes: Vec<([f32; 4], u32)> = labels
        .objects
        .iter()
        .filter_map(|o| o.bbox_visible.map(|b| (b, o.instance_id)))
        .collect();
    let keypoints: Vec<([f32; 2], bool)> = labels
        .objects
        .iter()
        .flat_map(|o| o.keypoints.iter())
        .filter(|k| k.in_view)
        .filter_map(|k| k.pixel.map(|p| (p, k.visible)))
        .collect();
    let lines: Vec<[[f32; 2]; 2]> = labels.objects.iter().flat_map(|o| o.lines.iter().copied()).collect();
    let inputs = crate::report::contact_sheet::SheetInputs {
        width: img.width,
        height: img.height,
        image_rgb8: &img.rgb,
        depth_z: truth.f32(DEPTH_Z)?,
        normal_camera: &normal,
        instance_id: truth.u32(INSTANCE_ID)?,
        flow_u: truth.f32(FLOW_FWD[0])?,
        flow_v: truth.f32(FLOW_FWD[1])?,
        boxes: &boxes,
        keypoints: &keypoints,
        lines: &lines,
    };
    let (w, h, rgb) = crate::report::contact_sheet::contact_sheet(&inputs, title);
    let path = frame_dir.join(TRUTH_SHEET_PNG);
    crate::image::io::write_png_rgb8(&path, w, h, &rgb)?;
    Ok(path)
}
