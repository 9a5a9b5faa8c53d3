//! Statistical and known-answer tests of the BSDFs in `camsim::material`.
//!
//! * Chi-square goodness of fit of `Bsdf::sample` against `Bsdf::pdf`, after pbrt-v3's
//!   `chi2test` / Mitsuba 3's `ChiSquareTest`: histogram of 10^6 samples on a (theta, phi)
//!   grid over the upper hemisphere, plus one bin for the samples `sample` rejects (returns
//!   `None`); expected counts from Simpson quadrature of the pdf over each cell in
//!   (cos theta, phi); cells with expected count < 5 pooled; p-value from the regularised
//!   upper incomplete gamma function; rejection at significance 0.01 with the Sidak correction
//!   over all chi-square tests in this file.
//! * Consistency of `sample` with `eval` / `pdf`, reciprocity, white-furnace energy bounds
//!   with tolerances of three standard errors, and quadrature known answers for GGX.
//!
//! All random numbers come from a hand-written SplitMix64 with fixed seeds, so the tests are
//! deterministic.

use camsim::material::ggx::Ggx;
use camsim::material::{Bsdf, BsdfSample};
use camsim::math::*;
use camsim::random::{RandomStream, mix64};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

// ---------------------------------------------------------------------------------------
// Random numbers: camsim's stream (camsim::random: SplitMix64 of Steele, Lea and Flood, "Fast
// Splittable Pseudorandom Number Generators", OOPSLA 2014).

struct Rng(RandomStream);

impl Rng {
    /// The stream starts at a hash of `seed`, so nearby seeds give unrelated, non-overlapping
    /// (for these test lengths) stretches of the single 2^64-periodic sequence.
    fn new(seed: u64) -> Self {
        Rng(RandomStream::seeded(mix64(seed ^ 0x2545_F491_4F6C_DD1D)))
    }

    /// Uniform in [0, 1) with 24 random bits.
    fn next_f32(&mut self) -> f32 {
        self.0.next_f32()
    }

    fn next_vec2(&mut self) -> Vec2 {
        vec2(self.next_f32(), self.next_f32())
    }

    /// Uniform direction on the upper hemisphere with `z` in (0, 1].
    fn hemisphere(&mut self) -> Vec3 {
        let z = 1.0 - self.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * self.next_f32();
        vec3(r * phi.cos(), r * phi.sin(), z)
    }
}

// ---------------------------------------------------------------------------------------
// Regularised incomplete gamma function (Numerical Recipes, 2nd ed., section 6.2).

/// ln Gamma(x) for x > 0, Lanczos approximation (|error| < 2e-10).
fn ln_gamma(x: f64) -> f64 {
    const COF: [f64; 6] = [
        76.180_091_729_471_46,
        -86.505_320_329_416_77,
        24.014_098_240_830_91,
        -1.231_739_572_450_155,
        0.120_865_097_386_617_9e-2,
        -0.539_523_938_495_3e-5,
    ];
    let tmp = x + 5.5;
    let tmp = tmp - (x + 0.5) * tmp.ln();
    let mut ser = 1.000_000_000_190_015;
    let mut y = x;
    for c in COF {
        y += 1.0;
        ser += c / y;
    }
    -tmp + (2.506_628_274_631_000_5 * ser / x).ln()
}

/// Q(a, x) = Gamma(a, x) / Gamma(a): series for x < a + 1, Lentz continued fraction otherwise.
fn gamma_q(a: f64, x: f64) -> f64 {
    assert!(a > 0.0 && x >= 0.0);
    if x == 0.0 {
        return 1.0;
    }
    let prefactor = (-x + a * x.ln() - ln_gamma(a)).exp();
    const EPS: f64 = 1e-15;
    const MAX_ITER: usize = 1_000_000;
    if x < a + 1.0 {
        let (mut ap, mut del) = (a, 1.0 / a);
        let mut sum = del;
        for _ in 0..MAX_ITER {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * EPS {
                return 1.0 - sum * prefactor;
            }
        }
    } else {
        const FPMIN: f64 = 1e-300;
        let not_tiny = |v: f64| if v.abs() < FPMIN { FPMIN } else { v };
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / FPMIN;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..MAX_ITER {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = 1.0 / not_tiny(an * d + b);
            c = not_tiny(b + an / c);
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < EPS {
                return prefactor * h;
            }
        }
    }
    panic!("incomplete gamma did not converge for a = {a}, x = {x}");
}

