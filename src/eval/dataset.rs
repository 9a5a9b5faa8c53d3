//! The dataset side of an evaluation: finding the frames below a folder, pairing consecutive
//! frames of a sequence, and loading what the metrics compare against (the grey image, the
//! boundary maps, the motion field, the instance mask and the per-object labels).
//!
//! A frame is any folder named `frame_NNNNNN` that holds `image.png`, `truth.exr` and
//! `labels.json` (what `camsim render` and `camsim generate` write, see
//! `docs/ground-truth.md`), read through the frame bundle's reader
//! ([`crate::frame::bundle::FrameFolder`]). Its key is its path relative to the dataset root,
//! with `/`.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::frame::bundle::{FrameFolder, is_frame_folder};
use crate::frame::names::*;
use crate::math::Vec2;
use crate::truth::labels::ObjectTruth;
use crate::vision::gray::GrayImage;

/// One frame of a dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalFrame {
    /// Path relative to the dataset root, `/`-separated (`sequence_000001/frame_000003`).
    pub key: String,
    /// The frame's folder.
    pub dir: PathBuf,
}

/// The frames below a root folder, sorted by key.
#[derive(Clone, Debug)]
pub struct EvalDataset {
    /// The folder given on the command line.
    pub root: PathBuf,
    /// Every frame, sorted by key.
    pub frames: Vec<EvalFrame>,
}

impl EvalDataset {
    /// Finds the frames below `root`. Errors when `root` is not a folder or holds no frame.
    pub fn open(root: &Path) -> Result<Self> {
        if !root.is_dir() {
            return Err(Error::Usage(format!(
                "{}: not a folder (expected a dataset written by camsim render or camsim generate)",
                root.display()
            )));
        }
        let mut frames = Vec::new();
        collect_frames(root, root, &mut frames, 0)?;
        frames.sort_by(|a, b| a.key.cmp(&b.key));
        if frames.is_empty() {
            return Err(Error::Usage(format!(
                "{}: no frame found (a frame is a folder frame_NNNNNN with image.png, truth.exr \
                 and labels.json; render one with `camsim render SCENE --out DIR`)",
                root.display()
            )));
        }
        Ok(Self {
            root: root.to_path_buf(),
            frames,
        })
    }

    /// Index pairs `(k, k + 1)` of consecutive frames in the same folder, in key order.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        (1..self.frames.len())
            .filter(|&i| self.follows(i))
            .map(|i| (i - 1, i))
            .collect()
    }

    /// True when frame `i` is the next frame of frame `i - 1`'s sequence.
    fn follows(&self, i: usize) -> bool {
        i > 0 && self.frames[i - 1].dir.parent() == self.frames[i].dir.parent()
    }

    /// Loads every frame once, in key order, and hands it to `per_frame` (with its index),
    /// which derives what the task keeps of it (detections, features); then, for each pair of
    /// consecutive frames, hands both to `per_pair` (with the pair's index) along with what was
    /// derived. Only the previous frame is kept, so a pairwise task reads and processes each
    /// frame once, not once per pair it is in.
    pub fn walk<T>(
        &self,
        mut per_frame: impl FnMut(usize, &EvalFrame, &FrameData) -> Result<T>,
        mut per_pair: impl FnMut(usize, Visit<'_, T>, Visit<'_, T>) -> Result<()>,
    ) -> Result<()> {
        let mut previous: Option<(FrameData, T)> = None;
        let mut pair = 0;
        for (i, frame) in self.frames.iter().enumerate() {
            let data = FrameData::load(frame)?;
            let derived = per_frame(i, frame, &data)?;
            if let Some((prev_data, prev_derived)) = &previous
                && self.follows(i)
            {
                per_pair(
                    pair,
                    (&self.frames[i - 1], prev_data, prev_derived),
                    (frame, &data, &derived),
                )?;
                pair += 1;
            }
            previous = Some((data, derived));
        }
        Ok(())
    }
}

/// One sequence of a dataset: the frames of one folder, consecutive in key order.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalSequence {
    /// The folder's path relative to the dataset root, `/`-separated (`sequence_000001`);
    /// empty when the frames lie in the root itself (a `camsim render` output).
    pub key: String,
    /// The folder holding the frame folders (and the sequence's `tracks.npz`).
    pub dir: PathBuf,
    /// Indices into [`EvalDataset::frames`].
    pub frames: std::ops::Range<usize>,
}

impl EvalSequence {
    /// The key as a report shows it: `.` for the root.
    pub fn display_key(&self) -> &str {
        if self.key.is_empty() { "." } else { &self.key }
    }
}

impl EvalDataset {
    /// The sequences: runs of frames in the same folder, in key order.
    pub fn sequences(&self) -> Vec<EvalSequence> {
        let mut out: Vec<EvalSequence> = Vec::new();
        for i in 0..self.frames.len() {
            if i > 0 && self.follows(i) {
                if let Some(last) = out.last_mut() {
                    last.frames.end = i + 1;
                }
                continue;
            }
            let key = self.frames[i].key.rsplit_once('/').map_or("", |(parent, _)| parent);
            let dir = self.frames[i].dir.parent().unwrap_or(&self.root).to_path_buf();
            out.push(EvalSequence {
                key: key.to_string(),
                dir,
                frames: i..i + 1,
            });
        }
        out
    }
}

