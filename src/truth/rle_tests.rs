//! Tests of [`super`] (COCO run-length encoding), kept in their own file.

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