/// P(X >= chi2) for a chi-square variable with `dof` degrees of freedom.
fn chi2_p_value(chi2: f64, dof: usize) -> f64 {
    gamma_q(0.5 * dof as f64, 0.5 * chi2)
}

#[test]
fn incomplete_gamma_known_values() {
    for x in [0.1, 1.0, 3.0, 10.0] {
        // Q(1, x) = exp(-x); chi-square with 2 dof: p = exp(-chi2 / 2).
        assert!((gamma_q(1.0, x) - (-x).exp()).abs() < 1e-12);
        assert!((chi2_p_value(x, 2) - (-x / 2.0).exp()).abs() < 1e-12);
    }
    // Tabulated upper quantiles of the chi-square distribution (5-6 significant digits).
    assert!((chi2_p_value(18.307, 10) - 0.05).abs() < 1e-4);
    assert!((chi2_p_value(1106.969, 1000) - 0.01).abs() < 1e-4);
    assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-9);
}

// ---------------------------------------------------------------------------------------
// Spherical grid and quadrature.

/// Cells bounded by the latitudes `theta_edges` (increasing, from 0) and `phi_res` uniform
/// azimuth intervals over [0, 2 pi).
struct Grid {
    theta_edges: Vec<f64>,
    phi_res: usize,
}

/// Simpson intervals per cell and axis (even).
const SIMPSON_N: usize = 8;

impl Grid {
    /// `theta_res` uniform theta cells over the upper hemisphere.
    fn hemisphere(theta_res: usize, phi_res: usize) -> Self {
        Self::with_breaks(&[0.0, FRAC_PI_2], 2 * theta_res, phi_res)
    }

    /// Cells over [0, pi] with edges at every latitude of `breaks` (which must start at 0
    /// and end at the pole or horizon); each segment between breaks gets about
    /// `theta_res * len / pi` (at least one) uniform cells. Discontinuities of the integrand
    /// must lie on edges: Simpson's rule then only sees smooth functions.
    fn with_breaks(breaks: &[f64], theta_res: usize, phi_res: usize) -> Self {
        let mut theta_edges = vec![breaks[0]];
        for w in breaks.windows(2) {
            let len = w[1] - w[0];
            if len <= 1e-9 {
                continue;
            }
            let cells = ((theta_res as f64 * len / PI).round() as usize).max(1);
            theta_edges.extend((1..=cells).map(|k| w[0] + len * k as f64 / cells as f64));
        }
        Grid { theta_edges, phi_res }
    }

    fn theta_res(&self) -> usize {
        self.theta_edges.len() - 1
    }

    fn cells(&self) -> usize {
        self.theta_res() * self.phi_res
    }

    fn cell_of(&self, w: Vec3) -> usize {
        let theta = (w.z.clamp(-1.0, 1.0) as f64).acos();
        let mut phi = (w.y as f64).atan2(w.x as f64);
        if phi < 0.0 {
            phi += TAU;
        }
        let i = (self.theta_edges.partition_point(|&e| e <= theta).max(1) - 1).min(self.theta_res() - 1);
        let j = ((phi / TAU * self.phi_res as f64) as usize).min(self.phi_res - 1);
        i * self.phi_res + j
    }

