//! The look of a generated scene: drawn materials and textures as scene-file text, and the
//! number formatting of the generated files.

use crate::dataset::draws::Draws;
use crate::dataset::spec::{DatasetSpec, MaterialKind, TextureKind};
use glam::DVec3;

/// A drawn material's keys (after its `[materials.NAME]` header).
pub fn material(spec: &DatasetSpec, d: &mut Draws) -> String {
    let ms = &spec.materials;
    let weights: Vec<f64> = ms.types.iter().map(|(_, w)| *w).collect();
    let kind = ms.types[d.weighted(&weights)].0;
    let albedo = |d: &mut Draws| -> String {
        if d.chance(ms.texture_probability) {
            format!("albedo_texture = {}", texture(spec, d, 1.0))
        } else {
            format!("albedo = {}", v3(colour(d)))
        }
    };
    match kind {
        MaterialKind::Lambertian => format!("type = \"lambertian\"\n{}", albedo(d)),
        MaterialKind::Plastic => {
            let a = albedo(d);
            format!("type = \"plastic\"\n{a}\nroughness = {}", num(d.range(ms.roughness)))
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
            let c = DVec3::from_array(METALS[d.index(METALS.len())]);
            format!(
                "type = \"conductor\"\ncolor = {}\nroughness = {}",
                v3(c),
                num(d.range(ms.roughness))
            )
        }
        MaterialKind::Mirror => {
            let g = d.between(0.85, 0.98);
            format!("type = \"mirror\"\ncolor = {}", v3(DVec3::splat(g)))
        }
    }
}

/// A random albedo: each channel in [0.05, 0.85] (linear).
fn colour(d: &mut Draws) -> DVec3 {
    DVec3::new(d.between(0.05, 0.85), d.between(0.05, 0.85), d.between(0.05, 0.85))
}

/// A drawn texture as an inline table; `repeat` multiplies its uv scale (the ground's cells).
pub fn texture(spec: &DatasetSpec, d: &mut Draws, repeat: f64) -> String {
    let ms = &spec.materials;
    let kind = ms.textures[d.index(ms.textures.len())];
    let (a, b) = (colour(d), colour(d));
    match kind {
        TextureKind::Checker => {
            let n = num(d.int(2, 12) as f64 * repeat);
            format!(
                "{{ type = \"checker\", color_a = {}, color_b = {}, uv_scale = [{n}, {n}] }}",
                v3(a),
                v3(b)
            )
        }
        TextureKind::Grid => {
            let n = num(d.int(2, 10) as f64 * repeat);
            let w = num(d.between(0.02, 0.15));
            format!(
                "{{ type = \"grid\", color_a = {}, color_b = {}, line_width = {w}, uv_scale = [{n}, {n}] }}",
                v3(a),
                v3(b)
            )
        }
        TextureKind::Noise => {
            let n = num(d.between(1.0, 6.0) * repeat);
            let octaves = d.int(2, 6);
            let seed = d.next_u64() as u32;
            format!(
                "{{ type = \"noise\", color_a = {}, color_b = {}, octaves = {octaves}, seed = {seed}, uv_scale = [{n}, {n}] }}",
                v3(a),
                v3(b)
            )
        }
        TextureKind::Image => {
            let path = &ms.images[d.index(ms.images.len())];
            let n = num(d.int(1, 4) as f64 * repeat);
            format!(
                "{{ type = \"image\", path = {}, srgb = true, uv_scale = [{n}, {n}] }}",
                crate::dataset::spec::toml_string(path)
            )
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

/// `[x, y, z]`.
pub fn v3(v: DVec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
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
}
