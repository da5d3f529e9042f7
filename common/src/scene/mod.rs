//! The one scene description every stage renders.
//!
//! It holds everything any stage can use — lights (a2), mirror and glass
//! materials (a5, a6), textures (a7) — so that every stage renders every scene and
//! reports once what it ignores. Loaders for the formats live beside it:
//! [`toml_format`] (the native format), [`smf`] and [`obj`] meshes, and [`generate`]d meshes.

pub mod error;
pub mod generate;
pub mod model_scene;
pub mod nff;
pub mod obj;
pub mod polygon;
pub mod smf;
pub mod summary;
pub mod texture;
pub mod toml_format;

use std::path::PathBuf;
use std::sync::Arc;

use crate::camera::{CameraSpec, ThinLens};
use crate::color::Rgb;
use crate::math::{Vec2, Vec3};
use crate::transform::Transform;

pub use error::SceneError;
pub use texture::{Texture, TextureBindings};

/// A complete scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where the scene came from (for messages); `None` for the embedded default.
    pub source: Option<PathBuf>,
    /// Camera placement.
    pub camera: CameraSpec,
    /// Image size and recursion limits.
    pub settings: RenderSettings,
    /// Colour B of rays that hit nothing.
    pub background: Rgb,
    /// Ambient light Ia.
    pub ambient: Rgb,
    /// The material table; objects refer to it by index.
    pub materials: Vec<Material>,
    /// Lights (invisible to camera rays).
    pub lights: Vec<Light>,
    /// The objects, in scene order: `Hit::object` indexes this list.
    pub objects: Vec<Object>,
    /// The texture table (a7); materials bind textures by index into it.
    pub textures: Vec<Texture>,
}

/// Image size, the camera's lens and the limits of the ray tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The camera's thin lens (depth of field, from a4 on); the default is the pinhole.
    pub lens: ThinLens,
    /// Depth at which a ray returns local shading only (the primary ray has depth 0).
    pub max_depth: u32,
    /// Secondary rays whose weight falls below this are not traced.
    pub min_weight: f32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self { width: 512, height: 512, lens: ThinLens::PINHOLE, max_depth: 5, min_weight: 1e-4 }
    }
}

/// A surface's material: DESIGN §5's fields, all present from the start.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The material's name (from the scene file or MTL).
    pub name: String,
    /// Surface colour C.
    pub color: Rgb,
    /// Ambient coefficient ka.
    pub ka: f32,
    /// Diffuse coefficient kd.
    pub kd: f32,
    /// Specular coefficient ks.
    pub ks: f32,
    /// Specular colour Cs.
    pub specular_color: Rgb,
    /// Phong exponent n.
    pub shininess: f32,
    /// Mirror reflection weight kr.
    pub kr: Rgb,
    /// Transmission weight kt.
    pub kt: Rgb,
    /// Index of refraction η (used where kt > 0).
    pub ior: f32,
    /// Absorption coefficient σ of the medium inside (Beer's law).
    pub absorption: Rgb,
    /// Whether reflection and transmission are weighted by the Fresnel term.
    pub fresnel: bool,
    /// Textures bound to C, ks, kr and the bump (indices into [`Scene::textures`]).
    pub textures: TextureBindings,
}

impl Default for Material {
    /// A plain white diffuse surface.
    fn default() -> Self {
        Self {
            name: "default".into(),
            color: Rgb::ONE,
            ka: 0.1,
            kd: 0.9,
            ks: 0.0,
            specular_color: Rgb::ONE,
            shininess: 32.0,
            kr: Rgb::ZERO,
            kt: Rgb::ZERO,
            ior: 1.0,
            absorption: Rgb::ZERO,
            fresnel: false,
            textures: TextureBindings::default(),
        }
    }
}

