//! A tiny deterministic generator (xorshift) for the unit tests of this crate.

use common::math::Vec3;

/// Xorshift64; the state is the seed.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    /// A float in [0, 1).
    pub(crate) fn unit(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A point in the cube [−scale, scale)³.
    pub(crate) fn vec(&mut self, scale: f32) -> Vec3 {
        (Vec3::new(self.unit(), self.unit(), self.unit()) - 0.5) * 2.0 * scale
    }
}
