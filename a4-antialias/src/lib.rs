//! # a4-antialias
//!
//! Assignment 4 (anti-aliasing) will add: pixel samplers (regular, jittered, n-rooks, multi-jittered, Hammersley, Sobol), the course's adaptive supersampling, reconstruction filters and a thin-lens camera.
//!
//! Not built yet: until then this stage is the previous one, a3-accel, unchanged.

pub use a3_accel::*;
