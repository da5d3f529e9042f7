//! The native scene format: TOML, read with serde.
//!
//! ```toml
//! background = [0.1, 0.1, 0.15]      # top-level keys come before the first [table]
//! ambient = [1, 1, 1]
//!
//! [camera]
//! eye = [3, 0, 0]
//! direction = [-1, 0, 0]             # or look_at = [0, 0, 0]
//! up = [0, 1, 0]
//! fov = 56                           # horizontal, degrees, between outer pixel centres
//! # aperture = 0.1                   # optional thin lens: diameter (0, the default, is the pinhole)
//! # focus_distance = 3               # distance of the sharp plane along the view (default: to look_at)
//!
//! [image]
//! width = 512
//! height = 512
//!
//! [materials.red]
//! color = [1, 0.2, 0.2]
//! kd = 0.8
//!
//! [[lights]]
//! point = { position = [5, 5, 5], color = [1, 1, 1], intensity = 1.0 }
//! # also: directional = { direction, color, intensity }
//! #       spot = { position, direction, angle (half-angle, degrees), falloff, color, intensity, attenuation }
//! #       area lights (soft shadows, a5 on), each with color, intensity, attenuation and
//! #       samples = n (an n × n stratified grid, default 4, at most 64):
//! #       rectangle = { corner, edge1, edge2 }, disk = { center, normal, radius }, sphere = { center, radius }
//!
//! [[objects]]
//! sphere = { center = [0, 0, 1], radius = 0.4 }
//! material = "red"
//!
//! [[objects]]
//! mesh = { file = "@shared/smf/bound-bunny_1k.smf", normals = "smooth" }
//! transform = [{ rotate = { axis = [0, 1, 0], degrees = 90 } }, { translate = [0, 0.5, 0] }]
//! ```
//!
//! Shapes: `sphere`, `triangle = [[x,y,z], [x,y,z], [x,y,z]]`, `cone = { base, base_radius,
//! apex, apex_radius, capped }`, `cylinder = { base, apex, radius, capped }` (capped by
//! default), `mesh = { file }` (SMF or
//! OBJ, relative to the scene file; `@shared/…` is the third-party scene folder),
//! `icosphere = { subdivisions }` and `torus = { major_radius, minor_radius }`
//! (meshes the project generates). A `transform` is a list of `translate`,
//! `rotate`, `scale` and `matrix` steps applied in the order written. `inside_out = true`
//! turns a closed surface inside out (its outward normal points in), e.g. the inner
//! wall of a hollow glass ball.
//!
//! Textures (a7): `[textures.NAME]` tables, bound by materials' `texture`,
//! `ks_texture`, `kr_texture` and `bump = { texture, scale }` keys; the syntax is in
//! [`crate::scene::texture`] and the reading in `toml_format/textures.rs`.
//!
//! Every error names the file, line and column; unknown keys suggest the key
//! that was probably meant, and so do unknown material and texture names.

mod textures;

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

use super::error::{line_column, suggest};
use super::texture::{Bump, Encoding, Mapping, Origin, Texture, TextureKind, add_texture, looks_like_path};
use super::{
    AreaShape, Light, Material, Mesh, NormalMode, Object, RenderSettings, Scene, SceneError, Shape, generate, obj, smf,
};
use crate::camera::{Camera, CameraSpec, ThinLens};
use crate::color::Rgb;
use crate::math::{DMat4, Vec3};
use crate::transform::Transform;

/// Reads and builds the scene in the TOML file `path`.
///
/// # Errors
/// A [`SceneError`] naming the file, line and column of the first problem.
pub fn load(path: &Path, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| SceneError::in_file(path, format!("cannot read scene: {e}")))?;
    parse(&text, Some(path), warnings)
}

/// Builds the scene in `text`; `path` (if any) names it in messages and is the
/// directory mesh files are found relative to (else the working directory).
///
/// # Errors
/// A [`SceneError`] naming the line and column of the first problem.
pub fn parse(text: &str, path: Option<&Path>, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
    let name = path.map_or_else(|| PathBuf::from("<embedded scene>"), Path::to_path_buf);
    let at = |span: Range<usize>, message: String| {
        let (line, col) = line_column(text, span.start);
        SceneError { file: Some(name.clone()), line: Some(line), column: Some(col), message }
    };
    let raw: RawScene = toml::from_str(text).map_err(|e| {
        let message = with_suggestion(e.message());
        match e.span() {
            Some(span) => at(span, message),
            None => SceneError::in_file(&name, message),
        }
    })?;
    let dir = path.and_then(Path::parent).map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    Builder {
        at: &at,
        dir,
        warnings,
        materials: Vec::new(),
        material_index: HashMap::new(),
        textures: Vec::new(),
        texture_index: HashMap::new(),
        meshes: HashMap::new(),
    }
    .build(raw)
}

/// Adds "did you mean …?" to serde's "unknown field `x`, expected one of `a`, `b`"
/// and to toml's "unexpected keys in table: x, available keys: a, b" (inline tables).
fn with_suggestion(message: &str) -> String {
    let message = message.trim_end();
    // serde's words for a `[[lights]]` table with more than one key (its only
    // externally tagged enum): say how a light is written instead.
    if message.starts_with("wanted exactly 1 element") {
        return "a light is one key naming its kind, with its values in an inline table, e.g. \
                `point = { position = [2, 2, 5] }` (kinds: point, directional, spot, rectangle, disk, sphere); \
                this one has several keys"
            .into();
    }
    let (field, candidates): (&str, Vec<&str>) = if let Some(rest) = message.strip_prefix("unknown field `") {
        let Some((field, expected)) = rest.split_once('`') else { return message.to_string() };
        (field, expected.split('`').skip(1).step_by(2).collect())
    } else if let Some(rest) = message.strip_prefix("unexpected keys in table: ") {
        let Some((fields, available)) = rest.split_once(", available keys: ") else { return message.to_string() };
        if fields.contains(',') {
            return message.to_string();
        }
        (fields, available.split(", ").collect())
    } else {
        return message.to_string();
    };
    match suggest(field, candidates) {
        Some(best) => format!("{message}; did you mean `{best}`?"),
        None => message.to_string(),
    }
}