/// One side of a pair in [`EvalDataset::walk`]: the frame, its data, what was derived from it.
pub type Visit<'a, T> = (&'a EvalFrame, &'a FrameData, &'a T);

fn collect_frames(root: &Path, dir: &Path, out: &mut Vec<EvalFrame>, depth: usize) -> Result<()> {
    if depth > 8 {
        return Ok(());
    }
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut subdirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    subdirs.sort();
    for sub in subdirs {
        let name = sub.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if is_frame_folder(&sub) {
            let rel = sub.strip_prefix(root).unwrap_or(&sub);
            let key = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            out.push(EvalFrame { key, dir: sub });
        } else if name != "eval" {
            collect_frames(root, &sub, out, depth + 1)?;
        }
    }
    Ok(())
}

/// The boundary truth of one frame, one flag per pixel per cause (`truth.exr`'s
/// `boundary.*` layers).
#[derive(Clone, Debug, Default)]
pub struct BoundaryTruth {
    /// The union of every cause.
    pub any: Vec<bool>,
    /// Occlusion contours (depth jumps).
    pub depth: Vec<bool>,
    /// Creases within an object.
    pub normal: Vec<bool>,
    /// Object contours.
    pub instance: Vec<bool>,
    /// Texture and material edges.
    pub albedo: Vec<bool>,
}

/// What the metrics compare a frame's predictions against.
#[derive(Clone, Debug)]
pub struct FrameData {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// The developed image as grey ([`GrayImage::from_rgb8`]: OpenCV's grey).
    pub gray: GrayImage,
    /// The developed image, 8-bit RGB, for overlays.
    pub rgb: Vec<u8>,
    /// Boundary maps.
    pub boundary: BoundaryTruth,
    /// Instance id per pixel, 0 = background.
    pub instance_id: Vec<u32>,
    /// Forward motion field to the next frame, pixels (`flow_fwd.U`, `flow_fwd.V`).
    pub flow_fwd: (Vec<f32>, Vec<f32>),
    /// Forward occlusion flags (0 = visible in the next frame).
    pub occlusion_fwd: Vec<u32>,
    /// Backward motion field to the previous frame, pixels (`flow_bwd.U`, `flow_bwd.V`).
    pub flow_bwd: (Vec<f32>, Vec<f32>),
    /// Backward occlusion flags (0 = visible in the previous frame).
    pub occlusion_bwd: Vec<u32>,
    /// Albedo luminance per pixel (`0.2126 R + 0.7152 G + 0.0722 B` of `albedo.*`).
    pub albedo_luminance: Vec<f32>,
    /// Planar depth along the optical axis per pixel, metres (`depth_z`; `+inf` where the
    /// pixel sees the background).
    pub depth_z: Vec<f32>,
    /// Per-object labels (`labels.json`).
    pub objects: Vec<ObjectTruth>,
}

impl FrameData {
    /// Loads `image.png`, `truth.exr` and `labels.json` of `frame`.
    pub fn load(frame: &EvalFrame) -> Result<Self> {
        let folder = FrameFolder::new(&frame.dir);
        let image = folder.image()?;
        let (width, height) = (image.width as usize, image.height as usize);
        let rgb = image.rgb;
        let gray = GrayImage::from_rgb8(width, height, &rgb);
        let truth = folder.truth_sized(image.width, image.height)?;
        let u32_plane = |name: &str| -> Result<Vec<u32>> { Ok(truth.u32(name)?.to_vec()) };
        let f32_plane = |name: &str| -> Result<Vec<f32>> { Ok(truth.f32(name)?.to_vec()) };
        let flag = |name: &str| -> Result<Vec<bool>> { Ok(truth.u32(name)?.iter().map(|&v| v != 0).collect()) };
        let boundary = BoundaryTruth {
            any: flag(BOUNDARY_ANY)?,
            depth: flag(BOUNDARY_DEPTH)?,
            normal: flag(BOUNDARY_NORMAL)?,
            instance: flag(BOUNDARY_INSTANCE)?,
            albedo: flag(BOUNDARY_ALBEDO)?,
        };
        let labels = folder.labels()?;
        let [ar, ag, ab] = ALBEDO.map(|n| truth.f32(n));
        let albedo_luminance = ar?
            .iter()
            .zip(ag?)
            .zip(ab?)
            .map(|((r, g), b)| 0.2126 * r + 0.7152 * g + 0.0722 * b)
            .collect();
        Ok(Self {
            width,
            height,
            albedo_luminance,
            gray,
            rgb,
            boundary,
            instance_id: u32_plane(INSTANCE_ID)?,
            flow_fwd: (f32_plane(FLOW_FWD[0])?, f32_plane(FLOW_FWD[1])?),
            occlusion_fwd: u32_plane(OCCLUSION_FWD)?,
            flow_bwd: (f32_plane(FLOW_BWD[0])?, f32_plane(FLOW_BWD[1])?),
            occlusion_bwd: u32_plane(OCCLUSION_BWD)?,
            depth_z: f32_plane(DEPTH_Z)?,
            objects: labels.objects,
        })
    }

