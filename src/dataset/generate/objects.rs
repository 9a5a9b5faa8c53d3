//! The objects of a generated sequence: each drawn shape, class, motion and material, placed on
//! the ground inside the frame-0 view and clear of the camera path and of the other objects;
//! then the `[distractors]` (primitives of class `distractor`), placed the same way.

use super::camera::{CameraPath, PathKey, path_at};
use super::shapes::{ShapeGeometry, primitive_geometry, shape_geometry};
use super::{DISTRACTOR, DISTRACTOR_COUNT, DISTRACTOR_MATERIAL, LAYOUT, OBJECT, OBJECT_MATERIAL, Sequence};
use crate::dataset::appearance::{material, q, rot_y, vec3};
use crate::dataset::spec::{Classes, Interval};
use crate::random::RandomStream;
use crate::scene::desc::{KeyDesc, ObjectDesc, SceneDesc, sp};
use glam::DVec3;

/// Class of `[distractors]` objects (background for detection, like `ground`).
pub const DISTRACTOR_CLASS: &str = "distractor";

/// Sides of distractor spheres, cylinders and disks (and a sphere's rings: half of it), fewer
/// than a scene file's default so that clutter stays cheap to render.
const DISTRACTOR_SEGMENTS: i64 = 24;

/// Placement attempts per object before it is left out.
pub const PLACEMENT_TRIES: u32 = 200;

/// An object placed in the scene.
#[derive(Clone, Debug)]
pub struct Placed {
    /// Bounding-sphere centre over time (keys).
    pub centre: Vec<PathKey>,
    /// Bounding-sphere radius, metres.
    pub radius: f64,
}

/// The objects of a sequence.
pub struct Objects {
    /// How many were drawn.
    pub requested: u32,
    /// Those placed, in order.
    pub objects: Vec<Placed>,
    /// The distractors placed, in order.
    pub distractors: Vec<Placed>,
}

impl Objects {
    /// Objects and distractors.
    pub fn all(&self) -> Vec<&Placed> {
        self.objects.iter().chain(&self.distractors).collect()
    }
}

/// The drawn motion of an object: ground velocity (m/s) and spin about +y (degrees/s).
struct Motion {
    moving: bool,
    velocity: DVec3,
    spin: f64,
}

/// Draws and places the objects of `seq`, adding their materials and `[[object]]` tables to
/// `desc`; an object that finds no place is left out with a warning.
pub(super) fn place(seq: &Sequence, cam: &CameraPath, desc: &mut SceneDesc, warnings: &mut Vec<String>) -> Objects {
    let os = &seq.spec.objects;
    let requested = seq.draws(LAYOUT).int(os.count.lo, os.count.hi);
    let mut placed: Vec<Placed> = Vec::new();
    for k in 0..requested {
        let mut d = seq.draws(OBJECT + k as u64);
        let (n_types, n_meshes) = (os.types.len(), os.meshes.len());
        let shape = d.index(n_types + n_meshes + os.assemblies.len());
        let class = match &os.classes {
            Classes::ByType if shape < n_types => os.types[shape].name().to_string(),
            Classes::ByType if shape < n_types + n_meshes => os.meshes[shape - n_types].stem.clone(),
            Classes::ByType => os.assemblies[shape - n_types - n_meshes].name().to_string(),
            Classes::Names(n) => n[d.index(n.len())].clone(),
        };
        let motion = draw_motion(seq, &mut d);
        let yaw0 = d.between(-180.0, 180.0);
        let draw_shape = |s: f64, d: &mut RandomStream| shape_geometry(seq.spec, shape, s, d);
        let Some((geo, c0)) = find_place(seq, cam, os.size_m, &draw_shape, &motion, &placed, &mut d) else {
            warnings.push(format!(
                "sequence {}: object {} of {requested} left out: no place for it clear of the others and \
                 inside the view after {PLACEMENT_TRIES} tries (fewer or smaller [objects], or a larger \
                 [camera] distance_m)",
                seq.i,
                k + 1
            ));
            continue;
        };
        let name = format!("object_{}", k + 1);
        let mut object = geo.object.clone();
        object.name = Some(sp(name.clone()));
        object.class = Some(sp(class));
        let own_material = shape >= n_types && shape < n_types + n_meshes && os.keep_mesh_materials;
        if !own_material {
            let mut md = seq.draws(OBJECT_MATERIAL + k as u64);
            desc.materials.insert(name.clone(), sp(material(seq.spec, &mut md)));
            part_materials(seq, &name, &mut object, desc, &mut md);
            object.material = Some(sp(name));
        }
        pose(seq, &geo, c0, &motion, yaw0, &mut object);
        desc.object.push(sp(object));
        placed.push(Placed {
            centre: [seq.t0, seq.t1]
                .map(|t| PathKey {
                    t,
                    p: c0 + motion.velocity * t,
                })
                .to_vec(),
            radius: geo.radius,
        });
    }
    let distractors = place_distractors(seq, cam, &placed, desc, warnings);
    Objects {
        requested,
        objects: placed,
        distractors,
    }
}

