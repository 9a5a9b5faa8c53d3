//! The procedural scene generator: sequence `i` of a [`DatasetSpec`] as a typed scene
//! description ([`SceneDesc`], the schema of scene files), loaded by the normal scene path
//! ([`crate::scene::load_desc`]) and written as `scene.toml` for users to re-render.
//!
//! Every choice is drawn from a counter-based stream ([`RandomStream`]) keyed on (dataset seed,
//! sequence index, stream, draw index), with one stream for the camera, one for the layout,
//! one per object (shape and placement), one per object material, one for the ground and
//! one for the lights. Sequence `i` is therefore the same whichever shard or thread
//! renders it, and a change to one object's draws leaves the others alone.
//!
//! The layout: a ground plane (y = 0) centred on the origin; the camera at a drawn distance
//! and elevation from the scene centre `(0, h, 0)`, looking at it, moving along its
//! trajectory ([`camera`]); objects resting on the ground ([`objects`]), each placed by casting
//! a ray through a random point of the frame-0 image onto the plane of its centre, kept when
//! its bounding sphere is inside the frame-0 view and clear of the camera path and of every
//! other object at every half-frame time of the sequence (bounded retries; an object that does
//! not fit is left out with a warning); lights within the photometric ranges of `[lighting]`
//! ([`lights`]).
//!
//! Every number goes into the description rounded to 6 decimals ([`crate::dataset::appearance::q`]),
//! as the scene files of earlier versions held them, so a dataset renders the same.

pub mod assemblies;
mod background;
pub mod camera;
pub mod lights;
pub mod objects;
mod shapes;

use crate::dataset::appearance::{texture, vec3};
use crate::dataset::spec::DatasetSpec;
use crate::random::RandomStream;
use crate::scene::desc::{MaterialDesc, ObjectDesc, RenderDesc, SceneDesc, SensorDesc, sp};
use camera::CameraPath;
pub use objects::PLACEMENT_TRIES;

/// The folder name of sequence `i`.
pub fn sequence_dir_name(i: u32) -> String {
    format!("sequence_{i:06}")
}

// Stream numbers.
const CAMERA: u64 = 1;
const LAYOUT: u64 = 2;
const GROUND: u64 = 3;
const LIGHTS: u64 = 4;
const RENDER: u64 = 5;
const BACKGROUND: u64 = 6;
const LENS: u64 = 7;
const DISTRACTOR_COUNT: u64 = 8;
const OBJECT: u64 = 1 << 32;
const OBJECT_MATERIAL: u64 = 2 << 32;
const DISTRACTOR: u64 = 3 << 32;
const DISTRACTOR_MATERIAL: u64 = 4 << 32;

/// A generated sequence scene.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedScene {
    /// The scene description, as a scene file would give it.
    pub desc: SceneDesc,
    /// The comment at the top of `scene.toml` (`# ...` lines): where the scene came from.
    pub header: String,
    /// Objects drawn (besides the ground).
    pub requested_objects: u32,
    /// Objects placed (fewer when some did not fit).
    pub objects: u32,
    /// `[distractors]` placed.
    pub distractors: u32,
    /// What did not go as drawn (objects left out).
    pub warnings: Vec<String>,
}

impl GeneratedScene {
    /// The text of the sequence's `scene.toml`: the header comment, then the description
    /// serialised as TOML; it loads ([`crate::scene::load_str`]) to the same description.
    pub fn toml(&self) -> String {
        let body = toml::to_string(&self.desc).expect("a scene description serialises as TOML");
        format!("{}\n{body}", self.header)
    }
}

/// The scene-file text of sequence `sequence_index` (see [`sequence_scene`]).
pub fn sequence_scene_toml(spec: &DatasetSpec, sequence_index: u32) -> String {
    sequence_scene(spec, sequence_index).toml()
}

/// What every part of one sequence's generation shares.
struct Sequence<'a> {
    spec: &'a DatasetSpec,
    /// Sequence index.
    i: u32,
    /// Keys span frame 0's shutter opening (`t0`) to past the last frame (`t1`), seconds.
    t0: f64,
    t1: f64,
    /// Collision checks at every half-frame time of the sequence, seconds.
    check_times: Vec<f64>,
}

