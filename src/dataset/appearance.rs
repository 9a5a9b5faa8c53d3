//! The look of a generated scene: drawn materials and textures as scene descriptions, and the
//! rounding of the numbers a generated scene holds.

use crate::dataset::spec::{DatasetSpec, MaterialKind, TextureKind};
use crate::random::RandomStream;
use crate::scene::desc::{MaterialDesc, Sp, TextureDesc, sp};
use glam::DVec3;

/// A drawn material (a `[materials.NAME]` table).
pub fn material(spec: &DatasetSpec, d: &mut RandomStream) -> MaterialDesc {
    let ms = &spec.materials;
    let weights: Vec<f64> = ms.types.iter().map(|(_, w)| *w).collect();
    let kind = ms.types[d.weighted(&weights)].0;
    let of_type = |kind: &str| MaterialDesc {
        kind: sp(kind.to_string()),
        ..Default::default()
    };
    // A texture (with the materials' texture probability) or a plain colour.
    let albedo = |m: &mut MaterialDesc, d: &mut RandomStream| {
        if d.chance(ms.texture_probability) {
            m.albedo_texture = Some(sp(texture(spec, d, 1.0)));
        } else {
            m.albedo = Some(vec3(colour(d)));
        }
    };
    match kind {
        MaterialKind::Lambertian => {
            let mut m = of_type("lambertian");
            albedo(&mut m, d);
            m
        }
        MaterialKind::Plastic => {
            let mut m = of_type("plastic");
            albedo(&mut m, d);
            m.roughness = Some(f(ms.roughness.draw(d)));
            m
        }
        MaterialKind::Conductor => {
            // Gold, copper, silver, aluminium, iron (linear RGB reflectance at normal incidence).
            const METALS: [[f64; 3]; 5] = [
                [1.0, 0.78, 0.34],
                [0.95, 0.64, 0.54],
                [0.97, 0.96, 0.91],
                [0.91, 0.92, 0.92],
                [0.56, 0.57, 0.58],
            ];
            let mut m = of_type("conductor");
            m.color = Some(vec3(DVec3::from_array(METALS[d.index(METALS.len())])));
            m.roughness = Some(f(ms.roughness.draw(d)));
            m
        }
        MaterialKind::Mirror => {
            let mut m = of_type("mirror");
            m.color = Some(vec3(DVec3::splat(d.between(0.85, 0.98))));
            m
        }
    }
}

/// A random albedo: each channel in [0.05, 0.85] (linear).
fn colour(d: &mut RandomStream) -> DVec3 {
    DVec3::new(d.between(0.05, 0.85), d.between(0.05, 0.85), d.between(0.05, 0.85))
}

/// A drawn texture (an `albedo_texture` inline table); `repeat` multiplies its uv scale (the
/// ground's cells).
pub fn texture(spec: &DatasetSpec, d: &mut RandomStream, repeat: f64) -> TextureDesc {
    let ms = &spec.materials;
    let kind = ms.textures[d.index(ms.textures.len())];
    let (a, b) = (colour(d), colour(d));
    let uv_scale = |n: f64| {
        let n = q(n) as f32;
        Some(sp(vec![n, n]))
    };
    let two_colours = |kind: &str| TextureDesc {
        kind: sp(kind.to_string()),
        color_a: Some(vec3(a)),
        color_b: Some(vec3(b)),
        ..Default::default()
    };
    match kind {
        TextureKind::Checker => TextureDesc {
            uv_scale: uv_scale(d.int(2, 12) as f64 * repeat),
            ..two_colours("checker")
        },
        TextureKind::Grid => {
            let n = d.int(2, 10) as f64 * repeat;
            TextureDesc {
                line_width: Some(f(d.between(0.02, 0.15))),
                uv_scale: uv_scale(n),
                ..two_colours("grid")
            }
        }
        TextureKind::Noise => {
            let n = d.between(1.0, 6.0) * repeat;
            let octaves = d.int(2, 6);
            let seed = d.next_u64() as u32;
            TextureDesc {
                octaves: Some(sp(octaves as i64)),
                seed: Some(sp(seed as i64)),
                uv_scale: uv_scale(n),
                ..two_colours("noise")
            }
        }
        TextureKind::Image => {
            let path = &ms.images[d.index(ms.images.len())];
            TextureDesc {
                kind: sp("image".into()),
                path: Some(sp(path.to_string_lossy().into_owned())),
                srgb: Some(sp(true)),
                uv_scale: uv_scale(d.int(1, 4) as f64 * repeat),
                ..Default::default()
            }
        }
    }
}

/// `v` rotated by `yaw_deg` about +y (counter-clockwise looking down from +y).
pub fn rot_y(v: DVec3, yaw_deg: f64) -> DVec3 {
    let (s, c) = yaw_deg.to_radians().sin_cos();
    DVec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
}

/// A number for the scene file: at most 6 decimals, trailing zeros trimmed, always with a
/// decimal point (a TOML float).
pub fn num(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0');
    let s = if s.ends_with('.') {
        format!("{s}0")
    } else {
        s.to_string()
    };
    if s == "-0.0" { "0.0".to_string() } else { s }
}

/// `x` rounded to 6 decimals (correctly, as [`num`] writes it; -0 becomes +0): the number a
/// generated scene holds, the same as the scene-file text of earlier versions held, so that a
/// dataset renders to the same bytes.
pub fn q(x: f64) -> f64 {
    num(x).parse().unwrap_or(x)
}

/// A scene-file f32 value: `x` rounded by [`q`].
pub fn f(x: f64) -> Sp<f32> {
    sp(q(x) as f32)
}

/// `[x, y, z]`, each rounded by [`q`].
pub fn vec3(v: DVec3) -> Sp<Vec<f32>> {
    sp(vec![q(v.x) as f32, q(v.y) as f32, q(v.z) as f32])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_toml_floats() {
        assert_eq!(num(1.0), "1.0");
        assert_eq!(num(-0.0000001), "0.0");
        assert_eq!(num(2.5), "2.5");
        assert_eq!(num(1.0 / 3.0), "0.333333");
    }

    #[test]
    fn numbers_are_rounded_to_six_decimals() {
        assert_eq!(q(1.0 / 3.0), 0.333333);
        assert_eq!(q(-0.0000001).to_bits(), 0f64.to_bits());
        assert_eq!(q(2.5), 2.5);
        assert_eq!(*f(0.1234567).get_ref(), 0.123457f32);
    }
}
