//! COCO run-length encoding (RLE) of binary masks, bit-exact with pycocotools' `maskApi.c`
//! (the reference implementation of the cocodataset.org "RLE" segmentation format).
//!
//! ## Conventions
//!
//! - A mask is `height x width` pixels. Masks passed in or returned as `&[bool]` / `Vec<bool>`
//!   are **row-major** with row 0 on top (camsim's image layout).
//! - The runs walk the mask in **column-major** (Fortran) order: down column 0, then down
//!   column 1, ... Pixel (column `x`, row `y`) has run index `x * height + y`.
//! - `counts` alternates zeros and ones and **starts with the count of zeros** (0 when the
//!   first pixel is set). [`Rle::from_mask`] produces the canonical form of `rleEncode`: no
//!   zero-length run except possibly the first, and the last run ends at the last pixel.
//! - The compressed string form ([`Rle::to_string_counts`], [`Rle::from_string_counts`]) is
//!   `rleToString` / `rleFrString`: each count, minus the count two places before it for index
//!   `i > 2` (sic: not `i >= 2`), is written as little-endian 5-bit groups, bit 5 set on every
//!   group but the last, the last group's bit 4 the sign, each group offset by 48 (`'0'`).
//! - Boxes ([`Rle::bbox`]) are COCO `[x, y, w, h]` in COCO's continuous coordinates (the
//!   top-left *corner* of the image is (0, 0), pixel column `i` covers `[i, i + 1]`):
//!   `[x_min_col, y_min_row, x_max_col - x_min_col + 1, y_max_row - y_min_row + 1]`, exactly
//!   pycocotools' `mask.toBbox`, and `[0, 0, 0, 0]` for an empty mask.
//!
//! Masks must have fewer than 2^32 pixels (counts are `u32`, as in `maskApi.c`).

use crate::error::{Error, Result};
use std::collections::{BTreeMap, HashMap};

/// A binary mask run-length encoded as in COCO / pycocotools (see the module docs for the
/// run order and the string form).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rle {
    /// Mask height, pixels (COCO `size[0]`).
    pub height: u32,
    /// Mask width, pixels (COCO `size[1]`).
    pub width: u32,
    /// Alternating run lengths in column-major order, starting with a run of zeros.
    pub counts: Vec<u32>,
}

/// `width * height` as `usize`, panicking (a programming error) when it has 2^32 pixels or more.
fn pixel_count(width: u32, height: u32) -> usize {
    let n = width as u64 * height as u64;
    assert!(
        n <= u32::MAX as u64,
        "mask of {width} x {height} pixels is too large for COCO RLE"
    );
    n as usize
}

impl Rle {
    /// Encodes a row-major mask (`mask[y * width + x]`, row 0 on top) as `rleEncode` does.
    ///
    /// Panics if `mask.len() != width * height` (a programming error).
    pub fn from_mask(width: u32, height: u32, mask: &[bool]) -> Rle {
        assert_eq!(
            mask.len(),
            pixel_count(width, height),
            "mask length must be width * height"
        );
        Self::from_fn(width, height, |i| mask[i])
    }

    /// Encodes the mask whose pixel at row-major index `i = y * width + x` is `mask(i)`, as
    /// `rleEncode` does. `mask` is called once per pixel, in column-major order.
    pub fn from_fn(width: u32, height: u32, mask: impl Fn(usize) -> bool) -> Rle {
        pixel_count(width, height);
        let (w, h) = (width as usize, height as usize);
        let mut counts = Vec::new();
        let (mut previous, mut run) = (false, 0u32);
        for x in 0..w {
            for y in 0..h {
                let v = mask(y * w + x);
                if v != previous {
                    counts.push(run);
                    run = 0;
                    previous = v;
                }
                run += 1;
            }
        }
        counts.push(run);
        Rle { height, width, counts }
    }

    /// Decodes to a row-major mask (`width * height` values, row 0 on top), as `rleDecode`.
    /// Runs past the last pixel (only possible in a hand-built, inconsistent `Rle`) are ignored.
    pub fn to_mask(&self) -> Vec<bool> {
        let n = self.width as usize * self.height as usize;
        let mut mask = vec![false; n];
        let h = self.height as usize;
        for (start, end) in self.one_runs() {
            let end = (end as usize).min(n);
            for k in (start as usize).min(end)..end {
                mask[(k % h) * self.width as usize + k / h] = true;
            }
        }
        mask
    }

