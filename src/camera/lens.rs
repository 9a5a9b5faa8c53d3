//! Lens and sensor geometry: focal length, sensor format, pixel pitch and field of view.
//!
//! Units: millimetres for the focal length and the sensor, micrometres for the pixel pitch,
//! radians in code. Pixels are square: the pitch follows from the sensor width and the image
//! width, and the sensor height used is `pitch * height_px` (a sensor whose aspect ratio
//! differs from the image's is cropped, centred).

/// A named sensor format, width x height in millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorFormat {
    /// The name used in scene files.
    pub name: &'static str,
    /// Width, millimetres.
    pub width_mm: f32,
    /// Height, millimetres.
    pub height_mm: f32,
}

/// Common sensor formats (nominal active areas).
pub const SENSOR_FORMATS: &[SensorFormat] = &[
    SensorFormat {
        name: "full_frame",
        width_mm: 36.0,
        height_mm: 24.0,
    },
    SensorFormat {
        name: "aps_c",
        width_mm: 23.5,
        height_mm: 15.6,
    },
    SensorFormat {
        name: "micro_four_thirds",
        width_mm: 17.3,
        height_mm: 13.0,
    },
    SensorFormat {
        name: "one_inch",
        width_mm: 13.2,
        height_mm: 8.8,
    },
    SensorFormat {
        name: "one_over_2_3_inch",
        width_mm: 6.17,
        height_mm: 4.55,
    },
    // IMX363-like phone sensor: 4032 x 3024 pixels of 1.4 um.
    SensorFormat {
        name: "phone",
        width_mm: 5.6448,
        height_mm: 4.2336,
    },
];

/// Looks up a sensor format by its scene-file name.
pub fn sensor_format(name: &str) -> Option<SensorFormat> {
    SENSOR_FORMATS.iter().copied().find(|f| f.name == name)
}

/// The axis a field of view is measured along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FovAxis {
    /// Horizontal (sensor width).
    X,
    /// Vertical (sensor height).
    Y,
    /// Diagonal.
    Diagonal,
}

/// Full field of view (radians) subtended by an extent `d` at focal length `f` (same unit):
/// `2 atan(d / 2f)`.
pub fn fov_rad(extent: f32, focal_length: f32) -> f32 {
    2.0 * (extent / (2.0 * focal_length)).atan()
}

/// Focal length (same unit as `extent`) that gives the full field of view `fov` (radians)
/// across `extent`.
pub fn focal_length_for_fov(extent: f32, fov: f32) -> f32 {
    extent / (2.0 * (fov / 2.0).tan())
}

/// The pinhole projection model: an ideal centre of projection with a focal length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    /// Focal length, millimetres.
    pub focal_length_mm: f32,
    /// Sensor width, millimetres (= pitch * width_px).
    pub sensor_width_mm: f32,
    /// Sensor height, millimetres (= pitch * height_px).
    pub sensor_height_mm: f32,
}

impl Pinhole {
    /// Pixel pitch in micrometres for an image `width_px` wide.
    pub fn pixel_pitch_um(&self, width_px: u32) -> f32 {
        self.sensor_width_mm / width_px as f32 * 1000.0
    }

    /// Field of view along `axis`, radians.
    pub fn fov(&self, axis: FovAxis) -> f32 {
        let extent = match axis {
            FovAxis::X => self.sensor_width_mm,
            FovAxis::Y => self.sensor_height_mm,
            FovAxis::Diagonal => self.sensor_width_mm.hypot(self.sensor_height_mm),
        };
        fov_rad(extent, self.focal_length_mm)
    }

    /// 35 mm-equivalent focal length, `f * 43.267 / d_diag`.
    pub fn focal_length_35mm_equiv(&self) -> f32 {
        self.focal_length_mm * 36f32.hypot(24.0) / self.sensor_width_mm.hypot(self.sensor_height_mm)
    }
}

/// The shape of the aperture stop, which is the shape of the bokeh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ApertureShape {
    /// A circle of diameter `f / N`.
    Round,
    /// A regular polygon of `blades` straight blades inscribed in the circle of diameter
    /// `f / N`, turned by `rotation_rad` (0: one vertex on the +x axis of the camera frame).
    Blades {
        /// Number of blades (sides of the polygon), 3 or more.
        blades: u32,
        /// Rotation of the polygon, radians (0: one vertex on the camera's +x axis).
        rotation_rad: f32,
    },
}

impl ApertureShape {
    /// A point on the aperture of unit circumradius, uniform in area, from `u` in [0, 1)^2:
    /// the concentric disk map for the circle; for a polygon, `u.x` picks one of its equal
    /// triangle sectors (and is reused, rescaled, inside it).
    #[inline]
    pub fn sample_unit(&self, u: crate::math::Vec2) -> crate::math::Vec2 {
        use crate::math::{Vec2, square_to_disk_concentric, square_to_triangle};
        match *self {
            ApertureShape::Round => square_to_disk_concentric(u),
            ApertureShape::Blades { blades, rotation_rad } => {
                let n = blades as f32;
                let k = (u.x * n).floor().min(n - 1.0);
                let ux = u.x * n - k;
                let step = std::f32::consts::TAU / n;
                let a0 = rotation_rad + k * step;
                let (v1, v2) = (Vec2::from_angle(a0), Vec2::from_angle(a0 + step));
                // Triangle (0, v1, v2): barycentrics (b1, b2) weight v1 and v2.
                let b = square_to_triangle(Vec2::new(ux, u.y));
                v1 * b.x + v2 * b.y
            }
        }
    }

