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
//! A render may cover only a [`Region`] of the image (a tile, for farming a big
//! render out to a cluster): the loop then computes exactly the region's pixels,
//! each from the same inputs as in the full render, so a region is bit-identical to
//! the same pixels of the full image and tiles can be assembled into it.
//!
//! Samplers hand the loop [`CameraSample`]s: an image-plane point and a lens
//! point. The camera turns each into a ray ([`Camera::sample_ray`]); the pinhole
//! ignores the lens point, a thin lens uses it for depth of field.

use std::time::Instant;

use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::aov::{AovBuffers, AovSet, FirstHit, HitRow, NearestSample, NearestSampleHits, PrimaryHitAovs};
pub use crate::camera::CameraSample;

use crate::camera::Camera;
use crate::color::Rgb;
use crate::image::{Channel, Image};
use crate::memory::{self, MemoryLimit, Need};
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

    /// Whether the frame loop should hand this integrator camera rays four at a time
    /// ([`Integrator::shade4`]). Only for an integrator whose `shade4` traces no rays:
    /// the loop then counts each pixel's statistics from its traversal alone.
    const SHADES_FOUR: bool = false;

    /// The colours of four camera rays (`hits[i]` the closest hit of `rays[i]`), each
    /// bit for bit what [`Integrator::shade`] returns for it at depth 0: an integrator
    /// may compute them in SIMD lanes, where the four independent computations overlap
    /// (one alone waits on its chain of divisions, square roots and powers). By
    /// default four `shade` calls.
    #[inline]
    fn shade4(&self, rays: [&Ray; 4], hits: [Option<&Hit>; 4], world: &World<'_, A>, stats: &mut RayStats) -> [Rgb; 4] {
        std::array::from_fn(|i| self.shade(rays[i], hits[i], 0, world, stats))
    }
}

/// What a frame loop traces: the colour of a camera sample and its primary hit. A
/// [`Pipeline`] is one (its camera, aggregate and integrator), and so is every
/// `Fn(CameraSample, &mut RayStats) -> (Rgb, FirstHit)`.
pub trait SampleTracer: Sync {
    /// The colour arriving along `sample`'s camera ray, and the ray's first hit.
    fn trace_sample(&self, sample: CameraSample, stats: &mut RayStats) -> (Rgb, FirstHit);

    /// The samples through the centres of pixels `j`, …, `j + count − 1` of row `k`
    /// ([`CameraSample::at`]; `count` ≤ [`CENTRE_BATCH`]), traced in order, each result
    /// handed on as `done(i, colour, hit, stats)` once it is known (`stats` then
    /// includes pixel `j + i`). By default one [`SampleTracer::trace_sample`] call
    /// each; a pinhole [`Pipeline`] makes all the rays first, four at a time
    /// ([`Camera::centre_rays4`]), then traces them.
    #[inline(always)]
    fn trace_centres<F>(&self, j: u32, k: u32, count: usize, stats: &mut RayStats, done: F)
    where
        F: FnMut(usize, Rgb, FirstHit, &RayStats),
    {
        trace_centres_one_by_one(self, j, k, count, stats, done);
    }
}

/// Pixels whose camera rays [`SampleTracer::trace_centres`] makes before it traces
/// them. Made just before each was traced, a ray's square root and division started
/// only when the traversal before it had ended (its last branch, often mispredicted,
/// discards the work begun after it): on the bunny at 1024² the render's camera rays
/// took 0.138 s to trace against 0.107 s for the same rays made beforehand. Made a batch
/// ahead, the rays are loads when the traversal needs them (docs/speed.md, ninth round).
pub const CENTRE_BATCH: usize = 32;

/// [`SampleTracer::trace_centres`] as [`SampleTracer::trace_sample`] calls.
#[inline(always)]
fn trace_centres_one_by_one<T, F>(tracer: &T, j: u32, k: u32, count: usize, stats: &mut RayStats, mut done: F)
where
    T: SampleTracer + ?Sized,
    F: FnMut(usize, Rgb, FirstHit, &RayStats),
{
    for i in 0..count {
        let (c, hit) = tracer.trace_sample(CameraSample::at((j + i as u32) as f32, k as f32), stats);
        done(i, c, hit, stats);
    }
}

