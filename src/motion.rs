//! Keyframed rigid motion: translation interpolated linearly, rotation by spherical linear
//! interpolation (slerp, Shoemake 1985), scale linearly, between keys at times in seconds;
//! constant before the first key and after the last.
//!
//! Camera keys given as `position` + `look_at` (+ `up`) carry their aim
//! ([`Keyframes::with_aims`]): between two such keys the look-at target and the up vector are
//! interpolated linearly too, and the rotation is the look-at rotation from the interpolated
//! position towards the interpolated target, so the camera keeps looking at the (moving)
//! target at every time, not only on its keys (a slerp of the key rotations does not).

use crate::math::{Mat3, Mat4, Quat, Transform, Vec3};

/// Camera-to-world rotation (OpenCV camera axes: x right, y down, z forward) of a camera at
/// `position` looking towards `target`, with `up` as the world up hint (not necessarily unit):
/// `z = normalise(target - position)`, `x = normalise(z x up)`, `y = z x x`. `None` when the
/// view direction is zero or parallel to `up`.
pub fn look_at_rotation(position: Vec3, target: Vec3, up: Vec3) -> Option<Mat3> {
    let z = (target - position).try_normalize()?;
    let x = z.cross(up).try_normalize()?;
    let y = z.cross(x);
    Some(Mat3::from_cols(x, y, z))
}

/// Where a camera key looks: a world target point and an up hint, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aim {
    /// The point the camera looks at, metres (world).
    pub target: Vec3,
    /// The world up hint (not necessarily unit).
    pub up: Vec3,
}

/// One key: the object-to-world (or camera-to-world) pose at `time_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// Time of the key, seconds.
    pub time_s: f64,
    /// Translation, metres.
    pub translate: Vec3,
    /// Rotation.
    pub rotate: Quat,
    /// Per-axis scale.
    pub scale: Vec3,
}

/// Keys sorted by time (at least one).
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframes {
    keys: Vec<Key>,
    /// Per key (same order), its look-at aim, when every key has one.
    aims: Option<Vec<Aim>>,
}

impl Keyframes {
    /// Keyframes from keys in any order; `None` when empty or two keys share a time.
    pub fn new(mut keys: Vec<Key>) -> Option<Self> {
        if keys.is_empty() {
            return None;
        }
        keys.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        if keys.windows(2).any(|w| w[0].time_s == w[1].time_s) {
            return None;
        }
        // Keep consecutive rotations in the same hemisphere so slerp takes the short way.
        for i in 1..keys.len() {
            if keys[i].rotate.dot(keys[i - 1].rotate) < 0.0 {
                keys[i].rotate = -keys[i].rotate;
            }
        }
        Some(Self { keys, aims: None })
    }

    /// The same keyframes re-aimed between keys: `aims` holds `(time_s, aim)` for every key
    /// (any order; the times must be the keys' times). Between keys the target and the up hint
    /// are interpolated linearly and the rotation looks from the interpolated position at the
    /// interpolated target (camera-to-world, OpenCV axes: z forward, y down); where that view
    /// is degenerate (target on the camera, or along `up`) the slerped rotation is kept.
    /// `None` when the times do not match the keys'.
    pub fn with_aims(mut self, mut aims: Vec<(f64, Aim)>) -> Option<Self> {
        aims.sort_by(|a, b| a.0.total_cmp(&b.0));
        if aims.len() != self.keys.len() || aims.iter().zip(&self.keys).any(|(a, k)| a.0 != k.time_s) {
            return None;
        }
        self.aims = Some(aims.into_iter().map(|(_, a)| a).collect());
        Some(self)
    }

    /// The look-at aims of the keys, when the keyframes re-aim between keys.
    pub fn aims(&self) -> Option<&[Aim]> {
        self.aims.as_deref()
    }

