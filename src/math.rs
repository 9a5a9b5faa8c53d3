//! Small math layer over glam: re-exports, rigid transforms, orthonormal frames and the
//! sampling helpers shared by the camera, the lights and the BSDFs.
//!
//! Conventions: right-handed world frame with +y up; angles in radians; every direction
//! passed in or out of these helpers is unit length unless its doc says otherwise.

pub mod diff;
pub mod ray_offset;

pub use diff::{max_abs_diff, max_abs_diff_f64};
pub use glam::{Mat3, Mat4, Quat, UVec2, Vec2, Vec3, Vec3A, Vec4, vec2, vec3};
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// An orthonormal frame (tangent `s`, bitangent `t`, normal `n`): `to_local` maps world
/// directions into the frame, where the normal is +z; `to_world` maps back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// First tangent (local +x).
    pub s: Vec3,
    /// Second tangent (local +y), `n x s`.
    pub t: Vec3,
    /// Normal (local +z).
    pub n: Vec3,
}

impl Frame {
    /// Builds a frame around the unit normal `n` with the branchless construction of
    /// Duff et al., "Building an Orthonormal Basis, Revisited" (JCGT 2017).
    pub fn from_normal(n: Vec3) -> Self {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Self { s, t, n }
    }

    /// World direction -> local coordinates (normal = +z).
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }

    /// Local coordinates -> world direction.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// Concentric map of the unit square onto the unit disk (Shirley & Chiu 1997), area preserving.
#[inline]
pub fn square_to_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, FRAC_PI_4 * (o.y / o.x))
    } else {
        (o.y, FRAC_PI_2 - FRAC_PI_4 * (o.x / o.y))
    };
    Vec2::new(r * theta.cos(), r * theta.sin())
}

/// Cosine-weighted direction on the +z hemisphere (Malley's method); pdf = cos(theta) / pi.
#[inline]
pub fn square_to_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = square_to_disk_concentric(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// Density of [`square_to_cosine_hemisphere`] in solid angle (per steradian).
#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) / PI
}

/// Uniform direction on the unit sphere; pdf = 1 / (4 pi).
#[inline]
pub fn square_to_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform direction inside a cone of half-angle `acos(cos_max)` around +z;
/// pdf = 1 / (2 pi (1 - cos_max)).
#[inline]
pub fn square_to_uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let z = 1.0 - u.x * (1.0 - cos_max);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform barycentrics `(b1, b2)` on a triangle (the point is `(1-b1-b2) p0 + b1 p1 + b2 p2`),
/// with the low-distortion square-root parameterisation.
#[inline]
pub fn square_to_triangle(u: Vec2) -> Vec2 {
    let su = u.x.sqrt();
    Vec2::new(1.0 - su, u.y * su)
}

/// Power heuristic with exponent 2 (Veach 1997, section 9.2.4) for one sample of each strategy.
#[inline]
pub fn power_heuristic(pdf_a: f32, pdf_b: f32) -> f32 {
    let a = pdf_a * pdf_a;
    let b = pdf_b * pdf_b;
    if a + b == 0.0 { 0.0 } else { a / (a + b) }
}

/// Luminance of linear Rec.709 RGB (ITU-R BT.709): `0.2126 R + 0.7152 G + 0.0722 B`.
#[inline]
pub fn luminance(rgb: Vec3) -> f32 {
    0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z
}

/// Rotation from Euler angles in degrees, applied about the fixed world axes in the order
/// X, then Y, then Z (so `R = Rz * Ry * Rx`), right-handed (counter-clockwise looking down
/// the axis towards the origin).
pub fn rotation_from_euler_deg(deg: Vec3) -> Quat {
    let r = deg * (PI / 180.0);
    Quat::from_rotation_z(r.z) * Quat::from_rotation_y(r.y) * Quat::from_rotation_x(r.x)
}

