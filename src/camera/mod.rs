//! The camera: where it is, how it maps pixels to rays, and the inverse (projection).
//!
//! Frames: the world is right-handed with +y up; the camera frame is OpenCV's (x right,
//! y down, z forward). Pixels: the centre of the top-left pixel is (0, 0), u = column,
//! v = row, `K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]` with a centred principal point at
//! `cx = (W - 1) / 2`. Extrinsics are OpenCV's world -> camera `R | t`.

pub mod diffraction;
pub mod distortion;
pub mod exposure;
pub mod fft;
pub mod imaging;
pub mod lens;
pub mod metadata;
pub mod metering;
pub mod optics;
pub mod program;
pub mod special;

use crate::math::{Mat3, Vec2, Vec3};
pub use lens::{ApertureShape, FovAxis, Pinhole, ThinLens};

/// The largest image camsim renders, in pixels (width x height): 64 Mpx keeps a render's
/// buffers within a few GiB.
pub const MAX_PIXELS: u64 = 1 << 26;

/// The shutter: when each row of the image is exposed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shutter {
    /// Every row over `[t_k - T/2, t_k + T/2]`.
    Global,
    /// Row `y` over `[t_k + (y - (H-1)/2) t_row - T/2, ... + T/2]`: rows are read out one
    /// after another, `row_readout_s` apart, centred on the frame time (the middle row is
    /// exposed like a global shutter's).
    Rolling {
        /// Time between consecutive rows' readouts, seconds.
        row_readout_s: f64,
    },
}

/// A camera with its pose, intrinsics and projection model.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal length and sensor geometry.
    pub lens: Pinhole,
    /// The thin lens, for depth of field; `None` is a pinhole (everything in focus). Its
    /// f-number is not here: it is the frame's exposure setting
    /// ([`exposure::ExposureSettings::f_number`]), passed to [`Camera::sample_ray`].
    pub thin_lens: Option<ThinLens>,
    /// Offset of the principal point from the image centre, pixels (+x right, +y down).
    pub principal_point_offset_px: Vec2,
    /// How the camera chooses its exposure.
    pub exposure: program::ExposureProgram,
    /// Lens distortion (identity: none).
    pub distortion: distortion::BrownConrady,
    /// Keyframed camera-to-world motion (translation = centre of projection, rotation of the
    /// OpenCV camera frame); `None` keeps `position` / `camera_to_world` at all times.
    pub motion: Option<crate::motion::Keyframes>,
    /// How the rows are exposed.
    pub shutter: Shutter,
    /// With a rolling shutter: the ground truth of row `y` is taken at that row's exposure
    /// time `t_k + (y - (H-1)/2) row_readout_s` (scene key `truth_time = "row"`), not at `t_k`
    /// for every row ([`Camera::row_time_offset_s`]).
    pub truth_per_row: bool,
    /// Whether the sensor-plane image is convolved with the Airy pattern of the aperture at
    /// each channel's wavelength (R 610, G 550, B 465 nm).
    pub diffraction: bool,
    /// Focal length in pixels along x and y, `f / pitch`.
    pub fx: f32,
    /// Focal length in pixels along y.
    pub fy: f32,
    /// Principal point column, pixels.
    pub cx: f32,
    /// Principal point row, pixels.
    pub cy: f32,
    /// Centre of projection in world coordinates, metres.
    pub position: Vec3,
    /// Camera-to-world rotation: its columns are the camera's x (right), y (down) and
    /// z (forward) axes in world coordinates.
    pub camera_to_world: Mat3,
}

impl Camera {
    /// A pinhole camera at `position` with the camera-to-world rotation `camera_to_world`
    /// (OpenCV axes), a centred principal point and square pixels.
    pub fn new(width: u32, height: u32, lens: Pinhole, position: Vec3, camera_to_world: Mat3) -> Self {
        let mut cam = Self {
            width,
            height,
            lens,
            thin_lens: None,
            principal_point_offset_px: Vec2::ZERO,
            exposure: program::ExposureProgram::default(),
            distortion: distortion::BrownConrady::default(),
            motion: None,
            shutter: Shutter::Global,
            truth_per_row: false,
            diffraction: false,
            fx: 0.0,
            fy: 0.0,
            cx: 0.0,
            cy: 0.0,
            position,
            camera_to_world,
        };
        cam.update_intrinsics();
        cam
    }

    /// The same camera with a thin lens (depth of field). Its sensor sits at the image
    /// distance of the focus plane, so `fx = s_i / pitch` (slightly above `f / pitch`).
    pub fn with_thin_lens(mut self, thin_lens: ThinLens) -> Self {
        self.thin_lens = Some(thin_lens);
        self.update_intrinsics();
        self
    }

