//! `[[light]]`: point, spot, sun, environment and area lights in photometric units (candela,
//! lux, nits), each checked for the keys of its type; an area light is also an instance.

use super::Builder;
use crate::error::{Error, Result};
use crate::light::Light;
use crate::math::Vec3;
use crate::scene::desc::{LightDesc, Sp};
use crate::scene::mesh::TriMesh;
use crate::scene::validate::Ctx;
use crate::scene::{Instance, SurfaceMaterial, limits};

/// One `[[light]]` being read, with the located checks its keys share.
struct LightRef<'a, 'd> {
    ctx: &'a Ctx<'a>,
    d: &'d LightDesc,
    kind: &'d str,
    /// `[[light]] "NAME"`.
    label: String,
    /// The unit-luminance colour.
    color: Vec3,
}

impl LightRef<'_, '_> {
    /// "type needs key" at the `type` value.
    fn missing(&self, key: &str, what: &str) -> Error {
        self.ctx.err(
            self.d.kind.span(),
            format!("{}: type \"{}\" needs key `{key}` ({what})", self.label, self.kind),
        )
    }

    /// A required vector of three numbers.
    fn v3(&self, v: &Option<Sp<Vec<f32>>>, key: &str, what: &str) -> Result<Vec3> {
        v.as_ref()
            .ok_or_else(|| self.missing(key, what))
            .and_then(|v| self.ctx.vec3(v, key))
    }

    /// The photometric quantity times the unit-luminance colour; it must stay finite.
    fn amount(&self, v: &Option<Sp<f32>>, key: &str, what: &str) -> Result<Vec3> {
        let v = v.as_ref().ok_or_else(|| self.missing(key, what))?;
        self.ctx.scaled_color(self.color, v, key)
    }
}

impl Builder<'_> {
    /// Adds one `[[light]]` (index `i` in the file).
    pub fn light(&mut self, i: usize, l: &Sp<LightDesc>) -> Result<()> {
        let ctx = self.ctx;
        let d = l.get_ref();
        let kind = ctx.choice(&d.kind, "type", &["point", "spot", "sun", "area", "environment"])?;
        let name = d
            .name
            .as_ref()
            .map_or_else(|| format!("light_{}", i + 1), |n| n.get_ref().clone());
        let label = format!("[[light]] \"{name}\"");
        only_light_keys(ctx, d, kind, &label)?;
        let color = ctx.light_color(d.color.as_ref(), "color")?;
        let l = LightRef {
            ctx,
            d,
            kind,
            label,
            color,
        };
        match kind {
            "point" => {
                let position = l.v3(&d.position, "position", "metres")?;
                let intensity = l.amount(&d.intensity_cd, "intensity_cd", "candela")?;
                self.lights.push(Light::Point { position, intensity });
            }
            "spot" => self.lights.push(spot(&l)?),
            "sun" => {
                let dir_v = d
                    .direction
                    .as_ref()
                    .ok_or_else(|| l.missing("direction", "the direction sunlight travels"))?;
                let Some(direction) = ctx.vec3(dir_v, "direction")?.try_normalize() else {
                    return Err(ctx.err(dir_v.span(), "key `direction`: expected a non-zero vector"));
                };
                let irradiance = l.amount(&d.illuminance_lux, "illuminance_lux", "lux")?;
                self.lights.push(Light::Sun { direction, irradiance });
            }
            "environment" => {
                let radiance = l.amount(&d.luminance_nits, "luminance_nits", "cd/m^2")?;
                if self.lights.iter().any(|l| matches!(l, Light::Environment { .. })) {
                    return Err(ctx.err(
                        d.kind.span(),
                        format!("{}: only one environment light is allowed", l.label),
                    ));
                }
                self.lights.push(Light::Environment { radiance });
            }
            _ => self.area_light(&l, name)?,
        }
        Ok(())
    }

    /// An area light: a rectangle in its local XY plane emitting along +z, added as an
    /// instance of class `light` with a black material.
    fn area_light(&mut self, l: &LightRef, name: String) -> Result<()> {
        let (ctx, d) = (l.ctx, l.d);
        let size_v = d.size.as_ref().ok_or_else(|| l.missing("size", "[w, h] in metres"))?;
        let size = ctx.size2(size_v, "size")?;
        let radiance = l.amount(&d.luminance_nits, "luminance_nits", "cd/m^2")?;
        let transform = self.transform(&d.translate, &d.rotate_deg, &None)?;
        let two_sided = d.two_sided.as_ref().is_some_and(|t| *t.get_ref());
        let material = self.add_material(SurfaceMaterial::black());
        let instance = self.instances.len() as u32;
        let first = self.geometry.triangles.len() as u32;
        let mesh = TriMesh::quad(size).transformed(&transform);
        limits::check_light(ctx, size_v.span(), &l.label, &mesh, self.geometry.triangles.len())?;
        self.push_mesh(&mesh, material, instance, radiance, two_sided);
        let class_id = self.class_id("light");
        let last = self.geometry.triangles.len() as u32;
        self.instances.push(Instance {
            name,
            class: "light".into(),
            instance_id: instance + 1,
            class_id,
            triangles: first..last,
            motion: None,
            keypoints: Vec::new(),
        });
        Ok(())
    }
}