/// The parts of a group that name a material role: renamed `NAME_ROLE`, each role's material
/// drawn once from `md` ([`super::assemblies::role_material`]).
fn part_materials(seq: &Sequence, name: &str, object: &mut ObjectDesc, desc: &mut SceneDesc, md: &mut RandomStream) {
    let Some(parts) = object.parts.as_mut() else { return };
    for p in parts.get_mut().iter_mut() {
        let p = p.get_mut();
        let Some(role) = p.material.as_ref().map(|m| m.get_ref().clone()) else {
            continue;
        };
        let full = format!("{name}_{role}");
        if !desc.materials.contains_key(&full) {
            let m = super::assemblies::role_material(seq.spec, &role, md);
            desc.materials.insert(full.clone(), sp(m));
        }
        p.material = Some(sp(full));
    }
}

/// Draws and places the `[distractors]` of `seq` (static primitives of class
/// [`DISTRACTOR_CLASS`], named `distractor_K`), clear of the `objects` and of each other.
fn place_distractors(
    seq: &Sequence,
    cam: &CameraPath,
    objects: &[Placed],
    desc: &mut SceneDesc,
    warnings: &mut Vec<String>,
) -> Vec<Placed> {
    let ds = &seq.spec.distractors;
    if ds.count.hi == 0 {
        return Vec::new();
    }
    let requested = seq.draws(DISTRACTOR_COUNT).int(ds.count.lo, ds.count.hi);
    let mut all: Vec<Placed> = objects.to_vec();
    let still = Motion {
        moving: false,
        velocity: DVec3::ZERO,
        spin: 0.0,
    };
    let mut placed = Vec::new();
    for k in 0..requested {
        let mut d = seq.draws(DISTRACTOR + k as u64);
        let kind = ds.types[d.index(ds.types.len())];
        let yaw0 = d.between(-180.0, 180.0);
        let draw_shape = |s: f64, d: &mut RandomStream| primitive_geometry(kind, s, d);
        let Some((geo, c0)) = find_place(seq, cam, ds.size_m, &draw_shape, &still, &all, &mut d) else {
            warnings.push(format!(
                "sequence {}: distractor {} of {requested} left out: no place for it after {PLACEMENT_TRIES} tries",
                seq.i,
                k + 1
            ));
            continue;
        };
        let name = format!("distractor_{}", k + 1);
        let mut object = geo.object.clone();
        object.name = Some(sp(name.clone()));
        object.class = Some(sp(DISTRACTOR_CLASS.to_string()));
        match object.kind.get_ref().as_str() {
            "sphere" => {
                object.segments = Some(sp(DISTRACTOR_SEGMENTS));
                object.rings = Some(sp(DISTRACTOR_SEGMENTS / 2));
            }
            "cylinder" | "disk" => object.segments = Some(sp(DISTRACTOR_SEGMENTS)),
            _ => {}
        }
        let mut md = seq.draws(DISTRACTOR_MATERIAL + k as u64);
        desc.materials.insert(name.clone(), sp(material(seq.spec, &mut md)));
        object.material = Some(sp(name));
        pose(seq, &geo, c0, &still, yaw0, &mut object);
        desc.object.push(sp(object));
        let p = Placed {
            centre: [seq.t0, seq.t1].map(|t| PathKey { t, p: c0 }).to_vec(),
            radius: geo.radius,
        };
        all.push(p.clone());
        placed.push(p);
    }
    placed
}

