//! Eric Haines' Neutral File Format (NFF), the format of the Standard Procedural
//! Databases (`shared/scenes/spd/NFF.md` describes it in full).
//!
//! ```text
//! b 0.078 0.361 0.753                  background colour
//! v                                    viewpoint: from, at, up, angle, hither, resolution
//! from 2.1 1.3 1.7
//! at 0 0 0
//! up 0 0 1
//! angle 45                             degrees, between the outer pixel centres
//! hither 0.01                          (ignored)
//! resolution 512 512
//! l 4 3 2                              a point light; `l x y z r g b` gives it a colour
//! f 1 0.75 0.33 0.8 0 100000 0 0       colour, Kd, Ks, Shine, T, ior: applies to what follows
//! s 0 0 0.5 0.5                        sphere: centre, radius
//! c 0 0 0 0.2  0 0 1 0.1               open cone: base, base radius, apex, apex radius
//! p 3                                  polygon (may be concave), counter-clockwise from the front
//! 0 0 0
//! 1 0 0
//! 0 1 0
//! pp 3                                 polygon with a normal at each vertex
//! 0 0 0 0 0 1
//! 1 0 0 0 0 1
//! 0 1 0 0 0 1
//! # a comment, to the end of the line
//! ```
//!
//! The file is read as a stream of whitespace-separated tokens, not of lines (the SPD
//! generators write `c` on one line, the spec on three): each keyword says how many
//! numbers follow it, and `p`/`pp` say how many vertices. The spec puts `v` and the
//! lights first; this reader takes the commands in any order.
//!
//! How NFF maps onto the [`Scene`] (DESIGN §3):
//!
//! | NFF | scene |
//! |---|---|
//! | `v` from, at, up, angle, resolution | camera: eye = from, view = at − from, up, fov = angle, distance 1 |
//! | `b r g b` | background (black without one) |
//! | `l x y z` | point light, white √N/(2N) for the file's N lights, attenuation (1, 0, 0) |
//! | `l x y z r g b` | point light of colour (r, g, b), as it is |
//! | (the lights) | ambient: white √N/(2N), or 0.5 without lights |
//! | `f r g b Kd Ks Shine T ior` | `f1`, `f2`, …: C = (r, g, b), kd = ka = Kd, ks = kr = Ks, n = Shine, kt = T |
//! | `s` | [`Shape::Sphere`] |
//! | `c` | [`Shape::Cone`] without caps |
//! | `p n` | a flat [`Mesh`] of the polygon cut into triangles by [`polygon::triangulate`] |
//! | `pp n` | a smooth [`Mesh`] with the (normalised) vertex normals |
//!
//! Identical `f` lines share one material. `ior` counts only where T > 0, and an ior ≤ 0
//! there means 1; opaque materials get 1 (the SPD files write `ior 0` on them). A
//! negative radius (NFF: visible from inside only) makes the sphere or cone face
//! inwards ([`Object::inside_out`], which decides inside and outside for refraction),
//! with a note: every surface here is shaded two-sided anyway.
//!
//! Each primitive is one object, in file order. Geometry before the first `f` gets a
//! white diffuse material (with one warning). Zero-area triangles are dropped, and a
//! polygon with none left is left out; one warning counts them. Every error names the
//! line: an unknown command, a missing, malformed or non-finite number (`nan`, `inf`),
//! a count that is not a whole number, a polygon of fewer than 3 vertices, a cone
//! whose base is its apex, a file that ends inside a command, and an impossible camera.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use super::{
    Light, Material, Mesh, NormalMode, Object, RenderSettings, Scene, SceneError, Shape, TextureBindings, polygon,
};
use crate::camera::{Camera, CameraSpec};
use crate::color::Rgb;
use crate::math::Vec3;

/// Reads the NFF file at `path`; see the [module documentation](self).
///
/// # Errors
/// A [`SceneError`] naming the file and line of the first problem.
pub fn load(path: &Path, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| SceneError::in_file(path, format!("cannot read scene: {e}")))?;
    parse(&text, path, warnings)
}

