//! # a2-shading
//!
//! Assignment 2 (shading) will add: the course's Phong model (ambient, diffuse, specular), point, directional and spot lights, smooth mesh normals, and pixel averaging (--downsample).
//!
//! Not built yet: until then this stage is the previous one, a1-casting, unchanged.

pub use a1_casting::*;
