//! Textures: functions of the surface's uv coordinates returning linear Rec.709 RGB.
//!
//! uv convention: (0, 0) is the bottom-left of an image, v points up (OBJ/OpenGL); `uv_scale`
//! multiplies uv before lookup, and every texture repeats with period 1 in scaled uv.

use crate::math::{Vec2, Vec3};
use crate::scene::asset_error::AssetError;

/// A texture bound to a material parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// The same value everywhere.
    Constant(Vec3),
    /// A bitmap, bilinearly filtered with repeat wrapping.
    Image(ImageTexture),
    /// Alternating squares: `color_a` where floor(u) + floor(v) is even.
    Checker {
        /// First colour (linear RGB).
        color_a: Vec3,
        /// Second colour (linear RGB).
        color_b: Vec3,
        /// Repetitions per unit of texture coordinate (u, v).
        uv_scale: Vec2,
    },
    /// Lines of `color_b` (width `line_width`, a fraction of a cell) on `color_a`.
    Grid {
        /// Background colour (linear RGB).
        color_a: Vec3,
        /// Line colour (linear RGB).
        color_b: Vec3,
        /// Line width as a fraction of a cell.
        line_width: f32,
        /// Repetitions per unit of texture coordinate (u, v).
        uv_scale: Vec2,
    },
    /// Fractal value noise (sum of `octaves` bilinear-smoothstep lattice noises, each at twice
    /// the frequency and half the amplitude of the last) blending `color_a` into `color_b`.
    Noise {
        /// Colour at noise 0 (linear RGB).
        color_a: Vec3,
        /// Colour at noise 1 (linear RGB).
        color_b: Vec3,
        /// Number of octaves summed.
        octaves: u32,
        /// Seed of the lattice values.
        seed: u32,
        /// Repetitions per unit of texture coordinate (u, v).
        uv_scale: Vec2,
    },
}

/// A decoded bitmap in linear RGB, row 0 at the top of the image.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexture {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Linear RGB, row-major, row 0 = top.
    pub texels: Vec<Vec3>,
    /// Repetitions per unit uv.
    pub uv_scale: Vec2,
}

impl Texture {
    /// The texture's value at `uv`.
    pub fn eval(&self, uv: Vec2) -> Vec3 {
        match self {
            Texture::Constant(c) => *c,
            Texture::Image(img) => img.eval(uv * img.uv_scale),
            Texture::Checker {
                color_a,
                color_b,
                uv_scale,
            } => {
                let p = uv * *uv_scale;
                let parity = (p.x.floor() as i64 + p.y.floor() as i64).rem_euclid(2);
                if parity == 0 { *color_a } else { *color_b }
            }
            Texture::Grid {
                color_a,
                color_b,
                line_width,
                uv_scale,
            } => {
                let p = uv * *uv_scale;
                let f = p - p.floor();
                let h = line_width * 0.5;
                let on_line = f.x < h || f.x > 1.0 - h || f.y < h || f.y > 1.0 - h;
                if on_line { *color_b } else { *color_a }
            }
            Texture::Noise {
                color_a,
                color_b,
                octaves,
                seed,
                uv_scale,
            } => {
                let t = fractal_value_noise(uv * *uv_scale, *octaves, *seed);
                color_a.lerp(*color_b, t)
            }
        }
    }

    /// True when the value does not depend on uv.
    pub fn is_constant(&self) -> bool {
        matches!(self, Texture::Constant(_))
    }
}

impl ImageTexture {
    /// Reads an image file (PNG or JPEG); `srgb` says whether its values are sRGB-encoded
    /// (decoded to linear here) or already linear. Errors name the file.
    pub fn load(path: &std::path::Path, srgb: bool, uv_scale: Vec2) -> Result<Self, AssetError> {
        let bytes = crate::input::read_bytes(path, "PNG or JPEG image", crate::input::BINARY_MAX_BYTES)
            .map_err(|e| AssetError::read("image", e))?;
        let img = image::load_from_memory(&bytes)
            .map_err(|e| AssetError::Malformed(format!("cannot read image {}: {e}", path.display())))?
            .to_rgb32f();
        let decode = |x: f32| if srgb { srgb_to_linear(x) } else { x };
        let texels = img
            .pixels()
            .map(|p| Vec3::new(decode(p[0]), decode(p[1]), decode(p[2])))
            .collect();
        Ok(Self {
            width: img.width(),
            height: img.height(),
            texels,
            uv_scale,
        })
    }

