//! The sensor model (EMVA 1288 linear model) against PHYSICS.md's worked example, and the
//! capture's statistics with stated tolerances: means within 4 standard errors, variances
//! within 4 relative standard errors `sqrt(2/(n-1))` (Poisson: `sqrt((2 + 1/lambda)/n)`),
//! rates within 3 binomial standard errors; the seeds are fixed, so each test is deterministic.

use camsim::random::RandomStream;
use camsim::sensor::model::{SensorParams, photons_per_pixel};
use camsim::sensor::noise::{CaptureSettings, Injectors, POISSON_INVERSION_MAX_MEAN, capture, poisson};
use camsim::sensor::presets::{PRESET_NAMES, preset};

use common::compare::close;

mod common;

/// Sample mean and (n - 1) variance.
fn stats(v: impl Iterator<Item = f64> + Clone) -> (f64, f64, usize) {
    let n = v.clone().count();
    let mean = v.clone().sum::<f64>() / n as f64;
    let var = v.map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, var, n)
}

fn dn_stats(v: &[u16]) -> (f64, f64, usize) {
    stats(v.iter().map(|&x| x as f64))
}

/// The mean is within 4 standard errors of `mu` and the variance within 4 relative standard
/// errors `sqrt(2/(n-1))` of `var` (Gaussian-like data).
#[track_caller]
fn check_moments(v: &[u16], mu: f64, var: f64) -> (f64, f64) {
    let (m, s2, n) = dn_stats(v);
    let se = (var / n as f64).sqrt();
    assert!((m - mu).abs() <= 4.0 * se, "mean {m} vs {mu} (4 SE = {})", 4.0 * se);
    let rel = 4.0 * (2.0 / (n - 1) as f64).sqrt();
    assert!(
        (s2 - var).abs() <= rel * var,
        "variance {s2} vs {var} (relative tolerance {rel})"
    );
    (m, s2)
}

fn example() -> SensorParams {
    preset("emva_example").unwrap()
}

fn at(p: &SensorParams, t: f64, frame: u64, seed: u64) -> CaptureSettings {
    CaptureSettings {
        iso: p.base_iso,
        exposure_time_s: t,
        frame_index: frame,
        seed,
    }
}

/// A uniform frame of `n` pixels (one row of 200 per 200 pixels).
fn flat(p: &SensorParams, photons: f64, n: usize, s: &CaptureSettings, inj: &Injectors) -> (Vec<u16>, Vec<f32>) {
    let w = 200;
    assert_eq!(n % w, 0);
    capture(&vec![photons; n], |_| 1, w, n / w, p, s, inj)
}

const NONE: Injectors = Injectors {
    gaussian_sigma_dn: 0.0,
    salt_pepper_rate: 0.0,
    impulse_rate: 0.0,
};

// ---------------------------------------------------------------- the worked example

