//! Score a corner detector against the exact truth of a rendered frame: detect Harris corners
//! in the 8-bit image and match them one-to-one with the visible mesh corners (keypoints) of
//! the truth, as `camsim eval corners` does for a whole dataset.
//!
//! ```text
//! cargo run --release --example score_corners
//! ```
//!
//! To score your own detector, put its points (pixels, centre of the top-left pixel at
//! (0, 0), y down) in `predicted` instead.

use camsim::FrameTruth;
use camsim::accel::Bvh;
use camsim::frame::colour::display_rgb8;
use camsim::integrator::world::World;
use camsim::math::Vec2;
use camsim::metrics::features::{PointMatchOptions, evaluate_points};
use camsim::progress::Silent;
use camsim::truth::labels::SceneFeatures;
use camsim::vision::gray::GrayImage;
use camsim::vision::harris::{HarrisOptions, detect_keypoints};
use std::path::Path;

fn main() -> camsim::Result<()> {
    // The evaluation scene: two matte boxes, spheres and a textured poster.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/eval.toml");
    let mut scene = camsim::scene::load(&path)?;
    scene.camera = scene.camera.with_resolution(320, 240);
    scene.render.spp = 16;
    let bvh = Bvh::build(&scene.geometry);
    let frame = camsim::render_frame(&scene, &bvh, &Silent);

    // The 8-bit sRGB picture that `image.png` holds, then grey in [0, 1] as OpenCV reads it.
    let rgb = display_rgb8(&frame, &scene.sensor);
    let (w, h) = (frame.film.width as usize, frame.film.height as usize);
    let gray = GrayImage::from_rgb8(w, h, &rgb);

    // The detector under test.
    let predicted: Vec<Vec2> = detect_keypoints(&gray, &HarrisOptions::default())
        .iter()
        .map(|k| k.position_px)
        .collect();

    // The truth: every keypoint of every object that is in view and not occluded.
    let world = World::new(&scene, &bvh);
    let labels = FrameTruth::render(&scene, &world, &SceneFeatures::new(&scene), &frame.camera, 0);
    let truth: Vec<Vec2> = labels
        .objects
        .iter()
        .flat_map(|o| &o.keypoints)
        .filter(|k| k.visible)
        .filter_map(|k| k.pixel.map(Vec2::from))
        .collect();

    // One-to-one matching within 1.5 and 3 px; precision, recall, F and localisation error.
    // (`camsim eval` also leaves out detections on textured surfaces, which are real image
    // features but not mesh corners; here they count as false positives.)
    println!("{} detections, {} truth corners", predicted.len(), truth.len());
    for s in evaluate_points(&predicted, &truth, &PointMatchOptions::default()) {
        println!(
            "within {:.1} px: precision {:.3}, recall {:.3}, F {:.3}, RMS error {:.2} px",
            s.radius_px, s.precision, s.recall, s.f, s.rms_error_px
        );
    }
    Ok(())
}