    /// Integral of `f` (a density per steradian) over every cell: composite Simpson in
    /// (cos theta, phi), where d(omega) = d(cos theta) d(phi). The integrands may jump across
    /// cell edges (e.g. the cut-off at the horizon `z <= 0`), so the Simpson nodes on a
    /// latitude edge are moved into their cell by 1e-3 of a sub-interval: each cell then sees
    /// its one-sided limit (the resulting error is ~1e-3 h f', negligible).
    fn integrate(&self, f: impl Fn(Vec3) -> f32) -> Vec<f64> {
        let n = SIMPSON_N;
        let dphi = TAU / self.phi_res as f64;
        let hp = dphi / n as f64;
        let weight = |k: usize| match k {
            0 => 1.0,
            k if k == n => 1.0,
            k if k % 2 == 1 => 4.0,
            _ => 2.0,
        };
        let mut out = vec![0.0; self.cells()];
        for i in 0..self.theta_res() {
            let c0 = self.theta_edges[i].cos();
            let c1 = self.theta_edges[i + 1].cos();
            let hc = (c0 - c1) / n as f64;
            for j in 0..self.phi_res {
                let phi0 = j as f64 * dphi;
                let mut sum = 0.0;
                for a in 0..=n {
                    let c = match a {
                        0 => c1 + 1e-3 * hc,
                        a if a == n => c0 - 1e-3 * hc,
                        a => c1 + a as f64 * hc,
                    };
                    let s = (1.0 - c * c).max(0.0).sqrt();
                    for b in 0..=n {
                        let phi = phi0 + b as f64 * hp;
                        let w = vec3((s * phi.cos()) as f32, (s * phi.sin()) as f32, c as f32);
                        sum += weight(a) * weight(b) * f(w) as f64;
                    }
                }
                out[i * self.phi_res + j] = sum * hc * hp / 9.0;
            }
        }
        out
    }

    /// Integral of `f` over the whole grid.
    fn total(&self, f: impl Fn(Vec3) -> f32) -> f64 {
        self.integrate(f).iter().sum()
    }
}

// ---------------------------------------------------------------------------------------
// Chi-square test.

const CHI2_SAMPLES: usize = 1_000_000;
const CHI2_THETA_RES: usize = 40;
const CHI2_PHI_RES: usize = 80;
/// pbrt's minimum expected count per (pooled) cell.
const MIN_EXPECTED: f64 = 5.0;
const SIGNIFICANCE: f64 = 0.01;
/// Number of chi-square tests in this file (5 BSDF configurations x 4 angles), for the
/// Sidak correction: each test rejects at `1 - (1 - 0.01)^(1/20)`, so the whole file
/// rejects a correct sampler with probability 0.01.
const NUM_CHI2_TESTS: usize = 20;
const THETA_O_DEG: [f32; 4] = [0.0, 30.0, 60.0, 80.0];
/// Absolute tolerance on integrals of smooth densities computed with `Grid::integrate`
/// (Simpson, error O(h^4); the measured error on the exactly-known integrals below is
/// ~1e-6, this bound leaves a large margin).
const QUAD_TOL: f64 = 1e-3;

fn conductor(color: Vec3, alpha: f32) -> Bsdf {
    Bsdf::Conductor { color, alpha }
}

fn plastic(diffuse: Vec3, ior: f32, alpha: f32) -> Bsdf {
    Bsdf::plastic(diffuse, ior, alpha)
}

fn wo_at(theta_deg: f32) -> Vec3 {
    // Off-grid azimuth so that lobes do not line up with cell boundaries.
    let (st, ct) = theta_deg.to_radians().sin_cos();
    let phi = 0.7f32;
    vec3(st * phi.cos(), st * phi.sin(), ct)
}

fn check_sample(s: &BsdfSample) {
    assert!(s.wi.z > 0.0, "sample below the surface: {s:?}");
    assert!((s.wi.length() - 1.0).abs() < 1e-4, "non-unit wi: {s:?}");
    assert!(s.pdf > 0.0 && s.pdf.is_finite(), "bad pdf: {s:?}");
    let w = s.weight;
    assert!(w.is_finite() && w.min_element() >= 0.0, "bad weight: {s:?}");
}

