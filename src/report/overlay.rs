//! Overlay images: a frame dimmed to grey with hits, misses and false alarms drawn on top,
//! for looking at what a detector got right and wrong.
//!
//! Colours used by every evaluation: green = a prediction matched to the truth (hit),
//! red = a truth item nobody found (miss), yellow = a prediction with no truth (false
//! alarm), cyan = the truth drawn for reference.

use std::path::Path;

use crate::error::Result;
use crate::image::io::write_png_rgb8;
use crate::math::Vec2;

/// Hit (green).
pub const HIT: [u8; 3] = [40, 220, 60];
/// Miss (red).
pub const MISS: [u8; 3] = [235, 40, 40];
/// False alarm (yellow).
pub const FALSE_ALARM: [u8; 3] = [250, 210, 30];
/// Truth for reference (cyan).
pub const TRUTH: [u8; 3] = [40, 200, 230];

/// An 8-bit RGB canvas.
#[derive(Clone, Debug)]
pub struct Overlay {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// RGB bytes, row-major.
    pub rgb: Vec<u8>,
}

impl Overlay {
    /// The frame `rgb` (8-bit, `width * height * 3`) turned grey and dimmed to 60 %, so marks
    /// stand out.
    pub fn from_rgb(width: usize, height: usize, rgb: &[u8]) -> Self {
        let rgb = rgb
            .chunks_exact(3)
            .flat_map(|p| {
                let g = ((p[0] as u32 * 77 + p[1] as u32 * 150 + p[2] as u32 * 29) >> 8) as f32 * 0.6;
                [g as u8; 3]
            })
            .collect();
        Self { width, height, rgb }
    }

    /// Paints pixel `(x, y)` (ignored outside).
    pub fn pixel(&mut self, x: i64, y: i64, color: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&color);
        }
    }

    /// Paints every pixel whose flag is set.
    pub fn mask(&mut self, flags: &[bool], color: [u8; 3]) {
        for (i, _) in flags.iter().enumerate().filter(|(_, f)| **f) {
            self.rgb[3 * i..3 * i + 3].copy_from_slice(&color);
        }
    }

    /// A line from `a` to `b` (pixels, pixel centre `(0, 0)` at the top-left), one pixel wide.
    pub fn line(&mut self, a: Vec2, b: Vec2, color: [u8; 3]) {
        let (x0, y0, x1, y1) = (a.x, a.y, b.x, b.y);
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).clamp(1, 100_000);
        for i in 0..=n {
            let t = i as f32 / n as f32;
            self.pixel(
                (x0 + t * (x1 - x0)).round() as i64,
                (y0 + t * (y1 - y0)).round() as i64,
                color,
            );
        }
    }

    /// A circle outline of `radius_px` around `centre` (pixels).
    pub fn circle(&mut self, centre: Vec2, radius_px: f32, color: [u8; 3]) {
        let (x, y) = (centre.x, centre.y);
        let n = ((radius_px * 8.0).ceil() as usize).clamp(8, 4096);
        for i in 0..n {
            let a = i as f32 / n as f32 * std::f32::consts::TAU;
            self.pixel(
                (x + radius_px * a.cos()).round() as i64,
                (y + radius_px * a.sin()).round() as i64,
                color,
            );
        }
    }

    /// A plus-shaped cross of half-size `arm_px` at `centre` (pixels).
    pub fn cross(&mut self, centre: Vec2, arm_px: f32, color: [u8; 3]) {
        let (x, y) = (centre.x, centre.y);
        self.line(Vec2::new(x - arm_px, y), Vec2::new(x + arm_px, y), color);
        self.line(Vec2::new(x, y - arm_px), Vec2::new(x, y + arm_px), color);
    }

    /// The infinite line `x cos(theta) + y sin(theta) = rho`, clipped to the image.
    pub fn hough_line(&mut self, rho_px: f32, theta_rad: f32, color: [u8; 3]) {
        let (c, s) = (theta_rad.cos(), theta_rad.sin());
        let (w, h) = (self.width as f32, self.height as f32);
        if s.abs() > c.abs() {
            self.line(
                Vec2::new(0.0, rho_px / s),
                Vec2::new(w - 1.0, (rho_px - c * (w - 1.0)) / s),
                color,
            );
        } else {
            self.line(
                Vec2::new(rho_px / c, 0.0),
                Vec2::new((rho_px - s * (h - 1.0)) / c, h - 1.0),
                color,
            );
        }
    }

    /// Writes the canvas as a PNG, atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        write_png_rgb8(path, self.width as u32, self.height as u32, &self.rgb)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_land_on_the_pixels_they_name() {
        let mut o = Overlay::from_rgb(9, 9, &[255u8; 9 * 9 * 3]);
        assert_eq!(o.rgb[0], 153, "white dimmed to 60 %");
        o.cross(Vec2::new(4.0, 4.0), 2.0, HIT);
        assert_eq!(&o.rgb[3 * (4 * 9 + 2)..3 * (4 * 9 + 2) + 3], &HIT);
        assert_eq!(&o.rgb[3 * (6 * 9 + 4)..3 * (6 * 9 + 4) + 3], &HIT);
        o.hough_line(3.0, 0.0, MISS); // the column x = 3
        assert!((0..9).all(|y| o.rgb[3 * (y * 9 + 3)] == MISS[0]));
        o.pixel(-1, 20, MISS); // outside: ignored
    }
}
