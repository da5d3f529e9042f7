//! AOVs ("arbitrary output variables"): per-pixel facts about the primary hit,
//! written as EXR images beside the render.
//!
//! * `depth`: t along the unit primary ray (+inf on a miss);
//! * `normal`: the unit geometric normal, facing the camera (0 on a miss);
//! * `id`: the index of the hit object in scene order, an exact integer (−1 on a miss);
//! * `density`: how many primary rays the pixel's sampler traced (a4's adaptive
//!   supersampling shows where it refined), summing to the render's primary rays;
//! * `cost`: the traversal work of the pixel's rays — nodes visited plus primitives
//!   tested, over all its rays of every kind — summing to the render's totals (exact
//!   up to 2²⁴ per pixel, as f32 is; with
//!   brute force it is the primitive count times the rays; a3's BVH shows where the
//!   work goes: silhouettes, grazing floors, dense clusters);
//! * `tree`: the secondary rays (reflection + refraction, not shadow rays) that the
//!   pixel's samples spawned, summing to the render's reflection and refraction
//!   counts: a5's recursion and its weight cut-off show where the ray tree grows.
//!
//! Depth, normal and id come from a separate ray through each pixel centre, traced
//! only when asked for, so a render without AOVs pays nothing for them; density,
//! cost and tree are counted by the sampler itself, from the render's own rays.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::camera::Camera;
use crate::image::{Channel, Image, ImageError};
use crate::math::Vec3;
use crate::render::{Aggregate, Region, World};
use crate::stats::RayStats;

/// Which AOVs to produce.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AovSet {
    /// t of the primary hit.
    pub depth: bool,
    /// Geometric normal of the primary hit.
    pub normal: bool,
    /// Object index of the primary hit.
    pub id: bool,
    /// Primary rays per pixel.
    pub density: bool,
    /// Nodes visited plus primitives tested per pixel.
    pub cost: bool,
    /// Secondary (reflection + refraction) rays per pixel.
    pub tree: bool,
}

impl AovSet {
    /// The names accepted by [`AovSet::parse`].
    pub const NAMES: [&'static str; 6] = ["depth", "normal", "id", "density", "cost", "tree"];

    /// Parses a comma-separated list such as `depth,normal,id`.
    ///
    /// # Errors
    /// On a name that is not an AOV, saying which names are.
    pub fn parse(list: &str) -> Result<Self, String> {
        let mut set = Self::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "depth" => set.depth = true,
                "normal" => set.normal = true,
                "id" => set.id = true,
                "density" => set.density = true,
                "cost" => set.cost = true,
                "tree" => set.tree = true,
                other => return Err(format!("unknown AOV `{other}`; the AOVs are {}", Self::NAMES.join(", "))),
            }
        }
        Ok(set)
    }

    /// True when no AOV is requested.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        !(self.depth || self.normal || self.id || self.density || self.cost || self.tree)
    }
}

/// The AOV images of one render (those not requested are `None`).
#[derive(Debug, Default)]
pub struct AovBuffers {
    /// Depth (t along the unit camera ray).
    pub depth: Option<Channel>,
    /// Geometric normal.
    pub normal: Option<Image>,
    /// Object index.
    pub id: Option<Channel>,
    /// Primary rays per pixel.
    pub density: Option<Channel>,
    /// Nodes visited plus primitives tested per pixel.
    pub cost: Option<Channel>,
    /// Secondary rays per pixel.
    pub tree: Option<Channel>,
}

impl AovBuffers {
    /// Traces one ray through every pixel centre and records the requested AOVs
    /// (all but `density` and `cost`, which the sampler counts).
    pub fn render<A: Aggregate>(set: &AovSet, camera: &Camera, world: &World<'_, A>) -> Self {
        Self::render_region(set, camera, world, Region::full(camera.width(), camera.height()))
    }

    /// [`AovBuffers::render`] for the pixels of `region` only (the buffers are the
    /// region's size).
    pub fn render_region<A: Aggregate>(set: &AovSet, camera: &Camera, world: &World<'_, A>, region: Region) -> Self {
        if !(set.depth || set.normal || set.id) {
            return Self::default();
        }
        let (w, h) = (region.width(), region.height());
        let samples: Vec<(f32, Vec3, f32)> = (0..w * h)
            .into_par_iter()
            .map(|i| {
                let ray = camera.ray((region.x0 + i % w) as f32, (region.y0 + i / w) as f32);
                match world.intersect(&ray, &mut RayStats::default()) {
                    Some(hit) => (hit.t, hit.geometric_normal, hit.object as f32),
                    None => (f32::INFINITY, Vec3::ZERO, -1.0),
                }
            })
            .collect();
        Self {
            depth: set.depth.then(|| Channel::from_pixels(w, h, samples.iter().map(|s| s.0).collect())),
            normal: set.normal.then(|| Image::from_pixels(w, h, samples.iter().map(|s| s.1).collect())),
            id: set.id.then(|| Channel::from_pixels(w, h, samples.iter().map(|s| s.2).collect())),
            density: None,
            cost: None,
            tree: None,
        }
    }

    /// Writes each AOV to `<output stem>.<name>.exr` beside `output`, returning the paths.
    ///
    /// # Errors
    /// When a file cannot be written.
    pub fn write_beside(&self, output: &Path) -> Result<Vec<PathBuf>, ImageError> {
        let mut written = Vec::new();
        if let Some(n) = &self.normal {
            written.push(aov_path(output, "normal"));
            n.write_exr(&written[written.len() - 1])?;
        }
        let channels = [
            ("depth", &self.depth),
            ("id", &self.id),
            ("density", &self.density),
            ("cost", &self.cost),
            ("tree", &self.tree),
        ];
        for (name, channel) in channels {
            if let Some(c) = channel {
                written.push(aov_path(output, name));
                c.write_exr(&written[written.len() - 1])?;
            }
        }
        Ok(written)
    }
}

/// `out.png` + `depth` → `out.depth.exr`.
#[must_use]
pub fn aov_path(output: &Path, name: &str) -> PathBuf {
    let stem = output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "render".into());
    output.with_file_name(format!("{stem}.{name}.exr"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_lists() {
        let s = AovSet::parse("depth, id").unwrap();
        assert!(s.depth && s.id && !s.normal && !s.density);
        assert!(AovSet::parse("density").unwrap().density);
        assert!(AovSet::parse("cost").unwrap().cost);
        assert!(AovSet::parse("tree").unwrap().tree);
        assert!(AovSet::parse("").unwrap().is_empty());
        assert!(AovSet::parse("depth,colour").unwrap_err().contains("unknown AOV `colour`"));
    }

    #[test]
    fn paths_sit_beside_the_output() {
        assert_eq!(aov_path(Path::new("dir/out.png"), "depth"), PathBuf::from("dir/out.depth.exr"));
    }
}
