//! a7's [`Optics`]: a6's glass, with the colour C (and, where bound, ks, kr and a
//! bump) read from textures at each hit, and every ray carrying its footprint.
//!
//! # What a hit's textures are evaluated at
//!
//! * the **object-space point** p (the hit carried back through the object's
//!   transform), with its screen derivatives ∂p/∂x, ∂p/∂y: solid textures and the
//!   spherical, cylindrical and planar mappings use these;
//! * the **surface's (u, v)** — a mesh's interpolated `vt` (its barycentrics where it
//!   has none) — with ∂(u, v)/∂x, ∂y through the triangle's barycentric derivatives:
//!   the `uv` mapping uses these;
//! * for a sphere its centre, about which the sphere map is taken.
//!
//! The derivatives come from the ray's differential ([`RayDifferential`]): the
//! camera ray's, one output pixel to the right and down, whatever the supersampling
//! level or `--downsample` (so a4's shared corner samples stay pure functions of
//! their image-plane point), carried through every mirror reflection and refraction
//! with the surface's normal derivative ∂N (a sphere's ∂P/r, interpolated vertex
//! normals' exact derivative, 0 on flat faces and cones).
//!
//! # Scalars and bumps
//!
//! A texture bound to a scalar (ks, a bump's height) gives the mean of its three
//! channels. A bump perturbs the shading normal by the height's gradient along the
//! surface, taken by finite differences over the footprint (or 10⁻³ in object space
//! where there is none) along two tangents T₁, T₂:
//!
//! ```text
//! N′ = normalize(N − scale·(∂h/∂T₁·T₁ + ∂h/∂T₂·T₂))     (in object space)
//! ```
//!
//! A surface without textures is exactly a6's, and a scene without any is rendered
//! by a6's optics outright ([`crate::render`]): no differentials, no lookups.

use a1_casting::cone::Cone;
use a5_shadows_reflect::light_samples::LightPoint;
use a5_shadows_reflect::whitted::{Optics, Scattering, Secondary, Shading};
use a6_refract::Glass;
use a6_refract::glass::{is_transparent, relative_ior};
use common::camera::Camera;
use common::color::Rgb;
use common::math::{Mat3, Vec2, Vec3};
use common::ray::{Hit, Ray};
use common::render::{Aggregate, World};
use common::scene::texture::Bump;
use common::scene::{NormalMode, Object, Scene, Shape};
use common::stats::RayStats;

use crate::differentials::{
    HitDifferential, RayDifferential, interpolated_normal_differential, sphere_normal_differential,
};
use crate::mapping::{barycentric_derivatives, cone_uv_gradients, mesh_uv_derivatives, sphere_uv_gradients};
use crate::texture_set::{TextureQuery, TextureSet};

/// a7's optics: a6's [`Glass`], textured.
#[derive(Clone, Debug)]
pub struct Textured {
    /// What surfaces do with light once their textures are read (a6).
    pub glass: Glass,
    /// The scene's textures, loaded.
    pub textures: TextureSet,
    /// The camera the render's rays come from (for their differentials).
    pub camera: Camera,
    /// The footprint's size in the camera's pixels (the `--downsample` factor: one
    /// output pixel).
    pub spacing: f32,
}

/// A hit's footprint: where it is and how that changes from pixel to pixel, in world
/// and object space.
struct Footprint {
    /// ∂P/∂x, ∂P/∂y in world space.
    world: HitDifferential,
    /// ∂N/∂x, ∂N/∂y of the shading normal (facing the ray), in world space.
    dndx: Vec3,
    dndy: Vec3,
    /// The texture query (object space).
    query: TextureQuery,
}

/// The 3 × 3 part of a transform that carries object-space vectors to world space,
/// and its inverse; identities for an untransformed object.
fn linear_parts(object: &Object) -> Option<(Mat3, Mat3)> {
    object.transform.as_ref().map(|t| (Mat3::from_mat4(t.world_from_object), Mat3::from_mat4(t.object_from_world)))
}

