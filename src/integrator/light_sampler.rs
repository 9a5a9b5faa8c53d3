//! Chooses which lights next-event estimation samples. Delta lights (point, spot, sun) are
//! cheap and noise-free to sample, so while there are at most [`MAX_ALWAYS_SAMPLED`] of them
//! every one is sampled at every vertex; the rest (area, emissive and environment lights, and
//! delta lights beyond that count) form a discrete distribution from which one light is
//! drawn: as in Mitsuba 3, every light *object* (the environment, each emissive object or
//! area light, each remaining delta light) is equally likely, and an emissive object's
//! triangles share its probability in proportion to their power (area times luminance).
//! Selecting by power alone starved area lights next to an environment, whose power over the
//! scene's bounding sphere dwarfs theirs though a surface point receives comparable
//! irradiance from both: with a sky and a softbox it gave the sky 96 % of the samples and made
//! each path 5 times noisier than Mitsuba's (bench/mitsuba_speed.py). Selecting a spot light
//! by its power would likewise starve the points inside its cone, where it dominates.

use crate::light::{Light, LightSample};
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;

/// One entry of the distribution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightRef {
    /// Index into [`Scene::lights`].
    Light(u32),
    /// Index into [`Scene::emitters`].
    Emitter(u32),
}

/// Scenes with at most this many delta lights sample all of them at every path vertex.
pub const MAX_ALWAYS_SAMPLED: usize = 16;

/// Light selection: uniform over light objects, by power within one (an inverted CDF, binary
/// search).
#[derive(Clone, Debug)]
pub struct LightSampler {
    /// Delta lights sampled at every vertex (indices into [`Scene::lights`]).
    pub always: Vec<u32>,
    entries: Vec<LightRef>,
    cdf: Vec<f32>,
    /// Selection probability of each emitter, by emitter index.
    emitter_pmf: Vec<f32>,
    /// Selection probability of the environment, if there is one.
    environment_pmf: f32,
}