// ---------------------------------------------------------------------------
// The raw file, as serde reads it. Values are checked as they are read (a NaN or
// an infinity is an error at its own position); cross-field rules are checked
// while building, with the spans kept by `Spanned`.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    background: Option<RgbSpec>,
    ambient: Option<RgbSpec>,
    camera: Spanned<RawCamera>,
    image: Option<RawImage>,
    render: Option<RawRender>,
    #[serde(default)]
    textures: BTreeMap<String, Spanned<textures::RawTexture>>,
    #[serde(default)]
    materials: BTreeMap<String, RawMaterial>,
    #[serde(default)]
    lights: Vec<Spanned<RawLight>>,
    #[serde(default)]
    objects: Vec<Spanned<RawObject>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    eye: V3,
    direction: Option<V3>,
    look_at: Option<V3>,
    up: Option<V3>,
    fov: Real,
    distance: Option<Real>,
    aperture: Option<Spanned<Real>>,
    focus_distance: Option<Spanned<Real>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawImage {
    width: Spanned<u32>,
    height: Spanned<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRender {
    max_depth: Option<u32>,
    min_weight: Option<Real>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    color: Option<RgbSpec>,
    ka: Option<Spanned<Real>>,
    kd: Option<Spanned<Real>>,
    ks: Option<Spanned<Real>>,
    specular_color: Option<RgbSpec>,
    shininess: Option<Spanned<Real>>,
    kr: Option<Spanned<RgbSpec>>,
    kt: Option<Spanned<RgbSpec>>,
    ior: Option<Spanned<Real>>,
    absorption: Option<Spanned<RgbSpec>>,
    fresnel: Option<bool>,
    texture: Option<Spanned<String>>,
    ks_texture: Option<Spanned<String>>,
    kr_texture: Option<Spanned<String>>,
    bump: Option<textures::RawBump>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
enum RawLight {
    Point {
        position: V3,
        color: Option<RgbSpec>,
        intensity: Option<Real>,
        attenuation: Option<V3>,
    },
    Directional {
        direction: V3,
        color: Option<RgbSpec>,
        intensity: Option<Real>,
    },
    Spot {
        position: V3,
        direction: V3,
        /// Half-angle of the cone, degrees.
        angle: Real,
        falloff: Option<Real>,
        color: Option<RgbSpec>,
        intensity: Option<Real>,
        attenuation: Option<V3>,
    },
    /// An area light: a parallelogram.
    Rectangle {
        corner: V3,
        edge1: V3,
        edge2: V3,
        color: Option<RgbSpec>,
        intensity: Option<Real>,
        attenuation: Option<V3>,
        /// n of the n × n sample grid.
        samples: Option<i64>,
    },
    /// An area light: a disk.
    Disk {
        center: V3,
        normal: V3,
        radius: Real,
        color: Option<RgbSpec>,
        intensity: Option<Real>,
        attenuation: Option<V3>,
        /// n of the n × n sample grid.
        samples: Option<i64>,
    },
    /// An area light: a sphere.
    Sphere {
        center: V3,
        radius: Real,
        color: Option<RgbSpec>,
        intensity: Option<Real>,
        attenuation: Option<V3>,
        /// n of the n × n sample grid.
        samples: Option<i64>,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    name: Option<String>,
    sphere: Option<RawSphere>,
    triangle: Option<[V3; 3]>,
    mesh: Option<RawMesh>,
    icosphere: Option<RawIcosphere>,
    torus: Option<RawTorus>,
    cone: Option<Spanned<RawCone>>,
    cylinder: Option<Spanned<RawCylinder>>,
    material: Option<Spanned<String>>,
    transform: Option<Spanned<Vec<TransformStep>>>,
    #[serde(default)]
    inside_out: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSphere {
    center: V3,
    radius: Spanned<Real>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCone {
    base: V3,
    base_radius: Real,
    apex: V3,
    apex_radius: Real,
    #[serde(default = "yes")]
    capped: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCylinder {
    base: V3,
    apex: V3,
    radius: Real,
    #[serde(default = "yes")]
    capped: bool,
}

fn yes() -> bool {
    true
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMesh {
    file: Spanned<String>,
    normals: Option<NormalSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawIcosphere {
    subdivisions: Spanned<u32>,
    normals: Option<NormalSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTorus {
    major_radius: Spanned<Real>,
    minor_radius: Spanned<Real>,
    rings: Option<u32>,
    sides: Option<u32>,
    normals: Option<NormalSpec>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum NormalSpec {
    Auto,
    Flat,
    Smooth,
}

impl From<NormalSpec> for NormalMode {
    fn from(n: NormalSpec) -> Self {
        match n {
            NormalSpec::Auto => Self::Auto,
            NormalSpec::Flat => Self::Flat,
            NormalSpec::Smooth => Self::Smooth,
        }
    }
}

/// One step of an object's transform; the steps apply in the order listed.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
enum TransformStep {
    Translate(V3),
    Rotate {
        axis: V3,
        degrees: Real,
    },
    Scale(ScaleSpec),
    /// Row-major 4×4 (or 3×4) matrix, applied to column vectors.
    Matrix(Vec<Vec<Real>>),
}

impl TransformStep {
    fn matrix(&self) -> Result<DMat4, String> {
        Ok(match self {
            Self::Translate(v) => DMat4::from_translation(v.0.as_dvec3()),
            Self::Rotate { axis, degrees } => {
                let axis = axis.0.as_dvec3();
                if axis.length_squared() == 0.0 {
                    return Err("rotation axis has zero length".into());
                }
                DMat4::from_axis_angle(axis.normalize(), f64::from(degrees.0).to_radians())
            }
            Self::Scale(s) => DMat4::from_scale(s.0.as_dvec3()),
            Self::Matrix(rows) => {
                if !(rows.len() == 3 || rows.len() == 4) || rows.iter().any(|r| r.len() != 4) {
                    return Err("a matrix is 3 or 4 rows of 4 numbers".into());
                }
                let r = |i: usize, j: usize| rows.get(i).map_or(f64::from(u8::from(i == j)), |row| f64::from(row[j].0));
                DMat4::from_cols_array_2d(&[
                    [r(0, 0), r(1, 0), r(2, 0), r(3, 0)],
                    [r(0, 1), r(1, 1), r(2, 1), r(3, 1)],
                    [r(0, 2), r(1, 2), r(2, 2), r(3, 2)],
                    [r(0, 3), r(1, 3), r(2, 3), r(3, 3)],
                ])
            }
        })
    }
}

// ---------------------------------------------------------------------------
// Checked values.

/// A finite number (TOML integers are accepted where floats are expected).
#[derive(Clone, Copy)]
struct Real(f32);

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Real;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a finite number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Real, E> {
                if v.is_finite() && v.abs() <= f64::from(f32::MAX) {
                    Ok(Real(v as f32))
                } else {
                    Err(E::custom(format!("{v} is not a finite number")))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Real, E> {
                Ok(Real(v as f32))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Real, E> {
                Ok(Real(v as f32))
            }
        }
        d.deserialize_any(V)
    }
}

/// Three finite numbers.
#[derive(Clone, Copy)]
struct V3(Vec3);

impl<'de> Deserialize<'de> for V3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(TripleVisitor { allow_scalar: false }).map(V3)
    }
}

/// A colour: three numbers, or one number meaning grey.
#[derive(Clone, Copy)]
struct RgbSpec(Rgb);

impl<'de> Deserialize<'de> for RgbSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(TripleVisitor { allow_scalar: true }).map(RgbSpec)
    }
}

/// A scale: three factors, or one uniform factor.
#[derive(Clone, Copy)]
struct ScaleSpec(Vec3);

impl<'de> Deserialize<'de> for ScaleSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(TripleVisitor { allow_scalar: true }).map(ScaleSpec)
    }
}

struct TripleVisitor {
    allow_scalar: bool,
}

impl<'de> Visitor<'de> for TripleVisitor {
    type Value = Vec3;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(if self.allow_scalar { "a number or an array of 3 numbers" } else { "an array of 3 numbers" })
    }
    fn visit_seq<S: SeqAccess<'de>>(self, mut seq: S) -> Result<Vec3, S::Error> {
        let mut v = [0.0; 3];
        for (i, slot) in v.iter_mut().enumerate() {
            *slot = seq.next_element::<Real>()?.ok_or_else(|| de::Error::invalid_length(i, &self))?.0;
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(4, &self));
        }
        Ok(Vec3::from_array(v))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Vec3, E> {
        if !self.allow_scalar {
            return Err(E::invalid_type(de::Unexpected::Float(v), &self));
        }
        Real::deserialize(de::value::F64Deserializer::<E>::new(v)).map(|r| Vec3::splat(r.0))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Vec3, E> {
        self.visit_f64(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Vec3, E> {
        self.visit_f64(v as f64)
    }
}

// ---------------------------------------------------------------------------
// Building the scene.

struct Builder<'a, F> {
    at: &'a F,
    dir: PathBuf,
    warnings: &'a mut Vec<String>,
    materials: Vec<Material>,
    material_index: HashMap<String, u32>,
    /// The texture table: named textures first, then images bound by path or MTL.
    textures: Vec<Texture>,
    /// Named textures' indices.
    texture_index: HashMap<String, u32>,
    /// Meshes already loaded, by (resolved path, normal mode, own materials):
    /// a mesh used twice is stored once.
    meshes: HashMap<(PathBuf, u8, bool), Arc<Mesh>>,
}

impl<F: Fn(Range<usize>, String) -> SceneError> Builder<'_, F> {
    fn build(mut self, raw: RawScene) -> Result<Scene, SceneError> {
        let at = self.at;
        let mut settings = RenderSettings::default();
        if let Some(image) = &raw.image {
            for (v, what) in [(&image.width, "width"), (&image.height, "height")] {
                if *v.get_ref() < 2 {
                    return Err(at(v.span(), format!("image {what} must be at least 2 pixels, not {}", v.get_ref())));
                }
            }
            settings.width = *image.width.get_ref();
            settings.height = *image.height.get_ref();
        }
        if let Some(r) = &raw.render {
            settings.max_depth = r.max_depth.unwrap_or(settings.max_depth);
            settings.min_weight = r.min_weight.map_or(settings.min_weight, |w| w.0);
        }
        let camera = self.camera(&raw.camera, settings)?;
        settings.lens = self.lens(raw.camera.get_ref())?;

        for (name, t) in &raw.textures {
            let texture = textures::texture(name, t, &self.dir, at)?;
            self.texture_index.insert(name.clone(), self.textures.len() as u32);
            self.textures.push(texture);
        }
        for (name, m) in &raw.materials {
            let mut material = material(name, m, self.at, self.warnings)?;
            material.textures.color = m.texture.as_ref().map(|t| self.bind(t, Encoding::Srgb)).transpose()?;
            material.textures.ks = m.ks_texture.as_ref().map(|t| self.bind(t, Encoding::Srgb)).transpose()?;
            material.textures.kr = m.kr_texture.as_ref().map(|t| self.bind(t, Encoding::Srgb)).transpose()?;
            if let Some(b) = &m.bump {
                let texture = self.bind(&b.texture, Encoding::Linear)?;
                material.textures.bump = Some(Bump { texture, scale: b.scale.map_or(1.0, |s| s.0) });
            }
            self.add_material(material);
        }
        let lights =
            raw.lights.iter().map(|l| light(l.get_ref()).map_err(|m| at(l.span(), m))).collect::<Result<_, _>>()?;
        let mut objects = Vec::with_capacity(raw.objects.len());
        for o in &raw.objects {
            let object = self.object(o)?;
            self.check_uv_mapping(&object, o.span());
            objects.push(object);
        }
        Ok(Scene {
            source: None,
            camera,
            settings,
            background: raw.background.map_or(Rgb::ZERO, |c| c.0),
            ambient: raw.ambient.map_or(Rgb::ONE, |c| c.0),
            materials: self.materials,
            lights,
            objects,
            textures: self.textures,
        })
    }

    fn camera(&self, raw: &Spanned<RawCamera>, settings: RenderSettings) -> Result<CameraSpec, SceneError> {
        let c = raw.get_ref();
        let err = |m: &str| (self.at)(raw.span(), format!("camera: {m}"));
        let view = match (c.direction, c.look_at) {
            (Some(d), None) => d.0,
            (None, Some(at)) => at.0 - c.eye.0,
            (Some(_), Some(_)) => return Err(err("give either `direction` or `look_at`, not both")),
            (None, None) => return Err(err("missing `direction` (or `look_at`)")),
        };
        let spec = CameraSpec {
            eye: c.eye.0,
            view,
            up: c.up.map_or(Vec3::Y, |u| u.0),
            fov_degrees: c.fov.0,
            distance: c.distance.map_or(1.0, |d| d.0),
        };
        // Check it now, so an impossible camera is reported at its place in the file.
        Camera::new(spec, settings.width, settings.height).map_err(|m| err(&m))?;
        Ok(spec)
    }

    /// The camera's thin lens: `aperture` (≥ 0, default 0: the pinhole) and
    /// `focus_distance` (> 0, default the distance from the eye to `look_at`). The
    /// focus distance is kept even for the pinhole, so that a4's `--aperture` focuses
    /// where the scene says.
    fn lens(&self, c: &RawCamera) -> Result<ThinLens, SceneError> {
        let focus = match (&c.focus_distance, c.look_at) {
            (Some(f), _) => Some(check_focus(f).map_err(|m| (self.at)(f.span(), m))?),
            (None, Some(at)) => Some((at.0 - c.eye.0).length()).filter(|d| *d > 0.0 && d.is_finite()),
            (None, None) => None,
        };
        let Some(aperture) = &c.aperture else {
            return Ok(ThinLens {
                focus_distance: focus.unwrap_or(ThinLens::PINHOLE.focus_distance),
                ..ThinLens::PINHOLE
            });
        };
        let a = aperture.get_ref().0;
        if a < 0.0 {
            return Err((self.at)(aperture.span(), format!("camera aperture must be ≥ 0, not {a}")));
        }
        let focus_distance = match focus {
            Some(f) => f,
            None if a == 0.0 => ThinLens::PINHOLE.focus_distance,
            None => {
                return Err((self.at)(
                    aperture.span(),
                    "camera aperture needs a `focus_distance` (or a `look_at` point to focus on)".into(),
                ));
            }
        };
        let lens = ThinLens { aperture: a, focus_distance };
        lens.check().map_err(|m| (self.at)(aperture.span(), format!("camera: {m}")))?;
        Ok(lens)
    }

    /// The texture a material's `reference` binds: a named texture, or else, if it
    /// looks like a file path, that image (decoded by `encoding`), added once.
    fn bind(&mut self, reference: &Spanned<String>, encoding: Encoding) -> Result<u32, SceneError> {
        let at = self.at;
        let name = reference.get_ref();
        if let Some(&i) = self.texture_index.get(name) {
            return Ok(i);
        }
        if !looks_like_path(name) {
            let hint = suggest(name, self.texture_index.keys().map(String::as_str))
                .map_or_else(String::new, |s| format!("; did you mean `{s}`?"));
            return Err(at(
                reference.span(),
                format!("unknown texture `{name}`{hint} (a texture is a [textures.NAME] table, or an image file path)"),
            ));
        }
        let path = resolve(name, &self.dir).map_err(|m| at(reference.span(), m))?;
        if !path.is_file() {
            return Err(at(reference.span(), format!("texture image `{}` not found", path.display())));
        }
        let origin = at(reference.span(), String::new());
        let texture = Texture {
            name: name.clone(),
            kind: TextureKind::Image { path, encoding },
            mapping: None,
            wrap: None,
            filter: None,
            transform: None,
            origin: Origin { file: origin.file, line: origin.line, column: origin.column },
        };
        Ok(add_texture(&mut self.textures, texture))
    }

    /// Warns when the mesh of `object` has no texture coordinates but one of its
    /// materials maps a 2D texture by uv (it would be placed by barycentrics).
    fn check_uv_mapping(&mut self, object: &Object, span: Range<usize>) {
        let Shape::Mesh(mesh) = &object.shape else { return };
        if !mesh.uvs.is_empty() {
            return;
        }
        let mut used: Vec<u32> = mesh.triangle_materials.clone();
        if used.is_empty() {
            used.push(object.material);
        }
        used.sort_unstable();
        used.dedup();
        for m in used {
            let material = &self.materials[m as usize];
            for (what, t) in material.textures.iter() {
                let texture = &self.textures[t as usize];
                if !texture.kind.is_solid() && texture.mapping_on(false) == Mapping::Uv {
                    let e = (self.at)(
                        span.clone(),
                        format!(
                            "mesh `{}` has no texture coordinates (vt), but material `{}` maps texture `{}` ({what}) by uv; give the texture a `mapping`",
                            mesh.source, material.name, texture.name
                        ),
                    );
                    self.warnings.push(e.to_string());
                }
            }
        }
    }

    fn add_material(&mut self, m: Material) -> u32 {
        let index = self.materials.len() as u32;
        self.material_index.insert(m.name.clone(), index);
        self.materials.push(m);
        index
    }

    /// The index of the built-in default material, added on first use.
    fn default_material(&mut self) -> u32 {
        match self.material_index.get("default") {
            Some(&i) => i,
            None => self.add_material(Material::default()),
        }
    }

    fn object(&mut self, raw: &Spanned<RawObject>) -> Result<Object, SceneError> {
        let at = self.at;
        let o = raw.get_ref();
        let material = match &o.material {
            Some(name) => Some(*self.material_index.get(name.get_ref()).ok_or_else(|| {
                let known: Vec<&str> = self.material_index.keys().map(String::as_str).collect();
                let hint = suggest(name.get_ref(), known.iter().copied())
                    .map_or_else(String::new, |s| format!("; did you mean `{s}`?"));
                at(name.span(), format!("unknown material `{}`{hint}", name.get_ref()))
            })?),
            None => None,
        };
        let kinds = [
            o.sphere.is_some(),
            o.triangle.is_some(),
            o.mesh.is_some(),
            o.icosphere.is_some(),
            o.torus.is_some(),
            o.cone.is_some(),
            o.cylinder.is_some(),
        ];
        let count = kinds.iter().filter(|&&k| k).count();
        if count != 1 {
            let what = if count == 0 { "has no shape" } else { "has more than one shape" };
            return Err(at(
                raw.span(),
                format!(
                    "object {what}: give exactly one of `sphere`, `triangle`, `mesh`, `icosphere`, `torus`, `cone`, `cylinder`"
                ),
            ));
        }
        let shape = if let Some(s) = &o.sphere {
            if s.radius.get_ref().0 <= 0.0 {
                return Err(at(
                    s.radius.span(),
                    format!("sphere radius must be positive, not {}", s.radius.get_ref().0),
                ));
            }
            Shape::Sphere { center: s.center.0, radius: s.radius.get_ref().0 }
        } else if let Some(t) = &o.triangle {
            Shape::Triangle { vertices: t.map(|v| v.0) }
        } else if let Some(m) = &o.mesh {
            // A material named on the object overrides the mesh file's own materials.
            Shape::Mesh(self.mesh_file(m, material.is_none())?)
        } else if let Some(ico) = &o.icosphere {
            let n = *ico.subdivisions.get_ref();
            if n > 8 {
                return Err(at(
                    ico.subdivisions.span(),
                    format!("icosphere subdivisions {n} is more than 8 (20·4⁸ = 1.3M triangles)"),
                ));
            }
            let mut mesh = generate::icosphere(n);
            mesh.normal_mode = ico.normals.map_or(NormalMode::Smooth, Into::into);
            Shape::Mesh(Arc::new(mesh))
        } else if let Some(t) = &o.torus {
            for r in [&t.major_radius, &t.minor_radius] {
                if r.get_ref().0 <= 0.0 {
                    return Err(at(r.span(), format!("torus radius must be positive, not {}", r.get_ref().0)));
                }
            }
            let (major, minor) = (t.major_radius.get_ref().0, t.minor_radius.get_ref().0);
            let mut mesh = generate::torus(major, minor, t.rings.unwrap_or(48), t.sides.unwrap_or(24));
            mesh.normal_mode = t.normals.map_or(NormalMode::Smooth, Into::into);
            Shape::Mesh(Arc::new(mesh))
        } else if let Some(c) = &o.cone {
            let r = c.get_ref();
            cone_shape(r.base.0, r.base_radius.0, r.apex.0, r.apex_radius.0, r.capped).map_err(|m| at(c.span(), m))?
        } else if let Some(c) = &o.cylinder {
            let r = c.get_ref();
            cone_shape(r.base.0, r.radius.0, r.apex.0, r.radius.0, r.capped).map_err(|m| at(c.span(), m))?
        } else {
            unreachable!("exactly one shape was checked above")
        };
        let material = match material {
            Some(m) => m,
            None => self.default_material(),
        };
        let transform = o.transform.as_ref().map(|steps| transform(steps, at)).transpose()?.flatten();
        Ok(Object {
            name: o.name.clone(),
            shape,
            material,
            transform: transform.map(Box::new),
            inside_out: o.inside_out,
        })
    }

    /// Loads (once) the mesh file of `raw`. With `file_materials`, the file's own
    /// materials (OBJ/MTL) join the scene's table and the mesh's per-triangle
    /// indices point into it; without, the mesh has none and uses the object's.
    fn mesh_file(&mut self, raw: &RawMesh, file_materials: bool) -> Result<Arc<Mesh>, SceneError> {
        let at = self.at;
        let file = raw.file.get_ref();
        let path = resolve(file, &self.dir).map_err(|m| at(raw.file.span(), m))?;
        let mode: NormalMode = raw.normals.map_or(NormalMode::Auto, Into::into);
        let key = (path.clone(), mode as u8, file_materials);
        if let Some(mesh) = self.meshes.get(&key) {
            return Ok(mesh.clone());
        }
        if !path.is_file() {
            return Err(at(raw.file.span(), format!("mesh file `{}` not found", path.display())));
        }
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let mut mesh = match ext.as_deref() {
            Some("smf") => smf::load(&path, self.warnings)?,
            Some("obj") => {
                let mut model = obj::load(&path, self.warnings)?;
                if file_materials {
                    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                    let base = self.materials.len() as u32;
                    // The MTL's textures join the scene's table (each image once).
                    let index: Vec<u32> =
                        model.textures.into_iter().map(|t| add_texture(&mut self.textures, t)).collect();
                    for mut m in model.materials {
                        m.name = format!("{stem}:{}", m.name);
                        m.textures = m.textures.map(|t| index[t as usize]);
                        self.add_material(m);
                    }
                    model.mesh.triangle_materials.iter_mut().for_each(|i| *i += base);
                } else {
                    model.mesh.triangle_materials.clear();
                }
                model.mesh
            }
            _ => {
                return Err(at(raw.file.span(), format!("mesh file `{file}`: unknown format (expected .smf or .obj)")));
            }
        };
        if mesh.dropped_degenerate > 0 {
            self.warnings.push(format!("{}: dropped {} zero-area faces", path.display(), mesh.dropped_degenerate));
        }
        if mesh.triangles.is_empty() {
            return Err(at(raw.file.span(), format!("mesh file `{}` has no triangles", path.display())));
        }
        mesh.normal_mode = mode;
        let mesh = Arc::new(mesh);
        self.meshes.insert(key, mesh.clone());
        Ok(mesh)
    }
}

/// The transform of a list of steps, applied in the order written; `None` for the identity.
fn transform<F: Fn(Range<usize>, String) -> SceneError>(
    steps: &Spanned<Vec<TransformStep>>,
    at: &F,
) -> Result<Option<Transform>, SceneError> {
    let mut m = DMat4::IDENTITY;
    for step in steps.get_ref() {
        m = step.matrix().map_err(|e| at(steps.span(), format!("transform: {e}")))? * m;
    }
    (m != DMat4::IDENTITY)
        .then(|| Transform::new(m).map_err(|e| at(steps.span(), format!("transform: {e}"))))
        .transpose()
}

/// A focus distance, checked: positive.
fn check_focus(f: &Spanned<Real>) -> Result<f32, String> {
    let f = f.get_ref().0;
    if f > 0.0 { Ok(f) } else { Err(format!("camera focus_distance must be positive, not {f}")) }
}

/// A cone or cylinder, checked: the rims must differ and the radii be ≥ 0, not both 0.
fn cone_shape(base: Vec3, base_radius: f32, apex: Vec3, apex_radius: f32, capped: bool) -> Result<Shape, String> {
    if base == apex {
        return Err("the base and apex of a cone must differ".into());
    }
    if base_radius < 0.0 || apex_radius < 0.0 || base_radius + apex_radius == 0.0 {
        return Err(format!("cone radii must be ≥ 0 and not both 0, not {base_radius} and {apex_radius}"));
    }
    Ok(Shape::Cone { base, base_radius, apex, apex_radius, capped })
}

/// Resolves a mesh path: `@shared/…` inside the third-party scene folder, anything
/// else relative to the scene file's directory.
fn resolve(file: &str, dir: &Path) -> Result<PathBuf, String> {
    if let Some(rest) = file.strip_prefix("@shared/") {
        let shared = super::locate_shared_scenes(dir).map_err(|why| format!("`{file}`: {why}"))?;
        Ok(shared.join(rest))
    } else {
        Ok(dir.join(file))
    }
}

/// Material `name`, its values checked: the coefficients (ka, kd, ks, kr, kt), the
/// exponent and the absorption are ≥ 0 (a negative one would subtract light, or with
/// σ < 0 amplify it without bound), η is > 0; a kr or kt above 1 multiplies the light
/// at every bounce, which is legal but rarely meant, and gets a warning.
fn material<F: Fn(Range<usize>, String) -> SceneError>(
    name: &str,
    m: &RawMaterial,
    at: &F,
    warnings: &mut Vec<String>,
) -> Result<Material, SceneError> {
    let d = Material::default();
    let real = |r: &Option<Spanned<Real>>, what: &str, default: f32, ok: fn(f32) -> bool, rule: &str| match r {
        None => Ok(default),
        Some(v) if ok(v.get_ref().0) => Ok(v.get_ref().0),
        Some(v) => Err(at(v.span(), format!("material `{name}`: {what} must be {rule}, not {}", v.get_ref().0))),
    };
    let rgb = |c: &Option<Spanned<RgbSpec>>, what: &str, default: Rgb| match c {
        None => Ok(default),
        Some(v) if v.get_ref().0.min_element() >= 0.0 => Ok(v.get_ref().0),
        Some(v) => {
            Err(at(v.span(), format!("material `{name}`: {what} must be ≥ 0 in every channel, not {}", v.get_ref().0)))
        }
    };
    let non_negative: fn(f32) -> bool = |x| x >= 0.0;
    let material = Material {
        name: name.to_string(),
        color: m.color.map_or(d.color, |c| c.0),
        ka: real(&m.ka, "ka", d.ka, non_negative, "≥ 0")?,
        kd: real(&m.kd, "kd", d.kd, non_negative, "≥ 0")?,
        ks: real(&m.ks, "ks", d.ks, non_negative, "≥ 0")?,
        specular_color: m.specular_color.map_or(d.specular_color, |c| c.0),
        shininess: real(&m.shininess, "shininess", d.shininess, non_negative, "≥ 0")?,
        kr: rgb(&m.kr, "kr", d.kr)?,
        kt: rgb(&m.kt, "kt", d.kt)?,
        ior: real(&m.ior, "ior", d.ior, |x| x > 0.0, "> 0")?,
        absorption: rgb(&m.absorption, "absorption", d.absorption)?,
        fresnel: m.fresnel.unwrap_or(d.fresnel),
        textures: super::TextureBindings::default(),
    };
    for (what, v) in [("kr", &m.kr), ("kt", &m.kt)] {
        let Some(v) = v.as_ref().filter(|v| v.get_ref().0.max_element() > 1.0) else { continue };
        let message = format!(
            "material `{name}`: {what} = {} is above 1: each bounce multiplies the light it carries",
            v.get_ref().0
        );
        warnings.push(at(v.span(), message).to_string());
    }
    Ok(material)
}

fn light(raw: &RawLight) -> Result<Light, String> {
    let power = |c: &Option<RgbSpec>, i: &Option<Real>| c.map_or(Rgb::ONE, |c| c.0) * i.map_or(1.0, |i| i.0);
    Ok(match raw {
        RawLight::Point { position, color, intensity, attenuation: a } => {
            Light::Point { position: position.0, color: power(color, intensity), attenuation: attenuation(a)? }
        }
        RawLight::Spot { position, direction, angle, falloff, color, intensity, attenuation: a } => {
            if !(angle.0 > 0.0 && angle.0 <= 90.0) {
                return Err(format!("spot light angle {}° is outside (0°, 90°]", angle.0));
            }
            let falloff = falloff.map_or(0.0, |f| f.0);
            if falloff < 0.0 {
                return Err(format!("spot light falloff {falloff} must be ≥ 0"));
            }
            Light::Spot {
                position: position.0,
                direction: direction
                    .0
                    .as_dvec3()
                    .try_normalize()
                    .ok_or("spot light direction has zero length")?
                    .as_vec3(),
                cone_angle: angle.0.to_radians(),
                falloff,
                color: power(color, intensity),
                attenuation: attenuation(a)?,
            }
        }
        RawLight::Directional { direction, color, intensity } => Light::Directional {
            direction: direction.0.as_dvec3().try_normalize().ok_or("light direction has zero length")?.as_vec3(),
            color: power(color, intensity),
        },
        RawLight::Rectangle { corner, edge1, edge2, color, intensity, attenuation: a, samples } => {
            if edge1.0.as_dvec3().cross(edge2.0.as_dvec3()).length_squared() == 0.0 {
                return Err("rectangle light: its edges must be non-zero and not parallel".into());
            }
            let shape = AreaShape::Rectangle { corner: corner.0, edge1: edge1.0, edge2: edge2.0 };
            area(shape, power(color, intensity), attenuation(a)?, *samples)?
        }
        RawLight::Disk { center, normal, radius, color, intensity, attenuation: a, samples } => {
            let normal = normal.0.as_dvec3().try_normalize().ok_or("disk light normal has zero length")?.as_vec3();
            let shape = AreaShape::Disk { center: center.0, normal, radius: positive_radius("disk", *radius)? };
            area(shape, power(color, intensity), attenuation(a)?, *samples)?
        }
        RawLight::Sphere { center, radius, color, intensity, attenuation: a, samples } => {
            let shape = AreaShape::Sphere { center: center.0, radius: positive_radius("sphere", *radius)? };
            area(shape, power(color, intensity), attenuation(a)?, *samples)?
        }
    })
}

/// The most samples per side of an area light: 64² = 4096 shadow rays per light per hit.
pub const MAX_AREA_LIGHT_SAMPLES: i64 = 64;

fn positive_radius(what: &str, r: Real) -> Result<f32, String> {
    if r.0 > 0.0 { Ok(r.0) } else { Err(format!("{what} light radius must be positive, not {}", r.0)) }
}

fn area(shape: AreaShape, color: Rgb, attenuation: Vec3, samples: Option<i64>) -> Result<Light, String> {
    let samples = samples.unwrap_or(4);
    if !(1..=MAX_AREA_LIGHT_SAMPLES).contains(&samples) {
        return Err(format!(
            "area light samples = {samples}: it is n of an n × n grid, from 1 to {MAX_AREA_LIGHT_SAMPLES}"
        ));
    }
    Ok(Light::Area { shape, color, attenuation, samples: samples as u32 })
}

/// A light's (c0, c1, c2): non-negative and not all zero; (1, 0, 0) by default.
fn attenuation(a: &Option<V3>) -> Result<Vec3, &'static str> {
    let a = a.map_or(Vec3::X, |a| a.0);
    if a.min_element() < 0.0 || a == Vec3::ZERO {
        return Err("light attenuation (c0, c1, c2) must be non-negative and not all zero");
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_ok(text: &str) -> Scene {
        parse(text, None, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"))
    }

    fn parse_err(text: &str) -> SceneError {
        parse(text, None, &mut Vec::new()).expect_err("an error")
    }

    const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 45\n";

    #[test]
    fn the_embedded_default_scene_loads() {
        let scene = super::super::default_scene(&mut Vec::new()).unwrap();
        assert!(scene.objects.len() >= 5 && scene.lights.len() == 2);
        assert!(scene.objects.iter().any(|o| matches!(o.shape, Shape::Mesh(_))), "it has a generated mesh");
    }

    #[test]
    fn materials_lights_and_defaults() {
        let scene = parse_ok(&format!(
            "background = 0.5\n{CAMERA}\n[materials.glass]\ncolor = [1, 0.5, 0.25]\nkt = 0.9\nkr = [0.1, 0.2, 0.3]\nior = 1.5\nfresnel = true\n\n\
             [[lights]]\npoint = {{ position = [1, 2, 3], intensity = 2, attenuation = [1, 0.5, 0] }}\n\
             [[lights]]\ndirectional = {{ direction = [0, -2, 0], color = [1, 0, 0] }}\n\
             [[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\nmaterial = \"glass\"\n\
             [[objects]]\ntriangle = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n"
        ));
        assert_eq!(scene.background, Rgb::splat(0.5));
        assert_eq!((scene.settings.width, scene.settings.height, scene.settings.max_depth), (512, 512, 5));
        let glass = &scene.materials[scene.objects[0].material as usize];
        assert_eq!(
            (glass.color, glass.kt, glass.kr, glass.ior, glass.fresnel),
            (Vec3::new(1.0, 0.5, 0.25), Rgb::splat(0.9), Vec3::new(0.1, 0.2, 0.3), 1.5, true)
        );
        assert_eq!(scene.materials[scene.objects[1].material as usize].name, "default");
        assert_eq!(
            scene.lights[0],
            Light::Point {
                position: Vec3::new(1.0, 2.0, 3.0),
                color: Rgb::splat(2.0),
                attenuation: Vec3::new(1.0, 0.5, 0.0)
            }
        );
        assert_eq!(scene.lights[1], Light::Directional { direction: -Vec3::Y, color: Vec3::X });
        assert_eq!(scene.camera.view, Vec3::new(0.0, 0.0, -5.0));
    }

    #[test]
    fn transform_steps_apply_in_the_order_written() {
        let scene = parse_ok(&format!(
            "{CAMERA}\n[[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\n\
             transform = [{{ translate = [1, 0, 0] }}, {{ rotate = {{ axis = [0, 0, 1], degrees = 90 }} }}, {{ scale = 2 }}]\n"
        ));
        let t = *scene.objects[0].transform.clone().unwrap();
        // (0,0,0) → translate (1,0,0) → rotate 90° about z (0,1,0) → scale (0,2,0).
        assert!((t.point_to_world(Vec3::ZERO) - Vec3::new(0.0, 2.0, 0.0)).length() < 1e-6);
        let m = parse_ok(&format!(
            "{CAMERA}\n[[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\ntransform = [{{ matrix = [[1, 0, 0, 3], [0, 1, 0, 0], [0, 0, 1, 0]] }}]\n"
        ));
        assert_eq!(m.objects[0].transform.as_ref().unwrap().point_to_world(Vec3::ZERO), Vec3::new(3.0, 0.0, 0.0));
        let e = parse_err(&format!(
            "{CAMERA}\n[[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\ntransform = [{{ scale = [1, 0, 1] }}]\n"
        ));
        assert!(e.message.contains("singular") && e.line == Some(8), "{e}");
    }

    #[test]
    fn the_thin_lens_keys() {
        let scene = parse_ok(CAMERA);
        // A pinhole, whose focus distance is kept (look_at's) for a4's --aperture.
        assert_eq!(scene.settings.lens, ThinLens { aperture: 0.0, focus_distance: 5.0 });
        let lens = |extra: &str| parse_ok(&format!("{CAMERA}{extra}")).settings.lens;
        assert_eq!(lens("focus_distance = 3\n"), ThinLens { aperture: 0.0, focus_distance: 3.0 });
        assert_eq!(lens("aperture = 0.25\n"), ThinLens { aperture: 0.25, focus_distance: 5.0 }, "focus at look_at");
        assert_eq!(lens("aperture = 0.25\nfocus_distance = 2\n"), ThinLens { aperture: 0.25, focus_distance: 2.0 });
        assert!(lens("aperture = 0\n").is_pinhole());
        // Errors at the key's own line and column.
        let e = parse_err(&format!("{CAMERA}aperture = -0.5\n"));
        assert!(e.message.contains("aperture must be ≥ 0") && e.line == Some(5) && e.column == Some(12), "{e}");
        let e = parse_err(&format!("{CAMERA}aperture = nan\n"));
        assert!(e.message.contains("not a finite number") && e.line == Some(5), "{e}");
        let e = parse_err(&format!("{CAMERA}aperture = 0.1\nfocus_distance = 0\n"));
        assert!(e.message.contains("focus_distance must be positive") && e.line == Some(6), "{e}");
        let e = parse_err("[camera]\neye = [0, 0, 5]\ndirection = [0, 0, -1]\nfov = 45\naperture = 0.1\n");
        assert!(e.message.contains("needs a `focus_distance`") && e.line == Some(5), "{e}");
        let e = parse_err(&format!("{CAMERA}apperture = 0.1\n"));
        assert!(e.message.contains("did you mean `aperture`?") && e.line == Some(5), "{e}");
    }

    #[test]
    fn structural_errors_name_their_place() {
        let e = parse_err(&format!("{CAMERA}\n[[objects]]\nmaterial = \"x\"\n"));
        assert!(e.message.contains("unknown material"), "{e}");
        let shapes = parse_ok(&format!(
            "{CAMERA}\n[[objects]]\ncylinder = {{ base = [0, 0, 0], apex = [0, 1, 0], radius = 0.1 }}\n\
             [[objects]]\ncone = {{ base = [0, 0, 0], base_radius = 1, apex = [0, 1, 0], apex_radius = 0 }}\n"
        ));
        assert!(shapes.objects.iter().all(|o| matches!(o.shape, Shape::Cone { .. })), "cones and cylinders are shapes");
        let e = parse_err(&format!(
            "{CAMERA}\n[[objects]]\ncylinder = {{ base = [0, 0, 0], apex = [0, 1, 0], radius = 0.1 }}\n\
             sphere = {{ center = [0, 0, 0], radius = 1 }}\n"
        ));
        assert!(e.message.contains("more than one shape"), "{e}");
        let e = parse_err(&format!("{CAMERA}\n[[objects]]\nname = \"nothing\"\n"));
        assert!(e.message.contains("has no shape") && e.line == Some(6), "{e}");
        let e = parse_err(&format!(
            "{CAMERA}\n[[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\ntriangle = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n"
        ));
        assert!(e.message.contains("more than one shape"), "{e}");
        let e = parse_err("[camera]\neye = [0, 0, 5]\ndirection = [0, 0, -1]\nlook_at = [0, 0, 0]\nfov = 45\n");
        assert!(e.message.contains("not both") && e.line == Some(1), "{e}");
        let e = parse_err(&format!("{CAMERA}\n[imag]\nwidth = 3\n"));
        assert!(e.message.contains("did you mean `image`?") && e.line == Some(6), "{e}");
        let e = parse_err("[camera]\neye = [0, 0]\nlook_at = [0, 0, 0]\nfov = 45\n");
        assert!(e.message.contains("3 numbers") && e.line == Some(2), "{e}");
        let e = parse_err(&format!("{CAMERA}\n[[lights]]\ndirectional = {{ direction = [0, 0, 0] }}\n"));
        assert!(e.message.contains("zero length"), "{e}");
        let e = parse_err(&format!("{CAMERA}\n[[objects]]\nmesh = {{ file = \"@shared/none.smf\" }}\n"));
        assert!(e.message.contains("none.smf"), "{e}");
    }

    #[test]
    fn materials_out_of_range_are_errors_at_their_key() {
        let bad = |key: &str| parse_err(&format!("{CAMERA}\n[materials.glass]\nkt = 0.9\n{key}\n"));
        for (key, says) in [
            ("absorption = [0.1, -0.2, 0]", "absorption must be ≥ 0 in every channel"),
            ("ior = 0", "ior must be > 0, not 0"),
            ("ior = -1.5", "ior must be > 0"),
            ("kd = -0.1", "kd must be ≥ 0"),
            ("shininess = -3", "shininess must be ≥ 0"),
            ("kr = -0.5", "kr must be ≥ 0"),
        ] {
            let e = bad(key);
            assert!(e.message.contains(says) && e.message.contains("`glass`") && e.line == Some(8), "{key}: {e}");
        }
        let e = parse_err(&format!("{CAMERA}\n[materials.glass]\nkt = -0.9\n"));
        assert!(e.message.contains("kt must be ≥ 0") && e.line == Some(7), "{e}");
        let e = parse_err(&format!("{CAMERA}\n[materials.glass]\nabsorption = nan\n"));
        assert!(e.message.contains("not a finite number") && e.line == Some(7), "{e}");
    }

    #[test]
    fn glass_that_adds_light_is_a_warning_and_renders_as_written() {
        let mut warnings = Vec::new();
        let scene =
            parse(&format!("{CAMERA}\n[materials.glass]\nkt = [1.2, 0.5, 0.5]\nkr = 0.3\n"), None, &mut warnings)
                .unwrap();
        assert_eq!(scene.materials[0].kt, Vec3::new(1.2, 0.5, 0.5), "kept as written");
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].contains(":7:") && warnings[0].contains("kt = [1.2, 0.5, 0.5] is above 1"), "{warnings:?}");
    }

    #[test]
    fn area_lights_and_inside_out() {
        let scene = parse_ok(&format!(
            "{CAMERA}\n[[lights]]\nrectangle = {{ corner = [0, 4, 0], edge1 = [1, 0, 0], edge2 = [0, 0, 2], intensity = 2, samples = 3 }}\n\
             [[lights]]\ndisk = {{ center = [0, 4, 0], normal = [0, -2, 0], radius = 0.5 }}\n\
             [[lights]]\nsphere = {{ center = [1, 2, 3], radius = 0.1, color = [1, 0, 0] }}\n\
             [[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\ninside_out = true\n"
        ));
        assert_eq!(
            scene.lights[0],
            Light::Area {
                shape: AreaShape::Rectangle {
                    corner: Vec3::new(0.0, 4.0, 0.0),
                    edge1: Vec3::X,
                    edge2: Vec3::new(0.0, 0.0, 2.0)
                },
                color: Rgb::splat(2.0),
                attenuation: Vec3::X,
                samples: 3,
            }
        );
        let Light::Area { shape: AreaShape::Disk { normal, .. }, samples, .. } = scene.lights[1] else { panic!() };
        assert_eq!((normal, samples), (-Vec3::Y, 4), "normalised; 4 × 4 by default");
        assert!(
            matches!(scene.lights[2], Light::Area { shape: AreaShape::Sphere { .. }, color, .. } if color == Vec3::X)
        );
        assert!(scene.objects[0].inside_out);
        let light_err = |l: &str| parse_err(&format!("{CAMERA}\n[[lights]]\n{l}\n"));
        for (l, says) in [
            ("disk = { center = [0, 4, 0], normal = [0, -1, 0], radius = 0 }", "disk light radius must be positive"),
            ("sphere = { center = [0, 4, 0], radius = -1 }", "sphere light radius must be positive"),
            ("disk = { center = [0, 4, 0], normal = [0, 0, 0], radius = 1 }", "normal has zero length"),
            ("rectangle = { corner = [0, 4, 0], edge1 = [1, 0, 0], edge2 = [2, 0, 0] }", "not parallel"),
            ("rectangle = { corner = [0, 4, 0], edge1 = [0, 0, 0], edge2 = [2, 0, 0] }", "non-zero"),
            ("sphere = { center = [0, 4, 0], radius = 1, samples = 0 }", "samples = 0"),
            ("sphere = { center = [0, 4, 0], radius = 1, samples = 65 }", "from 1 to 64"),
        ] {
            let e = light_err(l);
            assert!(e.message.contains(says) && e.line == Some(6), "{l}: {e}");
        }
        // A misspelt key: at the key itself, with the one probably meant.
        let e = light_err("sphere = { center = [0, 4, 0], radius = 1, sample = 4 }");
        assert!(e.message.contains("did you mean `samples`?") && (e.line, e.column) == (Some(7), Some(44)), "{e}");
        // A light written as a table of fields, as other formats do.
        let e = parse("[[lights]]\ntype = \"point\"\nposition = [2, 2, 5]\n", None, &mut Vec::new()).unwrap_err();
        assert!(e.message.contains("e.g. `point = { position = [2, 2, 5] }`") && e.line == Some(1), "{e}");
    }
}
