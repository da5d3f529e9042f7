//! A scene's textures, ready to evaluate: every image loaded and its pyramid built
//! once, every texture's filter, mapping, wrap and transform resolved.
//!
//! [`TextureSet::eval`] answers one [`TextureQuery`] — the object-space point and
//! its screen derivatives, the surface's (u, v) and theirs, and whether the surface
//! is a sphere — with the texture's linear RGB:
//!
//! * **solid kinds** (`noise`, `fbm`, `turbulence`, `marble`, `wood`, `checker3d`)
//!   are evaluated at p′ = T⁻¹·p (T the texture's transform), with footprint
//!   T⁻¹·∂p;
//! * **2D kinds** (`image`, `checker`) are looked up at the (u, v) of the texture's
//!   mapping ([`crate::mapping`]): `uv` takes the surface's (u, v) through T⁻¹ (as
//!   the point (u, v, 0)); `spherical`, `cylindrical` and `planar` map
//!   q = T⁻¹·(p − c), c the sphere's centre (the origin on other shapes).
//!
//! The filter is the command line's `--texture-filter` if given, else the texture's
//! own `filter`, else trilinear. `nearest` and `bilinear` ignore the footprint
//! (level 0, every noise octave: the unfiltered reference); `trilinear` and
//! `anisotropic` use it ([`crate::mipmap`], [`crate::noise`], and closed-form box
//! filtering for the checkers, [`crate::procedural`]). A constant texture — a
//! uniform image, or a procedural one whose two colours are equal — returns its
//! colour exactly whatever the filter and footprint.
//!
//! A scene without textures builds an empty set and pays nothing.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use common::color::Rgb;
use common::math::{Mat4, Vec2, Vec3};
use common::scene::texture::{Encoding, Mapping, Texture, TextureFilter, TextureKind};
use common::scene::{Scene, SceneError};

use crate::load;
use crate::mapping::{self, UvFootprint};
use crate::mipmap::MipMap;
use crate::noise::{self, Footprint};
use crate::procedural::{self, lerp};

/// Where and how a texture is looked up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureQuery {
    /// The point, in the object's space.
    pub p: Vec3,
    /// ∂p/∂x (one pixel to the right), in the object's space; 0 for none.
    pub dpdx: Vec3,
    /// ∂p/∂y (one pixel down), in the object's space; 0 for none.
    pub dpdy: Vec3,
    /// The surface's own (u, v) (a mesh's interpolated `vt`).
    pub uv: Vec2,
    /// ∂(u, v)/∂x.
    pub duvdx: Vec2,
    /// ∂(u, v)/∂y.
    pub duvdy: Vec2,
    /// The sphere's centre (object space) when the surface is a sphere: then the
    /// default mapping is spherical, about this centre.
    pub sphere_center: Option<Vec3>,
}

impl TextureQuery {
    /// A query at point `p` with surface coordinates `uv` and no footprint.
    #[must_use]
    pub fn at(p: Vec3, uv: Vec2) -> Self {
        Self { p, dpdx: Vec3::ZERO, dpdy: Vec3::ZERO, uv, duvdx: Vec2::ZERO, duvdy: Vec2::ZERO, sphere_center: None }
    }
}

/// What is evaluated.
#[derive(Clone, Debug)]
enum Source {
    Image(Arc<MipMap>),
    Procedural(TextureKind),
}

/// One texture, resolved.
#[derive(Clone, Debug)]
struct Entry {
    source: Source,
    /// The description (its mapping and wrap defaults depend on the shape).
    texture: Texture,
    filter: TextureFilter,
    /// T⁻¹: object (or uv) space → pattern space; `None` is the identity.
    pattern_from_object: Option<Mat4>,
}

/// The textures of a scene, loaded (module docs).
#[derive(Clone, Debug, Default)]
pub struct TextureSet {
    entries: Vec<Entry>,
    images: usize,
}

