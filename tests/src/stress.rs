//! Shared pieces of the numerical-stability stress suite (`tests/tests/robustness_*.rs`,
//! robustness.md §7) and of its benchmark (`tests/benches/robustness_kernels.rs`):
//! a fixed-seed random generator, the closed test meshes (icosphere, Embree's UV
//! sphere and grid plane) and T1's edge- and vertex-aimed rays, scenes of a few
//! objects and their exact power-of-two scaling (T9), the fall-through count over any
//! [`Aggregate`], and the teaching baselines: aggregates over the slides' kernels
//! ([`CramerBruteForce`], [`NaiveBruteForce`]) and the naive slab test
//! ([`slab_hit_naive`]).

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
    Object { name: None, shape, material: 0, transform: None, inside_out: false }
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

/// Rays from uniform points of the inner cube |x − c| ≤ 0.29 R of an icosphere of
/// radius R around `center` (inside the mesh) to f32 points `a + s(b − a)` on random
/// shared edges of `mesh` (`edge_rays` of them), and to random vertices
/// (`vertex_rays`): T1's discriminating rays (robustness.md §1.5 explains why random
/// directions cannot tell a watertight test from a leaky one).
#[must_use]
pub fn aimed_rays(
    mesh: &Mesh,
    radius: f64,
    center: DVec3,
    (edge_rays, vertex_rays): (usize, usize),
    seed: u64,
) -> (Vec<Ray>, Vec<Ray>) {
    let edges = edges(mesh);
    let mut rng = Rng::new(seed);
    let origin = |rng: &mut Rng| (center + rng.in_cube(0.29 * radius)).as_vec3();
    let edge = (0..edge_rays)
        .map(|_| {
            let [a, b] = edges[rng.below(edges.len())].map(|i| mesh.positions[i as usize]);
            let s = rng.uniform() as f32;
            let o = origin(&mut rng);
            Ray::new(o, (a + s * (b - a)) - o)
        })
        .collect();
    let vertex = (0..vertex_rays)
        .map(|_| {
            let v = mesh.positions[rng.below(mesh.positions.len())];
            let o = origin(&mut rng);
            Ray::new(o, v - o)
        })
        .collect();
    (edge, vertex)
}

/// Embree's `SceneGraph::createTriangleSphere`: a UV sphere of `phi_segments` rings
/// and twice as many segments around, its poles single shared vertices and its
/// seam closed (the last column reuses the first), so every edge is shared by two
/// triangles. Vertices computed in f64 around `center` and rounded once.
#[must_use]
pub fn uv_sphere(center: DVec3, radius: f64, phi_segments: u32) -> Mesh {
    let (rings, around) = (phi_segments, 2 * phi_segments);
    let mut positions = vec![(center + DVec3::new(0.0, radius, 0.0)).as_vec3()];
    for i in 1..rings {
        let theta = std::f64::consts::PI * f64::from(i) / f64::from(rings);
        for j in 0..around {
            let phi = std::f64::consts::TAU * f64::from(j) / f64::from(around);
            let d = DVec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            positions.push((center + radius * d).as_vec3());
        }
    }
    let south = positions.len() as u32;
    positions.push((center - DVec3::new(0.0, radius, 0.0)).as_vec3());
    let at = |ring: u32, j: u32| 1 + (ring - 1) * around + j % around;
    let mut triangles = Vec::new();
    for j in 0..around {
        triangles.push([0, at(1, j + 1), at(1, j)]);
        triangles.push([south, at(rings - 1, j), at(rings - 1, j + 1)]);
        for ring in 1..rings - 1 {
            let (a, b, c, d) = (at(ring, j), at(ring, j + 1), at(ring + 1, j + 1), at(ring + 1, j));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh { positions, triangles, ..Mesh::default() }
}

/// A flat grid of `nu` × `nv` quads (two triangles each) spanning the
/// parallelogram `corner + u·du + v·dv`, u, v ∈ [0, 1]: Embree's
/// `createTrianglePlane`. Grid points computed in f64 and rounded once, so
/// neighbouring quads share their vertices exactly.
#[must_use]
pub fn grid_plane(corner: DVec3, du: DVec3, dv: DVec3, nu: u32, nv: u32) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=nv {
        for i in 0..=nu {
            let p = corner + du * (f64::from(i) / f64::from(nu)) + dv * (f64::from(j) / f64::from(nv));
            positions.push(p.as_vec3());
        }
    }
    let at = |i: u32, j: u32| j * (nu + 1) + i;
    let mut triangles = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    Mesh { positions, triangles, ..Mesh::default() }
}

/// **Teaching baseline, not on any render path**: brute force over a scene with
/// the slides' kernels everywhere they exist — the algebraic quadratic for spheres
/// ([`a1_casting::sphere::intersect_naive`], `t > 1e-4`) and Cramer's rule with
/// fixed epsilons for triangles. Cones and transformed objects are not supported
/// (they are skipped). The image-invariance test and the whole-frame benchmark plug
/// it into a2's pipeline in place of a1's robust brute force.
#[derive(Clone, Copy)]
pub struct NaiveBruteForce<'s> {
    objects: &'s [Object],
}

