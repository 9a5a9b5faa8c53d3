//! Rough plastic: a Lambertian base under a rough dielectric coat, the same model as
//! Mitsuba 3's `roughplastic` (checked against Mitsuba 3.9.1, `src/bsdfs/roughplastic.cpp`
//! and `eval_reflectance` / `eval_transmittance` in `include/mitsuba/render/microfacet.h`)
//! with GGX, `sample_visible = true`, `nonlinear = false`, exterior index 1 and
//! `specular_reflectance = 1`; itself after Weidlich and Wilkie, "Arbitrarily Layered
//! Micro-Facet Surfaces" (GRAPHITE 2007) and Kelemen and Szirmay-Kalos, "A Microfacet Based
//! Coupled Specular-Matte BRDF Model with Importance Sampling" (Eurographics 2001).
//!
//! With `eta = ior`, `h = normalize(wo + wi)` and `F(c)` the smooth dielectric Fresnel
//! reflectance ([`fresnel_dielectric`]):
//!
//! * specular lobe: `f_s = F(wo.h) D(h) G(wo, wi, h) / (4 wo.z wi.z)` (Walter et al. 2007),
//!   separable Smith `G` as in [`super::conductor`];
//! * diffuse lobe:  `f_d = diffuse / (1 - R_int) / eta^2 * t(wi.z) t(wo.z) / pi`.
//!
//! `t` and `R_int` are properties of the rough coat alone, precomputed once per
//! (`alpha`, `eta`) in a [`PlasticCoat`] exactly as Mitsuba does when it loads the material:
//!
//! * `t(mu)`, the coat's *single-scattering* transmittance from outside: the integral over
//!   the normals `m` visible from `w = (sqrt(1 - mu^2), 0, mu)` of `(1 - F(w.m)) G1(w_t, m)`
//!   with `w_t` the refracted direction (zero unless it points below the surface), by a
//!   32 x 32 Gauss-Legendre rule on the VNDF sampler's unit square; tabulated at 64
//!   uniformly spaced `mu` (first node `1e-6`), linearly interpolated.
//! * `R_int = 2 mean_k(R(mu_k) mu_k)` over the same 64 nodes, `R(mu)` the integral of
//!   `F_{1/eta}(w.m) G1(w_r, m)` (reflection from inside, total internal reflection
//!   included), 128 x 128 nodes. Note: Mitsuba's rule, a plain mean over the nodes
//!   including both end points, not a trapezoid rule (it gives `R_int` ~1.5 % lower than the
//!   integral), and single scattering only, so `R_int` is far below the smooth interface's
//!   diffuse reflectance: `ior` 1.5 gives 0.552 / 0.374 / 0.241 / 0.117 at `alpha`
//!   0.1 / 0.36 / 0.6 / 1.0 against 0.596 for a smooth coat.
//!
//! The previous version of this model used the *smooth* interface's `1 - F(mu)` and
//! `Fdr_int = 0.596`: with `diffuse` 0.8, `ior` 1.5, `alpha` 0.36 it reflected 0.80 at
//! normal incidence where Mitsuba reflects 0.52, because `1 / (1 - R_int)` is 2.48 with the
//! smooth value and 1.60 with Mitsuba's rough one.
//!
//! The tables use Mitsuba's quadrature exactly: its Gauss-Legendre nodes mapped through its
//! own slope-space VNDF warp (`mitsuba_vndf`, not [`Ggx::sample_visible`], whose warp of
//! the unit square differs: with it the rules would hit the integrands' kinks at the horizon
//! and at total internal reflection at other nodes, ~7e-4 relative off).
//!
//! **What still differs from Mitsuba** (3.9.1, `tests/plastic_mitsuba.rs`): rounding only;
//! camsim sums the quadrature in f64 where Mitsuba sums f32 packets. Measured over
//! `alpha` 0.05-1, `ior` 1.33-1.8 and 10 direction pairs: `eval` within 2.2e-6 relative,
//! `pdf` within 3.3e-5 (its specular part scales with `1 - t`, which amplifies the rounding
//! of `t ~ 0.98`); directional albedo equal within the Monte Carlo noise of the comparison
//! (1.6e-3 worst, 3 standard errors). A sphere under a uniform sky renders within 0.05 % of
//! Mitsuba at `alpha` 0.2 and 0.6. One deliberate difference: the lobe-selection weight
//! uses the resolved diffuse colour at the hit point (Mitsuba: the mean of the whole
//! texture), which changes the variance, never the expectation.
//!
//! Sampling: Mitsuba's `specular_sampling_weight` scheme. With `w_s = 1 / (1 + mean(diffuse))`
//! and `t = t(wo.z)`, the specular lobe is picked with probability
//! `p_s = (1 - t) w_s / ((1 - t) w_s + t (1 - w_s))`; the pdf is the mixture
//! `p_s pdf_vndf + (1 - p_s) wi.z / pi`, with `pdf_vndf = D(h) G1(wo, h) / (4 wo.z)`
//! ([`Ggx::pdf_reflected`]).
//!
//! Energy: the coat transmits and reflects only singly scattered light, so a white plastic
//! loses energy (e.g. `ior` 1.5 at normal incidence: albedo 0.94 at `alpha` 0.1, see the
//! tests); it never gains.
//!
//! Local shading frame (+z = normal); `wo` towards the viewer, `wi` towards the light.