impl TextureSet {
    /// Loads and resolves every texture of `scene` (each image file once, whatever
    /// number of textures or materials use it); `filter` (the `--texture-filter`
    /// option) overrides every texture's own filter.
    ///
    /// # Errors
    /// An image that cannot be loaded, at the place the texture was described
    /// (scene or MTL file and line), naming the image file and what is wrong.
    pub fn new(scene: &Scene, filter: Option<TextureFilter>) -> Result<Self, SceneError> {
        let mut images: HashMap<(PathBuf, Encoding), Arc<MipMap>> = HashMap::new();
        let mut entries = Vec::with_capacity(scene.textures.len());
        for t in &scene.textures {
            let source = match &t.kind {
                TextureKind::Image { path, encoding } => {
                    let key = (path.clone(), *encoding);
                    let mip = match images.get(&key) {
                        Some(mip) => mip.clone(),
                        None => {
                            let image = load::load(path, *encoding)
                                .map_err(|e| t.origin.error(format!("texture `{}`: {e}", t.name)))?;
                            let mip = Arc::new(MipMap::new(image));
                            images.insert(key, mip.clone());
                            mip
                        }
                    };
                    Source::Image(mip)
                }
                kind => Source::Procedural(kind.clone()),
            };
            entries.push(Entry {
                source,
                texture: t.clone(),
                filter: filter.or(t.filter).unwrap_or_default(),
                pattern_from_object: t.transform.as_ref().map(|t| t.object_from_world),
            });
        }
        Ok(Self { entries, images: images.len() })
    }

    /// Whether the scene has no textures at all.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The number of textures (the length of the scene's table).
    #[must_use]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// The number of image files loaded.
    #[must_use]
    pub fn images_loaded(&self) -> usize {
        self.images
    }

    /// The filter texture `texture` is evaluated with.
    #[must_use]
    pub fn filter(&self, texture: u32) -> TextureFilter {
        self.entries[texture as usize].filter
    }

    /// Texture `texture` (an index into the scene's table) at `q`, linear RGB.
    #[must_use]
    pub fn eval(&self, texture: u32, q: &TextureQuery) -> Rgb {
        let e = &self.entries[texture as usize];
        let filtered = e.filter.uses_footprint();
        let point = |p: Vec3| e.pattern_from_object.map_or(p, |m| m.transform_point3(p));
        let vector =
            |v: Vec3| if filtered { e.pattern_from_object.map_or(v, |m| m.transform_vector3(v)) } else { Vec3::ZERO };
        let solid = || (point(q.p), Footprint { dpdx: vector(q.dpdx), dpdy: vector(q.dpdy) });
        let colors_at = |colors: &[Rgb; 2], t: f32| lerp(colors[0], colors[1], if t.is_finite() { t } else { 0.0 });
        match &e.source {
            Source::Procedural(kind) => match kind {
                TextureKind::Noise { colors } => {
                    let (p, f) = solid();
                    colors_at(colors, noise::filtered_noise(p, f))
                }
                TextureKind::Fbm { octaves: o, colors } => {
                    let (p, f) = solid();
                    colors_at(colors, noise::fbm(p, f, o.octaves, o.gain, o.lacunarity))
                }
                TextureKind::Turbulence { octaves: o, colors } => {
                    let (p, f) = solid();
                    colors_at(colors, noise::turbulence(p, f, o.octaves, o.gain, o.lacunarity))
                }
                TextureKind::Marble { frequency, variation, octaves, colors } => {
                    let (p, f) = solid();
                    procedural::marble(p, f, *frequency, *variation, octaves, *colors)
                }
                TextureKind::Wood { rings, variation, colors } => {
                    let (p, f) = solid();
                    procedural::wood(p, f, *rings, *variation, *colors)
                }
                TextureKind::Checker3d { size, colors } => {
                    let (p, f) = solid();
                    procedural::checker3d(p, f, *size, *colors)
                }
                TextureKind::Checker { u, v, colors } => {
                    let f = self.uv(e, q);
                    let cells = Vec2::new(*u, *v);
                    match e.filter {
                        TextureFilter::Nearest | TextureFilter::Bilinear => {
                            procedural::checker(f.uv, Vec2::ZERO, Vec2::ZERO, cells, *colors)
                        }
                        TextureFilter::Trilinear => procedural::checker(f.uv, f.duvdx, f.duvdy, cells, *colors),
                        TextureFilter::Anisotropic => {
                            procedural::checker_anisotropic(f.uv, f.duvdx, f.duvdy, cells, *colors)
                        }
                    }
                }
                TextureKind::Image { .. } => unreachable!("images are loaded"),
            },
            Source::Image(mip) => {
                let wrap = e.texture.wrap_under(e.texture.mapping_on(q.sphere_center.is_some()));
                let f = self.uv(e, q);
                mip.lookup(e.filter, f.uv, f.duvdx, f.duvdy, wrap)
            }
        }
    }

