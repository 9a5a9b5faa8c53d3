use super::*;

/// Options for a near-exact solve: a projected-gradient spread of 1e-9 leaves the dual
/// variables within ~1e-9 / Q_ii of the optimum.
fn exact(c: f64, bias: f64) -> SvmOptions {
    SvmOptions {
        c,
        bias,
        tolerance: 1e-9,
        max_epochs: 100_000,
        ..SvmOptions::default()
    }
}

/// `n` points in `dims` dimensions, labelled by the sign of `u.x - 0.2` with `u` a fixed unit
/// vector, and pushed `gap` further from that plane (so the set is separable with margin
/// `gap`). Coordinates uniform in [-1, 1] before the push.
fn separable(n: usize, dims: usize, gap: f64, seed: u64) -> (Vec<f32>, Vec<i8>) {
    let mut rng = RandomStream::seeded(seed);
    let u: Vec<f64> = (0..dims)
        .map(|k| {
            if k == 0 {
                0.8
            } else if k == 1 {
                0.6
            } else {
                0.0
            }
        })
        .collect();
    let (mut x, mut y) = (Vec::with_capacity(n * dims), Vec::with_capacity(n));
    for _ in 0..n {
        let mut p: Vec<f64> = (0..dims).map(|_| rng.between(-1.0, 1.0)).collect();
        let side = p.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>() - 0.2;
        let label: i8 = if side >= 0.0 { 1 } else { -1 };
        for (pk, uk) in p.iter_mut().zip(&u) {
            *pk += label as f64 * gap * uk;
        }
        x.extend(p.iter().map(|&v| v as f32));
        y.push(label);
    }
    (x, y)
}

/// Overlapping classes: two Gaussian clouds (sd 1) with means +-0.5 on every axis.
fn overlapping(n: usize, dims: usize, seed: u64) -> (Vec<f32>, Vec<i8>) {
    let mut rng = RandomStream::seeded(seed);
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for i in 0..n {
        let label: i8 = if i % 3 == 0 { 1 } else { -1 };
        for _ in 0..dims {
            x.push((rng.normal() + 0.5 * label as f64) as f32);
        }
        y.push(label);
    }
    (x, y)
}

#[test]
fn two_points_without_bias_give_the_max_margin_w() {
    // (1, 0) +, (-1, 0) -, no bias: the smallest w with y w.x >= 1 is w = (1, 0) (both
    // constraints read w_1 >= 1; w_2 only adds to |w|). Large C makes the soft margin hard.
    let x = [1.0, 0.0, -1.0, 0.0];
    let sol = LinearSvm::train_warm(&x, 2, &[1, -1], &exact(1e3, 0.0), None).unwrap();
    let m = &sol.model;
    assert!((m.weights[0] - 1.0).abs() < 1e-6 && m.weights[1].abs() < 1e-6, "{m:?}");
    assert_eq!(m.bias, 0.0);
    // Dual: both rows are the same feature vector up to sign, so only a_1 + a_2 = 1 is
    // determined (w = (a_1 + a_2) (1, 0)).
    assert!((sol.alphas[0] + sol.alphas[1] - 1.0).abs() < 1e-6, "{:?}", sol.alphas);
}

#[test]
fn four_points_with_bias_give_the_hand_derived_plane() {
    // (2, +-1) +, (0, +-1) -, bias feature B = 1. By symmetry w_2 = 0; the constraints are
    // 2 w_1 + w_b >= 1 and -w_b >= 1. Minimising w_1^2 + w_b^2: w_b = -1 - t (t >= 0) needs
    // w_1 >= 1 + t/2, and (1 + t/2)^2 + (1 + t)^2 grows with t, so t = 0: w = (1, 0), b = -1,
    // the same plane x_1 = 1 as the unregularised-bias max-margin SVM.
    let x = [2.0, 1.0, 2.0, -1.0, 0.0, 1.0, 0.0, -1.0];
    let y = [1, 1, -1, -1];
    let m = LinearSvm::train(&x, 2, &y, &exact(1e3, 1.0)).unwrap();
    assert!((m.weights[0] - 1.0).abs() < 1e-6, "{m:?}");
    assert!(m.weights[1].abs() < 1e-6, "{m:?}");
    assert!((m.bias + 1.0).abs() < 1e-6, "{m:?}");
    assert_eq!(m.accuracy(&x, 2, &y), 1.0);
    // Decision values are +-1 on the four support vectors.
    for (row, &yi) in x.chunks(2).zip(&y) {
        assert!((m.decision(row) - yi as f32).abs() < 1e-5);
    }
}

