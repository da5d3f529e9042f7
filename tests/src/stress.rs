//! Shared pieces of the numerical-stability stress suite (`tests/tests/robustness_*.rs`,
//! robustness.md §7) and of its benchmark (`tests/benches/robustness_kernels.rs`):
//! a fixed-seed random generator, the closed test meshes, scenes of a few objects,
//! the fall-through count over any [`Aggregate`], and the teaching-baseline
//! aggregate that uses the slides' Cramer triangle test.

use std::sync::Arc;

use a1_casting::surface::{PrimitiveHit, resolve};
use a1_casting::triangle;
use common::math::{DVec3, Vec3};
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::{Mesh, Object, Scene, Shape, generate};
use common::stats::RayStats;

use crate::scenes::looking_down_z;

/// A small, fast, fixed-seed random generator (SplitMix64). Every stress test
/// seeds its own, so each run draws the same numbers on every machine.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// The generator with this seed.
    #[must_use]
    pub const fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Uniform in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        (self.uniform() * n as f64) as usize % n.max(1)
    }

    /// 10^U(lo, hi): log-uniform magnitudes, as pbrt's `pExp`.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }

    /// A uniformly distributed unit vector.
    pub fn unit_vector(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    /// A uniform point in the cube of half-side `h` around the origin.
    pub fn in_cube(&mut self, h: f64) -> DVec3 {
        DVec3::new(self.range(-h, h), self.range(-h, h), self.range(-h, h))
    }

    /// A uniform point in the ball of radius `r` around the origin.
    pub fn in_ball(&mut self, r: f64) -> DVec3 {
        self.unit_vector() * r * self.uniform().cbrt()
    }
}

/// Distance from `x` to the next float of larger magnitude: one unit in the last
/// place of `x`.
#[must_use]
pub fn ulp(x: f32) -> f32 {
    let a = x.abs();
    f32::from_bits(a.to_bits() + 1) - a
}

/// The closed icosphere of robustness.md's T1 (subdivision level 3: 642 vertices,
/// 1280 triangles, every edge shared by two triangles) with radius `radius` around
/// `center`, each vertex computed in `f64` and rounded once to `f32`.
#[must_use]
pub fn icosphere(radius: f64, center: DVec3) -> Mesh {
    let mut mesh = generate::icosphere(3);
    for p in &mut mesh.positions {
        *p = (p.as_dvec3() * radius + center).as_vec3();
    }
    mesh.normals.clear();
    mesh
}

/// The edges of a mesh, each once (as a pair of vertex indices, smaller first).
#[must_use]
pub fn edges(mesh: &Mesh) -> Vec<[u32; 2]> {
    let mut e: Vec<[u32; 2]> = mesh
        .triangles
        .iter()
        .flat_map(|&[a, b, c]| [[a, b], [b, c], [c, a]])
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    e.sort_unstable();
    e.dedup();
    e
}

/// An object of material 0 without a transform.
#[must_use]
pub fn object(shape: Shape) -> Object {
    Object { name: None, shape, material: 0, transform: None }
}

/// A scene holding just `objects` (the camera and lights are irrelevant to the
/// intersection tests that use it).
#[must_use]
pub fn scene_of(objects: Vec<Object>) -> Scene {
    let mut scene = looking_down_z(16);
    scene.objects = objects;
    scene
}

/// A scene holding one mesh.
#[must_use]
pub fn mesh_scene(mesh: Mesh) -> Scene {
    scene_of(vec![object(Shape::Mesh(Arc::new(mesh)))])
}

/// How many of `rays` find no hit at all in `aggregate` (t in (0, ∞)): in a closed
/// mesh around every ray origin, each of them is a ray that slipped through a crack.
///
/// Generic over the aggregate so that brute force, the BVH and the teaching
/// baseline are held to the same check.
pub fn count_fall_through<A: Aggregate>(aggregate: &A, rays: &[Ray]) -> usize {
    let mut stats = RayStats::default();
    rays.iter().filter(|r| aggregate.intersect(r, f32::INFINITY, &mut stats).is_none()).count()
}

/// **Teaching baseline, not on any render path**: brute force over a scene's
/// triangles and meshes with the slides' Cramer test
/// ([`a1_casting::triangle::intersect_cramer`], fixed epsilons). Other shapes are
/// ignored. The stress tests run it as their negative control.
#[derive(Clone, Copy)]
pub struct CramerBruteForce<'s> {
    objects: &'s [Object],
}

impl<'s> CramerBruteForce<'s> {
    /// The baseline aggregate over `scene`'s triangles.
    #[must_use]
    pub fn new(scene: &'s Scene) -> Self {
        Self { objects: &scene.objects }
    }
}

impl Aggregate for CramerBruteForce<'_> {
    fn intersect(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Hit> {
        let mut best: Option<PrimitiveHit> = None;
        let mut t_max = t_max;
        for (index, object) in self.objects.iter().enumerate() {
            let mut consider = |p: [Vec3; 3], primitive: usize| {
                stats.primitive_tests += 1;
                if let Some(h) = triangle::intersect_cramer(p, ray, t_max) {
                    t_max = h.t;
                    best = Some(PrimitiveHit { t: h.t, object: index as u32, primitive: primitive as u32, b: h.b });
                }
            };
            match &object.shape {
                Shape::Triangle { vertices } => consider(*vertices, 0),
                Shape::Mesh(mesh) => {
                    for (i, tri) in mesh.triangles.iter().enumerate() {
                        consider(tri.map(|v| mesh.positions[v as usize]), i);
                    }
                }
                _ => {}
            }
        }
        best.map(|c| resolve(&self.objects[c.object as usize], c, ray))
    }
}

/// A percentage of `part` in `whole`, for messages.
#[must_use]
pub fn percent(part: usize, whole: usize) -> f64 {
    100.0 * part as f64 / whole.max(1) as f64
}
