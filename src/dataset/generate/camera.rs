//! The camera of a generated sequence: its drawn focal length, distance and elevation from the
//! scene centre, and its trajectory as keyed positions (always looking at the centre).

use super::objects::Placed;
use super::{LENS, Sequence};
use crate::dataset::appearance::{f, q, vec3};
use crate::dataset::spec::{DatasetSpec, Focus, Trajectory};
use crate::random::RandomStream;
use crate::scene::desc::{CameraDesc, KeyDesc, sp};
use glam::DVec3;

/// One pose key: time, seconds, and position, metres.
#[derive(Clone, Copy, Debug)]
pub struct PathKey {
    /// Time, seconds.
    pub t: f64,
    /// Position, metres.
    pub p: DVec3,
}

/// A piecewise-linear path through keys sorted by time (held before the first, after the last).
pub fn path_at(keys: &[PathKey], t: f64) -> DVec3 {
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

/// The point at azimuth `az` and elevation `elev` (radians) and distance `d` (metres) from
/// the origin: +y up, azimuth 0 along +z.
pub fn offset(az: f64, elev: f64, d: f64) -> DVec3 {
    DVec3::new(d * elev.cos() * az.sin(), d * elev.sin(), d * elev.cos() * az.cos())
}

/// The drawn camera of a sequence.
pub struct CameraPath {
    /// Focal length, millimetres.
    pub focal_mm: f64,
    /// Distance from the scene centre at frame 0, metres.
    pub dist: f64,
    /// The point it looks at, metres.
    pub target: DVec3,
    /// Position at frame 0, metres.
    pub pos0: DVec3,
    /// The trajectory drawn.
    pub trajectory: Trajectory,
    /// Its positions over time (one key: static).
    pub keys: Vec<PathKey>,
    /// The frame-0 camera frame (OpenCV: x right, y down, z forward), unit vectors.
    pub fwd: DVec3,
    /// Image right.
    pub right: DVec3,
    /// Image down.
    pub down: DVec3,
    /// Tangents of the half angles of view along x and y.
    pub tan_x: f64,
    /// See `tan_x`.
    pub tan_y: f64,
}

/// Draws the camera of `seq` from its camera stream `cd`.
pub(super) fn draw(seq: &Sequence, cd: &mut RandomStream) -> CameraPath {
    let cam = &seq.spec.camera;
    let focal_mm = cam.focal_length_mm.draw(cd);
    let dist = cam.distance_m.draw(cd);
    let elev = cam.elevation_deg.draw(cd).to_radians();
    let az = cd.between(0.0, std::f64::consts::TAU);
    let size = seq.spec.objects.size_m;
    let target = DVec3::new(0.0, 0.25 * (size.lo + size.hi), 0.0);
    let pos0 = target + offset(az, elev, dist);
    let trajectory = cam.trajectories[cd.index(cam.trajectories.len())];
    let keys = match trajectory {
        Trajectory::Static => vec![PathKey { t: 0.0, p: pos0 }],
        Trajectory::Orbit => orbit(seq, cd, target, az, elev, dist),
        Trajectory::Dolly => dolly(seq, cd, target, pos0, dist),
        Trajectory::Random => random(seq, cd, target, pos0, dist),
    };
    let fwd = (target - pos0).normalize();
    let right = fwd.cross(DVec3::Y).normalize();
    CameraPath {
        focal_mm,
        dist,
        target,
        pos0,
        trajectory,
        keys,
        fwd,
        right,
        down: fwd.cross(right),
        tan_x: cam.sensor_used_mm.0 / 2.0 / focal_mm,
        tan_y: cam.sensor_used_mm.1 / 2.0 / focal_mm,
    }
}

/// Around the vertical axis through the centre at a drawn angular speed, a key every 5 degrees.
fn orbit(seq: &Sequence, cd: &mut RandomStream, target: DVec3, az: f64, elev: f64, dist: f64) -> Vec<PathKey> {
    let cam = &seq.spec.camera;
    let (t0, t1, m) = (seq.t0, seq.t1, seq.spec.frames_per_sequence);
    let w = cam.orbit_speed_deg_s.draw(cd).to_radians() * if cd.chance(0.5) { 1.0 } else { -1.0 };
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

/// Along the line of sight, towards the centre (when it stays 0.3 of the distance away) or away.
fn dolly(seq: &Sequence, cd: &mut RandomStream, target: DVec3, pos0: DVec3, dist: f64) -> Vec<PathKey> {
    let v = seq.spec.camera.dolly_speed_m_s.draw(cd);
    let toward = cd.chance(0.5) && dist - v * seq.t1 >= 0.3 * dist;
    let dir = (pos0 - target).normalize();
    let s = if toward { -v } else { v };
    [seq.t0, seq.t1]
        .map(|t| PathKey {
            t,
            p: pos0 + dir * s * t,
        })
        .to_vec()
}

/// A random path at a drawn speed, a key every 0.5 s, staying 0.4 to 2 times the distance from
/// the centre and 2 to 80 degrees up.
fn random(seq: &Sequence, cd: &mut RandomStream, target: DVec3, pos0: DVec3, dist: f64) -> Vec<PathKey> {
    let (t0, t1) = (seq.t0, seq.t1);
    let v = seq.spec.camera.random_speed_m_s.draw(cd);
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

impl CameraPath {
    /// `[camera]`: resolution, focal length, sensor size, and the pose (position and look-at
    /// point, or keyframes when it moves).
    pub fn desc(&self, spec: &DatasetSpec) -> CameraDesc {
        let cam = &spec.camera;
        let mut d = CameraDesc {
            resolution: Some(sp(vec![spec.width as i64, spec.height as i64])),
            focal_length_mm: Some(f(self.focal_mm)),
            ..Default::default()
        };
        match (&cam.sensor, cam.sensor_width_mm) {
            (Some(s), _) => d.sensor = Some(sp(s.clone())),
            (None, Some(w)) => d.sensor_width_mm = Some(f(w)),
            (None, None) => {}
        }
        if self.keys.len() == 1 {
            d.position = Some(vec3(self.pos0));
            d.look_at = Some(vec3(self.target));
        } else {
            let keys = self.keys.iter().map(|k| {
                sp(KeyDesc {
                    time_s: sp(k.t),
                    position: Some(vec3(k.p)),
                    look_at: Some(vec3(self.target)),
                    ..Default::default()
                })
            });
            d.keyframes = Some(sp(keys.collect()));
        }
        d
    }
}

/// Depth of field: with `[camera] defocus_probability`, makes `desc` a thin lens with a drawn
/// f-number, focused (along the optical axis at frame 0) on a drawn object's bounding-sphere
/// centre or on the scene centre. Draws nothing when the probability is 0, so datasets without
/// the key are unchanged.
pub(super) fn defocus(seq: &Sequence, cam: &CameraPath, objects: &[Placed], desc: &mut CameraDesc) {
    let cs = &seq.spec.camera;
    if cs.defocus_probability <= 0.0 {
        return;
    }
    let mut d = seq.draws(LENS);
    if !d.chance(cs.defocus_probability) {
        return;
    }
    let n = cs.f_number.draw(&mut d);
    let point = match cs.focus[d.index(cs.focus.len())] {
        Focus::Object if !objects.is_empty() => path_at(&objects[d.index(objects.len())].centre, 0.0),
        _ => cam.target,
    };
    // Beyond the focal length (the loader's rule), whatever the drawn point.
    let focus_m = (point - cam.pos0).dot(cam.fwd).max(2.0 * cam.focal_mm / 1000.0);
    desc.model = Some(sp("thin_lens".to_string()));
    desc.f_number = Some(sp(q(n)));
    desc.focus_distance_m = Some(f(focus_m));
}
