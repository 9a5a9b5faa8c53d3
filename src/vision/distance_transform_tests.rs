use super::*;
use crate::random::RandomStream;

/// Brute force: every q for every p, in f64, ties to the first q in row-major order; also
/// returns the margin of the best over the second best (for uniqueness).
fn brute(s: &[f32], w: usize, h: usize, d: &Deformation) -> (Vec<f32>, Vec<(u32, u32)>, Vec<f64>) {
    let (mut val, mut arg, mut margin) = (vec![], vec![], vec![]);
    for py in 0..h {
        for px in 0..w {
            let (mut best, mut second, mut at) = (f64::NEG_INFINITY, f64::NEG_INFINITY, (px as u32, py as u32));
            for qy in 0..h {
                for qx in 0..w {
                    let sq = s[qy * w + qx];
                    if sq == f32::NEG_INFINITY {
                        continue;
                    }
                    let v = sq as f64 - d.cost(qx as f64 - px as f64, qy as f64 - py as f64);
                    if v > best {
                        second = best;
                        best = v;
                        at = (qx as u32, qy as u32);
                    } else if v > second {
                        second = v;
                    }
                }
            }
            val.push(best as f32);
            arg.push(at);
            margin.push(best - second);
        }
    }
    (val, arg, margin)
}

fn random_map(w: usize, h: usize, seed: u64, neg_inf_fraction: f64) -> Vec<f32> {
    let mut rng = RandomStream::seeded(seed);
    (0..w * h)
        .map(|_| {
            if rng.chance(neg_inf_fraction) {
                f32::NEG_INFINITY
            } else {
                rng.between(-5.0, 5.0) as f32
            }
        })
        .collect()
}

fn check_against_brute(s: &[f32], w: usize, h: usize, d: &Deformation, tag: &str) {
    let dt = distance_transform(s, w, h, d);
    let (val, arg, margin) = brute(s, w, h, d);
    assert_eq!((dt.width, dt.height, dt.values.len()), (w, h, w * h));
    for i in 0..w * h {
        // The value is s(q) - cost(q - p) evaluated at the chosen q in f64 and rounded once,
        // as the brute force does: equal to the bit where the argmax agrees, else (a tie
        // within f64 round-off) within one f32 ulp.
        let (a, b) = (dt.values[i], val[i]);
        if b == f32::NEG_INFINITY {
            assert_eq!(a, b, "{tag} cell {i}");
        } else {
            assert!(
                (a - b).abs() <= b.abs().max(1.0) * f32::EPSILON,
                "{tag} cell {i}: {a} vs {b}"
            );
        }
        // The argmax where it is unique beyond f64 round-off of these magnitudes (~1e-12).
        if margin[i] > 1e-9 {
            assert_eq!((dt.arg_x[i], dt.arg_y[i]), arg[i], "{tag} cell {i}");
        }
        let q = dt.arg_y[i] as usize * w + dt.arg_x[i] as usize;
        assert!(
            b == f32::NEG_INFINITY || s[q] > f32::NEG_INFINITY,
            "{tag}: argmax on a -inf cell"
        );
    }
}

#[test]
fn matches_brute_force_on_random_maps() {
    let mut rng = RandomStream::seeded(1);
    for (k, &(w, h)) in [(1, 1), (1, 9), (9, 1), (7, 7), (13, 5), (4, 17), (24, 19)]
        .iter()
        .enumerate()
    {
        for trial in 0..4 {
            let d = Deformation {
                dx: rng.between(-0.5, 0.5) as f32,
                dx2: rng.between(0.01, 2.0) as f32,
                dy: rng.between(-0.5, 0.5) as f32,
                dy2: rng.between(0.01, 2.0) as f32,
            };
            let frac = [0.0, 0.0, 0.3, 0.9][trial];
            let s = random_map(w, h, 100 + k as u64 * 10 + trial as u64, frac);
            check_against_brute(&s, w, h, &d, &format!("{w}x{h} trial {trial} {d:?}"));
        }
    }
}

