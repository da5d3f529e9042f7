//! `common`: everything the seven stages share.
//!
//! The data (scene, camera, images) and the one render loop live here; what each
//! assignment is *about* lives in its own stage crate. The render loop is generic
//! over three plug points (see [`render`]):
//!
//! * an [`render::Aggregate`] — how the scene is intersected (a1: brute force, a3: BVH);
//! * a [`render::ImageSampler`] — where in each pixel rays go (one centre ray until a4;
//!   a per-pixel [`render::PixelSampler`] is one for free);
//! * an [`render::Integrator`] — what a ray returns (a1: flat colour, a2: Phong, a5: Whitted).
//!
//! Conventions used everywhere: right-handed world, linear RGB `f32` colour,
//! directions need not be unit unless a doc comment says so, normals in a [`ray::Hit`]
//! are unit length and face the incoming ray.

pub mod aov;
pub mod camera;
pub mod cli;
pub mod color;
pub mod compare;
pub mod grade;
pub mod image;
pub mod math;
pub mod memory;
pub mod ray;
pub mod render;
pub mod scene;
pub mod stats;
pub mod suite;
pub mod tile;
pub mod transform;

pub use glam;
