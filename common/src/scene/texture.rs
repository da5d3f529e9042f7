//! Textures as a scene describes them (DESIGN §5 "Textures (a7)"): what each one is
//! (an image file, or one procedural kind and its parameters), how it is mapped onto
//! a surface, wrapped and filtered, and which materials bind it.
//!
//! This is description only: a7-textures loads the images and evaluates the
//! textures. A [`Scene`](super::Scene) holds its textures in one table,
//! [`Scene::textures`](super::Scene::textures), and a [`Material`](super::Material)
//! refers to them by index through its [`TextureBindings`]; a texture used by many
//! materials is described (and later loaded) once.
//!
//! # TOML (see [`toml_format`](super::toml_format))
//!
//! ```toml
//! [textures.stone]                        # a named texture: an image, or one procedural kind
//! marble = { frequency = 2.0, variation = 3.0, octaves = 5, colors = [[0.9, 0.9, 0.85], [0.2, 0.2, 0.3]] }
//! transform = [{ scale = 0.5 }]           # optional: places the pattern (evaluated at transform⁻¹·p)
//! [textures.globe]
//! image = "@shared/textures/earth_natural_earth_720x360.png"
//! mapping = "spherical"                   # uv | spherical | planar | cylindrical
//! wrap = ["repeat", "clamp"]              # or one string for both axes
//! filter = "trilinear"                    # nearest | bilinear | trilinear | anisotropic
//! [materials.rock]
//! color = [0.5, 0.5, 0.5]                 # where nothing is bound
//! texture = "stone"                       # C; a bare file path still means an image
//! ks_texture = "stone"                    # optional: ks
//! kr_texture = "stone"                    # optional: kr
//! bump = { texture = "stone", scale = 0.1 }
//! ```
//!
//! Procedural kinds and their parameters (defaults in parentheses; `colors` are two
//! linear RGB triples c0 then c1, [[0, 0, 0], [1, 1, 1]] when not given):
//!
//! | kind | parameters | value (lerp(a, b, t) = a + t·(b − a)) |
//! |---|---|---|
//! | `noise` | `colors` | lerp(c0, c1, noise(p)) |
//! | `fbm` | `octaves` (8), `gain` (0.5), `lacunarity` (2), `colors` | lerp(c0, c1, Σ_{i<octaves} gain^i·noise(lacunarity^i·p)) |
//! | `turbulence` | as `fbm` | the same sum over \|noise\| |
//! | `marble` | `frequency` (1), `variation` (1), `octaves` (8), `gain`, `lacunarity`, `colors` | lerp(c0, c1, ½ + ½·sin(frequency·p_x + variation·turbulence(p))) |
//! | `wood` | `rings` (1), `variation` (1), `colors` | lerp(c0, c1, frac(rings·√(p_x² + p_z²) + variation·noise(p))) |
//! | `checker3d` | `size` (1), `colors` | c0 where ⌊p_x/s⌋+⌊p_y/s⌋+⌊p_z/s⌋ is even, else c1 |
//! | `checker` | `u` (8), `v` (8), `colors` | in uv: c0 where ⌊u·U⌋+⌊v·V⌋ is even, else c1 |
//!
//! p is the object-space point through the texture's transform, T⁻¹·p.

use std::path::PathBuf;

use crate::color::Rgb;
use crate::transform::Transform;

use super::SceneError;

/// One texture of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Its name in the scene (`[textures.NAME]`), or the image path for an image
    /// bound by path (a bare path in TOML, or an MTL `map_Kd`).
    pub name: String,
    /// What it is.
    pub kind: TextureKind,
    /// How a surface point becomes (u, v) for the kinds that are 2D (images and
    /// `checker`); `None` is the default: [`Mapping::Spherical`] on spheres,
    /// [`Mapping::Uv`] on everything else. Solid kinds have none.
    pub mapping: Option<Mapping>,
    /// Wrap of u and v for images; `None` is the default: repeat in u and clamp in v
    /// under the spherical mapping (an equirectangular map), repeat in both otherwise.
    pub wrap: Option<[Wrap; 2]>,
    /// The filter; `None` is the renderer's default ([`TextureFilter::Trilinear`]).
    /// A `--texture-filter` given on the command line overrides it.
    pub filter: Option<TextureFilter>,
    /// Pattern space → object space (or → uv space under the uv mapping): the texture
    /// is evaluated at transform⁻¹·p. `None` is the identity.
    pub transform: Option<Box<Transform>>,
    /// Where it was described, for messages when its image fails to load.
    pub origin: Origin,
}

