//! camsim materials and textures as Mitsuba 3 BSDFs and textures.
//!
//! | camsim | Mitsuba 3 |
//! |---|---|
//! | lambertian | `diffuse` (`reflectance`) |
//! | mirror | `conductor`, `material="none"`, `specular_reflectance` |
//! | conductor (alpha 0) | as mirror |
//! | conductor | `roughconductor`, `ggx`, `alpha`, `material="none"`, `specular_reflectance` |
//! | plastic (alpha 0) | `plastic`, `int_ior`, `ext_ior` 1, `nonlinear` false, `diffuse_reflectance` |
//! | plastic | `roughplastic`, `ggx`, `alpha` (at least 1e-3, as camsim renders it), `int_ior`, `nonlinear = false`: the same model as camsim's |
//!
//! Every BSDF is wrapped in `twosided` (camsim surfaces reflect from both sides).
//!
//! Textures: constants are `rgb`; a checker is Mitsuba's `checkerboard`, whose rule is
//! `color0 where (frac(x) > 1/2) == (frac(y) > 1/2)`, i.e. two cells per unit, so its
//! `to_uv` halves camsim's `uv_scale` (and undoes the PLY's v flip, see
//! [`super::mitsuba_mesh`]); images, grids and noise are `bitmap`s of linear EXR files
//! (images: camsim's decoded texels, so sRGB decoding and glTF base-colour factors are
//! already applied; grid and noise: baked). The bitmap's `to_uv` maps the PLY's
//! `(u, 1 - v)` to `(sx u, 1 - sy v)`: camsim's lookup, row 0 at the top.

use super::xml::{Xml, num, vec3};
use crate::error::Result;
use crate::image::{Image, io};
use crate::math::{Vec2, Vec3};
use crate::scene::SurfaceMaterial;
use crate::scene::texture::Texture;
use std::path::{Path, PathBuf};

/// Where textures go and what was written.
#[derive(Debug)]
pub struct TextureSink<'a> {
    /// The export folder.
    pub dir: &'a Path,
    /// Texels per side of baked textures.
    pub bake_size: u32,
    /// Files written (paths under `dir`).
    pub files: Vec<PathBuf>,
    /// One line per baked texture.
    pub baked: Vec<String>,
    count: usize,
}

impl<'a> TextureSink<'a> {
    /// A sink writing into `dir/textures/`.
    pub fn new(dir: &'a Path, bake_size: u32) -> Self {
        Self {
            dir,
            bake_size: bake_size.max(2),
            files: Vec::new(),
            baked: Vec::new(),
            count: 0,
        }
    }

    /// Writes linear RGB texels (row 0 at the top) as `textures/texN.exr`; returns the
    /// path relative to the export folder.
    fn write(&mut self, width: u32, height: u32, texels: &[Vec3]) -> Result<String> {
        let rel = format!("textures/tex{}.exr", self.count);
        self.count += 1;
        let folder = self.dir.join("textures");
        std::fs::create_dir_all(&folder).map_err(|e| crate::Error::io(&folder, e))?;
        let mut img = Image::new(width, height);
        img.push_channel("R", texels.iter().map(|c| c.x).collect());
        img.push_channel("G", texels.iter().map(|c| c.y).collect());
        img.push_channel("B", texels.iter().map(|c| c.z).collect());
        let path = self.dir.join(&rel);
        io::write_exr(&path, &img)?;
        self.files.push(path);
        Ok(rel)
    }
}

/// Row-major 3x3 `to_uv` matrix that maps the PLY's `(u, 1 - v)` to `(sx u, 1 - sy v)`.
pub fn bitmap_to_uv(scale: Vec2) -> [f32; 9] {
    [scale.x, 0.0, 0.0, 0.0, scale.y, 1.0 - scale.y, 0.0, 0.0, 1.0]
}

/// Row-major 3x3 `to_uv` matrix that makes Mitsuba's checkerboard (two cells per unit, v
/// from the PLY's `1 - v`) equal camsim's checker of `uv_scale` `scale`.
pub fn checker_to_uv(scale: Vec2) -> [f32; 9] {
    [
        0.5 * scale.x,
        0.0,
        0.0,
        0.0,
        -0.5 * scale.y,
        0.5 * scale.y,
        0.0,
        0.0,
        1.0,
    ]
}

