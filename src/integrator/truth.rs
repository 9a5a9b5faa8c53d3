//! The ground-truth pass: deterministic first hits of the chief rays through pixel centres
//! at the frame time `t_k`, separate from the (filtered, noisy) colour render, as DESIGN.md
//! requires. Labels never come from the colour render, so a pixel filter cannot blend them
//! (Mitsuba issue 1059).
//!
//! Per pixel: `depth_z` and `range` (metres, `+inf` for the background), the world position,
//! world and camera-frame normals (the shading normal, on the side its triangle's winding
//! calls front), albedo (the BSDF's reflectance at the hit's uv), instance, class and
//! material ids (0 = nothing), and `coverage`: the fraction of a stratified
//! `coverage_grid x coverage_grid` sub-pixel pattern that sees the pixel's own instance.
//! Each pixel also keeps what it sees as an [`Anchor`]: the hit point in its instance's own
//! space (object space for a moving instance), or the direction of the background. From the
//! anchors, [`Truth::motion_to`] gives the motion field to any other time: the surface point
//! carried by its instance's motion, projected by the camera at that time, minus the pixel
//! (defined for occluded points too; the background at infinity moves with the camera's
//! rotation only), plus an occlusion / out-of-view mask from a ray test at that time.
//!
//! The chief ray is the thin lens's too, so the truth is the pinhole (all-in-focus) view.
//! A rolling shutter's rows are all labelled at `t_k`, unless the camera asks for truth per
//! row ([`Camera::truth_per_row`], scene key `truth_time = "row"`): then row `y` is traced at
//! its own exposure time `t_k + (y - (H-1)/2) row_readout_s`, as the colour render exposes it,
//! and a motion field to frame time `t_b` takes each point to where the rolling image of
//! `t_b` shows it: the row `y'` it lands on at `t_b + (y' - (H-1)/2) row_readout_s`, found by
//! fixed-point iteration (a contraction while the image moves less than a row per readout).

use crate::camera::Camera;
use crate::integrator::surface::SurfaceInteraction;
use crate::integrator::world::World;
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;
use rayon::prelude::*;

/// Occlusion mask bit: the point is hidden by other geometry at the target time.
pub const OCCLUDED: u32 = 1;
/// Occlusion mask bit: the point projects outside the image (or behind the camera).
pub const OUT_OF_VIEW: u32 = 2;

/// Settings of the truth pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthOptions {
    /// Sub-pixel samples per side for `coverage` (4: a 4 x 4 stratified pattern, coverage in
    /// steps of 1/16).
    pub coverage_grid: u32,
}

impl Default for TruthOptions {
    fn default() -> Self {
        Self { coverage_grid: 4 }
    }
}

/// What a pixel centre sees, in a form that can be carried to other times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Anchor {
    /// Nothing: the background, in this world direction (unit).
    Background {
        /// World direction of the chief ray.
        dir: Vec3,
    },
    /// A surface point of `scene.instances[instance]`, in the space its triangles are
    /// stored in (world for a static instance, object space for a moving one).
    Surface {
        /// Index into `scene.instances`.
        instance: u32,
        /// The point, metres.
        local: Vec3,
    },
}

/// Everything the chief ray of one pixel position sees at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelTruth {
    /// What is seen.
    pub anchor: Anchor,
    /// World position of the hit, metres (`+inf` for the background).
    pub position: Vec3,
    /// Planar depth along the optical axis, metres (`+inf` for the background).
    pub depth_z: f32,
    /// Distance from the centre of projection along the ray, metres (`+inf` for the background).
    pub range: f32,
    /// Unit world-space shading normal (zero for the background).
    pub normal: Vec3,
    /// Reflectance of the BSDF at the hit (zero for the background).
    pub albedo: Vec3,
    /// Instance id (0 = background).
    pub instance_id: u32,
    /// Class id (0 = background).
    pub class_id: u32,
    /// Material id: 1 + index into `scene.materials` (0 = background).
    pub material_id: u32,
}

/// The ground truth of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Truth {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The frame time it shows, seconds (`t_k`; with truth per row, row `y` shows
    /// `t_k + camera.row_time_offset_s(y)`).
    pub time_s: f64,
    /// What each pixel sees (row-major).
    pub pixels: Vec<PixelTruth>,
    /// Unit camera-frame normals (OpenCV axes; zero for the background).
    pub normal_camera: Vec<Vec3>,
    /// Fraction of the pixel's sub-samples that see the pixel's instance (or the background).
    pub coverage: Vec<f32>,
    /// Per instance (indexed like `scene.instances`): pixels whose chief ray meets the
    /// instance anywhere along its length, visible or not (the amodal mask's area).
    pub amodal_px: Vec<u64>,
}