impl Textured {
    /// The footprint of `hit`, reached by `ray` whose differential is `rd`.
    fn footprint(&self, scene: &Scene, ray: &Ray, hit: &Hit, rd: &RayDifferential) -> Footprint {
        let world = rd.at_hit(hit.t * ray.dir.length(), hit.geometric_normal);
        let object = &scene.objects[hit.object as usize];
        let parts = linear_parts(object);
        let to_object = |v: Vec3| parts.map_or(v, |(_, inv)| inv * v);
        let normal_to_world = |n: Vec3| object.transform.as_ref().map_or(n, |t| t.normal_to_world * n);
        let p = object.transform.as_ref().map_or(hit.point, |t| t.object_from_world.transform_point3(hit.point));
        let (dpdx, dpdy) = (to_object(world.dpdx), to_object(world.dpdy));
        let mut query =
            TextureQuery { p, dpdx, dpdy, uv: hit.uv, duvdx: Vec2::ZERO, duvdy: Vec2::ZERO, sphere_center: None };
        // ∂N in object space, before it is turned to face the ray.
        let (mut dndx, mut dndy, mut outward) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
        match &object.shape {
            Shape::Sphere { center, radius } => {
                query.sphere_center = Some(*center);
                dndx = sphere_normal_differential(dpdx, *radius);
                dndy = sphere_normal_differential(dpdy, *radius);
                outward = p - *center;
                (query.duvdx, query.duvdy) = (uv_along(object, hit, p, dpdx), uv_along(object, hit, p, dpdy));
            }
            Shape::Triangle { vertices } => {
                (query.duvdx, query.duvdy) = mesh_uv_derivatives(*vertices, BARYCENTRIC_UV, dpdx, dpdy);
            }
            Shape::Mesh(mesh) => {
                let idx = mesh.triangles[hit.primitive as usize].map(|i| i as usize);
                let corners = idx.map(|i| mesh.positions[i]);
                let uvs = if mesh.uvs.is_empty() { BARYCENTRIC_UV } else { idx.map(|i| mesh.uvs[i]) };
                (query.duvdx, query.duvdy) = mesh_uv_derivatives(corners, uvs, dpdx, dpdy);
                if !mesh.normals.is_empty() && mesh.normal_mode != NormalMode::Flat {
                    let normals = idx.map(|i| mesh.normals[i]);
                    let b12 = barycentric_derivatives(corners, p - corners[0]);
                    let b = Vec3::new(1.0 - b12.x - b12.y, b12.x, b12.y);
                    let along =
                        |dp: Vec3| interpolated_normal_differential(normals, b, barycentric_derivatives(corners, dp));
                    (dndx, dndy) = (along(dpdx), along(dpdy));
                    outward = b.x * normals[0] + b.y * normals[1] + b.z * normals[2];
                }
            }
            Shape::Cone { .. } => {
                (query.duvdx, query.duvdy) = (uv_along(object, hit, p, dpdx), uv_along(object, hit, p, dpdy));
            }
        }
        // Turned with the shading normal, which faces the incoming ray.
        let facing = if normal_to_world(outward).dot(hit.shading_normal) < 0.0 { -1.0 } else { 1.0 };
        Footprint { world, dndx: facing * normal_to_world(dndx), dndy: facing * normal_to_world(dndy), query }
    }

    /// The scalar value of texture `texture` at `q`: the mean of its channels.
    fn scalar(&self, texture: u32, q: &TextureQuery) -> f32 {
        let c = self.textures.eval(texture, q);
        (c.x + c.y + c.z) / 3.0
    }

    /// The shading normal `n` (world, facing the ray) bumped by `bump` at `f`.
    fn bumped(&self, scene: &Scene, hit: &Hit, f: &Footprint, bump: &Bump, n: Vec3) -> Vec3 {
        if bump.scale == 0.0 {
            return n;
        }
        let object = &scene.objects[hit.object as usize];
        let parts = linear_parts(object);
        // Normals go to object space by Mᵀ (the inverse of M⁻ᵀ), and back by M⁻ᵀ.
        let n_object = parts.map_or(n, |(m, _)| m.transpose() * n).normalize();
        let (t1, t2) = n_object.any_orthonormal_pair();
        let q = &f.query;
        let footprint = 0.5 * (q.dpdx.length() + q.dpdy.length());
        let step = if footprint > 0.0 && footprint.is_finite() { footprint } else { 1e-3 };
        let h0 = self.scalar(bump.texture, q);
        let slope = |t: Vec3| {
            let d = step * t;
            let duv = uv_along(object, hit, q.p, d);
            let shifted = TextureQuery { p: q.p + d, uv: q.uv + duv, ..*q };
            (self.scalar(bump.texture, &shifted) - h0) / step
        };
        let gradient = slope(t1) * t1 + slope(t2) * t2;
        let bumped = n_object - bump.scale * gradient;
        let world = object.transform.as_ref().map_or(bumped, |t| t.normal_to_world * bumped).normalize();
        // A bump that would turn the normal away from the viewer leaves it as it was.
        if world.is_finite() && world.dot(n) > 0.0 { world } else { n }
    }
}