/// Builds the scene in the NFF `text`; `path` names it in messages, in
/// [`Scene::source`] and in each [`Mesh::source`]. What is adapted (negative radii,
/// zero-area faces, a missing `f`) is reported in `warnings`.
///
/// # Errors
/// A [`SceneError`] naming the line of the first problem.
pub fn parse(text: &str, path: &Path, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
    let tokens = text
        .lines()
        .enumerate()
        .flat_map(|(i, line)| {
            let line_no = i + 1;
            let code = line.find('#').map_or(line, |c| &line[..c]);
            code.split_ascii_whitespace().map(move |text| Token { text, line: line_no })
        })
        .collect();
    let mut reader = Reader {
        tokens,
        pos: 0,
        path,
        view: None,
        background: Rgb::ZERO,
        lights: Vec::new(),
        materials: Vec::new(),
        material_index: HashMap::new(),
        current: None,
        objects: Vec::new(),
        notes: Notes::default(),
    };
    reader.read_all(warnings)?;
    reader.finish(warnings)
}

/// One word of the file and the line it is on.
#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

/// The command being read (its keyword and line), for messages.
#[derive(Clone, Copy)]
struct Entity<'a> {
    keyword: &'a str,
    line: usize,
}

/// The camera of a `v` command.
struct View {
    line: usize,
    spec: CameraSpec,
    width: u32,
    height: u32,
}

/// What the reader adapts, for one warning each: (first line, count).
#[derive(Default)]
struct Notes {
    default_material: Option<usize>,
    negative_spheres: Option<(usize, usize)>,
    negative_cones: Option<(usize, usize)>,
    dropped_triangles: usize,
    skipped_polygons: usize,
}

struct Reader<'a> {
    tokens: Vec<Token<'a>>,
    pos: usize,
    path: &'a Path,
    view: Option<View>,
    background: Rgb,
    /// Position and colour (if given) of each `l`.
    lights: Vec<(Vec3, Option<Rgb>)>,
    materials: Vec<Material>,
    /// Material index by the bits of its NFF numbers (as used), to share identical `f`s.
    material_index: HashMap<[u32; 8], u32>,
    /// The material of the last `f`, if any yet.
    current: Option<u32>,
    objects: Vec<Object>,
    notes: Notes,
}

impl<'a> Reader<'a> {
    fn read_all(&mut self, warnings: &mut Vec<String>) -> Result<(), SceneError> {
        while let Some(&tok) = self.tokens.get(self.pos) {
            self.pos += 1;
            let e = Entity { keyword: tok.text, line: tok.line };
            match tok.text {
                "v" => self.view(e, warnings)?,
                "b" => self.background = self.vec3(e, || "colour".into())?,
                "l" => self.light(e)?,
                "f" => self.fill(e)?,
                "s" => self.sphere(e)?,
                "c" => self.cone(e)?,
                "p" => self.polygon(e, false)?,
                "pp" => self.polygon(e, true)?,
                other => {
                    return Err(
                        self.error(tok.line, format!("unknown command `{other}` (NFF has v, b, l, f, c, s, p and pp)"))
                    );
                }
            }
        }
        Ok(())
    }

    fn error(&self, line: usize, message: String) -> SceneError {
        SceneError::at_line(self.path, line, message)
    }

    // -- Tokens -----------------------------------------------------------------

