//! Scene materials: textures bound to the parameters of a BSDF. At a hit point the
//! textures are looked up and the result is a plain [`Bsdf`].

use crate::material::Bsdf;
use crate::math::{Vec2, Vec3};
use crate::scene::texture::Texture;

/// A material as the scene file describes it.
#[derive(Clone, Debug, PartialEq)]
pub enum SurfaceMaterial {
    /// Ideal diffuse reflector with reflectance `albedo`.
    Lambertian {
        /// Reflectance in [0, 1] per RGB channel (linear), possibly textured.
        albedo: Texture,
    },
    /// Perfect mirror with reflectance `color`.
    Mirror {
        /// Reflectance per RGB channel (linear).
        color: Vec3,
    },
    /// GGX rough conductor (ideal-conductor Fresnel tinted by `color`), roughness alpha `alpha`.
    Conductor {
        /// Tint of the Fresnel reflectance per RGB channel (linear).
        color: Vec3,
        /// GGX roughness alpha (squared perceptual roughness).
        alpha: f32,
    },
    /// Diffuse base under a GGX dielectric coat of index `ior`, roughness alpha `alpha`.
    Plastic {
        /// Reflectance of the diffuse base per RGB channel (linear), possibly textured.
        diffuse: Texture,
        /// Index of refraction of the coat.
        ior: f32,
        /// GGX roughness alpha of the coat.
        alpha: f32,
    },
}

impl SurfaceMaterial {
    /// The BSDF at texture coordinates `uv`.
    #[inline]
    pub fn bsdf(&self, uv: Vec2) -> Bsdf {
        match self {
            SurfaceMaterial::Lambertian { albedo } => Bsdf::Lambertian {
                albedo: albedo.eval(uv),
            },
            SurfaceMaterial::Mirror { color } => Bsdf::Mirror { reflectance: *color },
            SurfaceMaterial::Conductor { color, alpha } => {
                if *alpha == 0.0 {
                    Bsdf::Mirror { reflectance: *color }
                } else {
                    Bsdf::Conductor {
                        color: *color,
                        alpha: *alpha,
                    }
                }
            }
            SurfaceMaterial::Plastic { diffuse, ior, alpha } => Bsdf::plastic(diffuse.eval(uv), *ior, alpha.max(1e-3)),
        }
    }

    /// A black diffuse material, used for the quads of area lights.
    pub fn black() -> Self {
        SurfaceMaterial::Lambertian {
            albedo: Texture::Constant(Vec3::ZERO),
        }
    }
}
