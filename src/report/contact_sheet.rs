//! Ground-truth contact sheet: one frame's image and label channels side by side in a single
//! RGB8 picture, for a person to check at a glance that the labels line up with the render.
//!
//! Layout (all sizes in pixels, `W` x `H` being one frame's size):
//!
//! ```text
//! +--------------------------- title strip (TITLE_PX) ---------------------------+
//! | caption (CAPTION_PX)   |gap| caption                |gap| caption            |
//! | image                  |   | depth_z                |   | normals            |
//! | caption                |   | caption                |   | caption            |
//! | instances              |   | flow                   |   | labels             |
//! +-------------------------------------------------------------------------------+
//! ```
//!
//! Each tile is exactly `W` x `H` with the frame's pixel (0, 0) at its top-left corner, and all
//! drawing is clipped to its tile. Text is drawn with plotters' bitmap backend and the DejaVu
//! Sans font that [`crate::report::plot`] registers; if the font cannot be loaded the sheet is
//! still drawn, without text.

use glam::Vec3;
use plotters::prelude::{BitMapBackend, IntoDrawingArea, IntoFont, RGBColor, TextStyle};

/// Height of the caption strip above each tile, pixels.
pub const CAPTION_PX: u32 = 16;
/// Height of the title strip at the top of the sheet, pixels.
pub const TITLE_PX: u32 = 20;
/// Width of the gap between tile columns, pixels (drawn in the strip colour).
pub const GAP_PX: u32 = 2;
/// Tiles per row; the sheet has two rows.
const COLS: u32 = 3;
/// Colour of the title and caption strips and the gaps.
const STRIP: [u8; 3] = [32, 32, 32];
/// Colour of the text on the strips.
const TEXT: RGBColor = RGBColor(235, 235, 235);
/// Colour of the line segments on the labels tile.
pub const LINE_COLOR: [u8; 3] = [255, 255, 0];
/// Colour of a visible keypoint's cross on the labels tile.
pub const VISIBLE_COLOR: [u8; 3] = [0, 255, 0];
/// Colour of an occluded keypoint's cross on the labels tile.
pub const OCCLUDED_COLOR: [u8; 3] = [255, 0, 0];
/// Factor the image is multiplied by under the labels, so that the overlays stand out.
const DIM: f32 = 0.6;
/// Grey level of the farthest finite depth (the nearest is 255; background is 0).
const FAR_GREY: f32 = 40.0;

/// One frame's image and ground truth, all row-major with `width * height` pixels.
///
/// Every per-pixel slice other than `image_rgb8` may also be empty, meaning "not available":
/// its tile is then left black and its caption says "n/a".
#[derive(Clone, Copy, Debug)]
pub struct SheetInputs<'a> {
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Developed sRGB image, RGB8, `3 * width * height` bytes.
    pub image_rgb8: &'a [u8],
    /// Camera-space depth z, metres; non-finite (`+inf`) is background.
    pub depth_z: &'a [f32],
    /// Unit surface normal in the OpenCV camera frame (x right, y down, z forward); zero (or
    /// non-finite) is background.
    pub normal_camera: &'a [Vec3],
    /// Instance id per pixel; 0 is background.
    pub instance_id: &'a [u32],
    /// Forward optical flow, x component, pixels; may hold NaN (unknown).
    pub flow_u: &'a [f32],
    /// Forward optical flow, y component (down), pixels; may hold NaN (unknown).
    pub flow_v: &'a [f32],
    /// Visible boxes `[x_min, y_min, x_max, y_max]` on pixel edges in camsim coordinates (the
    /// centre of the top-left pixel is (0, 0), so the image spans [-0.5, W - 0.5]), with the
    /// instance id that picks the outline colour (same palette as the instances tile).
    pub boxes: &'a [([f32; 4], u32)],
    /// Keypoints in camsim pixel coordinates (centre convention), with a visible flag.
    pub keypoints: &'a [([f32; 2], bool)],
    /// Visible line segments, endpoints in camsim pixel coordinates (centre convention).
    pub lines: &'a [[[f32; 2]; 2]],
}

