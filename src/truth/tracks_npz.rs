//! `tracks.npz`: a sequence's point-track truth in the TAP-Vid layout (Doersch et al.,
//! NeurIPS 2022; the arrays of google-deepmind/tapnet's datasets), so point-tracking tools
//! read it without glue, plus camsim's extras. A NumPy `.npz` archive (a zip of `.npy`
//! files), written deflate-compressed as `np.savez_compressed` does, through ndarray-npy:
//!
//! | key            | shape     | dtype   | meaning                                               |
//! |----------------|-----------|---------|-------------------------------------------------------|
//! | `query_points` | `[N, 3]`  | float32 | `(frame, y, x)` of each query, TAP-Vid's order        |
//! | `tracks`       | `[N, T, 2]` | float32 | `(x, y)` pixels per frame (NaN behind the camera)   |
//! | `occluded`     | `[N, T]`  | bool    | hidden or out of view                                 |
//! | `out_of_view`  | `[N, T]`  | bool    | outside the image or behind the camera                |
//! | `depth_m`      | `[N, T]`  | float32 | planar depth, metres                                  |
//! | `blur_px`      | `[N, T]`  | float32 | image motion over the frame's exposure, pixels        |
//! | `instance_id`  | `[N]`     | uint32  | instance the point is on                              |
//! | `on_keypoint`  | `[N]`     | bool    | queried at a label keypoint                           |
//!
//! Pixels are camsim's (DESIGN.md): the centre of the top-left pixel at (0, 0), x right,
//! y down. The reader takes files from `np.savez` (stored) and `np.savez_compressed`
//! (deflated) alike; a prediction ([`read_predicted_tracks`]) needs only `tracks` and
//! `occluded`, and may store `tracks` as float64 and `occluded` as uint8.

use crate::error::{Error, Result};
use crate::math::Vec2;
use crate::metrics::tracking::Tracks;
use crate::truth::tracks::{QueryPoint, TrackTruth};
use ndarray::{Array, ArrayD, IxDyn};
use ndarray_npy::{NpzReader, NpzWriter, ReadNpyError, ReadNpzError, ReadableElement};
use std::io::Cursor;
use std::path::Path;

/// A format error on `path` about `key`.
fn bad(path: &Path, key: &str, message: impl std::fmt::Display) -> Error {
    Error::Format {
        path: path.to_path_buf(),
        message: format!("key `{key}`: {message}"),
    }
}

/// Writes `truth` to `path` in the layout of the module documentation, atomically
/// (temporary file, fsync, rename: [`crate::image::io::write_atomic`]).
pub fn write_tracks_npz(path: &Path, truth: &TrackTruth) -> Result<()> {
    let (n, t) = (truth.len(), truth.frames());
    let encode = |e: &dyn std::fmt::Display| Error::Encode {
        path: path.to_path_buf(),
        message: format!("cannot write npz: {e}"),
    };
    let rows_ok = |v: usize| v == n;
    let lens = [
        truth.tracks.points.len(),
        truth.tracks.occluded.len(),
        truth.out_of_view.len(),
        truth.depth_m.len(),
        truth.blur_px.len(),
        truth.instance_id.len(),
        truth.on_keypoint.len(),
    ];
    let per_frame_ok = truth.tracks.points.iter().all(|r| r.len() == t)
        && truth.tracks.occluded.iter().all(|r| r.len() == t)
        && truth.out_of_view.iter().all(|r| r.len() == t)
        && truth.depth_m.iter().all(|r| r.len() == t)
        && truth.blur_px.iter().all(|r| r.len() == t);
    if !lens.iter().all(|&v| rows_ok(v)) || !per_frame_ok {
        return Err(encode(&format!(
            "inconsistent track truth: every per-track array must have N = {n} rows of T = {t} frames"
        )));
    }
    let flat2 = |v: &[Vec<f32>]| v.iter().flatten().copied().collect::<Vec<f32>>();
    let flatb = |v: &[Vec<bool>]| v.iter().flatten().copied().collect::<Vec<bool>>();
    let shaped = |e: ndarray::ShapeError| encode(&e);
    let query = Array::from_shape_vec(
        (n, 3),
        truth
            .query_points
            .iter()
            .flat_map(|q| [q.frame as f32, q.position_px.y, q.position_px.x])
            .collect(),
    )
    .map_err(shaped)?;
    let tracks = Array::from_shape_vec(
        (n, t, 2),
        truth.tracks.points.iter().flatten().flat_map(|p| [p.x, p.y]).collect(),
    )
    .map_err(shaped)?;
    let occluded = Array::from_shape_vec((n, t), flatb(&truth.tracks.occluded)).map_err(shaped)?;
    let out_of_view = Array::from_shape_vec((n, t), flatb(&truth.out_of_view)).map_err(shaped)?;
    let depth = Array::from_shape_vec((n, t), flat2(&truth.depth_m)).map_err(shaped)?;
    let blur = Array::from_shape_vec((n, t), flat2(&truth.blur_px)).map_err(shaped)?;
    let ids = Array::from_vec(truth.instance_id.clone());
    let kp = Array::from_vec(truth.on_keypoint.clone());
    let mut npz = NpzWriter::new_compressed(Cursor::new(Vec::new()));
    let e = |e: ndarray_npy::WriteNpzError| encode(&e);
    npz.add_array("query_points", &query).map_err(e)?;
    npz.add_array("tracks", &tracks).map_err(e)?;
    npz.add_array("occluded", &occluded).map_err(e)?;
    npz.add_array("out_of_view", &out_of_view).map_err(e)?;
    npz.add_array("depth_m", &depth).map_err(e)?;
    npz.add_array("blur_px", &blur).map_err(e)?;
    npz.add_array("instance_id", &ids).map_err(e)?;
    npz.add_array("on_keypoint", &kp).map_err(e)?;
    let bytes = npz.finish().map_err(e)?.into_inner();
    crate::image::io::write_atomic(path, &bytes)
}

