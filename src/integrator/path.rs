//! Unidirectional path tracing of scene radiance with next-event estimation and multiple
//! importance sampling (Veach 1997, ch. 9; the structure of pbrt-v4's `PathIntegrator`).
//!
//! Units: RGB radiance in nits (see `lib.rs`). Surfaces reflect from both sides; emitters
//! emit from their front face (unless two-sided). `max_depth` counts path segments from the
//! camera: 1 shows emitters only, 2 adds direct lighting, and so on (Mitsuba's convention).
//! Russian roulette starts at the fifth segment, as in Mitsuba 3 (`rr_depth = 5`), with
//! the same survival probability (the throughput's largest component, at most 0.95), so the
//! two renderers' per-sample variances agree (bench/mitsuba_speed.py). Each pixel sample draws its random numbers
//! from its own counter-based stream, so output is bit-identical for any thread count.

use crate::accel::Bvh;
use crate::camera::Camera;
use crate::film::{Film, PixelStats};
use crate::integrator::light_sampler::LightSampler;
use crate::integrator::surface::SurfaceInteraction;
use crate::integrator::world::World;
use crate::light::{Light, LightSample};
use crate::material::Bsdf;
use crate::math::{Frame, Vec2, Vec3, power_heuristic};
use crate::random::RandomStream;
use crate::scene::{RenderSettings, Scene};
use rayon::prelude::*;

/// Side of the square tiles the image is split into for the worker threads, pixels.
pub const TILE_SIZE: u32 = 16;
/// Random dimensions used by the camera: pixel position (2), lens position (2), time (1).
const CAMERA_DIMS: u32 = 5;
/// Random dimensions used per path vertex (fixed, so dimension `k` means the same thing in
/// every path).
const DIMS_PER_BOUNCE: u32 = 8;
/// Paths longer than this many segments may be ended by Russian roulette.
const RR_START_DEPTH: u32 = 5;

/// What a path tracer needs: the scene, its BVH and the light distribution.
pub struct PathTracer<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its geometry: the static BVH and the moving instances.
    pub world: World<'a>,
    /// Next-event estimation's light choice.
    pub lights: LightSampler,
    /// The environment's radiance, if the scene has one.
    environment: Option<Vec3>,
    /// Maximum number of path segments.
    pub max_depth: u32,
    /// The camera the image is rendered through (the scene's, unless replaced).
    pub camera: Camera,
    /// Time of the frame, seconds (`t_k`).
    pub frame_time_s: f64,
    /// Exposure time T over which samples are spread (0: an instant).
    pub shutter_s: f64,
    /// The f-number the camera rays pass through a thin lens at (a pinhole ignores it): the
    /// frame's chosen [`crate::camera::exposure::ExposureSettings::f_number`].
    pub f_number: f64,
}

impl<'a> PathTracer<'a> {
    /// A path tracer for `scene` with at most `max_depth` segments per path.
    pub fn new(scene: &'a Scene, bvh: &'a Bvh, max_depth: u32) -> Self {
        let environment = scene.lights.iter().find_map(|l| match l {
            Light::Environment { radiance } => Some(*radiance),
            _ => None,
        });
        Self {
            scene,
            world: World::new(scene, bvh),
            lights: LightSampler::new(scene),
            environment,
            max_depth,
            camera: scene.camera.clone(),
            frame_time_s: 0.0,
            shutter_s: 0.0,
            f_number: scene.camera.exposure.unmetered_f_number(),
        }
    }

    /// The same tracer rendering the frame at `frame_time_s` with the shutter open for
    /// `shutter_s` (motion blur; see [`Camera::sample_time`] for the rows' timing).
    pub fn with_time(mut self, frame_time_s: f64, shutter_s: f64) -> Self {
        self.frame_time_s = frame_time_s;
        self.shutter_s = shutter_s;
        self
    }

    /// The same tracer rendering through a thin lens at f-number `f_number` (the frame's
    /// chosen one) instead of the one known without metering
    /// ([`crate::camera::program::ExposureProgram::unmetered_f_number`], the default).
    pub fn with_f_number(mut self, f_number: f64) -> Self {
        self.f_number = f_number;
        self
    }

    /// The same tracer rendering through `camera` instead of the scene's.
    pub fn with_camera(mut self, camera: Camera) -> Self {
        self.camera = camera;
        self
    }