/// Size `(width, height)` in pixels of the sheet for `width` x `height` frames:
/// `3 * width + 2 * GAP_PX` by `TITLE_PX + 2 * (CAPTION_PX + height)`.
pub fn sheet_size(width: u32, height: u32) -> (u32, u32) {
    (COLS * width + (COLS - 1) * GAP_PX, TITLE_PX + 2 * (CAPTION_PX + height))
}

/// Sheet pixel `(x, y)` of the top-left corner of tile `index` (row-major: 0 image, 1 depth,
/// 2 normals, 3 instances, 4 flow, 5 labels) for `width` x `height` frames. Its caption strip
/// is the `CAPTION_PX` rows just above.
pub fn tile_origin(width: u32, height: u32, index: u32) -> (u32, u32) {
    let (col, row) = (index % COLS, index / COLS);
    (
        col * (width + GAP_PX),
        TITLE_PX + row * (CAPTION_PX + height) + CAPTION_PX,
    )
}

/// Composes the contact sheet of one frame, with `title` in the top strip. Returns the sheet's
/// width, height (pixels, see [`sheet_size`]) and its row-major RGB8 pixels.
///
/// Tiles: the image; depth z (nearest finite depth white, farthest dark grey, background
/// black, the finite range printed in metres); normals as `0.5 * (n * (1, -1, -1) + 1)`, i.e.
/// +x (right) red, +y up green and towards the camera blue (the usual normal-map colours, a
/// surface facing the camera is (128, 128, 255)); instances (see [`instance_color`]); forward
/// flow in the Middlebury colour wheel (see [`flow_color`]) normalised by the largest finite
/// flow magnitude, which is printed in pixels (unknown flow black); labels: the image dimmed,
/// with 1 px box outlines in the instance colour, 1 px yellow line segments and 5 x 5 px
/// crosses at the keypoints (green visible, red occluded).
///
/// # Panics
/// If `image_rgb8` does not hold `3 * width * height` bytes, or a per-pixel slice is neither
/// empty nor `width * height` long.
pub fn contact_sheet(inputs: &SheetInputs, title: &str) -> (u32, u32, Vec<u8>) {
    let (w, h) = (inputs.width, inputs.height);
    let n = w as usize * h as usize;
    assert_eq!(
        inputs.image_rgb8.len(),
        3 * n,
        "contact sheet: image_rgb8 is not 3 * width * height bytes"
    );
    let depth = channel(inputs.depth_z, n, "depth_z");
    let normals = channel(inputs.normal_camera, n, "normal_camera");
    let ids = channel(inputs.instance_id, n, "instance_id");
    let flow = channel(inputs.flow_u, n, "flow_u").zip(channel(inputs.flow_v, n, "flow_v"));
    let (sw, sh) = sheet_size(w, h);
    let mut sheet = Sheet {
        w: sw,
        buf: STRIP.repeat(sw as usize * sh as usize),
    };
    let mut captions: [String; 6] = Default::default();
    let image = |i: usize| -> [u8; 3] { inputs.image_rgb8[3 * i..3 * i + 3].try_into().unwrap() };

    for index in 1..5 {
        sheet.tile(index, w, h).fill(|_| [0; 3]); // what stays black when a channel is missing
    }
    sheet.tile(0, w, h).fill(image);
    captions[0] = "image".into();

    captions[1] = "depth_z (m, near bright)".into();
    if let Some(z) = depth {
        let (lo, hi) = z
            .iter()
            .filter(|d| d.is_finite())
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &d| {
                (lo.min(d), hi.max(d))
            });
        let scale = if hi > lo { (255.0 - FAR_GREY) / (hi - lo) } else { 0.0 };
        sheet.tile(1, w, h).fill(|i| {
            let g = if z[i].is_finite() {
                (255.0 - (z[i] - lo) * scale).round() as u8
            } else {
                0
            };
            [g; 3]
        });
        captions[1] += &if lo <= hi {
            format!(" {lo:.2}..{hi:.2}")
        } else {
            " none finite".into()
        };
    } else {
        captions[1] += " n/a";
    }

    captions[2] = "normals (camera: x red, y up green, -z blue)".into();
    match normals {
        Some(nrm) => sheet.tile(2, w, h).fill(|i| normal_color(nrm[i])),
        None => captions[2] += " n/a",
    }

    captions[3] = "instances".into();
    match ids {
        Some(ids) => sheet.tile(3, w, h).fill(|i| instance_color(ids[i])),
        None => captions[3] += " n/a",
    }

    captions[4] = "flow (Middlebury colour wheel)".into();
    if let Some((fu, fv)) = flow {
        let max = fu
            .iter()
            .zip(fv)
            .map(|(u, v)| u.hypot(*v))
            .filter(|m| m.is_finite())
            .fold(0.0f32, f32::max);
        let inv = if max > 0.0 { 1.0 / max } else { 0.0 };
        sheet.tile(4, w, h).fill(|i| flow_color(fu[i] * inv, fv[i] * inv));
        captions[4] += &format!(" max {max:.2} px");
    } else {
        captions[4] += " n/a";
    }

    captions[5] = "labels (kp green vis, red occ)".into();
    let mut tile = sheet.tile(5, w, h);
    tile.fill(|i| image(i).map(|c| (c as f32 * DIM).round() as u8));
    for &(b, id) in inputs.boxes {
        tile.outline(b, instance_color(id));
    }
    for &[a, b] in inputs.lines {
        tile.line(a, b, LINE_COLOR);
    }
    for &(p, visible) in inputs.keypoints {
        tile.cross(p, if visible { VISIBLE_COLOR } else { OCCLUDED_COLOR });
    }

    sheet.text((0, 0), (sw, TITLE_PX), title, 14.0);
    for (index, caption) in (0..).zip(&captions) {
        let (x, y) = tile_origin(w, h, index);
        sheet.text((x, y - CAPTION_PX), (w, CAPTION_PX), caption, 12.0);
    }
    (sw, sh, sheet.buf)
}

