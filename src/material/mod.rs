//! Reflection models (BSDFs) for the path tracer.
//!
//! A [`Bsdf`] is a small `Copy` value with its parameters already resolved at the hit point
//! (textures looked up). Every method works in the **local shading frame**: unit vectors with
//! the shading normal along +z (see [`crate::math::Frame`]). `wo` points from the surface
//! towards the viewer / previous path vertex, `wi` towards the light / next vertex. The
//! integrator flips the frame so that `wo.z >= 0` (surfaces are two-sided for reflection);
//! none of these BSDFs transmit, so any pair with `wo.z <= 0` or `wi.z <= 0` evaluates to
//! zero with pdf zero.
//!
//! Colours are linear Rec.709 RGB reflectances in `[0, 1]`. Values returned by
//! [`Bsdf::eval`] and [`Bsdf::pdf`] are per steradian; [`BsdfSample::weight`] is
//! dimensionless.
//!
//! The models follow Mitsuba 3 (`diffuse`, a colour-only mirror, `roughconductor`,
//! `roughplastic`), so that renders can be cross-checked against it:
//!
//! * [`lambertian`]: ideal diffuse, cosine-hemisphere sampling.
//! * [`mirror`]: perfect specular reflection (delta lobe).
//! * [`ggx`]: the GGX microfacet distribution (Walter et al. 2007; Heitz 2014, 2018).
//! * [`conductor`]: rough conductor, GGX with separable Smith `G1 G1` and `F = 1`.
//! * [`plastic`]: rough plastic (diffuse base under a GGX dielectric coat).
//! * [`fresnel`]: dielectric Fresnel reflectance and its diffuse average.

#![warn(missing_docs)]

pub mod conductor;
pub mod fresnel;
pub mod ggx;
pub mod lambertian;
pub mod mirror;
pub mod plastic;

pub use ggx::Ggx;

use crate::math::{Vec2, Vec3};

/// A BSDF with its parameters already resolved at the hit point (textures looked up).
/// Colours are linear Rec.709 RGB reflectances in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bsdf {
    /// Ideal diffuse: `f = albedo / pi`.
    Lambertian {
        /// Hemispherical reflectance (RGB, `[0, 1]`).
        albedo: Vec3,
    },
    /// Perfect specular mirror, reflectance = `reflectance` at every angle (no Fresnel); a
    /// delta lobe.
    Mirror {
        /// Reflected fraction (RGB, `[0, 1]`).
        reflectance: Vec3,
    },
    /// Rough conductor, identical to Mitsuba 3's `roughconductor` with `material = "none"`,
    /// `specular_reflectance = color`, `distribution = "ggx"`, `sample_visible = true`:
    /// GGX (Trowbridge-Reitz) microfacets with the **separable** Smith shadowing-masking
    /// `G1(wo) G1(wi)` and an ideal conductor's Fresnel factor (`F = 1`) tinted by `color`.
    /// Only single scattering is modelled, so rough conductors lose some energy.
    Conductor {
        /// Specular tint (RGB, `[0, 1]`).
        color: Vec3,
        /// GGX roughness, exactly Mitsuba's `alpha` (not squared), isotropic; clamped to
        /// `>= 1e-4` ([`ggx::MIN_ALPHA`]) internally. Use [`Bsdf::Mirror`] for `alpha == 0`.
        alpha: f32,
    },
    /// Rough plastic, Mitsuba 3's `roughplastic` (`nonlinear = false`, GGX, exterior index
    /// 1): a Lambertian base `diffuse` under a GGX dielectric coat whose index and roughness,
    /// and Mitsuba's per-material tables of its transmittance and internal reflectance, are in
    /// `coat`. Build with [`Bsdf::plastic`]; see [`plastic`] for the formulas.
    Plastic {
        /// Base (diffuse) reflectance (RGB, `[0, 1]`).
        diffuse: Vec3,
        /// The coat: index of refraction relative to the exterior, GGX roughness (Mitsuba's
        /// `alpha`, clamped to `>= 1e-4`) and its precomputed tables, shared per material.
        coat: &'static plastic::PlasticCoat,
    },
}