use super::BsdfSample;
use super::fresnel::fresnel_dielectric;
use super::ggx::{Ggx, reflect};
use crate::math::{Vec2, Vec3, cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use std::cell::RefCell;
use std::collections::HashMap;
use std::f32::consts::FRAC_1_PI;
use std::sync::{Mutex, OnceLock};

/// Number of `cos(theta)` nodes of the external transmittance table (Mitsuba's
/// `MI_ROUGH_TRANSMITTANCE_RES`).
pub const COAT_TABLE_RES: usize = 64;

/// The per-material precomputation of Mitsuba 3's `roughplastic` for one coat (`alpha`,
/// `eta`): the rough interface's single-scattering transmittance from outside, tabulated at
/// `COAT_TABLE_RES` uniformly spaced `mu = cos(theta)` in `[0, 1]` (the first node at
/// `mu = 1e-6`), and its single-scattering internal diffuse reflectance. Immutable; shared
/// through [`PlasticCoat::get`].
#[derive(PartialEq)]
pub struct PlasticCoat {
    alpha: f32,
    eta: f32,
    ext_transmittance: [f32; COAT_TABLE_RES],
    int_reflectance: f32,
}

impl std::fmt::Debug for PlasticCoat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlasticCoat")
            .field("alpha", &self.alpha)
            .field("eta", &self.eta)
            .field("t(1)", &self.ext_transmittance[COAT_TABLE_RES - 1])
            .field("int_reflectance", &self.int_reflectance)
            .finish_non_exhaustive()
    }
}

/// Gauss-Legendre nodes and weights on `[-1, 1]` (Newton iteration on `P_n`, f64).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_n(x) and P_n'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0f64, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// Mitsuba 3's GGX visible-normal sampler (`MicrofacetDistribution::sample` with
/// `sample_visible`, isotropic: Heitz and d'Eon 2014 in slope space, with Shirley-Chiu's
/// concentric disk map), used only for the coat tables so that their quadrature visits the
/// same microfacet normals as Mitsuba's. Same density as [`Ggx::sample_visible`], different
/// warp of the unit square.
fn mitsuba_vndf(alpha: f32, wi: Vec3, u: Vec2) -> Vec3 {
    use std::f32::consts::FRAC_PI_4;
    let wp = Vec3::new(alpha * wi.x, alpha * wi.y, wi.z).normalize();
    let sin_theta_2 = wp.x * wp.x + wp.y * wp.y;
    let (sin_phi, cos_phi) = if sin_theta_2 <= 4.0 * f32::EPSILON / 2.0 {
        (0.0, 1.0)
    } else {
        let inv = 1.0 / sin_theta_2.sqrt();
        ((wp.y * inv).clamp(-1.0, 1.0), (wp.x * inv).clamp(-1.0, 1.0))
    };
    let cos_theta = wp.z;
    // Concentric map of the unit square onto the unit disk.
    let (r1, r2) = (2.0 * u.x - 1.0, 2.0 * u.y - 1.0);
    let q13 = r1.abs() < r2.abs();
    let (r, rp) = if q13 { (r2, r1) } else { (r1, r2) };
    let mut phi = if r == 0.0 { 0.0 } else { FRAC_PI_4 * rp / r };
    if q13 {
        phi = 2.0 * FRAC_PI_4 - phi;
    }
    let (s, c) = phi.sin_cos();
    let (px, mut py) = (r * c, r * s);
    // Pick the projection side, then project onto the hemisphere and convert to slopes.
    let t = 0.5 * (1.0 + cos_theta);
    let lo = (1.0 - px * px).max(0.0).sqrt();
    py = lo + (py - lo) * t;
    let z = (1.0 - px * px - py * py).max(0.0).sqrt();
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let norm = 1.0 / (sin_theta * py + cos_theta * z);
    let (sx, sy) = ((cos_theta * py - sin_theta * z) * norm, px * norm);
    // Rotate and unstretch.
    let (mx, my) = (
        (cos_phi * sx - sin_phi * sy) * alpha,
        (sin_phi * sx + cos_phi * sy) * alpha,
    );
    Vec3::new(-mx, -my, 1.0).normalize()
}

