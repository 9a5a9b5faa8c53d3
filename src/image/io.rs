//! Atomic file writing and the image formats: multi-channel f32 OpenEXR and 8-bit PNG.
//!
//! Every write goes to a temporary file in the destination folder and is renamed into place,
//! so an interrupted run never leaves a half-written file under the final name.

use crate::error::{Error, Result};
use crate::image::Image;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A temporary path beside `path`, unique to this process and call.
pub(crate) fn temp_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_path(path);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| Error::io(path, e))
}

/// Writes an f32 image as a single-part OpenEXR file (ZIP compression, channels sorted by
/// name as the format requires), atomically.
pub fn write_exr(path: &Path, image: &Image<f32>) -> Result<()> {
    use exr::prelude::{
        AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, SmallVec, WritableImage,
    };
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = image
        .names
        .iter()
        .zip(&image.planes)
        .map(|(n, p)| AnyChannel::new(n.as_str(), FlatSamples::F32(p.clone())))
        .collect();
    let layer = Layer::new(
        (image.width as usize, image.height as usize),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels),
    );
    let tmp = temp_path(path);
    let result = exr::image::Image::from_layer(layer).write().to_file(&tmp);
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::Encode {
            path: path.to_path_buf(),
            message: format!("cannot write EXR: {e}"),
        });
    }
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Reads every f32 (or f16, converted) channel of the first layer of an OpenEXR file.
pub fn read_exr(path: &Path) -> Result<Image<f32>> {
    use exr::prelude::read_all_flat_layers_from_file;
    let img = read_all_flat_layers_from_file(path).map_err(|e| Error::Format {
        path: path.to_path_buf(),
        message: format!("cannot read EXR: {e}"),
    })?;
    let layer = img.layer_data.first().ok_or_else(|| Error::Format {
        path: path.to_path_buf(),
        message: "EXR has no layer".to_string(),
    })?;
    let size = layer.size;
    let mut out = Image::new(size.0 as u32, size.1 as u32);
    for ch in &layer.channel_data.list {
        let plane: Vec<f32> = ch.sample_data.values_as_f32().collect();
        out.push_channel(ch.name.to_string(), plane);
    }
    Ok(out)
}

/// The error of a PNG encoder that failed on the data for `path`.
fn png_error(path: &Path, e: image::ImageError) -> Error {
    Error::Encode {
        path: path.to_path_buf(),
        message: format!("cannot encode PNG: {e}"),
    }
}

/// Writes 16-bit greyscale values (row-major) as a PNG, atomically.
pub fn write_png_gray16(path: &Path, width: u32, height: u32, values: &[u16]) -> Result<()> {
    let bytes_in: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let mut bytes = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut bytes);
    image::ImageEncoder::write_image(encoder, &bytes_in, width, height, image::ExtendedColorType::L16)
        .map_err(|e| png_error(path, e))?;
    write_atomic(path, &bytes)
}

/// Writes 8-bit RGB pixels (row-major, 3 bytes per pixel) as a PNG, atomically.
pub fn write_png_rgb8(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    let mut bytes = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut bytes);
    image::ImageEncoder::write_image(encoder, rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| png_error(path, e))?;
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png16_round_trip_is_lossless() {
        let dir = std::env::temp_dir().join(format!("camsim-png16-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("raw.png");
        let values: Vec<u16> = vec![0, 1, 255, 256, 4095, 65535];
        write_png_gray16(&path, 3, 2, &values).unwrap();
        let back = image::open(&path).unwrap().to_luma16();
        assert_eq!(back.as_raw(), &values);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn exr_round_trip_is_lossless() {
        let dir = std::env::temp_dir().join(format!("camsim-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.exr");
        let mut img = Image::new(3, 2);
        img.push_channel("R", vec![0.0, 1.0, 2.5, -1.0, 1e-7, 65504.0]);
        img.push_channel("G", vec![1.0; 6]);
        write_exr(&path, &img).unwrap();
        let back = read_exr(&path).unwrap();
        assert_eq!(back.channel("R").unwrap(), img.channel("R").unwrap());
        assert_eq!(back.channel("G").unwrap(), img.channel("G").unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
