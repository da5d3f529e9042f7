//! The render loop, the only one in the workspace, and its three plug points.
//!
//! A stage builds a [`Pipeline`] from
//! * an [`Aggregate`]: how rays find their closest hit (a1 brute force, a3 a BVH);
//! * an [`ImageSampler`]: which image-plane points a pixel's colour is made of
//!   ([`PixelCenter`], a [`PixelSampler`], until a4 supersamples);
//! * an [`Integrator`]: what colour a ray returns given its hit (a1 flat colour,
//!   a2 Phong, a5 Whitted recursion).
//!
//! The loop hands rows to rayon and computes every pixel from its own inputs only,
//! so the image is bit-identical for any thread count and any scheduling; the
//! statistics are integer counts summed per row, exact in any order.
//!
//! Samplers hand the loop [`CameraSample`]s: an image-plane point and a lens
//! point. The camera turns each into a ray ([`Camera::sample_ray`]); the pinhole
//! ignores the lens point, a thin lens uses it for depth of field.

use std::time::Instant;

use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::aov::{AovBuffers, AovSet};
pub use crate::camera::CameraSample;

use crate::camera::Camera;
use crate::color::Rgb;
use crate::image::{Channel, Image};
use crate::ray::{Hit, Ray};
use crate::scene::Scene;
use crate::stats::RayStats;

/// How the scene is intersected.
pub trait Aggregate: Sync {
    /// The closest hit along `ray` with 0 < t < `t_max`, if any.
    fn intersect(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Hit>;

    /// Whether anything lies along `ray` with 0 < t < `t_max` (an any-hit query;
    /// an aggregate may stop at the first hit it finds).
    fn occluded(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> bool {
        self.intersect(ray, t_max, stats).is_some()
    }
}

/// The scene as the integrator sees it: the description and its aggregate.
pub struct World<'s, A> {
    /// The scene description (materials, lights, background…).
    pub scene: &'s Scene,
    /// The intersection structure built over the scene's objects.
    pub aggregate: A,
}

impl<A: Aggregate> World<'_, A> {
    /// Closest hit of `ray` in the scene.
    #[inline]
    pub fn intersect(&self, ray: &Ray, stats: &mut RayStats) -> Option<Hit> {
        self.aggregate.intersect(ray, f32::INFINITY, stats)
    }
}

/// What a ray returns.
pub trait Integrator<A: Aggregate>: Sync {
    /// The colour arriving along `ray`, whose closest hit is `hit` (`None` when the
    /// ray leaves the scene). `depth` is 0 for camera rays; recursive integrators
    /// trace further rays through `world`.
    fn shade(&self, ray: &Ray, hit: Option<&Hit>, depth: u32, world: &World<'_, A>, stats: &mut RayStats) -> Rgb;
}

/// How the image plane is sampled, for the whole image at once: most samplers work
/// pixel by pixel (implement [`PixelSampler`] and this comes for free); a sampler
/// that shares samples between neighbouring pixels (a4's adaptive supersampling,
/// whose pixel corners are shared) implements this directly.
pub trait ImageSampler: Sync {
    /// Fills a `width` × `height` image from `trace(sample, stats)` calls at camera
    /// samples (image-plane points in pixel units, and lens points), in parallel,
    /// deterministically (the image must not depend on the thread count; every
    /// sample, lens point included, must come from the pixel and sample index, never
    /// from thread state), ticking `progress` once per row done.
    fn render_image<T>(&self, width: u32, height: u32, trace: &T, progress: &ProgressBar) -> SampledImage
    where
        T: Fn(CameraSample, &mut RayStats) -> Rgb + Sync;
}

/// What an [`ImageSampler`] produces.
pub struct SampledImage {
    /// The image.
    pub image: Image,
    /// Statistics summed over all rows.
    pub stats: RayStats,
    /// Primary rays traced for each pixel (they sum to `stats.rays_primary`).
    pub rays_per_pixel: Channel,
    /// Traversal work of each pixel's rays, of every kind: nodes visited plus
    /// primitives tested (they sum to `stats.work()`; an f32 is exact up to 2²⁴ per
    /// pixel, which brute force on big meshes with many samples can pass).
    pub work_per_pixel: Channel,
    /// Secondary rays (reflection + refraction) spawned by each pixel's samples
    /// (they sum to `stats.secondary()`).
    pub secondary_per_pixel: Channel,
}

/// Where a pixel's rays go.
pub trait PixelSampler: Sync {
    /// The colour of pixel (`j`, `k`), made from `trace(sample)` calls at camera
    /// samples whose image-plane points are in pixel units (integers are pixel
    /// centres, see [`Camera::ray`]).
    fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, trace: F) -> Rgb;
}

/// Pixel-by-pixel samplers render rows in parallel; each pixel depends on its own
/// inputs only, so the image is the same for any thread count.
impl<P: PixelSampler> ImageSampler for P {
    fn render_image<T>(&self, width: u32, height: u32, trace: &T, progress: &ProgressBar) -> SampledImage
    where
        T: Fn(CameraSample, &mut RayStats) -> Rgb + Sync,
    {
        let mut image = Image::new(width, height);
        let mut rays_per_pixel = Channel::filled(width, height, 0.0);
        let mut work_per_pixel = Channel::filled(width, height, 0.0);
        let mut secondary_per_pixel = Channel::filled(width, height, 0.0);
        let row = width as usize;
        let stats = image
            .pixels_mut()
            .par_chunks_mut(row)
            .zip(rays_per_pixel.pixels_mut().par_chunks_mut(row))
            .zip(work_per_pixel.pixels_mut().par_chunks_mut(row))
            .zip(secondary_per_pixel.pixels_mut().par_chunks_mut(row))
            .enumerate()
            .progress_with(progress.clone())
            .map(|(k, (((colors, rays), work), secondary))| {
                let mut stats = RayStats::default();
                let counts = rays.iter_mut().zip(work).zip(secondary);
                for (j, (px, ((n, cost), tree))) in colors.iter_mut().zip(counts).enumerate() {
                    let before = stats;
                    *px = self.sample_pixel(j as u32, k as u32, |s| trace(s, &mut stats));
                    *n = (stats.rays_primary - before.rays_primary) as f32;
                    *cost = (stats.work() - before.work()) as f32;
                    *tree = (stats.secondary() - before.secondary()) as f32;
                }
                stats
            })
            .reduce(RayStats::default, |mut a, b| {
                a += b;
                a
            });
        SampledImage { image, stats, rays_per_pixel, work_per_pixel, secondary_per_pixel }
    }
}

