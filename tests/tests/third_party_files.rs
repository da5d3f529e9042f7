//! The third-party files (`../shared/scenes`) load with the counts
//! `shared/scenes/SOURCES.md` documents, and the broken ones among them are errors
//! naming the file and the line. (These were unit tests of `common`'s loaders and
//! of the a1-casting binary; they live here so that, like every test that needs
//! the third-party scenes, they are listed as ignored where the folder is missing
//! and fail under `CI=true`: see `tests::shared_scenes`.)

use std::path::{Path, PathBuf};

use common::color::Rgb;
use common::math::{DVec3, Vec3};
use common::scene::{self, Material, Object, Shape, nff, obj, polygon, smf};
use tests::shared_scenes;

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

// ---------------------------------------------------------------------------
// NFF (was common/src/scene/nff.rs)

/// Loads every SPD scene and checks its primitives and lights against the table in
/// `shared/scenes/SOURCES.md` §1.
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn every_spd_file_loads_with_the_documented_counts() {
    let shared = shared_scenes();
    // (file, s, c, p, pp, lights), from SOURCES.md §1. One difference: teapot_s1 has
    // 56 `pp` in the file, 4 of them of zero area (three collinear vertices, on the
    // spout's rim); they are left out, so 52 `pp` objects remain.
    let table: [(&str, usize, usize, usize, usize, usize); 53] = [
        ("balls_s1", 10, 0, 1, 0, 3),
        ("balls_s2", 91, 0, 1, 0, 3),
        ("balls_s2_tess", 0, 0, 1, 9828, 3),
        ("balls_s3", 820, 0, 1, 0, 3),
        ("balls_s4", 7381, 0, 1, 0, 3),
        ("gears_s1", 0, 0, 147, 0, 5),
        ("gears_s2", 0, 0, 1169, 0, 5),
        ("gears_s3", 0, 0, 3943, 0, 5),
        ("gears_s4", 0, 0, 9345, 0, 5),
        ("jacks_s1", 6, 3, 0, 0, 1),
        ("jacks_s2", 54, 27, 0, 0, 1),
        ("jacks_s3", 438, 219, 0, 0, 1),
        ("lattice_s1", 8, 12, 0, 0, 6),
        ("lattice_s1_tess", 0, 0, 0, 1152, 6),
        ("lattice_s2", 27, 54, 0, 0, 6),
        ("lattice_s3", 64, 144, 0, 0, 6),
        ("mount_s1", 4, 0, 8, 0, 1),
        ("mount_s2", 4, 0, 32, 0, 1),
        ("mount_s3", 4, 0, 128, 0, 1),
        ("mount_s3_tess", 0, 0, 128, 432, 1),
        ("mount_s4", 4, 0, 512, 0, 1),
        ("mount_s5", 4, 0, 2048, 0, 1),
        ("mount_s6", 4, 0, 8192, 0, 1),
        ("rings_s1", 30, 30, 1, 0, 3),
        ("rings_s1_tess", 0, 0, 1, 3960, 3),
        ("rings_s2", 150, 150, 1, 0, 3),
        ("rings_s3", 420, 420, 1, 0, 3),
        ("rings_s7", 4200, 4200, 1, 0, 3),
        ("sample_s1", 0, 1, 16, 864, 1),
        ("shells_s1", 361, 0, 0, 0, 1),
        ("shells_s2", 721, 0, 0, 0, 1),
        ("shells_s3", 1441, 0, 0, 0, 1),
        ("sombrero_s1", 0, 0, 1922, 0, 1),
        ("sombrero_s2", 0, 0, 7938, 0, 1),
        ("teapot_s1", 0, 0, 1, 52, 2), // SOURCES.md: pp×56, of which 4 have zero area
        ("teapot_s2", 0, 0, 4, 240, 2),
        ("teapot_s3", 0, 0, 9, 552, 2),
        ("teapot_s6", 0, 0, 36, 2256, 2),
        ("teapot_s12", 0, 0, 144, 9120, 2),
        ("tetra_s1", 0, 0, 4, 0, 1),
        ("tetra_s2", 0, 0, 16, 0, 1),
        ("tetra_s3", 0, 0, 64, 0, 1),
        ("tetra_s4", 0, 0, 256, 0, 1),
        ("tetra_s5", 0, 0, 1024, 0, 1),
        ("tetra_s6", 0, 0, 4096, 0, 1),
        ("tree_s1", 3, 3, 1, 0, 7),
        ("tree_s2", 7, 7, 1, 0, 7),
        ("tree_s3", 15, 15, 1, 0, 7),
        ("tree_s3_tess", 0, 0, 1, 1980, 7),
        ("tree_s4", 31, 31, 1, 0, 7),
        ("tree_s5", 63, 63, 1, 0, 7),
        ("tree_s8", 511, 511, 1, 0, 7),
        ("tree_s11", 4095, 4095, 1, 0, 7),
    ];
    let dir = shared.join("spd");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str()?.strip_suffix(".nff").map(String::from))
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = table.iter().map(|r| r.0.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed, "the table lists exactly the .nff files of spd/");

    for (name, s, c, p, pp, lights) in table {
        let path = dir.join(format!("{name}.nff"));
        let mut warnings = Vec::new();
        let scene = nff::load(&path, &mut warnings).unwrap_or_else(|e| panic!("{e}"));
        let count = |k: &str| scene.objects.iter().filter(|o| kind(o) == k).count();
        let got = (count("s"), count("c"), count("p"), count("pp"), scene.lights.len());
        assert_eq!(got, (s, c, p, pp, lights), "{name}: (s, c, p, pp, lights)");
        let expected_warnings = usize::from(name == "teapot_s1");
        assert_eq!(warnings.len(), expected_warnings, "{name}: {warnings:?}");
        if name == "teapot_s1" {
            assert!(warnings[0].contains("dropped 4 zero-area triangles; 4 polygons"), "{warnings:?}");
        }
    }

    let gears = nff::load(&dir.join("gears_s4.nff"), &mut Vec::new()).unwrap();
    assert_eq!(gears.triangle_count(), 36610);
    // Every polygon (the concave gear faces too) is cut into triangles that keep its
    // winding and cover exactly its area (|Newell normal| is twice the area).
    for o in &gears.objects {
        let Shape::Mesh(m) = &o.shape else { panic!("gears has only polygons") };
        let p: Vec<DVec3> = m.positions.iter().map(|v| v.as_dvec3()).collect();
        let newell: DVec3 = (0..p.len()).map(|i| (p[i] - p[0]).cross(p[(i + 1) % p.len()] - p[0])).sum();
        let mut area = 0.0;
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| p[i as usize]);
            let cross = (b - a).cross(c - a);
            assert!(cross.dot(newell) > 0.0, "{}: a triangle is turned over", m.source);
            area += cross.length();
        }
        assert!((area - newell.length()).abs() <= 1e-4 * newell.length(), "{}: area {area} vs {newell}", m.source);
    }
    let mount = nff::load(&dir.join("mount_s6.nff"), &mut Vec::new()).unwrap();
    let glass: Vec<&Material> =
        mount.objects.iter().filter(|o| kind(o) == "s").map(|o| &mount.materials[o.material as usize]).collect();
    assert_eq!(glass.len(), 4);
    assert!(glass.iter().all(|m| m.kt == Rgb::splat(0.9) && m.ior == 1.5), "{glass:?}");
}