    /// Where the surface point seen at the continuous position `p` (pixels, pixel centre
    /// `(0, 0)` at the top-left) is in the next frame,
    /// through the truth motion field; `None` where it is hidden or out of view there, outside
    /// this image, or behind the camera. The flow is interpolated bilinearly between the four
    /// surrounding pixel centres when they all see the same instance and are all visible in
    /// the next frame, else taken from the nearest pixel.
    pub fn forward_map(&self, p: Vec2) -> Option<Vec2> {
        self.map_through(&self.flow_fwd, &self.occlusion_fwd, p)
    }

    /// The same as [`FrameData::forward_map`] towards the previous frame.
    pub fn backward_map(&self, p: Vec2) -> Option<Vec2> {
        self.map_through(&self.flow_bwd, &self.occlusion_bwd, p)
    }

    fn map_through(&self, flow: &(Vec<f32>, Vec<f32>), occlusion: &[u32], p: Vec2) -> Option<Vec2> {
        let (w, h) = (self.width, self.height);
        let (x, y) = (p.x, p.y);
        let nearest = self.nearest_pixel(p)?;
        if occlusion[nearest] != 0 {
            return None;
        }
        let (fu, fv) = (&flow.0, &flow.1);
        let x0 = x.floor().clamp(0.0, (w - 1) as f32) as usize;
        let y0 = y.floor().clamp(0.0, (h - 1) as f32) as usize;
        let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
        let corners = [y0 * w + x0, y0 * w + x1, y1 * w + x0, y1 * w + x1];
        let id = self.instance_id[nearest];
        let smooth = corners
            .iter()
            .all(|&i| self.instance_id[i] == id && occlusion[i] == 0 && fu[i].is_finite());
        let (du, dv) = if smooth {
            let (ax, ay) = ((x - x0 as f32).clamp(0.0, 1.0), (y - y0 as f32).clamp(0.0, 1.0));
            let lerp = |f: &[f32]| {
                let top = f[corners[0]] * (1.0 - ax) + f[corners[1]] * ax;
                let bottom = f[corners[2]] * (1.0 - ax) + f[corners[3]] * ax;
                top * (1.0 - ay) + bottom * ay
            };
            (lerp(fu), lerp(fv))
        } else {
            (fu[nearest], fv[nearest])
        };
        (du.is_finite() && dv.is_finite()).then_some(Vec2::new(x + du, y + dv))
    }

    /// Pixels where a detection cannot be called right or wrong by this truth: the surfaces
    /// of textured instances (whose albedo luminance spans more than 0.05 over their visible
    /// pixels), whose texture features the mesh truth does not list. Detections there are left
    /// out of precision unless they match a truth item (a "don't care" region, as KITTI's
    /// `DontCare`).
    pub fn textured_mask(&self) -> Vec<bool> {
        let max_id = self.instance_id.iter().copied().max().unwrap_or(0) as usize;
        let mut range = vec![(f32::INFINITY, f32::NEG_INFINITY); max_id + 1];
        for (&id, &a) in self.instance_id.iter().zip(&self.albedo_luminance) {
            if a.is_finite() {
                let r = &mut range[id as usize];
                *r = (r.0.min(a), r.1.max(a));
            }
        }
        let textured: Vec<bool> = range.iter().map(|(lo, hi)| hi - lo > 0.05).collect();
        self.instance_id
            .iter()
            .map(|&id| id != 0 && textured[id as usize])
            .collect()
    }

    /// The index (`y * width + x`) of the pixel whose area holds `p` (pixels, pixel centre
    /// `(0, 0)` at the top-left), or `None` outside the image.
    pub fn nearest_pixel(&self, p: Vec2) -> Option<usize> {
        self.in_image(p).then(|| {
            (p.y.round() as usize).min(self.height - 1) * self.width + (p.x.round() as usize).min(self.width - 1)
        })
    }

    /// True when the pixel nearest to `p` is in `mask` (false outside the image).
    pub fn at(&self, mask: &[bool], p: Vec2) -> bool {
        self.nearest_pixel(p).is_some_and(|i| mask[i])
    }

    /// Every visible keypoint of every object, pixels.
    pub fn visible_keypoints(&self) -> Vec<Vec2> {
        self.objects
            .iter()
            .flat_map(|o| o.keypoints.iter())
            .filter(|k| k.visible)
            .filter_map(|k| k.pixel.map(Vec2::from))
            .collect()
    }

    /// True when `p` (pixels, pixel centre `(0, 0)` at the top-left) lies inside the image
    /// `[-0.5, W - 0.5) x [-0.5, H - 0.5)`.
    pub fn in_image(&self, p: Vec2) -> bool {
        p.x >= -0.5 && p.y >= -0.5 && p.x < self.width as f32 - 0.5 && p.y < self.height as f32 - 0.5
    }
}