    /// The next token, or an error saying that the file ends inside `e` before `what`.
    fn token(&mut self, e: Entity, what: &dyn Fn() -> String) -> Result<Token<'a>, SceneError> {
        let Some(&tok) = self.tokens.get(self.pos) else {
            return Err(self.error(e.line, format!("the file ends inside this `{}`, before its {}", e.keyword, what())));
        };
        self.pos += 1;
        Ok(tok)
    }

    /// A finite number: the `what` of command `e`.
    fn number(&mut self, e: Entity, what: &dyn Fn() -> String) -> Result<f32, SceneError> {
        let tok = self.token(e, what)?;
        match tok.text.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(self.error(
                tok.line,
                format!("`{}` (line {}): {} `{}` is not a finite number", e.keyword, e.line, what(), tok.text),
            )),
            Err(_) => Err(self.error(
                tok.line,
                format!("`{}` (line {}): expected {} (a number), found `{}`", e.keyword, e.line, what(), tok.text),
            )),
        }
    }

    /// A whole number ≥ 0: the `what` of command `e`.
    fn count(&mut self, e: Entity, what: &dyn Fn() -> String) -> Result<u32, SceneError> {
        let tok = self.token(e, what)?;
        tok.text.parse::<u32>().map_err(|_| {
            self.error(
                tok.line,
                format!(
                    "`{}` (line {}): expected {} (a whole number ≥ 0), found `{}`",
                    e.keyword,
                    e.line,
                    what(),
                    tok.text
                ),
            )
        })
    }

    /// Three finite numbers: the `what` of command `e`.
    fn vec3(&mut self, e: Entity, what: impl Fn() -> String) -> Result<Vec3, SceneError> {
        let mut v = [0.0; 3];
        for (i, slot) in v.iter_mut().enumerate() {
            *slot = self.number(e, &|| format!("{} (number {} of 3)", what(), i + 1))?;
        }
        Ok(Vec3::from_array(v))
    }

    /// Whether the token `k` places ahead reads as a number. Peeking is safe: a
    /// keyword never does.
    fn number_ahead(&self, k: usize) -> bool {
        self.tokens.get(self.pos + k).is_some_and(|t| t.text.parse::<f32>().is_ok())
    }

    // -- Commands ---------------------------------------------------------------

    /// `v`, then `from`, `at`, `up`, `angle`, `hither`, `resolution` with their numbers.
    fn view(&mut self, e: Entity, warnings: &mut Vec<String>) -> Result<(), SceneError> {
        let (mut from, mut at, mut up, mut angle, mut resolution) = (None, None, None, None, None);
        while let Some(&word) = self.tokens.get(self.pos) {
            let field = Entity { keyword: word.text, line: word.line };
            match word.text {
                "from" | "at" | "up" | "angle" | "hither" | "resolution" => self.pos += 1,
                _ => break,
            }
            match word.text {
                "from" => from = Some(self.vec3(field, || "point".into())?),
                "at" => at = Some(self.vec3(field, || "point".into())?),
                "up" => up = Some(self.vec3(field, || "vector".into())?),
                "angle" => angle = Some(self.number(field, &|| "angle in degrees".into())?),
                "hither" => {
                    self.number(field, &|| "distance".into())?; // ignored by a ray tracer
                }
                _ => {
                    let w = self.count(field, &|| "width".into())?;
                    resolution = Some((w, self.count(field, &|| "height".into())?));
                }
            }
        }
        let missing = |what: &str| self.error(e.line, format!("`v`: missing `{what}`"));
        let from = from.ok_or_else(|| missing("from"))?;
        let at = at.ok_or_else(|| missing("at"))?;
        let up = up.ok_or_else(|| missing("up"))?;
        let fov_degrees = angle.ok_or_else(|| missing("angle"))?;
        let (width, height) = resolution.ok_or_else(|| missing("resolution"))?;
        let spec = CameraSpec { eye: from, view: at - from, up, fov_degrees, distance: 1.0 };
        // Check it now, so an impossible camera is reported at its `v`.
        Camera::new(spec, width, height).map_err(|m| self.error(e.line, format!("`v`: {m}")))?;
        if let Some(old) = self.view.replace(View { line: e.line, spec, width, height }) {
            warnings.push(format!(
                "{}:{}: a second `v` replaces the one on line {}",
                self.path.display(),
                e.line,
                old.line
            ));
        }
        Ok(())
    }

    /// `l x y z`, optionally followed by `r g b`.
    fn light(&mut self, e: Entity) -> Result<(), SceneError> {
        let position = self.vec3(e, || "position".into())?;
        let color = match (0..3).take_while(|&k| self.number_ahead(k)).count() {
            0 => None,
            3 => Some(self.vec3(e, || "colour".into())?),
            _ => {
                let line = self.tokens[self.pos].line;
                return Err(self.error(line, "`l`: a light's colour needs 3 numbers".into()));
            }
        };
        self.lights.push((position, color));
        Ok(())
    }

    /// `f r g b Kd Ks Shine T ior`: the material of what follows.
    fn fill(&mut self, e: Entity) -> Result<(), SceneError> {
        const NAMES: [&str; 8] = ["red", "green", "blue", "Kd", "Ks", "Shine", "T", "ior"];
        let mut v = [0.0f32; 8];
        for (slot, name) in v.iter_mut().zip(NAMES) {
            *slot = self.number(e, &|| name.into())?;
        }
        let [r, g, b, kd, ks, shininess, t, ior] = v;
        // A negative coefficient subtracts light, a negative exponent makes the
        // highlight infinite where R·V = 0.
        for (what, x) in [("red", r), ("green", g), ("blue", b), ("Kd", kd), ("Ks", ks), ("Shine", shininess), ("T", t)]
        {
            if x < 0.0 {
                return Err(self.error(e.line, format!("`f`: {what} must be ≥ 0, not {x}")));
            }
        }
        // ior matters only where T > 0, and ≤ 0 there means 1.
        let ior = if t > 0.0 && ior > 0.0 { ior } else { 1.0 };
        let key = [r, g, b, kd, ks, shininess, t, ior].map(|x| (x + 0.0).to_bits()); // + 0.0: −0 is 0
        let next = self.materials.len() as u32;
        let index = *self.material_index.entry(key).or_insert(next);
        if index == next {
            self.materials.push(Material {
                name: format!("f{}", self.material_index.len()),
                color: Rgb::new(r, g, b),
                ka: kd,
                kd,
                ks,
                specular_color: Rgb::ONE,
                shininess,
                kr: Rgb::splat(ks),
                kt: Rgb::splat(t),
                ior,
                absorption: Rgb::ZERO,
                fresnel: false,
                textures: TextureBindings::default(),
            });
        }
        self.current = Some(index);
        Ok(())
    }

    /// The current material; before any `f`, a white diffuse one (added once).
    fn material(&mut self, line: usize) -> u32 {
        if let Some(m) = self.current {
            return m;
        }
        self.notes.default_material = Some(line);
        let index = self.materials.len() as u32;
        self.materials.push(Material { name: "default".into(), ka: 1.0, kd: 1.0, ks: 0.0, ..Material::default() });
        self.current = Some(index);
        index
    }

    fn push(&mut self, e: Entity, shape: Shape) {
        let material = self.material(e.line);
        self.objects.push(Object { name: None, shape, material, transform: None, inside_out: false });
    }

    /// Turns the object just pushed inside out (a negative radius).
    fn turn_inwards_if(&mut self, inwards: bool) {
        if let Some(o) = self.objects.last_mut() {
            o.inside_out = inwards;
        }
    }

    /// `s x y z r`.
    fn sphere(&mut self, e: Entity) -> Result<(), SceneError> {
        let center = self.vec3(e, || "centre".into())?;
        let radius = self.number(e, &|| "radius".into())?;
        if radius == 0.0 {
            return Err(self.error(e.line, "`s`: the radius is 0".into()));
        }
        if radius < 0.0 {
            note(&mut self.notes.negative_spheres, e.line);
        }
        self.push(e, Shape::Sphere { center, radius: radius.abs() });
        self.turn_inwards_if(radius < 0.0);
        Ok(())
    }

    /// `c` base.xyz base_radius apex.xyz apex_radius.
    fn cone(&mut self, e: Entity) -> Result<(), SceneError> {
        let base = self.vec3(e, || "base point".into())?;
        let base_radius = self.number(e, &|| "base radius".into())?;
        let apex = self.vec3(e, || "apex point".into())?;
        let apex_radius = self.number(e, &|| "apex radius".into())?;
        if base == apex {
            return Err(self.error(e.line, "`c`: the base and apex of a cone must differ".into()));
        }
        if base_radius == 0.0 && apex_radius == 0.0 {
            return Err(self.error(e.line, "`c`: both radii are 0".into()));
        }
        let inwards = base_radius < 0.0 || apex_radius < 0.0;
        if inwards {
            note(&mut self.notes.negative_cones, e.line);
        }
        let (base_radius, apex_radius) = (base_radius.abs(), apex_radius.abs());
        self.push(e, Shape::Cone { base, base_radius, apex, apex_radius, capped: false });
        self.turn_inwards_if(inwards);
        Ok(())
    }

    /// `p n` and n points, or `pp n` and n (point, normal) pairs.
    fn polygon(&mut self, e: Entity, with_normals: bool) -> Result<(), SceneError> {
        let n = self.count(e, &|| "vertex count".into())?;
        if n < 3 {
            return Err(self.error(e.line, format!("`{}`: a polygon needs at least 3 vertices, not {n}", e.keyword)));
        }
        // Do not trust a huge count with memory: the file ends first if it is wrong.
        let capacity = (n as usize).min(self.tokens.len() - self.pos);
        let mut positions = Vec::with_capacity(capacity);
        let mut normals = Vec::with_capacity(if with_normals { capacity } else { 0 });
        for k in 1..=n {
            positions.push(self.vec3(e, || format!("vertex {k} of {n}"))?);
            if with_normals {
                let normal = self.vec3(e, || format!("normal of vertex {k} of {n}"))?;
                let unit = normal.as_dvec3().try_normalize().ok_or_else(|| {
                    self.error(self.tokens[self.pos - 1].line, format!("`pp`: the normal of vertex {k} is zero"))
                })?;
                normals.push(unit.as_vec3());
            }
        }
        let triangles = polygon::triangulate(&positions).map_err(|m| self.error(e.line, m))?;
        let mut mesh = Mesh {
            source: format!("{}:{}", self.path.display(), e.line),
            positions,
            normals,
            triangles,
            normal_mode: if with_normals { NormalMode::Smooth } else { NormalMode::Flat },
            ..Mesh::default()
        };
        mesh.drop_degenerate();
        self.notes.dropped_triangles += mesh.dropped_degenerate;
        if mesh.triangles.is_empty() {
            self.notes.skipped_polygons += 1;
        } else {
            self.push(e, Shape::Mesh(Arc::new(mesh)));
        }
        Ok(())
    }

    // -- The scene ----------------------------------------------------------------

    fn finish(self, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
        let file = self.path.display();
        let view = self.view.ok_or_else(|| SceneError::in_file(self.path, "no viewpoint: NFF needs a `v` command"))?;
        let n = self.lights.len() as f32;
        // Haines' suggestion: √N/(2N) for each light and for the ambient term.
        let share = if self.lights.is_empty() { 0.5 } else { n.sqrt() / (2.0 * n) };
        let lights = self
            .lights
            .iter()
            .map(|&(position, color)| Light::Point {
                position,
                color: color.unwrap_or(Rgb::splat(share)),
                attenuation: Vec3::X,
            })
            .collect();
        let notes = &self.notes;
        if let Some(line) = notes.default_material {
            warnings.push(format!("{file}:{line}: geometry before the first `f` gets a white diffuse material"));
        }
        for (what, first) in [("spheres", notes.negative_spheres), ("cones", notes.negative_cones)] {
            if let Some((line, count)) = first {
                warnings.push(format!(
                    "{file}:{line}: {count} {what} with negative radii (NFF: seen from inside only) face inwards; \
                     every surface here is shaded two-sided"
                ));
            }
        }
        if notes.dropped_triangles > 0 {
            warnings.push(format!(
                "{file}: dropped {} zero-area triangles; {} polygons had no area at all and were left out",
                notes.dropped_triangles, notes.skipped_polygons
            ));
        }
        Ok(Scene {
            source: Some(self.path.to_path_buf()),
            camera: view.spec,
            settings: RenderSettings { width: view.width, height: view.height, ..RenderSettings::default() },
            background: self.background,
            ambient: Rgb::splat(share),
            materials: self.materials,
            lights,
            objects: self.objects,
            textures: Vec::new(),
        })
    }
}

