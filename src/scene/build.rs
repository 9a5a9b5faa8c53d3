//! Builds the world-space geometry, instances and lights of a scene from its `[[object]]`
//! and `[[light]]` tables, validating every key against the type it belongs to.

use crate::camera::Camera;
use crate::error::Result;
use crate::light::{EmissiveTriangle, Light};
use crate::math::{Transform, Vec3, rotation_from_euler_deg};
use crate::motion::Keyframes;
use crate::scene::desc::{KeyDesc, LightDesc, ObjectDesc, Sp};
use crate::scene::limits;
use crate::scene::mesh::TriMesh;
use crate::scene::texture::{ImageTexture, Texture};
use crate::scene::validate::{Ctx, quoted};
use crate::scene::{Geometry, Instance, RenderSettings, Scene, SurfaceMaterial, Triangle};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::PathBuf;

/// Tessellation defaults: segments around, rings pole to pole.
const DEFAULT_SEGMENTS: u32 = 96;
const DEFAULT_RINGS: u32 = 48;

/// Accumulates the loaded objects and lights.
pub struct Builder<'a> {
    ctx: &'a Ctx<'a>,
    materials: Vec<SurfaceMaterial>,
    material_names: BTreeMap<String, u32>,
    /// World-space triangles so far.
    pub geometry: Geometry,
    instances: Vec<Instance>,
    classes: Vec<String>,
    /// Non-geometric lights so far.
    pub lights: Vec<Light>,
    emitters: Vec<EmissiveTriangle>,
    warnings: Vec<String>,
}

impl<'a> Builder<'a> {
    /// Starts with the named materials of the file.
    pub fn new(ctx: &'a Ctx<'a>, materials: Vec<SurfaceMaterial>, material_names: BTreeMap<String, u32>) -> Self {
        Self {
            ctx,
            materials,
            material_names,
            geometry: Geometry::default(),
            instances: Vec::new(),
            classes: Vec::new(),
            lights: Vec::new(),
            emitters: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// The finished scene.
    pub fn finish(
        self,
        source: PathBuf,
        camera: Camera,
        sensor: crate::sensor::SensorConfig,
        render: RenderSettings,
    ) -> Scene {
        Scene {
            source,
            camera,
            sensor,
            render,
            geometry: self.geometry,
            instances: self.instances,
            classes: self.classes,
            materials: self.materials,
            lights: self.lights,
            emitters: self.emitters,
            warnings: self.warnings,
        }
    }

    fn class_id(&mut self, class: &str) -> u32 {
        match self.classes.iter().position(|c| c == class) {
            Some(i) => i as u32 + 1,
            None => {
                self.classes.push(class.to_string());
                self.classes.len() as u32
            }
        }
    }

    fn material_ref(&self, m: &Sp<String>) -> Result<u32> {
        self.material_names.get(m.get_ref()).copied().ok_or_else(|| {
            let known: Vec<&str> = self.material_names.keys().map(String::as_str).collect();
            let hint = if known.is_empty() {
                "no [materials.NAME] tables are defined".to_string()
            } else {
                format!("defined: {}", quoted(&known))
            };
            self.ctx.err(
                m.span(),
                format!("key `material`: unknown material \"{}\" ({hint})", m.get_ref()),
            )
        })
    }

    fn transform(
        &self,
        translate: &Option<Sp<Vec<f32>>>,
        rotate: &Option<Sp<Vec<f32>>>,
        scale: &Option<Sp<toml::Value>>,
    ) -> Result<Transform> {
        let (t, r, s) = self.trs(translate, rotate, scale)?;
        Ok(Transform::from_trs(t, r, s))
    }

    /// Keyframes from `keyframes = [{ time_s, translate, rotate_deg, scale }, ...]`.
    fn keyframes(&self, keys: &Sp<Vec<Sp<KeyDesc>>>) -> Result<Keyframes> {
        let ctx = self.ctx;
        ctx.keyframes(keys, |k| {
            let kd = k.get_ref();
            for (v, key) in [(&kd.position, "position"), (&kd.look_at, "look_at"), (&kd.up, "up")] {
                if let Some(v) = v {
                    return Err(ctx.err(
                        v.span(),
                        format!("key `{key}` belongs to camera keyframes; objects take translate, rotate_deg, scale"),
                    ));
                }
            }
            self.trs(&kd.translate, &kd.rotate_deg, &kd.scale)
        })
    }

    fn trs(
        &self,
        translate: &Option<Sp<Vec<f32>>>,
        rotate: &Option<Sp<Vec<f32>>>,
        scale: &Option<Sp<toml::Value>>,
    ) -> Result<(Vec3, crate::math::Quat, Vec3)> {
        let ctx = self.ctx;
        let t = translate
            .as_ref()
            .map_or(Ok(Vec3::ZERO), |v| ctx.vec3(v, "translate"))?;
        let r = rotate.as_ref().map_or(Ok(Vec3::ZERO), |v| ctx.vec3(v, "rotate_deg"))?;
        let s = match scale {
            None => Vec3::ONE,
            Some(v) => {
                let bad = || {
                    ctx.err(
                        v.span(),
                        "key `scale`: expected a non-zero finite number or an array of three",
                    )
                };
                let num = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
                let s = match v.get_ref() {
                    toml::Value::Array(a) if a.len() == 3 => {
                        let c: Option<Vec<f64>> = a.iter().map(num).collect();
                        let c = c.ok_or_else(bad)?;
                        Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)
                    }
                    x => Vec3::splat(num(x).ok_or_else(bad)? as f32),
                };
                if !s.is_finite() || s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
                    return Err(bad());
                }
                s
            }
        };
        Ok((t, rotation_from_euler_deg(r), s))
    }