#[test]
fn worked_example_analytic() {
    let p = example();
    let iso = p.base_iso;
    let t = 0.010;
    assert_eq!(p.system_gain(iso), 0.25);
    // Printed to 2 decimals: tolerance 0.005 (half the last digit); and the hand formula.
    let mu = p.mean_dn(1e4, 1, iso, t);
    close(mu, 1564.01, 0.005);
    close(mu, 64.0 + 0.25 * (0.6 * 1e4 + 5.0 * t), 1e-9);
    let var = p.variance_dn2(1e4, 1, iso, t);
    close(var, 375.34, 0.005);
    close(var, 0.0625 * (4.0 + 0.05) + 1.0 / 12.0 + 0.0625 * 6000.0, 1e-9);
    let snr = p.snr(1e4, 1, iso, t);
    close(snr, 77.42, 0.005);
    close(20.0 * snr.log10(), 37.78, 0.005);
    // PHYSICS.md's form of the SNR gives the same number.
    close(
        snr,
        6000.0 / (4.0 + 0.05 + (1.0 / 12.0) / 0.0625 + 6000.0_f64).sqrt(),
        1e-9,
    );
    // The ADC clips first.
    close(p.saturation_e(iso), 16_124.0, 1e-9);
    assert!(p.saturation_e(iso) < p.full_well_e);
    close(p.snr_max(iso), 127.0, 0.05);
    close(p.dark_variance_dn2(iso, t), 0.3365, 0.00005);
    close(p.dynamic_range_db(iso), 75.2, 0.05);
    println!(
        "mu_y {mu:.4} DN, sigma_y^2 {var:.4} DN^2, SNR {snr:.4}, mu_e.sat {}, SNR_max {:.3}, DR {:.3} dB \
         (exact SNR = 1 threshold: {:.3} dB)",
        p.saturation_e(iso),
        p.snr_max(iso),
        p.dynamic_range_db(iso),
        20.0 * (p.saturation_e(iso) / p.sensitivity_threshold_exact_e(iso)).log10()
    );
    // The exact threshold is the root of SNR = 1 in electrons.
    let e = p.sensitivity_threshold_exact_e(iso);
    let k = p.system_gain(iso);
    close(e / (p.dark_variance_dn2(iso, 0.0) / (k * k) + e).sqrt(), 1.0, 1e-12);
    // ISO doubles the analog gain; the ADC then clips at half the electrons.
    assert_eq!(p.system_gain(2.0 * iso), 0.5);
    close(p.saturation_e(2.0 * iso), 8062.0, 1e-9);
    // The expected signal clips where the model saturates.
    close(p.expected_dn(1e6, 1, iso, t), 4095.0, 1e-9);
    close(p.expected_dn(1e4, 1, iso, t), mu, 1e-9);
}

#[test]
fn simulation_matches_worked_example() {
    let p = example();
    let n = 40_000;
    let (raw, expected) = flat(&p, 1e4, n, &at(&p, 0.010, 0, 11), &NONE);
    let (m, v) = check_moments(&raw, 1564.0125, 375.3365);
    println!("40k pixels at mu_p = 1e4: mean {m:.3} DN (1564.01), variance {v:.2} DN^2 (375.34)");
    assert!(expected.iter().all(|&e| e == 1564.0125_f32));
}

/// EMVA 1288's photon transfer: per level, two frames; mean = (mean A + mean B) / 2,
/// temporal variance = var(A - B) / 2; the dark pair is subtracted; `K` is the slope.
#[test]
fn photon_transfer_recovers_system_gain() {
    let p = example();
    let n = 40_000;
    let t = 0.010;
    // 8 pairs of 40k-pixel frames per level: the variance's relative standard error is
    // sqrt(2 / 320k) = 0.25 %, so the 1 % tolerance is 4 standard errors (one pair alone: 0.7 %).
    let pairs = 8u64;
    let level = |photons: f64| {
        let (mut mean, mut var) = (0.0, 0.0);
        for k in 0..pairs {
            let (a, _) = flat(&p, photons, n, &at(&p, t, 2 * k, 5), &NONE);
            let (b, _) = flat(&p, photons, n, &at(&p, t, 2 * k + 1, 5), &NONE);
            let (ma, _, _) = dn_stats(&a);
            let (mb, _, _) = dn_stats(&b);
            let (_, vd, _) = stats(a.iter().zip(&b).map(|(&x, &y)| x as f64 - y as f64));
            mean += 0.5 * (ma + mb) / pairs as f64;
            var += 0.5 * vd / pairs as f64;
        }
        (mean, var)
    };
    let (md, vd) = level(0.0);
    // The bright level at 60 % of saturation (9600 of 16124 e-), within EMVA's 70 % limit.
    let (mb, vb) = level(1.6e4);
    let k = (vb - vd) / (mb - md);
    println!("photon transfer: dark {md:.3} DN / {vd:.4} DN^2, bright {mb:.2} DN / {vb:.2} DN^2, K = {k:.5}");
    assert!((k - 0.25).abs() <= 0.01 * 0.25, "K = {k}");
    // The dark variance: the model's K^2 sigma_d^2 + 1/12 = 0.3365 DN^2 treats the rounding as
    // independent uniform noise, which at sigma = 0.5 DN it is not quite: the exact variance of
    // round(64 + 0.25 (Poisson(0.05) + N(0, 4))) is 0.32888 DN^2 (summed over the Poisson terms
    // with the normal CDF per DN bin, off line), 2.3 % below. The simulation must give that.
    let exact = 0.328_88;
    close(vd, exact, 4.0 * exact * (2.0 / (pairs * n as u64) as f64).sqrt());
}

