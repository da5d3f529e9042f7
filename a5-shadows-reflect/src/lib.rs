//! # a5-shadows-reflect
//!
//! Assignment 5 (shadows and reflections) will add: shadow rays, recursive mirror reflection and adaptive ray-tree depth.
//!
//! Not built yet: until then this stage is the previous one, a4-antialias, unchanged.

pub use a4_antialias::*;
