//! The drawn shape of a generated object: its scene-file type and dimensions, and the numbers
//! placement needs (bounding sphere, centre height, origin offset, mesh scale).

use crate::dataset::appearance::{f, vec3};
use crate::dataset::spec::{DatasetSpec, Primitive};
use crate::random::RandomStream;
use crate::scene::desc::{ObjectDesc, sp};
use glam::DVec3;

/// A shape's scene keys and the numbers placement needs.
pub struct ShapeGeometry {
    /// `type` and the shape's keys (size, radius, height or path); no pose, name or material.
    pub object: ObjectDesc,
    /// Bounding-sphere radius, metres.
    pub radius: f64,
    /// Height of the bounding-sphere centre above the ground, metres.
    pub centre_height: f64,
    /// `translate` minus the ground contact point, before the yaw (meshes: the scaled file
    /// origin from the bottom centre of its bounds; primitives: up to their centre), metres.
    pub origin: DVec3,
    /// Uniform scale (meshes).
    pub scale: Option<f64>,
}

/// An object of type `kind` with no other key yet.
fn of_type(kind: &str) -> ObjectDesc {
    ObjectDesc {
        kind: sp(kind.to_string()),
        ..Default::default()
    }
}

/// A primitive centred `half_height` above the ground.
fn centred(object: ObjectDesc, radius: f64, half_height: f64) -> ShapeGeometry {
    ShapeGeometry {
        object,
        radius,
        centre_height: half_height,
        origin: DVec3::new(0.0, half_height, 0.0),
        scale: None,
    }
}

/// Draws the dimensions of shape `shape` (an index into types, then meshes, then assemblies)
/// whose largest dimension is `s`, metres.
pub fn shape_geometry(spec: &DatasetSpec, shape: usize, s: f64, d: &mut RandomStream) -> ShapeGeometry {
    let os = &spec.objects;
    let first_assembly = os.types.len() + os.meshes.len();
    if shape >= first_assembly {
        return super::assemblies::geometry(os.assemblies[shape - first_assembly], s, d);
    }
    if shape >= os.types.len() {
        let mesh = &os.meshes[shape - os.types.len()];
        let (lo, hi) = (DVec3::from_array(mesh.min), DVec3::from_array(mesh.max));
        let extent = (hi - lo).max_element().max(1e-9);
        let scale = s / extent;
        let bottom_centre = DVec3::new(0.5 * (lo.x + hi.x), lo.y, 0.5 * (lo.z + hi.z));
        let mut object = of_type(mesh.kind);
        object.path = Some(sp(mesh.path.to_string_lossy().into_owned()));
        return ShapeGeometry {
            object,
            radius: 0.5 * (hi - lo).length() * scale,
            centre_height: 0.5 * (hi.y - lo.y) * scale,
            origin: -bottom_centre * scale,
            scale: Some(scale),
        };
    }
    primitive_geometry(os.types[shape], s, d)
}

/// Draws the dimensions of a primitive of type `p` whose largest dimension is `s`, metres.
pub fn primitive_geometry(p: Primitive, s: f64, d: &mut RandomStream) -> ShapeGeometry {
    let (kind, radius, height, size) = (Primitive::name(p), 0.5 * s, s, s);
    let mut object = of_type(kind);
    match p {
        Primitive::Box => {
            let mut e = [size, size * d.between(0.4, 1.0), size * d.between(0.4, 1.0)];
            // Any of the three edges may be the longest (tall, wide or deep boxes).
            let k = d.index(3);
            e.swap(0, k);
            let e = DVec3::from_array(e);
            object.size = Some(vec3(e));
            centred(object, 0.5 * e.length(), 0.5 * e.y)
        }
        Primitive::Sphere | Primitive::Disk => {
            object.radius = Some(f(radius));
            centred(object, radius, radius)
        }
        Primitive::Cylinder => {
            let (r, h) = if d.chance(0.5) {
                (radius * d.between(0.3, 1.0), height)
            } else {
                (radius, height * d.between(0.3, 1.0))
            };
            object.radius = Some(f(r));
            object.height = Some(f(h));
            centred(object, (r * r + 0.25 * h * h).sqrt(), 0.5 * h)
        }
        Primitive::Quad => {
            let (w, h) = if d.chance(0.5) {
                (size, size * d.between(0.4, 1.0))
            } else {
                (size * d.between(0.4, 1.0), size)
            };
            object.size = Some(sp(vec![*f(w).get_ref(), *f(h).get_ref()]));
            centred(object, 0.5 * (w * w + h * h).sqrt(), 0.5 * h)
        }
    }
}