    /// The same camera with its principal point moved by `offset_px` from the image centre.
    pub fn with_principal_point_offset(mut self, offset_px: Vec2) -> Self {
        self.principal_point_offset_px = offset_px;
        self.update_intrinsics();
        self
    }

    /// The same camera with Brown-Conrady distortion; `None` when the distortion folds over
    /// within the image (some pixels would have no ray).
    pub fn with_distortion(mut self, d: distortion::BrownConrady) -> Option<Self> {
        let lo = Vec2::new((-0.5 - self.cx) / self.fx, (-0.5 - self.cy) / self.fy);
        let hi = Vec2::new(
            (self.width as f32 - 0.5 - self.cx) / self.fx,
            (self.height as f32 - 0.5 - self.cy) / self.fy,
        );
        if !d.invertible_over(lo, hi) {
            return None;
        }
        self.distortion = d;
        Some(self)
    }

    /// Lens-to-sensor distance, millimetres: the focal length for a pinhole, the image
    /// distance of the focus plane for a thin lens.
    pub fn sensor_distance_mm(&self) -> f32 {
        match &self.thin_lens {
            Some(t) => t.image_distance_mm(self.lens.focal_length_mm),
            None => self.lens.focal_length_mm,
        }
    }

    fn update_intrinsics(&mut self) {
        let pitch_mm = self.lens.sensor_width_mm / self.width as f32;
        let f_px = self.sensor_distance_mm() / pitch_mm;
        self.fx = f_px;
        self.fy = f_px;
        self.cx = (self.width as f32 - 1.0) * 0.5 + self.principal_point_offset_px.x;
        self.cy = (self.height as f32 - 1.0) * 0.5 + self.principal_point_offset_px.y;
    }

    /// The same camera at another resolution: the sensor width and the horizontal field of
    /// view are kept, the pixel pitch and the sensor height follow (square pixels).
    pub fn with_resolution(&self, width: u32, height: u32) -> Self {
        let mut cam = self.clone();
        cam.lens.sensor_height_mm = cam.lens.sensor_width_mm * height as f32 / width as f32;
        let scale = width as f32 / self.width as f32;
        cam.width = width;
        cam.height = height;
        cam.principal_point_offset_px = self.principal_point_offset_px * scale;
        cam.update_intrinsics();
        cam
    }

    /// Camera-to-world rotation looking from `position` towards `target` with `up` as the
    /// world up hint; `None` when the view direction is zero or parallel to `up`. The same as
    /// [`crate::motion::look_at_rotation`], where it lives (keyframes re-aim with it).
    pub fn look_at_rotation(position: Vec3, target: Vec3, up: Vec3) -> Option<Mat3> {
        crate::motion::look_at_rotation(position, target, up)
    }

    /// The chief ray (through the centre of the lens) of continuous pixel position `pixel`
    /// (pixel centres at integers): `(origin, unit direction)` in world space.
    #[inline]
    pub fn generate_ray(&self, pixel: Vec2) -> (Vec3, Vec3) {
        (
            self.position,
            (self.camera_to_world * self.camera_direction(pixel)).normalize(),
        )
    }

    /// Camera-frame direction (not normalised, z = 1) of the chief ray of `pixel`: the
    /// normalised image coordinates, undistorted.
    #[inline]
    pub fn camera_direction(&self, pixel: Vec2) -> Vec3 {
        let (xd, yd) = ((pixel.x - self.cx) / self.fx, (pixel.y - self.cy) / self.fy);
        if self.distortion.is_identity() {
            return Vec3::new(xd, yd, 1.0);
        }
        // The loader checked invertibility over the image; outside it keep the distorted value.
        let (x, y) = self
            .distortion
            .undistort(xd as f64, yd as f64)
            .unwrap_or((xd as f64, yd as f64));
        Vec3::new(x as f32, y as f32, 1.0)
    }

    /// A ray from `pixel` through the lens point chosen by `u_lens` in [0, 1)^2 (uniform over
    /// the aperture's area) at f-number `f_number`: for a thin lens it starts on the aperture
    /// (circumradius `f / (2 N)`, [`lens::aperture_radius_m`]) and passes through the point of
    /// the focus plane the chief ray meets; for a pinhole it is the chief ray (`f_number` is
    /// ignored). `f_number` is the frame's [`exposure::ExposureSettings::f_number`], the one
    /// home of the f-number: the camera holds none.
    #[inline]
    pub fn sample_ray(&self, pixel: Vec2, u_lens: Vec2, f_number: f64) -> (Vec3, Vec3) {
        self.sample_ray_from(self.position, self.camera_to_world, pixel, u_lens, f_number)
    }

