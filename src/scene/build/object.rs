//! `[[object]]`: the keys each shape type takes, its material, motion and emission, the
//! primitive meshes (quad, plane, box, sphere, disk, cylinder), an imported file or a group of
//! primitives (`type = "group"`, `[[object.parts]]`), and the instance its world-space
//! triangles become.

use super::Builder;
use crate::error::Result;
use crate::math::{Transform, Vec3};
use crate::motion::Keyframes;
use crate::scene::Instance;
use crate::scene::desc::{ObjectDesc, Sp};
use crate::scene::limits;
use crate::scene::mesh::TriMesh;
use crate::scene::validate::Ctx;
use std::ops::Range;

/// The `type`s an object can have.
const OBJECT_TYPES: [&str; 9] = [
    "quad", "plane", "box", "sphere", "disk", "cylinder", "obj", "gltf", "group",
];

/// The `type`s a part of a group can have.
const PART_TYPES: [&str; 5] = ["quad", "box", "sphere", "disk", "cylinder"];

/// Tessellation defaults: segments around, rings pole to pole.
const DEFAULT_SEGMENTS: u32 = 96;
const DEFAULT_RINGS: u32 = 48;

/// Local meshes of one object, each with its material index.
type Parts = Vec<(TriMesh, u32)>;

/// One `[[object]]` being read: its table, `type` and label for messages.
struct ObjectRef<'d> {
    d: &'d ObjectDesc,
    kind: &'d str,
    /// `[[object]] "NAME"`.
    label: String,
}

