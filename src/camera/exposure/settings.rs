//! The three exposure settings (f-number, shutter time, ISO) and the camera's exposure modes
//! (the PASM dial).
//!
//! [`ExposureSettings`] is the one home of the f-number, the exposure time and the ISO of a
//! frame, in `f64`: chosen once ([`super::choose_exposure`], via
//! [`crate::camera::program::ExposureProgram::choose`]) and read by everything that needs
//! them (the camera equation, the sensor, `camera.json`).

use super::formulas::ev100;

/// The camera's exposure modes (the PASM dial).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExposureMode {
    /// All three settings as given (auto ISO, if on, sets the ISO).
    Manual,
    /// The f-number is given; the meter sets the shutter time (Av / A).
    AperturePriority,
    /// The shutter time is given; the meter sets the f-number (Tv / S).
    ShutterPriority,
    /// The meter sets both along the program line of [`super::choose_exposure`] (P).
    Program,
}

impl ExposureMode {
    /// Parses a scene-file name: "manual", "aperture_priority", "shutter_priority",
    /// "program". `None` for anything else.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "manual" => Some(Self::Manual),
            "aperture_priority" => Some(Self::AperturePriority),
            "shutter_priority" => Some(Self::ShutterPriority),
            "program" => Some(Self::Program),
            _ => None,
        }
    }

    /// The scene-file name (the inverse of [`ExposureMode::from_name`]).
    pub fn name(self) -> &'static str {
        match self {
            Self::Manual => "manual",
            Self::AperturePriority => "aperture_priority",
            Self::ShutterPriority => "shutter_priority",
            Self::Program => "program",
        }
    }
}

/// The three exposure settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExposureSettings {
    /// f-number (dimensionless, `f / A`).
    pub f_number: f64,
    /// Exposure time, seconds.
    pub shutter_s: f64,
    /// ISO speed (arithmetic, ISO 12232).
    pub iso: f64,
}

impl ExposureSettings {
    /// EV100 of these settings (see [`ev100`]).
    pub fn ev100(&self) -> f64 {
        ev100(self.f_number, self.shutter_s, self.iso)
    }

    /// `t S / N^2` (s): the quantity a reflected-light meter fixes (`= K / L`); twice as large
    /// is one stop more exposure.
    pub fn exposure_index(&self) -> f64 {
        self.shutter_s * self.iso / (self.f_number * self.f_number)
    }
}