/// Only the keys of the light's type among the type-specific keys.
fn only_light_keys(ctx: &Ctx, d: &LightDesc, kind: &str, label: &str) -> Result<()> {
    let specific: &[&str] = match kind {
        "point" => &["position", "intensity_cd"],
        "spot" => &[
            "position",
            "look_at",
            "intensity_cd",
            "inner_angle_deg",
            "outer_angle_deg",
        ],
        "sun" => &["direction", "illuminance_lux"],
        "area" => &["size", "translate", "rotate_deg", "luminance_nits", "two_sided"],
        _ => &["luminance_nits"],
    };
    let present = [
        ("position", d.position.as_ref().map(|v| v.span())),
        ("look_at", d.look_at.as_ref().map(|v| v.span())),
        ("intensity_cd", d.intensity_cd.as_ref().map(|v| v.span())),
        ("inner_angle_deg", d.inner_angle_deg.as_ref().map(|v| v.span())),
        ("outer_angle_deg", d.outer_angle_deg.as_ref().map(|v| v.span())),
        ("direction", d.direction.as_ref().map(|v| v.span())),
        ("illuminance_lux", d.illuminance_lux.as_ref().map(|v| v.span())),
        ("luminance_nits", d.luminance_nits.as_ref().map(|v| v.span())),
        ("size", d.size.as_ref().map(|v| v.span())),
        ("translate", d.translate.as_ref().map(|v| v.span())),
        ("rotate_deg", d.rotate_deg.as_ref().map(|v| v.span())),
        ("two_sided", d.two_sided.as_ref().map(|v| v.span())),
    ];
    ctx.only_keys(label, kind, &present, specific)
}

/// A spot light: aimed at `look_at`, full intensity inside `inner_angle_deg` (default 3/4 of
/// the outer angle), none outside `outer_angle_deg`.
fn spot(l: &LightRef) -> Result<Light> {
    let (ctx, d) = (l.ctx, l.d);
    let position = l.v3(&d.position, "position", "metres")?;
    let target = l.v3(&d.look_at, "look_at", "the point the spot is aimed at, metres")?;
    let Some(axis) = (target - position).try_normalize() else {
        return Err(ctx.err(
            d.look_at.as_ref().expect("checked").span(),
            "key `look_at`: must differ from `position`",
        ));
    };
    let intensity = l.amount(&d.intensity_cd, "intensity_cd", "candela on the axis")?;
    let outer_v = d
        .outer_angle_deg
        .as_ref()
        .ok_or_else(|| l.missing("outer_angle_deg", "degrees from the axis"))?;
    let outer = ctx.in_range(outer_v, "outer_angle_deg", 0.01, 90.0)?;
    let inner = match &d.inner_angle_deg {
        Some(v) => ctx.in_range(v, "inner_angle_deg", 0.0, outer)?,
        None => 0.75 * outer,
    };
    Ok(Light::Spot {
        position,
        axis,
        intensity,
        cos_inner: inner.to_radians().cos(),
        cos_outer: outer.to_radians().cos(),
    })
}