/// `s` if it holds `n` items, `None` if it is empty; panics otherwise.
fn channel<'a, T>(s: &'a [T], n: usize, name: &str) -> Option<&'a [T]> {
    assert!(
        s.is_empty() || s.len() == n,
        "contact sheet: {name} has {} pixels, not {n}",
        s.len()
    );
    (!s.is_empty()).then_some(s)
}

/// Colour of an OpenCV camera-frame normal: `0.5 * (n * (1, -1, -1) + 1)` scaled to 0..=255,
/// so +x (right) is red, +y up is green and towards the camera is blue. Zero or non-finite
/// normals (background) are black.
pub fn normal_color(n: Vec3) -> [u8; 3] {
    if n == Vec3::ZERO || !n.is_finite() {
        return [0; 3];
    }
    let c = (n * Vec3::new(1.0, -1.0, -1.0) + 1.0) * 127.5;
    [c.x, c.y, c.z].map(|v| v.round().clamp(0.0, 255.0) as u8)
}

/// Deterministic colour of instance `id`: black for 0 (background), otherwise a saturated,
/// bright colour from a hash of the id (hue uniform, saturation 0.55..1, value 0.75..1), so that
/// neighbouring ids look different.
pub fn instance_color(id: u32) -> [u8; 3] {
    if id == 0 {
        return [0; 3];
    }
    // "lowbias32" integer hash (C. Wellons).
    let mut x = id;
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    let hue = (x & 0xffff) as f32 / 65536.0 * 6.0;
    let s = 0.55 + 0.45 * ((x >> 16) & 0xff) as f32 / 255.0;
    let v = 0.75 + 0.25 * (x >> 24) as f32 / 255.0;
    let f = hue.fract();
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    let rgb = match hue as u32 {
        0 => [v, t, p],
        1 => [q, v, p],
        2 => [p, v, t],
        3 => [p, q, v],
        4 => [t, p, v],
        _ => [v, p, q],
    };
    rgb.map(|c| (c * 255.0).round() as u8)
}

/// Number of hues per segment of the Middlebury colour wheel: red-yellow, yellow-green,
/// green-cyan, cyan-blue, blue-magenta, magenta-red (Baker et al. 2011, `flowToColor`).
const SEGMENTS: [u32; 6] = [15, 6, 4, 11, 13, 6];
/// Number of hues in the wheel.
const NCOLS: usize = 55;
/// The Middlebury colour wheel, as `makeColorWheel` / flow_vis build it.
const WHEEL: [[u8; 3]; NCOLS] = wheel();