/// An opened npz archive with the names of its arrays.
struct Archive<'a> {
    path: &'a Path,
    npz: NpzReader<Cursor<Vec<u8>>>,
    names: Vec<String>,
}

impl<'a> Archive<'a> {
    /// Reads `path` (a regular file of at most [`crate::input::BINARY_MAX_BYTES`]).
    fn open(path: &'a Path, what: &str) -> Result<Self> {
        let bytes = crate::input::read_bytes(path, what, crate::input::BINARY_MAX_BYTES)?;
        let format = |e: ReadNpzError| Error::Format {
            path: path.to_path_buf(),
            message: format!("not a NumPy .npz archive: {e}"),
        };
        let mut npz = NpzReader::new(Cursor::new(bytes)).map_err(format)?;
        let names = npz.names().map_err(format)?;
        Ok(Self { path, npz, names })
    }

    /// Array `key` with elements `T`; `Ok(None)` when its dtype is another; an error when
    /// the key is missing or the array cannot be read.
    fn try_read<T: ReadableElement>(&mut self, key: &str, expected: &str) -> Result<Option<ArrayD<T>>> {
        if !self.names.iter().any(|n| n == key) {
            return Err(bad(
                self.path,
                key,
                format!("missing (expected {expected}; the file has {:?})", self.names),
            ));
        }
        match self.npz.by_name::<ndarray::OwnedRepr<T>, IxDyn>(key) {
            Ok(a) => Ok(Some(a)),
            Err(ReadNpzError::Npy(ReadNpyError::WrongDescriptor(_))) => Ok(None),
            Err(e) => Err(bad(self.path, key, format!("cannot read (expected {expected}): {e}"))),
        }
    }

    /// Array `key` as f32, from float32 or float64.
    fn floats(&mut self, key: &str, expected: &str) -> Result<ArrayD<f32>> {
        if let Some(a) = self.try_read::<f32>(key, expected)? {
            return Ok(a);
        }
        if let Some(a) = self.try_read::<f64>(key, expected)? {
            return Ok(a.mapv(|v| v as f32));
        }
        Err(bad(
            self.path,
            key,
            format!("expected {expected} of float32 or float64"),
        ))
    }

    /// Array `key` as bool, from bool or uint8 (nonzero = true).
    fn bools(&mut self, key: &str, expected: &str) -> Result<ArrayD<bool>> {
        if let Some(a) = self.try_read::<bool>(key, expected)? {
            return Ok(a);
        }
        if let Some(a) = self.try_read::<u8>(key, expected)? {
            return Ok(a.mapv(|v| v != 0));
        }
        Err(bad(self.path, key, format!("expected {expected} of bool or uint8")))
    }

    /// Array `key` as u32.
    fn u32s(&mut self, key: &str, expected: &str) -> Result<ArrayD<u32>> {
        self.try_read::<u32>(key, expected)?
            .ok_or_else(|| bad(self.path, key, format!("expected {expected} of uint32")))
    }

    /// Fails unless `a`'s shape is `want` (`None` entries: any length, returned filled in).
    fn shape<T>(&self, key: &str, a: &ArrayD<T>, want: &[Option<usize>], expected: &str) -> Result<Vec<usize>> {
        let got = a.shape();
        let ok = got.len() == want.len() && got.iter().zip(want).all(|(g, w)| w.is_none_or(|w| w == *g));
        if !ok {
            return Err(bad(self.path, key, format!("expected shape {expected}, found {got:?}")));
        }
        Ok(got.to_vec())
    }
}