/// Counts one more case in `slot`, remembering the first line.
fn note(slot: &mut Option<(usize, usize)>, line: usize) {
    let (first, count) = slot.unwrap_or((line, 0));
    *slot = Some((first, count + 1));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_text(text: &str, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
        parse(text, Path::new("t.nff"), warnings)
    }

    fn parse_err(text: &str) -> SceneError {
        parse_text(text, &mut Vec::new()).expect_err("an error")
    }

    /// Lines 1–7.
    const VIEW: &str = "v\nfrom 0 -10 2\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 320 240\n";

    /// What kind of NFF primitive an object came from: `s`, `c`, `p` or `pp`.
    fn kind(o: &Object) -> &'static str {
        match &o.shape {
            Shape::Sphere { .. } => "s",
            Shape::Cone { .. } => "c",
            Shape::Mesh(m) if m.normals.is_empty() => "p",
            Shape::Mesh(_) => "pp",
            Shape::Triangle { .. } => "triangle",
        }
    }

    #[test]
    fn every_command_maps_onto_the_scene() {
        let text = format!(
            "# a scene with every command\nb 0.1 0.2 0.3\n{VIEW}\
             l 1 2 3\nl 4 5 6 0.5 0.25 1   # coloured\nl -1 -2 -3\n\
             s 9 9 9 1\n\
             f 1 0 0 0.8 0.2 10 0 0\n\
             s 0 0 1 0.5\n\
             c 0 0 0 1 0 0 2 0.5\n\
             c\n1 1 0 0.25\n1 1 3 0.25\n\
             f 0 0 1 0.5 0.5 20 0.9 0\n\
             p 3\n0 0 0\n1 0 0\n0 1 0\n\
             f 1 0 0 0.8 0.2 10 0 1.5\n\
             pp 3\n0 0 0 0 0 1\n1 0 0 0 0 2\n0 1 0 0 0 1\n\
             p 6 0 0 0  2 0 0  2 1 0  1 1 0  1 2 0  0 2 0\n\
             f 0 1 0 0.5 0.5 20 0.8 1.3\n\
             s 5 5 5 -2\n"
        );
        let mut warnings = Vec::new();
        let scene = parse_text(&text, &mut warnings).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.source.as_deref(), Some(Path::new("t.nff")));
        let c = scene.camera;
        assert_eq!((c.eye, c.view, c.up), (Vec3::new(0.0, -10.0, 2.0), Vec3::new(0.0, 10.0, -2.0), Vec3::Z));
        assert_eq!((c.fov_degrees, c.distance), (40.0, 1.0));
        assert_eq!((scene.settings.width, scene.settings.height), (320, 240));
        assert_eq!(scene.background, Vec3::new(0.1, 0.2, 0.3));

        let share = 3f32.sqrt() / 6.0;
        assert_eq!(scene.ambient, Rgb::splat(share));
        let light = |p: [f32; 3], c: Rgb| Light::Point { position: Vec3::from(p), color: c, attenuation: Vec3::X };
        assert_eq!(
            scene.lights,
            vec![
                light([1.0, 2.0, 3.0], Rgb::splat(share)),
                light([4.0, 5.0, 6.0], Rgb::new(0.5, 0.25, 1.0)),
                light([-1.0, -2.0, -3.0], Rgb::splat(share)),
            ]
        );

        let names: Vec<&str> = scene.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["default", "f1", "f2", "f3"]);
        let [default, f1, f2, f3] = &scene.materials[..] else { unreachable!() };
        assert_eq!((default.color, default.kd, default.ks, default.kt), (Rgb::ONE, 1.0, 0.0, Rgb::ZERO));
        assert_eq!(
            f1,
            &Material {
                name: "f1".into(),
                color: Rgb::X,
                ka: 0.8,
                kd: 0.8,
                ks: 0.2,
                specular_color: Rgb::ONE,
                shininess: 10.0,
                kr: Rgb::splat(0.2),
                kt: Rgb::ZERO,
                ior: 1.0,
                absorption: Rgb::ZERO,
                fresnel: false,
                textures: TextureBindings::default(),
            }
        );
        assert_eq!((f2.kt, f2.ior), (Rgb::splat(0.9), 1.0), "ior 0 on a transparent material means 1");
        assert_eq!((f3.kt, f3.ior, f3.color), (Rgb::splat(0.8), 1.3, Rgb::Y));

        let kinds: Vec<&str> = scene.objects.iter().map(kind).collect();
        assert_eq!(kinds, ["s", "s", "c", "c", "p", "pp", "p", "s"]);
        let materials: Vec<u32> = scene.objects.iter().map(|o| o.material).collect();
        assert_eq!(materials, [0, 1, 1, 1, 2, 1, 1, 3], "the opaque `f` with another ior is f1 again");
        let Shape::Cone { base, base_radius, apex, apex_radius, capped } = scene.objects[3].shape else { panic!() };
        assert_eq!(
            (base, base_radius, apex, apex_radius, capped),
            (Vec3::new(1.0, 1.0, 0.0), 0.25, Vec3::new(1.0, 1.0, 3.0), 0.25, false)
        );
        let Shape::Sphere { radius, .. } = scene.objects[7].shape else { panic!() };
        assert_eq!(radius, 2.0);
        let mesh = |i: usize| match &scene.objects[i].shape {
            Shape::Mesh(m) => m.clone(),
            _ => panic!("object {i} is not a mesh"),
        };
        assert_eq!((mesh(4).triangles.clone(), mesh(4).normal_mode), (vec![[0, 1, 2]], NormalMode::Flat));
        assert_eq!(mesh(4).source, "t.nff:21");
        assert_eq!((mesh(5).normals.clone(), mesh(5).normal_mode), (vec![Vec3::Z; 3], NormalMode::Smooth));
        assert_eq!(mesh(6).triangles.len(), 4);
        assert_eq!(scene.triangle_count(), 6);
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings[0].contains("t.nff:13") && warnings[0].contains("white"), "{warnings:?}");
        assert!(warnings[1].contains("negative"), "{warnings:?}");
    }

    #[test]
    fn zero_area_polygons_are_dropped_with_one_warning() {
        let text = format!(
            "{VIEW}f 1 1 1 1 0 0 0 0\np 3 0 0 0 1 1 1 2 2 2\np 4 0 0 0 1 0 0 1 0 0 0 1 0\np 3 0 0 0 0 0 0 1 0 0\n"
        );
        let mut warnings = Vec::new();
        let scene = parse_text(&text, &mut warnings).unwrap();
        assert_eq!(scene.objects.len(), 1);
        assert_eq!(scene.triangle_count(), 1);
        assert_eq!(scene.ambient, Rgb::splat(0.5), "no lights: ambient 0.5");
        assert_eq!(warnings, ["t.nff: dropped 3 zero-area triangles; 2 polygons had no area at all and were left out"]);
    }

    #[test]
    fn errors_name_their_line() {
        let check = |text: String, line: usize, words: &[&str]| {
            let e = parse_err(&text);
            assert_eq!(e.line, Some(line), "{e}");
            for w in words {
                assert!(e.message.contains(w), "`{w}` not in: {e}");
            }
        };
        check(format!("{VIEW}s 0 0 0 1\nsx 1 2 3 4\n"), 9, &["unknown command `sx`"]);
        check(format!("{VIEW}s 0 0 0 1\ns 0\nnan 0 1\n"), 10, &["`s` (line 9)", "`nan`", "finite"]);
        check(format!("{VIEW}l 1 2 3 inf 1 1\n"), 8, &["`inf`", "finite"]);
        check(format!("{VIEW}s 0 0 0 1\np 4\n0 0 0\n1 0 0\n0 1 0\n"), 9, &["ends", "`p`", "vertex 4 of 4"]);
        check(format!("{VIEW}p 4\n0 0 0\n1 0 0\n0 1 0\ns 0 0 0 1\n"), 12, &["vertex 4 of 4", "found `s`"]);
        check(format!("{VIEW}c 1 2 3 1\n1 2 3 0.5\n"), 8, &["base and apex"]);
        check(format!("{VIEW}p 2 0 0 0 1 1 1\n"), 8, &["at least 3"]);
        check(format!("{VIEW}pp -3\n"), 8, &["whole number", "`-3`"]);
        check(format!("{VIEW}pp 3 0 0 0 0 0 0 1 0 0 0 0 1 0 1 0 0 0 1\n"), 8, &["normal of vertex 1 is zero"]);
        check(format!("{VIEW}l 1 2 3 0.5 0.5\ns 0 0 0 1\n"), 8, &["3 numbers"]);
        check(
            "b 0 0 0\nv\nfrom 0 0 5\nat 0 0 0\nup 0 0 1\nangle 45\nresolution 64 64\n".into(),
            2,
            &["`v`", "parallel"],
        );
        check("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\n".into(), 1, &["missing `resolution`"]);
        check("v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nresolution 1 64\n".into(), 1, &["too small"]);
        let e = parse_err("s 0 0 0 1\n");
        assert!(e.line.is_none() && e.message.contains("`v`"), "{e}");
    }
}