/// `integral of g(m) D_wi(m) dm` over the visible normals of `wi`, by a `res x res`
/// Gauss-Legendre rule on the unit square of Mitsuba's VNDF warp ([`mitsuba_vndf`]), as
/// Mitsuba's `eval_reflectance` / `eval_transmittance`.
fn vndf_quadrature(ggx: Ggx, wi: Vec3, nodes: &[(f64, f64)], g: impl Fn(Vec3) -> f32) -> f64 {
    let mut sum = 0.0f64;
    for &(xu, wu) in nodes {
        for &(xv, wv) in nodes {
            let u = Vec2::new((0.5 * xu + 0.5) as f32, (0.5 * xv + 0.5) as f32);
            let m = mitsuba_vndf(ggx.alpha(), wi, u);
            sum += g(m) as f64 * wu * wv * 0.25;
        }
    }
    sum
}

impl PlasticCoat {
    /// Computes the tables for roughness `alpha` (clamped as [`Ggx::new`]) and relative index
    /// `eta` (~1.1 M microfacet evaluations, a few ms).
    pub fn compute(alpha: f32, eta: f32) -> Self {
        let ggx = Ggx::new(alpha);
        // Mitsuba: 32 x 32 nodes when the light enters the denser side, 128 x 128 otherwise
        // (total internal reflection makes the integrand discontinuous).
        let res = |e: f32| if e > 1.0 { 32 } else { 128 };
        let nodes_ext = gauss_legendre(res(eta));
        let nodes_int = gauss_legendre(res(1.0 / eta));
        let mut ext_transmittance = [0.0f32; COAT_TABLE_RES];
        let mut int_sum = 0.0f64;
        for (k, t) in ext_transmittance.iter_mut().enumerate() {
            let mu = (k as f32 / (COAT_TABLE_RES - 1) as f32).max(1e-6);
            let wi = Vec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
            // Transmission: (1 - F(wi.m)) G1(wt, m) for the refracted wt below the surface.
            *t = vndf_quadrature(ggx, wi, &nodes_ext, |m| {
                let c = wi.dot(m);
                let f = fresnel_dielectric(c, eta);
                if f >= 1.0 {
                    return 0.0;
                }
                let eta_it = if c >= 0.0 { eta } else { 1.0 / eta };
                let cos_t = (1.0 - (1.0 - c * c) / (eta_it * eta_it)).max(0.0).sqrt();
                let cos_t = if c >= 0.0 { cos_t } else { -cos_t };
                let wt = -wi / eta_it + m * (c / eta_it - cos_t);
                if wt.z * wi.z >= 0.0 {
                    0.0
                } else {
                    ggx.g1(wt, m) * (1.0 - f)
                }
            }) as f32;
            // Internal reflection (relative index 1 / eta): F(wi.m) G1(wr, m) above the surface.
            let r = vndf_quadrature(ggx, wi, &nodes_int, |m| {
                let wr = reflect(wi, m);
                if wr.z <= 0.0 {
                    0.0
                } else {
                    ggx.g1(wr, m) * fresnel_dielectric(wi.dot(m), 1.0 / eta)
                }
            });
            int_sum += r * mu as f64;
        }
        // Mitsuba: 2 * mean(R(mu) mu) over the same 64 nodes (not a trapezoid rule).
        let int_reflectance = (2.0 * int_sum / COAT_TABLE_RES as f64) as f32;
        Self {
            alpha: ggx.alpha(),
            eta,
            ext_transmittance,
            int_reflectance,
        }
    }

    /// The shared table of the coat (`alpha`, `eta`), computed on first use and cached for the
    /// life of the process (a per-thread map in front of a global one, so repeated look-ups
    /// take no lock). Tables are a few hundred bytes and never freed: intended for the
    /// handful of constant (`alpha`, `ior`) pairs of a scene's materials.
    pub fn get(alpha: f32, eta: f32) -> &'static PlasticCoat {
        type Map = HashMap<(u32, u32), &'static PlasticCoat>;
        thread_local! {
            static LOCAL: RefCell<(Option<&'static PlasticCoat>, Map)> = RefCell::new((None, HashMap::new()));
        }
        static GLOBAL: OnceLock<Mutex<Map>> = OnceLock::new();
        let alpha = Ggx::new(alpha).alpha();
        let key = (alpha.to_bits(), eta.to_bits());
        LOCAL.with(|local| {
            let mut local = local.borrow_mut();
            if let Some(c) = local.0
                && c.alpha.to_bits() == key.0
                && c.eta.to_bits() == key.1
            {
                return c;
            }
            let c = match local.1.get(&key) {
                Some(c) => *c,
                None => {
                    let global = GLOBAL.get_or_init(|| Mutex::new(HashMap::new()));
                    let mut global = global.lock().unwrap_or_else(|e| e.into_inner());
                    let c = *global
                        .entry(key)
                        .or_insert_with(|| Box::leak(Box::new(PlasticCoat::compute(alpha, eta))));
                    local.1.insert(key, c);
                    c
                }
            };
            local.0 = Some(c);
            c
        })
    }