/// `[N][T]` rows of a standard-layout `[N, T]` array.
fn rows<T: Copy>(a: &ArrayD<T>, n: usize, t: usize) -> Vec<Vec<T>> {
    let flat: Vec<T> = a.iter().copied().collect();
    (0..n).map(|i| flat[i * t..(i + 1) * t].to_vec()).collect()
}

/// `[N][T]` points of an `[N, T, 2]` array of (x, y).
fn points(a: &ArrayD<f32>, n: usize, t: usize) -> Vec<Vec<Vec2>> {
    let flat: Vec<f32> = a.iter().copied().collect();
    (0..n)
        .map(|i| {
            (0..t)
                .map(|k| Vec2::new(flat[(i * t + k) * 2], flat[(i * t + k) * 2 + 1]))
                .collect()
        })
        .collect()
}

/// Reads a `tracks.npz` that [`write_tracks_npz`] wrote (every key of the module
/// documentation). Errors are [`Error::Format`] naming the file, the key and the shape or
/// dtype expected; a file that is missing or no regular file is [`Error::Usage`].
pub fn read_tracks_npz(path: &Path) -> Result<TrackTruth> {
    let mut a = Archive::open(path, "track truth")?;
    let q = a.floats("query_points", "[N, 3]")?;
    let n = a.shape("query_points", &q, &[None, Some(3)], "[N, 3]")?[0];
    let tr = a.floats("tracks", "[N, T, 2]")?;
    let what = format!("[{n}, T, 2]");
    let t = a.shape("tracks", &tr, &[Some(n), None, Some(2)], &what)?[1];
    let nt = format!("[{n}, {t}]");
    let nt_bools = |a: &mut Archive, key: &str| -> Result<Vec<Vec<bool>>> {
        let v = a.bools(key, &nt)?;
        a.shape(key, &v, &[Some(n), Some(t)], &nt)?;
        Ok(rows(&v, n, t))
    };
    let occluded = nt_bools(&mut a, "occluded")?;
    let out_of_view = nt_bools(&mut a, "out_of_view")?;
    let mut nt_floats = |key: &str| -> Result<Vec<Vec<f32>>> {
        let v = a.floats(key, &nt)?;
        a.shape(key, &v, &[Some(n), Some(t)], &nt)?;
        Ok(rows(&v, n, t))
    };
    let depth_m = nt_floats("depth_m")?;
    let blur_px = nt_floats("blur_px")?;
    let n1 = format!("[{n}]");
    let ids = a.u32s("instance_id", &n1)?;
    a.shape("instance_id", &ids, &[Some(n)], &n1)?;
    let kp = a.bools("on_keypoint", &n1)?;
    a.shape("on_keypoint", &kp, &[Some(n)], &n1)?;
    let qf: Vec<f32> = q.iter().copied().collect();
    let mut query_points = Vec::with_capacity(n);
    for i in 0..n {
        let (f, y, x) = (qf[3 * i], qf[3 * i + 1], qf[3 * i + 2]);
        if !(f >= 0.0 && f.fract() == 0.0 && (f as usize) < t.max(1)) {
            return Err(bad(
                path,
                "query_points",
                format!("row {i}: frame {f} is not a frame index in 0..{t}"),
            ));
        }
        query_points.push(QueryPoint {
            frame: f as usize,
            position_px: Vec2::new(x, y),
        });
    }
    Ok(TrackTruth {
        query_points,
        tracks: Tracks {
            points: points(&tr, n, t),
            occluded,
        },
        out_of_view,
        depth_m,
        blur_px,
        instance_id: ids.iter().copied().collect(),
        on_keypoint: kp.iter().copied().collect(),
    })
}

/// Reads predicted tracks from the npz at `path`: `tracks` `[N, T, 2]` (x, y pixels, float32
/// or float64) and `occluded` `[N, T]` (bool or uint8), for the truth's `n` tracks of `t`
/// frames (other keys are ignored). Errors are [`Error::Format`] naming the file, the key and
/// the shape expected; a missing file is [`Error::Usage`].
pub fn read_predicted_tracks(path: &Path, n: usize, t: usize) -> Result<Tracks> {
    let mut a = Archive::open(path, "predicted tracks")?;
    let what = format!("[{n}, {t}, 2]");
    let tr = a.floats("tracks", &what)?;
    a.shape("tracks", &tr, &[Some(n), Some(t), Some(2)], &what)?;
    let nt = format!("[{n}, {t}]");
    let occ = a.bools("occluded", &nt)?;
    a.shape("occluded", &occ, &[Some(n), Some(t)], &nt)?;
    Ok(Tracks {
        points: points(&tr, n, t),
        occluded: rows(&occ, n, t),
    })
}

#[cfg(test)]
#[path = "tracks_npz_tests.rs"]
mod tests;