    /// The keys, sorted by time.
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }

    /// The interpolated pose at `time_s`: (translation, rotation, scale).
    pub fn pose(&self, time_s: f64) -> (Vec3, Quat, Vec3) {
        let k = &self.keys;
        let i = k.partition_point(|key| key.time_s <= time_s);
        if i == 0 {
            return (k[0].translate, k[0].rotate, k[0].scale);
        }
        if i == k.len() {
            let l = k[k.len() - 1];
            return (l.translate, l.rotate, l.scale);
        }
        let (a, b) = (k[i - 1], k[i]);
        let s = ((time_s - a.time_s) / (b.time_s - a.time_s)) as f32;
        let translate = a.translate.lerp(b.translate, s);
        let slerped = a.rotate.slerp(b.rotate, s).normalize();
        let rotate = self
            .aims
            .as_ref()
            .and_then(|aims| {
                let (p, q) = (aims[i - 1], aims[i]);
                look_at_rotation(translate, p.target.lerp(q.target, s), p.up.lerp(q.up, s))
            })
            .map_or(slerped, |r| {
                let r = Quat::from_mat3(&r).normalize();
                // The hemisphere of the slerp, so that nearby times give nearby quaternions.
                if r.dot(slerped) < 0.0 { -r } else { r }
            });
        (translate, rotate, a.scale.lerp(b.scale, s))
    }

    /// The object-to-world transform at `time_s` (scale, then rotation, then translation).
    pub fn transform(&self, time_s: f64) -> Transform {
        let (t, r, s) = self.pose(time_s);
        Transform::new(Mat4::from_scale_rotation_translation(s, r, t))
    }

    /// True when the pose changes between `t0` and `t1`.
    pub fn moves_during(&self, t0: f64, t1: f64) -> bool {
        let (a, b) = (self.pose(t0), self.pose(t1));
        a != b || self.keys.iter().any(|k| k.time_s > t0 && k.time_s < t1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(t: f64, x: f32, yaw_deg: f32) -> Key {
        Key {
            time_s: t,
            translate: Vec3::new(x, 0.0, 0.0),
            rotate: Quat::from_rotation_y(yaw_deg.to_radians()),
            scale: Vec3::ONE,
        }
    }

    #[test]
    fn translation_is_linear_and_rotation_slerps() {
        let k = Keyframes::new(vec![key(1.0, 2.0, 90.0), key(0.0, 0.0, 0.0)]).unwrap();
        let (t, r, _) = k.pose(0.25);
        assert!((t.x - 0.5).abs() < 1e-6);
        assert!(
            (r.angle_between(Quat::IDENTITY).to_degrees() - 22.5).abs() < 1e-3,
            "constant angular speed"
        );
        assert_eq!(k.pose(-1.0).0, Vec3::ZERO, "held before the first key");
        assert_eq!(k.pose(5.0).0.x, 2.0, "held after the last key");
        assert!(k.moves_during(0.1, 0.2) && !k.moves_during(2.0, 3.0));
    }

    #[test]
    fn look_at_keys_keep_looking_at_the_interpolated_target() {
        // A camera tracking past a target: at x = -2 and x = +2, 4 m in front of the origin,
        // both keys looking at the origin. Slerp would look 0.5 of the way between the two
        // key directions; re-aiming looks at the target at every time.
        let target = Vec3::ZERO;
        let up = Vec3::Y;
        let key_at = |t: f64, x: f32| {
            let p = Vec3::new(x, 0.0, 4.0);
            let r = look_at_rotation(p, target, up).unwrap();
            Key {
                time_s: t,
                translate: p,
                rotate: Quat::from_mat3(&r),
                scale: Vec3::ONE,
            }
        };
        let keys = vec![key_at(0.0, -2.0), key_at(1.0, 2.0)];
        let slerped = Keyframes::new(keys.clone()).unwrap();
        let aim = Aim { target, up };
        let aimed = Keyframes::new(keys)
            .unwrap()
            .with_aims(vec![(1.0, aim), (0.0, aim)])
            .unwrap();
        for t in [0.1, 0.25, 0.5, 0.8] {
            let (p, r, _) = aimed.pose(t);
            let z = Mat3::from_quat(r).z_axis;
            let want = (target - p).normalize();
            assert!(z.angle_between(want) < 1e-5, "t = {t}: {}", z.angle_between(want));
        }
        // Slerp at t = 0.25 misses the target by a measurable angle (position -1, 0, 4).
        let (p, r, _) = slerped.pose(0.25);
        let miss = Mat3::from_quat(r).z_axis.angle_between((target - p).normalize());
        assert!(miss > 0.01, "{miss}");
        // On a key both are the key's pose.
        let (a, b) = (aimed.pose(0.0), slerped.pose(0.0));
        assert_eq!(a.0, b.0);
        let (ma, mb) = (Mat3::from_quat(a.1), Mat3::from_quat(b.1));
        assert!(ma.x_axis.distance(mb.x_axis) < 1e-6 && ma.z_axis.distance(mb.z_axis) < 1e-6);
        assert!(
            Keyframes::new(vec![key(0.0, 0.0, 0.0)])
                .unwrap()
                .with_aims(vec![(1.0, aim)])
                .is_none()
        );
    }

    #[test]
    fn look_at_axes_follow_opencv() {
        let r = look_at_rotation(Vec3::ZERO, -Vec3::Z, Vec3::Y).unwrap();
        assert!((r.x_axis - Vec3::X).length() < 1e-6, "x right");
        assert!((r.y_axis + Vec3::Y).length() < 1e-6, "y down");
        assert!((r.z_axis + Vec3::Z).length() < 1e-6, "z forward");
    }

    #[test]
    fn duplicate_times_are_rejected() {
        assert!(Keyframes::new(vec![key(1.0, 0.0, 0.0), key(1.0, 1.0, 0.0)]).is_none());
        assert!(Keyframes::new(vec![]).is_none());
    }
}