impl<F: Fn(CameraSample, &mut RayStats) -> (Rgb, FirstHit) + Sync> SampleTracer for F {
    #[inline(always)]
    fn trace_sample(&self, sample: CameraSample, stats: &mut RayStats) -> (Rgb, FirstHit) {
        self(sample, stats)
    }
}

/// How the image plane is sampled, for the whole image at once: most samplers work
/// pixel by pixel (implement [`PixelSampler`] and this comes for free); a sampler
/// that shares samples between neighbouring pixels (a4's adaptive supersampling,
/// whose pixel corners are shared) implements this directly.
pub trait ImageSampler: Sync {
    /// Fills the pixels of `region` of a `width` × `height` image from
    /// `trace(sample, stats)` calls at camera samples (image-plane points in pixel
    /// units of the whole image, and lens points), in parallel, deterministically
    /// (the image must not depend on the thread count; every sample, lens point
    /// included, must come from the pixel and sample index, never from thread state,
    /// and a pixel must come out the same whatever region it is rendered in), ticking
    /// `progress` once per row done. The result is the region's size, with its
    /// [`SampledImage::counts`].
    fn render_region<T>(
        &self,
        width: u32,
        height: u32,
        region: Region,
        trace: &T,
        progress: &ProgressBar,
    ) -> SampledImage
    where
        T: Fn(CameraSample, &mut RayStats) -> Rgb + Sync;

    /// [`ImageSampler::render_region`] recording what `record` asks for, and only
    /// that: each pixel's primary hit of its camera sample nearest the pixel's centre,
    /// which `trace` returns with the colour, and the per-pixel counts. By default
    /// every sample is offered to a [`NearestSampleHits`], which ranks it for the pixel
    /// whose square holds it (a4's adaptive grid, whose corners are shared); pixel
    /// samplers rank each pixel's own samples in the frame loop, which records nothing
    /// it is not asked for.
    fn render_region_recording<T: SampleTracer>(
        &self,
        width: u32,
        height: u32,
        region: Region,
        trace: &T,
        progress: &ProgressBar,
        record: Record<'_>,
    ) -> SampledImage {
        let sampled = if let Some(aovs) = record.hits {
            let recorder = NearestSampleHits::new(region);
            let colour = |s: CameraSample, stats: &mut RayStats| {
                let (c, hit) = trace.trace_sample(s, stats);
                recorder.offer(s, hit);
                c
            };
            let sampled = self.render_region(width, height, region, &colour, progress);
            aovs.merge(recorder);
            sampled
        } else {
            self.render_region(width, height, region, &|s, stats| trace.trace_sample(s, stats).0, progress)
        };
        SampledImage { counts: sampled.counts.filter(|_| record.counts), ..sampled }
    }

    /// What [`ImageSampler::render_region_recording`] allocates to record the primary
    /// hits of `region` beyond the AOV images themselves: by default a
    /// [`NearestSampleHits`].
    fn hit_recording_needs(&self, region: Region) -> Vec<Need> {
        let pixels = u64::from(region.width()) * u64::from(region.height());
        vec![Need::of("the AOV recorder", pixels, NearestSampleHits::BYTES_PER_PIXEL)]
    }

    /// The memory this sampler allocates for `region` beyond the image and the
    /// per-pixel counts (see [`crate::memory`]); nothing by default.
    fn memory_needs(&self, _region: Region) -> Vec<Need> {
        Vec::new()
    }

    /// [`ImageSampler::render_region`] of the whole `width` × `height` image.
    fn render_image<T>(&self, width: u32, height: u32, trace: &T, progress: &ProgressBar) -> SampledImage
    where
        T: Fn(CameraSample, &mut RayStats) -> Rgb + Sync,
    {
        self.render_region(width, height, Region::full(width, height), trace, progress)
    }
}

