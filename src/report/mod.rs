//! Reports: PNG plots of results people would rather look at than read.

pub mod contact_sheet;
pub mod flow_colour;
pub mod overlay;
pub mod plot;
