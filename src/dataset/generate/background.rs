//! The `[background]` of a generated sequence: upright textured quads (backdrops, class
//! `ground`) standing on the ground behind every object, facing the camera, so that the
//! background behind the objects is not only the ground's texture and the sky.
//!
//! Each backdrop's plane is perpendicular to the camera's horizontal viewing direction `h`
//! at a horizontal distance beyond every object's bounding sphere and every camera key
//! (at every check time), plus a drawn 0.2 ... 2 m; it is shifted sideways by up to 0.8 of
//! the view's half-width there, turned by up to 20 degrees about the vertical, and drawn
//! `backdrop_width_m` by `backdrop_height_m`, textured (three in four) or plain.

use super::camera::{CameraPath, path_at};
use super::objects::Placed;
use super::{BACKGROUND, Sequence};
use crate::dataset::appearance::{f, q, texture, vec3};
use crate::scene::desc::{MaterialDesc, ObjectDesc, SceneDesc, sp};
use glam::DVec3;

/// Adds the backdrops of `seq` (named `backdrop_J`) behind `placed`.
pub(super) fn draw(seq: &Sequence, cam: &CameraPath, placed: &[&Placed], desc: &mut SceneDesc) {
    let bs = &seq.spec.background;
    if bs.backdrops.hi == 0 {
        return;
    }
    let mut d = seq.draws(BACKGROUND);
    let n = d.int(bs.backdrops.lo, bs.backdrops.hi);
    let h = cam.fwd.with_y(0.0).try_normalize().unwrap_or(DVec3::Z);
    let side = h.cross(DVec3::Y).normalize();
    let base = cam.pos0.with_y(0.0);
    let along = |p: DVec3| (p - base).dot(h);
    let mut far = cam.keys.iter().map(|k| along(k.p)).fold(0.0f64, f64::max);
    for o in placed {
        for &t in &seq.check_times {
            far = far.max(along(path_at(&o.centre, t)) + o.radius);
        }
    }
    let facing = (-h.x).atan2(-h.z).to_degrees();
    for j in 0..n {
        let depth = far + d.between(0.2, 2.0);
        let (w, ht) = (bs.backdrop_width_m.draw(&mut d), bs.backdrop_height_m.draw(&mut d));
        let lateral = d.between(-0.8, 0.8) * depth * cam.tan_x;
        let yaw = facing + d.between(-20.0, 20.0);
        let centre = base + h * depth + side * lateral + DVec3::new(0.0, 0.5 * ht, 0.0);
        let ms = &seq.spec.materials;
        let mut material = MaterialDesc {
            kind: sp("lambertian".into()),
            ..Default::default()
        };
        if !ms.textures.is_empty() && d.chance(0.75) {
            let repeat = w.max(ht) / d.between(0.3, 1.5);
            material.albedo_texture = Some(sp(texture(seq.spec, &mut d, repeat)));
        } else {
            let grey = d.between(0.1, 0.8);
            material.albedo = Some(vec3(
                DVec3::new(d.between(0.7, 1.0), d.between(0.7, 1.0), d.between(0.7, 1.0)) * grey,
            ));
        }
        let name = format!("backdrop_{}", j + 1);
        desc.materials.insert(name.clone(), sp(material));
        desc.object.push(sp(ObjectDesc {
            kind: sp("quad".into()),
            name: Some(sp(name.clone())),
            class: Some(sp("ground".into())),
            size: Some(sp(vec![*f(w).get_ref(), *f(ht).get_ref()])),
            material: Some(sp(name)),
            translate: Some(vec3(centre)),
            rotate_deg: Some(sp(vec![0.0, q(yaw) as f32, 0.0])),
            ..Default::default()
        }));
    }
}