/// A half-open rectangle of pixels, columns `x0..x1` and rows `y0..y1`, of an image
/// (`--region X0,Y0,X1,Y1`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The whole `width` × `height` image.
    #[must_use]
    pub fn full(width: u32, height: u32) -> Self {
        Self { x0: 0, y0: 0, x1: width, y1: height }
    }

    /// Columns in the region.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Rows in the region.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Whether pixel (`x`, `y`) lies in the region.
    #[inline]
    #[must_use]
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    /// The same region of the image `k` times larger in each direction (what
    /// `--downsample K` renders before averaging).
    #[must_use]
    pub fn scaled(&self, k: u32) -> Self {
        Self { x0: self.x0 * k, y0: self.y0 * k, x1: self.x1 * k, y1: self.y1 * k }
    }

    /// Parses `X0,Y0,X1,Y1` (whole numbers, X0 < X1 and Y0 < Y1).
    ///
    /// # Errors
    /// A message saying what is wrong with `s`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let [x0, y0, x1, y1] = parts[..] else {
            return Err(format!("`{s}` is not X0,Y0,X1,Y1 (four whole numbers, e.g. 0,0,64,32)"));
        };
        let num = |v: &str| v.parse::<u32>().map_err(|_| format!("`{v}` in `{s}` is not a whole number ≥ 0"));
        let r = Self { x0: num(x0)?, y0: num(y0)?, x1: num(x1)?, y1: num(y1)? };
        if r.x0 >= r.x1 || r.y0 >= r.y1 {
            return Err(format!("`{s}` is empty: it needs X0 < X1 and Y0 < Y1 (the region is half-open)"));
        }
        Ok(r)
    }

    /// Checks that the region is a non-empty part of a `width` × `height` image.
    ///
    /// # Errors
    /// A message naming the region and the image size.
    pub fn check(&self, width: u32, height: u32) -> Result<(), String> {
        if self.width() == 0 || self.height() == 0 || self.x1 > width || self.y1 > height {
            return Err(format!("region {self} does not lie inside the {width}×{height} image"));
        }
        Ok(())
    }
}

impl std::fmt::Display for Region {
    /// `X0,Y0,X1,Y1`, as `--region` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

/// What an [`ImageSampler`] produces.
pub struct SampledImage {
    /// The image.
    pub image: Image,
    /// Statistics summed over all rows.
    pub stats: RayStats,
    /// What each pixel's rays did: always from [`ImageSampler::render_region`], from
    /// [`ImageSampler::render_region_recording`] when [`Record::counts`] asks.
    pub counts: Option<PixelCounts>,
}

/// Per-pixel counts of a render (the density, cost and tree AOVs).
pub struct PixelCounts {
    /// Primary rays traced for each pixel (they sum to `stats.rays_primary`).
    pub rays: Channel,
    /// Traversal work of each pixel's rays, of every kind: nodes visited plus
    /// primitives tested (they sum to `stats.work()`; an f32 is exact up to 2²⁴ per
    /// pixel, which brute force on big meshes with many samples can pass).
    pub work: Channel,
    /// Secondary rays (reflection + refraction) spawned by each pixel's samples
    /// (they sum to `stats.secondary()`).
    pub secondary: Channel,
}

impl PixelCounts {
    /// Zero counts for a `width` × `height` region.
    #[must_use]
    pub fn zero(width: u32, height: u32) -> Self {
        let zero = || Channel::filled(width, height, 0.0);
        Self { rays: zero(), work: zero(), secondary: zero() }
    }

    /// The region's rows, top to bottom, for a frame loop that owns them.
    fn rows(&mut self) -> Vec<CountRow<'_>> {
        let w = (self.rays.width() as usize).max(1);
        let (work, secondary) = (self.work.pixels_mut().chunks_mut(w), self.secondary.pixels_mut().chunks_mut(w));
        let rows = self.rays.pixels_mut().chunks_mut(w).zip(work).zip(secondary);
        rows.map(|((rays, work), secondary)| CountRow { rays, work, secondary }).collect()
    }
}

/// One row of [`PixelCounts`] (empty in a render that does not count).
#[derive(Default)]
struct CountRow<'a> {
    rays: &'a mut [f32],
    work: &'a mut [f32],
    secondary: &'a mut [f32],
}

/// What [`ImageSampler::render_region_recording`] records besides the image and the
/// statistics.
pub struct Record<'a> {
    /// Each pixel's primary hit of its camera sample nearest the centre: the depth,
    /// normal and id AOVs.
    pub hits: Option<&'a mut PrimaryHitAovs>,
    /// [`SampledImage::counts`]: the density, cost and tree AOVs.
    pub counts: bool,
}

/// Where a pixel's rays go.
pub trait PixelSampler: Sync {
    /// The colour of pixel (`j`, `k`), made from `trace(sample)` calls at camera
    /// samples whose image-plane points are in pixel units (integers are pixel
    /// centres, see [`Camera::ray`]).
    fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, trace: F) -> Rgb;

    /// True when pixel (`j`, `k`) is the one sample `CameraSample::at(j, k)`, as
    /// [`PixelCenter`]'s pixels are: the frame loop then traces a row a batch of pixels
    /// at a time ([`SampleTracer::trace_centres`]) instead of asking `sample_pixel`.
    const PIXEL_CENTRES: bool = false;
}