// ---------------------------------------------------------------- Poisson and Gaussian

/// A sensor that counts electrons: QE 1, K = 1 DN/e-, no read noise, no dark current, black
/// level 10 DN; every DN is `electrons + 10` exactly, so no quantisation effect.
fn counter() -> SensorParams {
    SensorParams {
        quantum_efficiency: [1.0; 3],
        full_well_e: 4000.0,
        read_noise_e: 0.0,
        dark_current_e_per_s: 0.0,
        conversion_gain_dn_per_e: 1.0,
        base_iso: 100.0,
        black_level_dn: 10.0,
        bits: 12,
        temporal_noise: true,
        ..SensorParams::ideal()
    }
}

#[test]
fn poisson_zero_probability() {
    let p = counter();
    let n = 100_000;
    let (raw, _) = flat(&p, 2.0, n, &at(&p, 0.01, 0, 3), &NONE);
    let p0 = raw.iter().filter(|&&v| v == 10).count() as f64 / n as f64;
    println!("P(0 electrons) at mean 2: {p0:.5} (0.1353)");
    close(p0, 0.1353, 0.003);
    close(p0, (-2.0f64).exp(), 0.003);
    let (m, v, _) = dn_stats(&raw);
    close(m - 10.0, 2.0, 4.0 * (2.0 / n as f64).sqrt());
    close(v, 2.0, 4.0 * 2.0 * ((2.0 + 0.5) / n as f64).sqrt());
}

fn poisson_pmf(lambda: f64, k: u32) -> f64 {
    let ln_fact: f64 = (2..=k).map(|i| (i as f64).ln()).sum();
    (-lambda + k as f64 * lambda.ln() - ln_fact).exp()
}

#[test]
fn poisson_sampler_mean_equals_variance() {
    // Either side of the switch from inversion to PTRS, and far beyond.
    let s = POISSON_INVERSION_MAX_MEAN;
    let n = 200_000;
    for (i, &lambda) in [0.3, 2.0, 7.5, s * (1.0 - 1e-9), s, s * 1.001, 30.0, 1000.0, 1e5, 1e8]
        .iter()
        .enumerate()
    {
        let mut rng = RandomStream::sensor(17, i as u64, 0, 0);
        let draws: Vec<f64> = (0..n).map(|_| poisson(&mut rng, lambda)).collect();
        assert!(draws.iter().all(|&k| k >= 0.0 && k.fract() == 0.0));
        let (m, v, _) = stats(draws.iter().copied());
        let se_m = (lambda / n as f64).sqrt();
        let rel_v = 4.0 * ((2.0 + 1.0 / lambda) / n as f64).sqrt();
        println!(
            "Poisson {lambda}: mean {m:.5}, variance {v:.5} (relative {:.5})",
            v / lambda
        );
        assert!((m - lambda).abs() <= 4.0 * se_m, "mean {m} at {lambda}");
        assert!((v / lambda - 1.0).abs() <= rel_v, "variance {v} at {lambda}");
    }
}

