//! Limits on what a scene may ask for, so that bad sizes get a located error (exit 2) instead
//! of a render that runs out of memory or precision: tessellation, triangle count, and the
//! range of object sizes and positions (docs/scene-format.md, "Sizes and limits").

use crate::error::Result;
use crate::math::Vec3;
use crate::motion::Keyframes;
use crate::scene::desc::ObjectDesc;
use crate::scene::mesh::TriMesh;
use crate::scene::validate::Ctx;
use std::ops::Range;

/// Largest `segments * rings` of a sphere (2^20, about 2 million triangles): each of the two
/// may be up to 4096, but not both (4096 x 4096 is 33 million triangles, several GB).
pub const MAX_SPHERE_TESSELLATION: u64 = 1 << 20;
/// Most triangles a scene may have, all objects and area lights together (2^23 = 8,388,608;
/// about 1.5 GB of geometry and BVH while rendering).
pub const MAX_SCENE_TRIANGLES: usize = 1 << 23;
/// Largest coordinate magnitude, metres, of any vertex of a placed object (at every key of a
/// moving one): f32 positions there are 6 cm apart, coarser than any camera scene needs.
pub const MAX_COORDINATE_M: f32 = 1.0e6;
/// Smallest size, metres, of an object: the diagonal of its bounding box (at every key of a
/// moving one). Ray-triangle tests in f32 lose smaller triangles (their areas underflow), and
/// the ray tracer ignores surfaces nearer than 0.1 mm to a ray's origin (see `accel`).
pub const MIN_OBJECT_SIZE_M: f32 = 1.0e-6;

/// Checks a sphere's `segments * rings` against [`MAX_SPHERE_TESSELLATION`]; the error points
/// at `rings`, else `segments`, else `type`.
pub fn check_sphere(ctx: &Ctx, d: &ObjectDesc, segments: u32, rings: u32) -> Result<()> {
    let product = segments as u64 * rings as u64;
    if product <= MAX_SPHERE_TESSELLATION {
        return Ok(());
    }
    let (key, span) = match (&d.rings, &d.segments) {
        (Some(v), _) => ("rings", v.span()),
        (None, Some(v)) => ("segments", v.span()),
        (None, None) => ("type", d.kind.span()),
    };
    Err(ctx.err(
        span,
        format!(
            "key `{key}`: segments x rings = {segments} x {rings} = {product} is over the limit of {MAX_SPHERE_TESSELLATION} (a sphere has 2 x segments x (rings - 1) triangles); lower `segments` or `rings`"
        ),
    ))
}

/// Checks an area light's placed quad `mesh` like an object (see [`check_object`]); errors
/// point at `span` (its `size`).
pub fn check_light(ctx: &Ctx, span: Range<usize>, label: &str, mesh: &TriMesh, scene_triangles: usize) -> Result<()> {
    if scene_triangles + mesh.indices.len() > MAX_SCENE_TRIANGLES {
        return Err(ctx.err(
            span,
            format!("{label}: the scene has more than {MAX_SCENE_TRIANGLES} triangles"),
        ));
    }
    let (lo, hi) = mesh.bounds();
    let (reach, diagonal) = (
        lo.abs().max(hi.abs()).max_element(),
        (hi - lo).as_dvec3().length() as f32,
    );
    let fits = reach <= MAX_COORDINATE_M && diagonal >= MIN_OBJECT_SIZE_M;
    if !fits {
        return Err(ctx.err(
            span,
            format!(
                "{label}: is {diagonal:e} m across and reaches {reach:e} m from the origin; area lights must be at least {MIN_OBJECT_SIZE_M:e} m across and lie within {MAX_COORDINATE_M:e} m of the origin (docs/scene-format.md, Sizes and limits)"
            ),
        ));
    }
    Ok(())
}

