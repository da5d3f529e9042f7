//! Ray statistics: counted per thread in plain integers and summed at the end, so
//! counting costs nothing measurable and the totals are exact for any thread count.

use std::ops::AddAssign;

use serde::{Deserialize, Serialize};

/// Counters of the work a render did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RayStats {
    /// Rays from the camera.
    pub rays_primary: u64,
    /// Camera rays that hit something.
    pub hits_primary: u64,
    /// Shadow rays (a5 on).
    pub rays_shadow: u64,
    /// Reflection rays (a5 on).
    pub rays_reflect: u64,
    /// Refraction rays (a6 on).
    pub rays_refract: u64,
    /// Ray–primitive intersection tests.
    pub primitive_tests: u64,
    /// Acceleration-structure nodes visited (a3 on).
    pub nodes_visited: u64,
    /// Samples whose colour was NaN or infinite (a correct tracer keeps this at 0).
    pub non_finite_samples: u64,
}

impl AddAssign for RayStats {
    fn add_assign(&mut self, o: Self) {
        self.rays_primary += o.rays_primary;
        self.hits_primary += o.hits_primary;
        self.rays_shadow += o.rays_shadow;
        self.rays_reflect += o.rays_reflect;
        self.rays_refract += o.rays_refract;
        self.primitive_tests += o.primitive_tests;
        self.nodes_visited += o.nodes_visited;
        self.non_finite_samples += o.non_finite_samples;
    }
}

impl RayStats {
    /// The traversal work: nodes visited plus primitives tested (what the `cost`
    /// AOV shows per pixel).
    #[must_use]
    pub fn work(&self) -> u64 {
        self.nodes_visited + self.primitive_tests
    }

    /// The secondary rays of the ray tree: reflection plus refraction (what the
    /// `tree` AOV shows per pixel; shadow rays are leaves and not counted).
    #[must_use]
    pub fn secondary(&self) -> u64 {
        self.rays_reflect + self.rays_refract
    }

    /// All rays traced, of every kind.
    #[must_use]
    pub fn rays_total(&self) -> u64 {
        self.rays_primary + self.rays_shadow + self.rays_reflect + self.rays_refract
    }
}
