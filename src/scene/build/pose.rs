//! Object poses: `translate`, `rotate_deg` and `scale`, or keyframes of them.

use super::Builder;
use crate::error::Result;
use crate::math::{Quat, Transform, Vec3, rotation_from_euler_deg};
use crate::motion::Keyframes;
use crate::scene::desc::{KeyDesc, Sp};

impl Builder<'_> {
    /// The transform of `translate` (metres), `rotate_deg` (X, then Y, then Z) and `scale`.
    pub(super) fn transform(
        &self,
        translate: &Option<Sp<Vec<f32>>>,
        rotate: &Option<Sp<Vec<f32>>>,
        scale: &Option<Sp<toml::Value>>,
    ) -> Result<Transform> {
        let (t, r, s) = self.trs(translate, rotate, scale)?;
        Ok(Transform::from_trs(t, r, s))
    }

    /// Keyframes from `keyframes = [{ time_s, translate, rotate_deg, scale }, ...]`.
    pub(super) fn keyframes(&self, keys: &Sp<Vec<Sp<KeyDesc>>>) -> Result<Keyframes> {
        let ctx = self.ctx;
        ctx.keyframes(keys, |k| {
            let kd = k.get_ref();
            for (v, key) in [(&kd.position, "position"), (&kd.look_at, "look_at"), (&kd.up, "up")] {
                if let Some(v) = v {
                    return Err(ctx.err(
                        v.span(),
                        format!("key `{key}` belongs to camera keyframes; objects take translate, rotate_deg, scale"),
                    ));
                }
            }
            self.trs(&kd.translate, &kd.rotate_deg, &kd.scale)
        })
    }

    /// Translation, rotation and scale (a non-zero finite number or three of them).
    fn trs(
        &self,
        translate: &Option<Sp<Vec<f32>>>,
        rotate: &Option<Sp<Vec<f32>>>,
        scale: &Option<Sp<toml::Value>>,
    ) -> Result<(Vec3, Quat, Vec3)> {
        let ctx = self.ctx;
        let t = translate
            .as_ref()
            .map_or(Ok(Vec3::ZERO), |v| ctx.vec3(v, "translate"))?;
        let r = rotate.as_ref().map_or(Ok(Vec3::ZERO), |v| ctx.vec3(v, "rotate_deg"))?;
        let s = match scale {
            None => Vec3::ONE,
            Some(v) => {
                let bad = || {
                    ctx.err(
                        v.span(),
                        "key `scale`: expected a non-zero finite number or an array of three",
                    )
                };
                let num = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
                let s = match v.get_ref() {
                    toml::Value::Array(a) if a.len() == 3 => {
                        let c: Option<Vec<f64>> = a.iter().map(num).collect();
                        let c = c.ok_or_else(bad)?;
                        Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32)
                    }
                    x => Vec3::splat(num(x).ok_or_else(bad)? as f32),
                };
                if !s.is_finite() || s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
                    return Err(bad());
                }
                s
            }
        };
        Ok((t, rotation_from_euler_deg(r), s))
    }
}