/// Transform of a point or direction by an affine matrix, and of a normal by its
/// inverse transpose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Object-to-world matrix.
    pub matrix: Mat4,
    /// Inverse transpose of the upper 3x3, for normals.
    pub normal_matrix: Mat3,
}

impl Transform {
    /// Wraps an object-to-world matrix (which must be invertible).
    pub fn new(matrix: Mat4) -> Self {
        let normal_matrix = Mat3::from_mat4(matrix).inverse().transpose();
        Self { matrix, normal_matrix }
    }

    /// Translate-rotate-scale, applied to a point as scale first, then rotation, then translation.
    pub fn from_trs(translate: Vec3, rotate: Quat, scale: Vec3) -> Self {
        Self::new(Mat4::from_scale_rotation_translation(scale, rotate, translate))
    }

    /// Maps a point.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.matrix.transform_point3(p)
    }

    /// Maps a direction (no translation, not renormalised).
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.matrix.transform_vector3(v)
    }

    /// Maps a normal and renormalises it.
    #[inline]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        (self.normal_matrix * n).normalize_or_zero()
    }

    /// Composition: `self` applied after `inner`.
    pub fn then(&self, outer: &Transform) -> Transform {
        Transform::new(outer.matrix * self.matrix)
    }
}

/// Area of the intersection of two circles of radii `r1`, `r2` whose centres are `d` apart
/// (the lens formula), in the square of their length unit; 0 for non-finite input.
pub fn circle_intersection_area(d: f64, r1: f64, r2: f64) -> f64 {
    let (r1, r2) = (r1.max(0.0), r2.max(0.0));
    if !(d.is_finite() && r1.is_finite() && r2.is_finite()) || d >= r1 + r2 {
        return 0.0;
    }
    if d <= (r1 - r2).abs() {
        return std::f64::consts::PI * r1.min(r2).powi(2);
    }
    let a1 = r1 * r1 * ((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)).clamp(-1.0, 1.0).acos();
    let a2 = r2 * r2 * ((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)).clamp(-1.0, 1.0).acos();
    let k = ((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2))
        .max(0.0)
        .sqrt();
    a1 + a2 - 0.5 * k
}

/// True on x86-64 CPUs with the x86-64-v3 features the hot loops have a second copy for
/// (AVX2, FMA, BMI1/2, LZCNT; most made since 2013); checked once, then cached.
pub fn has_x86_64_v3() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static V3: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *V3.get_or_init(|| {
            std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
                && std::arch::is_x86_feature_detected!("bmi1")
                && std::arch::is_x86_feature_detected!("bmi2")
                && std::arch::is_x86_feature_detected!("lzcnt")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_round_trips() {
        for n in [Vec3::Z, -Vec3::Z, Vec3::X, vec3(0.3, -0.5, 0.8).normalize()] {
            let f = Frame::from_normal(n);
            assert!((f.s.length() - 1.0).abs() < 1e-6 && (f.t.length() - 1.0).abs() < 1e-6);
            assert!(f.s.dot(f.t).abs() < 1e-6 && f.s.dot(n).abs() < 1e-6);
            assert!((f.s.cross(f.t) - n).length() < 1e-5, "right-handed");
            let v = vec3(0.2, 0.7, -0.1).normalize();
            assert!((f.to_world(f.to_local(v)) - v).length() < 1e-6);
        }
    }

    #[test]
    fn euler_rotation_order_is_x_then_y_then_z() {
        let q = rotation_from_euler_deg(vec3(90.0, 90.0, 0.0));
        // X by 90 takes +y to +z; then Y by 90 takes +z to +x.
        assert!((q * Vec3::Y - Vec3::X).length() < 1e-6);
    }

    #[test]
    fn concentric_disk_stays_inside() {
        for i in 0..32 {
            for j in 0..32 {
                let d = square_to_disk_concentric(vec2(i as f32 / 31.0, j as f32 / 31.0));
                assert!(d.length() <= 1.0 + 1e-6);
            }
        }
    }
}