#[test]
fn the_bias_is_regularised_with_the_bias_feature() {
    // A single positive at x = 1, so the only loss term is its hinge. With
    // B = 1, minimising 0.5 (w^2 + w_b^2) + C max(0, 1 - w - w_b) at C = 0.1 (active hinge):
    // w = w_b = C = 0.1 (gradient of the quadratic = C (1, 1)), b = w_b B = 0.1; with B = 2,
    // w = C, w_b = 2C, b = 4C = 0.4 (a larger B regularises b less, as in liblinear).
    let m1 = LinearSvm::train(&[1.0], 1, &[1], &exact(0.1, 1.0)).unwrap();
    assert!(
        (m1.weights[0] - 0.1).abs() < 1e-7 && (m1.bias - 0.1).abs() < 1e-7,
        "{m1:?}"
    );
    let m2 = LinearSvm::train(&[1.0], 1, &[1], &exact(0.1, 2.0)).unwrap();
    assert!(
        (m2.weights[0] - 0.1).abs() < 1e-7 && (m2.bias - 0.4).abs() < 1e-7,
        "{m2:?}"
    );
}

#[test]
fn positive_weight_scales_the_positive_cost() {
    // A positive and a negative at the same x = 1, no bias: 0.5 w^2 + C_+ max(0, 1 - w) +
    // C_- max(0, 1 + w) is minimised inside (-1, 1) at w = C_+ - C_-; C = 0.2 and weight 3
    // give w = 0.6 - 0.2 = 0.4, both alphas at their bounds.
    let o = SvmOptions {
        positive_weight: 3.0,
        ..exact(0.2, 0.0)
    };
    let sol = LinearSvm::train_warm(&[1.0, 1.0], 1, &[1, -1], &o, None).unwrap();
    assert!((sol.model.weights[0] - 0.4).abs() < 1e-7, "{:?}", sol.model);
    assert!((sol.alphas[0] - 0.6).abs() < 1e-12 && (sol.alphas[1] - 0.2).abs() < 1e-12);
}

#[test]
fn a_separable_set_is_separated_at_default_tolerance() {
    // 400 points in 20-D with margin 0.3 around the plane; C = 10 is far above the hard-margin
    // dual's largest alpha for this margin, so the soft solution is the separating one.
    let (x, y) = separable(400, 20, 0.3, 7);
    for loss in [SvmLoss::Hinge, SvmLoss::SquaredHinge] {
        let o = SvmOptions {
            c: 10.0,
            loss,
            ..SvmOptions::default()
        };
        let sol = LinearSvm::train_warm(&x, 20, &y, &o, None).unwrap();
        assert!(sol.report.converged, "{loss:?}: {:?}", sol.report);
        assert_eq!(sol.model.accuracy(&x, 20, &y), 1.0, "{loss:?}");
        // The normal is close to u = (0.8, 0.6, 0, ...): the other 18 weights are small.
        let w = &sol.model.weights;
        let norm = w.iter().map(|v| v * v).sum::<f32>().sqrt();
        let cos = (0.8 * w[0] + 0.6 * w[1]) / norm;
        assert!(cos > 0.95, "{loss:?}: cos = {cos}");
    }
}

#[test]
fn objectives_move_monotonically_and_the_gap_closes() {
    // Overlapping classes in 4-D (means 2 sd apart): 230 support vectors, many at C.
    let (x, y) = overlapping(600, 4, 3);
    for loss in [SvmLoss::Hinge, SvmLoss::SquaredHinge] {
        for shrinking in [false, true] {
            let o = SvmOptions {
                c: 0.5,
                loss,
                shrinking,
                record_objective: true,
                tolerance: 1e-3,
                ..Default::default()
            };
            let sol = LinearSvm::train_warm(&x, 4, &y, &o, None).unwrap();
            let r = &sol.report;
            let tag = format!("{loss:?} shrinking={shrinking}");
            assert!(r.converged && r.final_pg_gap <= 1e-3, "{tag}: {r:?}");
            // The dual rises at every epoch: each step is an exact coordinate maximisation;
            // allowed round-off: 1e-12 of its size per epoch.
            for pair in r.dual_per_epoch.windows(2) {
                assert!(
                    pair[1] >= pair[0] - 1e-12 * pair[1].abs().max(1.0),
                    "{tag}: dual {pair:?}"
                );
            }
            // Weak duality at every epoch, and the primal ends far below where it began
            // (P(0) = sum C_i, 600 * 0.5 = 300) and at its minimum over epochs to within the
            // final duality gap.
            for (p, d) in r.primal_per_epoch.iter().zip(&r.dual_per_epoch) {
                assert!(p >= &(d - 1e-6 * d.abs()), "{tag}: primal {p} < dual {d}");
            }
            let gap = r.primal_objective - r.dual_objective;
            let best = r.primal_per_epoch.iter().cloned().fold(f64::INFINITY, f64::min);
            assert!(r.primal_objective <= best + gap + 1e-9, "{tag}");
            assert!(
                r.primal_per_epoch[0] == 300.0 && r.primal_objective < 0.9 * 300.0,
                "{tag}"
            );
            // Relative duality gap at the end: measured 1.5e-6 (hinge) and 3e-9 (squared
            // hinge) at a PG spread of 1e-3; asserted below 1e-5.
            assert!(gap >= -1e-9 && gap <= 1e-5 * r.dual_objective.abs(), "{tag}: gap {gap}");
        }
    }
}