/// Pixel-by-pixel samplers render rows in parallel; each pixel depends on its own
/// inputs only, so the image is the same for any thread count and any region.
impl<P: PixelSampler> ImageSampler for P {
    fn render_region<T>(
        &self,
        _width: u32,
        _height: u32,
        region: Region,
        trace: &T,
        progress: &ProgressBar,
    ) -> SampledImage
    where
        T: Fn(CameraSample, &mut RayStats) -> Rgb + Sync,
    {
        let trace = |s: CameraSample, stats: &mut RayStats| (trace(s, stats), FirstHit::MISS);
        sample_rows(self, region, &trace, progress, Record { hits: None, counts: true })
    }

    /// A pixel's depth, normal and id are those of the sample nearest its centre among
    /// the samples its `sample_pixel` call traced (with a filter wider than a pixel,
    /// some of them lie in the neighbours' squares). The rank of the nearest so far is
    /// a local of the frame loop, which owns the pixel's row of AOVs: no lock, and no
    /// memory beyond the AOVs themselves.
    fn render_region_recording<T: SampleTracer>(
        &self,
        _width: u32,
        _height: u32,
        region: Region,
        trace: &T,
        progress: &ProgressBar,
        record: Record<'_>,
    ) -> SampledImage {
        sample_rows(self, region, trace, progress, record)
    }

    fn hit_recording_needs(&self, _region: Region) -> Vec<Need> {
        Vec::new()
    }
}

/// The frame loop of pixel samplers: rows in parallel, a row's pixels in order. A
/// sample's hit goes to its pixel in `record.hits` whenever it is the pixel's
/// [`NearestSample`] so far; with `record.counts`, each pixel's rays and work are
/// counted. What is not recorded costs a predictable branch a sample (one loop for
/// every case keeps `trace` inlined into it). Samplers of [`PixelSampler::PIXEL_CENTRES`]
/// have their rows traced a batch of pixels at a time, in a loop of their own for renders
/// with and without the hits ([`trace_centre_row`]).
fn sample_rows<P: PixelSampler, T: SampleTracer>(
    sampler: &P,
    region: Region,
    trace: &T,
    progress: &ProgressBar,
    record: Record<'_>,
) -> SampledImage {
    let (width, height) = (region.width(), region.height());
    let mut image = Image::new(width, height);
    let (hits, count) = (record.hits.is_some(), record.counts);
    let mut counts = count.then(|| PixelCounts::zero(width, height));
    let count_rows = counts.as_mut().map_or_else(|| empty_rows(height), PixelCounts::rows);
    let hit_rows = record.hits.map_or_else(|| empty_rows(height), PrimaryHitAovs::rows);
    let stats = image
        .pixels_mut()
        .par_chunks_mut(width as usize)
        .zip(count_rows)
        .zip(hit_rows)
        .enumerate()
        .progress_with(progress.clone())
        .map(|(dk, ((colors, counts), mut hit_row))| {
            // The loop's own copies (behind the closure's references they would be
            // loaded again after every `intersect` call).
            let (hits, count) = (hits, count);
            let mut stats = RayStats::default();
            let k = region.y0 + dk as u32;
            // The statistics at the end of the previous pixel, for its counts.
            let mut before = stats;
            let mut count_pixel = |dj: usize, stats: &RayStats| {
                if count {
                    counts.rays[dj] = (stats.rays_primary - before.rays_primary) as f32;
                    counts.work[dj] = (stats.work() - before.work()) as f32;
                    counts.secondary[dj] = (stats.secondary() - before.secondary()) as f32;
                    before = *stats;
                }
            };
            if P::PIXEL_CENTRES {
                // Two copies of the loop: without the hits, a pixel's is not even made.
                if hits {
                    trace_centre_row::<true, T>(trace, region.x0, k, colors, &mut hit_row, &mut stats, count_pixel);
                } else {
                    trace_centre_row::<false, T>(trace, region.x0, k, colors, &mut hit_row, &mut stats, count_pixel);
                }
            } else {
                for (dj, px) in colors.iter_mut().enumerate() {
                    let j = region.x0 + dj as u32;
                    let mut nearest = NearestSample::NONE;
                    *px = sampler.sample_pixel(j, k, |s| {
                        let (c, hit) = trace.trace_sample(s, &mut stats);
                        if hits && nearest.offer(j, k, s) {
                            hit_row.set(dj, hit);
                        }
                        c
                    });
                    count_pixel(dj, &stats);
                }
            }
            stats
        })
        .reduce(RayStats::default, |mut a, b| {
            a += b;
            a
        });
    SampledImage { image, stats, counts }
}

