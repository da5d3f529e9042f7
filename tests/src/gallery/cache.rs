//! The render cache: a render is reused when the scene, the stage, its options and
//! the code that renders are all unchanged.
//!
//! The key hashes the scene file's bytes and the loaded scene itself (meshes and the
//! gallery's resolution included), the stage and its sampling, the workspace version,
//! and the *code identity*: the git tree ids of the render sources
//! ([`super::stages::RENDER_SOURCES`]: `common`, the stage crates, the stage table,
//! `Cargo.lock`) at `HEAD`, plus any uncommitted change to them. A commit that touches
//! only the page therefore keeps the cache; one that touches a stage renders anew.
//! Without git the running executable's bytes stand in for the code.
//!
//! An entry is a folder `OUT/cache/<key>/` holding the image and the AOVs as EXR
//! (linear floats, exact) and `meta.json`, written last, so that an interrupted
//! write is never taken for an entry.

use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;

use common::image::{Channel, Image, read_image};
use serde::{Deserialize, Serialize};

use super::stages::RENDER_SOURCES;

/// What the code that renders is.
#[derive(Clone, Debug)]
pub struct CodeIdentity {
    /// The commit at `HEAD` (`+dirty` when the render sources have uncommitted
    /// changes), or `unknown` without git.
    pub commit: String,
    /// A hash of everything the renders depend on.
    pub hash: String,
}

fn git(root: &Path, args: &[&str]) -> Option<Vec<u8>> {
    let out = Command::new("git").arg("-C").arg(root).args(args).output().ok()?;
    out.status.success().then_some(out.stdout)
}

/// A 128-bit hex digest of `parts` (two SipHash passes with different prefixes).
#[must_use]
pub fn digest(parts: &[&[u8]]) -> String {
    let half = |salt: u8| {
        let mut h = DefaultHasher::new();
        salt.hash(&mut h);
        for p in parts {
            p.hash(&mut h);
        }
        h.finish()
    };
    format!("{:016x}{:016x}", half(1), half(2))
}

/// The identity of the render code in the workspace at `root`.
#[must_use]
pub fn code_identity(root: &Path) -> CodeIdentity {
    let mut args = vec!["ls-tree", "HEAD", "--"];
    args.extend(RENDER_SOURCES);
    let (Some(head), Some(trees)) = (git(root, &["rev-parse", "HEAD"]), git(root, &args)) else {
        let exe = std::env::current_exe().and_then(std::fs::read).unwrap_or_default();
        return CodeIdentity { commit: "unknown".into(), hash: digest(&[&exe]) };
    };
    let mut diff_args = vec!["diff", "HEAD", "--"];
    diff_args.extend(RENDER_SOURCES);
    let diff = git(root, &diff_args).unwrap_or_default();
    let mut untracked_args = vec!["ls-files", "--others", "--exclude-standard", "--"];
    untracked_args.extend(RENDER_SOURCES);
    let untracked = git(root, &untracked_args).unwrap_or_default();
    let mut extra = Vec::new();
    for name in String::from_utf8_lossy(&untracked).lines() {
        extra.extend_from_slice(name.as_bytes());
        extra.extend(std::fs::read(root.join(name)).unwrap_or_default());
    }
    let commit = String::from_utf8_lossy(&head).trim().chars().take(12).collect::<String>();
    let dirty = !diff.is_empty() || !untracked.is_empty();
    CodeIdentity {
        commit: if dirty { format!("{commit}+dirty") } else { commit },
        hash: digest(&[&trees, &diff, &extra]),
    }
}

/// The statistics of a cached render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// Seconds tracing.
    pub seconds_render: f64,
    /// Seconds building.
    pub seconds_build: f64,
    /// Render threads.
    pub threads: usize,
    /// Camera rays.
    pub rays_primary: u64,
    /// Camera rays that hit.
    pub hits_primary: u64,
    /// Shadow rays.
    pub rays_shadow: u64,
    /// Reflection rays.
    pub rays_reflect: u64,
    /// Refraction rays.
    pub rays_refract: u64,
    /// Nodes visited.
    pub nodes_visited: u64,
    /// Primitives tested.
    pub primitive_tests: u64,
    /// NaN or infinite samples.
    pub non_finite_samples: u64,
}

/// A render as the gallery keeps it.
pub struct CachedRender {
    /// The image (linear).
    pub image: Image,
    /// Traversal work per pixel.
    pub cost: Option<Channel>,
    /// Primary rays per pixel.
    pub density: Option<Channel>,
    /// Secondary rays per pixel.
    pub tree: Option<Channel>,
    /// Its statistics.
    pub meta: Meta,
}

/// The cache folder.
pub struct Cache {
    dir: PathBuf,
}

impl Cache {
    /// The cache in `dir` (created when first written).
    #[must_use]
    pub fn new(dir: PathBuf) -> Self {
        Self { dir }
    }

    /// The entry `key`, if it is there and whole.
    #[must_use]
    pub fn get(&self, key: &str) -> Option<CachedRender> {
        let dir = self.dir.join(key);
        let meta: Meta = serde_json::from_slice(&std::fs::read(dir.join("meta.json")).ok()?).ok()?;
        let channel = |name: &str| {
            let p = dir.join(format!("{name}.exr"));
            p.is_file().then(|| Channel::read_exr(&p).ok()).flatten()
        };
        Some(CachedRender {
            image: read_image(dir.join("image.exr")).ok()?,
            cost: channel("cost"),
            density: channel("density"),
            tree: channel("tree"),
            meta,
        })
    }

    /// Stores `render` as entry `key`.
    ///
    /// # Errors
    /// When the files cannot be written.
    pub fn put(&self, key: &str, render: &CachedRender) -> Result<(), String> {
        let dir = self.dir.join(key);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        render.image.write_exr(dir.join("image.exr")).map_err(|e| e.to_string())?;
        for (name, c) in [("cost", &render.cost), ("density", &render.density), ("tree", &render.tree)] {
            if let Some(c) = c {
                c.write_exr(dir.join(format!("{name}.exr"))).map_err(|e| e.to_string())?;
            }
        }
        let json = serde_json::to_vec_pretty(&render.meta).map_err(|e| e.to_string())?;
        common::image::write_atomic(dir.join("meta.json"), &json).map_err(|e| e.to_string())
    }
}
