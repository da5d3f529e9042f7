//! Wavefront OBJ meshes and their MTL materials, read with the `tobj` crate.
//!
//! An OBJ file lists vertices and faces, much like SMF:
//!
//! ```text
//! mtllib box.mtl          material libraries (MTL files, relative to the OBJ)
//! v 0 0 0                 a position; vt u v a texture coordinate; vn x y z a normal
//! usemtl red              the faces below use material `red` of a library
//! f 1 2 3 4               a face: 1-based position numbers (negative: counted back
//! f 1/1/1 2/2/1 3/3/1     from the last one so far), or position/texcoord/normal
//! ```
//!
//! `tobj` does the reading: faces are split into fans of triangles and each distinct
//! position/texcoord/normal combination becomes one vertex. All of a file's objects
//! and groups are merged into one [`Mesh`]. Checks `tobj` leaves out are done here,
//! so every error names a line: a face with fewer than 3 vertices, an index 0 or out
//! of range, a number that does not parse, or a non-finite one (`nan`, `inf`).
//! Problems with materials are only warnings: a missing or broken MTL file, or a
//! `usemtl` name that no library defines, gives the default material.
//!
//! MTL → [`Material`] (where C is the colour and "max" the largest component):
//!
//! | MTL | field | when absent |
//! |---|---|---|
//! | `newmtl name` | `name` | |
//! | `Kd` | `color` = Kd; `kd` = 1 | C = 0.8 grey |
//! | `Ka` | `ka` = max(Ka) / max(C), clamped to [0, 1] (0.1 if C is black) | 0.1 |
//! | `Ks` | `ks` = max(Ks), `specular_color` = Ks / ks (white if ks = 0) | ks = 0 |
//! | `Ns` | `shininess` | 32 |
//! | `Ni` | `ior` (a value ≤ 0 means 1) | 1 |
//! | `d` (or `Tr` = 1 − d) | d < 1: `kt` = (1 − d) grey | d = 1 |
//! | `illum 3` | mirror: `kr` = Ks | |
//! | `illum 4`, `6`, `7` | glass: `kt` = (1 − d) grey if d < 1, else 0.9 grey; `kr` = Ks | |
//! | `illum 5`, `7` | `fresnel` = true (5 is a Fresnel mirror: `kr` = Ks) | |
//! | `map_Kd [-options] file` | a texture for C (sRGB image), relative to the MTL file | none |
//! | `bump` / `map_bump` / `map_Bump [-options] file` | a bump map (linear image) | none |
//!
//! Texture options: `-clamp on|off` (clamp or repeat, MTL's default, in both axes),
//! `-s u [v [w]]` and `-o u [v [w]]` (the texture coordinates become s⊙uv + o; the
//! defaults are 1 and 0), and on a bump map `-bm mult` (its scale, default 1). Other
//! options (`-blendu`, `-mm`, `-type`, …) are skipped. A texture is only a warning
//! when something is wrong with it — a file that is not there, a bad option, or a
//! mesh without texture coordinates (`vt`) — and the material is then untextured.
//! Textures are images bound through the [`ObjModel::textures`] table.
//!
//! Other keys (`Ke`, `Tf`, `map_Ks`, …) are ignored.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use super::error::line_column;
use super::texture::{Bump, Encoding, Origin, Texture, TextureKind, Wrap, add_texture};
use super::{Material, Mesh, SceneError};
use crate::color::Rgb;
use crate::math::{DMat4, DVec3, Vec2, Vec3};
use crate::transform::Transform;

/// An OBJ mesh with the materials its triangles use.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjModel {
    /// The merged mesh. When `materials` is not empty, `triangle_materials[i]` indexes
    /// `materials` for every triangle; it is empty when the file names no material at
    /// all (no `usemtl`), so the mesh takes its object's material.
    pub mesh: Mesh,
    /// The libraries' materials in file order, plus the default material (last) if
    /// some face has no `usemtl` or names a material no library defines.
    pub materials: Vec<Material>,
    /// The image textures the materials bind (`map_Kd`, `bump`), each once; the
    /// materials' [`TextureBindings`](super::TextureBindings) index this table.
    pub textures: Vec<Texture>,
}