/// A light source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Light from a point, attenuated by 1/(c0 + c1·dist + c2·dist²).
    Point {
        /// Where the light is.
        position: Vec3,
        /// Colour × intensity.
        color: Rgb,
        /// (c0, c1, c2).
        attenuation: Vec3,
    },
    /// Light from infinitely far away, arriving along `direction`.
    Directional {
        /// The direction the light travels (unit length).
        direction: Vec3,
        /// Colour × intensity.
        color: Rgb,
    },
    /// A point light that shines into a cone around `direction`, fading towards its
    /// edge: E = color · cos(φ)^falloff / attenuation inside the cone (φ the angle off
    /// the axis, φ ≤ `cone_angle`), 0 outside.
    Spot {
        /// Where the light is.
        position: Vec3,
        /// Axis of the cone (unit length), pointing away from the light.
        direction: Vec3,
        /// Half-angle of the cone, in radians, in (0, π/2].
        cone_angle: f32,
        /// Falloff exponent (0: a hard-edged, even cone).
        falloff: f32,
        /// Colour × intensity.
        color: Rgb,
        /// (c0, c1, c2).
        attenuation: Vec3,
    },
    /// A light with a size (soft shadows, from a5 on): `samples`² stratified points
    /// on its shape, each a point light carrying 1/`samples`² of its colour with its
    /// own attenuation. Stages before a5 render it as a point light at its centre.
    Area {
        /// Where the light is and how big.
        shape: AreaShape,
        /// Colour × intensity of the whole light.
        color: Rgb,
        /// (c0, c1, c2), applied per sample point.
        attenuation: Vec3,
        /// n of the n × n grid of sample points (≥ 1).
        samples: u32,
    },
}

/// The shape of an area light. Lights are invisible to rays, so the shape only says
/// where the light's sample points lie; each point shines in every direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AreaShape {
    /// The parallelogram `corner + s·edge1 + t·edge2`, s, t ∈ [0, 1].
    Rectangle {
        /// One corner.
        corner: Vec3,
        /// The first edge from that corner.
        edge1: Vec3,
        /// The second edge from that corner.
        edge2: Vec3,
    },
    /// A flat disk.
    Disk {
        /// Centre.
        center: Vec3,
        /// Unit normal of its plane.
        normal: Vec3,
        /// Radius (> 0).
        radius: f32,
    },
    /// A sphere, seen from each shading point as the disk of its silhouette (the
    /// disk through its centre facing the point).
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius (> 0).
        radius: f32,
    },
}

impl AreaShape {
    /// The centre: where stages without soft shadows put the light.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        match *self {
            AreaShape::Rectangle { corner, edge1, edge2 } => corner + 0.5 * (edge1 + edge2),
            AreaShape::Disk { center, .. } | AreaShape::Sphere { center, .. } => center,
        }
    }
}

/// One object of the scene: a shape, its material and an optional transform.
#[derive(Clone, Debug)]
pub struct Object {
    /// An optional name, for messages and `info`.
    pub name: Option<String>,
    /// The geometry.
    pub shape: Shape,
    /// Index into [`Scene::materials`] (a mesh may override it per triangle).
    pub material: u32,
    /// Object → world; `None` is the identity. Boxed: a `Transform` is 164 bytes,
    /// which every sphere of a scene without transforms would otherwise carry.
    pub transform: Option<Box<Transform>>,
    /// Whether the surface is turned inside out: its outward normal points into the
    /// shape (NFF's negative radius, TOML's `inside_out`). Shading is two-sided
    /// anyway; what changes is which side is "inside" for refraction (a6), e.g. the
    /// inner wall of Whitted's hollow glass ball, whose glass is outside it.
    pub inside_out: bool,
}

impl Object {
    /// An unnamed, untransformed, outward-facing object.
    #[must_use]
    pub fn new(shape: Shape, material: u32) -> Self {
        Self { name: None, shape, material, transform: None, inside_out: false }
    }
}

/// The kinds of geometry.
#[derive(Clone, Debug)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius (> 0).
        radius: f32,
    },
    /// A single triangle, counter-clockwise seen from the front.
    Triangle {
        /// The three vertices.
        vertices: [Vec3; 3],
    },
    /// A truncated cone between two circular rims (a cylinder when the radii are
    /// equal), as NFF's `c`. Without caps it is an open tube.
    Cone {
        /// Centre of the base rim.
        base: Vec3,
        /// Radius of the base rim (≥ 0).
        base_radius: f32,
        /// Centre of the apex rim (≠ base).
        apex: Vec3,
        /// Radius of the apex rim (≥ 0; 0 is a pointed cone).
        apex_radius: f32,
        /// Whether the rims are closed by flat discs.
        capped: bool,
    },
    /// A triangle mesh, shared (an object may reuse a mesh another object uses).
    Mesh(Arc<Mesh>),
}

/// How a mesh's shading normal is chosen (a2 uses it; a1 shades flat anyway).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalMode {
    /// Vertex normals from the file where it has them, else flat.
    #[default]
    Auto,
    /// The geometric (face) normal.
    Flat,
    /// Interpolated vertex normals (computed as area-weighted face averages if the file has none).
    Smooth,
}

