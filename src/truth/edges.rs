//! Thin boundary maps for scoring edge and contour detectors (BSDS-style ground truth).
//!
//! Each pixel is compared with its right and its lower neighbour. When the pair differs in a layer's
//! sense, only the pixel of the pair nearer to the camera (smaller `depth_z`; a tie marks the left or
//! upper pixel) is marked. Boundaries are therefore one pixel thick and sit on the occluding side: on an
//! object's own outermost pixels, never on the background behind it. This follows the thin, one-pixel
//! wide human boundary maps of the Berkeley Segmentation Dataset and the way they are scored (Martin,
//! Fowlkes and Malik, "Learning to detect natural image boundaries using local brightness, color, and
//! texture cues", PAMI 2004; Arbeláez et al., "Contour detection and hierarchical image segmentation",
//! PAMI 2011): detector output is thinned and matched one-to-one to ground-truth pixels within a small
//! distance tolerance (0.0075 of the image diagonal by default in the BSDS500 benchmark code), so the
//! ground truth itself must be one pixel thick and its placement on one side is within that tolerance.
//!
//! The layers have distinct meanings. For each neighbour pair, `normal` and `albedo` are only tested
//! where there is neither a depth nor an instance boundary, so they never duplicate a contour:
//!
//! - `depth`: occlusion contours. One side is background (`depth_z` not finite) and the other is not, or
//!   `|z1 - z2| > depth_rel * min(z1, z2)`. Includes self-occlusion within one object.
//! - `instance`: object contours. The instance ids differ (including object against background) and at
//!   least one side is not background. Touching objects at equal depth (a box on a floor) give an
//!   instance boundary without a depth boundary.
//! - `normal`: creases. Same instance, no depth boundary, both normals non-zero, and the normals differ
//!   by more than `normal_deg`.
//! - `albedo`: texture and material edges. Same instance, no depth boundary, both sides not background,
//!   and the largest per-channel absolute albedo difference exceeds `albedo_delta`. A crease that is
//!   also a colour edge is marked in both `normal` and `albedo`.
//! - `any`: the union of the four.
//!
//! Known limitation: `depth_rel` is a relative jump between neighbours, so a smooth surface seen at a
//! very grazing angle (where adjacent pixels' depths differ by more than `depth_rel`, roughly beyond
//! 85–88° incidence at common focal lengths) is reported as a depth boundary.

use glam::Vec3;

/// Thresholds of [`boundary_maps`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryOptions {
    /// Relative planar-depth jump that makes an occlusion boundary: `|z1 - z2| > depth_rel * min(z1, z2)`
    /// (dimensionless, default 0.05).
    pub depth_rel: f32,
    /// Angle between unit world normals above which a crease is marked, in degrees (default 30).
    pub normal_deg: f32,
    /// Largest per-channel absolute difference of linear albedo (0..1) above which a texture or material
    /// edge is marked (default 0.1).
    pub albedo_delta: f32,
}

impl Default for BoundaryOptions {
    fn default() -> Self {
        Self {
            depth_rel: 0.05,
            normal_deg: 30.0,
            albedo_delta: 0.1,
        }
    }
}

/// Per-pixel boundary layers, each `width * height` values of 0 or 1, row-major with row 0 at the top.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BoundaryMaps {
    /// Occlusion contours (depth discontinuities and object-against-background).
    pub depth: Vec<u8>,
    /// Creases within one object: normal discontinuities without a depth discontinuity.
    pub normal: Vec<u8>,
    /// Object contours: instance id changes.
    pub instance: Vec<u8>,
    /// Texture and material edges within one object.
    pub albedo: Vec<u8>,
    /// Union of all layers.
    pub any: Vec<u8>,
}

/// Computes the boundary layers of one frame.
///
/// Inputs are row-major, `width * height` long, row 0 at the top: `depth_z` is planar depth in metres
/// (`+inf` for background; any non-finite value counts as background), `normal` the unit world-space
/// shading or geometric normal (zero for background), `instance_id` the object id, `albedo` the linear
/// RGB albedo. See the module documentation for the rule and the meaning of each layer.
///
/// # Panics
/// If a slice's length is not `width * height`.
pub fn boundary_maps(
    depth_z: &[f32],
    normal: &[Vec3],
    instance_id: &[u32],
    albedo: &[Vec3],
    width: u32,
    height: u32,
    opts: &BoundaryOptions,
) -> BoundaryMaps {
    let (w, h) = (width as usize, height as usize);
    let n = w * h;
    assert_eq!(depth_z.len(), n, "depth_z length");
    assert_eq!(normal.len(), n, "normal length");
    assert_eq!(instance_id.len(), n, "instance_id length");
    assert_eq!(albedo.len(), n, "albedo length");

    let mut maps = BoundaryMaps {
        depth: vec![0; n],
        normal: vec![0; n],
        instance: vec![0; n],
        albedo: vec![0; n],
        any: vec![0; n],
    };
    let cos_crease = opts.normal_deg.to_radians().cos();

    let mut pair = |i: usize, j: usize| {
        let (zi, zj) = (depth_z[i], depth_z[j]);
        let (bg_i, bg_j) = (!zi.is_finite(), !zj.is_finite());
        if bg_i && bg_j {
            return;
        }
        // Nearer pixel of the pair; ties (and equal background status) mark the left/upper one, `i`.
        let mark = if bg_i || (!bg_j && zj < zi) { j } else { i };
        let depth_b = bg_i != bg_j || (zi - zj).abs() > opts.depth_rel * zi.min(zj);
        let inst_b = instance_id[i] != instance_id[j];
        if depth_b {
            maps.depth[mark] = 1;
        }
        if inst_b {
            maps.instance[mark] = 1;
        }
        if depth_b || inst_b {
            return;
        }
        let (ni, nj) = (normal[i], normal[j]);
        let len = ni.length() * nj.length();
        if len > 0.0 && ni.dot(nj) < cos_crease * len {
            maps.normal[mark] = 1;
        }
        if (albedo[i] - albedo[j]).abs().max_element() > opts.albedo_delta {
            maps.albedo[mark] = 1;
        }
    };

    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if x + 1 < w {
                pair(i, i + 1);
            }
            if y + 1 < h {
                pair(i, i + w);
            }
        }
    }

    for i in 0..n {
        maps.any[i] = maps.depth[i] | maps.normal[i] | maps.instance[i] | maps.albedo[i];
    }
    maps
}

#[cfg(test)]
#[path = "edges_tests.rs"]
mod tests;
