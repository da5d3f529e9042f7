//! # a6-refract
//!
//! Assignment 6 (refraction) will add: transparency, Snell refraction, total internal reflection, Fresnel and Beer's law.
//!
//! Not built yet: until then this stage is the previous one, a5-shadows-reflect, unchanged.

pub use a5_shadows_reflect::*;