    /// Area of the aperture of unit circumradius (pi for the circle; `n/2 sin(2 pi/n)` for
    /// the polygon): the light-gathering area relative to `r^2`.
    pub fn unit_area(&self) -> f32 {
        match *self {
            ApertureShape::Round => std::f32::consts::PI,
            ApertureShape::Blades { blades, .. } => {
                let n = blades as f32;
                0.5 * n * (std::f32::consts::TAU / n).sin()
            }
        }
    }
}

/// Radius of the circle circumscribing an aperture of f-number `f_number` on a lens of focal
/// length `focal_length_mm`, metres: `f / (2 N)`, in `f32` as the ray generator uses it. The
/// f-number is the frame's [`crate::camera::exposure::ExposureSettings::f_number`] (the one
/// home of the f-number, in `f64`); it is rounded to `f32` here, where the ray arithmetic
/// (in `f32`) starts, so rays are the same bit for bit as when the lens held an `f32` f-number.
#[inline]
pub fn aperture_radius_m(focal_length_mm: f32, f_number: f64) -> f32 {
    focal_length_mm * 1e-3 / (2.0 * f_number as f32)
}

/// A thin lens (Gaussian optics): an aperture of diameter `f / N` at the centre of
/// projection, focused at `focus_distance_m` (object distance from the lens). The sensor sits
/// at the image distance `s_i = f S / (S - f)` behind the lens, so a point at distance `s`
/// blurs into a circle of confusion `c = A |s - S| / s * f / (S - f)` exactly (PHYSICS.md).
/// The f-number `N` is not the lens's: it is the frame's exposure setting
/// ([`crate::camera::exposure::ExposureSettings::f_number`], chosen once per frame), which the
/// ray generator takes as an argument ([`crate::camera::Camera::sample_ray`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// Distance of the plane in focus from the lens, metres (along the optical axis).
    pub focus_distance_m: f32,
    /// The aperture's shape.
    pub aperture: ApertureShape,
}

impl ThinLens {
    /// Image distance (lens to sensor) in millimetres, `f S / (S - f)`.
    pub fn image_distance_mm(&self, focal_length_mm: f32) -> f32 {
        let s = self.focus_distance_m * 1000.0;
        focal_length_mm * s / (s - focal_length_mm)
    }

    /// Magnification at the focus distance, `m = f / (S - f)`.
    pub fn magnification(&self, focal_length_mm: f32) -> f32 {
        focal_length_mm / (self.focus_distance_m * 1000.0 - focal_length_mm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full_frame(f: f32) -> Pinhole {
        Pinhole {
            focal_length_mm: f,
            sensor_width_mm: 36.0,
            sensor_height_mm: 24.0,
        }
    }

    #[test]
    fn physics_md_field_of_view_table() {
        let deg = |r: f32| r.to_degrees();
        assert!((deg(full_frame(17.0).fov(FovAxis::Diagonal)) - 103.678).abs() < 2e-3);
        assert!((deg(full_frame(17.0).fov(FovAxis::X)) - 93.27).abs() < 1e-2);
        assert!((deg(full_frame(50.0).fov(FovAxis::Diagonal)) - 46.79).abs() < 1e-2);
        assert!((deg(full_frame(50.0).fov(FovAxis::X)) - 39.60).abs() < 1e-2);
        assert!((deg(full_frame(1000.0).fov(FovAxis::Diagonal)) - 2.479).abs() < 1e-3);
        assert!((36f32.hypot(24.0) - 43.267).abs() < 1e-3);
    }

    #[test]
    fn polygon_aperture_samples_stay_inside_and_fill_it_uniformly() {
        let shape = ApertureShape::Blades {
            blades: 6,
            rotation_rad: 0.3,
        };
        // Hexagon: apothem cos(pi/6); every sample within it, and the mean is the centre.
        let (mut sum, n) = (crate::math::Vec2::ZERO, 64 * 64);
        for i in 0..64 {
            for j in 0..64 {
                let p = shape.sample_unit(crate::math::Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0));
                let angle = p.y.atan2(p.x) - 0.3;
                let sector = std::f32::consts::TAU / 6.0;
                let local = angle.rem_euclid(sector) - sector / 2.0;
                assert!(
                    p.length() * local.cos() <= (sector / 2.0).cos() + 1e-5,
                    "{p} outside the hexagon"
                );
                sum += p;
            }
        }
        assert!((sum / n as f32).length() < 1e-3);
        assert!(
            (shape.unit_area() - 1.5 * 3f32.sqrt()).abs() < 1e-5,
            "hexagon area 3 sqrt(3) / 2"
        );
    }

    #[test]
    fn thin_lens_image_distance_and_magnification() {
        let l = ThinLens {
            focus_distance_m: 2.0,
            aperture: ApertureShape::Round,
        };
        assert!((l.image_distance_mm(50.0) - 50.0 * 2000.0 / 1950.0).abs() < 1e-3);
        assert!((l.magnification(50.0) - 50.0 / 1950.0).abs() < 1e-7);
        assert!((aperture_radius_m(50.0, 2.0) - 0.0125).abs() < 1e-7);
    }

    #[test]
    fn fov_and_focal_length_are_inverse() {
        let f = focal_length_for_fov(36.0, 39.5978f32.to_radians());
        assert!((f - 50.0).abs() < 1e-3);
    }

    #[test]
    fn equivalent_focal_length_of_aps_c() {
        let p = Pinhole {
            focal_length_mm: 35.0,
            sensor_width_mm: 23.5,
            sensor_height_mm: 15.6,
        };
        assert!((p.focal_length_35mm_equiv() - 35.0 * 43.267 / 28.2065).abs() < 1e-2);
    }
}
