//! Builds the world-space geometry, instances and lights of a scene from its `[[object]]`
//! and `[[light]]` tables, validating every key against the type it belongs to: the
//! accumulating [`Builder`] (here), object poses (`pose.rs`), objects and their primitive
//! meshes (`object.rs`), OBJ and glTF meshes with their own materials (`import.rs`), and
//! lights (`light.rs`).

mod import;
mod light;
mod object;
mod pose;

use crate::camera::Camera;
use crate::error::Result;
use crate::light::{EmissiveTriangle, Light};
use crate::math::Vec3;
use crate::scene::desc::Sp;
use crate::scene::mesh::TriMesh;
use crate::scene::validate::{Ctx, quoted};
use crate::scene::{Geometry, Instance, RenderSettings, Scene, SurfaceMaterial, Triangle};
use std::collections::BTreeMap;
use std::path::PathBuf;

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

    /// The 1-based id of class `class`, added at the end when new.
    fn class_id(&mut self, class: &str) -> u32 {
        match self.classes.iter().position(|c| c == class) {
            Some(i) => i as u32 + 1,
            None => {
                self.classes.push(class.to_string());
                self.classes.len() as u32
            }
        }
    }

    /// The index of the material named by `material = "NAME"`.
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

    /// The index of material `m`, added when no equal material exists yet.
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
}
