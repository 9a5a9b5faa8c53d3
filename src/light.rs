//! Lights in photometric units, and their sampling for next-event estimation.
//!
//! Radiometric convention (see `lib.rs`): linear Rec.709 RGB scaled so that luminance
//! `Y = 0.2126 R + 0.7152 G + 0.0722 B` carries the photometric unit. A point light of
//! `intensity_cd` and colour `c` has RGB intensity `c / Y(c) * intensity_cd`; a sun of
//! `illuminance_lux` gives that illuminance on a surface facing it; area and environment
//! lights have luminance `luminance_nits`.

use crate::math::{Vec2, Vec3, square_to_triangle, square_to_uniform_sphere};
use std::f32::consts::PI;

/// A light that is not scene geometry. Emissive surfaces (area lights and emissive meshes)
/// are [`EmissiveTriangle`]s.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Isotropic point source; `intensity` in luminance-scaled RGB candela.
    Point {
        /// Position, metres (world).
        position: Vec3,
        /// Luminance-scaled RGB intensity, candela.
        intensity: Vec3,
    },
    /// Spot light aimed along `axis` (unit), full `intensity` inside `cos_inner`, falling off
    /// linearly in angle to zero at `cos_outer` (Mitsuba 3's `spot` profile).
    Spot {
        /// Position, metres (world).
        position: Vec3,
        /// Unit direction the spot points along (world).
        axis: Vec3,
        /// Luminance-scaled RGB intensity on the axis, candela.
        intensity: Vec3,
        /// Cosine of the half-angle of full intensity.
        cos_inner: f32,
        /// Cosine of the half-angle where the intensity reaches zero.
        cos_outer: f32,
    },
    /// Distant light travelling along `direction` (unit) with `irradiance` (RGB lux) on a
    /// surface facing it.
    Sun {
        /// Unit direction the light travels along (world), from the sun towards the scene.
        direction: Vec3,
        /// Luminance-scaled RGB illuminance on a surface facing the sun, lux.
        irradiance: Vec3,
    },
    /// Constant environment of `radiance` (RGB nits) from every direction.
    Environment {
        /// Luminance-scaled RGB radiance, nits.
        radiance: Vec3,
    },
}

/// One emitting triangle of an area light or an emissive mesh, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmissiveTriangle {
    /// Index of the triangle in the scene geometry.
    pub triangle: u32,
    /// First vertex, metres.
    pub p0: Vec3,
    /// Edge p1 - p0.
    pub e1: Vec3,
    /// Edge p2 - p0.
    pub e2: Vec3,
    /// Unit front-face normal, `normalize(e1 x e2)`.
    pub normal: Vec3,
    /// Area, square metres.
    pub area: f32,
    /// Emitted radiance of the front face, RGB nits.
    pub radiance: Vec3,
    /// Whether the back face emits too.
    pub two_sided: bool,
}

impl EmissiveTriangle {
    /// Radiance leaving the triangle towards direction `w` (unit, pointing away from it).
    #[inline]
    pub fn emitted(&self, w: Vec3) -> Vec3 {
        if self.two_sided || self.normal.dot(w) > 0.0 {
            self.radiance
        } else {
            Vec3::ZERO
        }
    }
}

/// A direction towards a light, found by next-event estimation from a shading point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the shading point to the light.
    pub wi: Vec3,
    /// Distance to the light, metres (`f32::INFINITY` for the sun and the environment).
    pub distance: f32,
    /// Incident radiance (area, environment) or, for delta lights, irradiance on a surface
    /// facing the light: the quantity to divide by `pdf`.
    pub li: Vec3,
    /// Solid-angle density of `wi` (1 for delta lights), excluding the light-selection probability.
    pub pdf: f32,
    /// True for point, spot and sun, which BSDF sampling cannot hit.
    pub is_delta: bool,
    /// Where the shadow ray ends, metres: the position of a point or spot light, or the
    /// sampled point of an emitter pushed off its triangle towards the shading point by the
    /// triangle's error bound ([`crate::math::ray_offset::triangle_offset`]). Unused (zero) for the
    /// sun and the environment, whose shadow rays are unbounded along `wi`.
    pub target: Vec3,
}

