//! Which scenes the gallery renders, and loading them at the gallery's size.

use std::path::{Path, PathBuf};

use common::scene::{self, Scene};

/// One scene of the gallery.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneSpec {
    /// Short name: the file's stem (`default` for the embedded default scene).
    pub name: String,
    /// The scene file, or `None` for the embedded default scene.
    pub file: Option<PathBuf>,
}

/// A scene the gallery wanted but could not render, and why.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Skipped {
    /// The scene's name.
    pub scene: String,
    /// Why it was left out.
    pub reason: String,
}

/// The SPD scenes of the default gallery (from `../shared/scenes/spd/`): Haines'
/// sphereflake (a mirror, three lights, 820 spheres) and his fractal mountain
/// (2,048 triangles) with four spheres, mirror and glass.
pub const SPD_SCENES: [&str; 2] = ["balls_s3", "mount_s5"];

/// The project's own scenes of the default gallery, in order, besides the embedded
/// default and the course scenes (`scenes/aN-course.toml`, all that exist).
pub const OWN_SCENES: [&str; 2] = ["whitted-1980", "cornell-box"];

/// The default gallery: the embedded default scene, every course scene in
/// `scenes/` (`a1-course` … `a7-course`, as far as they exist), the Whitted scene, the
/// Cornell box and [`SPD_SCENES`] when the shared scene folder is there.
#[must_use]
pub fn default_scenes(root: &Path) -> (Vec<SceneSpec>, Vec<Skipped>) {
    let own =
        |name: &str| SceneSpec { name: name.into(), file: Some(root.join("scenes").join(format!("{name}.toml"))) };
    let mut specs = vec![SceneSpec { name: "default".into(), file: None }];
    specs
        .extend((1..=7).map(|n| own(&format!("a{n}-course"))).filter(|s| s.file.as_ref().is_some_and(|f| f.is_file())));
    specs.extend(OWN_SCENES.iter().map(|n| own(n)));
    let mut skipped = Vec::new();
    match scene::find_shared_scenes(root) {
        Some(shared) => specs.extend(
            SPD_SCENES
                .iter()
                .map(|n| SceneSpec { name: (*n).into(), file: Some(shared.join("spd").join(format!("{n}.nff"))) }),
        ),
        None => skipped.extend(SPD_SCENES.iter().map(|n| Skipped {
            scene: (*n).into(),
            reason: format!(
                "the shared scene folder (../shared/scenes, or ${}) was not found",
                scene::SHARED_SCENES_ENV
            ),
        })),
    }
    (specs, skipped)
}

/// The scenes a `--scenes` list names: each item is a name of the default gallery
/// (`default`, `a5-course`, `balls_s2`, …), the stem of a scene in `scenes/` or in the
/// shared `spd/` folder, or a path to a scene file.
///
/// # Errors
/// An item that names no scene, listing the names that exist.
pub fn select(root: &Path, list: &str) -> Result<(Vec<SceneSpec>, Vec<Skipped>), String> {
    let (all, skipped_all) = default_scenes(root);
    let mut specs = Vec::new();
    let mut skipped = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if let Some(s) = all.iter().find(|s| s.name == item) {
            specs.push(s.clone());
        } else if let Some(s) = skipped_all.iter().find(|s| s.scene == item) {
            skipped.push(s.clone());
        } else if let Some(file) = find_file(root, item) {
            let name = file.file_stem().map_or_else(|| item.to_string(), |s| s.to_string_lossy().into_owned());
            specs.push(SceneSpec { name, file: Some(file) });
        } else {
            let names: Vec<_> = all.iter().map(|s| s.name.as_str()).collect();
            return Err(format!(
                "--scenes: no scene `{item}` (the gallery's scenes: {}; or give a file)",
                names.join(", ")
            ));
        }
    }
    if specs.is_empty() && skipped.is_empty() {
        return Err("--scenes: the list is empty".into());
    }
    Ok((specs, skipped))
}

fn find_file(root: &Path, item: &str) -> Option<PathBuf> {
    let direct = PathBuf::from(item);
    if direct.is_file() {
        return Some(direct);
    }
    let own = root.join("scenes").join(format!("{item}.toml"));
    if own.is_file() {
        return Some(own);
    }
    let spd = scene::find_shared_scenes(root)?.join("spd").join(format!("{item}.nff"));
    spd.is_file().then_some(spd)
}

/// A loaded scene at the gallery's size, and the bytes of its file.
pub struct Loaded {
    /// The scene, resized.
    pub scene: Scene,
    /// The scene file's contents (the embedded text for the default scene).
    pub source: Vec<u8>,
    /// The loader's warnings.
    pub warnings: Vec<String>,
}

/// Loads `spec` and sets its width to `width`, keeping its aspect ratio.
///
/// # Errors
/// The loader's message (file, line and what is wrong), or an impossible camera.
pub fn load(spec: &SceneSpec, width: u32) -> Result<Loaded, String> {
    let mut warnings = Vec::new();
    let (mut scene, source) = match &spec.file {
        None => (
            scene::default_scene(&mut warnings).map_err(|e| e.to_string())?,
            scene::DEFAULT_SCENE_TOML.as_bytes().to_vec(),
        ),
        Some(path) => {
            let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
            (scene::load(path, &mut warnings).map_err(|e| e.to_string())?, bytes)
        }
    };
    let (w, h) = (scene.settings.width.max(1), scene.settings.height.max(1));
    scene.settings.width = width;
    scene.settings.height = ((f64::from(width) * f64::from(h) / f64::from(w)).round() as u32).max(2);
    common::camera::Camera::new(scene.camera, scene.settings.width, scene.settings.height)
        .map_err(|m| format!("{}: camera: {m}", spec.name))?;
    Ok(Loaded { scene, source, warnings })
}
