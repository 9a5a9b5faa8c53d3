//! Built-in assemblies of primitives for detection datasets: an articulated **figure** (torso,
//! head, upper and lower arms and legs in a drawn pose with drawn proportions) and a
//! **vehicle** (body, cabin, four wheels, sometimes a cargo box). Each is one scene object of
//! `type = "group"` whose `[[object.parts]]` are primitives posed in the group's frame, so it
//! renders as ONE instance (one id, one class, one COCO annotation).
//!
//! Frame: metres, +y up, the assembly facing +z; it is built with a unit height (figure) or
//! length (vehicle), then scaled uniformly so that its largest extent is the drawn `size_m`
//! and stood with its lowest vertex on the ground (as meshes are, see [`super::shapes`]).
//! Limbs and wheels are 16-sided cylinders and the head a 16 x 8 sphere: 16 sides turn by
//! 22.5 degrees, under the 30 degree corner test of [`crate::truth::features`], so their only
//! keypoints are the corners of the boxes (torso; body, cabin, cargo): 8 for a figure, 16 or
//! 24 for a vehicle. A figure has about 750 triangles, a vehicle about 550.
//!
//! Parts with their own look name a *role* as `material` (`skin`, `legs`, `wheels`, `glass`);
//! the object placer renames it `NAME_ROLE` and draws it with [`role_material`]. Parts without
//! one take the object's drawn material.

use super::shapes::ShapeGeometry;
use crate::dataset::appearance::{f, q, vec3};
use crate::dataset::spec::{Assembly, DatasetSpec};
use crate::math::{Transform, Vec3, rotation_from_euler_deg};
use crate::random::RandomStream;
use crate::scene::desc::{MaterialDesc, ObjectDesc, sp};
use crate::scene::mesh::TriMesh;
use glam::{DQuat, DVec3, EulerRot};

/// Sides of limb and wheel cylinders (22.5 degrees each: no keypoint corners on them).
pub const CYLINDER_SEGMENTS: i64 = 16;
/// Segments and rings of the head sphere.
pub const SPHERE_SEGMENTS: (i64, i64) = (16, 8);

/// A primitive of an assembly in its frame, before the final scale.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// `box`, `cylinder` or `sphere`.
    pub kind: &'static str,
    /// Box edges `[x, y, z]`, or `[radius, height, 0]` (cylinder), `[radius, 0, 0]` (sphere).
    pub dims: DVec3,
    /// Centre, in the assembly frame.
    pub centre: DVec3,
    /// Rotation, degrees about X, then Y, then Z (scene-file `rotate_deg`).
    pub rotate_deg: DVec3,
    /// Material role, or `None` for the object's material.
    pub role: Option<&'static str>,
}

impl Part {
    /// Its mesh as the scene loader builds it, posed in the assembly frame.
    pub fn mesh(&self) -> TriMesh {
        let d = self.dims.as_vec3();
        let local = match self.kind {
            "box" => TriMesh::cuboid(d),
            "cylinder" => TriMesh::cylinder(d.x, d.y, CYLINDER_SEGMENTS as u32, true),
            _ => TriMesh::sphere(d.x, SPHERE_SEGMENTS.0 as u32, SPHERE_SEGMENTS.1 as u32),
        };
        let r = rotation_from_euler_deg(self.rotate_deg.as_vec3());
        local.transformed(&Transform::from_trs(self.centre.as_vec3(), r, Vec3::ONE))
    }

    /// The `[[object.parts]]` table.
    fn desc(&self) -> ObjectDesc {
        let mut o = ObjectDesc {
            kind: sp(self.kind.to_string()),
            translate: Some(vec3(self.centre)),
            ..Default::default()
        };
        if self.rotate_deg != DVec3::ZERO {
            o.rotate_deg = Some(vec3(self.rotate_deg));
        }
        match self.kind {
            "box" => o.size = Some(vec3(self.dims)),
            "cylinder" => {
                o.radius = Some(f(self.dims.x));
                o.height = Some(f(self.dims.y));
                o.segments = Some(sp(CYLINDER_SEGMENTS));
            }
            _ => {
                o.radius = Some(f(self.dims.x));
                o.segments = Some(sp(SPHERE_SEGMENTS.0));
                o.rings = Some(sp(SPHERE_SEGMENTS.1));
            }
        }
        o.material = self.role.map(|r| sp(r.to_string()));
        o
    }
}

/// The `rotate_deg` (X, then Y, then Z, degrees) that turns +y onto the unit vector `dir`.
pub fn rotation_onto(dir: DVec3) -> DVec3 {
    let (z, y, x) = DQuat::from_rotation_arc(DVec3::Y, dir.normalize()).to_euler(EulerRot::ZYX);
    DVec3::new(x, y, z) * (180.0 / std::f64::consts::PI)
}