impl Sequence<'_> {
    /// The stream `stream` of this sequence.
    fn draws(&self, stream: u64) -> RandomStream {
        RandomStream::dataset(self.spec.seed, self.i, stream)
    }
}

/// Generates sequence `sequence_index` of `spec`: see the module documentation.
pub fn sequence_scene(spec: &DatasetSpec, sequence_index: u32) -> GeneratedScene {
    let (fr, m) = (spec.frame_rate, spec.frames_per_sequence);
    let seq = Sequence {
        spec,
        i: sequence_index,
        t0: -1.0 / fr,
        t1: m as f64 / fr,
        check_times: (0..2 * m).map(|k| k as f64 / (2.0 * fr)).collect(),
    };
    let cam = camera::draw(&seq, &mut seq.draws(CAMERA));
    let mut desc = SceneDesc {
        render: Some(sp(render(&seq))),
        camera: Some(sp(cam.desc(spec))),
        sensor: Some(sp(SensorDesc {
            preset: Some(sp(spec.sensor_preset.clone())),
            ..Default::default()
        })),
        ..Default::default()
    };
    let mut warnings = Vec::new();
    ground(&seq, &mut desc);
    let placed = objects::place(&seq, &cam, &mut desc, &mut warnings);
    let all = placed.all();
    background::draw(&seq, &cam, &all, &mut desc);
    if let Some(c) = desc.camera.as_mut() {
        camera::defocus(&seq, &cam, &placed.objects, c.get_mut());
    }
    lights::draw(&seq, &cam, &all, &mut desc, &mut warnings);
    GeneratedScene {
        desc,
        header: header(&seq, &cam),
        requested_objects: placed.requested,
        objects: placed.objects.len() as u32,
        distractors: placed.distractors.len() as u32,
        warnings,
    }
}

/// The `# ...` comment at the top of `scene.toml`.
fn header(seq: &Sequence, cam: &CameraPath) -> String {
    let spec = seq.spec;
    format!(
        "# Sequence {} of a camsim dataset (seed {}), written by `camsim generate` from {}.\n\
         # Re-render it with `camsim render scene.toml`. Trajectory: {:?}.\n",
        seq.i,
        spec.seed,
        spec.source
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        cam.trajectory
    )
}

/// `[render]`: the dataset's sampling settings and the sequence's own seed.
fn render(seq: &Sequence) -> RenderDesc {
    let spec = seq.spec;
    let seed = seq.draws(RENDER).next_u64() & (i64::MAX as u64);
    RenderDesc {
        spp: Some(sp(spec.spp as i64)),
        max_depth: Some(sp(spec.max_depth as i64)),
        seed: Some(sp(seed as i64)),
        frame_rate: Some(sp(crate::dataset::appearance::q(spec.frame_rate))),
        frames: Some(sp(spec.frames_per_sequence as i64)),
    }
}

/// The ground: a square plane on y = 0 with a drawn grey (or texture), far larger than the
/// camera's distance, as material and object `ground`.
fn ground(seq: &Sequence, desc: &mut SceneDesc) {
    let spec = seq.spec;
    let ground_size = ground_size_m(spec);
    let mut gd = seq.draws(GROUND);
    let grey = gd.between(0.15, 0.7);
    let tint = glam::DVec3::new(gd.between(0.85, 1.0), gd.between(0.85, 1.0), gd.between(0.85, 1.0));
    let mut material = MaterialDesc {
        kind: sp("lambertian".into()),
        ..Default::default()
    };
    if gd.chance(spec.materials.texture_probability) {
        let cells = ground_size / gd.between(0.5, 2.0);
        material.albedo_texture = Some(sp(texture(spec, &mut gd, cells)));
    } else {
        material.albedo = Some(vec3(tint * grey));
    }
    desc.materials.insert("ground".into(), sp(material));
    let size = crate::dataset::appearance::f(ground_size);
    desc.object.push(sp(ObjectDesc {
        kind: sp("plane".into()),
        name: Some(sp("ground".into())),
        class: Some(sp("ground".into())),
        size: Some(sp(vec![*size.get_ref(), *size.get_ref()])),
        material: Some(sp("ground".into())),
        ..Default::default()
    }));
}