#[test]
fn a_single_peak_spreads_as_the_deformation_cost() {
    // s = 3 at (5, 2), -inf elsewhere on an 11 x 6 map: D(p) = 3 - cost((5, 2) - p) and every
    // cell's argmax is the peak.
    let (w, h) = (11, 6);
    let mut s = vec![f32::NEG_INFINITY; w * h];
    s[2 * w + 5] = 3.0;
    let d = Deformation {
        dx: 0.2,
        dx2: 0.05,
        dy: -0.1,
        dy2: 0.3,
    };
    let dt = distance_transform(&s, w, h, &d);
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let want = (3.0 - d.cost(5.0 - x as f64, 2.0 - y as f64)) as f32;
            assert_eq!(dt.values[i], want, "({x}, {y})");
            assert_eq!((dt.arg_x[i], dt.arg_y[i]), (5, 2));
        }
    }
    // With a finite, low background (-100) the peak still wins wherever its cost is below
    // 103, which is everywhere here (the largest cost is 0.05 * 25 + 0.2 * 5 + 0.3 * 9 + 0.5).
    let s2: Vec<f32> = s.iter().map(|&v| if v.is_finite() { v } else { -100.0 }).collect();
    let dt2 = distance_transform(&s2, w, h, &d);
    assert_eq!(dt2.values, dt.values);
}

#[test]
fn all_minus_infinity_stays_minus_infinity_at_home() {
    let (w, h) = (5, 3);
    let dt = distance_transform(&vec![f32::NEG_INFINITY; w * h], w, h, &Deformation::default());
    assert!(dt.values.iter().all(|&v| v == f32::NEG_INFINITY));
    for i in 0..w * h {
        assert_eq!((dt.arg_x[i] as usize, dt.arg_y[i] as usize), (i % w, i / w));
    }
    // One finite row: every column reaches it.
    let mut s = vec![f32::NEG_INFINITY; w * h];
    s[w..2 * w].copy_from_slice(&[1.0, 2.0, 3.0, 2.0, 1.0]);
    let dt = distance_transform(&s, w, h, &Deformation::default());
    assert!(dt.arg_y.iter().all(|&y| y == 1));
    check_against_brute(&s, w, h, &Deformation::default(), "one finite row");
}

#[test]
fn flat_or_concave_costs_fall_back_to_brute_force() {
    // dx2 = 0 (linear) and dy2 < 0 have no parabola envelope; the same definition holds.
    let s = random_map(8, 6, 9, 0.2);
    for d in [
        Deformation {
            dx: 0.3,
            dx2: 0.0,
            dy: 0.0,
            dy2: 0.5,
        },
        Deformation {
            dx: 0.0,
            dx2: 0.4,
            dy: 0.1,
            dy2: -0.05,
        },
    ] {
        check_against_brute(&s, 8, 6, &d, &format!("{d:?}"));
    }
}

#[test]
fn special_values_and_short_input() {
    // NaN reads as -inf, +inf as f32::MAX; a short slice is padded with -inf.
    let s = [1.0, f32::NAN, 0.0, f32::INFINITY];
    let dt = distance_transform(&s, 2, 2, &Deformation::default());
    assert!(dt.values.iter().all(|v| v.is_finite()));
    assert!(dt.arg_x.iter().zip(&dt.arg_y).all(|(&x, &y)| (x, y) == (1, 1)));
    let short = distance_transform(&[2.0], 3, 2, &Deformation::default());
    assert!(short.arg_x.iter().all(|&x| x == 0) && short.arg_y.iter().all(|&y| y == 0));
    assert_eq!(short.values[5], (2.0 - Deformation::default().cost(-2.0, -1.0)) as f32);
    let empty = distance_transform(&[], 0, 4, &Deformation::default());
    assert!(empty.values.is_empty());
}