/// The motion field from a frame's time to another time.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionField {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Horizontal displacement, pixels (NaN where the point is behind the camera then).
    pub du: Vec<f32>,
    /// Vertical displacement, pixels (NaN where the point is behind the camera then).
    pub dv: Vec<f32>,
    /// World displacement of the surface point, metres (zero for the background).
    pub scene_flow: Vec<Vec3>,
    /// [`OCCLUDED`] / [`OUT_OF_VIEW`] bits; 0 where the point is visible at the target time.
    pub occlusion: Vec<u32>,
}

impl MotionField {
    /// Pixels whose displacement is known and visible at the target time.
    pub fn visible(&self, i: usize) -> bool {
        self.occlusion[i] == 0
    }
}

/// The truth of the chief ray through continuous pixel position `pixel` of `camera` at
/// `time_s`.
#[inline(always)]
pub fn trace_pixel(scene: &Scene, world: &World, camera: &Camera, pixel: Vec2, time_s: f64) -> PixelTruth {
    let (origin, rotation) = camera.pose_at(time_s);
    let dir = (rotation * camera.camera_direction(pixel)).normalize();
    let Some(wh) = world.intersect(origin, dir, f32::INFINITY, time_s) else {
        return PixelTruth {
            anchor: Anchor::Background { dir },
            position: Vec3::INFINITY,
            depth_z: f32::INFINITY,
            range: f32::INFINITY,
            normal: Vec3::ZERO,
            albedo: Vec3::ZERO,
            instance_id: 0,
            class_id: 0,
            material_id: 0,
        };
    };
    let object = SurfaceInteraction::new(scene, &wh.hit);
    let local = object.p;
    let si = match &wh.transform {
        Some(t) => SurfaceInteraction::new_transformed(scene, &wh.hit, t),
        None => object,
    };
    let tri = &scene.geometry.triangles[wh.hit.triangle as usize];
    let inst = &scene.instances[tri.instance as usize];
    let material = &scene.materials[tri.material as usize];
    // Depth from the hit point itself, in f64, so that depth and position agree exactly.
    let rel = si.p.as_dvec3() - origin.as_dvec3();
    let depth_z = (rotation.z_axis.as_dvec3().dot(rel)) as f32;
    PixelTruth {
        anchor: Anchor::Surface {
            instance: tri.instance,
            local,
        },
        position: si.p,
        depth_z,
        range: rel.length() as f32,
        normal: si.ns,
        albedo: material.bsdf(si.uv).albedo(),
        instance_id: inst.instance_id,
        class_id: inst.class_id,
        material_id: tri.material + 1,
    }
}

/// Instance id seen by the chief ray through `pixel` (0 for the background).
#[inline(always)]
fn instance_at(scene: &Scene, world: &World, camera: &Camera, pixel: Vec2, time_s: f64) -> u32 {
    let (origin, rotation) = camera.pose_at(time_s);
    let dir = (rotation * camera.camera_direction(pixel)).normalize();
    world.intersect(origin, dir, f32::INFINITY, time_s).map_or(0, |wh| {
        scene.instances[scene.geometry.triangles[wh.hit.triangle as usize].instance as usize].instance_id
    })
}

/// A row of the truth pass: pixel truths, coverages and the instances met along each chief ray.
type Row = (Vec<PixelTruth>, Vec<f32>, Vec<u32>);

/// Row `y` of the truth pass: on x86-64 CPUs with AVX2, FMA, BMI and LZCNT, a copy compiled
/// for them (the BVH traversal inlines into it), as the path tracer's tile loop does; the
/// results are the same to the last bit.
fn truth_row(scene: &Scene, world: &World, camera: &Camera, y: u32, time_s: f64, grid: u32) -> Row {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::math::has_x86_64_v3() {
            // SAFETY: the CPU has every feature the copy is compiled for.
            return unsafe { truth_row_x86_64_v3(scene, world, camera, y, time_s, grid) };
        }
    }
    truth_row_portable(scene, world, camera, y, time_s, grid)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn truth_row_x86_64_v3(scene: &Scene, world: &World, camera: &Camera, y: u32, time_s: f64, grid: u32) -> Row {
    truth_row_portable(scene, world, camera, y, time_s, grid)
}

