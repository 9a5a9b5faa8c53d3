//! One labelled frame in memory: the colour frame and its ground truth, what a frame folder
//! holds (`camsim render`, `camsim generate`), as arrays. The one call a program, a study or
//! the Python module makes for "render, label and capture frame k".

use super::truth::FrameTruth;
use super::{Frame, render_frame_at};
use crate::accel::Bvh;
use crate::integrator::world::World;
use crate::progress::Progress;
use crate::scene::Scene;
use crate::truth::labels::SceneFeatures;

/// A frame and its ground truth.
pub struct LabelledFrame {
    /// The colour frame: radiance, sensor-plane irradiance, the exposure chosen, the raw DN.
    pub frame: Frame,
    /// The truth at the frame's time `t_k`, through the same camera: depth, normals, ids,
    /// coverage, both motion fields, per-object labels and the boundary maps.
    pub truth: FrameTruth,
}

/// Renders frame `k` of `scene` (at `t_k = k / frame_rate`) with its ground truth.
/// `progress` receives the finished pixels of the colour render. For several frames of one
/// scene, [`super::sequence::render_sequence`] builds the truth's world once and writes
/// each frame folder.
pub fn render_labelled_frame(scene: &Scene, bvh: &Bvh, k: u32, progress: &dyn Progress) -> LabelledFrame {
    let frame = render_frame_at(scene, bvh, k, progress);
    let (world, features) = (World::new(scene, bvh), SceneFeatures::new(scene));
    let truth = FrameTruth::render(scene, &world, &features, &frame.camera, k);
    LabelledFrame { frame, truth }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_labelled_frame_is_the_frame_and_the_truth_of_the_sequence() {
        let text = "[render]\nspp = 2\n[camera]\nposition = [0.0, 1.0, 4.0]\nlook_at = [0.0, 0.5, 0.0]\n\
                    resolution = [16, 12]\nfocal_length_mm = 35.0\n[materials.grey]\ntype = \"lambertian\"\nalbedo = [0.5, 0.5, 0.5]\n\
                    [[object]]\ntype = \"sphere\"\nradius = 0.5\ntranslate = [0.0, 0.5, 0.0]\nmaterial = \"grey\"\n\
                    [[light]]\ntype = \"point\"\nposition = [2.0, 3.0, 2.0]\nintensity_cd = 100.0\n";
        let scene = crate::scene::load_str(text, "<labelled>".as_ref(), ".".as_ref()).unwrap();
        let bvh = Bvh::build(&scene.geometry);
        let l = render_labelled_frame(&scene, &bvh, 0, &crate::progress::Silent);
        // The same frame as the colour pipeline alone (same random streams) ...
        let alone = render_frame_at(&scene, &bvh, 0, &crate::progress::Silent);
        assert_eq!(l.frame.film.radiance, alone.film.radiance);
        // ... and truth of the same size that sees the sphere in the middle.
        assert_eq!((l.truth.truth.width, l.truth.truth.height), (16, 12));
        let ids = l.truth.truth.instance_id();
        assert_eq!(ids[6 * 16 + 8], 1, "the centre pixel sees the sphere");
        assert_eq!(l.truth.objects.len(), 1);
    }
}
