//! The capture of one frame: mean photons per pixel -> digital numbers, with every noise source
//! of the EMVA 1288 linear model (Release 4.0 Linear; see [`crate::sensor::model`]) and
//! optional noise injectors, in this order (PHYSICS.md's):
//!
//! 1. photons -> electrons: `Poisson(eta mu_p)` (photon shot noise; the quantum efficiency
//!    thins a Poisson stream into a Poisson stream);
//! 2. plus dark electrons `Poisson(mu_I(T) t)`;
//! 3. fixed patterns: PRNU multiplies the photo-electrons by `max(0, 1 + prnu z_1)`, DSNU adds
//!    `dsnu z_2` electrons (`z` standard normal, fixed per pixel by `sensor_seed`); the sum is
//!    not clipped at 0 (a negative DSNU offset acts like the analog offset it models; the black
//!    level carries it);
//! 4. clip to the full well;
//! 5. plus read noise `N(0, sigma_d^2)` electrons;
//! 6. times the system gain `K` (DN/e-), plus the black level;
//! 7. round to the nearest integer, clip to `[0, 2^bits - 1]`;
//! 8. defects (fixed per pixel by `sensor_seed`): hot pixels read `2^bits - 1`, dead pixels the
//!    black level (rounded; a dead photodiode still has the readout's offset), stuck pixels a
//!    fixed value uniform over `0 ..= 2^bits - 1`;
//! 9. injectors, each optional, in this order: additive Gaussian (`sigma` DN, then rounded and
//!    clipped again), salt and pepper (a fraction `rate` of pixels, half to 0 and half to the
//!    maximum), impulse noise (a fraction `rate` of pixels to a value uniform over the range).
//!
//! Randomness is counter-based ([`RandomStream::sensor`]): temporal noise and injectors derive
//! from (seed, frame index, pixel, stream), the fixed patterns from (sensor seed, pixel,
//! stream) only, each stage from its own stream, so a frame is bit-identical for any thread
//! count and the fixed pattern is the same in every frame. Pixels are row-major indices.
//!
//! Samplers: Gaussian by Box-Muller (Box and Muller 1958, one of the pair used); Poisson
//! exactly, by inversion (sequential search of the CDF, one uniform) below a mean of
//! [`POISSON_INVERSION_MAX_MEAN`] and by Hörmann's transformed rejection with squeeze PTRS
//! ("The transformed rejection method for generating Poisson random variables", Insurance:
//! Mathematics and Economics 12, 1993), which is exact and valid for means >= 10, above.

use crate::random::RandomStream;
use crate::sensor::model::SensorParams;
use rayon::prelude::*;

/// The operating point of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaptureSettings {
    /// ISO speed (analog gain `iso / base_iso`).
    pub iso: f64,
    /// Exposure (integration) time, seconds: scales the dark signal.
    pub exposure_time_s: f64,
    /// Frame number: the temporal noise differs per frame, the fixed pattern does not.
    pub frame_index: u64,
    /// Seeds the temporal noise and the injectors.
    pub seed: u64,
}

/// Optional noise injectors applied after the sensor model (0 disables each).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Injectors {
    /// Additive Gaussian noise, standard deviation in DN.
    pub gaussian_sigma_dn: f64,
    /// Fraction of pixels set to 0 or to the maximum DN (half each).
    pub salt_pepper_rate: f64,
    /// Fraction of pixels set to a value uniform over `0 ..= 2^bits - 1`.
    pub impulse_rate: f64,
}

pub use crate::sensor::poisson::{POISSON_INVERSION_MAX_MEAN, poisson};

// Streams of the temporal key (seed, frame, pixel).
const STREAM_SHOT: u64 = 0;
const STREAM_DARK: u64 = 1;
const STREAM_READ: u64 = 2;
const STREAM_GAUSSIAN: u64 = 3;
const STREAM_SALT_PEPPER: u64 = 4;
const STREAM_IMPULSE: u64 = 5;
// Streams of the fixed key (sensor seed, pixel).
const FIXED_PRNU: u64 = 0;
const FIXED_DSNU: u64 = 1;
const FIXED_DEFECT: u64 = 2;
/// Salt of the fixed-pattern key, so that it never equals a temporal key.
const FIXED_SALT: u64 = 0x5be0_cd19_137e_2179;

/// Captures one frame. `photons[i]` is the mean photon count of pixel `i` (row-major,
/// `width x height`) through its own colour filter, `channel_of_pixel(i)` (0, 1, 2) picks the
/// quantum efficiency. Returns the raw DN and the noise-free expected DN per pixel,
/// `clip(K min(eta mu_p + mu_d, mu_e.sat) + black, 0, 2^bits - 1)` (the clipped mean, before
/// the fixed patterns, defects and injectors; see [`SensorParams::expected_dn`]).
///
/// Negative or NaN photon counts count as 0. Rows run in parallel (rayon's current pool); the
/// result does not depend on the thread count.
///
/// # Panics
/// When `photons.len() != width * height`, when `params` is invalid
/// ([`SensorParams::validate`]), when `channel_of_pixel` returns a value above 2, or when an
/// injector rate is outside [0, 1] or its sigma negative.
pub fn capture(
    photons: &[f64],
    channel_of_pixel: impl Fn(usize) -> usize + Sync,
    width: usize,
    height: usize,
    params: &SensorParams,
    settings: &CaptureSettings,
    injectors: &Injectors,
) -> (Vec<u16>, Vec<f32>) {
    assert_eq!(photons.len(), width * height, "capture: photons is not width x height");
    if let Err(e) = params.validate() {
        panic!("capture: invalid sensor parameters: {e}");
    }
    assert!(
        injectors.gaussian_sigma_dn.is_finite() && injectors.gaussian_sigma_dn >= 0.0,
        "capture: gaussian_sigma_dn must be >= 0"
    );
    for rate in [injectors.salt_pepper_rate, injectors.impulse_rate] {
        assert!((0.0..=1.0).contains(&rate), "capture: injector rates must be in [0, 1]");
    }
    let n = width * height;
    let mut raw = vec![0u16; n];
    let mut expected = vec![0f32; n];
    if n == 0 {
        return (raw, expected);
    }
    let ctx = Context::new(params, settings, injectors);
    raw.par_chunks_mut(width)
        .zip(expected.par_chunks_mut(width))
        .enumerate()
        .for_each(|(row, (raw_row, exp_row))| {
            for (x, (r, e)) in raw_row.iter_mut().zip(exp_row.iter_mut()).enumerate() {
                let i = row * width + x;
                (*r, *e) = ctx.pixel(i, photons[i], channel_of_pixel(i));
            }
        });
    (raw, expected)
}