#[test]
fn poisson_sampler_chi_square() {
    // Each side of the switch and well into PTRS: chi-square over the bins with an expected
    // count >= 20 plus the two tails; reject above df + 4 sqrt(2 df) (p < 1e-3).
    let n = 200_000;
    for (i, &lambda) in [5.0f64, 9.9, 10.0, 25.0, 200.0].iter().enumerate() {
        let mut rng = RandomStream::sensor(99, i as u64, 0, 0);
        let kmax = (lambda + 12.0 * lambda.sqrt() + 20.0) as usize;
        let mut hist = vec![0u64; kmax + 1];
        for _ in 0..n {
            let k = poisson(&mut rng, lambda) as usize;
            hist[k.min(kmax)] += 1;
        }
        let pmf: Vec<f64> = (0..=kmax as u32).map(|k| poisson_pmf(lambda, k)).collect();
        let (mut chi2, mut df) = (0.0, 0usize);
        let (mut lo_o, mut lo_e, mut hi_o, mut hi_e) = (0.0, 0.0, 0.0, 0.0);
        let mode = lambda as usize;
        for k in 0..=kmax {
            let e = pmf[k] * n as f64;
            let o = hist[k] as f64;
            if e >= 20.0 {
                chi2 += (o - e) * (o - e) / e;
                df += 1;
            } else if k < mode {
                lo_o += o;
                lo_e += e;
            } else {
                hi_o += o;
                hi_e += e;
            }
        }
        for (o, e) in [(lo_o, lo_e), (hi_o, hi_e)] {
            if e >= 5.0 {
                chi2 += (o - e) * (o - e) / e;
                df += 1;
            } else {
                assert!(o <= e + 4.0 * e.sqrt() + 5.0, "tail {o} vs {e}");
            }
        }
        let df = df - 1;
        let limit = df as f64 + 4.0 * (2.0 * df as f64).sqrt();
        println!("Poisson {lambda}: chi2 {chi2:.1} over {df} df (limit {limit:.1})");
        assert!(chi2 <= limit, "chi2 {chi2} > {limit} at lambda {lambda}");
    }
}

#[test]
fn gaussian_sampler_moments() {
    let n = 200_000;
    let mut rng = RandomStream::sensor(4, 5, 6, 7);
    let (m, v, _) = stats((0..n).map(|_| rng.normal()).collect::<Vec<_>>().into_iter());
    close(m, 0.0, 4.0 / (n as f64).sqrt());
    close(v, 1.0, 4.0 * (2.0 / (n - 1) as f64).sqrt());
}

// ---------------------------------------------------------------- quantisation and clipping

#[test]
fn quantisation_residual_is_one_twelfth() {
    // The noise-free ideal sensor on a ramp: raw - expected is the rounding residual alone,
    // uniform on [-1/2, 1/2]. Its variance estimate has a relative standard error of
    // sqrt(0.8 / n) = 0.28 % at n = 1e5, so 2 % is 7 standard errors.
    let p = SensorParams::ideal();
    let (w, h) = (400, 250);
    let photons: Vec<f64> = (0..w * h).map(|i| 100.0 + 0.037_1 * i as f64).collect();
    let s = at(&p, 0.01, 0, 0);
    let (raw, expected) = capture(&photons, |_| 1, w, h, &p, &s, &NONE);
    let residual = raw.iter().zip(&expected).map(|(&r, &e)| r as f64 - e as f64);
    assert!(residual.clone().all(|r| r.abs() <= 0.5 + 1e-3));
    for (e, ph) in expected.iter().zip(&photons) {
        assert_eq!(*e, *ph as f32);
    }
    let (_, v, _) = stats(residual);
    println!("quantisation residual variance {v:.5} DN^2 (1/12 = {:.5})", 1.0 / 12.0);
    close(v, 1.0 / 12.0, 0.02 / 12.0);
}

#[test]
fn full_well_clips_before_the_adc() {
    // K = 0.1 DN/e-: the ADC would clip at 40 310 e-, the 20 ke- well clips first.
    let p = SensorParams {
        conversion_gain_dn_per_e: 0.1,
        read_noise_e: 0.0,
        ..example()
    };
    let iso = p.base_iso;
    assert_eq!(p.saturation_e(iso), 20_000.0);
    let (raw, expected) = flat(&p, 1e6, 4000, &at(&p, 0.01, 0, 1), &NONE);
    assert!(raw.iter().all(|&v| v == 2064), "{:?}", &raw[..8]);
    assert!(expected.iter().all(|&e| e == 2064.0));
}

