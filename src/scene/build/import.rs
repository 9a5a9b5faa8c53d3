//! Objects made of mesh files: the shapes of an OBJ ([`crate::scene::obj`]) or glTF
//! ([`crate::scene::gltf`]) file, each with the object's material or, without one, the file's
//! own material converted to a camsim material.

use super::Builder;
use crate::error::Result;
use crate::math::{Vec2, Vec3};
use crate::scene::SurfaceMaterial;
use crate::scene::asset_error::AssetError;
use crate::scene::desc::Sp;
use crate::scene::mesh::TriMesh;
use crate::scene::obj::ObjMaterial;
use crate::scene::texture::{ImageTexture, Texture, srgb_to_linear};
use std::path::Path;

impl Builder<'_> {
    /// The shapes of the mesh file `path` (named by the value `p`): an OBJ file when `kind` is
    /// `"obj"`, else glTF. Each shape gets `material` or, without one, the file's own material
    /// (glTF loader warnings first, then one warning per ignored emission, in shape order).
    pub(super) fn file_parts(
        &mut self,
        kind: &str,
        path: &Path,
        p: &Sp<String>,
        material: Option<u32>,
    ) -> Result<Vec<(TriMesh, u32)>> {
        let ctx = self.ctx;
        let unreadable = |e: AssetError| ctx.err(p.span(), format!("key `path`: {e}"));
        let mut parts = Vec::new();
        if kind == "obj" {
            for s in crate::scene::obj::load_obj(path).map_err(unreadable)? {
                let mat = match (material, &s.material) {
                    (Some(m), _) => m,
                    (None, Some(om)) => self.obj_material(path, p, om)?,
                    (None, None) => self.add_material(SurfaceMaterial::Lambertian {
                        albedo: Texture::Constant(Vec3::splat(0.5)),
                    }),
                };
                parts.push((s.mesh, mat));
            }
        } else {
            let (shapes, warnings) = crate::scene::gltf::load_gltf(path).map_err(unreadable)?;
            self.warnings
                .extend(warnings.into_iter().map(|w| format!("{}: {w}", path.display())));
            for s in shapes {
                let mat = match material {
                    Some(m) => m,
                    None => self.gltf_material_id(path, &s.material),
                };
                parts.push((s.mesh, mat));
            }
        }
        Ok(parts)
    }

    /// The OBJ file's (MTL) material `om` as a Lambertian camsim material (its diffuse
    /// texture or colour; an emission is ignored with a warning).
    fn obj_material(&mut self, path: &Path, p: &Sp<String>, om: &ObjMaterial) -> Result<u32> {
        let albedo = match &om.diffuse_texture {
            Some(tex) => ImageTexture::load(tex, true, Vec2::ONE)
                .map(Texture::Image)
                .map_err(|e| {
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
        Ok(self.add_material(SurfaceMaterial::Lambertian { albedo }))
    }

    /// The glTF file's material `g` as a camsim material ([`gltf_material`]; an emission is
    /// ignored with a warning).
    fn gltf_material_id(&mut self, path: &Path, g: &crate::scene::gltf::GltfMaterial) -> u32 {
        if g.emissive.max_element() > 0.0 {
            self.warnings.push(format!(
                "{}: emissiveFactor of material \"{}\" ignored (glTF emission has no photometric unit); set `emission_nits` on the object",
                path.display(),
                g.name
            ));
        }
        self.add_material(gltf_material(g))
    }
}

/// A glTF metallic-roughness material as a camsim one: a conductor when metallic >= 0.5,
/// else plastic (IOR 1.5) over the base colour (texture); GGX alpha = roughness^2 (glTF 2.0
/// specification, appendix B).
fn gltf_material(g: &crate::scene::gltf::GltfMaterial) -> SurfaceMaterial {
    let base = match &g.base_color_texture {
        Some(img) => {
            let texels = img
                .pixels
                .iter()
                .map(|p| {
                    let t = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 255.0;
                    Vec3::new(srgb_to_linear(t.x), srgb_to_linear(t.y), srgb_to_linear(t.z)) * g.base_color
                })
                .collect();
            Texture::Image(ImageTexture {
                width: img.width,
                height: img.height,
                texels,
                uv_scale: Vec2::ONE,
            })
        }
        None => Texture::Constant(g.base_color.clamp(Vec3::ZERO, Vec3::ONE)),
    };
    let alpha = (g.roughness * g.roughness).clamp(0.0, 1.0);
    if g.metallic >= 0.5 {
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
    }
}
