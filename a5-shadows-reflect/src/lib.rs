//! # a5-shadows-reflect
//!
//! Assignment 5 (shadows and reflections) will add: shadow rays, recursive mirror reflection and adaptive ray-tree depth.
//!
//! Built so far: [`spawn`], starting shadow and reflection rays off a surface by the
//! hit point's error bound (no fixed epsilon), which every secondary ray needs.
//! Otherwise this stage is still the previous one, a4-antialias, unchanged.

pub mod spawn;

pub use a4_antialias::*;
