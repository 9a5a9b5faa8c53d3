//! Multi-channel OpenEXR with mixed f32 and u32 channels: camsim's `truth.exr`.
//!
//! Standard: OpenEXR 2 single-part scanline file (openexr.com, "OpenEXR File Layout" and
//! "Technical Introduction"), ZIP compression (lossless), channels stored sorted by name as the
//! format requires, `FLOAT` (f32) and `UINT` (u32) pixel types.
//! Channel names follow the EXR layer convention `layer.channel` (`flow_fwd.U`, `normal.X`) or
//! are bare (`depth_z`, `instance_id`). Pixels are row-major, row 0 at the top (EXR's
//! `INCREASING_Y` line order, data window origin at (0, 0)).

use crate::error::{Error, Result};
use crate::image::io::temp_path;
use std::path::Path;

/// One channel's samples: `width * height` values, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub enum Plane {
    /// 32-bit float samples (EXR `FLOAT`; `HALF` channels are widened to this on reading).
    F32(Vec<f32>),
    /// 32-bit unsigned integer samples (EXR `UINT`), e.g. instance ids.
    U32(Vec<u32>),
}

impl Plane {
    /// Number of samples.
    pub fn len(&self) -> usize {
        match self {
            Plane::F32(v) => v.len(),
            Plane::U32(v) => v.len(),
        }
    }

    /// True if the plane holds no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A set of named channels of one size, as stored in one EXR part. The order of `channels` is
/// the caller's; the file stores them sorted by name, and reading returns that sorted order.
#[derive(Clone, Debug, PartialEq)]
pub struct Layers {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `(name, samples)` per channel; names unique, ASCII, `layer.channel` or bare.
    pub channels: Vec<(String, Plane)>,
}

impl Layers {
    /// An empty set of channels of the given size (pixels).
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            channels: Vec::new(),
        }
    }

    /// Adds an f32 channel. Panics if `plane` does not hold `width * height` values (a
    /// programming error).
    pub fn push_f32(&mut self, name: impl Into<String>, plane: Vec<f32>) {
        self.push(name.into(), Plane::F32(plane));
    }

    /// Adds a u32 channel. Panics if `plane` does not hold `width * height` values (a
    /// programming error).
    pub fn push_u32(&mut self, name: impl Into<String>, plane: Vec<u32>) {
        self.push(name.into(), Plane::U32(plane));
    }

    fn push(&mut self, name: String, plane: Plane) {
        assert_eq!(
            plane.len(),
            self.width as usize * self.height as usize,
            "plane size of {name}"
        );
        self.channels.push((name, plane));
    }

    /// The plane named `name`, if there is one and it holds f32 samples.
    pub fn f32(&self, name: &str) -> Option<&[f32]> {
        match self.plane(name)? {
            Plane::F32(v) => Some(v),
            Plane::U32(_) => None,
        }
    }

    /// The plane named `name`, if there is one and it holds u32 samples.
    pub fn u32(&self, name: &str) -> Option<&[u32]> {
        match self.plane(name)? {
            Plane::U32(v) => Some(v),
            Plane::F32(_) => None,
        }
    }

    /// The plane named `name`, of either type.
    pub fn plane(&self, name: &str) -> Option<&Plane> {
        self.channels.iter().find(|(n, _)| n == name).map(|(_, p)| p)
    }

    /// Channel names in stored order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.channels.iter().map(|(n, _)| n.as_str())
    }

    /// Checks what the file format needs: a nonzero size, every plane `width * height` long, and
    /// unique non-empty printable-ASCII names of at most 255 bytes.
    fn validate(&self) -> std::result::Result<(), LayersError> {
        if self.width == 0 || self.height == 0 {
            return Err(LayersError::ZeroSize {
                width: self.width,
                height: self.height,
            });
        }
        if self.channels.is_empty() {
            return Err(LayersError::NoChannels);
        }
        let n = self.width as usize * self.height as usize;
        let mut names: Vec<&str> = Vec::with_capacity(self.channels.len());
        for (name, plane) in &self.channels {
            if name.is_empty() || name.len() > 255 || !name.bytes().all(|b| b.is_ascii_graphic()) {
                return Err(LayersError::BadName(name.clone()));
            }
            if plane.len() != n {
                return Err(LayersError::Length {
                    name: name.clone(),
                    len: plane.len(),
                    expected: n,
                });
            }
            names.push(name);
        }
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(LayersError::Duplicate(w[0].to_string()));
        }
        Ok(())
    }
}