    /// Radiance (RGB nits) arriving at `origin` from direction `-dir` (`dir` unit), estimated
    /// with one path whose random numbers come from `sampler`.
    /// `time_s` places moving objects.
    #[inline(always)]
    pub fn li(&self, origin: Vec3, dir: Vec3, time_s: f64, sampler: &mut RandomStream) -> Vec3 {
        let scene = self.scene;
        let mut l = Vec3::ZERO;
        let mut beta = Vec3::ONE;
        let (mut o, mut d) = (origin, dir);
        // Solid-angle pdf of the BSDF sample that produced `d`, and whether it was a delta lobe
        // (camera rays count as delta: no MIS for directly seen emitters).
        let mut prev_pdf = 0.0f32;
        let mut prev_delta = true;
        // The surface point the current ray left (its origin is offset from it): emitter
        // densities for MIS are measured from there, as next-event estimation measures them.
        let mut prev_p = origin;
        for segment in 1..=self.max_depth {
            sampler.set_counter((CAMERA_DIMS + (segment - 1) * DIMS_PER_BOUNCE) as u64);
            let Some(world_hit) = self.world.intersect(o, d, f32::INFINITY, time_s) else {
                if let Some(le) = self.environment {
                    let w = if prev_delta {
                        1.0
                    } else {
                        power_heuristic(
                            prev_pdf,
                            self.lights.environment_pmf() * (0.25 * std::f32::consts::FRAC_1_PI),
                        )
                    };
                    l += beta * le * w;
                }
                break;
            };
            let hit = world_hit.hit;
            let si = match &world_hit.transform {
                Some(t) => SurfaceInteraction::new_transformed(scene, &hit, t),
                None => SurfaceInteraction::new(scene, &hit),
            };
            let tri = &scene.geometry.triangles[hit.triangle as usize];
            let wo = -d;
            if tri.emitter != u32::MAX {
                let e = &scene.emitters[tri.emitter as usize];
                let le = e.emitted(wo);
                if le != Vec3::ZERO {
                    let w = if prev_delta {
                        1.0
                    } else {
                        let dist = (si.p - prev_p).length();
                        power_heuristic(prev_pdf, self.lights.emitter_pmf(tri.emitter) * e.pdf(d, dist))
                    };
                    l += beta * le * w;
                }
            }
            if segment == self.max_depth {
                break;
            }

            // Shading frame on the side the path arrives from.
            let (ng, ns) = if si.ng.dot(wo) < 0.0 {
                (-si.ng, -si.ns)
            } else {
                (si.ng, si.ns)
            };
            let frame = Frame::from_normal(ns);
            let wo_local = frame.to_local(wo);
            if wo_local.z <= 0.0 {
                break;
            }
            let bsdf = scene.materials[tri.material as usize].bsdf(si.uv);

            // Next-event estimation: every always-sampled delta light, then one light drawn
            // from the power distribution.
            let u_pick = sampler.next_f32();
            let u_light = sampler.next_2d();
            // Lights are sampled from the hit point itself; only the shadow rays start off
            // the surface (see `direct`).
            if !bsdf.is_delta() {
                for &i in &self.lights.always {
                    if let Some(ls) = scene.lights[i as usize].sample(si.p, u_light) {
                        l += beta * self.direct(&bsdf, &frame, ng, wo_local, &si, &ls, 1.0, time_s);
                    }
                }
                if let Some((ls, pmf)) = self.lights.sample(scene, si.p, u_pick, u_light) {
                    l += beta * self.direct(&bsdf, &frame, ng, wo_local, &si, &ls, pmf, time_s);
                }
            }

            // Continue the path by sampling the BSDF.
            let u_lobe = sampler.next_f32();
            let u_dir = sampler.next_2d();
            let Some(bs) = bsdf.sample(wo_local, u_lobe, u_dir) else {
                break;
            };
            let wi = frame.to_world(bs.wi);
            if wi.dot(ng) <= 0.0 {
                break;
            }
            beta *= bs.weight;
            prev_pdf = bs.pdf;
            prev_delta = bs.is_delta;
            if segment >= RR_START_DEPTH {
                let q = (1.0 - beta.max_element()).max(0.05);
                if sampler.next_f32() < q {
                    break;
                }
                beta /= 1.0 - q;
            }
            o = si.spawn_origin(wi);
            d = wi;
            prev_p = si.p;
        }
        l
    }

