#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas
use super::*;
use crate::random::RandomStream;

fn random_rows(n: usize, dims: usize, seed: u64) -> Vec<f32> {
    let mut rng = RandomStream::seeded(seed);
    (0..n * dims).map(|_| rng.next_f32() * 2.0 - 1.0).collect()
}

#[test]
fn cholesky_factor_reproduces_the_matrix_and_solves() {
    // A = [[4, 2, 0.4], [2, 5, 1], [0.4, 1, 3]] (diagonally dominant, so SPD).
    let a = vec![4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0];
    let l = cholesky(a.clone(), 3).expect("SPD");
    for i in 0..3 {
        for j in 0..3 {
            let llt: f64 = (0..3).map(|k| l[i * 3 + k] * l[j * 3 + k]).sum();
            assert!(
                (llt - a[i * 3 + j]).abs() < 1e-12,
                "({i},{j}): {llt} vs {}",
                a[i * 3 + j]
            );
        }
    }
    let x = cholesky_solve(&l, 3, vec![1.0, 2.0, 3.0]);
    for i in 0..3 {
        let ax: f64 = (0..3).map(|k| a[i * 3 + k] * x[k]).sum();
        assert!((ax - [1.0, 2.0, 3.0][i]).abs() < 1e-12);
    }
    assert!(cholesky(vec![1.0, 2.0, 2.0, 1.0], 2).is_none(), "indefinite");
}

#[test]
fn noiseless_linear_data_is_recovered() {
    // y = W x + b exactly, more samples than dimensions: a tiny lambda gives W and b back.
    let (n, dims) = (40, 5);
    let x = random_rows(n, dims, 3);
    let w_true = [[0.5, -1.0, 2.0, 0.0, 0.25], [1.5, 0.5, -0.5, 1.0, 0.0]];
    let b_true = [0.3, -2.0];
    let y: Vec<f64> = (0..n)
        .flat_map(|i| {
            let row = &x[i * dims..(i + 1) * dims];
            (0..2).map(move |k| b_true[k] + (0..dims).map(|j| w_true[k][j] * row[j] as f64).sum::<f64>())
        })
        .collect();
    let r = fit_ridge(&x, dims, &y, 2, 1e-9).unwrap();
    for k in 0..2 {
        for j in 0..dims {
            assert!(
                (r.weights[k * dims + j] as f64 - w_true[k][j]).abs() < 1e-4,
                "w[{k}][{j}]"
            );
        }
        assert!((r.bias[k] as f64 - b_true[k]).abs() < 1e-4, "b[{k}]");
    }
    let p = r.predict(&[0.1, 0.2, 0.3, 0.4, 0.5]);
    let want0 = 0.3 + 0.05 - 0.2 + 0.6 + 0.125;
    assert!((p[0] - want0).abs() < 1e-4);
}

#[test]
fn dual_solution_equals_the_primal_normal_equations() {
    // (Xc^T Xc + lambda I) w = Xc^T yc is the primal; the dual form must give the same w.
    let (n, dims, lambda) = (12, 4, 0.7);
    let x = random_rows(n, dims, 9);
    let mut rng = RandomStream::seeded(10);
    let y: Vec<f64> = (0..n).map(|_| rng.next_f32() as f64).collect();
    let r = fit_ridge(&x, dims, &y, 1, lambda).unwrap();
    let mx: Vec<f64> = (0..dims)
        .map(|j| (0..n).map(|i| x[i * dims + j] as f64).sum::<f64>() / n as f64)
        .collect();
    let my = y.iter().sum::<f64>() / n as f64;
    let xc = |i: usize, j: usize| x[i * dims + j] as f64 - mx[j];
    let mut a = vec![0.0; dims * dims];
    let mut rhs = vec![0.0; dims];
    for p in 0..dims {
        for q in 0..dims {
            a[p * dims + q] = (0..n).map(|i| xc(i, p) * xc(i, q)).sum::<f64>() + if p == q { lambda } else { 0.0 };
        }
        rhs[p] = (0..n).map(|i| xc(i, p) * (y[i] - my)).sum();
    }
    let w = cholesky_solve(&cholesky(a, dims).unwrap(), dims, rhs);
    for j in 0..dims {
        assert!(
            (r.weights[j] as f64 - w[j]).abs() < 1e-5,
            "w[{j}]: dual {} primal {}",
            r.weights[j],
            w[j]
        );
    }
    let b = my - (0..dims).map(|j| w[j] * mx[j]).sum::<f64>();
    assert!((r.bias[0] as f64 - b).abs() < 1e-5);
}

#[test]
fn a_large_lambda_shrinks_to_the_mean() {
    let x = random_rows(20, 3, 1);
    let y: Vec<f64> = (0..20).map(|i| i as f64).collect();
    let r = fit_ridge(&x, 3, &y, 1, 1e12).unwrap();
    assert!(r.weights.iter().all(|w| w.abs() < 1e-6));
    assert!((r.bias[0] - 9.5).abs() < 1e-4);
}

#[test]
fn bad_input_is_an_error() {
    assert!(fit_ridge(&[], 3, &[], 1, 1.0).is_err());
    assert!(fit_ridge(&[1.0, 2.0, 3.0], 2, &[1.0], 1, 1.0).is_err());
    assert!(fit_ridge(&[1.0, 2.0], 2, &[1.0, 2.0], 1, 1.0).is_err());
    assert!(fit_ridge(&[1.0, 2.0], 2, &[1.0], 1, 0.0).is_err());
    assert!(fit_ridge(&[1.0, 2.0], 2, &[1.0], 1, f64::NAN).is_err());
}
