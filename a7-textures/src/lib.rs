//! # a7-textures
//!
//! Assignment 7 (texture mapping) will add: filtered 2D image textures and 3D
//! solid/procedural textures, bound to a material's colour C (and optionally ks, kr
//! and a bump), following DESIGN §5 "Textures (a7)".
//!
//! Built so far: the foundations, as pure, tested modules that do not yet touch the
//! renderer:
//!
//! * [`srgb`]: the exact sRGB → linear decoding of 8- and 16-bit samples;
//! * [`load`]: texture files (PNG 8/16-bit grey/RGB/RGBA, EXR) decoded to linear once,
//!   with size limits checked before allocation;
//! * [`mipmap`]: the linear mip pyramid for any size, wrap modes, and the nearest,
//!   bilinear, trilinear and anisotropic lookups;
//! * [`noise`]: Perlin's improved noise, fBm and turbulence with the footprint's
//!   continuous octave clamp;
//! * [`procedural`]: marble, wood, checker3d and the uv checker;
//! * [`mapping`]: the sphere, cylinder, plane and mesh-uv mappings and their
//!   derivatives;
//! * [`differentials`]: ray differentials from the camera, transferred to hits and
//!   through mirror reflection and refraction;
//! * [`texture_set`]: a scene's textures loaded once and evaluated at a query;
//! * [`options`]: the `--texture-filter` option (defined, not yet on the command line).
//!
//! Not built yet: the integration into the recursion (a6's optics with C, ks and kr
//! from textures, the bumped shading normal, differentials carried along the ray
//! tree). Until then this stage renders as the previous one, a6-refract.

pub mod differentials;
pub mod load;
pub mod mapping;
pub mod mipmap;
pub mod noise;
pub mod options;
pub mod procedural;
pub mod srgb;
pub mod texture_set;

pub use a6_refract::*;