/// Side of the ground plane, metres: 20 times the farthest camera distance plus 4 object
/// sizes, at least 100 m.
fn ground_size_m(spec: &DatasetSpec) -> f64 {
    (20.0 * spec.camera.distance_m.hi + 4.0 * spec.objects.size_m.hi).max(100.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::spec::{Trajectory, load_str};
    use std::path::Path;

    fn spec(text: &str) -> DatasetSpec {
        load_str(text, Path::new("d.toml"), Path::new(".")).unwrap()
    }

    #[test]
    fn the_same_sequence_is_the_same_text() {
        let s = spec("[dataset]\nseed = 7\n[camera]\ntrajectory = [\"static\", \"orbit\", \"dolly\", \"random\"]\n");
        for i in 0..8 {
            assert_eq!(sequence_scene_toml(&s, i), sequence_scene_toml(&s, i));
        }
        assert_ne!(sequence_scene_toml(&s, 0), sequence_scene_toml(&s, 1));
        let other =
            spec("[dataset]\nseed = 8\n[camera]\ntrajectory = [\"static\", \"orbit\", \"dolly\", \"random\"]\n");
        assert_ne!(sequence_scene_toml(&s, 0), sequence_scene_toml(&other, 0));
    }

    #[test]
    fn a_sequence_does_not_depend_on_the_number_of_sequences() {
        let a = spec("[dataset]\nseed = 3\nsequences = 2\n");
        let b = spec("[dataset]\nseed = 3\nsequences = 50\n");
        assert_eq!(sequence_scene_toml(&a, 1), sequence_scene_toml(&b, 1));
    }

    #[test]
    fn every_trajectory_gives_a_loadable_scene_with_the_drawn_objects() {
        for traj in Trajectory::NAMES {
            let s = spec(&format!(
                "[dataset]\nseed = 11\nframes_per_sequence = 5\n[camera]\ntrajectory = \"{traj}\"\n\
                 [objects]\ncount = [4, 4]\nmotion_probability = 0.5\nangular_speed_deg_s = [100, 400]\n\
                 [lighting]\npoint_lights = [1, 2]\n"
            ));
            for i in 0..6 {
                let g = sequence_scene(&s, i);
                assert_eq!(g.objects, 4, "{traj} {i}: {:?}", g.warnings);
                let scene = crate::scene::load_desc(&g.desc, Path::new("scene.toml"), Path::new("."))
                    .unwrap_or_else(|e| panic!("{traj} sequence {i}: {e}\n{}", g.toml()));
                assert_eq!(scene.instances.len(), 5);
                assert_eq!(scene.render.frames, 5);
                assert_eq!(scene.camera.motion.is_some(), *traj != "static");
            }
        }
    }

    /// `scene.toml` parses back to the very description that was rendered, every number and
    /// string equal, so re-rendering a sequence from it gives the same scene.
    #[test]
    fn the_written_scene_file_is_the_generated_description() {
        for traj in Trajectory::NAMES {
            let s = spec(&format!(
                "[dataset]\nseed = 5\nframes_per_sequence = 4\n[camera]\ntrajectory = \"{traj}\"\n\
                 [objects]\ncount = [3, 5]\nmotion_probability = 0.5\n\
                 [materials]\ntexture_probability = 0.5\ntextures = [\"checker\", \"grid\", \"noise\"]\n\
                 [lighting]\npoint_lights = [0, 2]\n"
            ));
            for i in 0..4 {
                let g = sequence_scene(&s, i);
                let text = g.toml();
                assert!(text.starts_with(&g.header), "{text}");
                let back: SceneDesc = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
                assert_eq!(back, g.desc, "{traj} {i}\n{text}");
                let a = crate::scene::load_desc(&g.desc, Path::new("scene.toml"), Path::new(".")).unwrap();
                let b = crate::scene::load_str(&text, Path::new("scene.toml"), Path::new(".")).unwrap();
                assert_eq!(a.geometry, b.geometry);
                assert_eq!(a.instances, b.instances);
                assert_eq!((a.materials, a.lights, a.render), (b.materials, b.lights, b.render));
            }
        }
    }
}