    /// [`Camera::sample_ray`] with the camera where its motion puts it at `time_s`.
    #[inline]
    pub fn sample_ray_at(&self, pixel: Vec2, u_lens: Vec2, time_s: f64, f_number: f64) -> (Vec3, Vec3) {
        let (position, rotation) = self.pose_at(time_s);
        self.sample_ray_from(position, rotation, pixel, u_lens, f_number)
    }

    /// Centre of projection and camera-to-world rotation at `time_s`.
    #[inline]
    pub fn pose_at(&self, time_s: f64) -> (Vec3, Mat3) {
        match &self.motion {
            None => (self.position, self.camera_to_world),
            Some(k) => {
                let (t, r, _) = k.pose(time_s);
                (t, Mat3::from_quat(r))
            }
        }
    }

    /// The offset of the ground truth's time for `row` from the frame time, seconds: the row's
    /// exposure offset `(row - (H-1)/2) row_readout_s` with a rolling shutter and
    /// `truth_per_row`, else 0 (every row labelled at `t_k`).
    #[inline]
    pub fn row_time_offset_s(&self, row: f64) -> f64 {
        match self.shutter {
            Shutter::Rolling { row_readout_s } if self.truth_per_row => {
                (row - (self.height as f64 - 1.0) * 0.5) * row_readout_s
            }
            _ => 0.0,
        }
    }

    /// What `at` gives at the time of the row it lands on, for the truth of frame time
    /// `frame_time_s`: `at(t)` returns its value and the row (pixels) it lands on at `t`, or
    /// `None` when it lands on none. Starting from `first_row`, `t = frame_time_s +
    /// row_time_offset_s(row)` is refined by fixed-point iteration (a contraction while the
    /// image moves less than a row per row readout) until the row moves by less than 1e-6 px,
    /// at most 16 steps after the first call. Without truth per row, `at` is called once, at
    /// `frame_time_s`.
    pub fn at_own_row_time<T>(
        &self,
        frame_time_s: f64,
        first_row: f64,
        mut at: impl FnMut(f64) -> (T, Option<f64>),
    ) -> T {
        let mut row = first_row;
        let mut steps = 0;
        loop {
            let (value, landed) = at(frame_time_s + self.row_time_offset_s(row));
            match landed {
                Some(next) if self.truth_per_row && steps < 16 && next.is_finite() && (next - row).abs() >= 1e-6 => {
                    row = next;
                    steps += 1;
                }
                _ => return value,
            }
        }
    }

    /// The time of a sample of `row` in frame time `frame_time_s` with exposure `shutter_s`,
    /// `u` in [0, 1) placing it uniformly within the row's exposure interval.
    #[inline]
    pub fn sample_time(&self, frame_time_s: f64, shutter_s: f64, row: f32, u: f32) -> f64 {
        let row_offset = match self.shutter {
            Shutter::Global => 0.0,
            Shutter::Rolling { row_readout_s } => (row as f64 - (self.height as f64 - 1.0) * 0.5) * row_readout_s,
        };
        frame_time_s + row_offset + (u as f64 - 0.5) * shutter_s
    }

    /// The ray of `pixel` from the lens point `u_lens` of an aperture of f-number `f_number`,
    /// the camera at `position` with rotation `rotation`.
    #[inline(always)]
    fn sample_ray_from(
        &self,
        position: Vec3,
        rotation: Mat3,
        pixel: Vec2,
        u_lens: Vec2,
        f_number: f64,
    ) -> (Vec3, Vec3) {
        let Some(tl) = &self.thin_lens else {
            return (position, (rotation * self.camera_direction(pixel)).normalize());
        };
        let d = self.camera_direction(pixel);
        let focus = d * tl.focus_distance_m;
        let lens = tl.aperture.sample_unit(u_lens) * lens::aperture_radius_m(self.lens.focal_length_mm, f_number);
        let origin = Vec3::new(lens.x, lens.y, 0.0);
        let dir = (focus - origin).normalize();
        (position + rotation * origin, rotation * dir)
    }

    /// Cosine of the angle between the chief ray of `pixel` and the optical axis (for the
    /// cos^4 law of natural vignetting).
    #[inline]
    pub fn cos_off_axis(&self, pixel: Vec2) -> f32 {
        let d = self.camera_direction(pixel);
        1.0 / d.length()
    }

    /// Projects a world point to continuous pixel coordinates; `None` behind the camera.
    pub fn project(&self, p_world: Vec3) -> Option<Vec2> {
        self.project_at(p_world, f64::NAN)
    }

