//! The `[textures.NAME]` tables of a TOML scene and the materials' texture keys
//! (syntax in [`crate::scene::texture`]).
//!
//! A table holds `image = "path"` or exactly one procedural kind (an inline table of
//! its parameters, `{}` for all defaults), and optionally `mapping`, `wrap`,
//! `filter`, `encoding` (images: `srgb` or `linear`) and `transform`. Keys that mean
//! nothing for the kind (a `wrap` on a marble) are errors rather than silently
//! ignored. A material binds by name: `texture` (C), `ks_texture`, `kr_texture`
//! and `bump = { texture, scale }`; a reference that names no texture but looks
//! like a file path (it has a `/` or an extension) is an image, decoded as sRGB for
//! C, ks and kr and as linear data for a bump.

use std::fmt;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

use super::{Real, RgbSpec, TransformStep, resolve, transform};
use crate::color::Rgb;
use crate::scene::SceneError;
use crate::scene::texture::{
    Encoding, MAX_OCTAVES, Mapping, Octaves, Origin, Texture, TextureFilter, TextureKind, Wrap,
};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTexture {
    image: Option<Spanned<String>>,
    noise: Option<RawNoise>,
    fbm: Option<RawFbm>,
    turbulence: Option<RawFbm>,
    marble: Option<RawMarble>,
    wood: Option<RawWood>,
    checker3d: Option<RawChecker3d>,
    checker: Option<RawChecker>,
    mapping: Option<Spanned<MappingSpec>>,
    wrap: Option<Spanned<WrapSpec>>,
    filter: Option<FilterSpec>,
    encoding: Option<Spanned<EncodingSpec>>,
    transform: Option<Spanned<Vec<TransformStep>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNoise {
    colors: Option<[RgbSpec; 2]>,
}

// (The octave keys are repeated rather than flattened: serde's `flatten` loses spans.)
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFbm {
    octaves: Option<Spanned<u32>>,
    gain: Option<Real>,
    lacunarity: Option<Spanned<Real>>,
    colors: Option<[RgbSpec; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMarble {
    frequency: Option<Real>,
    variation: Option<Real>,
    octaves: Option<Spanned<u32>>,
    gain: Option<Real>,
    lacunarity: Option<Spanned<Real>>,
    colors: Option<[RgbSpec; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWood {
    rings: Option<Real>,
    variation: Option<Real>,
    colors: Option<[RgbSpec; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChecker3d {
    size: Option<Spanned<Real>>,
    colors: Option<[RgbSpec; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChecker {
    u: Option<Spanned<Real>>,
    v: Option<Spanned<Real>>,
    colors: Option<[RgbSpec; 2]>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum MappingSpec {
    Uv,
    Spherical,
    Planar,
    Cylindrical,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum WrapName {
    Repeat,
    Clamp,
    Mirror,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum FilterSpec {
    Nearest,
    Bilinear,
    Trilinear,
    Anisotropic,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum EncodingSpec {
    Srgb,
    Linear,
}

/// `wrap`: one mode for both axes, or `[u, v]`.
struct WrapSpec([Wrap; 2]);

impl From<WrapName> for Wrap {
    fn from(w: WrapName) -> Self {
        match w {
            WrapName::Repeat => Wrap::Repeat,
            WrapName::Clamp => Wrap::Clamp,
            WrapName::Mirror => Wrap::Mirror,
        }
    }
}

impl<'de> Deserialize<'de> for WrapSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = WrapSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("`repeat`, `clamp` or `mirror`, or an array of two of them (u, v)")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<WrapSpec, E> {
                let w = WrapName::deserialize(de::value::StrDeserializer::<E>::new(s))?;
                Ok(WrapSpec([w.into(); 2]))
            }
            fn visit_seq<S: SeqAccess<'de>>(self, mut seq: S) -> Result<WrapSpec, S::Error> {
                let u: WrapName = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let v: WrapName = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(WrapSpec([u.into(), v.into()]))
            }
        }
        d.deserialize_any(V)
    }
}

/// A material's `bump = { texture, scale }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBump {
    pub(super) texture: Spanned<String>,
    pub(super) scale: Option<Real>,
}

/// The default colours of the procedural kinds: c0 black, c1 white.
const BLACK_WHITE: [Rgb; 2] = [Rgb::ZERO, Rgb::ONE];

fn colors(c: Option<[RgbSpec; 2]>) -> [Rgb; 2] {
    c.map_or(BLACK_WHITE, |[a, b]| [a.0, b.0])
}

/// Builds the texture `name` of the table `raw`; `dir` is the scene's folder, `at`
/// turns a span into an error at its place.
pub(super) fn texture<F: Fn(Range<usize>, String) -> SceneError>(
    name: &str,
    raw: &Spanned<RawTexture>,
    dir: &Path,
    at: &F,
) -> Result<Texture, SceneError> {
    let t = raw.get_ref();
    let table = || raw.span();
    let kinds = [
        ("image", t.image.is_some()),
        ("noise", t.noise.is_some()),
        ("fbm", t.fbm.is_some()),
        ("turbulence", t.turbulence.is_some()),
        ("marble", t.marble.is_some()),
        ("wood", t.wood.is_some()),
        ("checker3d", t.checker3d.is_some()),
        ("checker", t.checker.is_some()),
    ];
    let given: Vec<&str> = kinds.iter().filter(|k| k.1).map(|k| k.0).collect();
    if given.len() != 1 {
        let what = if given.is_empty() {
            "has no kind".to_string()
        } else {
            format!(
                "has more than one kind ({})",
                given.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")
            )
        };
        return Err(at(
            table(),
            format!(
                "texture `{name}` {what}: give exactly one of `image`, `noise`, `fbm`, `turbulence`, `marble`, `wood`, `checker3d`, `checker`"
            ),
        ));
    }
    let kind = if let Some(file) = &t.image {
        let path = resolve(file.get_ref(), dir).map_err(|m| at(file.span(), m))?;
        if !path.is_file() {
            return Err(at(file.span(), format!("texture image `{}` not found", path.display())));
        }
        let encoding = match t.encoding.as_ref().map(Spanned::get_ref) {
            None | Some(EncodingSpec::Srgb) => Encoding::Srgb,
            Some(EncodingSpec::Linear) => Encoding::Linear,
        };
        TextureKind::Image { path, encoding }
    } else if let Some(n) = &t.noise {
        TextureKind::Noise { colors: colors(n.colors) }
    } else if let Some(f) = &t.fbm {
        TextureKind::Fbm {
            octaves: octaves(f.octaves.as_ref(), f.gain, f.lacunarity.as_ref(), at)?,
            colors: colors(f.colors),
        }
    } else if let Some(f) = &t.turbulence {
        TextureKind::Turbulence {
            octaves: octaves(f.octaves.as_ref(), f.gain, f.lacunarity.as_ref(), at)?,
            colors: colors(f.colors),
        }
    } else if let Some(m) = &t.marble {
        TextureKind::Marble {
            frequency: m.frequency.map_or(1.0, |r| r.0),
            variation: m.variation.map_or(1.0, |r| r.0),
            octaves: octaves(m.octaves.as_ref(), m.gain, m.lacunarity.as_ref(), at)?,
            colors: colors(m.colors),
        }
    } else if let Some(w) = &t.wood {
        TextureKind::Wood {
            rings: w.rings.map_or(1.0, |r| r.0),
            variation: w.variation.map_or(1.0, |r| r.0),
            colors: colors(w.colors),
        }
    } else if let Some(c) = &t.checker3d {
        TextureKind::Checker3d { size: positive(c.size.as_ref(), 1.0, "checker3d size", at)?, colors: colors(c.colors) }
    } else if let Some(c) = &t.checker {
        TextureKind::Checker {
            u: positive(c.u.as_ref(), 8.0, "checker u", at)?,
            v: positive(c.v.as_ref(), 8.0, "checker v", at)?,
            colors: colors(c.colors),
        }
    } else {
        unreachable!("exactly one kind was checked above")
    };
    let keyword = kind.keyword();
    let pointless = |span: Range<usize>, key: &str, why: &str| {
        Err(at(span, format!("texture `{name}`: `{key}` means nothing for a `{keyword}` texture ({why})")))
    };
    let image = matches!(kind, TextureKind::Image { .. });
    if let Some(m) = t.mapping.as_ref().filter(|_| kind.is_solid()) {
        return pointless(m.span(), "mapping", "a solid texture is a function of the 3D point");
    }
    if let Some(w) = t.wrap.as_ref().filter(|_| !image) {
        return pointless(w.span(), "wrap", "only images are wrapped");
    }
    if let Some(e) = t.encoding.as_ref().filter(|_| !image) {
        return pointless(e.span(), "encoding", "only images are decoded");
    }
    let origin = at(table(), String::new());
    Ok(Texture {
        name: name.to_string(),
        kind,
        mapping: t.mapping.as_ref().map(|m| match m.get_ref() {
            MappingSpec::Uv => Mapping::Uv,
            MappingSpec::Spherical => Mapping::Spherical,
            MappingSpec::Planar => Mapping::Planar,
            MappingSpec::Cylindrical => Mapping::Cylindrical,
        }),
        wrap: t.wrap.as_ref().map(|w| w.get_ref().0),
        filter: t.filter.map(|f| match f {
            FilterSpec::Nearest => TextureFilter::Nearest,
            FilterSpec::Bilinear => TextureFilter::Bilinear,
            FilterSpec::Trilinear => TextureFilter::Trilinear,
            FilterSpec::Anisotropic => TextureFilter::Anisotropic,
        }),
        transform: t.transform.as_ref().map(|steps| transform(steps, at)).transpose()?.flatten().map(Box::new),
        origin: Origin { file: origin.file, line: origin.line, column: origin.column },
    })
}

/// The octave parameters, checked: 1 to [`MAX_OCTAVES`] octaves, lacunarity > 1.
fn octaves<F: Fn(Range<usize>, String) -> SceneError>(
    octaves: Option<&Spanned<u32>>,
    gain: Option<Real>,
    lacunarity: Option<&Spanned<Real>>,
    at: &F,
) -> Result<Octaves, SceneError> {
    let d = Octaves::default();
    let octaves = match octaves {
        None => d.octaves,
        Some(o) => {
            let n = *o.get_ref();
            if !(1..=MAX_OCTAVES).contains(&n) {
                return Err(at(o.span(), format!("octaves must be between 1 and {MAX_OCTAVES}, not {n}")));
            }
            n
        }
    };
    let lacunarity = match lacunarity {
        None => d.lacunarity,
        Some(l) if l.get_ref().0 > 1.0 => l.get_ref().0,
        Some(l) => return Err(at(l.span(), format!("lacunarity must be more than 1, not {}", l.get_ref().0))),
    };
    Ok(Octaves { octaves, gain: gain.map_or(d.gain, |g| g.0), lacunarity })
}

/// A positive parameter, or its default.
fn positive<F: Fn(Range<usize>, String) -> SceneError>(
    raw: Option<&Spanned<Real>>,
    default: f32,
    what: &str,
    at: &F,
) -> Result<f32, SceneError> {
    match raw {
        None => Ok(default),
        Some(r) if r.get_ref().0 > 0.0 => Ok(r.get_ref().0),
        Some(r) => Err(at(r.span(), format!("{what} must be positive, not {}", r.get_ref().0))),
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::super::parse;
    use crate::math::Vec3;
    use crate::scene::summary::SceneSummary;
    use crate::scene::texture::{Bump, Encoding, Mapping, Octaves, TextureFilter, TextureKind, Wrap};
    use crate::scene::{Scene, SceneError, find_shared_scenes};

    const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 45\n";

    /// A scratch folder holding a 2×2 PNG `tex.png`, and the path of a scene file in it.
    fn scratch(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rt-toml-tex-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        crate::image::Image::filled(2, 2, Vec3::splat(0.5)).write_png(dir.join("tex.png")).unwrap();
        dir.join("scene.toml")
    }

    fn parse_in(test: &str, text: &str, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
        parse(text, Some(&scratch(test)), warnings)
    }

    fn ok(test: &str, text: &str) -> Scene {
        parse_in(test, text, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"))
    }

    fn err(test: &str, text: &str) -> SceneError {
        parse_in(test, text, &mut Vec::new()).expect_err("an error")
    }

    #[test]
    fn the_pinned_syntax_reads() {
        let scene = ok(
            "pinned",
            &format!(
                "{CAMERA}\n[textures.stone]\n\
                 marble = {{ frequency = 2.0, variation = 3.0, octaves = 5, colors = [[0.9, 0.9, 0.85], [0.2, 0.2, 0.3]] }}\n\
                 transform = [{{ scale = 0.5 }}]\n\
                 [textures.globe]\nimage = \"tex.png\"\nmapping = \"spherical\"\nwrap = [\"repeat\", \"clamp\"]\nfilter = \"trilinear\"\n\
                 [materials.rock]\ncolor = [0.5, 0.5, 0.5]\ntexture = \"stone\"\n\
                 [materials.earth]\ntexture = \"globe\"\nks_texture = \"stone\"\nkr_texture = \"tex.png\"\n\
                 bump = {{ texture = \"stone\", scale = 0.25 }}\n\
                 [[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\nmaterial = \"rock\"\n\
                 [[objects]]\nsphere = {{ center = [2, 0, 0], radius = 1 }}\nmaterial = \"earth\"\n"
            ),
        );
        // Named textures in name order (globe, stone), then the image bound by path.
        let names: Vec<&str> = scene.textures.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["globe", "stone", "tex.png"]);
        let [globe, stone, by_path] = &scene.textures[..] else { unreachable!() };
        assert_eq!(
            stone.kind,
            TextureKind::Marble {
                frequency: 2.0,
                variation: 3.0,
                octaves: Octaves { octaves: 5, gain: 0.5, lacunarity: 2.0 },
                colors: [Vec3::new(0.9, 0.9, 0.85), Vec3::new(0.2, 0.2, 0.3)],
            }
        );
        let t = stone.transform.as_ref().unwrap();
        assert_eq!(t.object_from_world.transform_point3(Vec3::ONE), Vec3::splat(2.0), "evaluated at T⁻¹·p");
        assert_eq!((stone.origin.line, stone.origin.column), (Some(6), Some(1)));
        let dir = scratch("pinned").parent().unwrap().to_path_buf();
        assert_eq!(globe.kind, TextureKind::Image { path: dir.join("tex.png"), encoding: Encoding::Srgb });
        assert_eq!(
            (globe.mapping, globe.wrap, globe.filter),
            (Some(Mapping::Spherical), Some([Wrap::Repeat, Wrap::Clamp]), Some(TextureFilter::Trilinear))
        );
        assert_eq!((by_path.mapping, by_path.wrap, by_path.filter), (None, None, None));
        let material = |name: &str| scene.materials.iter().find(|m| m.name == name).unwrap();
        let rock = material("rock");
        assert_eq!((rock.color, rock.textures.color, rock.textures.ks), (Vec3::splat(0.5), Some(1), None));
        let earth = material("earth").textures;
        assert_eq!((earth.color, earth.ks, earth.kr), (Some(0), Some(1), Some(2)));
        assert_eq!(earth.bump, Some(Bump { texture: 1, scale: 0.25 }));
        assert_eq!(SceneSummary::of(&scene).materials.textured, 2);
    }

    #[test]
    fn procedural_defaults() {
        let scene = ok(
            "defaults",
            &format!(
                "{CAMERA}\n[textures.a]\nfbm = {{}}\n[textures.b]\nturbulence = {{ gain = 0.25, lacunarity = 3 }}\n\
                 [textures.c]\nchecker = {{}}\n[textures.d]\nchecker3d = {{ size = 0.5 }}\n[textures.e]\nwood = {{}}\n\
                 [textures.f]\nnoise = {{}}\n"
            ),
        );
        let kinds: Vec<&TextureKind> = scene.textures.iter().map(|t| &t.kind).collect();
        let bw = [Vec3::ZERO, Vec3::ONE];
        assert_eq!(
            *kinds[0],
            TextureKind::Fbm { octaves: Octaves { octaves: 8, gain: 0.5, lacunarity: 2.0 }, colors: bw }
        );
        assert_eq!(
            *kinds[1],
            TextureKind::Turbulence { octaves: Octaves { octaves: 8, gain: 0.25, lacunarity: 3.0 }, colors: bw }
        );
        assert_eq!(*kinds[2], TextureKind::Checker { u: 8.0, v: 8.0, colors: bw });
        assert_eq!(*kinds[3], TextureKind::Checker3d { size: 0.5, colors: bw });
        assert_eq!(*kinds[4], TextureKind::Wood { rings: 1.0, variation: 1.0, colors: bw });
        assert_eq!(*kinds[5], TextureKind::Noise { colors: bw });
        assert_eq!(SceneSummary::of(&scene).materials.textured, 0, "textures no material binds");
    }

    #[test]
    fn one_image_bound_by_many_materials_is_one_texture() {
        let scene = ok(
            "shared",
            &format!(
                "{CAMERA}\n[materials.a]\ntexture = \"tex.png\"\n[materials.b]\ntexture = \"./tex.png\"\n\
                 [materials.c]\ntexture = \"tex.png\"\n[materials.d]\nbump = {{ texture = \"tex.png\" }}\n"
            ),
        );
        // `./tex.png` is the same path; a bump is decoded as data, so it is another texture.
        let kinds: Vec<(&str, Encoding)> = scene
            .textures
            .iter()
            .map(|t| match &t.kind {
                TextureKind::Image { encoding, .. } => (t.name.as_str(), *encoding),
                _ => unreachable!(),
            })
            .collect();
        assert_eq!(kinds, [("tex.png", Encoding::Srgb), ("tex.png", Encoding::Linear)]);
        let colors: Vec<Option<u32>> = scene.materials.iter().map(|m| m.textures.color).collect();
        assert_eq!(colors, [Some(0), Some(0), Some(0), None]);
        assert_eq!(scene.materials[3].textures.bump, Some(Bump { texture: 1, scale: 1.0 }));
    }

    #[test]
    fn errors_name_their_line_and_column() {
        let cases: &[(&str, (usize, usize), &str)] = &[
            (
                "[textures.stone]\nmarble = {}\n[materials.m]\ntexture = \"stnoe\"\n",
                (9, 11),
                "unknown texture `stnoe`; did you mean `stone`? (a texture is a [textures.NAME] table, or an image file path)",
            ),
            ("[materials.m]\nkr_texture = \"nothing\"\n", (7, 14), "unknown texture `nothing` (a texture is"),
            ("[materials.m]\ntexture = \"gone.png\"\n", (7, 11), "gone.png` not found"),
            ("[materials.m]\nbump = { scale = 2 }\n", (7, 8), "missing field `texture`"),
            (
                "[textures.t]\nwrap = \"clamp\"\n",
                (6, 1),
                "texture `t` has no kind: give exactly one of `image`, `noise`",
            ),
            ("[textures.t]\nnoise = {}\nfbm = {}\n", (6, 1), "texture `t` has more than one kind (`noise`, `fbm`)"),
            ("[textures.t]\nimage = \"missing.png\"\n", (7, 9), "missing.png` not found"),
            (
                "[textures.t]\nmarble = {}\nwrap = \"clamp\"\n",
                (8, 8),
                "texture `t`: `wrap` means nothing for a `marble` texture (only images are wrapped)",
            ),
            (
                "[textures.t]\nwood = {}\nmapping = \"uv\"\n",
                (8, 11),
                "`mapping` means nothing for a `wood` texture (a solid texture is a function of the 3D point)",
            ),
            (
                "[textures.t]\nchecker = {}\nencoding = \"linear\"\n",
                (8, 12),
                "`encoding` means nothing for a `checker`",
            ),
            ("[textures.t]\nimage = \"tex.png\"\nwrap = \"clam\"\n", (8, 8), "unknown variant `clam`"),
            ("[textures.t]\nimage = \"tex.png\"\nwrap = [\"clamp\"]\n", (8, 8), "invalid length 1"),
            ("[textures.t]\nimage = \"tex.png\"\nfilter = \"ewa\"\n", (8, 10), "unknown variant `ewa`"),
            ("[textures.t]\nfbm = { octaves = 0 }\n", (7, 19), "octaves must be between 1 and 24, not 0"),
            ("[textures.t]\nfbm = { lacunarity = 1 }\n", (7, 22), "lacunarity must be more than 1, not 1"),
            (
                "[textures.t]\nfbm = { gian = 0.4 }\n",
                (7, 9),
                "unknown field `gian`, expected one of `octaves`, `gain`, `lacunarity`, `colors`; did you mean `gain`?",
            ),
            ("[textures.t]\nchecker3d = { size = -1 }\n", (7, 22), "checker3d size must be positive, not -1"),
            ("[textures.t]\nchecker = { u = 0 }\n", (7, 17), "checker u must be positive, not 0"),
            ("[textures.t]\nwood = { colors = [[1, 1, 1]] }\n", (7, 19), "invalid length 1"),
            ("[textures.t]\nnoise = {}\ntransform = [{ scale = 0 }]\n", (8, 13), "transform is singular"),
        ];
        for (k, (text, (line, column), message)) in cases.iter().enumerate() {
            let e = err(&format!("e{k}"), &format!("{CAMERA}\n{text}"));
            assert!(e.message.contains(message), "case {k}: `{e}` should contain `{message}`");
            assert_eq!((e.line, e.column), (Some(*line), Some(*column)), "case {k}: {e}");
            assert!(e.file.as_ref().unwrap().ends_with("scene.toml"), "{e}");
        }
    }

    #[test]
    fn a_uv_texture_on_a_mesh_without_uvs_warns() {
        let dir = scratch("nouv").parent().unwrap().to_path_buf();
        std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let text = format!(
            "{CAMERA}\n[textures.t]\nimage = \"tex.png\"\n[textures.p]\nimage = \"tex.png\"\nmapping = \"planar\"\n\
             [materials.m]\ntexture = \"t\"\n[materials.q]\ntexture = \"p\"\n\
             [[objects]]\nmesh = {{ file = \"tri.obj\" }}\nmaterial = \"m\"\n\
             [[objects]]\nmesh = {{ file = \"tri.obj\" }}\nmaterial = \"q\"\n"
        );
        let mut warnings = Vec::new();
        parse_in("nouv", &text, &mut warnings).unwrap();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].contains("scene.toml:15:1: mesh `"), "{warnings:?}");
        assert!(
            warnings[0].ends_with("has no texture coordinates (vt), but material `m` maps texture `t` (color) by uv; give the texture a `mapping`"),
            "{warnings:?}"
        );
    }

    #[test]
    fn spot_brings_its_map_kd() {
        let Some(shared) = find_shared_scenes(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))) else {
            eprintln!("skipping spot_brings_its_map_kd: shared/scenes not found (set RT_SHARED_SCENES)");
            return;
        };
        let text = format!(
            "{CAMERA}\n[[objects]]\nmesh = {{ file = \"@shared/obj/spot/spot_textured.obj\" }}\n\
             [[objects]]\nmesh = {{ file = \"@shared/obj/spot/spot_textured.obj\" }}\ntransform = [{{ translate = [2, 0, 0] }}]\n"
        );
        // The scene "file" is in the project, so that `@shared` is found beside it.
        let mut warnings = Vec::new();
        let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("virtual-scene.toml");
        let scene = parse(&text, Some(&here), &mut warnings).unwrap_or_else(|e| panic!("{e}"));
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(scene.textures.len(), 1, "the mesh (and its texture) is loaded once");
        let spot = shared.join("obj/spot");
        assert_eq!(
            scene.textures[0].kind,
            TextureKind::Image { path: spot.join("spot_texture.png"), encoding: Encoding::Srgb }
        );
        assert_eq!(scene.textures[0].origin.line, Some(9), "spot.mtl's map_Kd line");
        let m = scene.materials.iter().find(|m| m.name == "spot_textured:spot").unwrap();
        assert_eq!(m.textures.color, Some(0));
        assert_eq!(SceneSummary::of(&scene).materials.textured, 1);
    }
}
