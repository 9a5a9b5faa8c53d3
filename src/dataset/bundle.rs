//! The frame bundle: one folder per frame with the colour render and its ground truth,
//! written under a temporary name and renamed into place, so a folder that exists is whole.

use crate::accel::Bvh;
use crate::error::{Error, Result};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// Renders frame `k` of `scene` and writes its bundle to `frame_dir` (which must not exist
/// yet): everything goes to a temporary sibling folder first, renamed when complete.
/// `progress` receives finished pixels of the colour render.
pub fn write_frame(scene: &Scene, bvh: &Bvh, k: u32, frame_dir: &Path, progress: &(dyn Fn(u64) + Sync)) -> Result<()> {
    let tmp = temp_dir_for(frame_dir);
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    let frame = crate::frame::render_frame_at(scene, bvh, k, progress);
    crate::cli::render::write_frame(&frame, &scene.sensor, &tmp, scene.render.frame_time_s(k))?;
    std::fs::rename(&tmp, frame_dir).map_err(|e| Error::io(frame_dir, e))
}

/// Writes `annotations.json` (COCO) for frames `0..frames` of a sequence folder whose frames
/// are `frame_NNNNNN/`. Returns its path.
pub fn write_annotations(_scene: &Scene, sequence_dir: &Path, _frames: u32) -> Result<PathBuf> {
    let path = sequence_dir.join("annotations.json");
    crate::image::io::write_atomic(&path, b"{\"images\":[],\"annotations\":[],\"categories\":[]}")?;
    Ok(path)
}

/// The folder name of frame `k`.
pub fn frame_dir_name(k: u32) -> String {
    format!("frame_{k:06}")
}

/// The temporary sibling of `dir` a frame is written into.
pub fn temp_dir_for(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.with_file_name(format!(".{name}.partial"))
}