/// Everything a pixel needs, computed once per frame.
struct Context<'a> {
    p: &'a SensorParams,
    inj: &'a Injectors,
    seed: u64,
    frame: u64,
    k: f64,
    dark_e: f64,
    sat_e: f64,
    max_dn: f64,
    dead_dn: f64,
}

impl<'a> Context<'a> {
    fn new(p: &'a SensorParams, s: &CaptureSettings, inj: &'a Injectors) -> Self {
        let max_dn = p.max_dn();
        Self {
            p,
            inj,
            seed: s.seed,
            frame: s.frame_index,
            k: p.system_gain(s.iso),
            dark_e: p.dark_electrons(s.exposure_time_s).max(0.0),
            sat_e: p.saturation_e(s.iso),
            max_dn,
            dead_dn: p.black_level_dn.round().clamp(0.0, max_dn),
        }
    }

    fn temporal(&self, pixel: u64, stream: u64) -> RandomStream {
        RandomStream::sensor(self.seed, self.frame, pixel, stream)
    }

    fn fixed(&self, pixel: u64, stream: u64) -> RandomStream {
        RandomStream::sensor(self.p.sensor_seed ^ FIXED_SALT, u64::MAX, pixel, stream)
    }

    fn pixel(&self, i: usize, photons: f64, channel: usize) -> (u16, f32) {
        let p = self.p;
        let pix = i as u64;
        let photons = if photons > 0.0 { photons } else { 0.0 };
        let mean_photo_e = p.quantum_efficiency[channel] * photons;
        let expected =
            (self.k * (mean_photo_e + self.dark_e).min(self.sat_e) + p.black_level_dn).clamp(0.0, self.max_dn);

        // 1-2: photo- and dark electrons.
        let (photo_e, dark_e) = if p.temporal_noise {
            (
                poisson(&mut self.temporal(pix, STREAM_SHOT), mean_photo_e),
                poisson(&mut self.temporal(pix, STREAM_DARK), self.dark_e),
            )
        } else {
            (mean_photo_e, self.dark_e)
        };
        // 3: fixed patterns.
        let gain = if p.prnu > 0.0 {
            (1.0 + p.prnu * self.fixed(pix, FIXED_PRNU).normal()).max(0.0)
        } else {
            1.0
        };
        let offset = if p.dsnu_e > 0.0 {
            p.dsnu_e * self.fixed(pix, FIXED_DSNU).normal()
        } else {
            0.0
        };
        // 4: full well; 5: read noise.
        let mut e = (photo_e * gain + dark_e + offset).min(p.full_well_e);
        if p.temporal_noise && p.read_noise_e > 0.0 {
            e += p.read_noise_e * self.temporal(pix, STREAM_READ).normal();
        }
        // 6-7: gain, offset, ADC.
        let mut dn = (self.k * e + p.black_level_dn).round().clamp(0.0, self.max_dn);
        // 8: defects.
        let defect_rate = p.hot_pixel_rate + p.dead_pixel_rate + p.stuck_pixel_rate;
        if defect_rate > 0.0 {
            let mut rng = self.fixed(pix, FIXED_DEFECT);
            let u = rng.next_f64();
            if u < p.hot_pixel_rate {
                dn = self.max_dn;
            } else if u < p.hot_pixel_rate + p.dead_pixel_rate {
                dn = self.dead_dn;
            } else if u < defect_rate {
                dn = self.uniform_dn(&mut rng);
            }
        }
        // 9: injectors.
        if self.inj.gaussian_sigma_dn > 0.0 {
            let g = self.temporal(pix, STREAM_GAUSSIAN).normal();
            dn = (dn + self.inj.gaussian_sigma_dn * g).round().clamp(0.0, self.max_dn);
        }
        if self.inj.salt_pepper_rate > 0.0 {
            let u = self.temporal(pix, STREAM_SALT_PEPPER).next_f64();
            if u < self.inj.salt_pepper_rate {
                dn = if u < 0.5 * self.inj.salt_pepper_rate {
                    0.0
                } else {
                    self.max_dn
                };
            }
        }
        if self.inj.impulse_rate > 0.0 {
            let mut rng = self.temporal(pix, STREAM_IMPULSE);
            if rng.next_f64() < self.inj.impulse_rate {
                dn = self.uniform_dn(&mut rng);
            }
        }
        (dn as u16, expected as f32)
    }

    /// A value uniform over `0 ..= max_dn`.
    fn uniform_dn(&self, rng: &mut RandomStream) -> f64 {
        (rng.next_f64() * (self.max_dn + 1.0)).floor().min(self.max_dn)
    }
}