const fn wheel() -> [[u8; 3]; NCOLS] {
    let mut w = [[0u8; 3]; NCOLS];
    let mut k = 0;
    let mut seg = 0;
    while seg < 6 {
        let n = SEGMENTS[seg];
        let mut i = 0;
        while i < n {
            let up = (255 * i / n) as u8;
            let down = 255 - up;
            w[k] = match seg {
                0 => [255, up, 0],
                1 => [down, 255, 0],
                2 => [0, 255, up],
                3 => [0, down, 255],
                4 => [up, 0, 255],
                _ => [255, 0, down],
            };
            k += 1;
            i += 1;
        }
        seg += 1;
    }
    w
}

/// Middlebury colour (Baker et al. 2011, as `computeColor` / flow_vis) of a flow vector already
/// divided by the largest magnitude, `(u, v)` in pixels with v down: the hue gives the
/// direction (right red, down yellow-orange, left cyan-blue, up blue-violet), the saturation
/// the magnitude (zero flow white, magnitude 1 fully saturated; beyond 1 darkened by 0.75).
/// Non-finite flow (unknown) is black.
pub fn flow_color(u: f32, v: f32) -> [u8; 3] {
    if !(u.is_finite() && v.is_finite()) {
        return [0; 3];
    }
    let rad = u.hypot(v);
    let a = (-v).atan2(-u) / std::f32::consts::PI;
    let fk = (a + 1.0) * 0.5 * (NCOLS - 1) as f32;
    let k0 = (fk.floor() as usize).min(NCOLS - 1);
    let k1 = (k0 + 1) % NCOLS;
    let f = fk - k0 as f32;
    std::array::from_fn(|c| {
        let col = ((1.0 - f) * WHEEL[k0][c] as f32 + f * WHEEL[k1][c] as f32) / 255.0;
        // The 1e-5 slack keeps the largest vector, divided by its own magnitude, saturated rather
        // than darkened when the division rounds up (flow_vis adds the same epsilon).
        let col = if rad <= 1.0 + 1e-5 {
            1.0 - rad.min(1.0) * (1.0 - col)
        } else {
            col * 0.75
        };
        (255.0 * col).floor().clamp(0.0, 255.0) as u8
    })
}

/// The sheet's pixels, RGB8 row-major, `w` pixels a row.
struct Sheet {
    w: u32,
    buf: Vec<u8>,
}

impl Sheet {
    /// Drawing view of tile `index` for `w` x `h` frames.
    fn tile(&mut self, index: u32, w: u32, h: u32) -> Tile<'_> {
        let (x0, y0) = tile_origin(w, h, index);
        Tile {
            sheet: self,
            x0,
            y0,
            w,
            h,
        }
    }

    /// Draws `text` (font size `px`, pixels; keep it even: plotters 0.3.7's ab_glyph backend
    /// truncates `px / 2 + glyph top` towards zero, so with odd sizes the tall glyphs drop 1 px
    /// below the short ones) left-aligned on the strip at `(x, y)` of size `(w, h)`, clipped to
    /// the strip; draws nothing if the font cannot be loaded.
    fn text(&mut self, (x, y): (u32, u32), (w, h): (u32, u32), text: &str, px: f64) {
        if w == 0 || h == 0 || text.is_empty() || crate::report::plot::font().is_err() {
            return;
        }
        // plotters only clips to its buffer's edges, so draw into a strip-sized buffer.
        let mut strip = STRIP.repeat(w as usize * h as usize);
        {
            let area = BitMapBackend::with_buffer(&mut strip, (w, h)).into_drawing_area();
            let style = TextStyle::from(("sans-serif", px).into_font()).color(&TEXT);
            // plotters puts the baseline `px / 2` below `top`; centre the text in the strip.
            let top = (h as f64 / 2.0 - 0.15 * px - 1.0).round() as i32;
            if area
                .draw_text(text, &style, (3, top))
                .and_then(|()| area.present())
                .is_err()
            {
                return;
            }
        }
        let row = 3 * w as usize;
        for (r, src) in strip.chunks_exact(row).enumerate() {
            let start = 3 * ((y as usize + r) * self.w as usize + x as usize);
            self.buf[start..start + row].copy_from_slice(src);
        }
    }
}

/// A `w` x `h` tile of the sheet with its top-left corner at sheet pixel `(x0, y0)`; drawing is
/// clipped to it.
struct Tile<'s> {
    sheet: &'s mut Sheet,
    x0: u32,
    y0: u32,
    w: u32,
    h: u32,
}