    /// The (clamped) coat roughness.
    pub fn alpha(&self) -> f32 {
        self.alpha
    }

    /// The coat's relative index of refraction.
    pub fn eta(&self) -> f32 {
        self.eta
    }

    /// External transmittance `t(mu)` (dimensionless), linearly interpolated in the table as
    /// Mitsuba's `lerp_gather`.
    #[inline]
    pub fn transmittance(&self, mu: f32) -> f32 {
        let x = mu * (COAT_TABLE_RES - 1) as f32;
        let i = (x.max(0.0) as usize).min(COAT_TABLE_RES - 2);
        let (v0, v1) = (self.ext_transmittance[i], self.ext_transmittance[i + 1]);
        v0 + (v1 - v0) * (x - i as f32)
    }

    /// Internal diffuse reflectance of the rough coat (dimensionless).
    #[inline]
    pub fn internal_reflectance(&self) -> f32 {
        self.int_reflectance
    }
}

/// Probability of sampling the specular lobe, given the coat transmittance `t = t(wo.z)`.
#[inline]
fn specular_probability(diffuse: Vec3, t: f32) -> f32 {
    let d_mean = (diffuse.x + diffuse.y + diffuse.z) * (1.0 / 3.0);
    let w_s = 1.0 / (1.0 + d_mean.max(0.0));
    let p_s = (1.0 - t) * w_s;
    let p_d = t * (1.0 - w_s);
    if p_s + p_d > 0.0 { p_s / (p_s + p_d) } else { 0.0 }
}

/// `(f cos(theta_i), pdf)` (1/sr) of the plastic with base colour `diffuse` and coat `coat`
/// (index `coat.eta()`, roughness `coat.alpha()`); both zero unless `wo` and `wi` lie strictly
/// above the surface.
#[inline]
pub(super) fn eval_pdf(diffuse: Vec3, coat: &PlasticCoat, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
    let above = wo.z > 0.0 && wi.z > 0.0;
    if !above {
        return (Vec3::ZERO, 0.0);
    }
    let ggx = Ggx::new(coat.alpha);
    let eta = coat.eta;
    let sum = wo + wi;
    let len = sum.length();
    let h = sum / len;
    let d = ggx.d(h);
    let g1_o = ggx.g1(wo, h);
    let g1_i = ggx.g1(wi, h);
    // Specular lobe times cos(theta_i); its VNDF reflection pdf D G1(wo) / (4 wo.z). For unit
    // vectors wo.h = wi.h = |wo + wi| / 2: symmetric in wo and wi (reciprocity holds to the
    // last bit) and free of the cancellation in dot(wo, h) when wo and wi are nearly opposite.
    let spec_pdf = d * g1_o / (4.0 * wo.z);
    let spec = fresnel_dielectric(0.5 * len, eta) * spec_pdf * g1_i;
    // Diffuse lobe times cos(theta_i).
    let t_o = coat.transmittance(wo.z);
    let t_i = coat.transmittance(wi.z);
    let diff_scale = FRAC_1_PI / (eta * eta) * wi.z * t_i * t_o / (1.0 - coat.int_reflectance);
    let value = diffuse * diff_scale + Vec3::splat(spec);
    let p_s = specular_probability(diffuse, t_o);
    let pdf = p_s * spec_pdf + (1.0 - p_s) * cosine_hemisphere_pdf(wi.z);
    (value, pdf)
}

/// Picks the specular lobe when `u_lobe < p_s` (VNDF sampling of the coat's microfacets),
/// otherwise the diffuse lobe (cosine hemisphere); the pdf is the lobe mixture and the weight
/// `f cos / pdf` of the full BSDF, both computed by [`eval_pdf`] at the final `wi`.
#[inline]
pub(super) fn sample(diffuse: Vec3, coat: &PlasticCoat, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
    if wo.z <= 0.0 || wo.z.is_nan() {
        return None;
    }
    let p_s = specular_probability(diffuse, coat.transmittance(wo.z));
    let wi = if u_lobe < p_s {
        reflect(wo, Ggx::new(coat.alpha).sample_visible(wo, u))
    } else {
        square_to_cosine_hemisphere(u)
    };
    let (value, pdf) = eval_pdf(diffuse, coat, wo, wi);
    if pdf > 0.0 {
        Some(BsdfSample {
            wi,
            weight: value / pdf,
            pdf,
            is_delta: false,
        })
    } else {
        None
    }
}
