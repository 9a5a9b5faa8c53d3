//! The frame bundle: the one writer and the one reader of a frame folder (its layout is in
//! [`super::names`]). Every file is written atomically (temporary name, fsync, rename:
//! [`crate::image::io::write_atomic`] and the image writers built on it), and a sequence's
//! frame folder is written under a temporary sibling name and renamed into place
//! ([`write_frame_folder`]), so a frame folder that exists is whole.

use super::names::*;
use super::truth::{FrameLabels, FrameTruth, truth_layers};
use super::{Frame, colour};
use crate::error::{Error, Result};
use crate::image::layers::{Layers, read_layers_exr, write_layers_exr};
use crate::image::{flo, io, kitti};
use crate::integrator::truth::OUT_OF_VIEW;
use crate::sensor::SensorConfig;
use std::path::{Path, PathBuf};

/// Writes the colour files of `frame` (rendered at `frame_time_s`, the sequence's frames
/// `frame_interval_s` apart) into `dir`:
/// `radiance.exr`, `irradiance.exr`, `raw.png` and `expected.exr` for a real sensor,
/// `image.png` and `camera.json` (see [`colour`]). Returns the paths in that order.
pub fn write_colour(
    dir: &Path,
    frame: &Frame,
    sensor: &SensorConfig,
    frame_time_s: f64,
    frame_interval_s: f64,
) -> Result<Vec<PathBuf>> {
    let (w, h) = (frame.film.width, frame.film.height);
    let radiance = dir.join(RADIANCE_EXR);
    io::write_exr(&radiance, &colour::radiance_image(frame))?;
    let irradiance = dir.join(IRRADIANCE_EXR);
    io::write_exr(&irradiance, &colour::irradiance_image(frame))?;
    let mut files = vec![radiance, irradiance];
    let png = dir.join(IMAGE_PNG);
    io::write_png_rgb8(&png, w, h, &colour::display_rgb8(frame, sensor))?;
    if let Some(raw) = &frame.raw {
        let raw_png = dir.join(RAW_PNG);
        io::write_png_gray16(&raw_png, w, h, &raw.dn)?;
        let expected = dir.join(EXPECTED_EXR);
        io::write_exr(&expected, &colour::expected_image(raw, w, h))?;
        files.extend([raw_png, expected]);
    }
    let json = dir.join(CAMERA_JSON);
    write_json(
        &json,
        &colour::camera_record(frame, sensor, frame_time_s, frame_interval_s),
    )?;
    files.extend([png, json]);
    Ok(files)
}

/// Writes the ground-truth files of `ft` into `dir`: `truth.exr` (every channel, see
/// [`truth_layers`]), `flow_fwd.flo` / `flow_fwd_kitti.png` and `flow_bwd.flo` /
/// `flow_bwd_kitti.png` (Middlebury and KITTI, to frames `k + 1` and `k - 1`),
/// `depth_mm.png` and `instance.png` (16-bit) and `labels.json`. Returns the paths in that
/// order.
pub fn write_truth(dir: &Path, ft: &FrameTruth) -> Result<Vec<PathBuf>> {
    let (w, h) = (ft.truth.width, ft.truth.height);
    let mut files = Vec::new();
    let path = dir.join(TRUTH_EXR);
    write_layers_exr(&path, &truth_layers(ft))?;
    files.push(path);
    for (flo_name, kitti_name, field) in [
        (FLOW_FWD_FLO, FLOW_FWD_KITTI_PNG, &ft.forward),
        (FLOW_BWD_FLO, FLOW_BWD_KITTI_PNG, &ft.backward),
    ] {
        let path = dir.join(flo_name);
        // Middlebury's "unknown" for points behind the camera.
        let unknown = |x: f32| if x.is_finite() { x } else { 1e10 };
        let du: Vec<f32> = field.du.iter().map(|&x| unknown(x)).collect();
        let dv: Vec<f32> = field.dv.iter().map(|&x| unknown(x)).collect();
        flo::write_flo(&path, w, h, &du, &dv)?;
        files.push(path);
        // KITTI's valid bit: the point is in view at the other time (KITTI's "flow_occ":
        // occluded points keep their motion; the occlusion mask is in truth.exr), and the
        // writer also clears it where the flow is beyond the format's +/-512 px.
        let valid: Vec<bool> = field.occlusion.iter().map(|&o| o & OUT_OF_VIEW == 0).collect();
        let path = dir.join(kitti_name);
        kitti::write_kitti_flow(&path, w, h, &field.du, &field.dv, &valid)?;
        files.push(path);
    }
    let path = dir.join(DEPTH_MM_PNG);
    kitti::write_depth_mm_png(&path, w, h, &ft.truth.depth_z())?;
    files.push(path);
    let path = dir.join(INSTANCE_PNG);
    let ids: Vec<u16> = ft
        .truth
        .pixels
        .iter()
        .map(|p| p.instance_id.min(65535) as u16)
        .collect();
    io::write_png_gray16(&path, w, h, &ids)?;
    files.push(path);
    let path = dir.join(LABELS_JSON);
    let record = serde_json::to_value(ft.labels()).map_err(|e| encode_error(&path, e))?;
    write_json(&path, &record)?;
    files.push(path);
    Ok(files)
}

/// Writes `value` as indented JSON to `path`, atomically.
fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(|e| encode_error(path, e))?;
    io::write_atomic(path, text.as_bytes())
}