impl Tile<'_> {
    /// Sets every pixel to `color(i)`, `i` being the row-major frame pixel index.
    fn fill(&mut self, mut color: impl FnMut(usize) -> [u8; 3]) {
        let (w, sw) = (self.w as usize, self.sheet.w as usize);
        for y in 0..self.h as usize {
            let start = 3 * ((self.y0 as usize + y) * sw + self.x0 as usize);
            let row = &mut self.sheet.buf[start..start + 3 * w];
            for (x, px) in row.chunks_exact_mut(3).enumerate() {
                px.copy_from_slice(&color(y * w + x));
            }
        }
    }

    /// Sets frame pixel `(x, y)` to `c` if it lies in the tile.
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if (0..self.w as i64).contains(&x) && (0..self.h as i64).contains(&y) {
            let i = 3 * ((self.y0 as usize + y as usize) * self.sheet.w as usize + self.x0 as usize + x as usize);
            self.sheet.buf[i..i + 3].copy_from_slice(&c);
        }
    }

    /// 1 px outline of the box `[x_min, y_min, x_max, y_max]` (pixel edges, centre convention):
    /// on the first and last pixel rows and columns the box covers.
    fn outline(&mut self, [x0, y0, x1, y1]: [f32; 4], c: [u8; 3]) {
        if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) {
            return;
        }
        // Pixel i spans [i - 0.5, i + 0.5]; the edge pixels are those just inside the edges.
        let (w, h) = (self.w as i64, self.h as i64);
        let first = |e: f32, n: i64| ((e + 0.5).floor() as i64).clamp(-1, n);
        let last = |e: f32, n: i64| ((e - 0.5).ceil() as i64).clamp(-1, n);
        let (l, t) = (first(x0, w), first(y0, h));
        let (r, b) = (last(x1, w).max(l), last(y1, h).max(t));
        for x in l..=r {
            self.put(x, t, c);
            self.put(x, b, c);
        }
        for y in t..=b {
            self.put(l, y, c);
            self.put(r, y, c);
        }
    }

    /// 1 px line from `a` to `b` (pixel coordinates, centre convention), by DDA over the part of
    /// the segment inside the tile.
    fn line(&mut self, a: [f32; 2], b: [f32; 2], c: [u8; 3]) {
        let Some((a, b)) = clip_segment(a, b, self.w as f32 - 0.5, self.h as f32 - 0.5) else {
            return;
        };
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let steps = dx.abs().max(dy.abs()).ceil().max(1.0) as u32;
        for i in 0..=steps {
            let t = i as f32 / steps as f32;
            self.put(pixel(a[0] + t * dx), pixel(a[1] + t * dy), c);
        }
    }

    /// 5 x 5 px "+" cross centred on the pixel holding `p` (pixel coordinates, centre
    /// convention).
    fn cross(&mut self, p: [f32; 2], c: [u8; 3]) {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return;
        }
        let (x, y) = (pixel(p[0]), pixel(p[1]));
        for d in -2..=2 {
            self.put(x + d, y, c);
            self.put(x, y + d, c);
        }
    }
}

/// Index of the pixel holding coordinate `v` (centre convention: pixel i spans [i - 0.5, i + 0.5)).
fn pixel(v: f32) -> i64 {
    (v + 0.5).floor() as i64
}

/// Liang-Barsky clip of segment `a`-`b` to `[-0.5, x_max] x [-0.5, y_max]`; `None` if it misses
/// or is not finite.
fn clip_segment(a: [f32; 2], b: [f32; 2], x_max: f32, y_max: f32) -> Option<([f32; 2], [f32; 2])> {
    if !a.iter().chain(&b).all(|v| v.is_finite()) {
        return None;
    }
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-d[0], a[0] + 0.5),
        (d[0], x_max - a[0]),
        (-d[1], a[1] + 0.5),
        (d[1], y_max - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    (t0 <= t1).then(|| {
        let at = |t: f32| [a[0] + t * d[0], a[1] + t * d[1]];
        (at(t0), at(t1))
    })
}

#[cfg(test)]
#[path = "contact_sheet_tests.rs"]
mod tests;