/// One ray through the centre of each pixel (and of the lens): the course's
/// sampler until a4.
#[derive(Clone, Copy, Debug, Default)]
pub struct PixelCenter;

impl PixelSampler for PixelCenter {
    #[inline]
    fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, mut trace: F) -> Rgb {
        trace(CameraSample::at(j as f32, k as f32))
    }
}

/// Everything a render needs: the world, the camera and the two strategies.
pub struct Pipeline<'s, A, S, I> {
    /// Scene and aggregate.
    pub world: World<'s, A>,
    /// The camera, at the output resolution.
    pub camera: Camera,
    /// The pixel sampler.
    pub sampler: S,
    /// The integrator.
    pub integrator: I,
}

/// Options of one render that are not part of the scene.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Extra per-pixel images to produce.
    pub aovs: AovSet,
    /// Draw a progress bar on stderr (only when stderr is a terminal).
    pub progress: bool,
}

/// What a render produces.
pub struct RenderOutput {
    /// The image, linear RGB.
    pub image: Image,
    /// The requested AOVs.
    pub aovs: AovBuffers,
    /// Counters, summed over all threads.
    pub stats: RayStats,
    /// Wall time of the render, in seconds.
    pub seconds: f64,
    /// How many threads rendered.
    pub threads: usize,
}

impl<'s, A, S, I> Pipeline<'s, A, S, I> {
    /// The same pipeline with another integrator (how a stage swaps in its shading).
    pub fn with_integrator<J>(self, integrator: J) -> Pipeline<'s, A, S, J> {
        Pipeline { world: self.world, camera: self.camera, sampler: self.sampler, integrator }
    }

    /// The same pipeline with another pixel sampler.
    pub fn with_sampler<T>(self, sampler: T) -> Pipeline<'s, A, T, I> {
        Pipeline { world: self.world, camera: self.camera, sampler, integrator: self.integrator }
    }

    /// The same pipeline with a thin lens on its camera (aperture 0: the pinhole).
    ///
    /// # Errors
    /// When the lens is impossible (see [`crate::camera::ThinLens::check`]).
    pub fn with_lens(mut self, lens: crate::camera::ThinLens) -> Result<Self, String> {
        self.camera = self.camera.with_lens(lens)?;
        Ok(self)
    }

    /// The same pipeline with another aggregate over the same scene.
    pub fn with_aggregate<B>(self, aggregate: B) -> Pipeline<'s, B, S, I> {
        Pipeline {
            world: World { scene: self.world.scene, aggregate },
            camera: self.camera,
            sampler: self.sampler,
            integrator: self.integrator,
        }
    }
}

impl<A: Aggregate, S: ImageSampler, I: Integrator<A>> Pipeline<'_, A, S, I> {
    /// The colour of the camera ray of `sample` (see [`Camera::sample_ray`]).
    #[inline]
    pub fn trace_primary(&self, sample: CameraSample, stats: &mut RayStats) -> Rgb {
        let ray = self.camera.sample_ray(sample);
        stats.rays_primary += 1;
        let hit = self.world.intersect(&ray, stats);
        stats.hits_primary += u64::from(hit.is_some());
        let c = crate::color::saturate(self.integrator.shade(&ray, hit.as_ref(), 0, &self.world, stats));
        stats.non_finite_samples += u64::from(!c.is_finite());
        c
    }

    /// Renders the image (and the requested AOVs) in parallel.
    ///
    /// # Errors
    /// Only if the thread pool cannot be created.
    pub fn render(&self, opts: &RenderOptions) -> Result<RenderOutput, String> {
        let threads = opts.threads.unwrap_or_else(rayon::current_num_threads).max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| format!("cannot start {threads} render threads: {e}"))?;
        let (w, h) = (self.camera.width(), self.camera.height());
        let start = Instant::now();
        let bar = if opts.progress { ProgressBar::new(u64::from(h)) } else { ProgressBar::hidden() };
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} rows, eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let trace = |s: CameraSample, stats: &mut RayStats| self.trace_primary(s, stats);
        let sampled = pool.install(|| self.sampler.render_image(w, h, &trace, &bar));
        let mut aovs = pool.install(|| AovBuffers::render(&opts.aovs, &self.camera, &self.world));
        aovs.density = opts.aovs.density.then_some(sampled.rays_per_pixel);
        aovs.cost = opts.aovs.cost.then_some(sampled.work_per_pixel);
        aovs.tree = opts.aovs.tree.then_some(sampled.secondary_per_pixel);
        let (image, stats) = (sampled.image, sampled.stats);
        bar.finish_and_clear();
        Ok(RenderOutput { image, aovs, stats, seconds: start.elapsed().as_secs_f64(), threads })
    }
}