impl Texture {
    /// Whether `self` and `other` describe the same texture (everything but the
    /// name and where they were written): two materials that bind the same image
    /// with the same options share one entry.
    #[must_use]
    pub fn same_as(&self, other: &Texture) -> bool {
        self.kind == other.kind
            && self.mapping == other.mapping
            && self.wrap == other.wrap
            && self.filter == other.filter
            && self.transform == other.transform
    }

    /// The mapping used on a sphere (`on_sphere`) or on any other shape.
    #[must_use]
    pub fn mapping_on(&self, on_sphere: bool) -> Mapping {
        self.mapping.unwrap_or(if on_sphere { Mapping::Spherical } else { Mapping::Uv })
    }

    /// The wrap of (u, v) under `mapping`.
    #[must_use]
    pub fn wrap_under(&self, mapping: Mapping) -> [Wrap; 2] {
        self.wrap.unwrap_or(match mapping {
            Mapping::Spherical => [Wrap::Repeat, Wrap::Clamp],
            _ => [Wrap::Repeat, Wrap::Repeat],
        })
    }
}

/// Where a texture was described: a file and 1-based line and column where known.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Origin {
    /// The scene or MTL file (`None` for the embedded scene or one built in code).
    pub file: Option<PathBuf>,
    /// 1-based line.
    pub line: Option<usize>,
    /// 1-based column.
    pub column: Option<usize>,
}

impl Origin {
    /// An error about this texture, at the place it was described.
    #[must_use]
    pub fn error(&self, message: impl Into<String>) -> SceneError {
        SceneError { file: self.file.clone(), line: self.line, column: self.column, message: message.into() }
    }
}

/// What a texture is.
#[derive(Clone, Debug, PartialEq)]
pub enum TextureKind {
    /// An image file (PNG 8/16-bit grey, grey+alpha, RGB, RGBA; OpenEXR).
    Image {
        /// The file, resolved (relative to the scene or MTL file; `@shared/…` expanded).
        path: PathBuf,
        /// How its samples become linear values.
        encoding: Encoding,
    },
    /// Perlin's improved noise, one octave.
    Noise {
        /// c0 and c1.
        colors: [Rgb; 2],
    },
    /// Fractional Brownian motion: a sum of noise octaves.
    Fbm {
        /// Octaves, gain, lacunarity.
        octaves: Octaves,
        /// c0 and c1.
        colors: [Rgb; 2],
    },
    /// Perlin's turbulence: a sum of |noise| octaves.
    Turbulence {
        /// Octaves, gain, lacunarity.
        octaves: Octaves,
        /// c0 and c1.
        colors: [Rgb; 2],
    },
    /// Marble: bands of sin(frequency·p_x) displaced by turbulence.
    Marble {
        /// Frequency of the bands along x.
        frequency: f32,
        /// How strongly turbulence displaces them.
        variation: f32,
        /// The turbulence's octaves.
        octaves: Octaves,
        /// c0 and c1.
        colors: [Rgb; 2],
    },
    /// Wood: rings around the y axis displaced by noise.
    Wood {
        /// Rings per unit of radius.
        rings: f32,
        /// How strongly noise displaces them.
        variation: f32,
        /// c0 and c1.
        colors: [Rgb; 2],
    },
    /// A 3D checkerboard of cubes of side `size`.
    Checker3d {
        /// The side of a cube.
        size: f32,
        /// c0 (even cells) and c1 (odd cells).
        colors: [Rgb; 2],
    },
    /// A 2D checkerboard in (u, v): `u` × `v` squares over the unit square.
    Checker {
        /// Squares along u per unit of u.
        u: f32,
        /// Squares along v per unit of v.
        v: f32,
        /// c0 (even squares) and c1 (odd squares).
        colors: [Rgb; 2],
    },
}

impl TextureKind {
    /// Whether it is a solid (3D) texture, a function of the point rather than of (u, v).
    #[must_use]
    pub fn is_solid(&self) -> bool {
        !matches!(self, TextureKind::Image { .. } | TextureKind::Checker { .. })
    }