    /// The number of set pixels (`rleArea`).
    pub fn area(&self) -> u64 {
        self.counts.iter().skip(1).step_by(2).map(|&c| c as u64).sum()
    }

    /// The mask's box, COCO `[x, y, w, h]` in COCO continuous coordinates (pixel units, image
    /// corner at the origin): `rleToBbox` (pycocotools `mask.toBbox`), `[0, 0, 0, 0]` if empty.
    pub fn bbox(&self) -> [f64; 4] {
        let (h, w) = (self.height as u64, self.width as u64);
        let m = self.counts.len() / 2 * 2;
        if m == 0 || h == 0 || w == 0 {
            return [0.0; 4];
        }
        let (mut xs, mut ys, mut xe, mut ye) = (w, h, 0u64, 0u64);
        let (mut cc, mut xp) = (0u64, 0u64);
        for (j, &c) in self.counts[..m].iter().enumerate() {
            cc += c as u64;
            // maskApi.c: `t = cc - j % 2`; saturate where a hand-built Rle has a leading 0 ones run.
            let t = cc.saturating_sub(j as u64 % 2);
            let (y, x) = (t % h, t / h);
            if j % 2 == 0 {
                xp = x;
            } else if xp < x {
                // A run of ones crossing a column boundary spans every row.
                ys = 0;
                ye = h - 1;
            }
            xs = xs.min(x);
            xe = xe.max(x);
            ys = ys.min(y);
            ye = ye.max(y);
        }
        [xs as f64, ys as f64, (xe - xs + 1) as f64, (ye - ys + 1) as f64]
    }

    /// The compressed COCO counts string (`rleToString`; what pycocotools' `mask.encode` puts in
    /// `counts`, as text). Only the characters `'0'..='o'` (ASCII 48..=111) occur.
    pub fn to_string_counts(&self) -> String {
        let mut s = String::with_capacity(self.counts.len() * 2);
        for (i, &c) in self.counts.iter().enumerate() {
            let mut x = c as i64;
            if i > 2 {
                x -= self.counts[i - 2] as i64;
            }
            loop {
                let mut group = (x & 0x1f) as u8;
                x >>= 5; // arithmetic shift, as on C's signed long
                let more = if group & 0x10 != 0 { x != -1 } else { x != 0 };
                if more {
                    group |= 0x20;
                }
                s.push((group + 48) as char);
                if !more {
                    break;
                }
            }
        }
        s
    }

    /// Parses a compressed COCO counts string (`rleFrString`) for a `height x width` mask
    /// (argument order as COCO's `size: [h, w]`).
    ///
    /// Errors (never panics) on a character outside `'0'..='o'`, a string that ends inside a
    /// count, a count that is negative or above `u32::MAX`, or counts that do not sum to
    /// `height * width`; the message says which and where (0-based byte offset).
    pub fn from_string_counts(height: u32, width: u32, s: &str) -> Result<Rle> {
        let bad = |msg: String| Error::Usage(format!("COCO RLE counts string: {msg}"));
        let bytes = s.as_bytes();
        let mut counts: Vec<u32> = Vec::with_capacity(bytes.len());
        let mut p = 0;
        while p < bytes.len() {
            let start = p;
            let (mut x, mut k) = (0i64, 0u32);
            loop {
                let Some(&b) = bytes.get(p) else {
                    return Err(bad(format!("ends inside the count that starts at byte {start}")));
                };
                if !(48..=111).contains(&b) {
                    let ch = s[p..].chars().next().unwrap_or('?');
                    return Err(bad(format!(
                        "invalid character {ch:?} at byte {p} (expected '0'..='o')"
                    )));
                }
                if k >= 12 {
                    return Err(bad(format!("the count that starts at byte {start} is too long")));
                }
                let c = (b - 48) as i64;
                x |= (c & 0x1f) << (5 * k);
                p += 1;
                k += 1;
                if c & 0x20 == 0 {
                    if c & 0x10 != 0 {
                        x |= -1i64 << (5 * k);
                    }
                    break;
                }
            }
            let m = counts.len();
            if m > 2 {
                x += counts[m - 2] as i64;
            }
            let count = u32::try_from(x).map_err(|_| {
                bad(format!(
                    "count {m} (starting at byte {start}) is {x}, outside 0..={}",
                    u32::MAX
                ))
            })?;
            counts.push(count);
        }
        let sum: u64 = counts.iter().map(|&c| c as u64).sum();
        let n = height as u64 * width as u64;
        if sum != n {
            return Err(bad(format!(
                "the counts sum to {sum} pixels but the mask is {height} x {width} = {n} pixels"
            )));
        }
        Ok(Rle { height, width, counts })
    }

