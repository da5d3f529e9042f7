//! The brute-force aggregate of assignment 1: test the ray against every
//! primitive of every object and keep the closest hit. O(n) per ray — a3 replaces
//! it with a BVH that must return exactly the same hits.

use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::{Object, Scene, Shape};
use common::stats::RayStats;

use crate::cone::Cone;
use crate::sphere::Sphere;
use crate::surface::{PrimitiveHit, resolve};
use crate::triangle::{self, TriangleRay};

/// Every object of a scene, tested one after another.
#[derive(Clone, Copy)]
pub struct BruteForce<'s> {
    objects: &'s [Object],
}

impl<'s> BruteForce<'s> {
    /// The aggregate over all of `scene`'s objects (nothing to build).
    #[must_use]
    pub fn new(scene: &'s Scene) -> Self {
        Self { objects: &scene.objects }
    }

    /// The closest candidate with t < `t_max`; with `any`, the first one found.
    fn find(&self, ray: &Ray, t_max: f32, any: bool, stats: &mut RayStats) -> Option<PrimitiveHit> {
        // assignment: begin the closest hit over all objects (with `any`: the first)
        let mut closest: Option<PrimitiveHit> = None;
        let mut t_max = t_max;
        for (index, object) in self.objects.iter().enumerate() {
            // In the object's own space; t keeps its meaning (see `Transform`). The ray
            // is borrowed, not copied, when there is no transform: a copy written to
            // the stack for every object and read straight back stalled the loads
            // (store-to-load forwarding) and cost 2.5× the time of the sphere tests.
            let transformed;
            let local = match &object.transform {
                None => ray,
                Some(t) => {
                    transformed = t.ray_to_object(ray);
                    &transformed
                }
            };
            let id = index as u32;
            match &object.shape {
                Shape::Sphere { center, radius } => {
                    stats.primitive_tests += 1;
                    if let Some(t) = (Sphere { center: *center, radius: *radius }).intersect(local, t_max) {
                        t_max = t;
                        closest = Some(PrimitiveHit { t, object: id, primitive: 0, b: Default::default() });
                    }
                }
                Shape::Cone { base, base_radius, apex, apex_radius, capped } => {
                    stats.primitive_tests += 1;
                    let cone = Cone::new(*base, *base_radius, *apex, *apex_radius, *capped);
                    if let Some((t, part)) = cone.intersect(local, t_max) {
                        t_max = t;
                        closest = Some(PrimitiveHit { t, object: id, primitive: part as u32, b: Default::default() });
                    }
                }
                Shape::Triangle { vertices } => {
                    stats.primitive_tests += 1;
                    if let Some(h) = triangle::intersect(*vertices, &TriangleRay::new(local), t_max) {
                        t_max = h.t;
                        closest = Some(PrimitiveHit { t: h.t, object: id, primitive: 0, b: h.b });
                    }
                }
                Shape::Mesh(mesh) => {
                    let tri_ray = TriangleRay::new(local);
                    for (i, tri) in mesh.triangles.iter().enumerate() {
                        stats.primitive_tests += 1;
                        // Element by element, not `tri.map(..)`: the array then stays in
                        // registers instead of being copied through the stack, where its
                        // narrow stores and wide reloads stalled (store-to-load forwarding).
                        let p = [
                            mesh.positions[tri[0] as usize],
                            mesh.positions[tri[1] as usize],
                            mesh.positions[tri[2] as usize],
                        ];
                        if let Some(h) = triangle::intersect(p, &tri_ray, t_max) {
                            t_max = h.t;
                            closest = Some(PrimitiveHit { t: h.t, object: id, primitive: i as u32, b: h.b });
                            if any {
                                return closest;
                            }
                        }
                    }
                }
            }
            if any && closest.is_some() {
                return closest;
            }
        }
        closest
        // assignment: end
    }

    /// The closest hit with t < `t_max`, before it is resolved into a surface point:
    /// t, the object, the primitive and the barycentrics.
    #[must_use]
    pub fn nearest(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<PrimitiveHit> {
        self.find(ray, t_max, false, stats)
    }
}

impl Aggregate for BruteForce<'_> {
    fn intersect(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Hit> {
        let c = self.nearest(ray, t_max, stats)?;
        Some(resolve(&self.objects[c.object as usize], c, ray))
    }

    fn occluded(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> bool {
        self.find(ray, t_max, true, stats).is_some()
    }
}