#[test]
fn adc_clips_at_both_ends() {
    let p = example();
    let (raw, expected) = flat(&p, 1e6, 4000, &at(&p, 0.01, 0, 1), &NONE);
    assert!(raw.iter().all(|&v| v == 4095));
    assert!(expected.iter().all(|&e| e == 4095.0));
    // Black level 0, K = 1, read noise 5 e- in the dark: P(DN = 0) = P(N(0, 25) < 1/2) = Phi(0.1).
    let p = SensorParams {
        black_level_dn: 0.0,
        conversion_gain_dn_per_e: 1.0,
        read_noise_e: 5.0,
        dark_current_e_per_s: 0.0,
        ..example()
    };
    let n = 100_000;
    let (raw, _) = flat(&p, 0.0, n, &at(&p, 0.01, 0, 1), &NONE);
    let p0 = raw.iter().filter(|&&v| v == 0).count() as f64 / n as f64;
    let phi = 0.539_827_837_277_029; // Phi(0.1)
    println!("P(DN = 0) in the dark with black level 0: {p0:.4} ({phi:.4})");
    close(p0, phi, 3.0 * (phi * (1.0 - phi) / n as f64).sqrt());
}

// ---------------------------------------------------------------- fixed and temporal noise

#[test]
fn fixed_pattern_is_fixed_and_temporal_noise_is_not() {
    let p = SensorParams {
        prnu: 0.01,
        dsnu_e: 3.0,
        ..example()
    };
    let n = 40_000;
    let t = 0.01;
    let (a, _) = flat(&p, 1e4, n, &at(&p, t, 0, 8), &NONE);
    let (b, _) = flat(&p, 1e4, n, &at(&p, t, 1, 8), &NONE);
    let k2 = 0.0625;
    let temporal = p.variance_dn2(1e4, 1, p.base_iso, t);
    // The difference cancels the fixed pattern: var(A - B) / 2 is the temporal variance.
    let (_, vd, _) = stats(a.iter().zip(&b).map(|(&x, &y)| x as f64 - y as f64));
    let rel = 4.0 * (2.0 / (n - 1) as f64).sqrt();
    println!("var(A - B)/2 = {:.2} DN^2 (temporal {temporal:.2})", vd / 2.0);
    assert!((vd / 2.0 - temporal).abs() <= rel * temporal);
    // One frame's spatial variance adds the fixed pattern: K^2 (prnu^2 (lambda^2 + lambda) + dsnu^2).
    let lambda = 6000.0;
    let fpn = k2 * (1e-4 * (lambda * lambda + lambda) + 9.0);
    let (_, va, _) = dn_stats(&a);
    println!("spatial variance {va:.2} DN^2 (temporal {temporal:.2} + fixed {fpn:.2})");
    assert!((va - (temporal + fpn)).abs() <= rel * (temporal + fpn));
    // Temporal noise differs from frame to frame and from seed to seed.
    let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
    assert!(same < n / 10, "{same} of {n} pixels equal across frames");
    let (c, _) = flat(&p, 1e4, n, &at(&p, t, 0, 9), &NONE);
    assert_ne!(a, c);
    // Without temporal noise every frame and seed is the same picture of the fixed pattern...
    let quiet = SensorParams {
        temporal_noise: false,
        ..p
    };
    let (q0, _) = flat(&quiet, 1e4, n, &at(&quiet, t, 0, 8), &NONE);
    let (q5, _) = flat(&quiet, 1e4, n, &at(&quiet, t, 5, 123), &NONE);
    assert_eq!(q0, q5);
    let (_, vq, _) = dn_stats(&q0);
    let fpn_quiet = k2 * (1e-4 * lambda * lambda + 9.0) + 1.0 / 12.0;
    assert!((vq - fpn_quiet).abs() <= rel * fpn_quiet, "{vq} vs {fpn_quiet}");
    // ...and another sensor seed is another pattern.
    let other = SensorParams {
        sensor_seed: 2,
        ..quiet
    };
    let (o, _) = flat(&other, 1e4, n, &at(&other, t, 0, 8), &NONE);
    assert_ne!(q0, o);
}

