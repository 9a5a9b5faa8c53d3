//! The image sensor: photons -> electrons -> digital numbers (the EMVA 1288 linear model),
//! the colour filter array and demosaicing, and development to a viewable image.

pub mod cfa;
pub mod emva;
pub mod model;
pub mod noise;
pub mod pipeline;
pub mod poisson;
pub mod presets;
pub mod response;

use cfa::{CfaPattern, Demosaic};
use model::SensorParams;
use noise::Injectors;
use response::Development;

/// The sensor a scene is captured with.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorConfig {
    /// The preset it started from.
    pub name: String,
    /// Its physical parameters.
    pub params: SensorParams,
    /// The colour filter array (`None`: monochrome).
    pub cfa: Option<CfaPattern>,
    /// How a mosaic is demosaiced.
    pub demosaic: Demosaic,
    /// Development to the display image.
    pub development: Development,
    /// Noise injected after the ADC.
    pub injectors: Injectors,
}

impl SensorConfig {
    /// The noise-free sensor (`image.png` is then the exposure mapped to white at the
    /// ISO 12232 saturation exposure): the `ideal` preset, with its saturation-based base ISO,
    /// whether a scene names it or has no `[sensor]` at all.
    pub fn ideal() -> Self {
        Self {
            name: "ideal".into(),
            params: presets::preset("ideal").expect("the ideal preset exists"),
            cfa: None,
            demosaic: Demosaic::MalvarHeCutler,
            development: Development::default(),
            injectors: Injectors::default(),
        }
    }

    /// True for the ideal sensor without a CFA, development or injected noise.
    pub fn is_ideal(&self) -> bool {
        self.name == "ideal" && self.cfa.is_none() && self.injectors == Injectors::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_without_a_sensor_has_the_ideal_presets_base_iso() {
        // Before: the default sensor kept base ISO 100 while `preset = "ideal"` and
        // `camsim emva --sensor ideal` used its saturation-based speed, 98.6.
        let default = SensorConfig::ideal().params;
        let named = presets::preset("ideal").unwrap();
        assert_eq!(default.base_iso, named.base_iso);
        assert!((default.base_iso - default.saturation_based_iso()).abs() < 1e-9);
    }
}