impl LightSampler {
    /// Builds the distribution for `scene`. Lights of zero power are never chosen.
    pub fn new(scene: &Scene) -> Self {
        let radius = scene.radius();
        let mut entries = Vec::new();
        let mut weights = Vec::new();
        let delta: Vec<u32> = (0..scene.lights.len() as u32)
            .filter(|&i| !matches!(scene.lights[i as usize], Light::Environment { .. }))
            .collect();
        let always = if delta.len() <= MAX_ALWAYS_SAMPLED {
            delta
        } else {
            Vec::new()
        };
        // Light objects: each remaining light, and each instance with emitting triangles.
        let mut objects = 0usize;
        for (i, l) in scene.lights.iter().enumerate() {
            if always.contains(&(i as u32)) || l.power(radius) <= 0.0 {
                continue;
            }
            entries.push(LightRef::Light(i as u32));
            weights.push((objects, 1.0));
            objects += 1;
        }
        // The instance of each emitter (triangles are stored instance by instance).
        let mut emitter_instance = vec![u32::MAX; scene.emitters.len()];
        for t in &scene.geometry.triangles {
            if t.emitter != u32::MAX {
                emitter_instance[t.emitter as usize] = t.instance;
            }
        }
        let mut object_of_instance = std::collections::BTreeMap::new();
        for (i, e) in scene.emitters.iter().enumerate() {
            if e.power() <= 0.0 {
                continue;
            }
            let object = *object_of_instance.entry(emitter_instance[i]).or_insert_with(|| {
                objects += 1;
                objects - 1
            });
            entries.push(LightRef::Emitter(i as u32));
            weights.push((object, e.power() as f64));
        }
        // Each object gets 1 / objects, split among its entries by power.
        let mut object_power = vec![0.0f64; objects];
        for &(o, w) in &weights {
            object_power[o] += w;
        }
        let weights: Vec<f64> = weights
            .iter()
            .map(|&(o, w)| w / object_power[o] / objects as f64)
            .collect();
        let total: f64 = weights.iter().sum();
        let mut cdf = Vec::with_capacity(weights.len());
        let mut emitter_pmf = vec![0.0; scene.emitters.len()];
        let mut environment_pmf = 0.0;
        let mut acc = 0.0;
        for (entry, w) in entries.iter().zip(&weights) {
            let p = if total > 0.0 { w / total } else { 0.0 };
            acc += p;
            cdf.push(acc as f32);
            match *entry {
                LightRef::Emitter(i) => emitter_pmf[i as usize] = p as f32,
                LightRef::Light(i) => {
                    if matches!(scene.lights[i as usize], Light::Environment { .. }) {
                        environment_pmf = p as f32;
                    }
                }
            }
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        if total <= 0.0 {
            entries.clear();
            cdf.clear();
        }
        Self {
            always,
            entries,
            cdf,
            emitter_pmf,
            environment_pmf,
        }
    }

    /// Picks a light with `u` in [0, 1): the entry and its probability.
    #[inline]
    pub fn pick(&self, u: f32) -> Option<(LightRef, f32)> {
        if self.entries.is_empty() {
            return None;
        }
        let i = self.cdf.partition_point(|&c| c <= u).min(self.entries.len() - 1);
        let lo = if i == 0 { 0.0 } else { self.cdf[i - 1] };
        Some((self.entries[i], self.cdf[i] - lo))
    }

    /// Picks a light and samples it from `p`: the sample and the selection probability.
    #[inline(always)]
    pub fn sample(&self, scene: &Scene, p: Vec3, u_pick: f32, u: Vec2) -> Option<(LightSample, f32)> {
        let (entry, pmf) = self.pick(u_pick)?;
        if pmf <= 0.0 {
            return None;
        }
        let s = match entry {
            LightRef::Light(i) => scene.lights[i as usize].sample(p, u),
            LightRef::Emitter(i) => scene.emitters[i as usize].sample(p, u),
        }?;
        Some((s, pmf))
    }

    /// Selection probability of emitter `i`.
    #[inline]
    pub fn emitter_pmf(&self, i: u32) -> f32 {
        self.emitter_pmf[i as usize]
    }

    /// Selection probability of the environment light (0 without one).
    #[inline]
    pub fn environment_pmf(&self) -> f32 {
        self.environment_pmf
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A sky, a 2 x 1 m area light (two triangles), a small emissive box and a sun.
    const SCENE: &str = r#"
[camera]
resolution = [8, 8]
focal_length_mm = 35.0
position = [0.0, 1.0, 5.0]
look_at = [0.0, 0.0, 0.0]

[materials.grey]
type = "lambertian"
albedo = [0.5, 0.5, 0.5]

[[object]]
type = "plane"
size = [40.0, 40.0]
material = "grey"

[[object]]
type = "box"
size = [0.1, 0.1, 0.1]
translate = [1.0, 0.5, 0.0]
material = "grey"
emission_nits = 5.0

[[light]]
type = "area"
size = [2.0, 1.0]
translate = [0.0, 3.0, 0.0]
rotate_deg = [90.0, 0.0, 0.0]
luminance_nits = 1000.0

[[light]]
type = "environment"
luminance_nits = 500.0

[[light]]
type = "sun"
direction = [0.0, -1.0, 0.0]
illuminance_lux = 1000.0
"#;

    #[test]
    fn every_light_object_is_equally_likely_and_its_triangles_share_by_power() {
        let scene = crate::scene::load_str(SCENE, Path::new("<lights>"), Path::new(".")).unwrap();
        let s = LightSampler::new(&scene);
        assert_eq!(s.always.len(), 1, "the sun is sampled at every vertex");
        // Three objects: the sky, the emissive box, the area light (power alone gave the sky
        // nearly everything over this 40 m scene).
        assert!(
            (s.environment_pmf() - 1.0 / 3.0).abs() < 1e-6,
            "{}",
            s.environment_pmf()
        );
        let mut per_instance = std::collections::BTreeMap::new();
        for t in &scene.geometry.triangles {
            if t.emitter != u32::MAX {
                *per_instance.entry(t.instance).or_insert(0.0f64) += s.emitter_pmf(t.emitter) as f64;
            }
        }
        assert_eq!(per_instance.len(), 2);
        for (inst, p) in per_instance {
            assert!((p - 1.0 / 3.0).abs() < 1e-6, "instance {inst}: {p}");
        }
        // Within the box, triangles by area: all its 12 triangles are equal.
        let box_tris: Vec<f32> = scene
            .geometry
            .triangles
            .iter()
            .filter(|t| t.emitter != u32::MAX && t.instance == 1)
            .map(|t| s.emitter_pmf(t.emitter))
            .collect();
        assert_eq!(box_tris.len(), 12);
        assert!(box_tris.iter().all(|p| (p - 1.0 / 36.0).abs() < 1e-6));
    }
}
