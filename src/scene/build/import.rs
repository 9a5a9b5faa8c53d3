//! Objects made of mesh files: the shapes of an OBJ ([`crate::scene::obj`]) or glTF
//! ([`crate::scene::gltf`]) file, each with the object's material or, without one, the file's
//! own material converted to a camsim material.

use super::Builder;
use crate::error::Result;
use crate::math::{Vec2, Vec3};
use crate::scene::SurfaceMaterial;
use crate::scene::desc::Sp;
use crate::scene::mesh::TriMesh;
use crate::scene::texture::{ImageTexture, Texture, srgb_to_linear};
use std::path::Path;

impl Builder<'_> {
    /// The shapes of the OBJ file `path` (named by the value `p`) into `parts`.
    pub(super) fn obj_parts(
        &mut self,
        path: &Path,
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

    /// The shapes of the glTF file `path` (named by the value `p`) into `parts`.
    pub(super) fn gltf_parts(
        &mut self,
        path: &Path,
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
                    self.add_material(gltf_material(g))
                }
            };
            parts.push((s.mesh, mat));
        }
        Ok(())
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