#[test]
fn defects_at_their_rates_and_fixed() {
    let p = SensorParams {
        hot_pixel_rate: 0.01,
        dead_pixel_rate: 0.02,
        stuck_pixel_rate: 0.01,
        ..example()
    };
    let n = 100_000;
    let frames: Vec<Vec<u16>> = (0..5).map(|f| flat(&p, 1e4, n, &at(&p, 0.01, f, 2), &NONE).0).collect();
    let (mut hot, mut dead, mut stuck, mut stuck_sum) = (0usize, 0usize, 0usize, 0.0);
    for i in 0..n {
        let v = frames[0][i];
        let constant = frames.iter().all(|f| f[i] == v);
        match v {
            4095 => {
                assert!(constant);
                hot += 1;
            }
            64 => {
                assert!(constant, "a dead pixel reads the black level in every frame");
                dead += 1;
            }
            _ if constant => {
                stuck += 1;
                stuck_sum += v as f64;
            }
            _ => {}
        }
    }
    for (name, count, rate) in [("hot", hot, 0.01), ("dead", dead, 0.02), ("stuck", stuck, 0.01)] {
        let measured = count as f64 / n as f64;
        let se = (rate * (1.0 - rate) / n as f64).sqrt();
        println!("{name} pixels: {measured:.5} (rate {rate}, 3 SE = {:.5})", 3.0 * se);
        close(measured, rate, 3.0 * se);
    }
    // Stuck values are uniform over 0..=4095: mean 2047.5, standard deviation 1182.4.
    let mean = stuck_sum / stuck as f64;
    close(mean, 2047.5, 4.0 * 1182.4 / (stuck as f64).sqrt());
}

// ---------------------------------------------------------------- injectors

#[test]
fn injectors_at_their_rates() {
    // The ideal sensor gives exactly 2000 DN everywhere; each injector alone on top.
    let p = SensorParams::ideal();
    let n = 100_000;
    let s = at(&p, 0.01, 0, 21);
    let max = 65_535u16;
    let se = |rate: f64| (rate * (1.0 - rate) / n as f64).sqrt();

    let inj = Injectors {
        salt_pepper_rate: 0.05,
        ..NONE
    };
    let (raw, _) = flat(&p, 2000.0, n, &s, &inj);
    let pepper = raw.iter().filter(|&&v| v == 0).count() as f64 / n as f64;
    let salt = raw.iter().filter(|&&v| v == max).count() as f64 / n as f64;
    assert!(raw.iter().all(|&v| v == 0 || v == max || v == 2000));
    println!(
        "salt and pepper: {:.5} (0.05), pepper {pepper:.5}, salt {salt:.5} (0.025)",
        salt + pepper
    );
    close(salt + pepper, 0.05, 3.0 * se(0.05));
    close(pepper, 0.025, 3.0 * se(0.025));
    close(salt, 0.025, 3.0 * se(0.025));
    // Temporal: another frame hits other pixels.
    let (raw1, _) = flat(&p, 2000.0, n, &at(&p, 0.01, 1, 21), &inj);
    assert_ne!(raw, raw1);

    let inj = Injectors {
        impulse_rate: 0.03,
        ..NONE
    };
    let (raw, _) = flat(&p, 2000.0, n, &s, &inj);
    let hit: Vec<f64> = raw.iter().filter(|&&v| v != 2000).map(|&v| v as f64).collect();
    let rate = 0.03 * (1.0 - 1.0 / 65_536.0); // a uniform value can land on 2000
    let measured = hit.len() as f64 / n as f64;
    println!("impulse: {measured:.5} (0.03)");
    close(measured, rate, 3.0 * se(rate));
    let (m, _, _) = stats(hit.iter().copied());
    close(m, 32_767.5, 4.0 * 18_918.9 / (hit.len() as f64).sqrt());

    let inj = Injectors {
        gaussian_sigma_dn: 3.0,
        ..NONE
    };
    let (raw, _) = flat(&p, 2000.0, n, &s, &inj);
    // Rounded N(0, 9) on an integer: variance 9 + 1/12 (Sheppard).
    let (m, v) = check_moments(&raw, 2000.0, 9.0 + 1.0 / 12.0);
    println!("Gaussian injector: mean {m:.4}, variance {v:.4} (9.0833)");
}

