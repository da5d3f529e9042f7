//! # a3-accel
//!
//! Assignment 3 (acceleration) will add: a binned-SAH BVH over all primitives, instancing with transforms, any-hit queries for shadow rays, and ray statistics.
//!
//! Not built yet: until then this stage is the previous one, a2-shading, unchanged.

pub use a2_shading::*;