/// One sampled direction, from [`Bsdf::sample`].
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// Sampled direction towards the light, unit length, local shading frame.
    pub wi: Vec3,
    /// `f(wo, wi) |cos(theta_i)| / pdf` (dimensionless throughput factor); for a delta lobe
    /// the lobe's reflectance.
    pub weight: Vec3,
    /// Solid-angle density (1/sr) with which `wi` was sampled, equal to
    /// [`Bsdf::pdf`]`(wo, wi)`; 0.0 for a delta lobe (then `is_delta` is true).
    pub pdf: f32,
    /// Whether `wi` comes from a Dirac delta lobe (no density; skip MIS / NEE).
    pub is_delta: bool,
}

impl Bsdf {
    /// A [`Bsdf::Plastic`] with base colour `diffuse`, coat index `ior` (`> 0`, `!= 1`) and
    /// coat roughness `alpha`; the coat's tables come from [`plastic::PlasticCoat::get`]
    /// (computed on first use of the pair, then a per-thread cache look-up).
    #[inline]
    pub fn plastic(diffuse: Vec3, ior: f32, alpha: f32) -> Bsdf {
        Bsdf::Plastic {
            diffuse,
            coat: plastic::PlasticCoat::get(alpha, ior),
        }
    }

    /// `f(wo, wi) * cos(theta_i)`: the cosine-weighted BSDF value (1/sr, per RGB channel).
    /// Zero for delta BSDFs and whenever `wi` or `wo` is not strictly above the surface.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.eval_pdf(wo, wi).0
    }

    /// Solid-angle pdf (1/sr) with which [`Bsdf::sample`] would produce `wi` given `wo`
    /// (0 for delta BSDFs and for directions not strictly above the surface). Over the upper
    /// hemisphere it integrates to at most 1; the remainder is the probability that `sample`
    /// returns `None` (microfacet reflections that would go below the surface).
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.eval_pdf(wo, wi).1
    }

    /// [`Bsdf::eval`] and [`Bsdf::pdf`] together, sharing the half-vector and microfacet
    /// terms (for next-event estimation with MIS, which needs both).
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        match *self {
            Bsdf::Lambertian { albedo } => lambertian::eval_pdf(albedo, wo, wi),
            Bsdf::Mirror { .. } => (Vec3::ZERO, 0.0),
            Bsdf::Conductor { color, alpha } => conductor::eval_pdf(color, Ggx::new(alpha), wo, wi),
            Bsdf::Plastic { diffuse, coat } => plastic::eval_pdf(diffuse, coat, wo, wi),
        }
    }

    /// Importance-samples `wi` for the given `wo` (local frame, `wo.z > 0`). `u_lobe` in
    /// `[0, 1)` chooses a lobe (plastic only), `u` in `[0, 1)^2` the direction. Returns `None`
    /// when the sample is invalid: `wo` not above the surface, a microfacet reflection below
    /// the surface, or zero pdf. Allocation-free.
    #[inline(always)]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        match *self {
            Bsdf::Lambertian { albedo } => lambertian::sample(albedo, wo, u),
            Bsdf::Mirror { reflectance } => mirror::sample(reflectance, wo),
            Bsdf::Conductor { color, alpha } => conductor::sample(color, Ggx::new(alpha), wo, u),
            Bsdf::Plastic { diffuse, coat } => plastic::sample(diffuse, coat, wo, u_lobe, u),
        }
    }

    /// True for purely specular BSDFs ([`Bsdf::Mirror`]), for which NEE is skipped.
    #[inline]
    pub fn is_delta(&self) -> bool {
        matches!(self, Bsdf::Mirror { .. })
    }

    /// Hemispherical-directional reflectance hint (the albedo written to ground truth):
    /// the Lambertian albedo, the Mirror / Conductor colour, the Plastic's diffuse colour.
    #[inline]
    pub fn albedo(&self) -> Vec3 {
        match *self {
            Bsdf::Lambertian { albedo } => albedo,
            Bsdf::Mirror { reflectance } => reflectance,
            Bsdf::Conductor { color, .. } => color,
            Bsdf::Plastic { diffuse, .. } => diffuse,
        }
    }
}