/// A cylinder of radius `r` from `a` to `b`.
fn segment(a: DVec3, b: DVec3, r: f64, role: Option<&'static str>) -> Part {
    Part {
        kind: "cylinder",
        dims: DVec3::new(r, a.distance(b), 0.0),
        centre: 0.5 * (a + b),
        rotate_deg: rotation_onto(b - a),
        role,
    }
}

/// A box of edges `e` centred at `c`.
fn cuboid(e: DVec3, c: DVec3, role: Option<&'static str>) -> Part {
    Part {
        kind: "box",
        dims: e,
        centre: c,
        rotate_deg: DVec3::ZERO,
        role,
    }
}

/// `(0, -1, 0)` swung forward (towards +z) by `flex_deg` about x, then out to side `side`
/// (+1 towards +x) by `spread_deg` about z.
fn limb_direction(flex_deg: f64, spread_deg: f64, side: f64) -> DVec3 {
    let (a, b) = (flex_deg.to_radians(), (side * spread_deg).to_radians());
    let v = DVec3::new(0.0, -a.cos(), a.sin());
    DVec3::new(v.x * b.cos() - v.y * b.sin(), v.x * b.sin() + v.y * b.cos(), v.z)
}

/// The parts of an articulated figure of unit height (standing), drawn from `d`.
pub fn figure_parts(d: &mut RandomStream) -> Vec<Part> {
    let leg = d.between(0.44, 0.5);
    let thigh = leg * d.between(0.47, 0.53);
    let torso_h = d.between(0.28, 0.34);
    let shoulders = d.between(0.2, 0.28);
    let depth = shoulders * d.between(0.45, 0.65);
    let hips = shoulders * d.between(0.7, 0.95);
    let head_r = d.between(0.055, 0.07);
    let (leg_r, arm_r) = (d.between(0.035, 0.05), d.between(0.025, 0.038));
    let (upper_arm, forearm) = (d.between(0.16, 0.19), d.between(0.14, 0.17));
    let bare_arms = d.chance(0.5);
    let mut parts = vec![
        cuboid(
            DVec3::new(shoulders, torso_h, depth),
            DVec3::new(0.0, leg + 0.5 * torso_h, 0.0),
            None,
        ),
        Part {
            kind: "sphere",
            dims: DVec3::new(head_r, 0.0, 0.0),
            centre: DVec3::new(0.0, leg + torso_h + 0.015 + head_r, 0.0),
            rotate_deg: DVec3::ZERO,
            role: Some("skin"),
        },
    ];
    for side in [-1.0, 1.0] {
        // Hip flexion -35..35 degrees, a slight spread, the knee bent 0..70 degrees back.
        let (flex, spread, knee) = (d.between(-35.0, 35.0), d.between(0.0, 12.0), d.between(0.0, 70.0));
        let hip = DVec3::new(side * (0.5 * hips - leg_r), leg, 0.0);
        let knee_p = hip + limb_direction(flex, spread, side) * thigh;
        let ankle = knee_p + limb_direction(flex - knee, spread, side) * (leg - thigh);
        parts.push(segment(hip, knee_p, leg_r, Some("legs")));
        parts.push(segment(knee_p, ankle, leg_r * 0.85, Some("legs")));
        // Shoulder flexion -45..150 degrees (arms back to raised), spread 5..80, elbow 0..110.
        let (flex, spread, elbow) = (d.between(-45.0, 150.0), d.between(5.0, 80.0), d.between(0.0, 110.0));
        let shoulder = DVec3::new(side * (0.5 * shoulders + arm_r), leg + torso_h - arm_r, 0.0);
        let elbow_p = shoulder + limb_direction(flex, spread, side) * upper_arm;
        let wrist = elbow_p + limb_direction(flex + elbow, spread, side) * forearm;
        parts.push(segment(shoulder, elbow_p, arm_r, None));
        let forearm_role = if bare_arms { Some("skin") } else { None };
        parts.push(segment(elbow_p, wrist, arm_r * 0.85, forearm_role));
    }
    parts
}