    /// The kind's name as written in TOML (`image`, `noise`, …).
    #[must_use]
    pub fn keyword(&self) -> &'static str {
        match self {
            TextureKind::Image { .. } => "image",
            TextureKind::Noise { .. } => "noise",
            TextureKind::Fbm { .. } => "fbm",
            TextureKind::Turbulence { .. } => "turbulence",
            TextureKind::Marble { .. } => "marble",
            TextureKind::Wood { .. } => "wood",
            TextureKind::Checker3d { .. } => "checker3d",
            TextureKind::Checker { .. } => "checker",
        }
    }
}

/// The octave parameters of fBm, turbulence and marble.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Octaves {
    /// The number of octaves summed (at most; filtering may use fewer).
    pub octaves: u32,
    /// Weight ratio of one octave to the one before (ω, "gain").
    pub gain: f32,
    /// Frequency ratio of one octave to the one before (λ, "lacunarity"), > 1.
    pub lacunarity: f32,
}

impl Default for Octaves {
    /// 8 octaves (pbrt-v4's default), gain 0.5, lacunarity 2 (DESIGN).
    fn default() -> Self {
        Self { octaves: 8, gain: 0.5, lacunarity: 2.0 }
    }
}

/// The most octaves a texture may ask for: beyond this, lacunarity^i·p leaves the
/// range where f32 noise means anything.
pub const MAX_OCTAVES: u32 = 24;

/// How an image's samples become linear values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// The exact sRGB curve (IEC 61966-2-1) for PNG; EXR is linear whatever this says.
    #[default]
    Srgb,
    /// Taken as they are, scaled to [0, 1] (data: bump and height maps).
    Linear,
}

/// How a surface point becomes (u, v).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mapping {
    /// The surface's own (u, v): a mesh's interpolated `vt` (its barycentrics without
    /// them), a sphere's (φ/2π, θ/π), a cone's (angle/2π, height/h).
    Uv,
    /// DESIGN's sphere map about the sphere's centre (the origin on other shapes):
    /// u = 0.5 + atan2(q_x, q_z)/(2π), v = 1 − atan2(√(q_x² + q_z²), q_y)/π.
    Spherical,
    /// u = q_x, v = q_y of the point q in pattern space (orient it with `transform`).
    Planar,
    /// Around the y axis: u as the sphere map's, v = q_y.
    Cylindrical,
}

/// What a lookup outside [0, 1) does, per axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// Periodic: f(u + 1) = f(u) (Euclidean modulo).
    #[default]
    Repeat,
    /// The edge texel continues: f(u < 0) = f(0).
    Clamp,
    /// Reflected at every integer: f(−u) = f(u) = f(2 − u).
    Mirror,
}

/// How a texture is filtered over a sample's footprint; also the values of the
/// `--texture-filter` option.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum TextureFilter {
    /// The nearest texel of level 0; every noise octave.
    Nearest,
    /// Bilinear on level 0 and every noise octave: no filtering (the reference).
    Bilinear,
    /// Two mip levels chosen by the footprint's width, each bilinear, blended; noise
    /// octaves clamped by the footprint.
    #[default]
    Trilinear,
    /// Several trilinear taps along the footprint's long axis.
    Anisotropic,
}

impl TextureFilter {
    /// Whether this filter looks at the footprint at all (trilinear, anisotropic).
    #[must_use]
    pub fn uses_footprint(self) -> bool {
        matches!(self, TextureFilter::Trilinear | TextureFilter::Anisotropic)
    }
}

/// A material's textures: indices into [`Scene::textures`](super::Scene::textures).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TextureBindings {
    /// The texture that replaces the colour C.
    pub color: Option<u32>,
    /// The texture that replaces ks.
    pub ks: Option<u32>,
    /// The texture that replaces kr.
    pub kr: Option<u32>,
    /// A bump map: the shading normal perturbed by its gradient.
    pub bump: Option<Bump>,
}