/// Row `k` of a sampler of [`PixelSampler::PIXEL_CENTRES`], from column `x0`:
/// [`CENTRE_BATCH`] pixels at a time ([`SampleTracer::trace_centres`]), each pixel its one sample, the
/// nearest its centre by construction. `HITS`: whether the primary hits go to
/// `hit_row` (a constant, so that a render that records none does not even make them).
#[inline(always)]
fn trace_centre_row<const HITS: bool, T: SampleTracer>(
    trace: &T,
    x0: u32,
    k: u32,
    colors: &mut [Rgb],
    hit_row: &mut HitRow<'_>,
    stats: &mut RayStats,
    mut count_pixel: impl FnMut(usize, &RayStats),
) {
    let width = colors.len();
    let mut pixel_done = |dj: usize, c: Rgb, hit: FirstHit, stats: &RayStats| {
        colors[dj] = c;
        if HITS {
            hit_row.set(dj, hit);
        }
        count_pixel(dj, stats);
    };
    for dj in (0..width).step_by(CENTRE_BATCH) {
        let count = CENTRE_BATCH.min(width - dj);
        trace.trace_centres(x0 + dj as u32, k, count, stats, |i, c, hit, stats| pixel_done(dj + i, c, hit, stats));
    }
}

/// A sample's colour as the image stores it ([`crate::color::saturate`]), counted in
/// `stats` when it is not finite.
#[inline(always)]
fn finish_sample(c: Rgb, stats: &mut RayStats) -> Rgb {
    let c = crate::color::saturate(c);
    // `c` is in registers by now (`saturate` loaded it channel by channel): one
    // SIMD comparison tests all three (`Vec3::is_finite` goes one by one).
    stats.non_finite_samples += u64::from(!crate::math::Vec3A::from(c).is_finite_mask().all());
    c
}

/// `height` empty rows of something a render does not record.
fn empty_rows<R: Default>(height: u32) -> Vec<R> {
    (0..height).map(|_| R::default()).collect()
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

    const PIXEL_CENTRES: bool = true;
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
    /// Render only this part of the image (`None`: all of it). The output image is
    /// the region's size, its pixels exactly those of the full render.
    pub region: Option<Region>,
    /// The memory the render may use, in bytes (`--max-memory`); `None`: the
    /// machine's. A render that would need more is refused before it allocates.
    pub max_memory: Option<u64>,
}