#[test]
fn the_primal_falls_to_the_optimum_by_decades_of_epochs() {
    // Dual coordinate descent raises the dual at every step but does not promise a monotone
    // primal: on these overlapping classes (C = 1, 500 x 16) the primal rises between some
    // consecutive epochs (measured: 40.5 -> 43.3 at epoch 4). What holds: it never exceeds
    // P(0) = sum C_i = 500 after the first epoch, and its excess over the optimum P* falls by
    // decades of epochs (1, 10, 100, end), reaching P* within 1e-4 relative.
    let (x, y) = overlapping(500, 16, 11);
    let o = SvmOptions {
        c: 1.0,
        record_objective: true,
        tolerance: 1e-4,
        max_epochs: 100_000,
        ..Default::default()
    };
    let r = LinearSvm::train_warm(&x, 16, &y, &o, None).unwrap().report;
    let tight = SvmOptions {
        tolerance: 1e-7,
        record_objective: false,
        ..o
    };
    let p_star = LinearSvm::train_warm(&x, 16, &y, &tight, None)
        .unwrap()
        .report
        .primal_objective;
    let p = &r.primal_per_epoch;
    assert_eq!(p[0], 500.0);
    assert!(p[1..].iter().all(|&v| v < p[0]));
    assert!(r.epochs > 100, "{}", r.epochs);
    let excess: Vec<f64> = [1, 10, 100, r.epochs].iter().map(|&k| p[k] - p_star).collect();
    assert!(excess.windows(2).all(|e| e[1] < e[0]), "{excess:?}");
    assert!(
        excess[3] <= 1e-4 * p_star && excess[3] >= -1e-6 * p_star,
        "{excess:?} of {p_star}"
    );
}

#[test]
fn training_is_deterministic_and_the_seed_only_changes_round_off() {
    let (x, y) = overlapping(300, 12, 5);
    let o = SvmOptions {
        max_epochs: 100_000,
        ..SvmOptions::default()
    };
    let a = LinearSvm::train_warm(&x, 12, &y, &o, None).unwrap();
    let b = LinearSvm::train_warm(&x, 12, &y, &o, None).unwrap();
    assert_eq!(a, b);
    // Another visiting order reaches the same optimum: at a PG spread of 1e-6 the primal is
    // measured within 2e-6 (absolute, of 22.8) of the dual, so 1e-6 relative separates
    // nothing but round-off.
    let o2 = SvmOptions {
        seed: 99,
        tolerance: 1e-6,
        ..o.clone()
    };
    let o1 = SvmOptions { tolerance: 1e-6, ..o };
    let p1 = LinearSvm::train_warm(&x, 12, &y, &o1, None)
        .unwrap()
        .report
        .primal_objective;
    let p2 = LinearSvm::train_warm(&x, 12, &y, &o2, None)
        .unwrap()
        .report
        .primal_objective;
    assert!((p1 - p2).abs() < 1e-6 * p1, "{p1} vs {p2}");
}

/// The liblinear primal `P(w~)` (hinge) of a full vector `[w_1, w_2, w_b]` on 2-D rows.
fn primal3(v: &[f64; 3], x: &[f32], y: &[i8], c: f64, bias: f64) -> f64 {
    let mut p = 0.5 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (row, &yi) in x.chunks(2).zip(y) {
        let f = v[0] * row[0] as f64 + v[1] * row[1] as f64 + v[2] * bias;
        p += c * (1.0 - yi as f64 * f).max(0.0);
    }
    p
}