    /// One light sample's contribution `f * Li * w / pdf` (without the path throughput), with
    /// the MIS weight against BSDF sampling for non-delta lights; `pmf` is the probability
    /// with which the light was chosen. Zero when the light is occluded or below the surface.
    /// `ls` was sampled from `si.p`; the shadow ray starts at `si`'s offset origin and ends at
    /// `ls.target` (or runs to infinity along `ls.wi` for the sun and the environment).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn direct(
        &self,
        bsdf: &Bsdf,
        frame: &Frame,
        ng: Vec3,
        wo_local: Vec3,
        si: &SurfaceInteraction,
        ls: &LightSample,
        pmf: f32,
        time_s: f64,
    ) -> Vec3 {
        let wi_local = frame.to_local(ls.wi);
        if ls.wi.dot(ng) <= 0.0 || wi_local.z <= 0.0 {
            return Vec3::ZERO;
        }
        let f = bsdf.eval(wo_local, wi_local);
        if f == Vec3::ZERO {
            return Vec3::ZERO;
        }
        let occluded = if ls.distance.is_finite() {
            match si.shadow_ray_to(ls.target) {
                Some((o, dir, t_max)) => self.world.occluded(o, dir, t_max, time_s),
                None => false,
            }
        } else {
            self.world
                .occluded(si.spawn_origin(ls.wi), ls.wi, f32::INFINITY, time_s)
        };
        if occluded {
            return Vec3::ZERO;
        }
        if ls.is_delta {
            f * ls.li / pmf
        } else {
            let light_pdf = pmf * ls.pdf;
            let w = power_heuristic(light_pdf, bsdf.pdf(wo_local, wi_local));
            f * ls.li * (w / light_pdf)
        }
    }

    /// Renders the scene's camera image with `settings.spp` samples per pixel over tiles in
    /// parallel (rayon's current pool). `progress` is called with the number of pixels
    /// finished by each tile.
    pub fn render(&self, settings: &RenderSettings, progress: &(dyn Fn(u64) + Sync)) -> Film {
        let cam = &self.camera;
        let (w, h) = (cam.width, cam.height);
        let tiles: Vec<(u32, u32)> = (0..h.div_ceil(TILE_SIZE))
            .flat_map(|ty| (0..w.div_ceil(TILE_SIZE)).map(move |tx| (tx, ty)))
            .collect();
        let rendered: Vec<Vec<(Vec3, Vec3)>> = tiles
            .par_iter()
            .map(|&(tx, ty)| {
                let (x0, y0) = (tx * TILE_SIZE, ty * TILE_SIZE);
                let (x1, y1) = ((x0 + TILE_SIZE).min(w), (y0 + TILE_SIZE).min(h));
                let out = self.render_tile(x0, y0, x1, y1, settings);
                progress(out.len() as u64);
                out
            })
            .collect();
        let mut film = Film::new(w, h);
        for (&(tx, ty), stats) in tiles.iter().zip(rendered) {
            let (x0, y0) = (tx * TILE_SIZE, ty * TILE_SIZE);
            let tw = (x0 + TILE_SIZE).min(w) - x0;
            for (k, &(mean, variance)) in stats.iter().enumerate() {
                let (x, y) = (x0 + k as u32 % tw, y0 + k as u32 / tw);
                let i = (y * w + x) as usize;
                film.radiance[i] = mean;
                film.variance[i] = variance;
            }
        }
        film
    }

    /// The pixels `[x0, x1) x [y0, y1)`: (mean, variance of the mean) each, row by row. On
    /// x86-64 CPUs with AVX2, FMA, BMI and LZCNT (most made since 2013) this runs a copy of
    /// the tracing loop compiled for them, chosen at run time (the portable build targets
    /// SSE2 only; the copy is 10-15 % faster). The results are the same to the last bit:
    /// Rust does not fuse multiplies and adds unless asked.
    fn render_tile(&self, x0: u32, y0: u32, x1: u32, y1: u32, settings: &RenderSettings) -> Vec<(Vec3, Vec3)> {
        #[cfg(target_arch = "x86_64")]
        {
            if crate::math::has_x86_64_v3() {
                // SAFETY: the CPU has every feature the copy is compiled for.
                return unsafe { self.render_tile_x86_64_v3(x0, y0, x1, y1, settings) };
            }
        }
        self.render_tile_portable(x0, y0, x1, y1, settings)
    }

    /// [`PathTracer::render_tile_portable`] compiled for x86-64-v3 (everything it calls is
    /// inlined into it, so it is compiled for those features too).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
    unsafe fn render_tile_x86_64_v3(
        &self,
        x0: u32,
        y0: u32,
        x1: u32,
        y1: u32,
        settings: &RenderSettings,
    ) -> Vec<(Vec3, Vec3)> {
        self.render_tile_portable(x0, y0, x1, y1, settings)
    }

    #[inline(always)]
    fn render_tile_portable(&self, x0: u32, y0: u32, x1: u32, y1: u32, settings: &RenderSettings) -> Vec<(Vec3, Vec3)> {
        let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
        for y in y0..y1 {
            for x in x0..x1 {
                let s = self.render_pixel(x, y, settings);
                out.push((s.mean(), s.variance_of_mean()));
            }
        }
        out
    }

    /// All samples of pixel (x, y): uniform positions over the pixel's square (box filter).
    #[inline(always)]
    fn render_pixel(&self, x: u32, y: u32, settings: &RenderSettings) -> PixelStats {
        let cam = &self.camera;
        let pixel = y * cam.width + x;
        let mut stats = PixelStats::default();
        for s in 0..settings.spp {
            let mut sampler = RandomStream::pixel(settings.seed, pixel, s);
            let j = sampler.next_2d();
            let u_lens = sampler.next_2d();
            let time_s = cam.sample_time(self.frame_time_s, self.shutter_s, y as f32, sampler.next_f32());
            let at = Vec2::new(x as f32 + j.x - 0.5, y as f32 + j.y - 0.5);
            let (o, d) = cam.sample_ray_at(at, u_lens, time_s, self.f_number);
            let mut li = self.li(o, d, time_s, &mut sampler);
            if !li.is_finite() {
                li = Vec3::ZERO;
            }
            stats.add(li);
        }
        stats
    }
}
