//! Drawing for people: overlays of the projected pitch model and of detected markings.

pub mod overlay;