// ---------------------------------------------------------------- determinism, gain, dark

#[test]
fn bit_identical_for_any_thread_count() {
    let p = SensorParams {
        prnu: 0.01,
        dsnu_e: 2.0,
        hot_pixel_rate: 0.001,
        dead_pixel_rate: 0.001,
        stuck_pixel_rate: 0.001,
        ..example()
    };
    let inj = Injectors {
        gaussian_sigma_dn: 1.5,
        salt_pepper_rate: 0.01,
        impulse_rate: 0.01,
    };
    let (w, h) = (257, 131);
    let photons: Vec<f64> = (0..w * h)
        .map(|i| (i % 977) as f64 * 20.0 + 0.5 * (i % 7) as f64)
        .collect();
    let s = at(&p, 0.02, 3, 77);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| capture(&photons, |i| (i % w + i / w) % 3, w, h, &p, &s, &inj))
    };
    let (r1, e1) = run(1);
    for threads in [2, 3] {
        let (r, e) = run(threads);
        assert_eq!(r1, r);
        assert!(e1.iter().zip(&e).all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}

#[test]
fn iso_and_temperature_scale_the_signal() {
    let p = SensorParams {
        read_noise_e: 0.0,
        ..counter()
    };
    let n = 40_000;
    // ISO 400 on base 100: K = 4; 100 electrons -> 400 DN above black.
    let s = CaptureSettings {
        iso: 400.0,
        ..at(&p, 0.01, 0, 6)
    };
    let (raw, expected) = flat(&p, 100.0, n, &s, &NONE);
    assert!(expected.iter().all(|&e| e == 410.0));
    let (m, _, _) = dn_stats(&raw);
    close(m - 10.0, 400.0, 4.0 * 4.0 * (100.0 / n as f64).sqrt());
    // Dark current 5 e-/s at 25 C doubling every 6 C: at 37 C, 20 e-/s; 2 s -> 40 e-.
    let hot = SensorParams {
        dark_current_e_per_s: 5.0,
        temperature_c: 37.0,
        reference_temperature_c: 25.0,
        dark_doubling_c: 6.0,
        ..p
    };
    close(hot.dark_current_at_temperature_e_per_s(), 20.0, 1e-12);
    let (raw, _) = flat(&hot, 0.0, n, &at(&hot, 2.0, 0, 6), &NONE);
    let (m, v, _) = dn_stats(&raw);
    close(m - 10.0, 40.0, 4.0 * (40.0 / n as f64).sqrt());
    close(v, 40.0, 4.0 * 40.0 * ((2.0 + 1.0 / 40.0) / n as f64).sqrt());
}

#[test]
fn channels_use_their_quantum_efficiency() {
    let p = preset("phone").unwrap();
    let s = at(&p, 0.01, 0, 1);
    let (w, h) = (4, 2);
    let (_, expected) = capture(&[1000.0; 8], |i| i % 3, w, h, &p, &s, &NONE);
    for (i, &e) in expected.iter().enumerate() {
        let want = p.expected_dn(1000.0, i % 3, p.base_iso, 0.01);
        assert_eq!(e, want as f32);
    }
    assert!(expected[0] != expected[1] && expected[1] != expected[2]);
}

// ---------------------------------------------------------------- presets and parameters

#[test]
fn presets_are_valid_and_match_their_sources() {
    for name in PRESET_NAMES {
        let p = preset(name).unwrap();
        p.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "{name}: base ISO {:.1}, K {:.4} DN/e-, saturation {:.0} e-, DR {:.1} dB",
            p.base_iso,
            p.system_gain(p.base_iso),
            p.saturation_e(p.base_iso),
            p.dynamic_range_db(p.base_iso)
        );
    }
    assert!(preset("nonexistent").is_none());
    let imx174 = preset("imx174").unwrap();
    assert_eq!(
        (imx174.full_well_e, imx174.read_noise_e, imx174.bits),
        (32_700.0, 6.8, 12)
    );
    assert_eq!((imx174.quantum_efficiency[1], imx174.pixel_pitch_um), (0.77, 5.86));
    // The ADC range ends at the full well at base ISO.
    close(imx174.saturation_e(imx174.base_iso), 32_700.0, 1e-6);
    let imx455 = preset("imx455").unwrap();
    assert_eq!(
        (imx455.full_well_e, imx455.bits, imx455.pixel_pitch_um),
        (51_000.0, 16, 3.76)
    );
    assert!((1.0..=3.5).contains(&imx455.read_noise_e));
    let phone = preset("phone").unwrap();
    assert_eq!((phone.full_well_e, phone.read_noise_e, phone.bits), (6000.0, 5.0, 10));
    assert_eq!(
        (phone.prnu, phone.black_level_dn, phone.pixel_pitch_um),
        (0.007, 64.0, 1.4)
    );
    // Base ISO = ISO 12232 saturation speed: H_sat = 78 / S saturates the sensor.
    for p in [imx174, imx455, phone] {
        let h_sat = 78.0 / p.base_iso;
        let eta = p.quantum_efficiency.iter().copied().fold(0.0, f64::max);
        close(
            eta * photons_per_pixel(h_sat, p.pixel_pitch_um),
            p.saturation_e(p.base_iso),
            1e-6,
        );
    }
    // The ideal preset is the ideal sensor with, like every preset, its saturation-based
    // speed as base ISO (98.6: 65 535 e- of 4.5 um pixels saturate at 0.791 lux s).
    let ideal = preset("ideal").unwrap();
    let want = SensorParams::ideal();
    assert_eq!(
        ideal,
        SensorParams {
            base_iso: want.saturation_based_iso(),
            ..want
        }
    );
    close(ideal.base_iso, 78.0 / (65_535.0 / photons_per_pixel(1.0, 4.5)), 1e-9);
    assert!(!ideal.temporal_noise);
}

#[test]
fn photons_per_pixel_at_555nm() {
    // PHYSICS.md: 1 lux s of 555 nm light is 4.09e3 photons per µm².
    close(photons_per_pixel(1.0, 1.0), 4.09e3, 5.0);
    close(photons_per_pixel(0.5, 2.0), 2.0 * photons_per_pixel(1.0, 1.0), 1e-9);
}

#[test]
fn invalid_parameters_are_rejected() {
    let p = example();
    assert!(p.validate().is_ok());
    let bad = [
        SensorParams { bits: 17, ..p },
        SensorParams { bits: 0, ..p },
        SensorParams {
            black_level_dn: 4095.0,
            ..p
        },
        SensorParams {
            quantum_efficiency: [0.5, 1.2, 0.5],
            ..p
        },
        SensorParams {
            hot_pixel_rate: 0.6,
            dead_pixel_rate: 0.6,
            ..p
        },
        SensorParams {
            full_well_e: f64::NAN,
            ..p
        },
        SensorParams {
            conversion_gain_dn_per_e: 0.0,
            ..p
        },
    ];
    for b in bad {
        assert!(b.validate().is_err(), "{b:?}");
    }
}