/// Reads the OBJ file at `path` with its MTL libraries. Material problems are pushed
/// to `warnings`; everything else wrong is an error naming the line.
pub fn load(path: &Path, warnings: &mut Vec<String>) -> Result<ObjModel, SceneError> {
    let bytes = std::fs::read(path).map_err(|e| SceneError::in_file(path, format!("cannot read mesh: {e}")))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let good = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or_default();
        let (line, column) = line_column(good, good.len());
        SceneError::at(path, line, column, "the file is not UTF-8 text")
    })?;
    let at = |(line, message): (usize, String)| SceneError::at_line(path, line, message);

    // Pass over the text for what tobj does not check; a second pass, when an index
    // is past the end, finds the first such line.
    let mut scan = scan_lines(text, None).map_err(at)?;
    if (0..3).any(|k| scan.max_index[k] > scan.counts[k]) {
        scan = scan_lines(text, Some(scan.counts)).map_err(at)?;
    }

    let dir = path.parent().unwrap_or(Path::new(""));
    let libraries = RefCell::new(Vec::new());
    let options = tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };
    let loaded = tobj::load_obj_buf(&mut text.as_bytes(), &options, |file| {
        let (library, result) = load_library(&dir.join(file));
        libraries.borrow_mut().push(library);
        result
    });
    let (models, tobj_materials) = loaded
        .map_err(|e| bad_number(text).map_or_else(|| SceneError::in_file(path, format!("cannot read OBJ: {e}")), at))?;
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    if !models.iter().all(|m| finite(&m.mesh.positions) && finite(&m.mesh.normals) && finite(&m.mesh.texcoords)) {
        return Err(bad_number(text).map_or_else(|| SceneError::in_file(path, "a vertex is not finite"), at));
    }

    // Materials, and warnings about the ones that are missing.
    let libraries = libraries.into_inner();
    for (k, library) in libraries.iter().enumerate() {
        if let Err(why) = &library.loaded {
            let line = scan.mtllib_lines.get(k).copied().unwrap_or(0);
            warnings.push(warning(
                path,
                line,
                format!("material library not loaded: {why}; its materials are the default"),
            ));
        }
    }
    let tobj_materials = tobj_materials.unwrap_or_default();
    // tobj appends each library's materials in turn: material i's folder is dirs[i].
    let library_of: Vec<&Library> =
        libraries.iter().flat_map(|l| std::iter::repeat_n(l, *l.loaded.as_ref().unwrap_or(&0))).collect();
    let mut materials: Vec<Material> = tobj_materials.iter().map(material).collect();
    let mut undefined: Vec<(usize, &str)> = Vec::new();
    for &(line, name) in &scan.usemtl {
        if !undefined.iter().any(|u| u.1 == name) && !tobj_materials.iter().any(|m| m.name == name) {
            undefined.push((line, name));
        }
    }
    if let Some(&(line, _)) = undefined.first() {
        let names: Vec<String> = undefined.iter().map(|(line, name)| format!("`{name}` (line {line})")).collect();
        let names = names.join(", ");
        warnings.push(warning(path, line, format!("no material library defines {names}; using the default material")));
    }

    // One mesh for all models.
    let default_material = materials.len() as u32;
    let mut mesh = Mesh { source: path.display().to_string(), ..Mesh::default() };
    let keep_normals = models.iter().all(|m| m.mesh.normals.len() == m.mesh.positions.len());
    let keep_uvs = models.iter().all(|m| m.mesh.texcoords.len() / 2 == m.mesh.positions.len() / 3);
    for model in &models {
        let m = &model.mesh;
        let base =
            u32::try_from(mesh.positions.len()).map_err(|_| SceneError::in_file(path, "more than 2³² vertices"))?;
        mesh.positions.extend(m.positions.chunks_exact(3).map(Vec3::from_slice));
        if keep_normals {
            mesh.normals.extend(m.normals.chunks_exact(3).map(Vec3::from_slice));
        }
        if keep_uvs {
            mesh.uvs.extend(m.texcoords.chunks_exact(2).map(Vec2::from_slice));
        }
        mesh.triangles.extend(m.indices.chunks_exact(3).map(|t| [t[0] + base, t[1] + base, t[2] + base]));
        let id = m.material_id.filter(|&i| i < tobj_materials.len()).map_or(default_material, |i| i as u32);
        mesh.triangle_materials.extend(std::iter::repeat_n(id, m.indices.len() / 3));
    }
    if scan.usemtl.is_empty() {
        materials.clear();
        mesh.triangle_materials.clear();
    } else if mesh.triangle_materials.contains(&default_material) {
        materials.push(Material::default());
    }
    mesh.drop_degenerate();

    // Textures, once the mesh is known: without `vt` a map cannot be placed.
    let mut textures = Vec::new();
    for (i, m) in materials.iter_mut().enumerate() {
        // A material no triangle uses needs no texture (and gets no warnings).
        let Some(library) = library_of.get(i).filter(|_| mesh.triangle_materials.contains(&(i as u32))) else {
            continue;
        };
        for statement in library.statements.iter().filter(|s| s.material == m.name) {
            let place = format!("{}:{}", library.file.display(), statement.line);
            let texture = match texture(statement, library) {
                Ok(t) => t,
                Err(why) => {
                    warnings.push(format!("{place}: `{}`: {why}; material `{}` is untextured", statement.key, m.name));
                    continue;
                }
            };
            if mesh.uvs.is_empty() {
                warnings.push(format!(
                    "{place}: `{}` on a mesh without texture coordinates (vt) in {}; material `{}` is untextured",
                    statement.key,
                    path.display(),
                    m.name
                ));
                continue;
            }
            let index = add_texture(&mut textures, texture);
            if statement.key == "map_Kd" {
                m.textures.color = Some(index);
            } else {
                let scale = texture_statement(&statement.spec).map_or(1.0, |s| s.bump_multiplier);
                m.textures.bump = Some(Bump { texture: index, scale });
            }
        }
    }
    Ok(ObjModel { mesh, materials, textures })
}