fn to_uv(x: &mut Xml, m: [f32; 9]) {
    x.open("transform", &[("name", "to_uv")]);
    let value: Vec<String> = m.iter().map(|v| num(*v)).collect();
    x.leaf("matrix", &[("value", &value.join(" "))]);
    x.close();
}

fn bitmap(x: &mut Xml, name: &str, file: &str, scale: Vec2) {
    x.open("texture", &[("type", "bitmap"), ("name", name)]);
    x.prop("string", "filename", file);
    x.prop("string", "filter_type", "bilinear");
    x.prop("string", "wrap_mode", "repeat");
    x.prop("boolean", "raw", "true");
    to_uv(x, bitmap_to_uv(scale));
    x.close();
}

/// Writes texture `t` times `scale` as the property `name` (an `rgb`, or a nested
/// `texture`). Mitsuba refuses `rgb` reflectances above 1, so a scaled constant above 1
/// becomes a 1x1 linear bitmap (bitmaps are not range-checked).
pub fn texture_prop(
    x: &mut Xml,
    name: &str,
    t: &Texture,
    scale: f32,
    sink: &mut TextureSink,
    what: &str,
) -> Result<()> {
    let scaled = |texels: &[Vec3]| texels.iter().map(|c| *c * scale).collect::<Vec<_>>();
    match t {
        Texture::Constant(c) => {
            let c = *c * scale;
            if c.max_element() <= 1.0 {
                x.prop("rgb", name, &vec3(c));
            } else {
                let file = sink.write(1, 1, &[c])?;
                bitmap(x, name, &file, Vec2::ONE);
            }
        }
        Texture::Image(img) => {
            let file = sink.write(img.width, img.height, &scaled(&img.texels))?;
            bitmap(x, name, &file, img.uv_scale);
        }
        Texture::Checker {
            color_a,
            color_b,
            uv_scale,
        } => {
            x.open("texture", &[("type", "checkerboard"), ("name", name)]);
            texture_prop(x, "color0", &Texture::Constant(*color_a), scale, sink, what)?;
            texture_prop(x, "color1", &Texture::Constant(*color_b), scale, sink, what)?;
            to_uv(x, checker_to_uv(*uv_scale));
            x.close();
        }
        Texture::Grid {
            color_a,
            color_b,
            line_width,
            uv_scale,
        } => {
            // One cell (the grid repeats with period 1 in scaled uv), repeated by to_uv.
            let cell = Texture::Grid {
                color_a: *color_a,
                color_b: *color_b,
                line_width: *line_width,
                uv_scale: Vec2::ONE,
            };
            let n = sink.bake_size;
            let file = sink.write(n, n, &scaled(&bake(&cell, n)))?;
            sink.baked.push(format!(
                "{what}: grid texture baked to {file} ({n}x{n} texels, one cell, repeated by to_uv)"
            ));
            bitmap(x, name, &file, *uv_scale);
        }
        Texture::Noise { .. } => {
            // Value noise does not repeat: bake it over the whole unit uv square.
            let n = sink.bake_size;
            let file = sink.write(n, n, &scaled(&bake(t, n)))?;
            sink.baked.push(format!(
                "{what}: noise texture baked to {file} ({n}x{n} texels over uv [0, 1]^2; it repeats outside, camsim's noise does not)"
            ));
            bitmap(x, name, &file, Vec2::ONE);
        }
    }
    Ok(())
}

/// Texels of `t` over uv `[0, 1]^2` at texel centres, row 0 at the top (v = 1).
fn bake(t: &Texture, n: u32) -> Vec<Vec3> {
    use rayon::prelude::*;
    (0..n * n)
        .into_par_iter()
        .map(|k| {
            let (i, j) = (k % n, k / n);
            let uv = Vec2::new((i as f32 + 0.5) / n as f32, 1.0 - (j as f32 + 0.5) / n as f32);
            t.eval(uv)
        })
        .collect()
}

fn mirror(x: &mut Xml, color: Vec3) {
    x.open("bsdf", &[("type", "conductor")]);
    x.prop("string", "material", "none");
    x.prop("rgb", "specular_reflectance", &vec3(color));
    x.close();
}