/// Runs one goodness-of-fit test; returns (p-value, integral of the pdf over the upper
/// hemisphere) or a description of a structural failure.
fn chi2_test(bsdf: &Bsdf, wo: Vec3, seed: u64) -> Result<(f64, f64), String> {
    let grid = Grid::hemisphere(CHI2_THETA_RES, CHI2_PHI_RES);
    let n = CHI2_SAMPLES as f64;
    let mut rng = Rng::new(seed);
    // Last bin: samples rejected by `sample` (reflections below the surface).
    let mut observed = vec![0.0f64; grid.cells() + 1];
    for _ in 0..CHI2_SAMPLES {
        let u_lobe = rng.next_f32();
        let u = rng.next_vec2();
        match bsdf.sample(wo, u_lobe, u) {
            Some(s) => {
                check_sample(&s);
                observed[grid.cell_of(s.wi)] += 1.0;
            }
            None => observed[grid.cells()] += 1.0,
        }
    }
    let mut expected: Vec<f64> = grid.integrate(|wi| bsdf.pdf(wo, wi));
    let integral: f64 = expected.iter().sum();
    expected.iter_mut().for_each(|e| *e *= n);
    expected.push((n * (1.0 - integral)).max(0.0));

    // Pool low-expectation cells (pbrt-v3 chi2test).
    let mut order: Vec<usize> = (0..expected.len()).collect();
    order.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
    let (mut pooled_obs, mut pooled_exp, mut chi2) = (0.0, 0.0, 0.0);
    let mut dof = 0usize;
    for &k in &order {
        let (o, e) = (observed[k], expected[k]);
        if e == 0.0 {
            if o > n * 1e-5 {
                return Err(format!("{o} samples in cell {k} with expected count 0"));
            }
        } else if e < MIN_EXPECTED || (pooled_exp > 0.0 && pooled_exp < MIN_EXPECTED) {
            pooled_obs += o;
            pooled_exp += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pooled_exp > 0.0 || pooled_obs > 0.0 {
        chi2 += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        dof += 1;
    }
    if dof < 2 {
        return Err(format!("too few degrees of freedom ({dof})"));
    }
    Ok((chi2_p_value(chi2, dof - 1), integral))
}

/// Runs the chi-square test for `bsdf` at every angle of `THETA_O_DEG` and checks the pdf's
/// hemispherical integral; panics with all failures listed.
fn chi2_cases(name: &str, bsdf: Bsdf, seed: u64, integral_is_one: bool) {
    let alpha = 1.0 - (1.0 - SIGNIFICANCE).powf(1.0 / NUM_CHI2_TESTS as f64);
    let mut failures = Vec::new();
    for (k, &theta) in THETA_O_DEG.iter().enumerate() {
        let wo = wo_at(theta);
        match chi2_test(&bsdf, wo, seed + k as u64) {
            Ok((p, integral)) => {
                eprintln!("{name} theta_o={theta}: p = {p:.4}, pdf integral = {integral:.6}");
                if p.is_nan() || p < alpha {
                    failures.push(format!("theta_o={theta}: p = {p:e} < {alpha:e}"));
                }
                let ok = if integral_is_one {
                    (integral - 1.0).abs() <= QUAD_TOL
                } else {
                    integral <= 1.0 + QUAD_TOL
                };
                if !ok {
                    failures.push(format!("theta_o={theta}: pdf integral {integral}"));
                }
            }
            Err(e) => failures.push(format!("theta_o={theta}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{name}: {failures:#?}");
}

#[test]
fn chi2_lambertian() {
    let albedo = vec3(0.8, 0.5, 0.2);
    chi2_cases("lambertian", Bsdf::Lambertian { albedo }, 100, true);
}

#[test]
fn chi2_conductor() {
    let color = vec3(0.9, 0.6, 0.3);
    chi2_cases("conductor a=0.1", conductor(color, 0.1), 200, false);
    chi2_cases("conductor a=0.5", conductor(color, 0.5), 300, false);
}

#[test]
fn chi2_plastic() {
    let diffuse = vec3(0.8, 0.4, 0.1);
    for (alpha, seed) in [(0.1, 400), (0.5, 500)] {
        chi2_cases(&format!("plastic a={alpha}"), plastic(diffuse, 1.5, alpha), seed, false);
    }
}

// ---------------------------------------------------------------------------------------
// Consistency and reciprocity.

fn non_delta_bsdfs() -> Vec<Bsdf> {
    let mut v = vec![Bsdf::Lambertian {
        albedo: vec3(0.7, 0.3, 0.05),
    }];
    for alpha in [0.02, 0.1, 0.5, 1.0] {
        v.push(conductor(vec3(0.95, 0.64, 0.54), alpha));
        for ior in [1.33, 1.5, 2.0] {
            v.push(plastic(vec3(0.1, 0.5, 0.9), ior, alpha));
        }
    }
    v
}

/// |a - b| <= tol * max(|a|, |b|), per component.
fn rel_close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().cmple(a.abs().max(b.abs()) * tol).all()
}

#[test]
fn sample_weight_and_pdf_match_eval_and_pdf() {
    // 1e-4 relative: the two sides differ only by f32 rounding (a few ulps, ~1e-6).
    let mut rng = Rng::new(7);
    for bsdf in non_delta_bsdfs() {
        let mut valid = 0;
        for _ in 0..20_000 {
            let wo = rng.hemisphere();
            let (u_lobe, u) = (rng.next_f32(), rng.next_vec2());
            let Some(s) = bsdf.sample(wo, u_lobe, u) else {
                continue;
            };
            valid += 1;
            check_sample(&s);
            assert!(!s.is_delta);
            let (f, pdf) = (bsdf.eval(wo, s.wi), bsdf.pdf(wo, s.wi));
            assert_eq!((f, pdf), bsdf.eval_pdf(wo, s.wi));
            let ctx = || format!("{bsdf:?} wo={wo}: {s:?} vs eval {f} pdf {pdf}");
            assert!((s.pdf - pdf).abs() <= 1e-4 * pdf, "{}", ctx());
            assert!(rel_close(s.weight, f / pdf, 1e-4), "{}", ctx());
        }
        assert!(valid > 10_000, "{bsdf:?}: only {valid} valid samples");
    }
}

#[test]
fn bsdfs_are_reciprocal() {
    // eval includes cos(theta_i), so f(wo, wi) = eval(wo, wi) / wi.z must be symmetric.
    // 1e-5 relative: both sides are the same expression up to operand order (f32 rounding).
    let mut rng = Rng::new(11);
    for bsdf in non_delta_bsdfs() {
        for _ in 0..50_000 {
            let (wo, wi) = (rng.hemisphere(), rng.hemisphere());
            let a = bsdf.eval(wo, wi) / wi.z;
            let b = bsdf.eval(wi, wo) / wo.z;
            assert!(a.is_finite() && b.is_finite());
            assert!(rel_close(a, b, 1e-5), "{bsdf:?} {wo} {wi}: {a} vs {b}");
        }
    }
}

#[test]
fn directions_below_the_surface_are_rejected() {
    let up = vec3(0.3, 0.2, 0.9).normalize();
    let down = vec3(0.3, 0.2, -0.9).normalize();
    let mut all = non_delta_bsdfs();
    all.push(Bsdf::Mirror { reflectance: Vec3::ONE });
    for bsdf in all {
        for (wo, wi) in [(up, down), (down, up), (down, down)] {
            assert_eq!(bsdf.eval(wo, wi), Vec3::ZERO, "{bsdf:?}");
            assert_eq!(bsdf.pdf(wo, wi), 0.0, "{bsdf:?}");
        }
        assert!(bsdf.sample(down, 0.5, vec2(0.3, 0.6)).is_none(), "{bsdf:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Energy (white furnace) and known answers.

/// Mean of `m` draws of `x` and its standard error sqrt(sample variance / m).
fn mean_and_se(m: usize, mut x: impl FnMut() -> f64) -> (f64, f64) {
    let (sum, sum2) = (0..m).fold((0.0, 0.0), |(s, s2), _| {
        let v = x();
        (s + v, s2 + v * v)
    });
    let mean = sum / m as f64;
    let var = ((sum2 - sum * mean) / (m as f64 - 1.0)).max(0.0);
    (mean, (var / m as f64).sqrt())
}

/// Monte Carlo estimate of the directional albedo `integral eval(wo, wi) dwi` (red channel)
/// by BSDF importance sampling (rejected samples count as 0): (mean, standard error).
fn directional_albedo(bsdf: &Bsdf, wo: Vec3, m: usize, rng: &mut Rng) -> (f64, f64) {
    mean_and_se(m, || {
        let s = bsdf.sample(wo, rng.next_f32(), rng.next_vec2());
        s.map_or(0.0, |s| s.weight.x as f64)
    })
}

#[test]
fn white_furnace_does_not_create_energy() {
    // Upper bound: albedo <= 1 + 3 standard errors (a one-sided 3-sigma bound; with 50k
    // samples the standard error is ~5e-4 for the plastics and <= 3e-4 for the others).
    // Conductor weights are G1 <= 1 and Lambertian weights exactly 1, so for them the bound
    // mainly guards against NaN/Inf or a wrong Jacobian. For the plastic, which loses energy
    // (at most 0.968 reflected, see `plastic_white_albedo_quadrature`), this catches any gross
    // energy gain (a wrong eta^2 or internal-reflectance factor is a >= 1% effect).
    let one = Vec3::ONE;
    let bsdfs = [
        Bsdf::Lambertian { albedo: one },
        conductor(one, 0.1),
        conductor(one, 0.5),
        conductor(one, 1.0),
        plastic(one, 1.5, 0.1),
        plastic(one, 1.5, 0.5),
        plastic(one, 1.33, 0.3),
    ];
    let mut rng = Rng::new(23);
    for bsdf in bsdfs {
        for step in 0..18 {
            let theta = 5.0 * step as f32;
            let (mean, se) = directional_albedo(&bsdf, wo_at(theta), 50_000, &mut rng);
            assert!(mean <= 1.0 + 3.0 * se, "{bsdf:?} {theta}: {mean} +- {se}");
        }
    }
}

#[test]
fn lambertian_albedo_is_exact() {
    let mut rng = Rng::new(29);
    for rho in [0.2f32, 0.5, 0.9] {
        let bsdf = Bsdf::Lambertian {
            albedo: Vec3::splat(rho),
        };
        for theta in [0.0, 45.0, 85.0] {
            let wo = wo_at(theta);
            // Independent estimator: uniform hemisphere sampling (pdf 1 / (2 pi)), so the
            // estimate is not tied to the BSDF's own sampling routine. Two-sided 3 SE bound.
            let (mean, se) = mean_and_se(100_000, || bsdf.eval(wo, rng.hemisphere()).x as f64 * TAU);
            let rho = rho as f64;
            assert!((mean - rho).abs() <= 3.0 * se, "rho {rho}: {mean} +- {se}");
            // Importance sampling: every weight is exactly rho (zero variance), so the
            // estimate equals rho up to rounding of the f64 sum.
            let (mean, se) = directional_albedo(&bsdf, wo, 10_000, &mut rng);
            assert!((mean - rho).abs() <= 3.0 * se + 1e-6, "rho {rho}: {mean}");
        }
    }
}

#[test]
fn mirror_weight_is_reflectance() {
    let reflectance = vec3(0.9, 0.5, 0.25);
    let bsdf = Bsdf::Mirror { reflectance };
    assert!(bsdf.is_delta());
    assert_eq!(bsdf.albedo(), reflectance);
    let mut rng = Rng::new(31);
    for _ in 0..1000 {
        let wo = rng.hemisphere();
        let s = bsdf.sample(wo, rng.next_f32(), rng.next_vec2()).unwrap();
        assert!(s.is_delta && s.pdf == 0.0);
        assert_eq!(s.weight, reflectance);
        assert_eq!(s.wi, vec3(-wo.x, -wo.y, wo.z));
        assert_eq!(bsdf.eval(wo, s.wi), Vec3::ZERO);
        assert_eq!(bsdf.pdf(wo, s.wi), 0.0);
    }
    for b in non_delta_bsdfs() {
        assert!(!b.is_delta());
    }
}

#[test]
fn smooth_conductor_keeps_energy_at_normal_incidence() {
    // Only single-scattering loss, tiny at alpha 0.1: require the albedo to be significantly
    // (3 standard errors) above 0.95.
    let bsdf = conductor(Vec3::ONE, 0.1);
    let mut rng = Rng::new(37);
    let (mean, se) = directional_albedo(&bsdf, Vec3::Z, 100_000, &mut rng);
    eprintln!("conductor alpha 0.1 normal incidence albedo {mean} +- {se}");
    assert!(mean - 3.0 * se >= 0.95, "{mean} +- {se}");
}

#[test]
fn ggx_distribution_is_normalised() {
    // integral of D(h) cos(theta_h) over the hemisphere == 1 (Walter et al. 2007).
    let grid = Grid::hemisphere(90, 8);
    for alpha in [0.1, 0.5, 1.0] {
        let ggx = Ggx::new(alpha);
        let total = grid.total(|h| ggx.d(h) * h.z);
        eprintln!("alpha {alpha}: integral D cos = {total}");
        assert!((total - 1.0).abs() <= 1e-3, "alpha {alpha}: {total}");
    }
}

#[test]
fn ggx_visible_normals_and_reflection_pdf_are_normalised() {
    // integral G1(wo, m) max(0, wo.m) D(m) dm = wo.z (Heitz 2014, projected area), i.e. the visible
    // normal density integrates to 1; so does the reflected-direction density over the whole
    // sphere (what the hemisphere loses is what `sample` rejects). The reflected lobe of a
    // near-grazing `wo` is compressed azimuthally by a factor ~ 2 wo.h, too thin for this
    // grid beyond 80 degrees, so it is checked up to 80 degrees only.
    for alpha in [0.1, 0.5, 1.0] {
        let ggx = Ggx::new(alpha);
        for theta in [0.0, 30.0, 60.0, 80.0, 89.0] {
            let wo = wo_at(theta);
            // Edges at the horizon (where D(m) is cut off) and at wi.z = -wo.z (where the
            // half vector of wi crosses the horizon).
            let breaks = [0.0, FRAC_PI_2, (-wo.z as f64).acos(), PI];
            let grid = Grid::with_breaks(&breaks, 80, 160);
            let vndf = grid.total(|m| ggx.pdf_visible_normal(wo, m));
            let refl = grid.total(|wi| ggx.pdf_reflected(wo, wi));
            eprintln!("alpha {alpha} theta_o {theta}: vndf {vndf}, reflected {refl}");
            assert!((vndf - 1.0).abs() <= QUAD_TOL, "{alpha} {theta}: {vndf}");
            assert!(
                theta > 80.0 || (refl - 1.0).abs() <= QUAD_TOL,
                "{alpha} {theta}: {refl}"
            );
        }
    }
}

#[test]
fn plastic_white_albedo_quadrature() {
    // Deterministic directional albedo of a white plastic by quadrature (error < 1e-5, cf. the
    // GGX integrals above). Not a statistical tolerance. Upper bound: the model (Mitsuba's
    // roughplastic, single scattering in the coat, see `material::plastic`) never reflects
    // more than it receives (measured maximum 0.968, ior 1.33, alpha 0.05, normal incidence).
    // Lower bound: it does lose energy, as much as Mitsuba 3.9.1's roughplastic does, whose
    // white directional albedo at normal incidence (mean of 2^22 `sample` weights, standard
    // error 5e-5) is pinned here to 1e-3 (20 standard errors plus the quadrature error; the
    // pointwise comparison with Mitsuba is in tests/plastic_mitsuba.rs).
    let mitsuba_normal = [
        ((1.33f32, 0.05f32), 0.96821f64),
        ((1.5, 0.05), 0.95672),
        ((1.5, 0.1), 0.90904),
        ((1.33, 0.1), 0.92887),
    ];
    let grid = Grid::hemisphere(CHI2_THETA_RES, CHI2_PHI_RES);
    for ior in [1.33, 1.5, 2.0] {
        for alpha in [0.05, 0.1, 0.5] {
            let bsdf = plastic(Vec3::ONE, ior, alpha);
            let mut max = (0.0f64, 0.0f32);
            for step in 0..9 {
                let theta = 10.0 * step as f32;
                let wo = wo_at(theta);
                let albedo = grid.total(|wi| bsdf.eval(wo, wi).x);
                if albedo > max.0 {
                    max = (albedo, theta);
                }
                assert!(albedo <= 1.0, "{bsdf:?} theta_o {theta}: {albedo}");
                if theta == 0.0
                    && let Some((_, m)) = mitsuba_normal.iter().find(|(k, _)| *k == (ior, alpha))
                {
                    assert!((albedo - m).abs() <= 1e-3, "{bsdf:?}: {albedo} vs Mitsuba {m}");
                }
            }
            eprintln!("plastic ior {ior} alpha {alpha}: max albedo {max:?}");
        }
    }
}

#[test]
fn albedo_hints() {
    let c = vec3(0.1, 0.2, 0.3);
    assert_eq!(Bsdf::Lambertian { albedo: c }.albedo(), c);
    assert_eq!(conductor(c, 0.3).albedo(), c);
    assert_eq!(plastic(c, 1.5, 0.2).albedo(), c);
}