/// The image texture of an MTL statement, resolved against its library's folder.
fn texture(statement: &MtlTexture, library: &Library) -> Result<Texture, String> {
    let s = texture_statement(&statement.spec)?;
    if s.file.is_empty() {
        return Err("no file named".into());
    }
    let path = library.dir.join(s.file);
    if !path.is_file() {
        return Err(format!("texture file `{}` not found", path.display()));
    }
    // uv' = s⊙uv + o is the inverse of the pattern → uv transform.
    let uv_from_pattern = DMat4::from_translation(DVec3::from_array(s.offset.map(f64::from)))
        * DMat4::from_scale(DVec3::from_array(s.scale.map(f64::from)));
    let transform = if uv_from_pattern == DMat4::IDENTITY {
        None
    } else {
        if s.scale.contains(&0.0) {
            return Err("`-s` with a zero scale".into());
        }
        Some(Box::new(Transform::new(uv_from_pattern.inverse()).map_err(|e| format!("`-s`/`-o`: {e}"))?))
    };
    let bump = statement.key != "map_Kd";
    Ok(Texture {
        name: s.file.to_string(),
        kind: TextureKind::Image { path, encoding: if bump { Encoding::Linear } else { Encoding::Srgb } },
        mapping: None,
        wrap: s.clamp.then_some([Wrap::Clamp; 2]),
        filter: None,
        transform,
        origin: Origin { file: Some(library.file.clone()), line: Some(statement.line), column: None },
    })
}

/// A warning in the `file:line: message` form of errors (no line if `line` is 0).
fn warning(path: &Path, line: usize, message: String) -> String {
    match line {
        0 => SceneError::in_file(path, message),
        _ => SceneError::at_line(path, line, message),
    }
    .to_string()
}

/// What the single cheap pass over an OBJ file finds.
struct Scan<'a> {
    /// Line of each `mtllib`, in order.
    mtllib_lines: Vec<usize>,
    /// Line and material name of each `usemtl`.
    usemtl: Vec<(usize, &'a str)>,
    /// Number of `v`, `vt` and `vn` lines.
    counts: [usize; 3],
    /// Largest positive `v`, `vt` and `vn` index used.
    max_index: [usize; 3],
}

/// The three kinds of index in a face vertex `v/vt/vn`: (singular, plural).
const KINDS: [(&str, &str); 3] =
    [("vertex", "vertices"), ("texture coordinate", "texture coordinates"), ("normal", "normals")];

/// Checks the faces (`f` and `l`) and `usemtl` lines, and notes the material lines.
/// Positive indices are checked against `totals` when given (faces may in principle
/// come before their vertices), relative ones against the count so far.
fn scan_lines(text: &str, totals: Option<[usize; 3]>) -> Result<Scan<'_>, (usize, String)> {
    let mut s = Scan { mtllib_lines: Vec::new(), usemtl: Vec::new(), counts: [0; 3], max_index: [0; 3] };
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let mut words = line.split_ascii_whitespace();
        match words.next() {
            Some("v") => s.counts[0] += 1,
            Some("vt") => s.counts[1] += 1,
            Some("vn") => s.counts[2] += 1,
            Some("mtllib") => s.mtllib_lines.push(n),
            Some("usemtl") => {
                // The name exactly as tobj takes it.
                let name = line.split_once(' ').map_or("", |(_, name)| name.trim());
                if name.is_empty() {
                    return Err((n, "`usemtl` needs a material name".into()));
                }
                s.usemtl.push((n, name));
            }
            Some(command @ ("f" | "l")) => {
                let mut corners = 0;
                for word in words {
                    corners += 1;
                    check_face_vertex(word, &s.counts, totals, &mut s.max_index).map_err(|m| (n, m))?;
                }
                if command == "f" && corners < 3 {
                    return Err((n, format!("a face needs at least 3 vertices, this one has {corners}")));
                }
            }
            _ => {}
        }
    }
    Ok(s)
}

