//! Lens distortion: the rendered image and `Camera::project` agree. A small emitting sphere
//! off the optical axis, seen through strong barrel distortion, has its rendered centroid
//! where the camera projects its centre, while the distortion moves it by many pixels.

use camsim::math::{Vec2, Vec3};
use common::scenes::{BLACK, film, load};

mod common;

fn centroid(distortion: &str) -> (Vec2, Vec2) {
    let text = format!(
        "[render]\nspp = 64\nmax_depth = 1\n\n[camera]\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\n\
         resolution = [320, 240]\nfocal_length_mm = 24.0\nsensor = \"full_frame\"\n{distortion}\n\n\
         {BLACK}\n\
         [[object]]\ntype = \"sphere\"\nradius = 0.06\ntranslate = [2.2, -1.3, -5.0]\nmaterial = \"black\"\nemission_nits = 1.0\n"
    );
    let scene = load(&text);
    let film = film(&scene, 1);
    let (mut sum, mut weight) = (Vec2::ZERO, 0.0);
    for y in 0..film.height {
        for x in 0..film.width {
            let l = film.at(x, y).y;
            sum += Vec2::new(x as f32, y as f32) * l;
            weight += l;
        }
    }
    assert!(weight > 10.0, "the sphere is in view");
    (sum / weight, scene.camera.project(Vec3::new(2.2, -1.3, -5.0)).unwrap())
}

#[test]
fn rendered_centroid_matches_the_projected_centre_under_distortion() {
    let (plain, plain_proj) = centroid("");
    let (bent, bent_proj) = centroid("distortion = { k1 = -0.25, k2 = 0.06, p1 = 0.002, p2 = -0.001 }");
    assert!(
        (plain - plain_proj).length() < 0.1,
        "no distortion: {plain} vs {plain_proj}"
    );
    assert!(
        (bent - bent_proj).length() < 0.1,
        "distorted: centroid {bent} vs projection {bent_proj}"
    );
    assert!(
        (bent - plain).length() > 5.0,
        "the distortion moves the image ({bent} vs {plain})"
    );
}