/// Whether the object moves, and how.
fn draw_motion(seq: &Sequence, d: &mut RandomStream) -> Motion {
    let os = &seq.spec.objects;
    let moving = d.chance(os.motion_probability);
    if !moving {
        return Motion {
            moving,
            velocity: DVec3::ZERO,
            spin: 0.0,
        };
    }
    let heading = d.between(0.0, std::f64::consts::TAU);
    let speed = os.speed_m_s.draw(d);
    let spin = os.angular_speed_deg_s.draw(d) * if d.chance(0.5) { 1.0 } else { -1.0 };
    Motion {
        moving,
        velocity: DVec3::new(heading.sin(), 0.0, heading.cos()) * speed,
        spin,
    }
}

/// Up to [`PLACEMENT_TRIES`] drawn sizes and places: a ray through a random point of the
/// frame-0 image onto the plane of the centre, kept when the bounding sphere is inside the
/// frame-0 view and clear of the camera and the placed objects at every check time. Returns
/// the shape and its frame-0 centre.
fn find_place(
    seq: &Sequence,
    cam: &CameraPath,
    size_m: Interval,
    shape: &dyn Fn(f64, &mut RandomStream) -> ShapeGeometry,
    motion: &Motion,
    placed: &[Placed],
    d: &mut RandomStream,
) -> Option<(ShapeGeometry, DVec3)> {
    let (pos0, dist) = (cam.pos0, cam.dist);
    for _ in 0..PLACEMENT_TRIES {
        let s = size_m.draw(d);
        let geo = shape(s, d);
        let (u, w) = (d.between(-0.9, 0.9), d.between(-0.9, 0.9));
        let dir = cam.fwd + cam.right * (u * cam.tan_x) + cam.down * (w * cam.tan_y);
        if dir.y.abs() < 1e-9 {
            continue;
        }
        let t = (geo.centre_height - pos0.y) / dir.y;
        let depth = seq.spec.objects.depth_factor;
        if t < depth.lo * dist || t > depth.hi * dist {
            continue;
        }
        let c0 = pos0 + dir * t;
        let r = geo.radius;
        // The whole bounding sphere inside the frame-0 view.
        let rel = c0 - pos0;
        let z = rel.dot(cam.fwd);
        if z <= r + 0.05
            || (rel.dot(cam.right).abs() + r) / z > 0.98 * cam.tan_x
            || (rel.dot(cam.down).abs() + r) / z > 0.98 * cam.tan_y
        {
            continue;
        }
        let clear = seq.check_times.iter().all(|&t| {
            let c = c0 + motion.velocity * t;
            path_at(&cam.keys, t).distance(c) > r + 0.05
                && placed
                    .iter()
                    .all(|p| path_at(&p.centre, t).distance(c) > r + p.radius + 0.01 * (r + p.radius))
        });
        if clear {
            return Some((geo, c0));
        }
    }
    None
}

/// The object's pose: `translate` of the ground contact point plus the shape's offset (its
/// centre for primitives; for meshes, the scaled file origin relative to its bounds), a yaw
/// about +y, and the mesh scale; keyframes over the sequence when it moves.
fn pose(seq: &Sequence, geo: &ShapeGeometry, c0: DVec3, motion: &Motion, yaw0: f64, o: &mut ObjectDesc) {
    let base = DVec3::new(c0.x, 0.0, c0.z);
    let translate = |p: DVec3, yaw: f64| vec3(p + rot_y(geo.origin, yaw));
    let yaw_deg = |yaw: f64| sp(vec![0.0, q(yaw) as f32, 0.0]);
    let scale = geo.scale.map(|s| sp(toml::Value::Float(q(s))));
    if !motion.moving {
        o.translate = Some(translate(base, yaw0));
        o.rotate_deg = Some(yaw_deg(yaw0));
        o.scale = scale;
        return;
    }
    let (t0, t1) = (seq.t0, seq.t1);
    let segments = ((motion.spin.abs() * (t1 - t0)) / 90.0)
        .ceil()
        .clamp(1.0, 2.0 * seq.spec.frames_per_sequence as f64 + 4.0) as u32;
    let keys = (0..=segments).map(|j| {
        let t = t0 + (t1 - t0) * j as f64 / segments as f64;
        let yaw = yaw0 + motion.spin * t;
        sp(KeyDesc {
            time_s: sp(t),
            translate: Some(translate(base + motion.velocity * t, yaw)),
            rotate_deg: Some(yaw_deg(yaw)),
            scale: scale.clone(),
            ..Default::default()
        })
    });
    o.keyframes = Some(sp(keys.collect()));
}
