//! The flattened primitive list: what a BVH leaf holds.
//!
//! The scene describes *objects* (a sphere, a cone, one triangle, a mesh of
//! thousands). A BVH sorts *primitives*, the pieces a ray is tested against one by
//! one: every sphere, every cone, every single triangle and every triangle of every
//! mesh. Each primitive remembers where it came from as a [`PrimId`] (object index,
//! index within the object), which is also the order in which a1's brute force
//! tests them — the BVH needs that order to break ties the way brute force does
//! (see [`crate::closest`]).
//!
//! The geometry is *copied* into the tree, in leaf order: a leaf's triangles
//! then sit next to each other in memory instead of being gathered through index
//! arrays. A [`Primitive`] is what the build sorts; a [`Slot`] is what a leaf keeps
//! of it (triangles are stored once, in the SIMD blocks the leaf is tested with). An object with a transform (or a mesh shared by several objects) is not
//! flattened into the world-space list; it becomes one [`Primitive::Instance`] there,
//! pointing at its own object-space BVH (see [`crate::bvh`]).

use a1_casting::cone::Cone;
use a1_casting::sphere::Sphere;
use common::math::Vec3;
use common::scene::Shape;

use crate::aabb::Aabb;

/// One thing a ray is tested against in a leaf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Primitive {
    /// A triangle's three vertices (of a mesh or a single triangle).
    Triangle([Vec3; 3]),
    /// A sphere.
    Sphere(Sphere),
    /// A cone or cylinder (its caps are part of it).
    Cone(Cone),
    /// An object with its own BVH in object space: an index into the instances.
    Instance(u32),
    /// Nothing: pads a leaf to a whole number of blocks of four (see
    /// [`crate::triangle4`]); never hit.
    Empty,
}

/// What a leaf slot holds, as the tree stores it (8 bytes): the kind of primitive
/// and where its geometry is. A triangle's vertices are in the leaf's
/// [`crate::triangle4::TriangleBlock`], in the slot's lane, and nowhere else; a
/// sphere's or cone's in the tree's own list of them, an instance's in the BVH's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Slot {
    /// Padding (see [`Primitive::Empty`]).
    #[default]
    Empty,
    /// The triangle in this slot's lane of its block.
    Triangle,
    /// A sphere: an index into the tree's spheres.
    Sphere(u32),
    /// A cone: an index into the tree's cones.
    Cone(u32),
    /// An instance: an index into the BVH's instances.
    Instance(u32),
}

/// Where a primitive came from: brute force tests objects in scene order and a
/// mesh's triangles in mesh order, so (object, index) is the order of its scan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PrimId {
    /// Index of the object in scene order (in an object-space BVH shared by several
    /// objects this is 0 and the instance supplies the object).
    pub object: u32,
    /// Index within the object: the triangle of a mesh, 0 for other shapes.
    pub index: u32,
}

impl PrimId {
    /// The position of this primitive in brute force's scan, as one comparable number.
    #[inline]
    #[must_use]
    pub fn order(self) -> u64 {
        (u64::from(self.object) << 32) | u64::from(self.index)
    }
}

/// The primitives of `shape`, in object space, in brute-force order.
#[must_use]
pub fn shape_primitives(shape: &Shape) -> Vec<Primitive> {
    match shape {
        Shape::Sphere { center, radius } => vec![Primitive::Sphere(Sphere { center: *center, radius: *radius })],
        Shape::Cone { base, base_radius, apex, apex_radius, capped } => {
            vec![Primitive::Cone(Cone::new(*base, *base_radius, *apex, *apex_radius, *capped))]
        }
        Shape::Triangle { vertices } => vec![Primitive::Triangle(*vertices)],
        Shape::Mesh(mesh) => mesh
            .triangles
            .iter()
            .map(|t| Primitive::Triangle(t.map(|i| mesh.positions.get(i as usize).copied().unwrap_or(Vec3::NAN))))
            .collect(),
    }
}

impl Primitive {
    /// A box that contains the primitive and every point its intersection kernel
    /// can report (padded by a few ulps, see [`Aabb::padded_relative`]). An instance
    /// has no shape of its own here: its box comes from its BVH (empty is returned).
    /// Geometry with NaN or infinite coordinates gets the infinite box, so that it is
    /// tested exactly when brute force would test it: always.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        let b = match self {
            Self::Triangle(p) => Aabb::of_points(p).padded_relative(),
            Self::Sphere(s) => {
                let r = Vec3::splat(s.radius.abs());
                Aabb::new(s.center - r, s.center + r).padded_relative()
            }
            Self::Cone(c) => cone_bounds(c),
            Self::Instance(_) | Self::Empty => return Aabb::EMPTY,
        };
        if b.lo.is_finite() && b.hi.is_finite() { b } else { Aabb { lo: Vec3::NEG_INFINITY, hi: Vec3::INFINITY } }
    }
}