impl<'s> NaiveBruteForce<'s> {
    /// The baseline aggregate over `scene`'s spheres and triangles.
    #[must_use]
    pub fn new(scene: &'s Scene) -> Self {
        Self { objects: &scene.objects }
    }
}

impl Aggregate for NaiveBruteForce<'_> {
    /// The loop of a1's `BruteForce::find`, statement for statement, with the
    /// kernels swapped (so that the whole-frame benchmark compares kernels, not
    /// loops).
    fn intersect(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Hit> {
        let mut closest: Option<PrimitiveHit> = None;
        let mut t_max = t_max;
        for (index, object) in self.objects.iter().enumerate() {
            let id = index as u32;
            match &object.shape {
                _ if object.transform.is_some() => {}
                Shape::Sphere { center, radius } => {
                    stats.primitive_tests += 1;
                    let s = a1_casting::sphere::Sphere { center: *center, radius: *radius };
                    if let Some(t) = a1_casting::sphere::intersect_naive(&s, ray, t_max) {
                        t_max = t;
                        closest = Some(PrimitiveHit { t, object: id, primitive: 0, b: Vec3::ZERO });
                    }
                }
                Shape::Triangle { vertices } => {
                    stats.primitive_tests += 1;
                    if let Some(h) = triangle::intersect_cramer(*vertices, ray, t_max) {
                        t_max = h.t;
                        closest = Some(PrimitiveHit { t: h.t, object: id, primitive: 0, b: h.b });
                    }
                }
                Shape::Mesh(mesh) => {
                    for (i, tri) in mesh.triangles.iter().enumerate() {
                        stats.primitive_tests += 1;
                        let p = tri.map(|v| mesh.positions[v as usize]);
                        if let Some(h) = triangle::intersect_cramer(p, ray, t_max) {
                            t_max = h.t;
                            closest = Some(PrimitiveHit { t: h.t, object: id, primitive: i as u32, b: h.b });
                        }
                    }
                }
                Shape::Cone { .. } => {}
            }
        }
        closest.map(|c| resolve(&self.objects[c.object as usize], c, ray))
    }
}

/// **Teaching baseline, not on any render path**: the slab test as it is usually
/// first written — `(plane − o)·(1/d)` with no conservative far bound, the near
/// plane chosen by `d ≥ 0` (true for −0.0), and glam's `min`/`max` with the running
/// value first, so a NaN slab value (origin in a face's plane, 0·∞) replaces it.
/// Compare [`a3_accel::aabb::Aabb::hit`], which differs in exactly those three
/// places; T7 shows each of them losing boxes the ray meets.
#[must_use]
pub fn slab_hit_naive(b: &a3_accel::aabb::Aabb, ray: &Ray, t_max: f32) -> bool {
    NaiveSlabRay::new(ray).hit(b, t_max)
}

/// What [`slab_hit_naive`] precomputes per ray: `1/d`, and the near plane per axis
/// chosen by the sign of `d` (so −0.0 counts as positive: the bug of §4.3).
#[derive(Clone, Copy, Debug)]
pub struct NaiveSlabRay {
    origin: Vec3,
    inv_dir: Vec3,
    positive: [bool; 3],
}

