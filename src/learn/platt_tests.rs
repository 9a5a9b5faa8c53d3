use super::*;
use crate::random::RandomStream;

/// `n` scores uniform in [-3, 3] with labels drawn from the model `(a, b)`.
fn sample(n: usize, a: f64, b: f64, seed: u64) -> (Vec<f64>, Vec<bool>) {
    let truth = PlattScaling { a, b };
    let mut rng = RandomStream::seeded(seed);
    (0..n)
        .map(|_| {
            let s = rng.between(-3.0, 3.0);
            (s, rng.next_f64() < truth.probability(s))
        })
        .unzip()
}

#[test]
fn recovers_a_known_logistic_model_within_its_standard_errors() {
    let (a, b) = (-2.0, 0.5);
    let (s, l) = sample(20_000, a, b, 17);
    let fit = PlattScaling::fit(&s, &l);
    // Standard errors of the maximum-likelihood (a, b) from the Fisher information of the
    // true model, I = sum p (1 - p) [s^2, s; s, 1]; 4 of them (two-sided 6e-5). Platt's
    // smoothed targets move the labels by 1 / (N + 2) ~ 1e-4, far below the errors (~0.03).
    let truth = PlattScaling { a, b };
    let (mut i11, mut i12, mut i22) = (0.0, 0.0, 0.0);
    for &si in &s {
        let p = truth.probability(si);
        let w = p * (1.0 - p);
        i11 += w * si * si;
        i12 += w * si;
        i22 += w;
    }
    let det = i11 * i22 - i12 * i12;
    let (se_a, se_b) = ((i22 / det).sqrt(), (i11 / det).sqrt());
    assert!((fit.a - a).abs() < 4.0 * se_a, "a = {} vs {a} (se {se_a})", fit.a);
    assert!((fit.b - b).abs() < 4.0 * se_b, "b = {} vs {b} (se {se_b})", fit.b);
    assert!(se_a < 0.05 && se_b < 0.05, "{se_a} {se_b}");
}

#[test]
fn the_fit_is_a_stationary_point_of_the_smoothed_likelihood() {
    // Gradient of sum -t log p - (1 - t) log(1 - p) in (a, b) is sum (t_i - p_i) (s_i, 1);
    // Lin, Lin & Weng stop below 1e-5 in each component.
    let (s, l) = sample(500, 1.5, -0.3, 3);
    let fit = PlattScaling::fit(&s, &l);
    let n_pos = l.iter().filter(|&&v| v).count() as f64;
    let n_neg = l.len() as f64 - n_pos;
    let (mut g1, mut g2) = (0.0, 0.0);
    for (&si, &li) in s.iter().zip(&l) {
        let t = if li {
            (n_pos + 1.0) / (n_pos + 2.0)
        } else {
            1.0 / (n_neg + 2.0)
        };
        let d = t - fit.probability(si);
        g1 += si * d;
        g2 += d;
    }
    assert!(g1.abs() < 1e-5 && g2.abs() < 1e-5, "gradient ({g1}, {g2})");
    // Here larger scores mean negatives (a > 0).
    assert!(fit.a > 0.0);
}

#[test]
fn probability_is_monotone_bounded_and_finite() {
    let (s, l) = sample(2_000, -3.0, 1.0, 5);
    let fit = PlattScaling::fit(&s, &l);
    assert!(fit.a < 0.0);
    let grid: Vec<f64> = (-400..=400).map(|k| k as f64 * 0.05).collect();
    let p: Vec<f64> = grid.iter().map(|&v| fit.probability(v)).collect();
    assert!(p.windows(2).all(|w| w[1] >= w[0]), "not monotone");
    for v in [-1e300, -1e6, 0.0, 1e6, 1e300] {
        let q = fit.probability(v);
        assert!(q.is_finite() && (0.0..=1.0).contains(&q), "{v}: {q}");
    }
    assert_eq!(fit.probability(1e300), 1.0);
    assert_eq!(fit.probability(-1e300), 0.0);
}

#[test]
fn separable_scores_keep_a_finite_slope() {
    // Every positive scores above every negative: unsmoothed maximum likelihood would send
    // a to -inf; the targets (N+ + 1) / (N+ + 2) and 1 / (N- + 2) keep it finite, and the
    // fitted probabilities stay near those targets.
    let s: Vec<f64> = (0..20)
        .map(|k| {
            if k < 10 {
                1.0 + k as f64 * 0.1
            } else {
                -1.0 - k as f64 * 0.1
            }
        })
        .collect();
    let l: Vec<bool> = (0..20).map(|k| k < 10).collect();
    let fit = PlattScaling::fit(&s, &l);
    assert!(fit.a.is_finite() && fit.a < 0.0 && fit.b.is_finite(), "{fit:?}");
    let p_top = fit.probability(1.9);
    assert!(p_top < 1.0 && p_top > 10.0 / 12.0, "{p_top}");
}

#[test]
fn degenerate_inputs_give_their_smoothed_priors() {
    // No data: p = 0.5. One class only (N+ = 4): a = 0 and p = (4 + 1) / (4 + 2) everywhere.
    assert_eq!(PlattScaling::fit(&[], &[]).probability(3.0), 0.5);
    let fit = PlattScaling::fit(&[0.1, 0.5, 2.0, -1.0], &[true; 4]);
    assert_eq!(fit.a, 0.0);
    assert!((fit.probability(7.0) - 5.0 / 6.0).abs() < 1e-12, "{fit:?}");
    // Non-finite scores and unpaired entries are ignored.
    let a = PlattScaling::fit(&[0.1, 0.5, 2.0, -1.0, f64::NAN, 9.0], &[true, false, true, false, true]);
    let b = PlattScaling::fit(&[0.1, 0.5, 2.0, -1.0], &[true, false, true, false]);
    assert_eq!(a, b);
}