/// The box of a cone: the union of the boxes of its two rim discs. A disc of radius
/// r around unit axis a reaches r·√(1 − aᵢ²) from its centre along axis i.
fn cone_bounds(c: &Cone) -> Aabb {
    let axis = (c.apex - c.base).normalize_or_zero();
    let reach = (Vec3::ONE - axis * axis).max(Vec3::ZERO).powf(0.5);
    let disc = |center: Vec3, r: f32| {
        let e = reach * r.abs();
        Aabb::new(center - e, center + e)
    };
    let b = disc(c.base, c.base_radius).union(disc(c.apex, c.apex_radius));
    // The cone kernel is not error-bounded like the triangle's; give it more room
    // (2⁻¹⁶ of its size, on top of the usual few ulps).
    let size = c.base_radius.abs().max(c.apex_radius.abs()) + (c.apex - c.base).length();
    b.padded(size / 65536.0).padded_relative()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;
    use common::ray::Ray;

    /// Points of a primitive: on the surface, sampled.
    fn sample_surface(p: &Primitive, rng: &mut Rng) -> Vec3 {
        match p {
            Primitive::Triangle([a, b, c]) => {
                let (mut u, mut v) = (rng.unit(), rng.unit());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                *a + u * (*b - *a) + v * (*c - *a)
            }
            Primitive::Sphere(s) => s.center + s.radius * rng.vec(1.0).normalize_or(Vec3::X),
            Primitive::Cone(c) => {
                let axis = (c.apex - c.base).normalize();
                let (e1, e2) = axis.any_orthonormal_pair();
                let (s, phi) = (rng.unit(), rng.unit() * std::f32::consts::TAU);
                let cap = rng.unit();
                let r = c.base_radius + s * (c.apex_radius - c.base_radius);
                let radial = phi.cos() * e1 + phi.sin() * e2;
                if c.capped && cap < 0.3 {
                    c.base + radial * c.base_radius * rng.unit().sqrt()
                } else {
                    c.base + s * (c.apex - c.base) + r * radial
                }
            }
            Primitive::Instance(_) | Primitive::Empty => unreachable!(),
        }
    }

    #[test]
    fn every_primitive_bound_contains_its_surface() {
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        for case in 0..2000 {
            let scale = [1e-3, 1.0, 1e3, 1e5][case % 4];
            let offset = rng.vec(scale * 10.0);
            let p = match case % 3 {
                0 => Primitive::Triangle([rng.vec(scale), rng.vec(scale), rng.vec(scale)].map(|v| v + offset)),
                1 => Primitive::Sphere(Sphere { center: offset, radius: rng.unit() * scale + 1e-6 }),
                _ => Primitive::Cone(Cone {
                    base: offset,
                    base_radius: rng.unit() * scale,
                    apex: offset + rng.vec(scale),
                    apex_radius: rng.unit() * scale,
                    capped: case % 2 == 0,
                }),
            };
            let b = p.bounds();
            for _ in 0..64 {
                let q = sample_surface(&p, &mut rng);
                assert!(b.contains(q), "{p:?}: {q:?} outside {b:?}");
            }
        }
    }

    #[test]
    fn every_kernel_hit_point_lies_in_the_bounds() {
        // Rays aimed at the primitive; wherever a1's kernel reports a hit, the hit
        // point (in exact arithmetic, approximated in f64) is inside the padded box.
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for case in 0..3000 {
            let p = match case % 3 {
                0 => Primitive::Triangle([rng.vec(1.0), rng.vec(1.0), rng.vec(1.0)]),
                1 => Primitive::Sphere(Sphere { center: rng.vec(1.0), radius: rng.unit() + 0.01 }),
                _ => Primitive::Cone(Cone {
                    base: rng.vec(1.0),
                    base_radius: rng.unit(),
                    apex: rng.vec(1.0),
                    apex_radius: rng.unit(),
                    capped: true,
                }),
            };
            let b = p.bounds();
            let origin = rng.vec(5.0);
            let ray = Ray::new(origin, sample_surface(&p, &mut rng) - origin);
            let t = match &p {
                Primitive::Triangle(v) => {
                    a1_casting::triangle::intersect(*v, &a1_casting::triangle::TriangleRay::new(&ray), f32::INFINITY)
                        .map(|h| h.t)
                }
                Primitive::Sphere(s) => s.intersect(&ray, f32::INFINITY),
                Primitive::Cone(c) => c.intersect(&ray, f32::INFINITY).map(|h| h.0),
                Primitive::Instance(_) | Primitive::Empty => unreachable!(),
            };
            if let Some(t) = t {
                let q = (ray.origin.as_dvec3() + f64::from(t) * ray.dir.as_dvec3()).as_vec3();
                assert!(b.padded(1e-6).contains(q), "{p:?}: hit {q:?} outside {b:?}");
            }
        }
    }

    #[test]
    fn non_finite_geometry_gets_the_infinite_box() {
        let p = Primitive::Triangle([Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 1.0)]);
        assert_eq!(p.bounds().lo, Vec3::NEG_INFINITY);
        assert_eq!(PrimId { object: 1, index: 2 }.order(), (1 << 32) | 2);
    }
}