/// Checks one face vertex (`v`, `v/vt`, `v/vt/vn` or `v//vn`) against the `counts`
/// of each kind defined so far, or against `totals` if given, and notes the largest
/// positive index of each kind in `max_index`.
fn check_face_vertex(
    word: &str,
    counts: &[usize; 3],
    totals: Option<[usize; 3]>,
    max_index: &mut [usize; 3],
) -> Result<(), String> {
    let bad = || format!("bad face vertex `{word}` (expected v, v/vt, v/vt/vn or v//vn)");
    for (k, part) in word.split('/').enumerate() {
        let (kind, kinds) = *KINDS.get(k).ok_or_else(bad)?;
        if part.is_empty() && k > 0 {
            continue; // v//vn, or a trailing slash
        }
        match part.parse::<i64>().map_err(|_| bad())? {
            0 => return Err(format!("{kind} index 0: OBJ indices start at 1")),
            i if i < 0 && i.unsigned_abs() > counts[k] as u64 => {
                return Err(format!("relative {kind} index {i}, but only {} {kinds} are defined so far", counts[k]));
            }
            i if i < 0 => {}
            i => {
                let i = usize::try_from(i).unwrap_or(usize::MAX);
                max_index[k] = max_index[k].max(i);
                if let Some(total) = totals.map(|t| t[k]).filter(|&t| i > t) {
                    return Err(format!("{kind} index {i}, but the file has only {total} {kinds}"));
                }
            }
        }
    }
    Ok(())
}

/// The first `v`, `vt` or `vn` line that tobj rejects or that holds a non-finite
/// number (only called once something is known to be wrong).
fn bad_number(text: &str) -> Option<(usize, String)> {
    text.lines().enumerate().find_map(|(i, line)| {
        let mut words = line.split_ascii_whitespace();
        let (command, needed) = match words.next()? {
            "v" => ("v", 3),
            "vt" => ("vt", 2),
            "vn" => ("vn", 3),
            _ => return None,
        };
        let numbers: Vec<&str> = words.collect();
        let problem = if numbers.len() < needed {
            Some(format!("`{command}` needs {needed} numbers, found {}", numbers.len()))
        } else if command == "v" && !matches!(numbers.len(), 3 | 4 | 6) {
            Some(format!("`v` takes x y z, x y z w or x y z r g b, not {} numbers", numbers.len()))
        } else {
            let used = if command == "vt" { &numbers[..2] } else { &numbers[..] };
            used.iter().enumerate().find_map(|(k, word)| match word.parse::<f32>() {
                Err(_) => Some(format!("`{word}` is not a number")),
                Ok(x) if !x.is_finite() => Some(format!("`{word}` is not a finite number")),
                Ok(0.0) if k == 3 && used.len() == 4 => Some("`v` with w = 0".into()),
                Ok(_) => None,
            })
        };
        problem.map(|p| (i + 1, p))
    })
}

/// One material library as loaded: its file and directory, how many materials it
/// gave or why it failed, and its texture statements.
struct Library {
    file: PathBuf,
    dir: PathBuf,
    loaded: Result<usize, String>,
    statements: Vec<MtlTexture>,
}

/// A texture statement of an MTL file: `map_Kd …` or `bump …` of a material.
struct MtlTexture {
    /// The material it belongs to (the last `newmtl` before it).
    material: String,
    /// `map_Kd`, or `bump` for any spelling of a bump map.
    key: &'static str,
    /// The rest of the line: options and file name.
    spec: String,
    /// 1-based line.
    line: usize,
}