/// A JSON serialiser's failure on `path`, displayed as `NAME: reason` (the file name only).
fn encode_error(path: &Path, e: serde_json::Error) -> Error {
    Error::Encode {
        path: path.file_name().map_or_else(|| path.to_path_buf(), PathBuf::from),
        message: e.to_string(),
    }
}

/// Writes a frame folder `frame_dir` whole: `write` fills a temporary sibling folder
/// ([`temp_dir_for`], cleared first), which is then renamed into place, replacing an earlier
/// `frame_dir`. Returns what `write` returned (paths it returns name the temporary folder).
pub fn write_frame_folder<T>(frame_dir: &Path, write: impl FnOnce(&Path) -> Result<T>) -> Result<T> {
    let tmp = temp_dir_for(frame_dir);
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    let written = write(&tmp)?;
    if frame_dir.is_dir() {
        std::fs::remove_dir_all(frame_dir).map_err(|e| Error::io(frame_dir, e))?;
    }
    std::fs::rename(&tmp, frame_dir).map_err(|e| Error::io(frame_dir, e))?;
    Ok(written)
}

/// The temporary sibling of `dir` a frame folder is written into: `.NAME.partial`.
pub fn temp_dir_for(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.with_file_name(format!(".{name}.partial"))
}

/// True when `dir` is a frame folder: named `frame_*` and holding [`REQUIRED_FILES`].
pub fn is_frame_folder(dir: &Path) -> bool {
    let name = dir.file_name().and_then(|n| n.to_str()).unwrap_or("");
    name.starts_with(FRAME_DIR_PREFIX) && REQUIRED_FILES.iter().all(|f| dir.join(f).is_file())
}

/// A frame folder on disk, read through typed accessors. Each read names the file it failed
/// on: [`Error::Usage`] for a missing file or one that is no regular file,
/// [`Error::Input`] for a file that cannot be decoded, [`Error::Dataset`] for a missing
/// channel or a size that disagrees with the image.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameFolder {
    /// The folder.
    pub dir: PathBuf,
}

/// A developed 8-bit image read from a frame folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb8Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Row-major RGB, 3 bytes per pixel, row 0 on top.
    pub rgb: Vec<u8>,
}

/// The channels of a frame's `truth.exr`, looked up by name ([`super::names`]).
#[derive(Clone, Debug)]
pub struct TruthChannels {
    /// The file they were read from.
    pub path: PathBuf,
    /// Every channel.
    pub layers: Layers,
}

impl TruthChannels {
    /// Width, pixels.
    pub fn width(&self) -> u32 {
        self.layers.width
    }

    /// Height, pixels.
    pub fn height(&self) -> u32 {
        self.layers.height
    }

    /// The f32 channel `name`; an [`Error::Dataset`] naming the file when it has none.
    pub fn f32(&self, name: &str) -> Result<&[f32]> {
        self.layers.f32(name).ok_or_else(|| self.missing("f32", name))
    }

    /// The u32 channel `name`; an [`Error::Dataset`] naming the file when it has none.
    pub fn u32(&self, name: &str) -> Result<&[u32]> {
        self.layers.u32(name).ok_or_else(|| self.missing("u32", name))
    }

    fn missing(&self, kind: &str, name: &str) -> Error {
        Error::Dataset {
            path: self.path.clone(),
            message: format!("no {kind} channel `{name}`"),
        }
    }
}

impl FrameFolder {
    /// The frame folder `dir` (nothing is read yet).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// The path of file `name` in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// `image.png`, decoded to 8-bit RGB.
    pub fn image(&self) -> Result<Rgb8Image> {
        let path = self.path(IMAGE_PNG);
        let bytes = crate::input::read_bytes(&path, "PNG image", crate::input::BINARY_MAX_BYTES)?;
        let decoded = image::load_from_memory(&bytes)
            .map_err(|e| Error::Input {
                file: path.clone(),
                line: 0,
                column: 0,
                message: format!("cannot decode the image: {e}"),
            })?
            .to_rgb8();
        Ok(Rgb8Image {
            width: decoded.width(),
            height: decoded.height(),
            rgb: decoded.into_raw(),
        })
    }

    /// `truth.exr`, every channel.
    pub fn truth(&self) -> Result<TruthChannels> {
        let path = self.path(TRUTH_EXR);
        let layers = read_layers_exr(&path)?;
        Ok(TruthChannels { path, layers })
    }

    /// `truth.exr`, checked to be `width` x `height` (the image's size).
    pub fn truth_sized(&self, width: u32, height: u32) -> Result<TruthChannels> {
        let truth = self.truth()?;
        if (truth.width(), truth.height()) != (width, height) {
            return Err(Error::Dataset {
                path: truth.path.clone(),
                message: format!(
                    "{}x{} but {IMAGE_PNG} is {width}x{height}",
                    truth.width(),
                    truth.height()
                ),
            });
        }
        Ok(truth)
    }

    /// `labels.json`.
    pub fn labels(&self) -> Result<FrameLabels> {
        let path = self.path(LABELS_JSON);
        let text = crate::input::read_text(&path, "camsim labels.json", crate::input::TEXT_MAX_BYTES)?;
        serde_json::from_str(&text).map_err(|e| Error::Input {
            file: path.clone(),
            line: e.line(),
            column: e.column(),
            message: format!("not a camsim labels.json: {e}"),
        })
    }
}
