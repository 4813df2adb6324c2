//! Drawing for people: overlays of the projected pitch model, detected markings and athletes;
//! the minimap and its animation.

pub mod minimap;
pub mod overlay;