impl Light {
    /// Samples incident light at the shading point `p` (the surface point itself, not a ray
    /// origin offset from it: the distance and angles are measured from `p`). `u` is unused
    /// by delta lights.
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match *self {
            Light::Point { position, intensity } => {
                let d = position - p;
                let dist2 = d.length_squared();
                if dist2 == 0.0 {
                    return None;
                }
                let dist = dist2.sqrt();
                Some(LightSample {
                    wi: d / dist,
                    distance: dist,
                    li: intensity / dist2,
                    pdf: 1.0,
                    is_delta: true,
                    target: position,
                })
            }
            Light::Spot {
                position,
                axis,
                intensity,
                cos_inner,
                cos_outer,
            } => {
                let d = position - p;
                let dist2 = d.length_squared();
                if dist2 == 0.0 {
                    return None;
                }
                let dist = dist2.sqrt();
                let wi = d / dist;
                let falloff = spot_falloff(-wi.dot(axis), cos_inner, cos_outer);
                if falloff == 0.0 {
                    return None;
                }
                Some(LightSample {
                    wi,
                    distance: dist,
                    li: intensity * (falloff / dist2),
                    pdf: 1.0,
                    is_delta: true,
                    target: position,
                })
            }
            Light::Sun { direction, irradiance } => Some(LightSample {
                wi: -direction,
                distance: f32::INFINITY,
                li: irradiance,
                pdf: 1.0,
                is_delta: true,
                target: Vec3::ZERO,
            }),
            Light::Environment { radiance } => Some(LightSample {
                wi: square_to_uniform_sphere(u),
                distance: f32::INFINITY,
                li: radiance,
                pdf: 1.0 / (4.0 * PI),
                is_delta: false,
                target: Vec3::ZERO,
            }),
        }
    }

    /// Solid-angle density with which [`Light::sample`] picks `wi` (0 for delta lights).
    pub fn pdf(&self, _wi: Vec3) -> f32 {
        match self {
            Light::Environment { .. } => 1.0 / (4.0 * PI),
            _ => 0.0,
        }
    }

    /// Emitted luminous power estimate (lumen-like, luminance of the RGB), used only to choose
    /// which light to sample. `scene_radius` bounds the scene, metres.
    pub fn power(&self, scene_radius: f32) -> f32 {
        let y = |c: Vec3| crate::math::luminance(c).max(0.0);
        let area = PI * scene_radius * scene_radius;
        match *self {
            Light::Point { intensity, .. } => 4.0 * PI * y(intensity),
            Light::Spot {
                intensity,
                cos_inner,
                cos_outer,
                ..
            } => 2.0 * PI * (1.0 - 0.5 * (cos_inner + cos_outer)) * y(intensity),
            Light::Sun { irradiance, .. } => area * y(irradiance),
            Light::Environment { radiance } => 4.0 * PI * area * y(radiance),
        }
    }
}

/// Mitsuba 3's spot profile: 1 inside the inner cone, linear in angle to 0 at the outer cone.
#[inline]
pub fn spot_falloff(cos_theta: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    if cos_theta <= cos_outer {
        return 0.0;
    }
    if cos_theta >= cos_inner {
        return 1.0;
    }
    let theta = cos_theta.clamp(-1.0, 1.0).acos();
    let (inner, outer) = (cos_inner.acos(), cos_outer.acos());
    ((outer - theta) / (outer - inner)).clamp(0.0, 1.0)
}

impl EmissiveTriangle {
    /// Samples a point uniformly on the triangle as seen from the shading point `p` (distance
    /// and cosines measured from `p` itself).
    pub fn sample(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        let b = square_to_triangle(u);
        let q = self.p0 + self.e1 * b.x + self.e2 * b.y;
        let d = q - p;
        let dist2 = d.length_squared();
        if dist2 == 0.0 {
            return None;
        }
        let dist = dist2.sqrt();
        let wi = d / dist;
        let cos_light = self.normal.dot(-wi);
        let li = self.emitted(-wi);
        if li == Vec3::ZERO || cos_light == 0.0 {
            return None;
        }
        let pdf = dist2 / (cos_light.abs() * self.area);
        let offset = crate::math::ray_offset::triangle_offset(self.p0, self.p0 + self.e1, self.p0 + self.e2);
        Some(LightSample {
            wi,
            distance: dist,
            li,
            pdf,
            is_delta: false,
            target: crate::math::ray_offset::offset_point(q, self.normal, offset, -wi),
        })
    }

    /// Solid-angle density of [`EmissiveTriangle::sample`] for a hit at `distance` along
    /// `wi` from the shading point.
    #[inline]
    pub fn pdf(&self, wi: Vec3, distance: f32) -> f32 {
        let cos_light = self.normal.dot(-wi).abs();
        if cos_light == 0.0 {
            0.0
        } else {
            distance * distance / (cos_light * self.area)
        }
    }

    /// Emitted luminous power of the triangle, `pi * Y(L) * area` per emitting face.
    pub fn power(&self) -> f32 {
        let faces = if self.two_sided { 2.0 } else { 1.0 };
        PI * crate::math::luminance(self.radiance).max(0.0) * self.area * faces
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_follows_inverse_square() {
        let l = Light::Point {
            position: Vec3::new(0.0, 2.0, 0.0),
            intensity: Vec3::splat(100.0),
        };
        let s = l.sample(Vec3::ZERO, Vec2::ZERO).unwrap();
        assert!((s.li.x - 25.0).abs() < 1e-5);
        assert!((s.wi - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn spot_falloff_is_linear_in_angle() {
        let (ci, co) = (10f32.to_radians().cos(), 30f32.to_radians().cos());
        assert_eq!(spot_falloff(1.0, ci, co), 1.0);
        assert_eq!(spot_falloff(40f32.to_radians().cos(), ci, co), 0.0);
        assert!((spot_falloff(20f32.to_radians().cos(), ci, co) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn triangle_pdf_matches_sampling_density() {
        let t = EmissiveTriangle {
            triangle: 0,
            p0: Vec3::new(-1.0, 1.0, -1.0),
            e1: Vec3::new(2.0, 0.0, 0.0),
            e2: Vec3::new(0.0, 0.0, 2.0),
            normal: -Vec3::Y,
            area: 2.0,
            radiance: Vec3::ONE,
            two_sided: false,
        };
        let s = t.sample(Vec3::ZERO, Vec2::new(0.3, 0.6)).unwrap();
        assert!((s.pdf - t.pdf(s.wi, s.distance)).abs() < 1e-4 * s.pdf);
        // The back face does not emit.
        assert!(t.sample(Vec3::new(0.0, 2.0, 0.0), Vec2::new(0.3, 0.6)).is_none());
    }
}