impl NaiveSlabRay {
    /// The precomputed form of `ray`.
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        Self { origin: ray.origin, inv_dir: Vec3::ONE / d, positive: [d.x >= 0.0, d.y >= 0.0, d.z >= 0.0] }
    }

    /// The naive slab test of `b` with 0 ≤ t ≤ `t_max`.
    #[inline]
    #[must_use]
    pub fn hit(&self, b: &a3_accel::aabb::Aabb, t_max: f32) -> bool {
        let (mut t_enter, mut t_exit) = (0.0f32, t_max);
        for axis in 0..3 {
            let (near, far) = if self.positive[axis] { (b.lo, b.hi) } else { (b.hi, b.lo) };
            let t_near = (near[axis] - self.origin[axis]) * self.inv_dir[axis];
            let t_far = (far[axis] - self.origin[axis]) * self.inv_dir[axis];
            // glam's scalar min/max: `if a < b { a } else { b }` returns b on NaN.
            t_enter = if t_enter > t_near { t_enter } else { t_near };
            t_exit = if t_exit < t_far { t_exit } else { t_far };
        }
        t_enter <= t_exit
    }
}

/// `scene` with every position and length multiplied by `s`: objects (spheres,
/// triangles, meshes, cones), the eye, the image-plane distance and the lights
/// (positions, and the attenuation's c1, c2 divided by s, s² so that every light
/// delivers the same irradiance). Each coordinate is computed in f64 and rounded
/// once, so for a power of two `s` the scaled scene is exact. Objects with a
/// transform are not supported (the test scenes have none).
///
/// # Panics
/// If an object has a transform.
#[must_use]
pub fn scaled_scene(scene: &Scene, s: f64) -> Scene {
    map_scene(scene, |p| (p.as_dvec3() * s).as_vec3(), s)
}

/// `scene` moved by `offset` (positions only; each coordinate computed in f64 and
/// rounded once to f32, which is where a far-away scene loses its precision).
///
/// # Panics
/// If an object has a transform.
#[must_use]
pub fn translated_scene(scene: &Scene, offset: DVec3) -> Scene {
    map_scene(scene, |p| (p.as_dvec3() + offset).as_vec3(), 1.0)
}

/// Applies `point` to every position of `scene` and multiplies lengths by `scale`.
fn map_scene(scene: &Scene, point: impl Fn(Vec3) -> Vec3, scale: f64) -> Scene {
    use common::scene::Light;
    let length = |x: f32| (f64::from(x) * scale) as f32;
    let mut out = scene.clone();
    out.camera.eye = point(scene.camera.eye);
    out.camera.distance = length(scene.camera.distance);
    for light in &mut out.lights {
        match light {
            Light::Point { position, attenuation, .. } | Light::Spot { position, attenuation, .. } => {
                *position = point(*position);
                let a = attenuation.as_dvec3();
                *attenuation = DVec3::new(a.x, a.y / scale, a.z / (scale * scale)).as_vec3();
            }
            Light::Directional { .. } => {}
            Light::Area { shape, attenuation, .. } => {
                use common::scene::AreaShape;
                let vector = |v: Vec3| (v.as_dvec3() * scale).as_vec3();
                *shape = match *shape {
                    AreaShape::Rectangle { corner, edge1, edge2 } => {
                        AreaShape::Rectangle { corner: point(corner), edge1: vector(edge1), edge2: vector(edge2) }
                    }
                    AreaShape::Disk { center, normal, radius } => {
                        AreaShape::Disk { center: point(center), normal, radius: length(radius) }
                    }
                    AreaShape::Sphere { center, radius } => {
                        AreaShape::Sphere { center: point(center), radius: length(radius) }
                    }
                };
                let a = attenuation.as_dvec3();
                *attenuation = DVec3::new(a.x, a.y / scale, a.z / (scale * scale)).as_vec3();
            }
        }
    }
    for object in &mut out.objects {
        assert!(object.transform.is_none(), "scaled_scene/translated_scene: transforms are not supported");
        object.shape = match &object.shape {
            Shape::Sphere { center, radius } => Shape::Sphere { center: point(*center), radius: length(*radius) },
            Shape::Triangle { vertices } => Shape::Triangle { vertices: vertices.map(&point) },
            Shape::Cone { base, base_radius, apex, apex_radius, capped } => Shape::Cone {
                base: point(*base),
                base_radius: length(*base_radius),
                apex: point(*apex),
                apex_radius: length(*apex_radius),
                capped: *capped,
            },
            Shape::Mesh(m) => {
                let mut m = (**m).clone();
                for p in &mut m.positions {
                    *p = point(*p);
                }
                Shape::Mesh(Arc::new(m))
            }
        };
    }
    out
}
