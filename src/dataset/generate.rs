//! The procedural scene generator: sequence `i` of a [`DatasetSpec`] as scene-file text.
//!
//! Every choice is drawn from a counter-based stream ([`Draws`]) keyed on (dataset seed,
//! sequence index, stream, draw index), with one stream for the camera, one for the layout,
//! one per object (shape and placement), one per object material, one for the ground and
//! one for the lights. Sequence `i` is therefore the same whichever shard or thread
//! renders it, and a change to one object's draws leaves the others alone.
//!
//! The layout: a ground plane (y = 0) centred on the origin; the camera at a drawn distance
//! and elevation from the scene centre `(0, h, 0)`, looking at it, moving along its
//! trajectory; objects resting on the ground, each placed by casting a ray through a random
//! point of the frame-0 image onto the plane of its centre, kept when its bounding sphere is
//! inside the frame-0 view and clear of the camera path and of every other object at every
//! half-frame time of the sequence (bounded retries; an object that does not fit is left out
//! with a warning); lights within the photometric ranges of `[lighting]`.

use crate::dataset::appearance::{material, num, rot_y, texture, v3};
pub use crate::dataset::draws::Draws;
use crate::dataset::spec::{Classes, DatasetSpec, Primitive, Trajectory};
use glam::DVec3;
use std::fmt::Write;

/// Placement attempts per object before it is left out.
pub const PLACEMENT_TRIES: u32 = 200;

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
const OBJECT: u64 = 1 << 32;
const OBJECT_MATERIAL: u64 = 2 << 32;

/// A generated sequence scene.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedScene {
    /// The scene file text.
    pub toml: String,
    /// Objects drawn (besides the ground).
    pub requested_objects: u32,
    /// Objects placed (fewer when some did not fit).
    pub objects: u32,
    /// What did not go as drawn (objects left out).
    pub warnings: Vec<String>,
}

/// The scene-file text of sequence `sequence_index` (see [`sequence_scene`]).
pub fn sequence_scene_toml(spec: &DatasetSpec, sequence_index: u32) -> String {
    sequence_scene(spec, sequence_index).toml
}

/// One pose key: time, position and (camera) look-at point or (object) yaw in degrees.
#[derive(Clone, Copy, Debug)]
struct PathKey {
    t: f64,
    p: DVec3,
}

/// A piecewise-linear path through keys sorted by time (held before the first, after the last).
fn path_at(keys: &[PathKey], t: f64) -> DVec3 {
    let i = keys.partition_point(|k| k.t <= t);
    if i == 0 {
        return keys[0].p;
    }
    if i == keys.len() {
        return keys[keys.len() - 1].p;
    }
    let (a, b) = (keys[i - 1], keys[i]);
    a.p.lerp(b.p, (t - a.t) / (b.t - a.t))
}

/// An object placed in the scene.
struct Placed {
    /// Bounding-sphere centre over time (keys).
    centre: Vec<PathKey>,
    radius: f64,
}