/// The texture statements of an MTL text (the last of a kind in a material wins, as in tobj).
fn texture_statements(text: &str) -> Vec<MtlTexture> {
    let mut material = String::new();
    let mut statements: Vec<MtlTexture> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim_start();
        let (word, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let key = match word {
            "newmtl" => {
                material = rest.trim().to_string();
                continue;
            }
            "map_Kd" | "map_kd" => "map_Kd",
            "bump" | "map_bump" | "map_Bump" => "bump",
            _ => continue,
        };
        statements.retain(|s| !(s.material == material && s.key == key));
        statements.push(MtlTexture { material: material.clone(), key, spec: rest.trim().to_string(), line: i + 1 });
    }
    statements
}

/// Loads the MTL file `file` for tobj. Lines that would make tobj panic or fail are
/// found first, so the reason names the line.
fn load_library(file: &Path) -> (Library, tobj::MTLLoadResult) {
    let dir = file.parent().unwrap_or(Path::new("")).to_path_buf();
    let fail = |why: String, error| {
        (Library { file: file.to_path_buf(), dir: dir.clone(), loaded: Err(why), statements: Vec::new() }, Err(error))
    };
    let text = match std::fs::read_to_string(file) {
        Ok(text) => text,
        Err(e) => return fail(format!("cannot read {}: {e}", file.display()), tobj::LoadError::OpenFileFailed),
    };
    if let Some((line, why)) = bad_mtl_line(&text) {
        return fail(format!("{}:{line}: {why}", file.display()), tobj::LoadError::MaterialParseError);
    }
    match tobj::load_mtl_buf(&mut text.as_bytes()) {
        Ok((materials, names)) => {
            let statements = texture_statements(&text);
            let library = Library { file: file.to_path_buf(), dir, loaded: Ok(materials.len()), statements };
            (library, Ok((materials, names)))
        }
        Err(e) => fail(format!("{}: {e}", file.display()), e),
    }
}

/// The first MTL line with a bad value: numbers that are missing, do not parse or are
/// not finite, or a name or file that is missing.
fn bad_mtl_line(text: &str) -> Option<(usize, String)> {
    text.lines().enumerate().find_map(|(i, line)| {
        let mut words = line.split_ascii_whitespace();
        let key = words.next()?;
        let needed = match key {
            "Ka" | "Kd" | "Ks" | "Ke" => 3,
            "Ns" | "Ni" | "d" | "illum" => 1,
            "newmtl" | "bump" => 0,
            _ if key.starts_with("map_") => 0,
            _ => return None,
        };
        let values: Vec<&str> = words.take(needed.max(1)).collect();
        let problem = if values.is_empty() {
            Some(format!("`{key}` needs a value"))
        } else if values.len() < needed {
            Some(format!("`{key}` needs {needed} numbers, found {}", values.len()))
        } else if key == "illum" {
            values[0].parse::<u8>().is_err().then(|| format!("`illum {}`: expected a model number 0–10", values[0]))
        } else {
            values[..needed].iter().find_map(|w| match w.parse::<f32>() {
                Ok(x) if x.is_finite() => None,
                _ => Some(format!("`{key}`: `{w}` is not a finite number")),
            })
        };
        problem.map(|p| (i + 1, p))
    })
}

/// Maps an MTL material onto the course's material model (the table in the module
/// documentation), textures apart.
fn material(m: &tobj::Material) -> Material {
    let rgb = |c: [f32; 3]| Rgb::from_array(c);
    let color = m.diffuse.map_or(Rgb::splat(0.8), rgb);
    let ka = match m.ambient {
        Some(a) if color.max_element() > 0.0 => (rgb(a).max_element() / color.max_element()).clamp(0.0, 1.0),
        _ => 0.1,
    };
    let specular = m.specular.map_or(Rgb::ZERO, rgb);
    let ks = specular.max_element().max(0.0);
    let tr = m.unknown_param.get("Tr").and_then(|t| t.parse::<f32>().ok()).filter(|t| t.is_finite());
    let dissolve = m.dissolve.or(tr.map(|t| 1.0 - t)).unwrap_or(1.0).clamp(0.0, 1.0);
    let illum = m.illumination_model.unwrap_or(2);
    let glass = matches!(illum, 4 | 6 | 7);
    let kt = match (glass, dissolve < 1.0) {
        (_, true) => Rgb::splat(1.0 - dissolve),
        (true, false) => Rgb::splat(0.9),
        (false, false) => Rgb::ZERO,
    };
    Material {
        name: m.name.clone(),
        color,
        ka,
        kd: 1.0,
        ks,
        specular_color: if ks > 0.0 { specular / ks } else { Rgb::ONE },
        shininess: m.shininess.unwrap_or(32.0),
        kr: if matches!(illum, 3 | 5) || glass { specular } else { Rgb::ZERO },
        kt,
        ior: m.optical_density.filter(|&n| n > 0.0).unwrap_or(1.0),
        fresnel: matches!(illum, 5 | 7),
        ..Material::default()
    }
}