impl Builder<'_> {
    /// Adds one `[[object]]` (index `i` in the file).
    pub fn object(&mut self, i: usize, o: &Sp<ObjectDesc>) -> Result<()> {
        let ctx = self.ctx;
        let d = o.get_ref();
        let kind = ctx.choice(&d.kind, "type", &OBJECT_TYPES)?;
        let name = d
            .name
            .as_ref()
            .map_or_else(|| format!("object_{}", i + 1), |n| n.get_ref().clone());
        let obj = ObjectRef {
            d,
            kind,
            label: format!("[[object]] \"{name}\""),
        };
        only_object_keys(ctx, &obj)?;
        let material = self.object_material(&obj)?;
        let motion = self.object_motion(&obj)?;
        // A moving object keeps its mesh in object space.
        let transform = match motion {
            Some(_) => Transform::new(crate::math::Mat4::IDENTITY),
            None => self.transform(&d.translate, &d.rotate_deg, &d.scale)?,
        };
        let emission = object_emission(ctx, d)?;
        let parts = self.object_parts(&obj, material)?;
        self.add_instance(&obj, name, parts, &transform, motion, emission)
    }

    /// The `material` index; `None` for OBJ and glTF files without one (their own materials).
    fn object_material(&self, obj: &ObjectRef) -> Result<Option<u32>> {
        let d = obj.d;
        match &d.material {
            Some(m) => Ok(Some(self.material_ref(m)?)),
            None if matches!(obj.kind, "obj" | "gltf" | "group") => Ok(None),
            None => Err(self.ctx.err(
                d.kind.span(),
                format!(
                    "{}: missing key `material` (the name of a [materials.NAME] table)",
                    obj.label
                ),
            )),
        }
    }

    /// The keyframed motion, which excludes a static pose and emission.
    fn object_motion(&self, obj: &ObjectRef) -> Result<Option<Keyframes>> {
        let (ctx, d, label) = (self.ctx, obj.d, &obj.label);
        let Some(k) = &d.keyframes else { return Ok(None) };
        for (v, key) in [
            (d.translate.as_ref().map(|v| v.span()), "translate"),
            (d.rotate_deg.as_ref().map(|v| v.span()), "rotate_deg"),
            (d.scale.as_ref().map(|v| v.span()), "scale"),
        ] {
            if let Some(span) = v {
                return Err(ctx.err(
                    span,
                    format!("{label}: key `{key}` cannot go with `keyframes` (give the pose in each key)"),
                ));
            }
        }
        if let Some(e) = &d.emission_nits {
            return Err(ctx.err(
                e.span(),
                format!("{label}: moving emitters are not supported yet (`emission_nits` with `keyframes`)"),
            ));
        }
        Ok(Some(self.keyframes(k)?))
    }

    /// The object's local meshes: one primitive, or the shapes of a mesh file.
    fn object_parts(&mut self, obj: &ObjectRef, material: Option<u32>) -> Result<Parts> {
        let ctx = self.ctx;
        if let Some(p) = obj.d.parts.as_ref().filter(|_| obj.kind != "group") {
            return Err(ctx.err(p.span(), format!("{}: key `parts` needs type = \"group\"", obj.label)));
        }
        if matches!(obj.kind, "obj" | "gltf") {
            let Some(p) = &obj.d.path else {
                return Err(ctx.err(
                    obj.d.kind.span(),
                    format!(
                        "{}: type \"{}\" needs key `path` (a mesh file relative to the scene file)",
                        obj.label, obj.kind
                    ),
                ));
            };
            let path = ctx.existing_path(p, "path")?;
            return self.file_parts(obj.kind, &path, p, material);
        }
        if obj.kind == "group" {
            return self.group_parts(obj, material);
        }
        Ok(vec![(primitive(ctx, obj)?, material.unwrap_or(0))])
    }

    /// The parts of a group, each a primitive posed in the group's frame by its own
    /// `translate`, `rotate_deg` and `scale`, with its own `material` or the group's.
    fn group_parts(&mut self, obj: &ObjectRef, material: Option<u32>) -> Result<Parts> {
        let ctx = self.ctx;
        let Some(list) = obj.d.parts.as_ref().filter(|p| !p.get_ref().is_empty()) else {
            let span = obj.d.parts.as_ref().map_or(obj.d.kind.span(), |p| p.span());
            return Err(ctx.err(
                span,
                format!(
                    "{}: type \"group\" needs key `parts` (at least one [[object.parts]] table)",
                    obj.label
                ),
            ));
        };
        let mut parts = Vec::with_capacity(list.get_ref().len());
        for (j, p) in list.get_ref().iter().enumerate() {
            let d = p.get_ref();
            let part = ObjectRef {
                d,
                kind: ctx.choice(&d.kind, "type", &PART_TYPES)?,
                label: format!("{} part {}", obj.label, j + 1),
            };
            only_object_keys(ctx, &part)?;
            let not_on_parts: [(&str, Option<Range<usize>>); 8] = [
                ("name", d.name.as_ref().map(|v| v.span())),
                ("class", d.class.as_ref().map(|v| v.span())),
                ("keyframes", d.keyframes.as_ref().map(|v| v.span())),
                ("keypoints", d.keypoints.as_ref().map(|v| v.span())),
                ("emission_nits", d.emission_nits.as_ref().map(|v| v.span())),
                ("emission_color", d.emission_color.as_ref().map(|v| v.span())),
                ("flip_normals", d.flip_normals.as_ref().map(|v| v.span())),
                ("parts", d.parts.as_ref().map(|v| v.span())),
            ];
            if let Some((key, Some(span))) = not_on_parts.into_iter().find(|(_, s)| s.is_some()) {
                return Err(ctx.err(
                    span,
                    format!(
                        "{}: key `{key}` does not apply to a part (parts take type, the shape keys, translate, rotate_deg, scale and material)",
                        part.label
                    ),
                ));
            }
            let mat = match (&d.material, material) {
                (Some(m), _) => self.material_ref(m)?,
                (None, Some(m)) => m,
                (None, None) => {
                    return Err(ctx.err(
                        d.kind.span(),
                        format!("{}: missing key `material` (on the part or on the group)", part.label),
                    ));
                }
            };
            let pose = self.transform(&d.translate, &d.rotate_deg, &d.scale)?;
            parts.push((primitive(ctx, &part)?.transformed(&pose), mat));
        }
        Ok(parts)
    }

    /// Places the parts in the world (flipped when asked, degenerate triangles dropped),
    /// checks the limits and adds the instance with its keypoints.
    fn add_instance(
        &mut self,
        obj: &ObjectRef,
        name: String,
        parts: Parts,
        transform: &Transform,
        motion: Option<Keyframes>,
        emission: Vec3,
    ) -> Result<()> {
        let (ctx, d, label) = (self.ctx, obj.d, &obj.label);
        let class = d.class.as_ref().map_or("object", |c| c.get_ref().as_str()).to_string();
        let instance = self.instances.len() as u32;
        let first = self.geometry.triangles.len() as u32;
        let mut dropped = 0;
        let flip = d.flip_normals.as_ref().is_some_and(|f| *f.get_ref());
        let mut placed = Vec::with_capacity(parts.len());
        for (mesh, mat) in parts {
            let mut world = mesh.transformed(transform);
            if flip {
                world.flip();
            }
            dropped += world.drop_degenerate();
            placed.push((world, mat));
        }
        limits::check_object(ctx, d, label, &placed, motion.as_ref(), self.geometry.triangles.len())?;
        for (world, mat) in &placed {
            self.push_mesh(world, *mat, instance, emission, false);
        }
        let last = self.geometry.triangles.len() as u32;
        if dropped > 0 {
            self.warnings
                .push(format!("{label}: dropped {dropped} degenerate triangle(s)"));
        }
        if last == first {
            let span = d.path.as_ref().map_or(d.kind.span(), |p| p.span());
            let message = match &d.path {
                Some(p) => format!("{label}: key `path`: {} has no (non-degenerate) triangles", p.get_ref()),
                None => format!("{label}: the mesh has no (non-degenerate) triangles"),
            };
            return Err(ctx.err(span, message));
        }
        if motion.is_some() {
            for t in &mut self.geometry.triangles[first as usize..last as usize] {
                t.moving = true;
            }
        }
        let keypoints = match &d.keypoints {
            None => Vec::new(),
            Some(list) => list
                .get_ref()
                .iter()
                .map(|p| ctx.vec3(p, "keypoints").map(|p| transform.point(p)))
                .collect::<Result<Vec<_>>>()?,
        };
        let class_id = self.class_id(&class);
        self.instances.push(Instance {
            name,
            class,
            instance_id: instance + 1,
            class_id,
            triangles: first..last,
            motion,
            keypoints,
        });
        Ok(())
    }
}