    /// Bilinear lookup with repeat wrapping; texel centres at (i + 0.5) / width.
    pub fn eval(&self, uv: Vec2) -> Vec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        let x = uv.x * w as f32 - 0.5;
        // v = 0 is the bottom of the image, row 0 its top.
        let y = (1.0 - uv.y) * h as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let texel = |i: i64, j: i64| {
            let i = i.rem_euclid(w) as usize;
            let j = j.rem_euclid(h) as usize;
            self.texels[j * self.width as usize + i]
        };
        let (i, j) = (x0 as i64, y0 as i64);
        let top = texel(i, j).lerp(texel(i + 1, j), fx);
        let bottom = texel(i, j + 1).lerp(texel(i + 1, j + 1), fx);
        top.lerp(bottom, fy)
    }
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1): encoded value -> linear.
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Lattice value in [0, 1) from a 32-bit integer hash of (x, y, seed).
fn lattice(x: i32, y: i32, seed: u32) -> f32 {
    let mut h =
        (x as u32).wrapping_mul(0x8da6_b343) ^ (y as u32).wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297a_2d39);
    h ^= h >> 15;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// Value noise in [0, 1]: lattice values blended with a smoothstep.
fn value_noise(p: Vec2, seed: u32) -> f32 {
    let (x0, y0) = (p.x.floor(), p.y.floor());
    let f = p - Vec2::new(x0, y0);
    let s = f * f * (Vec2::splat(3.0) - 2.0 * f);
    let (i, j) = (x0 as i32, y0 as i32);
    let a = lattice(i, j, seed) + (lattice(i + 1, j, seed) - lattice(i, j, seed)) * s.x;
    let b = lattice(i, j + 1, seed) + (lattice(i + 1, j + 1, seed) - lattice(i, j + 1, seed)) * s.x;
    a + (b - a) * s.y
}

/// Normalised sum of octaves of value noise, in [0, 1].
fn fractal_value_noise(p: Vec2, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut norm, mut amp, mut freq) = (0.0, 0.0, 1.0, 1.0);
    for o in 0..octaves.max(1) {
        sum += amp * value_noise(p * freq, seed.wrapping_add(o.wrapping_mul(7919)));
        norm += amp;
        amp *= 0.5;
        freq *= 2.0;
    }
    sum / norm
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn checker_alternates_and_repeats() {
        let (a, b) = (Vec3::ONE, Vec3::ZERO);
        let t = Texture::Checker {
            color_a: a,
            color_b: b,
            uv_scale: Vec2::splat(4.0),
        };
        assert_eq!(t.eval(vec2(0.1, 0.1)), a);
        assert_eq!(t.eval(vec2(0.3, 0.1)), b);
        assert_eq!(t.eval(vec2(0.3, 0.3)), a);
        assert_eq!(t.eval(vec2(-0.1, 0.1)), b);
    }

    #[test]
    fn image_lookup_hits_texel_centres_with_v_up() {
        // 2x2 image: top row red, green; bottom row blue, white.
        let img = ImageTexture {
            width: 2,
            height: 2,
            texels: vec![Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE],
            uv_scale: Vec2::ONE,
        };
        assert_eq!(img.eval(vec2(0.25, 0.75)), Vec3::X);
        assert_eq!(img.eval(vec2(0.75, 0.75)), Vec3::Y);
        assert_eq!(img.eval(vec2(0.25, 0.25)), Vec3::Z);
        let mid = img.eval(vec2(0.5, 0.75));
        assert!((mid - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6);
    }

    #[test]
    fn noise_is_in_range_and_deterministic() {
        for i in 0..200 {
            let p = vec2(i as f32 * 0.37, i as f32 * 0.11);
            let v = fractal_value_noise(p, 4, 3);
            assert!((0.0..=1.0).contains(&v));
            assert_eq!(v, fractal_value_noise(p, 4, 3));
        }
    }
}
