//! # a7-textures
//!
//! Assignment 7 (textures) will add: filtered 2D image textures and 3D solid/procedural textures.
//!
//! Not built yet: until then this stage is the previous one, a6-refract, unchanged.

pub use a6_refract::*;