impl TextureBindings {
    /// Whether no texture is bound.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.color.is_none() && self.ks.is_none() && self.kr.is_none() && self.bump.is_none()
    }

    /// Every bound texture index, with what it is bound to.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, u32)> {
        [("color", self.color), ("ks", self.ks), ("kr", self.kr), ("bump", self.bump.map(|b| b.texture))]
            .into_iter()
            .filter_map(|(what, t)| t.map(|t| (what, t)))
    }

    /// The same bindings with every index passed through `f` (when tables are merged).
    #[must_use]
    pub fn map(self, mut f: impl FnMut(u32) -> u32) -> Self {
        Self {
            color: self.color.map(&mut f),
            ks: self.ks.map(&mut f),
            kr: self.kr.map(&mut f),
            bump: self.bump.map(|b| Bump { texture: f(b.texture), ..b }),
        }
    }
}

/// A bump map binding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bump {
    /// Index of the height texture in [`Scene::textures`](super::Scene::textures).
    pub texture: u32,
    /// Height scale: the surface is displaced by scale × the texture's value.
    pub scale: f32,
}

/// Adds `texture` to `table` unless an entry that is [`Texture::same_as`] it is
/// there already; returns the index of the entry.
pub fn add_texture(table: &mut Vec<Texture>, texture: Texture) -> u32 {
    if let Some(i) = table.iter().position(|t| t.same_as(&texture)) {
        return i as u32;
    }
    table.push(texture);
    (table.len() - 1) as u32
}

/// Whether a texture reference in a scene looks like a file path rather than a
/// texture name: it has a path separator or an extension.
#[must_use]
pub fn looks_like_path(reference: &str) -> bool {
    reference.contains(['/', '\\']) || std::path::Path::new(reference).extension().is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(path: &str) -> Texture {
        Texture {
            name: path.into(),
            kind: TextureKind::Image { path: path.into(), encoding: Encoding::Srgb },
            mapping: None,
            wrap: None,
            filter: None,
            transform: None,
            origin: Origin::default(),
        }
    }

    #[test]
    fn a_texture_is_described_once() {
        let mut table = Vec::new();
        assert_eq!(add_texture(&mut table, image("a.png")), 0);
        assert_eq!(add_texture(&mut table, image("b.png")), 1);
        let again = Texture {
            name: "other name".into(),
            origin: Origin { line: Some(3), ..Origin::default() },
            ..image("a.png")
        };
        assert_eq!(add_texture(&mut table, again), 0, "same image, same options");
        let clamped = Texture { wrap: Some([Wrap::Clamp; 2]), ..image("a.png") };
        assert_eq!(add_texture(&mut table, clamped), 2, "other options: another texture");
        assert_eq!(table.len(), 3);
    }

    #[test]
    fn defaults_follow_the_shape_and_the_mapping() {
        let t = image("a.png");
        assert_eq!((t.mapping_on(true), t.mapping_on(false)), (Mapping::Spherical, Mapping::Uv));
        assert_eq!(t.wrap_under(Mapping::Spherical), [Wrap::Repeat, Wrap::Clamp]);
        assert_eq!(t.wrap_under(Mapping::Uv), [Wrap::Repeat, Wrap::Repeat]);
        let t = Texture { mapping: Some(Mapping::Planar), wrap: Some([Wrap::Mirror; 2]), ..t };
        assert_eq!((t.mapping_on(true), t.wrap_under(Mapping::Planar)), (Mapping::Planar, [Wrap::Mirror; 2]));
    }

    #[test]
    fn bindings_iterate_and_remap() {
        let b = TextureBindings {
            color: Some(1),
            kr: Some(2),
            bump: Some(Bump { texture: 3, scale: 0.5 }),
            ..Default::default()
        };
        assert_eq!(b.iter().collect::<Vec<_>>(), [("color", 1), ("kr", 2), ("bump", 3)]);
        let m = b.map(|i| i + 10);
        assert_eq!((m.color, m.ks, m.kr, m.bump), (Some(11), None, Some(12), Some(Bump { texture: 13, scale: 0.5 })));
        assert!(TextureBindings::default().is_empty() && !b.is_empty());
    }

    #[test]
    fn paths_and_names() {
        assert!(looks_like_path("earth.png") && looks_like_path("tex/wood") && looks_like_path("@shared/x.png"));
        assert!(!looks_like_path("stone") && !looks_like_path("globe_2"));
    }
}