#[test]
fn the_objective_matches_a_subgradient_solution_on_a_tiny_problem() {
    // Seven overlapping 2-D points; minimise the same (1-strongly convex) primal by the
    // subgradient method with step 1/t and averaging-free best-iterate tracking. Its error
    // after T steps is below G^2 (1 + ln T) / (2 T) (Shalev-Shwartz et al., Pegasos, 2011),
    // G the subgradient bound |w| + C sum |x~| along the path, checked below.
    let x = [1.0, 2.0, 2.0, 0.5, -0.5, 1.5, 0.0, -1.0, -1.5, 0.5, 1.0, -0.5, 0.3, 0.3];
    let y = [1, 1, 1, -1, -1, -1, -1];
    let (c, bias) = (0.7, 1.0);
    let sol = LinearSvm::train_warm(&x, 2, &y, &SvmOptions { c, ..exact(c, bias) }, None).unwrap();
    let ours = sol.report.primal_objective;
    let mut v = [0.0f64; 3];
    let mut best = primal3(&v, &x, &y, c, bias);
    let t_max = 400_000;
    let mut g_max: f64 = 0.0;
    for t in 1..=t_max {
        let mut g = v;
        for (row, &yi) in x.chunks(2).zip(&y) {
            let xt = [row[0] as f64, row[1] as f64, bias];
            let f = v[0] * xt[0] + v[1] * xt[1] + v[2] * xt[2];
            if yi as f64 * f < 1.0 {
                for k in 0..3 {
                    g[k] -= c * yi as f64 * xt[k];
                }
            }
        }
        g_max = g_max.max((g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt());
        for k in 0..3 {
            v[k] -= g[k] / t as f64;
        }
        best = best.min(primal3(&v, &x, &y, c, bias));
    }
    let bound = g_max * g_max * (1.0 + (t_max as f64).ln()) / (2.0 * t_max as f64);
    // Our solution can be no worse than any point (up to f32 weights, 1e-6), and the
    // subgradient's best no worse than ours plus its bound.
    assert!(ours <= best + 1e-6, "dual CD {ours} vs subgradient {best}");
    assert!(best <= ours + bound, "subgradient {best} vs {ours} + bound {bound}");
    assert!(bound < 1e-3, "bound {bound}");
    // And the exact solution's duality gap vanishes.
    assert!((sol.report.primal_objective - sol.report.dual_objective).abs() < 1e-6);
}

#[test]
fn hinge_objective_is_the_textbook_primal() {
    // w = (1, 0), b = -1 on the four points: every margin is exactly 1, so no hinge loss and
    // 0.5 |w|^2 = 0.5 (the bias is not in |w|^2); shifting b to 0 makes the negatives' margins
    // 0 and the positives' 2: hinge sum 2, objective 0.5 + 2C.
    let x = [2.0, 1.0, 2.0, -1.0, 0.0, 1.0, 0.0, -1.0];
    let y = [1, 1, -1, -1];
    let m = LinearSvm {
        weights: vec![1.0, 0.0],
        bias: -1.0,
    };
    assert_eq!(m.hinge_objective(&x, 2, &y, 3.0), 0.5);
    let m0 = LinearSvm { bias: 0.0, ..m.clone() };
    assert_eq!(m0.hinge_objective(&x, 2, &y, 3.0), 0.5 + 6.0);
    // The solver's objective adds w_b^2 / 2 = 0.5 for B = 1.
    assert_eq!(m.primal_objective(&x, 2, &y, &SvmOptions::default()), 1.0);
}

#[test]
fn warm_start_from_alphas_reaches_the_same_optimum() {
    // Hard-negative mining: round 1 on 400 rows, round 2 on those rows plus 200 new ones,
    // started from round 1's alphas. Same optimum as a cold start (both at PG spread 1e-6,
    // where primal and dual agree to ~1e-7 relative). Dual CD is not reliably faster from
    // such a start (measured at tolerance 1e-4: 217 vs 235 epochs at C = 0.1, 745 vs 259 at
    // C = 1 on these clouds), so only correctness is asserted, and that restarting from the optimum itself
    // stops at once.
    let (x, y) = overlapping(600, 20, 21);
    let o = SvmOptions {
        c: 0.1,
        tolerance: 1e-6,
        max_epochs: 100_000,
        ..SvmOptions::default()
    };
    let first = LinearSvm::train_warm(&x[..400 * 20], 20, &y[..400], &o, None).unwrap();
    let cold = LinearSvm::train_warm(&x, 20, &y, &o, None).unwrap();
    let warm = LinearSvm::train_warm(&x, 20, &y, &o, Some(&first.alphas)).unwrap();
    let (pc, pw) = (cold.report.primal_objective, warm.report.primal_objective);
    assert!((pc - pw).abs() < 1e-6 * pc, "{pc} vs {pw}");
    let again = LinearSvm::train_warm(&x, 20, &y, &o, Some(&cold.alphas)).unwrap();
    assert!(again.report.epochs <= 2, "{:?}", again.report);
    // Alphas larger than a new, smaller C are clipped, not rejected.
    let small = SvmOptions { c: 0.01, ..o };
    let clipped = LinearSvm::train_warm(&x, 20, &y, &small, Some(&cold.alphas)).unwrap();
    assert!(clipped.alphas.iter().all(|&a| a <= 0.01));
}

#[test]
fn select_c_keeps_the_best_validation_accuracy_and_breaks_ties_to_small_c() {
    let (tx, ty) = overlapping(400, 10, 31);
    let (vx, vy) = overlapping(300, 10, 32);
    let (c, model, scores) = select_c(&tx, &ty, &vx, &vy, 10, &DEFAULT_C_GRID, &SvmOptions::default()).unwrap();
    assert_eq!(scores.iter().map(|s| s.0).collect::<Vec<_>>(), DEFAULT_C_GRID.to_vec());
    let best = scores.iter().map(|s| s.1).fold(0.0, f64::max);
    let smallest = scores
        .iter()
        .filter(|s| s.1 == best)
        .map(|s| s.0)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(c, smallest);
    assert_eq!(model.accuracy(&vx, 10, &vy), best);
    // A separable problem with a wide margin: C = 1 and C = 10 both separate the validation
    // set; listed large first, the tie still goes to C = 1.
    let (sx, sy) = separable(200, 5, 0.5, 41);
    let (wx, wy) = separable(200, 5, 0.5, 42);
    let (c, _, scores) = select_c(&sx, &sy, &wx, &wy, 5, &[10.0, 1.0], &SvmOptions::default()).unwrap();
    assert_eq!(scores.iter().map(|s| s.1).collect::<Vec<_>>(), vec![1.0, 1.0]);
    assert_eq!(c, 1.0);
    assert!(select_c(&sx, &sy, &wx, &wy, 5, &[], &SvmOptions::default()).is_err());
    assert!(select_c(&sx, &sy, &wx, &wy, 5, &[1.0, f64::NAN], &SvmOptions::default()).is_err());
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let o = SvmOptions::default();
    let usage = |r: Result<LinearSvm>| matches!(r, Err(Error::Usage(_)));
    assert!(usage(LinearSvm::train(&[], 2, &[], &o)));
    assert!(usage(LinearSvm::train(&[1.0, 2.0, 3.0], 2, &[1, -1], &o)));
    assert!(usage(LinearSvm::train(&[1.0, 2.0], 0, &[1], &o)));
    assert!(usage(LinearSvm::train(&[1.0, 2.0], 1, &[1, 0], &o)));
    assert!(usage(LinearSvm::train(&[1.0, 2.0], 1, &[1, 2], &o)));
    assert!(usage(LinearSvm::train(&[1.0, f32::NAN], 1, &[1, -1], &o)));
    for c in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
        assert!(
            usage(LinearSvm::train(
                &[1.0, 2.0],
                1,
                &[1, -1],
                &SvmOptions { c, ..o.clone() }
            )),
            "C = {c}"
        );
    }
    assert!(usage(LinearSvm::train(
        &[1.0],
        1,
        &[1],
        &SvmOptions {
            bias: -1.0,
            ..o.clone()
        }
    )));
    assert!(usage(LinearSvm::train(
        &[1.0],
        1,
        &[1],
        &SvmOptions {
            positive_weight: 0.0,
            ..o.clone()
        }
    )));
    assert!(usage(LinearSvm::train(
        &[1.0],
        1,
        &[1],
        &SvmOptions {
            tolerance: 0.0,
            ..o.clone()
        }
    )));
    assert!(LinearSvm::train_warm(&[1.0], 1, &[1], &o, Some(&[0.1, 0.2])).is_err());
    assert!(LinearSvm::train_warm(&[1.0], 1, &[1], &o, Some(&[-0.1])).is_err());
    // A zero row without a bias feature cannot move w: no division by zero.
    let m = LinearSvm::train(&[0.0, 0.0], 2, &[1], &SvmOptions { bias: 0.0, ..o }).unwrap();
    assert_eq!(m.weights, vec![0.0, 0.0]);
}
