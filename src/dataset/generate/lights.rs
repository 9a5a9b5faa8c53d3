//! The lights of a generated sequence, within the photometric ranges of `[lighting]`: a sun
//! and a sky (each with a drawn probability), point lights outside every object, and one
//! fallback point light above the centre when nothing else was drawn.

use super::camera::{CameraPath, offset, path_at};
use super::objects::Placed;
use super::{LIGHTS, Sequence};
use crate::dataset::appearance::{f, vec3};
use crate::scene::desc::{LightDesc, SceneDesc, sp};
use glam::DVec3;

/// A light of type `kind` named `name`, with no other key yet.
fn light(kind: &str, name: String) -> LightDesc {
    LightDesc {
        kind: sp(kind.to_string()),
        name: Some(sp(name)),
        ..Default::default()
    }
}

/// Draws the lights of `seq` into `desc` (point lights that find no place outside the
/// `placed` objects are left out with a warning).
pub(super) fn draw(
    seq: &Sequence,
    cam: &CameraPath,
    placed: &[&Placed],
    desc: &mut SceneDesc,
    warnings: &mut Vec<String>,
) {
    let ls = &seq.spec.lighting;
    let mut d = seq.draws(LIGHTS);
    let before = desc.light.len();
    if d.chance(ls.sun_probability) {
        let lux = ls.sun_illuminance_lux.draw(&mut d);
        let e = ls.sun_elevation_deg.draw(&mut d).to_radians();
        let a = d.between(0.0, std::f64::consts::TAU);
        let warm = DVec3::new(1.0, 0.85, 0.7).lerp(DVec3::ONE, d.next_f64());
        let mut l = light("sun", "sun".into());
        l.direction = Some(vec3(-offset(a, e, 1.0)));
        l.illuminance_lux = Some(f(lux));
        l.color = Some(vec3(warm));
        desc.light.push(sp(l));
    }
    if d.chance(ls.sky_probability) {
        let nits = ls.sky_luminance_nits.draw(&mut d);
        let blue = DVec3::new(0.55, 0.7, 1.0).lerp(DVec3::new(0.9, 0.95, 1.0), d.next_f64());
        let mut l = light("environment", "sky".into());
        l.luminance_nits = Some(f(nits));
        l.color = Some(vec3(blue));
        desc.light.push(sp(l));
    }
    let points = d.int(ls.point_lights.lo, ls.point_lights.hi);
    let horizontal = (cam.pos0 - cam.target).with_y(0.0).length().max(1.0);
    let inside = |p: DVec3| {
        seq.check_times.iter().any(|&t| {
            placed
                .iter()
                .any(|o| path_at(&o.centre, t).distance(p) < o.radius + 0.05)
        })
    };
    for j in 0..points {
        let mut spot = None;
        for _ in 0..50 {
            let rho = d.next_f64().sqrt() * 0.8 * horizontal;
            let phi = d.between(0.0, std::f64::consts::TAU);
            let p = DVec3::new(rho * phi.cos(), ls.point_height_m.draw(&mut d), rho * phi.sin());
            if !inside(p) {
                spot = Some(p);
                break;
            }
        }
        let cd = ls.point_intensity_cd.draw(&mut d);
        let warm = DVec3::new(1.0, 0.75, 0.5).lerp(DVec3::ONE, d.next_f64());
        let Some(p) = spot else {
            warnings.push(format!(
                "sequence {}: point light {} left out: every position tried is inside an object",
                seq.i,
                j + 1
            ));
            continue;
        };
        let mut l = light("point", format!("point_{}", j + 1));
        l.position = Some(vec3(p));
        l.intensity_cd = Some(f(cd));
        l.color = Some(vec3(warm));
        desc.light.push(sp(l));
    }
    if desc.light.len() == before {
        // Nothing drawn would light the scene: one point light above its centre.
        let size = seq.spec.objects.size_m;
        let p = DVec3::new(0.0, ls.point_height_m.hi.max(2.0 * size.hi + 1.0), 0.0);
        let mut l = light("point", "fallback".into());
        l.position = Some(vec3(p));
        l.intensity_cd = Some(f(ls.point_intensity_cd.hi.max(1.0)));
        desc.light.push(sp(l));
    }
}