// ---------------------------------------------------------------------------
// Concave polygons (was common/src/scene/polygon.rs)

/// Signed area (shoelace) of a polygon in the xy plane.
fn shoelace(pts: &[Vec3]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let (a, b) = (pts[i].as_dvec3(), pts[(i + 1) % n].as_dvec3());
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        / 2.0
}

/// Whether some corner of the xy polygon turns against its orientation (a reflex
/// corner: the polygon is concave).
fn has_a_reflex_corner(pts: &[Vec3]) -> bool {
    let n = pts.len();
    let sign = shoelace(pts).signum();
    (0..n).any(|i| {
        let [a, b, c] = [pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]].map(Vec3::as_dvec3);
        sign * (b - a).cross(c - b).z < 0.0
    })
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn a_gear_face_from_gears_s1() {
    let shared = shared_scenes();
    let text = std::fs::read_to_string(shared.join("spd/gears_s1.nff")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let start = lines.iter().position(|l| l.trim() == "p 144").expect("a `p 144`");
    let pts: Vec<Vec3> = lines[start + 1..start + 145]
        .iter()
        .map(|l| {
            let v: Vec<f32> = l.split_whitespace().map(|w| w.parse().unwrap()).collect();
            Vec3::new(v[0], v[1], v[2])
        })
        .collect();
    assert!(has_a_reflex_corner(&pts), "the gear face is concave");
    let tris = polygon::triangulate(&pts).unwrap();
    assert_eq!(tris.len(), 142);
    // Compare in the projection onto the plane the face lies in (z = const here).
    let normal = if shoelace(&pts) > 0.0 { 1.0 } else { -1.0 };
    let mut total = 0.0;
    for t in &tris {
        let [a, b, c] = t.map(|i| pts[i as usize].as_dvec3());
        let area = normal * (b - a).cross(c - a).z / 2.0;
        assert!(area >= 0.0, "triangle {t:?} has the wrong orientation");
        total += area;
    }
    let expect = normal * shoelace(&pts);
    assert!((total - expect).abs() <= 1e-4 * expect, "areas sum to {total}, face is {expect}");
}

// ---------------------------------------------------------------------------
// OBJ/MTL (was common/src/scene/obj.rs)

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn every_shared_obj_loads() {
    let shared = shared_scenes();
    let mut files = Vec::new();
    let mut dirs = vec![shared.join("obj")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() && !p.ends_with("invalid_tinyobjloader") {
                dirs.push(p);
            } else if p.extension().is_some_and(|e| e == "obj") {
                files.push(p);
            }
        }
    }
    assert!(files.len() >= 25, "{files:?}");
    for file in &files {
        let model = obj::load(file, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"));
        assert!(!model.mesh.triangles.is_empty(), "{}", file.display());
        let m = &model.mesh;
        if !model.materials.is_empty() {
            assert_eq!(m.triangle_materials.len(), m.triangles.len());
            assert!(m.triangle_materials.iter().all(|&i| (i as usize) < model.materials.len()));
        }
        assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
    }
    let count = |f: &str| {
        let m = obj::load(&shared.join("obj").join(f), &mut Vec::new()).unwrap().mesh;
        (m.triangles.len() + m.dropped_degenerate, !m.normals.is_empty(), !m.uvs.is_empty())
    };
    assert_eq!(count("spot/spot_quadrangulated.obj"), (5856, false, true));
    assert_eq!(count("bunny/stanford-bunny.obj"), (69451, false, false));
    assert_eq!(count("suzanne/suzanne.obj"), (968, true, false));
    assert_eq!(count("teapot/teapot.obj"), (6320, false, false));
    assert_eq!(count("tobj_tests/quad.obj").0, 5);

    let model = obj::load(&shared.join("obj/cornell_box_mcguire/CornellBox-Original.obj"), &mut Vec::new()).unwrap();
    let right = model.materials.iter().find(|m| m.name == "rightWall").unwrap();
    assert_eq!(right.color, Rgb::new(0.14, 0.45, 0.091));
    let model = obj::load(&shared.join("obj/cornell_box_mcguire/CornellBox-Sphere.obj"), &mut Vec::new()).unwrap();
    let glass = model.materials.iter().find(|m| m.name == "rightSphere").unwrap();
    assert_eq!((glass.ior, glass.fresnel, glass.kt), (2.5, true, Rgb::splat(0.9)));
    let mut warnings = Vec::new();
    let model =
        obj::load(&shared.join("obj/cornell_box_tinyobjloader/cornell_box_multimaterial.obj"), &mut warnings).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let kd = |name: &str| model.materials.iter().find(|m| m.name == name).unwrap().color;
    assert_eq!((kd("red"), kd("green"), kd("white")), (Rgb::new(1.0, 0.0, 0.0), Rgb::new(0.0, 1.0, 0.0), Rgb::ONE));
    let green = model.materials.iter().position(|m| m.name == "green").unwrap() as u32;
    assert_eq!(model.mesh.triangle_materials.iter().filter(|&&i| i == green).count(), 2 + 4); // wall + 2 block faces
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn invalid_objs_are_errors_with_a_line() {
    let shared = shared_scenes();
    let dir = shared.join("obj/invalid_tinyobjloader");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let file = entry.unwrap().path();
        if file.extension().is_none_or(|e| e != "obj") || file.ends_with("missing_material_file.obj") {
            continue;
        }
        let e = obj::load(&file, &mut Vec::new()).expect_err(&file.display().to_string());
        assert!(e.line.is_some(), "{e}");
        checked += 1;
    }
    assert_eq!(checked, 6);
    let line_of = |f: &str| obj::load(&dir.join(f), &mut Vec::new()).unwrap_err().line;
    assert_eq!(line_of("test-nan.obj"), Some(12)); // v nan -nan nan
    assert_eq!(line_of("invalid-face-definition.obj"), Some(15)); // f 1
    assert_eq!(line_of("issue-140-zero-face-idx.obj"), Some(16)); // f 0/0/0 …
    assert_eq!(line_of("invalid_index_tobj.obj"), Some(12)); // f 4 5 7
    assert_eq!(line_of("invalid-relative-vertex-index.obj"), Some(1)); // f -4 -3 -2
    assert_eq!(line_of("invalid-relative-texture-index.obj"), Some(2)); // f 1/-1 1/-1 1/-2

    let mut warnings = Vec::new();
    let model = obj::load(&dir.join("missing_material_file.obj"), &mut warnings).unwrap();
    assert_eq!(model.materials, [Material::default()]);
    assert_eq!(model.mesh.triangles.len(), 36);
    assert!(!warnings.is_empty() && warnings[0].contains("missing_material_file.obj:11:"), "{warnings:?}");
}

// ---------------------------------------------------------------------------
// SMF (was common/src/scene/smf.rs)

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn reads_every_shared_smf_file() {
    let shared = shared_scenes();
    // (file, vertices, triangles, has normals), from shared/scenes/SOURCES.md.
    let expected = [
        ("bound-bunny_200.smf", 102, 200, false),
        ("bound-bunny_1k.smf", 502, 1000, false),
        ("bound-bunny_5k.smf", 2502, 5000, false),
        ("bound-lo-sphere.smf", 546, 1088, false),
        ("cube.smf", 8, 12, false),
        ("box.smf", 8, 12, false),
        ("octahedron.smf", 6, 8, false),
        ("icos.smf", 12, 20, false),
        ("sprellpsd.smf", 40, 48, false),
        ("supertoroid.smf", 64, 128, false),
        ("teapot.smf", 3644, 6320, false),
        ("bound-cow.smf", 2904, 5804, false),
        ("frog.smf", 7066, 14120, true),
        ("teddy.smf", 1598, 3192, false),
        ("penny3.smf", 3675, 7344, false),
    ];
    let mut files: Vec<String> = std::fs::read_dir(shared.join("smf"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|f| f.ends_with(".smf"))
        .collect();
    files.sort();
    let mut listed: Vec<String> = expected.iter().map(|e| e.0.to_string()).collect();
    listed.sort();
    assert_eq!(files, listed, "every shared .smf file has expected counts");
    for (file, vertices, triangles, normals) in expected {
        let mut warnings = Vec::new();
        let m = smf::load(&shared.join("smf").join(file), &mut warnings).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.positions.len(), vertices, "{file}");
        assert_eq!(m.triangles.len() + m.dropped_degenerate, triangles, "{file}");
        assert_eq!(m.dropped_degenerate, 0, "{file}");
        assert_eq!(!m.normals.is_empty(), normals, "{file}");
        assert_eq!(warnings.len(), usize::from(normals), "{file}: {warnings:?}"); // frog's colours
    }
    let e = smf::load(&shared.join("smf/invalid/dragon.smf"), &mut Vec::new()).unwrap_err();
    assert_eq!(e.line, Some(25419), "{e}");
    assert!(e.message.contains("index 0"), "{e}");
}

// ---------------------------------------------------------------------------
// Broken meshes inside a scene (was a1-casting/tests/cli.rs; the binary prints the
// same error and exits with 1, which cli.rs tests on the project's own files)

/// A TOML scene in a scratch folder whose only object is the mesh at `mesh`.
fn scene_with_mesh(test: &str, mesh: &Path) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rt-third-party-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    let text = format!(
        "[camera]\neye = [0, 0, 5]\ndirection = [0, 0, -1]\nup = [0, 1, 0]\nfov = 45\n\n[image]\nwidth = 16\nheight = 16\n\n\
         [[objects]]\nmesh = {{ file = {:?} }}\n",
        mesh.display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// Every broken third-party mesh, loaded as part of a scene, is an error whose
/// message names the mesh file and the line that is wrong: `file:line:`.
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn broken_third_party_meshes_name_the_file_and_line() {
    let shared = shared_scenes();
    let cases: &[(&str, usize)] = &[
        ("obj/invalid_tinyobjloader/invalid-face-definition.obj", 15), // f 1
        ("obj/invalid_tinyobjloader/invalid-relative-vertex-index.obj", 1), // f -4 -3 -2 with no vertices
        ("obj/invalid_tinyobjloader/invalid-relative-texture-index.obj", 2), // f 1/-1 1/-1 1/-2 with one vt
        ("obj/invalid_tinyobjloader/issue-140-zero-face-idx.obj", 16), // f 0/0/0 …
        ("obj/invalid_tinyobjloader/invalid_index_tobj.obj", 12),      // f 4 5 7 of 6 vertices
        ("obj/invalid_tinyobjloader/test-nan.obj", 12),                // v nan -nan nan
        ("smf/invalid/dragon.smf", 25419),                             // a face with index 0
    ];
    for (i, &(file, line)) in cases.iter().enumerate() {
        let mesh = shared.join(file);
        let e = scene::load(&scene_with_mesh(&format!("broken{i}"), &mesh), &mut Vec::new())
            .expect_err(&format!("{file} should be an error"));
        let text = e.to_string();
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        assert!(text.contains(&format!("{name}:{line}:")), "{file}: `{name}:{line}:` not in: {text}");
    }
}

/// A `usemtl` whose library is missing: a warning naming the OBJ file, the default
/// material, and a scene that renders.
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn missing_material_library_is_a_warning() {
    let shared = shared_scenes();
    let path = scene_with_mesh("mtl", &shared.join("obj/invalid_tinyobjloader/missing_material_file.obj"));
    let mut warnings = Vec::new();
    let scene = scene::load(&path, &mut warnings).unwrap_or_else(|e| panic!("{e}"));
    assert!(warnings.iter().any(|w| w.contains("missing_material_file.obj:11:")), "{warnings:?}");
    let Shape::Mesh(mesh) = &scene.objects[0].shape else { panic!("a mesh") };
    assert_eq!(mesh.triangles.len(), 36);
    let out = a1_casting::render(&scene, &common::render::RenderOptions::default()).unwrap();
    assert_eq!(out.stats.non_finite_samples, 0);
}