    /// The (u, v) footprint of a 2D texture at `q` under its mapping (module docs);
    /// without derivatives when its filter does not use them.
    fn uv(&self, e: &Entry, q: &TextureQuery) -> UvFootprint {
        let mapping = e.texture.mapping_on(q.sphere_center.is_some());
        let m = e.pattern_from_object;
        let point = |p: Vec3| m.map_or(p, |m| m.transform_point3(p));
        let vector = |v: Vec3| m.map_or(v, |m| m.transform_vector3(v));
        let filtered = e.filter.uses_footprint();
        let f = match mapping {
            Mapping::Uv => UvFootprint {
                uv: point(q.uv.extend(0.0)).truncate(),
                duvdx: vector(q.duvdx.extend(0.0)).truncate(),
                duvdy: vector(q.duvdy.extend(0.0)).truncate(),
            }
            .sanitized(),
            _ => {
                let p = point(q.p - q.sphere_center.unwrap_or(Vec3::ZERO));
                let (dx, dy) = (vector(q.dpdx), vector(q.dpdy));
                match mapping {
                    Mapping::Spherical => mapping::spherical(p, dx, dy),
                    Mapping::Cylindrical => mapping::cylindrical(p, dx, dy),
                    _ => mapping::planar(p, dx, dy),
                }
            }
        };
        if filtered { f } else { UvFootprint::at(f.uv) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use common::camera::CameraSpec;
    use common::image::Image;
    use common::math::DMat4;
    use common::scene::texture::{Octaves, Origin, Wrap};
    use common::scene::{RenderSettings, find_shared_scenes};
    use common::transform::Transform;

    fn texture(kind: TextureKind) -> Texture {
        Texture {
            name: "t".into(),
            kind,
            mapping: None,
            wrap: None,
            filter: None,
            transform: None,
            origin: Origin { file: Some("scene.toml".into()), line: Some(7), column: Some(1) },
        }
    }

    fn scene(textures: Vec<Texture>) -> Scene {
        Scene {
            source: None,
            camera: CameraSpec { eye: Vec3::Z, view: -Vec3::Z, up: Vec3::Y, fov_degrees: 40.0, distance: 1.0 },
            settings: RenderSettings::default(),
            background: Rgb::ZERO,
            ambient: Rgb::ONE,
            materials: Vec::new(),
            lights: Vec::new(),
            objects: Vec::new(),
            textures,
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rt-a7-set-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn image(path: &std::path::Path) -> TextureKind {
        TextureKind::Image { path: path.to_path_buf(), encoding: Encoding::Srgb }
    }

    const ALL: [TextureFilter; 4] =
        [TextureFilter::Nearest, TextureFilter::Bilinear, TextureFilter::Trilinear, TextureFilter::Anisotropic];

    /// Queries with footprints from tiny to huge, on spheres and not.
    fn queries() -> impl Iterator<Item = TextureQuery> {
        (0..400).map(|k| {
            let s = 10f32.powf(k as f32 / 60.0 - 4.0);
            let p = Vec3::new((k as f32 * 0.77).sin() * 3.0, k as f32 * 0.05 - 10.0, (k as f32 * 0.31).cos());
            TextureQuery {
                p,
                dpdx: Vec3::new(s, 0.2 * s, -0.1 * s),
                dpdy: Vec3::new(0.0, 0.3 * s, s),
                uv: p.truncate() * 0.3,
                duvdx: Vec2::new(s, -0.5 * s),
                duvdy: Vec2::new(0.1 * s, 2.0 * s),
                sphere_center: (k % 2 == 0).then_some(Vec3::new(0.5, -1.0, 0.0)),
            }
        })
    }

    #[test]
    fn constant_textures_return_their_colour_exactly_whatever_the_filter() {
        let c = Rgb::new(0.25, 0.5, 0.75);
        // A uniform image whose decoded texel is exactly c (written as EXR: linear).
        let path = scratch("uniform.exr");
        Image::filled(13, 7, c).write_exr(&path).unwrap();
        let o = Octaves { octaves: 6, gain: 0.5, lacunarity: 2.0 };
        let kinds = [
            image(&path),
            TextureKind::Noise { colors: [c; 2] },
            TextureKind::Fbm { octaves: o, colors: [c; 2] },
            TextureKind::Turbulence { octaves: o, colors: [c; 2] },
            TextureKind::Marble { frequency: 3.0, variation: 2.0, octaves: o, colors: [c; 2] },
            TextureKind::Wood { rings: 5.0, variation: 1.0, colors: [c; 2] },
            TextureKind::Checker3d { size: 0.3, colors: [c; 2] },
            TextureKind::Checker { u: 8.0, v: 4.0, colors: [c; 2] },
        ];
        let scale = Transform::new(DMat4::from_scale(common::math::DVec3::new(0.5, 2.0, 1.0))).unwrap();
        let mut textures: Vec<Texture> = kinds.iter().cloned().map(texture).collect();
        textures.extend(kinds.iter().cloned().map(|k| Texture { transform: Some(Box::new(scale)), ..texture(k) }));
        for filter in ALL {
            let set = TextureSet::new(&scene(textures.clone()), Some(filter)).unwrap();
            for q in queries() {
                for i in 0..set.len() {
                    assert_eq!(set.eval(i as u32, &q), c, "{filter:?} texture {i} at {q:?}");
                }
            }
        }
    }

    #[test]
    fn each_image_is_loaded_once_and_errors_name_the_texture_and_file() {
        let path = scratch("once.png");
        Image::filled(4, 4, Rgb::splat(0.5)).write_png(&path).unwrap();
        let textures = vec![
            texture(image(&path)),
            Texture { wrap: Some([Wrap::Clamp; 2]), ..texture(image(&path)) },
            Texture { filter: Some(TextureFilter::Nearest), ..texture(image(&path)) },
        ];
        let set = TextureSet::new(&scene(textures), None).unwrap();
        assert_eq!((set.len(), set.images_loaded()), (3, 1));
        assert_eq!((set.filter(0), set.filter(2)), (TextureFilter::Trilinear, TextureFilter::Nearest));
        let set = TextureSet::new(&scene(vec![texture(image(&path))]), Some(TextureFilter::Anisotropic)).unwrap();
        assert_eq!(set.filter(0), TextureFilter::Anisotropic, "the option overrides");
        assert!(TextureSet::new(&scene(Vec::new()), None).unwrap().is_empty());

        let bad = scratch("bad.png");
        std::fs::write(&bad, "not a png").unwrap();
        let e = TextureSet::new(&scene(vec![texture(image(&bad))]), None).unwrap_err();
        assert!(
            e.to_string().starts_with(&format!("scene.toml:7:1: texture `t`: {}: cannot decode", bad.display())),
            "{e}"
        );
    }

    #[test]
    fn solid_textures_follow_their_transform() {
        let o = Octaves::default();
        let kind = TextureKind::Marble { frequency: 2.0, variation: 1.0, octaves: o, colors: [Rgb::ZERO, Rgb::ONE] };
        let t = Transform::new(DMat4::from_translation(common::math::DVec3::new(5.0, 0.0, 0.0))).unwrap();
        let set = TextureSet::new(
            &scene(vec![texture(kind.clone()), Texture { transform: Some(Box::new(t)), ..texture(kind) }]),
            None,
        )
        .unwrap();
        for q in queries() {
            // On a grid of 1/64, so that p + 5 − 5 is p exactly.
            let q = TextureQuery { p: (q.p * 64.0).round() / 64.0, ..q };
            let moved = TextureQuery { p: q.p + Vec3::new(5.0, 0.0, 0.0), ..q };
            assert_eq!(set.eval(1, &moved), set.eval(0, &q), "the pattern moves with its transform");
        }
    }

    #[test]
    fn bilinear_is_the_unfiltered_reference() {
        let o = Octaves { octaves: 8, gain: 0.5, lacunarity: 2.0 };
        let kind = TextureKind::Fbm { octaves: o, colors: [Rgb::ZERO, Rgb::ONE] };
        let set = TextureSet::new(&scene(vec![texture(kind)]), Some(TextureFilter::Bilinear)).unwrap();
        let filtered = TextureSet::new(&scene(vec![texture(kind_fbm())]), None).unwrap();
        let mut differ = 0;
        for q in queries() {
            let full = noise::fbm(q.p, Footprint::NONE, 8, 0.5, 2.0);
            assert_eq!(set.eval(0, &q), Rgb::splat(full), "every octave");
            differ += usize::from(filtered.eval(0, &q) != Rgb::splat(full));
        }
        assert!(differ > 100, "trilinear clamps octaves on large footprints ({differ})");
    }

    fn kind_fbm() -> TextureKind {
        TextureKind::Fbm { octaves: Octaves { octaves: 8, gain: 0.5, lacunarity: 2.0 }, colors: [Rgb::ZERO, Rgb::ONE] }
    }

    #[test]
    fn mappings_and_their_defaults() {
        // A 4×2 image whose texels are their own coordinates.
        let path = scratch("coords.exr");
        let pixels = (0..8).map(|k| Rgb::new((k % 4) as f32, (k / 4) as f32, 0.0)).collect();
        Image::from_pixels(4, 2, pixels).write_exr(&path).unwrap();
        let textures = vec![
            Texture { filter: Some(TextureFilter::Nearest), ..texture(image(&path)) },
            Texture { filter: Some(TextureFilter::Nearest), mapping: Some(Mapping::Planar), ..texture(image(&path)) },
        ];
        let set = TextureSet::new(&scene(textures), None).unwrap();
        let centre = Vec3::new(1.0, 2.0, 3.0);
        // On a sphere the default is the sphere map about its centre: +z faces the
        // image centre, texel (2, 1) for nearest at (0.5, 0.5); the +y pole is row 0.
        let q = TextureQuery { sphere_center: Some(centre), ..TextureQuery::at(centre + Vec3::Z, Vec2::ZERO) };
        assert_eq!(set.eval(0, &q), Rgb::new(2.0, 1.0, 0.0));
        let q = TextureQuery { sphere_center: Some(centre), ..TextureQuery::at(centre + 0.5 * Vec3::Y, Vec2::ZERO) };
        assert_eq!(set.eval(0, &q).y, 0.0, "the north pole is row 0");
        // Elsewhere the surface's uv: (0.1, 0.9) is column 0, row 0.
        assert_eq!(set.eval(0, &TextureQuery::at(Vec3::ZERO, Vec2::new(0.1, 0.9))), Rgb::new(0.0, 0.0, 0.0));
        assert_eq!(set.eval(0, &TextureQuery::at(Vec3::ZERO, Vec2::new(0.8, 0.2))), Rgb::new(3.0, 1.0, 0.0));
        // Planar: (u, v) = (p_x, p_y), repeating.
        assert_eq!(set.eval(1, &TextureQuery::at(Vec3::new(2.3, -0.2, 9.0), Vec2::ZERO)), Rgb::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn spots_texture_is_looked_up_at_every_vt_under_repeat_and_clamp() {
        let Some(shared) = find_shared_scenes(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))) else {
            eprintln!(
                "skipping spots_texture_is_looked_up_at_every_vt: shared/scenes not found (set RT_SHARED_SCENES)"
            );
            return;
        };
        let spot = common::scene::load(&shared.join("obj/spot/spot_textured.obj"), &mut Vec::new()).unwrap();
        let common::scene::Shape::Mesh(mesh) = &spot.objects[0].shape else { unreachable!() };
        assert_eq!(spot.textures.len(), 1);
        let outside = mesh.uvs.iter().filter(|uv| uv.cmplt(Vec2::ZERO).any() || uv.cmpgt(Vec2::ONE).any()).count();
        assert!(outside > 0, "spot has vt outside [0, 1]");
        let mut textures = spot.textures.clone();
        textures.push(Texture { wrap: Some([Wrap::Clamp; 2]), ..spot.textures[0].clone() });
        let set = TextureSet::new(&scene(textures), None).unwrap();
        assert_eq!(set.images_loaded(), 1, "one file for both wraps");
        let d = Vec2::splat(1e-3);
        for &uv in &mesh.uvs {
            let q = TextureQuery { duvdx: d, duvdy: -d, ..TextureQuery::at(Vec3::ZERO, uv) };
            for t in 0..2 {
                let c = set.eval(t, &q);
                assert!(c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= 1.0, "{uv}: {c}");
            }
        }
    }

    #[test]
    fn the_earth_faces_plus_z_with_north_up() {
        let Some(shared) = find_shared_scenes(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))) else {
            eprintln!("skipping the_earth_faces_plus_z_with_north_up: shared/scenes not found (set RT_SHARED_SCENES)");
            return;
        };
        let path = shared.join("textures/earth_natural_earth_720x360.png");
        let set = TextureSet::new(&scene(vec![texture(image(&path))]), Some(TextureFilter::Bilinear)).unwrap();
        let on_sphere =
            |q: Vec3| set.eval(0, &TextureQuery { sphere_center: Some(Vec3::ZERO), ..TextureQuery::at(q, Vec2::ZERO) });
        // The top of the globe is the Arctic's blue, the bottom Antarctica's white.
        let (north, south) = (on_sphere(Vec3::Y), on_sphere(-Vec3::Y));
        assert!(north.z > north.x && north.z > 0.3 && south.min_element() > 0.7, "{north} {south}");
        // The seam at −z: continuous with repeat.
        let eps = 1e-5;
        let (a, b) = (on_sphere(Vec3::new(-eps, 0.2, -1.0)), on_sphere(Vec3::new(eps, 0.2, -1.0)));
        assert!((a - b).abs().max_element() < 1e-3, "{a} {b}");
        // Filtering on: no NaN anywhere on the sphere, poles and seam included.
        let filtered = TextureSet::new(&scene(vec![texture(image(&path))]), Some(TextureFilter::Anisotropic)).unwrap();
        for k in 0..2000 {
            let t = k as f32 * 0.618;
            let q = Vec3::new(t.sin() * (t * 0.1).cos(), (t * 0.1).sin(), t.cos() * (t * 0.1).cos());
            let d = 0.01 * Vec3::new(1.0, 0.5, -0.25);
            let query = TextureQuery {
                dpdx: d,
                dpdy: d.cross(q),
                sphere_center: Some(Vec3::ZERO),
                ..TextureQuery::at(q, Vec2::ZERO)
            };
            assert!(filtered.eval(0, &query).is_finite(), "{q}");
        }
        for pole in [Vec3::Y, -Vec3::Y] {
            let query = TextureQuery {
                dpdx: Vec3::X * 0.01,
                dpdy: Vec3::Z * 0.01,
                sphere_center: Some(Vec3::ZERO),
                ..TextureQuery::at(pole, Vec2::ZERO)
            };
            assert!(filtered.eval(0, &query).is_finite());
        }
    }
}
