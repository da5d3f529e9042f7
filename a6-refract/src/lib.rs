//! # a6-refract
//!
//! Assignment 6 (refraction) will add: transparency, Snell refraction, total internal reflection, Fresnel and Beer's law.
//!
//! Built so far: the math, as pure functions: [`refract`] (Snell's law with an
//! explicit total-internal-reflection branch) and [`fresnel`] (the exact dielectric
//! Fresnel term). Otherwise this stage is still the previous one, a5-shadows-reflect,
//! unchanged.

pub mod fresnel;
pub mod refract;

pub use a5_shadows_reflect::*;