/// An indexed triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Where it was loaded from (for messages).
    pub source: String,
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals, empty if the file has none.
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates, empty if the file has none.
    pub uvs: Vec<Vec2>,
    /// Triangles as indices into the vertex arrays, counter-clockwise from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Per-triangle material index into the scene table; empty means the object's.
    pub triangle_materials: Vec<u32>,
    /// How shading normals are chosen.
    pub normal_mode: NormalMode,
    /// Faces dropped because they had zero area.
    pub dropped_degenerate: usize,
}

impl Mesh {
    /// Removes the triangles of zero area (their cross product is exactly zero) and
    /// counts them in `dropped_degenerate`; they could never be hit anyway, and would
    /// give NaN normals.
    pub fn drop_degenerate(&mut self) {
        let positions = &self.positions;
        let keep: Vec<bool> = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                (b - a).cross(c - a) != Vec3::ZERO
            })
            .collect();
        let before = self.triangles.len();
        let mut i = 0;
        self.triangles.retain(|_| {
            i += 1;
            keep[i - 1]
        });
        if !self.triangle_materials.is_empty() {
            let mut i = 0;
            self.triangle_materials.retain(|_| {
                i += 1;
                keep[i - 1]
            });
        }
        self.dropped_degenerate += before - self.triangles.len();
    }

    /// Axis-aligned bounds of the vertices used by triangles: (min, max).
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for t in &self.triangles {
            for &i in t {
                let p = self.positions[i as usize];
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }
}

impl Scene {
    /// Total number of triangles over all objects (meshes and single triangles).
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .map(|o| match &o.shape {
                Shape::Triangle { .. } => 1,
                Shape::Mesh(m) => m.triangles.len(),
                Shape::Sphere { .. } | Shape::Cone { .. } => 0,
            })
            .sum()
    }
}

/// The environment variable that points at the third-party scene folder
/// (`shared/scenes`), overriding the search described at [`find_shared_scenes`].
pub const SHARED_SCENES_ENV: &str = "RT_SHARED_SCENES";

/// Finds the third-party scene folder: `$RT_SHARED_SCENES` if set, else the first
/// `shared/scenes` folder beside `start` or one of its ancestors (the project is
/// checked out next to `shared/`). Scene files refer into it as `@shared/…`.
#[must_use]
pub fn find_shared_scenes(start: &std::path::Path) -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os(SHARED_SCENES_ENV) {
        let dir = PathBuf::from(dir);
        return dir.is_dir().then_some(dir);
    }
    let start = std::path::absolute(start).ok()?;
    start.ancestors().map(|a| a.join("shared").join("scenes")).find(|d| d.is_dir())
}

/// [`find_shared_scenes`], or what a user needs to know when it finds nothing:
/// `$RT_SHARED_SCENES` names something that is not a folder, or no `shared/scenes`
/// lies beside `start` or its ancestors.
///
/// # Errors
/// The message, naming the variable (and its value) or where the search started.
pub fn locate_shared_scenes(start: &std::path::Path) -> Result<PathBuf, String> {
    if let Some(found) = find_shared_scenes(start) {
        return Ok(found);
    }
    match std::env::var_os(SHARED_SCENES_ENV) {
        Some(dir) => Err(format!(
            "{SHARED_SCENES_ENV} is `{}`, which is not a folder (point it at the shared scene folder, or unset it)",
            PathBuf::from(dir).display()
        )),
        None => Err(format!(
            "the shared scene folder (shared/scenes) was not found beside {} or above it (set {SHARED_SCENES_ENV} to its path)",
            start.display()
        )),
    }
}

/// The embedded default scene (`scenes/default.toml`): it needs no other file.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../../scenes/default.toml");

/// Loads the scene in `path`, choosing the reader by extension.
///
/// # Errors
/// A [`SceneError`] naming the file, line and what is wrong.
pub fn load(path: &std::path::Path, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
    if path.is_dir() {
        return Err(SceneError::in_file(path, "is a directory: give a scene file (.toml, .nff, .obj or .smf) in it"));
    }
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let mut scene = match ext.as_deref() {
        Some("toml") => toml_format::load(path, warnings)?,
        Some("nff") => nff::load(path, warnings)?,
        Some("obj" | "smf") => model_scene::load(path, warnings)?,
        _ => {
            return Err(SceneError::in_file(
                path,
                "unknown scene format: expected a .toml or .nff scene, or an .obj or .smf model",
            ));
        }
    };
    scene.source = Some(path.to_path_buf());
    Ok(scene)
}

/// The embedded default scene.
///
/// # Errors
/// Never for the shipped scene (a test proves it); the type is that of [`load`].
pub fn default_scene(warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
    toml_format::parse(DEFAULT_SCENE_TOML, None, warnings)
}
