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
mod tests {
    use super::*;

    /// Row strings ("0101") to a row-major mask and its (width, height).
    fn mask_from_rows(rows: &[&str]) -> (u32, u32, Vec<bool>) {
        let m: Vec<bool> = rows.iter().flat_map(|r| r.chars().map(|c| c == '1')).collect();
        (rows[0].len() as u32, rows.len() as u32, m)
    }

    /// A row-major mask from a predicate on (x, y).
    fn mask_from(w: u32, h: u32, f: impl Fn(i64, i64) -> bool) -> Vec<bool> {
        (0..h as i64)
            .flat_map(|y| (0..w as i64).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect()
    }

    /// Deterministic pseudo-random numbers (64-bit LCG, high bits).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self, n: u32) -> u32 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 33) % n as u64) as u32
        }
    }

    /// Extents of a row-major mask as a COCO box, computed directly from the pixels.
    fn extents(w: u32, h: u32, m: &[bool]) -> [f64; 4] {
        let set: Vec<(u32, u32)> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| m[(y * w + x) as usize])
            .collect();
        if set.is_empty() {
            return [0.0; 4];
        }
        let x0 = set.iter().map(|p| p.0).min().unwrap();
        let x1 = set.iter().map(|p| p.0).max().unwrap();
        let y0 = set.iter().map(|p| p.1).min().unwrap();
        let y1 = set.iter().map(|p| p.1).max().unwrap();
        [x0 as f64, y0 as f64, (x1 - x0 + 1) as f64, (y1 - y0 + 1) as f64]
    }

    #[test]
    fn hand_derived_3x2_vector() {
        // Rows "010" / "011". Column-major pixels: col 0 = 0,0; col 1 = 1,1; col 2 = 0,1, so the
        // runs are 2 zeros, 2 ones, 1 zero, 1 one. String: 2 -> '2', 2 -> '2', 1 -> '1'; for
        // i = 3 the value is 1 - counts[1] = -1: low 5 bits 31, no more groups, 31 + 48 = 'O'.
        let (w, h, m) = mask_from_rows(&["010", "011"]);
        let rle = Rle::from_mask(w, h, &m);
        assert_eq!(rle.counts, vec![2, 2, 1, 1]);
        assert_eq!(rle.to_string_counts(), "221O");
        assert_eq!(rle.area(), 3);
        assert_eq!(rle.bbox(), [1.0, 0.0, 2.0, 2.0]);
        // Rows "1000" / "1000" / "1111": runs 0, 3, 2, 1, 2, 1, 2, 1; delta for i = 3 is
        // 1 - 3 = -2 -> 30 + 48 = 'N', then 2 - 2 = 0 -> '0' repeatedly.
        let (w, h, m) = mask_from_rows(&["1000", "1000", "1111"]);
        let rle = Rle::from_mask(w, h, &m);
        assert_eq!(rle.counts, vec![0, 3, 2, 1, 2, 1, 2, 1]);
        assert_eq!(rle.to_string_counts(), "032N0000");
    }

    /// Vectors from pycocotools 2.0.11: `mask.encode(np.asfortranarray(m.astype(np.uint8)))`,
    /// `mask.area` and `mask.toBbox` of the same masks.
    #[test]
    fn matches_pycocotools_small_masks() {
        let cases: [(&[&str], &str, u64, [f64; 4]); 6] = [
            (&["010", "011"], "221O", 3, [1.0, 0.0, 2.0, 2.0]),
            (&["1000", "1000", "1111"], "032N0000", 6, [0.0, 0.0, 4.0, 3.0]),
            (
                &["10000", "01000", "00100", "00010", "00001"],
                "0150000000",
                5,
                [0.0, 0.0, 5.0, 5.0],
            ),
            (&["111", "111"], "06", 6, [0.0, 0.0, 3.0, 2.0]),
            (&["000", "000"], "6", 0, [0.0; 4]),
            (&["000", "001"], "51", 1, [2.0, 1.0, 1.0, 1.0]),
        ];
        for (rows, s, area, bbox) in cases {
            let (w, h, m) = mask_from_rows(rows);
            let rle = Rle::from_mask(w, h, &m);
            assert_eq!(rle.to_string_counts(), s, "{rows:?}");
            assert_eq!(rle.area(), area, "{rows:?}");
            assert_eq!(rle.bbox(), bbox, "{rows:?}");
            let back = Rle::from_string_counts(h, w, s).unwrap();
            assert_eq!(back, rle);
            assert_eq!(back.to_mask(), m);
        }
    }

    /// pycocotools' counts for the formula masks f1 (53 x 37) and f4 (640 x 480) of
    /// `matches_pycocotools_formula_masks`.
    const F1: &str = concat!(
        "0240O010O010O01000O010O010O10O10O010O01000O010O010O01000O010O010O01000O010O010O01000O010O010O010",
        "00O010O010O10O10O010O01000O010O010O01000O010O010O01000O010O010O01000O010O010O10O10O010O01000O010",
        "O010O01000O010O010O01000O010O010O01000O010O010O01000O010O010O10O10O010O01000O010O010O01000O010O0",
        "10O01000O010O010O01000O010O010O10O10O010O01000O010O010O01000O010O010O01000O010O010O01000O010O010",
        "O01000O010O010O10O10O010O01000O010O010O01000O010O010O01000O010O010O01000O010O010O10O10O010O01000",
        "O010O010O01000O010O010O01000O010O010O01000O010O010O01000O010O010O10O10O010O01000O010O010O01000O0",
        "10O010O01000O010O010O01000O010O010O10O10O010O01000O010O010O01000O010O010O01000O010O010O01000O010",
        "O010O01000O010O010O10O10O010O010N",
    );
    const F4: &str = concat!(
        "gnV2S1f=>D:F:G8I6I8I6J6K4K6K4K6K4L4L4L4L4L4M2M4L4M2M4M2M4M2M4M2N2M4M2N2M4M2N2N2N2N2N2M4M2N2N2N2N",
        "2N2O0O2N2N2N2N2N2N2O0O2N2N2O0O2N2N2O0O2N2O0O2N2O0O2N2O0O2O0O2N2O0O2O0O2O0O2O0O2O0O2O0O2O000O2O0O",
        "2O000O2O0O2O000O2O000O2O00000O2O000O2O00000O2O0000000O2O0000000O2O00000000000O2O0000000000000000",
        "0000000000000000000000000000000000000000000000000001N1000000000001N100000001N100000001N1000001N1",
        "0001N1000001N10001N10001N101N10001N101N10001N101N101N101N101N101N101N2N101N101N2N101N2N101N2N101",
        "N2N2N101N2N2N101N2N2N2N2N2N2N101N2N2N2N2N2N3L3N2N2N2N2N2N3L3N2N3L3N2N3L3N3L3N3L3N3L4L3N3L4L4L4L4",
        "L4L5J5L5J5L5J6J7H7J7H9F:F<B`lh2",
    );

    #[test]
    fn matches_pycocotools_formula_masks() {
        // The formulas given to pycocotools (numpy `y, x = np.mgrid[0:h, 0:w]`; x = column, y = row).
        let f1 = mask_from(53, 37, |x, y| (x * 7 + y * 13) % 11 < 4);
        let f2 = mask_from(53, 37, |x, y| (x - 26).pow(2) + (y - 18).pow(2) < 15 * 15);
        let f3 = mask_from(53, 37, |x, y| {
            (5..45).contains(&x) && (3..30).contains(&y) && !(x > 20 && x < 30 && y > 10 && y < 20)
        });
        let f2_s = "Y>;h04M2M4M2O0O2N2O0O2O00000000000000000001N101N2N101N3L3N3La=";
        let f3_s = "l5k0:000000000000000000000000000000]OO21NO21NO21NO21NO21NO21NO21NO21NO21a000000000000000000\
                    00000000000U9";
        let f1_rle = Rle::from_mask(53, 37, &f1);
        assert_eq!(f1_rle.to_string_counts(), F1);
        assert_eq!((f1_rle.area(), f1_rle.bbox()), (714, [0.0, 0.0, 53.0, 37.0]));
        assert_eq!(Rle::from_string_counts(37, 53, F1).unwrap(), f1_rle);
        for (m, s, area, bbox) in [
            (&f2, f2_s, 697, [12.0, 4.0, 29.0, 29.0]),
            (&f3, f3_s, 999, [5.0, 3.0, 40.0, 27.0]),
        ] {
            let rle = Rle::from_mask(53, 37, m);
            assert_eq!(rle.to_string_counts(), s);
            assert_eq!((rle.area(), rle.bbox()), (area, bbox));
            assert_eq!(Rle::from_string_counts(37, 53, s).unwrap().to_mask(), *m);
        }
        // 640 x 480 disc: long runs (multi-group counts) and large negative deltas.
        let f4 = mask_from(640, 480, |x, y| (x - 300).pow(2) + (y - 200).pow(2) < 150 * 150);
        let rle = Rle::from_mask(640, 480, &f4);
        assert_eq!(rle.to_string_counts(), F4);
        assert_eq!((rle.area(), rle.bbox()), (70661, [151.0, 51.0, 299.0, 299.0]));
        assert_eq!(Rle::from_string_counts(480, 640, F4).unwrap(), rle);
    }

    #[test]
    fn random_round_trips_area_and_bbox() {
        let mut rng = Lcg(7);
        for _ in 0..300 {
            let (w, h) = (1 + rng.next(20), 1 + rng.next(20));
            let density = rng.next(4);
            let m: Vec<bool> = (0..w * h).map(|_| rng.next(4) < density).collect();
            let rle = Rle::from_mask(w, h, &m);
            assert_eq!(rle.counts.iter().map(|&c| c as u64).sum::<u64>(), (w * h) as u64);
            assert!(rle.counts.iter().skip(1).all(|&c| c > 0), "canonical runs");
            assert_eq!(rle.to_mask(), m);
            let s = rle.to_string_counts();
            assert!(s.bytes().all(|b| (48..=111).contains(&b)));
            assert_eq!(Rle::from_string_counts(h, w, &s).unwrap(), rle);
            assert_eq!(rle.area(), m.iter().filter(|&&b| b).count() as u64);
            assert_eq!(rle.bbox(), extents(w, h, &m));
            assert_eq!(Rle::from_fn(w, h, |i| m[i]), rle);
        }
    }

    #[test]
    fn large_counts_round_trip_through_strings() {
        let counts = vec![0, 4_000_000_000, 1, 3, 200_000_000, 5, 89_999_991];
        let sum: u64 = counts.iter().map(|&c| c as u64).sum();
        let rle = Rle {
            height: 1,
            width: sum as u32,
            counts,
        };
        let s = rle.to_string_counts();
        assert_eq!(Rle::from_string_counts(1, sum as u32, &s).unwrap(), rle);
    }

    #[test]
    fn empty_full_and_zero_size_masks() {
        let empty = Rle::from_mask(4, 3, &[false; 12]);
        assert_eq!(empty.counts, vec![12]);
        assert_eq!((empty.area(), empty.bbox()), (0, [0.0; 4]));
        assert_eq!(empty.to_string_counts(), "<"); // 12 + 48
        let full = Rle::from_mask(4, 3, &[true; 12]);
        assert_eq!(full.counts, vec![0, 12]);
        assert_eq!((full.area(), full.bbox()), (12, [0.0, 0.0, 4.0, 3.0]));
        assert_eq!(full.to_mask(), vec![true; 12]);
        let none = Rle::from_mask(0, 5, &[]);
        assert_eq!(none.counts, vec![0]);
        assert_eq!((none.area(), none.bbox()), (0, [0.0; 4]));
        assert!(none.to_mask().is_empty());
        assert_eq!(Rle::from_string_counts(5, 0, "0").unwrap(), none);
        assert_eq!(Rle::from_string_counts(0, 0, "00").unwrap().bbox(), [0.0; 4]);
    }

    #[test]
    fn malformed_strings_are_errors() {
        let err = |h, w, s: &str| Rle::from_string_counts(h, w, s).unwrap_err().to_string();
        assert!(
            err(2, 3, "22 1O").contains("invalid character ' ' at byte 2"),
            "{}",
            err(2, 3, "22 1O")
        );
        assert!(err(2, 3, "22pO").contains("invalid character 'p'"));
        assert!(err(2, 3, "22é").contains("invalid character 'é'"));
        assert!(err(2, 3, "2Q").contains("ends inside the count that starts at byte 1"));
        assert!(err(2, 3, "221").contains("sum to 5 pixels but the mask is 2 x 3 = 6"));
        assert!(err(2, 3, "221O1").contains("sum to 8"));
        assert!(err(2, 3, "O").contains("is -1, outside"), "{}", err(2, 3, "O"));
        assert!(err(2, 3, "0ooooooooooooo1").contains("too long"));
        assert!(
            err(2, 3, "oooooo4").contains("outside 0..=4294967295"),
            "{}",
            err(2, 3, "oooooo4")
        );
        assert!(err(2, 3, "").contains("sum to 0"));
    }

    #[test]
    fn iou_of_masks() {
        let a = Rle::from_mask(4, 2, &mask_from(4, 2, |x, _| x < 2));
        let b = Rle::from_mask(4, 2, &mask_from(4, 2, |x, _| (1..3).contains(&x)));
        let c = Rle::from_mask(4, 2, &mask_from(4, 2, |x, _| x == 3));
        let e = Rle::from_mask(4, 2, &[false; 8]);
        assert_eq!(a.iou(&a), 1.0);
        assert!((a.iou(&b) - 2.0 / 6.0).abs() < 1e-12);
        assert_eq!(a.iou(&b), b.iou(&a));
        assert_eq!(a.iou(&c), 0.0);
        assert_eq!(e.iou(&e), 0.0);
        assert_eq!(a.iou(&Rle::from_mask(2, 4, &[true; 8])), -1.0);
        // Against a brute-force count on random masks.
        let mut rng = Lcg(3);
        for _ in 0..100 {
            let (w, h) = (1 + rng.next(9), 1 + rng.next(9));
            let m1: Vec<bool> = (0..w * h).map(|_| rng.next(3) == 0).collect();
            let m2: Vec<bool> = (0..w * h).map(|_| rng.next(2) == 0).collect();
            let i = m1.iter().zip(&m2).filter(|(a, b)| **a && **b).count();
            let u = m1.iter().zip(&m2).filter(|(a, b)| **a || **b).count();
            let want = if i == 0 { 0.0 } else { i as f64 / u as f64 };
            assert_eq!(Rle::from_mask(w, h, &m1).iou(&Rle::from_mask(w, h, &m2)), want);
        }
    }

    #[test]
    fn masks_by_instance_equals_per_instance_encoding() {
        let mut rng = Lcg(11);
        for _ in 0..100 {
            let (w, h) = (1 + rng.next(16), 1 + rng.next(16));
            let ids: Vec<u32> = (0..w * h)
                .map(|_| [0, 0, 1, 7, 4_000_000_000][rng.next(5) as usize])
                .collect();
            let by = masks_by_instance(w, h, &ids);
            let mut present: Vec<u32> = ids.iter().copied().filter(|&i| i != 0).collect();
            present.sort();
            present.dedup();
            assert_eq!(by.keys().copied().collect::<Vec<_>>(), present);
            for (&id, rle) in &by {
                let m: Vec<bool> = ids.iter().map(|&i| i == id).collect();
                assert_eq!(*rle, Rle::from_mask(w, h, &m), "id {id}");
            }
        }
        assert!(masks_by_instance(3, 2, &[0; 6]).is_empty());
    }
}