    /// Intersection over union of the two masks (`rleIou` with `iscrowd = 0`): 0 when they do
    /// not overlap (including both empty), and -1 when their sizes differ (pycocotools'
    /// convention).
    pub fn iou(&self, other: &Rle) -> f64 {
        if self.height != other.height || self.width != other.width {
            return -1.0;
        }
        let a: Vec<(u64, u64)> = self.one_runs().collect();
        let b: Vec<(u64, u64)> = other.one_runs().collect();
        let (mut i, mut j, mut inter) = (0, 0, 0u64);
        while i < a.len() && j < b.len() {
            let lo = a[i].0.max(b[j].0);
            let hi = a[i].1.min(b[j].1);
            inter += hi.saturating_sub(lo);
            if a[i].1 < b[j].1 {
                i += 1;
            } else {
                j += 1;
            }
        }
        if inter == 0 {
            return 0.0;
        }
        inter as f64 / (self.area() + other.area() - inter) as f64
    }

    /// The runs of ones as half-open column-major index ranges `[start, end)`, in order.
    fn one_runs(&self) -> impl Iterator<Item = (u64, u64)> + '_ {
        let mut pos = 0u64;
        self.counts.iter().enumerate().filter_map(move |(j, &c)| {
            let start = pos;
            pos += c as u64;
            (j % 2 == 1 && c > 0).then_some((start, pos))
        })
    }
}

/// The RLE of every instance in a row-major instance-id map (`instance_id[y * width + x]`,
/// 0 = background, which gets no entry), built in one column-major pass. Each value equals
/// `Rle::from_mask(width, height, &mask_of_that_id)`.
///
/// Panics if `instance_id.len() != width * height` (a programming error).
pub fn masks_by_instance(width: u32, height: u32, instance_id: &[u32]) -> BTreeMap<u32, Rle> {
    assert_eq!(
        instance_id.len(),
        pixel_count(width, height),
        "instance map length must be width * height"
    );
    let (w, h) = (width as usize, height as usize);
    // Per instance: counts so far, and the column-major index just past its last set pixel.
    let mut slot: HashMap<u32, usize> = HashMap::new();
    let mut building: Vec<(u32, Vec<u32>, u64)> = Vec::new();
    let mut last: Option<(u32, usize)> = None;
    for x in 0..w {
        for y in 0..h {
            let id = instance_id[y * w + x];
            if id == 0 {
                continue;
            }
            let k = (x * h + y) as u64;
            let s = match last {
                Some((last_id, s)) if last_id == id => s,
                _ => {
                    let s = *slot.entry(id).or_insert_with(|| {
                        building.push((id, Vec::new(), 0));
                        building.len() - 1
                    });
                    last = Some((id, s));
                    s
                }
            };
            let (_, counts, covered) = &mut building[s];
            match counts.last_mut() {
                Some(run) if *covered == k => *run += 1,
                _ => {
                    counts.push((k - *covered) as u32);
                    counts.push(1);
                }
            }
            *covered = k + 1;
        }
    }
    let n = (w * h) as u64;
    building
        .into_iter()
        .map(|(id, mut counts, covered)| {
            if covered < n {
                counts.push((n - covered) as u32);
            }
            (id, Rle { height, width, counts })
        })
        .collect()
}

#[cfg(test)]
#[path = "rle_tests.rs"]
mod tests;