/// A texture statement's options and file, as in `-s 2 2 1 -clamp on wood.png`.
#[derive(Clone, Debug, PartialEq)]
struct TextureStatement<'a> {
    /// The file name (it may contain spaces).
    file: &'a str,
    /// `-clamp on`.
    clamp: bool,
    /// `-s u v w` (default 1 1 1).
    scale: [f32; 3],
    /// `-o u v w` (default 0 0 0).
    offset: [f32; 3],
    /// `-bm mult` (default 1).
    bump_multiplier: f32,
}

/// Reads the options of a texture statement and finds its file name: the options
/// and their values are read or skipped (names may contain spaces); after an
/// unknown option, the last word is taken as the file.
///
/// # Errors
/// A value that is missing or not what its option takes (`-clamp maybe`, `-s x`).
fn texture_statement(spec: &str) -> Result<TextureStatement<'_>, String> {
    fn split_word(s: &str) -> (&str, &str) {
        let end = s.find(char::is_whitespace).unwrap_or(s.len());
        (&s[..end], s[end..].trim_start())
    }
    let number = |flag: &str, w: &str| match w.parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(format!("`{flag}` takes numbers, not `{w}`")),
    };
    let mut s = TextureStatement { file: "", clamp: false, scale: [1.0; 3], offset: [0.0; 3], bump_multiplier: 1.0 };
    let mut rest = spec.trim();
    while rest.starts_with('-') {
        let (flag, after) = split_word(rest);
        let (min, max) = match flag {
            "-blendu" | "-blendv" | "-cc" | "-clamp" | "-bm" | "-boost" | "-texres" | "-imfchan" | "-type" => (1, 1),
            "-mm" => (2, 2),
            "-o" | "-s" | "-t" => (1, 3),
            _ => {
                s.file = spec.split_ascii_whitespace().last().unwrap_or("");
                return Ok(s);
            }
        };
        rest = after;
        for k in 0..max {
            let (value, after) = split_word(rest);
            if value.is_empty() {
                return Err(format!("`{flag}` needs a value"));
            }
            if k >= min && value.parse::<f32>().is_err() {
                break;
            }
            match flag {
                "-clamp" => {
                    s.clamp = match value {
                        "on" => true,
                        "off" => false,
                        _ => return Err(format!("`-clamp` takes `on` or `off`, not `{value}`")),
                    }
                }
                "-s" => s.scale[k] = number(flag, value)?,
                "-o" => s.offset[k] = number(flag, value)?,
                "-bm" => s.bump_multiplier = number(flag, value)?,
                _ => {}
            }
            rest = after;
        }
    }
    s.file = rest;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `files` (name, text) into a fresh scratch folder and returns it.
    fn scratch(test: &str, files: &[(&str, &str)]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rt-obj-test-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in files {
            std::fs::write(dir.join(name), text).unwrap();
        }
        dir
    }

    fn obj_error(test: &str, text: &str) -> SceneError {
        let dir = scratch(test, &[("t.obj", text)]);
        load(&dir.join("t.obj"), &mut Vec::new()).expect_err("should be an error")
    }

    #[test]
    fn texture_options_are_read_or_skipped() {
        let file = |spec| texture_statement(spec).unwrap().file;
        assert_eq!(file("wood.png"), "wood.png");
        assert_eq!(file("-s 2 2 1 -o 0.5 textures/checker.png"), "textures/checker.png");
        assert_eq!(file("-o 0.1 diffuse.jpg"), "diffuse.jpg");
        assert_eq!(file("-clamp on -bm 0.5 -mm 0 1 -type sphere sky.png"), "sky.png");
        assert_eq!(file("this diffuse texture has spaces.jpg"), "this diffuse texture has spaces.jpg");
        assert_eq!(file("-unknown x y.png"), "y.png");

        let s = texture_statement("-clamp on -s 2 3 -o 0.5 0.25 0.125 -bm 0.75 a b.png").unwrap();
        assert_eq!(
            s,
            TextureStatement {
                file: "a b.png",
                clamp: true,
                scale: [2.0, 3.0, 1.0],
                offset: [0.5, 0.25, 0.125],
                bump_multiplier: 0.75
            }
        );
        let s = texture_statement("-clamp off -s 4 w.png").unwrap();
        assert_eq!((s.clamp, s.scale, s.offset, s.bump_multiplier), (false, [4.0, 1.0, 1.0], [0.0; 3], 1.0));
        let e = |spec| texture_statement(spec).unwrap_err();
        assert_eq!(e("-clamp maybe w.png"), "`-clamp` takes `on` or `off`, not `maybe`");
        assert_eq!(e("-s x w.png"), "`-s` takes numbers, not `x`");
        assert_eq!(e("-bm"), "`-bm` needs a value");
    }

    #[test]
    fn bad_faces_and_numbers_name_the_line() {
        let v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let cases: &[(&str, usize, &str)] = &[
            (&format!("{v3}f 1 2\n"), 4, "at least 3 vertices, this one has 2"),
            (&format!("{v3}f 1 2 3\nf 1 2 4\nf 1 2 9\n"), 5, "vertex index 4, but the file has only 3 vertices"),
            (&format!("{v3}f -1 -2 -4\n"), 4, "relative vertex index -4, but only 3"),
            (&format!("{v3}f 1/0 2 3\n"), 4, "texture coordinate index 0"),
            (&format!("{v3}f 1/x 2 3\n"), 4, "bad face vertex `1/x`"),
            (&format!("{v3}f 1/1/1/1 2 3\n"), 4, "bad face vertex"),
            (&format!("{v3}usemtl\n"), 4, "needs a material name"),
            ("v 0 0 0\nv 1 zero 0\n", 2, "`zero` is not a number"),
            ("v 0 0\n", 1, "needs 3 numbers, found 2"),
            ("v 0 0 0\nvn 0 nan 1\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", 2, "not a finite"),
            ("v 0 0 0 0\n", 1, "w = 0"),
        ];
        for (k, &(text, line, message)) in cases.iter().enumerate() {
            let e = obj_error(&format!("bad{k}"), text);
            assert_eq!(e.line, Some(line), "{text:?}: {e}");
            assert!(e.message.contains(message), "{text:?}: `{e}` should contain `{message}`");
        }
    }

    #[test]
    fn materials_map_and_missing_ones_warn() {
        let mtl = "newmtl glass\nKd 0.5 0.25 0\nKa 0.25 0.25 0.25\nKs 0.5 0.5 0.5\nNi 1.5\nd 0.25\nillum 7\n\
                   map_Kd -s 2 2 1 tex/wood.png\nnewmtl mirror\nKs 0.9 0.9 0.9\nillum 3\n";
        // The mesh has no vt: the map_Kd is a warning and glass stays untextured.
        let obj = "mtllib m.mtl\nmtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl glass\nf 1 2 3\n\
                   usemtl nowhere\nf 1 2 3\nusemtl mirror\nf 3 2 1\n";
        let dir = scratch("mtl", &[("m.mtl", mtl), ("t.obj", obj)]);
        let mut warnings = Vec::new();
        let model = load(&dir.join("t.obj"), &mut warnings).unwrap();
        let names: Vec<&str> = model.materials.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["glass", "mirror", "default"]);
        assert_eq!(model.mesh.triangle_materials, [2, 0, 2, 1]);
        let glass = &model.materials[0];
        assert_eq!(glass.color, Rgb::new(0.5, 0.25, 0.0));
        assert_eq!((glass.ka, glass.kd, glass.ks, glass.ior, glass.fresnel), (0.5, 1.0, 0.5, 1.5, true));
        assert_eq!((glass.kt, glass.kr, glass.specular_color), (Rgb::splat(0.75), Rgb::splat(0.5), Rgb::ONE));
        assert!(glass.textures.is_empty() && model.textures.is_empty());
        let mirror = &model.materials[1];
        assert_eq!((mirror.color, mirror.ka, mirror.kr, mirror.kt), (Rgb::splat(0.8), 0.1, Rgb::splat(0.9), Rgb::ZERO));
        assert_eq!(mirror.shininess, 32.0);
        assert_eq!(warnings.len(), 3, "{warnings:?}");
        assert!(
            warnings[0].contains("t.obj:2: material library not loaded") && warnings[0].contains("gone.mtl"),
            "{warnings:?}"
        );
        assert!(warnings[1].contains("t.obj:9: no material library defines `nowhere` (line 9);"), "{warnings:?}");
        let missing = format!(
            "{}:8: `map_Kd`: texture file `{}` not found; material `glass` is untextured",
            dir.join("m.mtl").display(),
            dir.join("tex/wood.png").display()
        );
        assert_eq!(warnings[2], missing);
    }

    #[test]
    fn map_kd_and_bump_bind_textures_once() {
        let mtl = "newmtl a\nKd 1 1 1\nmap_Kd -clamp on -s 2 4 -o 0.5 0.25 tex.png\nbump -bm 0.25 height.png\n\
                   newmtl b\nmap_Kd -s 2 4 -o 0.5 0.25 -clamp on tex.png\nnewmtl c\nmap_Kd tex.png\n\
                   newmtl d\nmap_Kd -clamp sometimes tex.png\n";
        let quad = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
        let obj = format!(
            "mtllib m.mtl\n{quad}usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 2/2 3/3\nusemtl c\nf 1/1 3/3 2/2\n\
             usemtl d\nf 1/1 3/3 2/2\n"
        );
        let dir = scratch("maps", &[("m.mtl", mtl), ("t.obj", &obj)]);
        let png = crate::image::Image::filled(2, 2, Rgb::splat(0.5));
        png.write_png(dir.join("tex.png")).unwrap();
        png.write_png(dir.join("height.png")).unwrap();
        let mut warnings = Vec::new();
        let model = load(&dir.join("t.obj"), &mut warnings).unwrap();
        let [a, b, c, d] = &model.materials[..] else { panic!("{:?}", model.materials) };
        // a and b bind the same image with the same options: one texture.
        assert_eq!(
            (a.textures.color, b.textures.color, c.textures.color, d.textures.color),
            (Some(0), Some(0), Some(2), None)
        );
        assert_eq!(a.textures.bump, Some(Bump { texture: 1, scale: 0.25 }));
        assert_eq!(model.textures.len(), 3);
        let [tex, height, plain] = &model.textures[..] else { unreachable!() };
        assert_eq!(tex.kind, TextureKind::Image { path: dir.join("tex.png"), encoding: Encoding::Srgb });
        assert_eq!(height.kind, TextureKind::Image { path: dir.join("height.png"), encoding: Encoding::Linear });
        assert_eq!((tex.wrap, plain.wrap, plain.transform.is_none()), (Some([Wrap::Clamp; 2]), None, true));
        assert_eq!((tex.origin.file.as_deref(), tex.origin.line), (Some(dir.join("m.mtl").as_path()), Some(3)));
        // -s 2 4 -o 0.5 0.25: the pattern at uv is the image at (2u + 0.5, 4v + 0.25).
        let t = tex.transform.as_ref().unwrap();
        let at = t.object_from_world.transform_point3(Vec3::new(0.25, 0.5, 0.0));
        assert_eq!(at, Vec3::new(1.0, 2.25, 0.0));
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0].ends_with(
                "m.mtl:10: `map_Kd`: `-clamp` takes `on` or `off`, not `sometimes`; material `d` is untextured"
            ),
            "{warnings:?}"
        );

        // The same library on a mesh without vt: a warning per used material, no texture.
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl c\nf 1 2 3\n";
        let dir2 = scratch("maps-novt", &[("m.mtl", mtl), ("t.obj", obj)]);
        png.write_png(dir2.join("tex.png")).unwrap();
        png.write_png(dir2.join("height.png")).unwrap();
        let mut warnings = Vec::new();
        let model = load(&dir2.join("t.obj"), &mut warnings).unwrap();
        assert!(model.textures.is_empty() && model.materials.iter().all(|m| m.textures.is_empty()));
        assert_eq!(warnings.len(), 1, "{warnings:?}"); // c's map_Kd; a and d are not used
        assert!(warnings[0].contains("m.mtl:8: `map_Kd` on a mesh without texture coordinates (vt)"), "{warnings:?}");
    }

    #[test]
    fn a_broken_library_warns_with_its_line_and_does_not_panic() {
        let dir = scratch(
            "broken",
            &[
                ("m.mtl", "newmtl a\nKd 1 1\n"),
                ("t.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"),
            ],
        );
        let mut warnings = Vec::new();
        let model = load(&dir.join("t.obj"), &mut warnings).unwrap();
        assert_eq!(model.materials, [Material::default()]);
        assert!(
            warnings[0].contains("t.obj:1:") && warnings[0].contains("m.mtl:2: `Kd` needs 3 numbers"),
            "{warnings:?}"
        );
    }

    #[test]
    fn no_usemtl_means_no_materials() {
        let dir = scratch("plain", &[("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n")]);
        let model = load(&dir.join("t.obj"), &mut Vec::new()).unwrap();
        assert!(model.materials.is_empty() && model.mesh.triangle_materials.is_empty());
        assert_eq!(model.mesh.triangles.len(), 2);
    }
}