#[inline(always)]
fn truth_row_portable(scene: &Scene, world: &World, camera: &Camera, y: u32, time_s: f64, grid: u32) -> Row {
    let w = camera.width;
    let mut px = Vec::with_capacity(w as usize);
    let mut cov = Vec::with_capacity(w as usize);
    let mut seen: Vec<u32> = Vec::new();
    let (origin, rotation) = camera.pose_at(time_s);
    for x in 0..w {
        let centre = Vec2::new(x as f32, y as f32);
        let t = trace_pixel(scene, world, camera, centre, time_s);
        let mut same = 0;
        for j in 0..grid {
            for i in 0..grid {
                let off = Vec2::new(
                    (i as f32 + 0.5) / grid as f32 - 0.5,
                    (j as f32 + 0.5) / grid as f32 - 0.5,
                );
                if instance_at(scene, world, camera, centre + off, time_s) == t.instance_id {
                    same += 1;
                }
            }
        }
        cov.push(same as f32 / (grid * grid) as f32);
        // Amodal: every instance the chief ray passes through, each counted once.
        let dir = (rotation * camera.camera_direction(centre)).normalize();
        let mut here: Vec<u32> = Vec::new();
        world.for_each_hit(origin, dir, f32::INFINITY, time_s, |tri| {
            let inst = scene.geometry.triangles[tri as usize].instance;
            if !here.contains(&inst) {
                here.push(inst);
            }
        });
        seen.extend_from_slice(&here);
        px.push(t);
    }
    (px, cov, seen)
}

impl Truth {
    /// The ground truth of `camera`'s image at `time_s` (rayon's current pool; the result
    /// does not depend on the thread count).
    pub fn render(scene: &Scene, world: &World, camera: &Camera, time_s: f64, options: &TruthOptions) -> Truth {
        let (w, h) = (camera.width, camera.height);
        let grid = options.coverage_grid.max(1);
        let n_inst = scene.instances.len();
        let row_time = |y: u32| time_s + camera.row_time_offset_s(y as f64);
        let rows: Vec<Row> = (0..h)
            .into_par_iter()
            .map(|y| truth_row(scene, world, camera, y, row_time(y), grid))
            .collect();
        let mut pixels = Vec::with_capacity((w * h) as usize);
        let mut coverage = Vec::with_capacity((w * h) as usize);
        let mut amodal_px = vec![0u64; n_inst];
        for (px, cov, seen) in rows {
            pixels.extend(px);
            coverage.extend(cov);
            for i in seen {
                amodal_px[i as usize] += 1;
            }
        }
        // World -> camera rotation of each row at the time it shows (one time for all rows
        // unless the truth is per row).
        let to_camera: Vec<_> = (0..h).map(|y| camera.pose_at(row_time(y)).1.transpose()).collect();
        let normal_camera = pixels
            .iter()
            .enumerate()
            .map(|(i, p)| to_camera[i / w as usize] * p.normal)
            .collect();
        Truth {
            width: w,
            height: h,
            time_s,
            pixels,
            normal_camera,
            coverage,
            amodal_px,
        }
    }

    /// Depth along the optical axis per pixel, metres (`+inf` for the background).
    pub fn depth_z(&self) -> Vec<f32> {
        self.pixels.iter().map(|p| p.depth_z).collect()
    }

    /// Range along the ray per pixel, metres.
    pub fn range(&self) -> Vec<f32> {
        self.pixels.iter().map(|p| p.range).collect()
    }

    /// Instance id per pixel.
    pub fn instance_id(&self) -> Vec<u32> {
        self.pixels.iter().map(|p| p.instance_id).collect()
    }