/// The parts of a vehicle of unit length (along z), drawn from `d`.
pub fn vehicle_parts(d: &mut RandomStream) -> Vec<Part> {
    let width = d.between(0.38, 0.5);
    let wheel_r = d.between(0.1, 0.16);
    let wheel_w = d.between(0.07, 0.12);
    let clearance = wheel_r * d.between(0.4, 0.8);
    let body_h = d.between(0.16, 0.3);
    let wheelbase = d.between(0.55, 0.7);
    let truck = d.chance(0.3);
    let cabin_l = if truck {
        d.between(0.22, 0.32)
    } else {
        d.between(0.3, 0.6)
    };
    let cabin_h = d.between(0.12, 0.28);
    let cabin_w = width * d.between(0.8, 0.95);
    let slack = 0.5 - 0.5 * cabin_l;
    let cabin_z = if truck { slack } else { d.between(-0.6, 0.4) * slack };
    let glass = if d.chance(0.5) { Some("glass") } else { None };
    let top = clearance + body_h;
    let mut parts = vec![
        cuboid(
            DVec3::new(width, body_h, 1.0),
            DVec3::new(0.0, clearance + 0.5 * body_h, 0.0),
            None,
        ),
        cuboid(
            DVec3::new(cabin_w, cabin_h, cabin_l),
            DVec3::new(0.0, top + 0.5 * cabin_h, cabin_z),
            glass,
        ),
    ];
    if truck {
        // A cargo box behind the cabin (a gap of 0.03), inset from the body's sides and back
        // so that no corner of it coincides with one of the body (welded keypoints).
        let l = 1.0 - cabin_l - 0.04;
        let h = cabin_h * d.between(0.9, 1.4);
        parts.push(cuboid(
            DVec3::new(0.97 * width, h, l),
            DVec3::new(0.0, top + 0.5 * h, -0.49 + 0.5 * l),
            None,
        ));
    }
    for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let c = DVec3::new(sx * (0.5 * width - 0.3 * wheel_w), wheel_r, sz * 0.5 * wheelbase);
        parts.push(Part {
            kind: "cylinder",
            dims: DVec3::new(wheel_r, wheel_w, 0.0),
            centre: c,
            rotate_deg: DVec3::new(0.0, 0.0, 90.0),
            role: Some("wheels"),
        });
    }
    parts
}

/// The parts of assembly `a`.
pub fn parts(a: Assembly, d: &mut RandomStream) -> Vec<Part> {
    match a {
        Assembly::Figure => figure_parts(d),
        Assembly::Vehicle => vehicle_parts(d),
    }
}

/// Bounds of the parts' meshes, in the assembly frame.
pub fn bounds(parts: &[Part]) -> (DVec3, DVec3) {
    parts
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            let (a, b) = p.mesh().bounds();
            (lo.min(a.as_dvec3()), hi.max(b.as_dvec3()))
        })
}

/// Draws assembly `a` with largest extent `s` metres: a `type = "group"` object with its
/// parts, uniformly scaled, its lowest point on the ground.
pub fn geometry(a: Assembly, s: f64, d: &mut RandomStream) -> ShapeGeometry {
    let parts = parts(a, d);
    let (lo, hi) = bounds(&parts);
    let scale = s / (hi - lo).max_element().max(1e-9);
    let bottom_centre = DVec3::new(0.5 * (lo.x + hi.x), lo.y, 0.5 * (lo.z + hi.z));
    let object = ObjectDesc {
        kind: sp("group".to_string()),
        parts: Some(sp(parts.iter().map(|p| sp(p.desc())).collect())),
        ..Default::default()
    };
    ShapeGeometry {
        object,
        radius: 0.5 * (hi - lo).length() * scale,
        centre_height: 0.5 * (hi.y - lo.y) * scale,
        origin: -bottom_centre * scale,
        scale: Some(q(scale)),
    }
}

/// The material of a part role: `skin` a skin tone, `legs` a drawn material (trousers),
/// `wheels` dark rubber, `glass` dark glossy plastic; anything else a drawn material.
pub fn role_material(spec: &DatasetSpec, role: &str, d: &mut RandomStream) -> MaterialDesc {
    let of = |kind: &str| MaterialDesc {
        kind: sp(kind.to_string()),
        ..Default::default()
    };
    match role {
        "skin" => {
            // Linear-RGB skin tones from dark to light, a little jitter.
            let t = d.next_f64();
            let c = DVec3::new(0.1, 0.05, 0.03).lerp(DVec3::new(0.62, 0.42, 0.32), t)
                * DVec3::new(d.between(0.9, 1.1), d.between(0.9, 1.1), d.between(0.9, 1.1));
            let mut m = of("lambertian");
            m.albedo = Some(vec3(c.clamp(DVec3::ZERO, DVec3::ONE)));
            m
        }
        "wheels" => {
            let mut m = of("lambertian");
            m.albedo = Some(vec3(DVec3::splat(d.between(0.02, 0.08))));
            m
        }
        "glass" => {
            let mut m = of("plastic");
            m.albedo = Some(vec3(DVec3::new(0.02, 0.03, 0.05) * d.between(0.5, 2.0)));
            m.roughness = Some(f(d.between(0.03, 0.15)));
            m
        }
        _ => crate::dataset::appearance::material(spec, d),
    }
}

#[cfg(test)]
#[path = "assemblies_tests.rs"]
mod tests;