fn plastic_coat(x: &mut Xml, ior: f32, alpha: f32) {
    x.prop("string", "distribution", "ggx");
    x.prop("float", "alpha", &num(alpha));
    x.prop("boolean", "sample_visible", "true");
    x.prop("float", "int_ior", &num(ior));
    x.prop("float", "ext_ior", "1");
    x.prop("boolean", "nonlinear", "false");
}

/// Writes material `m` as a top-level `twosided` BSDF with id `id`.
pub fn write_bsdf(x: &mut Xml, id: &str, m: &SurfaceMaterial, sink: &mut TextureSink) -> Result<()> {
    x.open("bsdf", &[("type", "twosided"), ("id", id)]);
    match m {
        SurfaceMaterial::Lambertian { albedo } => {
            x.open("bsdf", &[("type", "diffuse")]);
            texture_prop(x, "reflectance", albedo, 1.0, sink, id)?;
            x.close();
        }
        SurfaceMaterial::Mirror { color } => mirror(x, *color),
        SurfaceMaterial::Conductor { color, alpha } if *alpha == 0.0 => mirror(x, *color),
        SurfaceMaterial::Conductor { color, alpha } => {
            x.open("bsdf", &[("type", "roughconductor")]);
            x.prop("string", "distribution", "ggx");
            x.prop("float", "alpha", &num(*alpha));
            x.prop("boolean", "sample_visible", "true");
            x.prop("string", "material", "none");
            x.prop("rgb", "specular_reflectance", &vec3(*color));
            x.close();
        }
        SurfaceMaterial::Plastic { diffuse, ior, alpha } => {
            // camsim's plastic is Mitsuba's roughplastic (src/material/plastic.rs), a smooth
            // coat included: camsim renders alpha 0 as 1e-3 with the rough-coat tables.
            x.open("bsdf", &[("type", "roughplastic")]);
            plastic_coat(x, *ior, alpha.max(1e-3));
            texture_prop(x, "diffuse_reflectance", diffuse, 1.0, sink, id)?;
            x.close();
        }
    }
    x.close();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Applies a row-major 3x3 affine matrix to a point.
    fn apply(m: [f32; 9], p: Vec2) -> Vec2 {
        Vec2::new(m[0] * p.x + m[1] * p.y + m[2], m[3] * p.x + m[4] * p.y + m[5])
    }

    /// Mitsuba's checkerboard rule (src/textures/checkerboard.cpp): color0 where the
    /// fractional parts are both above or both below one half.
    fn mitsuba_checker_is_color0(uv: Vec2) -> bool {
        let f = uv - uv.floor();
        (f.x > 0.5) == (f.y > 0.5)
    }

    #[test]
    fn checker_transform_reproduces_camsim_parity() {
        let scale = Vec2::new(10.0, 4.0);
        let t = Texture::Checker {
            color_a: Vec3::ONE,
            color_b: Vec3::ZERO,
            uv_scale: scale,
        };
        for i in 0..97 {
            for j in 0..89 {
                let uv = Vec2::new(-1.3 + i as f32 * 0.0311, -0.7 + j as f32 * 0.0297);
                let ply = Vec2::new(uv.x, 1.0 - uv.y);
                let m = apply(checker_to_uv(scale), ply);
                // Skip points within rounding of a cell edge.
                let p = uv * scale;
                if (p - p.round()).abs().min_element() < 1e-3 {
                    continue;
                }
                assert_eq!(t.eval(uv) == Vec3::ONE, mitsuba_checker_is_color0(m), "uv {uv}");
            }
        }
    }

    #[test]
    fn bitmap_transform_maps_to_camsim_lookup() {
        let scale = Vec2::new(3.0, 2.5);
        for uv in [Vec2::new(0.1, 0.2), Vec2::new(0.7, 0.9), Vec2::new(-0.4, 1.3)] {
            let m = apply(bitmap_to_uv(scale), Vec2::new(uv.x, 1.0 - uv.y));
            assert!((m - Vec2::new(scale.x * uv.x, 1.0 - scale.y * uv.y)).length() < 1e-5);
        }
    }
}