/// Generates sequence `sequence_index` of `spec`: see the module documentation.
pub fn sequence_scene(spec: &DatasetSpec, sequence_index: u32) -> GeneratedScene {
    let seed = spec.seed;
    let i = sequence_index;
    let fr = spec.frame_rate;
    let m = spec.frames_per_sequence;
    // Keys span frame 0's shutter opening to past the last frame.
    let (t0, t1) = (-1.0 / fr, m as f64 / fr);
    // Collision checks at every half-frame time of the sequence.
    let check_times: Vec<f64> = (0..2 * m).map(|k| k as f64 / (2.0 * fr)).collect();
    let mut warnings = Vec::new();
    let mut out = String::new();

    // Camera.
    let mut cd = Draws::new(seed, i, CAMERA);
    let cam = &spec.camera;
    let focal = cd.range(cam.focal_length_mm);
    let dist = cd.range(cam.distance_m);
    let elev = cd.range(cam.elevation_deg).to_radians();
    let az = cd.between(0.0, std::f64::consts::TAU);
    let size = spec.objects.size_m;
    let target = DVec3::new(0.0, 0.25 * (size.lo + size.hi), 0.0);
    let offset =
        |az: f64, elev: f64, d: f64| DVec3::new(d * elev.cos() * az.sin(), d * elev.sin(), d * elev.cos() * az.cos());
    let pos0 = target + offset(az, elev, dist);
    let trajectory = cam.trajectories[cd.index(cam.trajectories.len())];
    let cam_keys: Vec<PathKey> = match trajectory {
        Trajectory::Static => vec![PathKey { t: 0.0, p: pos0 }],
        Trajectory::Orbit => {
            let w = cd.range(cam.orbit_speed_deg_s).to_radians() * if cd.chance(0.5) { 1.0 } else { -1.0 };
            let segments = ((w.abs() * (t1 - t0)) / 5f64.to_radians())
                .ceil()
                .clamp(1.0, 2.0 * (m as f64 + 2.0)) as u32;
            (0..=segments)
                .map(|j| {
                    let t = t0 + (t1 - t0) * j as f64 / segments as f64;
                    PathKey {
                        t,
                        p: target + offset(az + w * t, elev, dist),
                    }
                })
                .collect()
        }
        Trajectory::Dolly => {
            let v = cd.range(cam.dolly_speed_m_s);
            let toward = cd.chance(0.5) && dist - v * t1 >= 0.3 * dist;
            let dir = (pos0 - target).normalize();
            let s = if toward { -v } else { v };
            [t0, t1]
                .map(|t| PathKey {
                    t,
                    p: pos0 + dir * s * t,
                })
                .to_vec()
        }
        Trajectory::Random => {
            let v = cd.range(cam.random_speed_m_s);
            let segments = ((t1 / 0.5).ceil() as u32).clamp(1, 1000);
            let dt = t1 / segments as f64;
            let mut keys = vec![PathKey { t: 0.0, p: pos0 }];
            let mut p = pos0;
            for j in 1..=segments {
                let dir = DVec3::new(
                    cd.between(-1.0, 1.0),
                    0.3 * cd.between(-1.0, 1.0),
                    cd.between(-1.0, 1.0),
                )
                .try_normalize()
                .unwrap_or(DVec3::X);
                let o = p + dir * v * dt - target;
                // Stay around the centre: 0.4 to 2 times the distance, 2 to 80 degrees up.
                let r = o.length().clamp(0.4 * dist, 2.0 * dist);
                let e = (o.y / o.length().max(1e-9))
                    .asin()
                    .clamp(2f64.to_radians(), 80f64.to_radians());
                let a = o.x.atan2(o.z);
                p = target + offset(a, e, r);
                keys.push(PathKey { t: j as f64 * dt, p });
            }
            // Extend the first segment back to frame 0's shutter opening.
            let back = pos0 + (pos0 - keys[1].p) * (-t0 / dt);
            keys.insert(0, PathKey { t: t0, p: back });
            keys
        }
    };
    // The frame-0 camera frame (OpenCV: x right, y down, z forward) and half-angle tangents.
    let fwd = (target - pos0).normalize();
    let right = fwd.cross(DVec3::Y).normalize();
    let down = fwd.cross(right);
    let tan_x = cam.sensor_used_mm.0 / 2.0 / focal;
    let tan_y = cam.sensor_used_mm.1 / 2.0 / focal;

    writeln!(
        out,
        "# Sequence {i} of a camsim dataset (seed {seed}), written by `camsim generate` from {}.\n\
         # Re-render it with `camsim render scene.toml`. Trajectory: {trajectory:?}.",
        spec.source
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    )
    .ok();
    let render_seed = Draws::new(seed, i, RENDER).next_u64() & (i64::MAX as u64);
    writeln!(
        out,
        "\n[render]\nspp = {}\nmax_depth = {}\nseed = {render_seed}\nframe_rate = {}\nframes = {m}",
        spec.spp,
        spec.max_depth,
        num(fr)
    )
    .ok();
    writeln!(out, "\n[sensor]\npreset = \"{}\"", spec.sensor_preset).ok();
    writeln!(
        out,
        "\n[camera]\nresolution = [{}, {}]\nfocal_length_mm = {}",
        spec.width,
        spec.height,
        num(focal)
    )
    .ok();
    match (&cam.sensor, cam.sensor_width_mm) {
        (Some(s), _) => writeln!(out, "sensor = \"{s}\"").ok(),
        (None, Some(w)) => writeln!(out, "sensor_width_mm = {}", num(w)).ok(),
        (None, None) => None,
    };
    if cam_keys.len() == 1 {
        writeln!(out, "position = {}\nlook_at = {}", v3(pos0), v3(target)).ok();
    } else {
        writeln!(out, "keyframes = [").ok();
        for k in &cam_keys {
            writeln!(
                out,
                "    {{ time_s = {:?}, position = {}, look_at = {} }},",
                k.t,
                v3(k.p),
                v3(target)
            )
            .ok();
        }
        writeln!(out, "]").ok();
    }

    // Ground.
    let ground_size = (20.0 * cam.distance_m.hi + 4.0 * size.hi).max(100.0);
    let mut gd = Draws::new(seed, i, GROUND);
    let grey = gd.between(0.15, 0.7);
    let tint = DVec3::new(gd.between(0.85, 1.0), gd.between(0.85, 1.0), gd.between(0.85, 1.0));
    writeln!(out, "\n[materials.ground]\ntype = \"lambertian\"").ok();
    if gd.chance(spec.materials.texture_probability) {
        let cells = ground_size / gd.between(0.5, 2.0);
        writeln!(out, "albedo_texture = {}", texture(spec, &mut gd, cells)).ok();
    } else {
        writeln!(out, "albedo = {}", v3(tint * grey)).ok();
    }
    writeln!(
        out,
        "\n[[object]]\nname = \"ground\"\nclass = \"ground\"\ntype = \"plane\"\nsize = [{0}, {0}]\nmaterial = \"ground\"",
        num(ground_size)
    )
    .ok();

    // Objects.
    let os = &spec.objects;
    let mut ld = Draws::new(seed, i, LAYOUT);
    let requested = ld.int(os.count.lo, os.count.hi);
    let mut placed: Vec<Placed> = Vec::new();
    let shapes = os.types.len() + os.meshes.len();
    for k in 0..requested {
        let mut d = Draws::new(seed, i, OBJECT + k as u64);
        let shape = d.index(shapes);
        let class = match &os.classes {
            Classes::ByType if shape < os.types.len() => os.types[shape].name().to_string(),
            Classes::ByType => os.meshes[shape - os.types.len()].stem.clone(),
            Classes::Names(n) => n[d.index(n.len())].clone(),
        };
        let moving = d.chance(os.motion_probability);
        let (velocity, spin) = if moving {
            let heading = d.between(0.0, std::f64::consts::TAU);
            let speed = d.range(os.speed_m_s);
            let w = d.range(os.angular_speed_deg_s) * if d.chance(0.5) { 1.0 } else { -1.0 };
            (DVec3::new(heading.sin(), 0.0, heading.cos()) * speed, w)
        } else {
            (DVec3::ZERO, 0.0)
        };
        let yaw0 = d.between(-180.0, 180.0);
        let mut found = None;
        for _ in 0..PLACEMENT_TRIES {
            let s = d.range(size);
            let geo = shape_geometry(spec, shape, s, &mut d);
            // A ray through a random point of the frame-0 image onto the plane of the centre.
            let (u, w) = (d.between(-0.9, 0.9), d.between(-0.9, 0.9));
            let dir = fwd + right * (u * tan_x) + down * (w * tan_y);
            if dir.y.abs() < 1e-9 {
                continue;
            }
            let t = (geo.centre_height - pos0.y) / dir.y;
            if t < 0.3 * dist || t > 1.5 * dist {
                continue;
            }
            let c0 = pos0 + dir * t;
            let r = geo.radius;
            // The whole bounding sphere inside the frame-0 view.
            let rel = c0 - pos0;
            let z = rel.dot(fwd);
            if z <= r + 0.05
                || (rel.dot(right).abs() + r) / z > 0.98 * tan_x
                || (rel.dot(down).abs() + r) / z > 0.98 * tan_y
            {
                continue;
            }
            let at = |t: f64| c0 + velocity * t;
            let clear = check_times.iter().all(|&t| {
                let c = at(t);
                path_at(&cam_keys, t).distance(c) > r + 0.05
                    && placed
                        .iter()
                        .all(|p| path_at(&p.centre, t).distance(c) > r + p.radius + 0.01 * (r + p.radius))
            });
            if clear {
                found = Some((geo, c0));
                break;
            }
        }
        let Some((geo, c0)) = found else {
            warnings.push(format!(
                "sequence {i}: object {} of {requested} left out: no place for it clear of the others and \
                 inside the view after {PLACEMENT_TRIES} tries (fewer or smaller [objects], or a larger \
                 [camera] distance_m)",
                k + 1
            ));
            continue;
        };
        let name = format!("object_{}", k + 1);
        let mut md = Draws::new(seed, i, OBJECT_MATERIAL + k as u64);
        let is_mesh = shape >= os.types.len();
        let own_material = is_mesh && os.keep_mesh_materials;
        if !own_material {
            writeln!(out, "\n[materials.{name}]\n{}", material(spec, &mut md)).ok();
        }
        writeln!(
            out,
            "\n[[object]]\nname = \"{name}\"\nclass = {}",
            toml::Value::String(class)
        )
        .ok();
        out.push_str(&geo.keys);
        if !own_material {
            writeln!(out, "material = \"{name}\"").ok();
        }
        // Pose: `translate` of the ground contact point plus the shape's offset (its centre for
        // primitives; for meshes, the scaled file origin relative to its bounds).
        let base = DVec3::new(c0.x, 0.0, c0.z);
        let translate = |p: DVec3, yaw: f64| p + rot_y(geo.origin, yaw);
        if moving {
            let segments = ((spin.abs() * (t1 - t0)) / 90.0)
                .ceil()
                .clamp(1.0, 2.0 * m as f64 + 4.0) as u32;
            writeln!(out, "keyframes = [").ok();
            for j in 0..=segments {
                let t = t0 + (t1 - t0) * j as f64 / segments as f64;
                let yaw = yaw0 + spin * t;
                write!(
                    out,
                    "    {{ time_s = {t:?}, translate = {}, rotate_deg = [0.0, {}, 0.0]",
                    v3(translate(base + velocity * t, yaw)),
                    num(yaw)
                )
                .ok();
                if let Some(s) = geo.scale {
                    write!(out, ", scale = {}", num(s)).ok();
                }
                writeln!(out, " }},").ok();
            }
            writeln!(out, "]").ok();
        } else {
            writeln!(
                out,
                "translate = {}\nrotate_deg = [0.0, {}, 0.0]",
                v3(translate(base, yaw0)),
                num(yaw0)
            )
            .ok();
            if let Some(s) = geo.scale {
                writeln!(out, "scale = {}", num(s)).ok();
            }
        }
        placed.push(Placed {
            centre: [t0, t1]
                .map(|t| PathKey {
                    t,
                    p: c0 + velocity * t,
                })
                .to_vec(),
            radius: geo.radius,
        });
    }

    // Lights.
    let ls = &spec.lighting;
    let mut d = Draws::new(seed, i, LIGHTS);
    let mut lights = 0;
    if d.chance(ls.sun_probability) {
        let lux = d.range(ls.sun_illuminance_lux);
        let e = d.range(ls.sun_elevation_deg).to_radians();
        let a = d.between(0.0, std::f64::consts::TAU);
        let dir = -offset(a, e, 1.0);
        let warm = DVec3::new(1.0, 0.85, 0.7).lerp(DVec3::ONE, d.uniform());
        writeln!(
            out,
            "\n[[light]]\nname = \"sun\"\ntype = \"sun\"\ndirection = {}\nilluminance_lux = {}\ncolor = {}",
            v3(dir),
            num(lux),
            v3(warm)
        )
        .ok();
        lights += 1;
    }
    if d.chance(ls.sky_probability) {
        let nits = d.range(ls.sky_luminance_nits);
        let blue = DVec3::new(0.55, 0.7, 1.0).lerp(DVec3::new(0.9, 0.95, 1.0), d.uniform());
        writeln!(
            out,
            "\n[[light]]\nname = \"sky\"\ntype = \"environment\"\nluminance_nits = {}\ncolor = {}",
            num(nits),
            v3(blue)
        )
        .ok();
        lights += 1;
    }
    let points = d.int(ls.point_lights.lo, ls.point_lights.hi);
    let horizontal = (pos0 - target).with_y(0.0).length().max(1.0);
    let inside = |p: DVec3| {
        check_times.iter().any(|&t| {
            placed
                .iter()
                .any(|o| path_at(&o.centre, t).distance(p) < o.radius + 0.05)
        })
    };
    for j in 0..points {
        let mut spot = None;
        for _ in 0..50 {
            let rho = d.uniform().sqrt() * 0.8 * horizontal;
            let phi = d.between(0.0, std::f64::consts::TAU);
            let p = DVec3::new(rho * phi.cos(), d.range(ls.point_height_m), rho * phi.sin());
            if !inside(p) {
                spot = Some(p);
                break;
            }
        }
        let cd = d.range(ls.point_intensity_cd);
        let warm = DVec3::new(1.0, 0.75, 0.5).lerp(DVec3::ONE, d.uniform());
        let Some(p) = spot else {
            warnings.push(format!(
                "sequence {i}: point light {} left out: every position tried is inside an object",
                j + 1
            ));
            continue;
        };
        writeln!(
            out,
            "\n[[light]]\nname = \"point_{}\"\ntype = \"point\"\nposition = {}\nintensity_cd = {}\ncolor = {}",
            j + 1,
            v3(p),
            num(cd),
            v3(warm)
        )
        .ok();
        lights += 1;
    }
    if lights == 0 {
        // Nothing drawn would light the scene: one point light above its centre.
        let p = DVec3::new(0.0, ls.point_height_m.hi.max(2.0 * size.hi + 1.0), 0.0);
        writeln!(
            out,
            "\n[[light]]\nname = \"fallback\"\ntype = \"point\"\nposition = {}\nintensity_cd = {}",
            v3(p),
            num(ls.point_intensity_cd.hi.max(1.0))
        )
        .ok();
    }
    GeneratedScene {
        toml: out,
        requested_objects: requested,
        objects: placed.len() as u32,
        warnings,
    }
}