/// Checks a placed object (its meshes `placed`, in world space, or in object space with
/// `motion`) against [`MAX_COORDINATE_M`], [`MIN_OBJECT_SIZE_M`] and, with the
/// `scene_triangles` loaded before it, [`MAX_SCENE_TRIANGLES`]. Errors point at `scale`, else
/// the size key (`size`, `radius`, `path`), else `type`.
pub fn check_object(
    ctx: &Ctx,
    d: &ObjectDesc,
    label: &str,
    placed: &[(TriMesh, u32)],
    motion: Option<&Keyframes>,
    scene_triangles: usize,
) -> Result<()> {
    let span = d
        .scale
        .as_ref()
        .map(|v| v.span())
        .or(d.size.as_ref().map(|v| v.span()))
        .or(d.radius.as_ref().map(|v| v.span()))
        .or(d.path.as_ref().map(|v| v.span()))
        .unwrap_or(d.kind.span());
    let triangles: usize = placed.iter().map(|(m, _)| m.indices.len()).sum();
    let total = scene_triangles + triangles;
    if total > MAX_SCENE_TRIANGLES {
        return Err(ctx.err(
            d.path.as_ref().map_or(d.kind.span(), |p| p.span()),
            format!(
                "{label}: its {triangles} triangles bring the scene to {total}, over the limit of {MAX_SCENE_TRIANGLES} triangles"
            ),
        ));
    }
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (m, _) in placed {
        if m.indices.is_empty() {
            continue;
        }
        let (a, b) = m.bounds();
        lo = lo.min(a);
        hi = hi.max(b);
    }
    if lo.x > hi.x {
        return Ok(()); // no triangles: reported by the caller
    }
    // World-space extremes: at each key for a moving object, bounded by the keys' scales
    // and translations (rotation does not change the distance from the object's origin).
    let reach = lo.abs().max(hi.abs()).max_element();
    let diagonal = (hi - lo).as_dvec3().length() as f32;
    let (largest, smallest) = match motion {
        None => (reach, diagonal),
        Some(k) => k.keys().iter().fold((0.0f32, f32::INFINITY), |(l, s), key| {
            let sc = key.scale.abs();
            (
                l.max(key.translate.abs().max_element() + sc.max_element() * reach * 3f32.sqrt()),
                s.min(sc.min_element() * diagonal),
            )
        }),
    };
    let rule = format!(
        "objects must be at least {MIN_OBJECT_SIZE_M:e} m across and lie within {MAX_COORDINATE_M:e} m of the origin (docs/scene-format.md, Sizes and limits)"
    );
    // NaN (an overflowed size) fails both tests.
    if largest.is_nan() || largest > MAX_COORDINATE_M {
        return Err(ctx.err(span, format!("{label}: reaches {largest:e} m from the origin; {rule}")));
    }
    if smallest.is_nan() || smallest < MIN_OBJECT_SIZE_M {
        return Err(ctx.err(
            span,
            format!("{label}: is {smallest:e} m across (bounding-box diagonal); {rule}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::desc::SceneDesc;
    use std::path::Path;

    #[test]
    fn the_scene_triangle_limit_stops_the_object_that_crosses_it() {
        let src = "[[object]]\ntype = \"quad\"\nsize = [1.0, 1.0]\nmaterial = \"m\"\n";
        let desc: SceneDesc = toml::from_str(src).unwrap();
        let ctx = Ctx {
            file: Path::new("t.toml"),
            src,
            dir: ".".into(),
        };
        let d = desc.object[0].get_ref();
        let quad = vec![(TriMesh::quad(crate::math::Vec2::ONE), 0)];
        assert!(check_object(&ctx, d, "q", &quad, None, MAX_SCENE_TRIANGLES - 2).is_ok());
        let e = check_object(&ctx, d, "q", &quad, None, MAX_SCENE_TRIANGLES - 1).unwrap_err();
        assert!(e.to_string().contains("8388609"), "{e}");
        assert!(e.to_string().contains("t.toml:2:"), "{e}");
    }
}