/// What a render produces.
pub struct RenderOutput {
    /// The image, linear RGB: the rendered [`RenderOutput::region`] of the frame.
    pub image: Image,
    /// The whole image's size (the frame the region lies in), width × height.
    pub frame: (u32, u32),
    /// The part of the frame rendered (the whole frame unless a region was asked for).
    pub region: Region,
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
        self.trace_sample(sample, stats).0
    }

    /// The colour arriving along camera ray `ray`, and its primary hit as the depth,
    /// normal and id AOVs record it.
    #[inline(always)]
    fn trace_camera_ray(&self, ray: &Ray, stats: &mut RayStats) -> (Rgb, FirstHit) {
        let hit = self.intersect_camera_ray(ray, stats);
        let c = self.integrator.shade(ray, hit.as_ref(), 0, &self.world, stats);
        (finish_sample(c, stats), FirstHit::of(hit.as_ref()))
    }

    /// The closest hit of camera ray `ray`, counted.
    #[inline(always)]
    fn intersect_camera_ray(&self, ray: &Ray, stats: &mut RayStats) -> Option<Hit> {
        stats.rays_primary += 1;
        let hit = self.world.intersect(ray, stats);
        stats.hits_primary += u64::from(hit.is_some());
        hit
    }

    /// [`Pipeline::trace_camera_ray`] for `rays` four at a time, shaded by
    /// [`Integrator::shade4`]: `done(i, colour, hit, stats)` as
    /// [`SampleTracer::trace_centres`] says, `stats` including pixel `i` and no later one
    /// (`shade4` traces no rays, so a pixel's statistics are those of its traversal).
    #[inline(always)]
    fn trace_camera_rays4<F>(&self, rays: &[Ray], stats: &mut RayStats, mut done: F)
    where
        F: FnMut(usize, Rgb, FirstHit, &RayStats),
    {
        let mut quads = rays.chunks_exact(4);
        for (q, quad) in quads.by_ref().enumerate() {
            let [r0, r1, r2, r3] = [&quad[0], &quad[1], &quad[2], &quad[3]];
            // What a pixel's traversal changed, after each of the four: its hit, nodes
            // and tests (the other counts move only when shading traces rays).
            let mut after = [(0, 0, 0); 4];
            // The hit as the AOVs record it, read while it is fresh (nothing reads it
            // in a render without AOVs, and the compiler drops it there).
            let mut first = [FirstHit::MISS; 4];
            let mut trace = |ray: &Ray, i: usize| {
                let hit = self.intersect_camera_ray(ray, stats);
                after[i] = (stats.hits_primary, stats.nodes_visited, stats.primitive_tests);
                first[i] = FirstHit::of(hit.as_ref());
                hit
            };
            // Four locals, not an array: a hit moved into an array right after the call
            // that wrote it is a load of fields just stored one by one (a failed store
            // forward, docs/speed.md).
            let h0 = trace(r0, 0);
            let h1 = trace(r1, 1);
            let h2 = trace(r2, 2);
            let h3 = trace(r3, 3);
            let hits = [h0.as_ref(), h1.as_ref(), h2.as_ref(), h3.as_ref()];
            let colours = self.integrator.shade4([r0, r1, r2, r3], hits, &self.world, stats);
            let rays_before = stats.rays_primary - 4;
            for (i, c) in colours.into_iter().enumerate() {
                let c = finish_sample(c, stats);
                let (hits_primary, nodes_visited, primitive_tests) = after[i];
                let pixel = RayStats {
                    rays_primary: rays_before + i as u64 + 1,
                    hits_primary,
                    nodes_visited,
                    primitive_tests,
                    ..*stats
                };
                done(4 * q + i, c, first[i], &pixel);
            }
        }
        let first = rays.len() - quads.remainder().len();
        for (i, ray) in quads.remainder().iter().enumerate() {
            let (c, hit) = self.trace_camera_ray(ray, stats);
            done(first + i, c, hit, stats);
        }
    }

    /// Renders the image (and the requested AOVs) in parallel: all of it, or the
    /// region `opts` asks for.
    ///
    /// # Errors
    /// If the region does not lie inside the image, the render would need more memory
    /// than allowed, or the thread pool cannot be created.
    pub fn render(&self, opts: &RenderOptions) -> Result<RenderOutput, String> {
        let threads = opts.threads.unwrap_or_else(rayon::current_num_threads).max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| format!("cannot start {threads} render threads: {e}"))?;
        let (w, h) = (self.camera.width(), self.camera.height());
        let region = opts.region.unwrap_or(Region::full(w, h));
        region.check(w, h)?;
        let mut needs = memory::render_needs(region.width(), region.height(), &opts.aovs);
        needs.extend(self.sampler.memory_needs(region));
        if opts.aovs.wants_primary_hits() {
            needs.extend(self.sampler.hit_recording_needs(region));
        }
        let size =
            if region == Region::full(w, h) { format!("{w}×{h}") } else { format!("region {region} of {w}×{h}") };
        memory::check(&size, &needs, MemoryLimit::new(opts.max_memory))?;
        let start = Instant::now();
        let bar = if opts.progress { ProgressBar::new(u64::from(region.height())) } else { ProgressBar::hidden() };
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} rows, eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        // Every AOV is recorded from the render's own camera rays, and only when asked
        // for: what is not recorded costs a branch a sample and no memory.
        let mut first_hits = opts.aovs.wants_primary_hits().then(|| PrimaryHitAovs::new(region, &opts.aovs));
        let record = Record { hits: first_hits.as_mut(), counts: opts.aovs.wants_counts() };
        let sampled = pool.install(|| self.sampler.render_region_recording(w, h, region, self, &bar, record));
        bar.finish_and_clear();
        let mut aovs = first_hits.map_or_else(AovBuffers::default, PrimaryHitAovs::into_buffers);
        match sampled.counts {
            Some(counts) => {
                aovs.density = opts.aovs.density.then_some(counts.rays);
                aovs.cost = opts.aovs.cost.then_some(counts.work);
                aovs.tree = opts.aovs.tree.then_some(counts.secondary);
            }
            None if opts.aovs.wants_counts() => {
                return Err("the image sampler did not count its pixels' rays (density, cost, tree)".into());
            }
            None => {}
        }
        let (image, stats) = (sampled.image, sampled.stats);
        let seconds = start.elapsed().as_secs_f64();
        Ok(RenderOutput { image, frame: (w, h), region, aovs, stats, seconds, threads })
    }
}

