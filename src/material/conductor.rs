//! Rough conductor: Cook-Torrance microfacet reflection with the GGX distribution (Walter et
//! al. 2007), separable Smith shadowing-masking and an ideal conductor's Fresnel factor (F = 1)
//! tinted by a colour, i.e. Mitsuba 3's `roughconductor` with `material = "none"`,
//! `specular_reflectance = color`, `sample_visible = true`.
//!
//! `f(wo, wi) cos(theta_i) = color D(h) G1(wo, h) G1(wi, h) / (4 wo.z)` with
//! `h = normalize(wo + wi)`; sampling draws `h` from the visible normals (Heitz 2018) and
//! reflects `wo` about it. Local shading frame (+z = normal); `wo` towards the viewer, `wi`
//! towards the light.

use super::BsdfSample;
use super::ggx::{Ggx, reflect};
use crate::math::{Vec2, Vec3};

/// Cosine-weighted value (1/sr), solid-angle pdf of [`sample`], and `G1(wi, h)` (the sample
/// weight per unit colour), all zero unless both directions are strictly above the surface.
#[inline(always)]
fn eval_pdf_g1(color: Vec3, ggx: Ggx, wo: Vec3, wi: Vec3) -> (Vec3, f32, f32) {
    let above = wo.z > 0.0 && wi.z > 0.0;
    if !above {
        return (Vec3::ZERO, 0.0, 0.0);
    }
    let h = (wo + wi).normalize();
    let d = ggx.d(h);
    let g1_o = ggx.g1(wo, h);
    let g1_i = ggx.g1(wi, h);
    let pdf = d * g1_o / (4.0 * wo.z);
    (color * (pdf * g1_i), pdf, g1_i)
}

/// `(f cos(theta_i), pdf)` for the pair of directions.
#[inline]
pub(super) fn eval_pdf(color: Vec3, ggx: Ggx, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
    let (f, pdf, _) = eval_pdf_g1(color, ggx, wo, wi);
    (f, pdf)
}

/// Visible-normal sample. The weight `f cos / pdf` reduces to `color G1(wi, h)`; pdf and
/// weight are recomputed from the final `wi` (through its half vector) so that they agree
/// exactly with [`eval_pdf`].
#[inline]
pub(super) fn sample(color: Vec3, ggx: Ggx, wo: Vec3, u: Vec2) -> Option<BsdfSample> {
    if wo.z <= 0.0 || wo.z.is_nan() {
        return None;
    }
    let m = ggx.sample_visible(wo, u);
    let wi = reflect(wo, m);
    let (_, pdf, g1_i) = eval_pdf_g1(color, ggx, wo, wi);
    if pdf > 0.0 {
        Some(BsdfSample {
            wi,
            weight: color * g1_i,
            pdf,
            is_delta: false,
        })
    } else {
        None
    }
}