/// Only the keys of the object's type among the shape keys.
fn only_object_keys(ctx: &Ctx, obj: &ObjectRef) -> Result<()> {
    let d = obj.d;
    let specific: &[&str] = match obj.kind {
        "quad" | "plane" | "box" => &["size"],
        "sphere" => &["radius", "segments", "rings"],
        "disk" => &["radius", "segments"],
        "cylinder" => &["radius", "height", "capped", "segments"],
        "group" => &[],
        _ => &["path"],
    };
    let present: [(&str, Option<Range<usize>>); 7] = [
        ("size", d.size.as_ref().map(|v| v.span())),
        ("radius", d.radius.as_ref().map(|v| v.span())),
        ("height", d.height.as_ref().map(|v| v.span())),
        ("capped", d.capped.as_ref().map(|v| v.span())),
        ("segments", d.segments.as_ref().map(|v| v.span())),
        ("rings", d.rings.as_ref().map(|v| v.span())),
        ("path", d.path.as_ref().map(|v| v.span())),
    ];
    ctx.only_keys(&obj.label, obj.kind, &present, specific)
}

/// `emission_nits` times the unit-luminance `emission_color` (RGB nits); zero without it.
fn object_emission(ctx: &Ctx, d: &ObjectDesc) -> Result<Vec3> {
    match &d.emission_nits {
        Some(v) => ctx.scaled_color(
            ctx.light_color(d.emission_color.as_ref(), "emission_color")?,
            v,
            "emission_nits",
        ),
        None => {
            if let Some(c) = &d.emission_color {
                return Err(ctx.err(c.span(), "key `emission_color` needs `emission_nits`"));
            }
            Ok(Vec3::ZERO)
        }
    }
}

/// The local mesh of a primitive object (quad, plane, box, sphere, disk, cylinder).
fn primitive(ctx: &Ctx, obj: &ObjectRef) -> Result<TriMesh> {
    let (d, kind, label) = (obj.d, obj.kind, &obj.label);
    let need_f = |v: &Option<Sp<f32>>, key: &str, what: &str| -> Result<f32> {
        match v {
            Some(v) => ctx.positive(v, key),
            None => Err(ctx.err(
                d.kind.span(),
                format!("{label}: type \"{kind}\" needs key `{key}` ({what})"),
            )),
        }
    };
    let segments = |default: u32| {
        d.segments
            .as_ref()
            .map_or(Ok(default as i64), |v| ctx.int_in(v, "segments", 3, 4096))
            .map(|s| s as u32)
    };
    let size_of = |n: usize| -> Result<Vec<f32>> {
        let Some(v) = &d.size else {
            return Err(ctx.err(
                d.kind.span(),
                format!("{label}: type \"{kind}\" needs key `size` ({n} numbers, metres)"),
            ));
        };
        let s = v.get_ref();
        if s.len() != n || s.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(ctx.err(
                v.span(),
                format!("key `size`: expected {n} positive numbers (metres) for type \"{kind}\""),
            ));
        }
        Ok(s.clone())
    };
    Ok(match kind {
        "quad" => {
            let s = size_of(2)?;
            TriMesh::quad(crate::math::vec2(s[0], s[1]))
        }
        "plane" => {
            let s = size_of(2)?;
            TriMesh::plane(crate::math::vec2(s[0], s[1]))
        }
        "box" => {
            let s = size_of(3)?;
            TriMesh::cuboid(Vec3::new(s[0], s[1], s[2]))
        }
        "sphere" => {
            let r = need_f(&d.radius, "radius", "metres")?;
            let rings = d
                .rings
                .as_ref()
                .map_or(Ok(DEFAULT_RINGS as i64), |v| ctx.int_in(v, "rings", 2, 4096))? as u32;
            let segs = segments(DEFAULT_SEGMENTS)?;
            limits::check_sphere(ctx, d, segs, rings)?;
            TriMesh::sphere(r, segs, rings)
        }
        "disk" => {
            let r = need_f(&d.radius, "radius", "metres")?;
            TriMesh::disk(r, segments(DEFAULT_SEGMENTS)?)
        }
        _ => {
            let r = need_f(&d.radius, "radius", "metres")?;
            let h = need_f(&d.height, "height", "metres")?;
            let capped = d.capped.as_ref().is_none_or(|c| *c.get_ref());
            TriMesh::cylinder(r, h, segments(DEFAULT_SEGMENTS)?, capped)
        }
    })
}