impl<A: Aggregate, S: ImageSampler, I: Integrator<A>> SampleTracer for Pipeline<'_, A, S, I> {
    #[inline(always)]
    fn trace_sample(&self, sample: CameraSample, stats: &mut RayStats) -> (Rgb, FirstHit) {
        self.trace_camera_ray(&self.camera.sample_ray(sample), stats)
    }

    #[inline(always)]
    fn trace_centres<F>(&self, j: u32, k: u32, count: usize, stats: &mut RayStats, mut done: F)
    where
        F: FnMut(usize, Rgb, FirstHit, &RayStats),
    {
        let count = count.min(CENTRE_BATCH);
        let mut rays = [Ray::new(crate::math::Vec3::ZERO, crate::math::Vec3::ZERO); CENTRE_BATCH];
        for (q, quad) in rays.chunks_exact_mut(4).enumerate().take(count.div_ceil(4)) {
            // (Past the row's end the last quad's rays are made and not traced.)
            let Some(four) = self.camera.centre_rays4(j + 4 * q as u32, k) else {
                return trace_centres_one_by_one(self, j, k, count, stats, done); // a thin lens
            };
            quad.copy_from_slice(&four);
        }
        if I::SHADES_FOUR {
            return self.trace_camera_rays4(&rays[..count], stats, done);
        }
        for (i, ray) in rays[..count].iter().enumerate() {
            let (c, hit) = self.trace_camera_ray(ray, stats);
            done(i, c, hit, stats);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// Nothing to hit.
    struct Empty;

    impl Aggregate for Empty {
        fn intersect(&self, _: &Ray, _: f32, _: &mut RayStats) -> Option<Hit> {
            None
        }
    }

    /// Left half of the image NaN, the top right +∞ in red, the bottom right −∞ in blue.
    struct Broken;

    impl<A: Aggregate> Integrator<A> for Broken {
        fn shade(&self, ray: &Ray, _: Option<&Hit>, _: u32, _: &World<'_, A>, _: &mut RayStats) -> Rgb {
            let (right, up) = (ray.dir.dot(Vec3::X) > 0.0, ray.dir.dot(Vec3::Y) > 0.0);
            match (right, up) {
                (false, _) => Rgb::splat(f32::NAN),
                (true, true) => Rgb::new(f32::INFINITY, 0.0, 0.0),
                (true, false) => Rgb::new(0.0, 0.0, f32::NEG_INFINITY),
            }
        }
    }

    /// +∞ saturates to `f32::MAX` and is not counted; NaN and −∞ pass through and are.
    #[test]
    fn non_finite_samples_are_counted_and_infinite_radiance_saturates() {
        let mut scene = crate::scene::default_scene(&mut Vec::new()).unwrap();
        scene.camera.eye = Vec3::ZERO;
        scene.camera.view = -Vec3::Z;
        scene.camera.up = Vec3::Y;
        let camera = Camera::new(scene.camera, 4, 4).unwrap();
        let pipeline = Pipeline {
            world: World { scene: &scene, aggregate: Empty },
            camera,
            sampler: PixelCenter,
            integrator: Broken,
        };
        let out = pipeline.render(&RenderOptions { threads: Some(1), ..RenderOptions::default() }).unwrap();
        // Columns 0–1 are the left half, rows 0–1 the top (pixel centres at ±0.5, ±1.5).
        assert_eq!(out.stats.non_finite_samples, 8 + 4, "8 NaN pixels and 4 −∞ ones");
        assert!(out.image.get(0, 0).x.is_nan());
        assert_eq!(out.image.get(3, 0), Rgb::new(f32::MAX, 0.0, 0.0), "+∞ saturates");
        assert_eq!(out.image.get(3, 3).z, f32::NEG_INFINITY);
    }
}
