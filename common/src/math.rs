//! The vector types every stage uses (glam), and the floating-point error bounds
//! that robust intersection and ray spawning are built on.

pub use glam::{DMat4, DVec3, Mat3, Mat4, Vec2, Vec3, Vec3A, Vec4};

/// Unit roundoff of `f32`: half the distance from 1 to the next float, 2⁻²⁴.
pub const MACHINE_EPSILON: f32 = f32::EPSILON * 0.5;

/// γₙ = n·u / (1 − n·u), the bound on the relative error of n rounded `f32`
/// operations (Higham; pbrt-v4 `gamma`). Exact arithmetic would give 0.
#[inline]
#[must_use]
pub const fn gamma(n: i32) -> f32 {
    let nu = n as f32 * MACHINE_EPSILON;
    nu / (1.0 - nu)
}

/// Index (0, 1, 2) of the component of `v` with the largest absolute value.
#[inline]
#[must_use]
pub fn max_abs_axis(v: Vec3) -> usize {
    let a = v.abs();
    if a.x > a.y {
        if a.x > a.z { 0 } else { 2 }
    } else if a.y > a.z {
        1
    } else {
        2
    }
}