/// A shape's scene keys and the numbers placement needs.
struct ShapeGeometry {
    /// `type = ...` and the shape's keys, one per line.
    keys: String,
    /// Bounding-sphere radius, metres.
    radius: f64,
    /// Height of the bounding-sphere centre above the ground.
    centre_height: f64,
    /// `translate` minus the ground contact point, before the yaw (meshes: the scaled file
    /// origin from the bottom centre of its bounds; primitives: up to their centre).
    origin: DVec3,
    /// Uniform scale (meshes).
    scale: Option<f64>,
}

/// Draws the dimensions of shape `shape` (an index into types, then meshes) whose largest
/// dimension is `s`.
fn shape_geometry(spec: &DatasetSpec, shape: usize, s: f64, d: &mut Draws) -> ShapeGeometry {
    let os = &spec.objects;
    let centred = |keys: String, radius: f64, half_height: f64| ShapeGeometry {
        keys,
        radius,
        centre_height: half_height,
        origin: DVec3::new(0.0, half_height, 0.0),
        scale: None,
    };
    if shape >= os.types.len() {
        let mesh = &os.meshes[shape - os.types.len()];
        let (lo, hi) = (DVec3::from_array(mesh.min), DVec3::from_array(mesh.max));
        let extent = (hi - lo).max_element().max(1e-9);
        let scale = s / extent;
        let bottom_centre = DVec3::new(0.5 * (lo.x + hi.x), lo.y, 0.5 * (lo.z + hi.z));
        return ShapeGeometry {
            keys: format!(
                "type = \"{}\"\npath = {}\n",
                mesh.kind,
                crate::dataset::spec::toml_string(&mesh.path)
            ),
            radius: 0.5 * (hi - lo).length() * scale,
            centre_height: 0.5 * (hi.y - lo.y) * scale,
            origin: -bottom_centre * scale,
            scale: Some(scale),
        };
    }
    match os.types[shape] {
        Primitive::Box => {
            let mut e = [s, s * d.between(0.4, 1.0), s * d.between(0.4, 1.0)];
            // Any of the three edges may be the longest (tall, wide or deep boxes).
            let k = d.index(3);
            e.swap(0, k);
            let e = DVec3::from_array(e);
            centred(
                format!("type = \"box\"\nsize = {}\n", v3(e)),
                0.5 * e.length(),
                0.5 * e.y,
            )
        }
        Primitive::Sphere => centred(
            format!("type = \"sphere\"\nradius = {}\n", num(0.5 * s)),
            0.5 * s,
            0.5 * s,
        ),
        Primitive::Cylinder => {
            let (r, h) = if d.chance(0.5) {
                (0.5 * s * d.between(0.3, 1.0), s)
            } else {
                (0.5 * s, s * d.between(0.3, 1.0))
            };
            centred(
                format!("type = \"cylinder\"\nradius = {}\nheight = {}\n", num(r), num(h)),
                (r * r + 0.25 * h * h).sqrt(),
                0.5 * h,
            )
        }
        Primitive::Quad => {
            let (w, h) = if d.chance(0.5) {
                (s, s * d.between(0.4, 1.0))
            } else {
                (s * d.between(0.4, 1.0), s)
            };
            centred(
                format!("type = \"quad\"\nsize = [{}, {}]\n", num(w), num(h)),
                0.5 * (w * w + h * h).sqrt(),
                0.5 * h,
            )
        }
        Primitive::Disk => centred(
            format!("type = \"disk\"\nradius = {}\n", num(0.5 * s)),
            0.5 * s,
            0.5 * s,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::spec::load_str;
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
                let scene = crate::scene::load_str(&g.toml, Path::new("scene.toml"), Path::new("."))
                    .unwrap_or_else(|e| panic!("{traj} sequence {i}: {e}\n{}", g.toml));
                assert_eq!(scene.instances.len(), 5);
                assert_eq!(scene.render.frames, 5);
                assert_eq!(scene.camera.motion.is_some(), *traj != "static");
            }
        }
    }
}