    /// The motion field from this frame's time to `time_to_s`, with the occlusion mask from a
    /// ray test at `time_to_s` (`world` must be the scene's; `camera` the one this truth was
    /// rendered with).
    pub fn motion_to(&self, scene: &Scene, world: &World, camera: &Camera, time_to_s: f64) -> MotionField {
        let w = self.width as usize;
        let rows: Vec<Vec<(Vec2, Vec3, u32)>> = self
            .pixels
            .par_chunks(w)
            .enumerate()
            .map(|(y, row)| {
                row.iter()
                    .enumerate()
                    .map(|(x, p)| {
                        let pixel = Vec2::new(x as f32, y as f32);
                        if camera.truth_per_row {
                            pixel_motion_rolling(scene, world, camera, p, pixel, time_to_s)
                        } else {
                            pixel_motion(scene, world, camera, p, pixel, time_to_s)
                        }
                    })
                    .collect()
            })
            .collect();
        let n = self.pixels.len();
        let (mut du, mut dv, mut scene_flow, mut occlusion) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for (d, s, o) in rows.into_iter().flatten() {
            du.push(d.x);
            dv.push(d.y);
            scene_flow.push(s);
            occlusion.push(o);
        }
        MotionField {
            width: self.width,
            height: self.height,
            du,
            dv,
            scene_flow,
            occlusion,
        }
    }
}

/// [`pixel_motion`] into the rolling-shutter image of frame time `frame_time_s`: the point is
/// carried to the time at which the row it lands on is exposed, `frame_time_s +
/// camera.row_time_offset_s(row)`, by fixed-point iteration from the pixel's own row
/// ([`Camera::at_own_row_time`]).
pub fn pixel_motion_rolling(
    scene: &Scene,
    world: &World,
    camera: &Camera,
    seen: &PixelTruth,
    pixel: Vec2,
    frame_time_s: f64,
) -> (Vec2, Vec3, u32) {
    camera.at_own_row_time(frame_time_s, pixel.y as f64, |t| {
        let out = pixel_motion(scene, world, camera, seen, pixel, t);
        (out, Some(pixel.y as f64 + out.0.y as f64))
    })
}

/// Where the point an anchor names is at `time_s`: a world point, or a direction.
pub fn anchor_position(scene: &Scene, anchor: &Anchor, time_s: f64) -> Result<Vec3, Vec3> {
    match *anchor {
        Anchor::Background { dir } => Err(dir),
        Anchor::Surface { instance, local } => Ok(match &scene.instances[instance as usize].motion {
            Some(m) => m.transform(time_s).point(local),
            None => local,
        }),
    }
}

/// Whether something lies between the camera's centre of projection at `time_s` and the
/// world point `p`: the point itself lies at distance `dist`, and anything nearer than
/// `dist (1 - 1e-4) - 1e-5` (a margin for the rounding of hit points) hides it. `None` when
/// `p` is the centre itself.
pub fn occluded_from_camera(world: &World, camera: &Camera, p: Vec3, time_s: f64) -> Option<bool> {
    let (centre, _) = camera.pose_at(time_s);
    let to = p - centre;
    let dist = to.length();
    (dist > 0.0).then(|| world.occluded(centre, to / dist, dist * (1.0 - 1e-4) - 1e-5, time_s))
}

/// Displacement (pixels), scene flow (metres) and occlusion bits ([`OCCLUDED`],
/// [`OUT_OF_VIEW`]) of what `seen` (traced at `pixel`) shows, carried to `time_s`.
pub fn pixel_motion(
    scene: &Scene,
    world: &World,
    camera: &Camera,
    seen: &PixelTruth,
    pixel: Vec2,
    time_s: f64,
) -> (Vec2, Vec3, u32) {
    let (anchor, position) = (&seen.anchor, seen.position);
    let (centre, _) = camera.pose_at(time_s);
    let in_view = |q: Vec2| camera.in_image(q);
    match anchor_position(scene, anchor, time_s) {
        Err(dir) => {
            let Some(q) = camera.project_direction_at(dir, time_s) else {
                return (Vec2::NAN, Vec3::ZERO, OUT_OF_VIEW);
            };
            let mut bits = if in_view(q) { 0 } else { OUT_OF_VIEW };
            if world.occluded(centre, dir, f32::INFINITY, time_s) {
                bits |= OCCLUDED;
            }
            (q - pixel, Vec3::ZERO, bits)
        }
        Ok(p) => {
            let flow3 = p - position;
            let Some(q) = camera.project_at(p, time_s) else {
                return (Vec2::NAN, flow3, OUT_OF_VIEW);
            };
            let mut bits = if in_view(q) { 0 } else { OUT_OF_VIEW };
            if occluded_from_camera(world, camera, p, time_s) == Some(true) {
                bits |= OCCLUDED;
            }
            (q - pixel, flow3, bits)
        }
    }
}