/// Why [`Layers`] cannot be written as an OpenEXR file.
#[derive(Debug, thiserror::Error)]
enum LayersError {
    /// A side is 0.
    #[error("size {width}x{height} has a zero side")]
    ZeroSize { width: u32, height: u32 },
    /// No channel at all.
    #[error("no channels")]
    NoChannels,
    /// A name that is empty, longer than 255 bytes or not printable ASCII.
    #[error("channel name {0:?} is not 1-255 printable ASCII characters")]
    BadName(String),
    /// A plane that does not hold `width * height` values.
    #[error("channel {name} holds {len} values, expected {expected}")]
    Length { name: String, len: usize, expected: usize },
    /// Two channels of one name.
    #[error("channel {0} appears twice")]
    Duplicate(String),
}

/// Writes `layers` as a single-part scanline OpenEXR file (ZIP compression, channels sorted by
/// name, f32 as `FLOAT`, u32 as `UINT`), atomically: to a temporary file beside `path`, then
/// renamed.
///
/// Errors (`Error::Encode`, naming the path) on a zero size, no channels, a plane of the wrong
/// length, or a bad or duplicate name, or if encoding fails; `Error::Io` if the rename fails.
pub fn write_layers_exr(path: &Path, layers: &Layers) -> Result<()> {
    use exr::prelude::{
        AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, SmallVec, Text, WritableImage,
    };
    let fail = |e: String| Error::Encode {
        path: path.to_path_buf(),
        message: format!("cannot write EXR: {e}"),
    };
    layers.validate().map_err(|e| fail(e.to_string()))?;
    let mut channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
    for (name, plane) in &layers.channels {
        let text = Text::new_or_none(name).ok_or_else(|| fail(format!("channel name {name:?}")))?;
        let samples = match plane {
            Plane::F32(v) => FlatSamples::F32(v.clone()),
            Plane::U32(v) => FlatSamples::U32(v.clone()),
        };
        channels.push(AnyChannel::new(text, samples));
    }
    let layer = Layer::new(
        (layers.width as usize, layers.height as usize),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(channels),
    );
    let tmp = temp_path(path);
    if let Err(e) = exr::image::Image::from_layer(layer).write().to_file(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e.to_string()));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Reads the first part of an OpenEXR file (flat, largest resolution level) into [`Layers`]:
/// `UINT` channels as [`Plane::U32`], `FLOAT` as [`Plane::F32`], `HALF` widened to
/// [`Plane::F32`]; channels in the file's (name-sorted) order. The data window's origin is not
/// kept: row 0 is the window's top row. Reading is pedantic: trailing garbage or a missing
/// block is an error rather than silently zero-filled pixels.
///
/// Errors: `Error::Usage` (exit code 2) for a missing path, a folder, a pipe, a device or a
/// file over [`crate::input::BINARY_MAX_BYTES`]; `Error::Io` if it cannot be read;
/// `Error::Format`, naming the path, if it is not a readable OpenEXR file.
pub fn read_layers_exr(path: &Path) -> Result<Layers> {
    use exr::prelude::{FlatSamples, ReadChannels, ReadLayers, read};
    let fail = |e: String| Error::Format {
        path: path.to_path_buf(),
        message: format!("cannot read EXR: {e}"),
    };
    let bytes = crate::input::read_bytes(path, "OpenEXR file", crate::input::BINARY_MAX_BYTES)?;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .pedantic()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| fail(e.to_string()))?;
    let layer = image.layer_data;
    let (w, h) = (layer.size.0, layer.size.1);
    let (width, height) = match (u32::try_from(w), u32::try_from(h)) {
        (Ok(a), Ok(b)) => (a, b),
        _ => return Err(fail(format!("size {w}x{h} is too large"))),
    };
    let mut out = Layers::new(width, height);
    for ch in layer.channel_data.list {
        let name = ch.name.to_string();
        let plane = match ch.sample_data {
            FlatSamples::F16(v) => Plane::F32(v.into_iter().map(f32::from).collect()),
            FlatSamples::F32(v) => Plane::F32(v),
            FlatSamples::U32(v) => Plane::U32(v),
        };
        if plane.len() != w * h {
            return Err(fail(format!(
                "channel {name} holds {} samples, expected {}",
                plane.len(),
                w * h
            )));
        }
        out.channels.push((name, plane));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(width: u32, height: u32) -> Layers {
        let n = (width * height) as usize;
        let mut l = Layers::new(width, height);
        let mut depth: Vec<f32> = (0..n).map(|i| 0.5 + i as f32 * 0.25).collect();
        depth[0] = f32::INFINITY;
        depth[1] = f32::from_bits(1); // smallest subnormal
        depth[2] = -0.0;
        l.push_f32("depth_z", depth);
        let mut ids: Vec<u32> = (0..n as u32).collect();
        ids[0] = u32::MAX;
        ids[1] = 0x8000_0001; // above f32's exact-integer range
        ids[2] = 16_777_217;
        l.push_u32("instance_id", ids);
        l.push_f32("flow_fwd.U", (0..n).map(|i| i as f32 * -1.5 + 0.1).collect());
        l.push_f32("flow_fwd.V", (0..n).map(|i| (i as f32).sin()).collect());
        l.push_f32("normal.X", vec![f32::NEG_INFINITY; n]);
        l
    }

    fn sorted(mut l: Layers) -> Layers {
        l.channels.sort_by(|a, b| a.0.cmp(&b.0));
        l
    }

    fn bits(l: &Layers) -> Vec<(String, Vec<u32>)> {
        l.channels
            .iter()
            .map(|(n, p)| match p {
                Plane::F32(v) => (n.clone(), v.iter().map(|x| x.to_bits()).collect()),
                Plane::U32(v) => (n.clone(), v.clone()),
            })
            .collect()
    }

    #[test]
    fn round_trip_is_exact_for_f32_and_u32() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("truth.exr");
        let l = truth(5, 3);
        write_layers_exr(&path, &l).unwrap();
        let back = read_layers_exr(&path).unwrap();
        assert_eq!((back.width, back.height), (5, 3));
        let names: Vec<&str> = back.names().collect();
        assert_eq!(
            names,
            ["depth_z", "flow_fwd.U", "flow_fwd.V", "instance_id", "normal.X"]
        );
        assert_eq!(bits(&back), bits(&sorted(l.clone())));
        assert_eq!(back.f32("depth_z").unwrap()[0], f32::INFINITY);
        assert_eq!(back.u32("instance_id").unwrap()[0], u32::MAX);
        assert!(back.u32("depth_z").is_none() && back.f32("instance_id").is_none());
        assert!(back.plane("missing").is_none());
        // Only the destination is left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn channel_order_does_not_matter() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.exr"), dir.path().join("b.exr"));
        let l = truth(4, 4);
        let mut reversed = l.clone();
        reversed.channels.reverse();
        write_layers_exr(&a, &l).unwrap();
        write_layers_exr(&b, &reversed).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert_eq!(read_layers_exr(&a).unwrap(), read_layers_exr(&b).unwrap());
    }

    #[test]
    fn bad_layers_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.exr");
        let mut dup = truth(2, 2);
        dup.push_f32("depth_z", vec![0.0; 4]);
        assert!(write_layers_exr(&path, &dup).unwrap_err().to_string().contains("twice"));
        let mut wrong = truth(2, 2);
        wrong.channels.push(("x".into(), Plane::U32(vec![1])));
        assert!(
            write_layers_exr(&path, &wrong)
                .unwrap_err()
                .to_string()
                .contains("holds 1")
        );
        let mut name = truth(2, 2);
        name.push_f32("dépth", vec![0.0; 4]);
        assert!(write_layers_exr(&path, &name).is_err());
        assert!(write_layers_exr(&path, &Layers::new(2, 2)).is_err());
        assert!(write_layers_exr(&path, &Layers::new(0, 2)).is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    #[should_panic(expected = "plane size")]
    fn push_of_wrong_length_panics() {
        Layers::new(2, 2).push_u32("id", vec![0; 3]);
    }

    #[test]
    fn non_exr_and_truncated_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.exr");
        std::fs::write(&path, b"P6\n1 1\n255\n\0\0\0").unwrap();
        let e = read_layers_exr(&path).unwrap_err();
        assert!(
            matches!(e, Error::Format { .. }) && e.to_string().contains("t.exr"),
            "{e}"
        );
        // A missing file is bad input (exit code 2) naming the path.
        let e = read_layers_exr(&dir.path().join("no.exr")).unwrap_err();
        assert!(
            matches!(e, Error::Usage(_)) && e.to_string().contains("no.exr: OpenEXR file not found"),
            "{e}"
        );

        write_layers_exr(&path, &truth(3, 2)).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let cut = dir.path().join("cut.exr");
        for len in 0..bytes.len() {
            std::fs::write(&cut, &bytes[..len]).unwrap();
            let r = read_layers_exr(&cut);
            assert!(
                matches!(r, Err(Error::Format { .. })),
                "{len} of {}: {r:?}",
                bytes.len()
            );
        }
    }

    /// Writes the sample that `read_truth_exr.py` is checked against (to `CAMSIM_SAMPLE_EXR`,
    /// when set).
    #[test]
    fn write_python_sample() {
        if let Some(path) = std::env::var_os("CAMSIM_SAMPLE_EXR") {
            write_layers_exr(Path::new(&path), &truth(4, 3)).unwrap();
        }
    }
}