    /// Adds one `[[object]]` (index `i` in the file).
    pub fn object(&mut self, i: usize, o: &Sp<ObjectDesc>) -> Result<()> {
        let ctx = self.ctx;
        let d = o.get_ref();
        let kinds = ["quad", "plane", "box", "sphere", "disk", "cylinder", "obj", "gltf"];
        let kind = ctx.choice(&d.kind, "type", &kinds)?;
        let name = d
            .name
            .as_ref()
            .map_or_else(|| format!("object_{}", i + 1), |n| n.get_ref().clone());
        let label = format!("[[object]] \"{name}\"");
        let specific: &[&str] = match kind {
            "quad" | "plane" | "box" => &["size"],
            "sphere" => &["radius", "segments", "rings"],
            "disk" => &["radius", "segments"],
            "cylinder" => &["radius", "height", "capped", "segments"],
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
        ctx.only_keys(&label, kind, &present, specific)?;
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
        let material = match &d.material {
            Some(m) => Some(self.material_ref(m)?),
            None if matches!(kind, "obj" | "gltf") => None,
            None => {
                return Err(ctx.err(
                    d.kind.span(),
                    format!("{label}: missing key `material` (the name of a [materials.NAME] table)"),
                ));
            }
        };
        let motion = match &d.keyframes {
            Some(k) => {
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
                Some(self.keyframes(k)?)
            }
            None => None,
        };
        // A moving object keeps its mesh in object space.
        let transform = match motion {
            Some(_) => Transform::new(crate::math::Mat4::IDENTITY),
            None => self.transform(&d.translate, &d.rotate_deg, &d.scale)?,
        };
        let emission = match &d.emission_nits {
            Some(v) => ctx.scaled_color(
                ctx.light_color(d.emission_color.as_ref(), "emission_color")?,
                v,
                "emission_nits",
            )?,
            None => {
                if let Some(c) = &d.emission_color {
                    return Err(ctx.err(c.span(), "key `emission_color` needs `emission_nits`"));
                }
                Vec3::ZERO
            }
        };

        // Local meshes, each with its material.
        let mut parts: Vec<(TriMesh, u32)> = Vec::new();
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
        match kind {
            "quad" => {
                let s = size_of(2)?;
                parts.push((TriMesh::quad(crate::math::vec2(s[0], s[1])), material.unwrap_or(0)));
            }
            "plane" => {
                let s = size_of(2)?;
                parts.push((TriMesh::plane(crate::math::vec2(s[0], s[1])), material.unwrap_or(0)));
            }
            "box" => {
                let s = size_of(3)?;
                parts.push((TriMesh::cuboid(Vec3::new(s[0], s[1], s[2])), material.unwrap_or(0)));
            }
            "sphere" => {
                let r = need_f(&d.radius, "radius", "metres")?;
                let rings = d
                    .rings
                    .as_ref()
                    .map_or(Ok(DEFAULT_RINGS as i64), |v| ctx.int_in(v, "rings", 2, 4096))?
                    as u32;
                let segs = segments(DEFAULT_SEGMENTS)?;
                limits::check_sphere(ctx, d, segs, rings)?;
                parts.push((TriMesh::sphere(r, segs, rings), material.unwrap_or(0)));
            }
            "disk" => {
                let r = need_f(&d.radius, "radius", "metres")?;
                parts.push((TriMesh::disk(r, segments(DEFAULT_SEGMENTS)?), material.unwrap_or(0)));
            }
            "cylinder" => {
                let r = need_f(&d.radius, "radius", "metres")?;
                let h = need_f(&d.height, "height", "metres")?;
                let capped = d.capped.as_ref().is_none_or(|c| *c.get_ref());
                parts.push((
                    TriMesh::cylinder(r, h, segments(DEFAULT_SEGMENTS)?, capped),
                    material.unwrap_or(0),
                ));
            }
            _ => {
                let Some(p) = &d.path else {
                    return Err(ctx.err(
                        d.kind.span(),
                        format!("{label}: type \"{kind}\" needs key `path` (a mesh file relative to the scene file)"),
                    ));
                };
                let path = ctx.existing_path(p, "path")?;
                if kind == "obj" {
                    self.obj_parts(&path, p, material, &mut parts)?;
                } else {
                    self.gltf_parts(&path, p, material, &mut parts)?;
                }
            }
        }

        let class = d.class.as_ref().map_or("object", |c| c.get_ref().as_str()).to_string();
        let instance = self.instances.len() as u32;
        let first = self.geometry.triangles.len() as u32;
        let mut dropped = 0;
        let flip = d.flip_normals.as_ref().is_some_and(|f| *f.get_ref());
        let mut placed = Vec::with_capacity(parts.len());
        for (mesh, mat) in parts {
            let mut world = mesh.transformed(&transform);
            if flip {
                world.flip();
            }
            dropped += world.drop_degenerate();
            placed.push((world, mat));
        }
        limits::check_object(ctx, d, &label, &placed, motion.as_ref(), self.geometry.triangles.len())?;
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

    fn obj_parts(
        &mut self,
        path: &std::path::Path,
        p: &Sp<String>,
        material: Option<u32>,
        parts: &mut Vec<(TriMesh, u32)>,
    ) -> Result<()> {
        let shapes =
            crate::scene::obj::load_obj(path).map_err(|e| self.ctx.err(p.span(), format!("key `path`: {e}")))?;
        for s in shapes {
            let mat = match (material, &s.material) {
                (Some(m), _) => m,
                (None, Some(om)) => {
                    let albedo = match &om.diffuse_texture {
                        Some(tex) => image_texture(tex).map_err(|e| {
                            self.ctx
                                .err(p.span(), format!("key `path`: material \"{}\": {e}", om.name))
                        })?,
                        None => Texture::Constant(om.diffuse.clamp(Vec3::ZERO, Vec3::ONE)),
                    };
                    if om.emission.is_some_and(|e| e.max_element() > 0.0) {
                        self.warnings.push(format!(
                            "{}: MTL emission (Ke) of \"{}\" ignored; use `emission_nits` on the object",
                            path.display(),
                            om.name
                        ));
                    }
                    self.add_material(SurfaceMaterial::Lambertian { albedo })
                }
                (None, None) => self.add_material(SurfaceMaterial::Lambertian {
                    albedo: Texture::Constant(Vec3::splat(0.5)),
                }),
            };
            parts.push((s.mesh, mat));
        }
        Ok(())
    }

    fn gltf_parts(
        &mut self,
        path: &std::path::Path,
        p: &Sp<String>,
        material: Option<u32>,
        parts: &mut Vec<(TriMesh, u32)>,
    ) -> Result<()> {
        let (shapes, warnings) =
            crate::scene::gltf::load_gltf(path).map_err(|e| self.ctx.err(p.span(), format!("key `path`: {e}")))?;
        self.warnings
            .extend(warnings.into_iter().map(|w| format!("{}: {w}", path.display())));
        for s in shapes {
            let mat = match material {
                Some(m) => m,
                None => {
                    let g = &s.material;
                    if g.emissive.max_element() > 0.0 {
                        self.warnings.push(format!(
                            "{}: emissiveFactor of material \"{}\" ignored (glTF emission has no photometric unit); set `emission_nits` on the object",
                            path.display(),
                            g.name
                        ));
                    }
                    let base = match &g.base_color_texture {
                        Some(img) => {
                            let texels = img
                                .pixels
                                .iter()
                                .map(|p| {
                                    let t = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 255.0;
                                    Vec3::new(srgb(t.x), srgb(t.y), srgb(t.z)) * g.base_color
                                })
                                .collect();
                            Texture::Image(ImageTexture {
                                width: img.width,
                                height: img.height,
                                texels,
                                uv_scale: crate::math::Vec2::ONE,
                            })
                        }
                        None => Texture::Constant(g.base_color.clamp(Vec3::ZERO, Vec3::ONE)),
                    };
                    // glTF roughness is perceptual: GGX alpha = roughness^2 (glTF 2.0 spec, appendix B).
                    let alpha = (g.roughness * g.roughness).clamp(0.0, 1.0);
                    let m = if g.metallic >= 0.5 {
                        let color = match &base {
                            Texture::Constant(c) => *c,
                            _ => g.base_color.clamp(Vec3::ZERO, Vec3::ONE),
                        };
                        SurfaceMaterial::Conductor { color, alpha }
                    } else {
                        SurfaceMaterial::Plastic {
                            diffuse: base,
                            ior: 1.5,
                            alpha: alpha.max(1e-3),
                        }
                    };
                    self.add_material(m)
                }
            };
            parts.push((s.mesh, mat));
        }
        Ok(())
    }

    fn add_material(&mut self, m: SurfaceMaterial) -> u32 {
        if let Some(i) = self.materials.iter().position(|x| *x == m) {
            return i as u32;
        }
        self.materials.push(m);
        self.materials.len() as u32 - 1
    }

    /// Appends a world-space mesh; `emission` (RGB nits) > 0 makes its triangles emitters.
    fn push_mesh(&mut self, mesh: &TriMesh, material: u32, instance: u32, emission: Vec3, two_sided: bool) {
        let g = &mut self.geometry;
        let base = g.positions.len() as u32;
        let smooth = !mesh.normals.is_empty();
        for (k, p) in mesh.positions.iter().enumerate() {
            g.positions.push(*p);
            g.normals.push(if smooth { mesh.normals[k] } else { Vec3::ZERO });
            g.uvs.push(mesh.uvs.get(k).copied().unwrap_or_default());
        }
        for tri in &mesh.indices {
            let vertices = tri.map(|v| v + base);
            let index = g.triangles.len() as u32;
            let mut emitter = u32::MAX;
            if emission.max_element() > 0.0 {
                let [p0, p1, p2] = vertices.map(|v| g.positions[v as usize]);
                let (e1, e2) = (p1 - p0, p2 - p0);
                let n = e1.cross(e2);
                emitter = self.emitters.len() as u32;
                self.emitters.push(EmissiveTriangle {
                    triangle: index,
                    p0,
                    e1,
                    e2,
                    normal: n.normalize(),
                    area: 0.5 * n.length(),
                    radiance: emission,
                    two_sided,
                });
            }
            g.triangles.push(Triangle {
                vertices,
                instance,
                material,
                emitter,
                smooth,
                moving: false,
            });
        }
    }

    /// Adds one `[[light]]` (index `i` in the file).
    pub fn light(&mut self, i: usize, l: &Sp<LightDesc>) -> Result<()> {
        let ctx = self.ctx;
        let d = l.get_ref();
        let kind = ctx.choice(&d.kind, "type", &["point", "spot", "sun", "area", "environment"])?;
        let name = d
            .name
            .as_ref()
            .map_or_else(|| format!("light_{}", i + 1), |n| n.get_ref().clone());
        let label = format!("[[light]] \"{name}\"");
        let specific: &[&str] = match kind {
            "point" => &["position", "intensity_cd"],
            "spot" => &[
                "position",
                "look_at",
                "intensity_cd",
                "inner_angle_deg",
                "outer_angle_deg",
            ],
            "sun" => &["direction", "illuminance_lux"],
            "area" => &["size", "translate", "rotate_deg", "luminance_nits", "two_sided"],
            _ => &["luminance_nits"],
        };
        let present = [
            ("position", d.position.as_ref().map(|v| v.span())),
            ("look_at", d.look_at.as_ref().map(|v| v.span())),
            ("intensity_cd", d.intensity_cd.as_ref().map(|v| v.span())),
            ("inner_angle_deg", d.inner_angle_deg.as_ref().map(|v| v.span())),
            ("outer_angle_deg", d.outer_angle_deg.as_ref().map(|v| v.span())),
            ("direction", d.direction.as_ref().map(|v| v.span())),
            ("illuminance_lux", d.illuminance_lux.as_ref().map(|v| v.span())),
            ("luminance_nits", d.luminance_nits.as_ref().map(|v| v.span())),
            ("size", d.size.as_ref().map(|v| v.span())),
            ("translate", d.translate.as_ref().map(|v| v.span())),
            ("rotate_deg", d.rotate_deg.as_ref().map(|v| v.span())),
            ("two_sided", d.two_sided.as_ref().map(|v| v.span())),
        ];
        ctx.only_keys(&label, kind, &present, specific)?;
        let missing = |key: &str, what: &str| {
            ctx.err(
                d.kind.span(),
                format!("{label}: type \"{kind}\" needs key `{key}` ({what})"),
            )
        };
        let color = ctx.light_color(d.color.as_ref(), "color")?;
        let v3 = |v: &Option<Sp<Vec<f32>>>, key: &str, what: &str| {
            v.as_ref()
                .ok_or_else(|| missing(key, what))
                .and_then(|v| ctx.vec3(v, key))
        };
        // The photometric quantity times the unit-luminance colour; it must stay finite.
        let amount = |v: &Option<Sp<f32>>, key: &str, what: &str| -> Result<Vec3> {
            let v = v.as_ref().ok_or_else(|| missing(key, what))?;
            ctx.scaled_color(color, v, key)
        };
        match kind {
            "point" => {
                let position = v3(&d.position, "position", "metres")?;
                let intensity = amount(&d.intensity_cd, "intensity_cd", "candela")?;
                self.lights.push(Light::Point { position, intensity });
            }
            "spot" => {
                let position = v3(&d.position, "position", "metres")?;
                let target = v3(&d.look_at, "look_at", "the point the spot is aimed at, metres")?;
                let Some(axis) = (target - position).try_normalize() else {
                    return Err(ctx.err(
                        d.look_at.as_ref().expect("checked").span(),
                        "key `look_at`: must differ from `position`",
                    ));
                };
                let intensity = amount(&d.intensity_cd, "intensity_cd", "candela on the axis")?;
                let outer_v = d
                    .outer_angle_deg
                    .as_ref()
                    .ok_or_else(|| missing("outer_angle_deg", "degrees from the axis"))?;
                let outer = ctx.in_range(outer_v, "outer_angle_deg", 0.01, 90.0)?;
                let inner = match &d.inner_angle_deg {
                    Some(v) => ctx.in_range(v, "inner_angle_deg", 0.0, outer)?,
                    None => 0.75 * outer,
                };
                self.lights.push(Light::Spot {
                    position,
                    axis,
                    intensity,
                    cos_inner: inner.to_radians().cos(),
                    cos_outer: outer.to_radians().cos(),
                });
            }
            "sun" => {
                let dir_v = d
                    .direction
                    .as_ref()
                    .ok_or_else(|| missing("direction", "the direction sunlight travels"))?;
                let Some(direction) = ctx.vec3(dir_v, "direction")?.try_normalize() else {
                    return Err(ctx.err(dir_v.span(), "key `direction`: expected a non-zero vector"));
                };
                let irradiance = amount(&d.illuminance_lux, "illuminance_lux", "lux")?;
                self.lights.push(Light::Sun { direction, irradiance });
            }
            "environment" => {
                let radiance = amount(&d.luminance_nits, "luminance_nits", "cd/m^2")?;
                if self.lights.iter().any(|l| matches!(l, Light::Environment { .. })) {
                    return Err(ctx.err(d.kind.span(), format!("{label}: only one environment light is allowed")));
                }
                self.lights.push(Light::Environment { radiance });
            }
            _ => {
                let size_v = d.size.as_ref().ok_or_else(|| missing("size", "[w, h] in metres"))?;
                let size = ctx.size2(size_v, "size")?;
                let radiance = amount(&d.luminance_nits, "luminance_nits", "cd/m^2")?;
                let transform = self.transform(&d.translate, &d.rotate_deg, &None)?;
                let two_sided = d.two_sided.as_ref().is_some_and(|t| *t.get_ref());
                let material = self.add_material(SurfaceMaterial::black());
                let instance = self.instances.len() as u32;
                let first = self.geometry.triangles.len() as u32;
                let mesh = TriMesh::quad(size).transformed(&transform);
                limits::check_light(ctx, size_v.span(), &label, &mesh, self.geometry.triangles.len())?;
                self.push_mesh(&mesh, material, instance, radiance, two_sided);
                let class_id = self.class_id("light");
                let last = self.geometry.triangles.len() as u32;
                self.instances.push(Instance {
                    name,
                    class: "light".into(),
                    instance_id: instance + 1,
                    class_id,
                    triangles: first..last,
                    motion: None,
                    keypoints: Vec::new(),
                });
            }
        }
        Ok(())
    }
}

fn srgb(v: f32) -> f32 {
    crate::scene::texture::srgb_to_linear(v)
}

/// Loads an image file as an sRGB-encoded texture.
fn image_texture(path: &std::path::Path) -> std::result::Result<Texture, String> {
    ImageTexture::load(path, true, crate::math::Vec2::ONE).map(Texture::Image)
}