    /// Projects a world point with the camera where its motion puts it at `time_s` (a NaN
    /// time, or no motion: the camera's static pose); `None` behind the camera. The
    /// arithmetic is in f64, so a round trip through [`Camera::generate_ray`] is exact to
    /// about 1e-4 px.
    pub fn project_at(&self, p_world: Vec3, time_s: f64) -> Option<Vec2> {
        let (c, r) = self.pose_at_f64(time_s);
        let p = r.transpose() * (p_world.as_dvec3() - c);
        self.project_camera(p)
    }

    /// Projects a direction (a point at infinity) with the camera's rotation at `time_s`;
    /// `None` when it points behind the camera.
    pub fn project_direction_at(&self, dir_world: Vec3, time_s: f64) -> Option<Vec2> {
        let (_, r) = self.pose_at_f64(time_s);
        self.project_camera(r.transpose() * dir_world.as_dvec3())
    }

    /// Pixel coordinates of a camera-frame point (OpenCV axes), through the distortion.
    fn project_camera(&self, p: glam::DVec3) -> Option<Vec2> {
        if p.z <= 0.0 {
            return None;
        }
        let (x, y) = (p.x / p.z, p.y / p.z);
        let (xd, yd) = self.distortion.distort(x, y);
        Some(Vec2::new(
            (self.fx as f64 * xd + self.cx as f64) as f32,
            (self.fy as f64 * yd + self.cy as f64) as f32,
        ))
    }

    /// [`Camera::pose_at`] in f64 (a NaN time gives the static pose).
    fn pose_at_f64(&self, time_s: f64) -> (glam::DVec3, glam::DMat3) {
        let (c, r) = if time_s.is_nan() {
            (self.position, self.camera_to_world)
        } else {
            self.pose_at(time_s)
        };
        (c.as_dvec3(), r.as_dmat3())
    }

    /// OpenCV extrinsics at `time_s`: world -> camera `R` and `t` (`x_cam = R x_world + t`).
    pub fn extrinsics_at(&self, time_s: f64) -> (Mat3, Vec3) {
        let (c, r) = self.pose_at(time_s);
        let r = r.transpose();
        (r, -(r * c))
    }

    /// OpenCV extrinsics: world -> camera rotation `R` and translation `t`
    /// (`x_cam = R x_world + t`).
    pub fn extrinsics(&self) -> (Mat3, Vec3) {
        let r = self.camera_to_world.transpose();
        (r, -(r * self.position))
    }

    /// The intrinsic matrix `K`, row-major.
    pub fn intrinsics(&self) -> [[f32; 3]; 3] {
        [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]]
    }

    /// True when continuous pixel position `q` lies on the image, `[-0.5, W - 0.5] x
    /// [-0.5, H - 0.5]` (pixel centres at integers, so this is the outer edge of the pixels).
    #[inline]
    pub fn in_image(&self, q: Vec2) -> bool {
        let (w, h) = (self.width as f32, self.height as f32);
        q.x >= -0.5 && q.y >= -0.5 && q.x <= w - 0.5 && q.y <= h - 0.5
    }

    /// Pixel pitch, micrometres.
    pub fn pixel_pitch_um(&self) -> f32 {
        self.lens.pixel_pitch_um(self.width)
    }

    /// The full field of view the image covers along `axis`, degrees, from `K` (the lens
    /// distortion aside): the angle between the chief rays through the outer edges of the
    /// image, pixel edges `-0.5` and `W - 0.5` (`x`), `-0.5` and `H - 0.5` (`y`), or the
    /// top-left and bottom-right corners (`diagonal`). With a centred principal point this is
    /// `2 atan(W / (2 fx))`; for a thin lens `fx = s_i / pitch` includes the image distance
    /// `s_i = f S / (S - f)`, so it is narrower than `2 atan(sensor_width / (2 f))`.
    pub fn fov_deg(&self, axis: FovAxis) -> f64 {
        let (fx, fy) = (self.fx as f64, self.fy as f64);
        let (cx, cy) = (self.cx as f64, self.cy as f64);
        let (w, h) = (self.width as f64, self.height as f64);
        let ray = |u: f64, v: f64| glam::DVec3::new((u - cx) / fx, (v - cy) / fy, 1.0);
        let (a, b) = match axis {
            FovAxis::X => (ray(-0.5, cy), ray(w - 0.5, cy)),
            FovAxis::Y => (ray(cx, -0.5), ray(cx, h - 0.5)),
            FovAxis::Diagonal => (ray(-0.5, -0.5), ray(w - 0.5, h - 0.5)),
        };
        a.angle_between(b).to_degrees()
    }
}

#[cfg(test)]
#[path = "camera_tests.rs"]
mod tests;