/// The (u, v) of a triangle without texture coordinates: its barycentrics (b₁, b₂).
const BARYCENTRIC_UV: [Vec2; 3] = [Vec2::ZERO, Vec2::X, Vec2::Y];

/// How the surface (u, v) of `hit`, at the object-space point `p`, changes along the
/// object-space displacement `d` (a sphere's and a cone's own (u, v) by their
/// gradients, [`sphere_uv_gradients`] and [`cone_uv_gradients`]).
fn uv_along(object: &Object, hit: &Hit, p: Vec3, d: Vec3) -> Vec2 {
    let [du, dv] = match &object.shape {
        Shape::Triangle { vertices } => return mesh_uv_derivatives(*vertices, BARYCENTRIC_UV, d, Vec3::ZERO).0,
        Shape::Mesh(mesh) => {
            let idx = mesh.triangles[hit.primitive as usize].map(|i| i as usize);
            let uvs = if mesh.uvs.is_empty() { BARYCENTRIC_UV } else { idx.map(|i| mesh.uvs[i]) };
            return mesh_uv_derivatives(idx.map(|i| mesh.positions[i]), uvs, d, Vec3::ZERO).0;
        }
        Shape::Sphere { center, .. } => sphere_uv_gradients(p - *center),
        Shape::Cone { base, base_radius, apex, apex_radius, capped } => {
            let (axis, height, _) = Cone::new(*base, *base_radius, *apex, *apex_radius, *capped).frame();
            cone_uv_gradients(axis, height, p - *base)
        }
    };
    Vec2::new(du.dot(d), dv.dot(d))
}

impl Optics for Textured {
    type Footprint = RayDifferential;

    fn camera_footprint(&self, ray: &Ray) -> RayDifferential {
        RayDifferential::of_camera_ray(&self.camera, ray, self.spacing)
    }

    fn surface(&self, scene: &Scene, ray: &Ray, hit: &Hit, rd: &RayDifferential) -> Shading {
        let mut shading = self.glass.surface(scene, ray, hit, &());
        let bound = &scene.materials[hit.material as usize].textures;
        if bound.is_empty() {
            return shading;
        }
        let f = self.footprint(scene, ray, hit, rd);
        if let Some(t) = bound.color {
            shading.phong.color = self.textures.eval(t, &f.query);
        }
        if let Some(t) = bound.ks {
            shading.phong.ks = self.scalar(t, &f.query);
        }
        if let Some(t) = bound.kr {
            shading.kr = self.textures.eval(t, &f.query);
        }
        if let Some(bump) = &bound.bump {
            shading.normal = self.bumped(scene, hit, &f, bump, shading.normal);
        }
        shading
    }

    fn transmittance<A: Aggregate>(
        &self,
        world: &World<'_, A>,
        hit: &Hit,
        light: &LightPoint,
        stats: &mut RayStats,
    ) -> Rgb {
        self.glass.transmittance(world, hit, light, stats)
    }

    /// a6's children, each with its differential carried through the mirror or the
    /// refraction that made it.
    fn scatter(
        &self,
        scene: &Scene,
        shading: &Shading,
        ray: &Ray,
        hit: &Hit,
        rd: &RayDifferential,
        haines: bool,
    ) -> Scattering<RayDifferential> {
        let children = self.glass.scatter(scene, shading, ray, hit, &(), haines);
        if children.reflection.is_none() && children.refraction.is_none() {
            return Scattering::NONE;
        }
        let f = self.footprint(scene, ray, hit, rd);
        let n = shading.normal;
        let carried = |child: Secondary<()>, footprint: RayDifferential| Secondary {
            ray: child.ray,
            weight: child.weight,
            footprint: RayDifferential { origin: child.ray.origin, dir: child.ray.dir, ..footprint },
        };
        let reflection = children.reflection.map(|c| carried(c, rd.reflect(hit.point, n, &f.world, f.dndx, f.dndy)));
        let refraction = children.refraction.map(|c| {
            let m = &scene.materials[hit.material as usize];
            debug_assert!(is_transparent(m));
            let eta = relative_ior(m, hit);
            // a6 refracted along the same normal and η, so this is its direction;
            // were it not (rounding at the critical angle), keep the parent's spread.
            let d = rd.refract(hit.point, n, &f.world, f.dndx, f.dndy, eta).unwrap_or(*rd);
            carried(c, d)
        });
        Scattering { reflection, refraction }
    }

    fn along(&self, scene: &Scene, ray: &Ray, hit: &Hit) -> Rgb {
        self.glass.along(scene, ray, hit)
    }
}
