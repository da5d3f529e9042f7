//! The course's adaptive supersampling (assignment 4, Suffern's form).
//!
//! Rays go through the four corners of each pixel. Where the corner colours differ
//! by more than a tolerance, the square is split into four: the five new points are
//! the midpoints of its edges and its centre. A sub-square is split again the same
//! way, at most `max_level` times (2 levels: at most a 5 × 5 grid per pixel). A
//! square's colour is the mean of its corners if it was not split, else the mean of
//! its four sub-squares' colours — the area-weighted average.
//!
//! Neighbouring pixels share corners and edge points, and **no image-plane point is
//! traced twice**. All points of level L lie on the grid of spacing 2^−L pixels, so
//! the image is sampled level by level: (1) trace every pixel corner; (2) decide
//! which squares split and mark the points they need on the next grid; (3) trace the
//! marked points that are not yet known; repeat. Each pass runs rows in parallel and
//! each point's colour depends only on the point, so the result does not depend on
//! the thread count.
//!
//! Two colours "differ" when some channel, clamped to [0, 1] (what a display shows),
//! differs by more than the tolerance; a square splits when any two of its corners differ.
//!
//! A [`Region`] of the image (a tile) is sampled on the part of the grid its
//! pixels cover, corners on its border included: every point is a pure function of
//! its image-plane position and a pixel depends only on the points of its own
//! square, so a tile's pixels are bit-identical to the full render's (the points on
//! a border between two tiles are traced by both). The density, cost and tree AOVs
//! of a tile count the rays the tile traced: in its first column and row they can
//! miss a border point that, in the full render, only the neighbour beyond the tile
//! asked for (and that the pixel which owns it never used).
//!
//! With a thin-lens camera every image-plane point also gets a lens point, a hash
//! of the point's own coordinates (so a shared point is still one ray, the same for
//! any `max_level`); out-of-focus regions then look noisy to the corner test and
//! split, which is where the extra rays are needed anyway.

use indicatif::ProgressBar;
use rayon::prelude::*;

use common::color::Rgb;
use common::image::{Channel, Image};
use common::math::Vec2;
use common::memory::Need;
use common::render::{CameraSample, ImageSampler, PixelCounts, Region, SampledImage};
use common::stats::RayStats;

use crate::hash::{LENS, hash_all, unit_float};

/// The adaptive supersampler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// Largest per-channel difference of corner colours (in [0, 1] display units)
    /// that leaves a square unsplit.
    pub tolerance: f32,
    /// Most times a square may be split (0: corners only).
    pub max_level: u32,
}

/// The deepest refinement allowed: the finest grid is 2^level times finer than the
/// pixels, and its points are stored densely ((2^L·W + 1)(2^L·H + 1) colours).
pub const MAX_LEVEL: u32 = 4;

/// Colours of image-plane points on the finest grid, and which are known.
struct Grid {
    width: usize,
    colors: Vec<Rgb>,
    traced: Vec<bool>,
    /// Traversal work of each traced point (see `RayStats::work`), for the cost AOV
    /// (saturating at `u32::MAX`, four billion node visits and tests for one ray).
    work: Vec<u32>,
    /// Secondary rays each traced point spawned, for the tree AOV.
    secondary: Vec<u32>,
}

impl Grid {
    fn index(&self, x: usize, y: usize) -> usize {
        y * self.width + x
    }
    fn color(&self, x: usize, y: usize) -> Rgb {
        self.colors[self.index(x, y)]
    }
}

/// The camera sample of image-plane point (x, y): its lens point is a hash of the
/// point's coordinates (their exact bits), independent of how it was reached.
#[must_use]
pub fn point_sample(x: f32, y: f32) -> CameraSample {
    let h = |axis: u32| unit_float(hash_all(&[x.to_bits(), y.to_bits(), LENS, axis]));
    CameraSample { x, y, lens: Vec2::new(h(0), h(1)) }
}

fn differ(a: Rgb, b: Rgb, tolerance: f32) -> bool {
    let clamp = |c: Rgb| c.clamp(Rgb::ZERO, Rgb::ONE);
    (clamp(a) - clamp(b)).abs().max_element() > tolerance
}

impl Adaptive {
    /// Whether the square with corners at finest-grid (x, y) and side `s` splits.
    fn splits(&self, grid: &Grid, x: usize, y: usize, s: usize) -> bool {
        // assignment: begin whether a square's corners differ by more than the tolerance
        let c = [grid.color(x, y), grid.color(x + s, y), grid.color(x, y + s), grid.color(x + s, y + s)];
        (0..4).any(|i| (i + 1..4).any(|j| differ(c[i], c[j], self.tolerance)))
        // assignment: end
    }

    /// The colour of the square at finest-grid (x, y) with side `s`: its corners'
    /// mean, or its four halves' mean where it split (their centre is then known).
    fn square_color(&self, grid: &Grid, x: usize, y: usize, s: usize) -> Rgb {
        // assignment: begin a square's colour: its corners' mean, or its halves' where it split
        let h = s / 2;
        if s > 1 && grid.traced[grid.index(x + h, y + h)] {
            (self.square_color(grid, x, y, h)
                + self.square_color(grid, x + h, y, h)
                + self.square_color(grid, x, y + h, h)
                + self.square_color(grid, x + h, y + h, h))
                * 0.25
        } else {
            (grid.color(x, y) + grid.color(x + s, y) + grid.color(x, y + s) + grid.color(x + s, y + s)) * 0.25
        }
        // assignment: end
    }
}

impl ImageSampler for Adaptive {
    /// The finest grid's points (colour, traced flag, two counts and the wanted
    /// flag: 22 bytes each) and three 8-byte counts a pixel.
    fn memory_needs(&self, region: Region) -> Vec<Need> {
        let scale = 1u64 << self.max_level.min(MAX_LEVEL);
        let side = |n: u32| u64::from(n).saturating_mul(scale).saturating_add(1);
        let points = side(region.width()).saturating_mul(side(region.height()));
        let pixels = u64::from(region.width()) * u64::from(region.height());
        vec![Need::of("the adaptive grid", points, 22), Need::of("the adaptive counts", pixels, 24)]
    }

    fn render_region<T>(
        &self,
        width: u32,
        height: u32,
        region: Region,
        trace: &T,
        progress: &ProgressBar,
    ) -> SampledImage
    where
        T: Fn(CameraSample, &mut RayStats) -> Rgb + Sync,
    {
        // assignment: begin adaptive supersampling with shared corners, level by level (a region of the image)
        let levels = self.max_level.min(MAX_LEVEL);
        let scale = 1usize << levels; // finest-grid steps per pixel
        let (w, h) = (region.width() as usize, region.height() as usize);
        let (gw, gh) = (w * scale + 1, h * scale + 1);
        // The region's grid starts at this finest-grid point of the whole image.
        let origin = (region.x0 as usize * scale, region.y0 as usize * scale);
        let n = gw * gh;
        let mut grid = Grid {
            width: gw,
            colors: vec![Rgb::ZERO; n],
            traced: vec![false; n],
            work: vec![0; n],
            secondary: vec![0; n],
        };
        let mut wanted = vec![false; gw * gh];
        // Level 0: every pixel corner.
        for y in (0..gh).step_by(scale) {
            for x in (0..gw).step_by(scale) {
                wanted[y * gw + x] = true;
            }
        }
        let mut stats = RayStats::default();
        progress.set_length(u64::from(levels + 1) * gh as u64);
        for level in 0..=levels {
            stats += trace_wanted(&mut grid, &wanted, scale, origin, trace, progress);
            if level == levels {
                break;
            }
            // Mark the five new points of every square of this level that splits.
            let side = scale >> level;
            let half = side / 2;
            wanted.iter_mut().for_each(|w| *w = false);
            for y in (0..gh - 1).step_by(side) {
                for x in (0..gw - 1).step_by(side) {
                    // A square of this level exists where its parent (level − 1) split.
                    let exists = level == 0 || parent_split(&grid, x, y, side);
                    if exists && self.splits(&grid, x, y, side) {
                        for (dx, dy) in [(half, 0), (0, half), (side, half), (half, side), (half, half)] {
                            wanted[(y + dy) * gw + x + dx] = true;
                        }
                    }
                }
            }
        }
        // Resolve each pixel from its squares, and count the points each pixel owns
        // (a point belongs to the pixel whose half-open square [j−½, j+½) holds it).
        let mut image = Image::new(region.width(), region.height());
        image.pixels_mut().par_chunks_mut(w).enumerate().for_each(|(k, row)| {
            for (j, px) in row.iter_mut().enumerate() {
                *px = self.square_color(&grid, j * scale, k * scale, scale);
            }
        });
        // Counted in integers, converted once: exact up to 2²⁴ per pixel. In a region,
        // the points on its right and bottom border belong to the pixels beyond it
        // (as in the full image) and are not counted here.
        let (mut rays, mut work, mut secondary) = (vec![0u64; w * h], vec![0u64; w * h], vec![0u64; w * h]);
        let owner = |local: usize, start: u32, size: u32| {
            let global = ((start as usize * scale + local) / scale).min(size as usize - 1);
            global.checked_sub(start as usize)
        };
        for y in 0..gh {
            for x in 0..gw {
                let point = y * gw + x;
                let (Some(px), Some(py)) = (owner(x, region.x0, width), owner(y, region.y0, height)) else { continue };
                if grid.traced[point] && px < w && py < h {
                    let pixel = py * w + px;
                    rays[pixel] += 1;
                    work[pixel] += u64::from(grid.work[point]);
                    secondary[pixel] += u64::from(grid.secondary[point]);
                }
            }
        }
        let channel = |counts: Vec<u64>| {
            Channel::from_pixels(region.width(), region.height(), counts.into_iter().map(|n| n as f32).collect())
        };
        let counts = PixelCounts { rays: channel(rays), work: channel(work), secondary: channel(secondary) };
        SampledImage { image, stats, counts: Some(counts) }
        // assignment: end
    }
}

/// Whether the square of side `side` at (x, y) is a half of a square that split at
/// the level above. A square's centre is a point of the next level that belongs to
/// no other square, so it is traced exactly when that square split.
fn parent_split(grid: &Grid, x: usize, y: usize, side: usize) -> bool {
    let parent = side * 2;
    let (px, py) = (x - x % parent, y - y % parent);
    grid.traced[grid.index(px + side, py + side)]
}

/// Traces every wanted point that is not yet known, rows in parallel. The grid's
/// point (0, 0) is the whole image's finest-grid point `origin`.
fn trace_wanted<T>(
    grid: &mut Grid,
    wanted: &[bool],
    scale: usize,
    origin: (usize, usize),
    trace: &T,
    progress: &ProgressBar,
) -> RayStats
where
    T: Fn(CameraSample, &mut RayStats) -> Rgb + Sync,
{
    let width = grid.width;
    let step = 1.0 / scale as f32;
    grid.colors
        .par_chunks_mut(width)
        .zip(grid.traced.par_chunks_mut(width))
        .zip(grid.work.par_chunks_mut(width))
        .zip(grid.secondary.par_chunks_mut(width))
        .zip(wanted.par_chunks(width))
        .enumerate()
        .map(|(y, ((((colors, traced), work), secondary), wanted))| {
            let mut stats = RayStats::default();
            let count = |n: u64| u32::try_from(n).unwrap_or(u32::MAX);
            for x in 0..width {
                if wanted[x] && !traced[x] {
                    let before = stats;
                    // Finest-grid point (x, y) of the whole image is image-plane point
                    // (x/scale − ½, y/scale − ½).
                    let (gx, gy) = (origin.0 + x, origin.1 + y);
                    colors[x] = trace(point_sample(gx as f32 * step - 0.5, gy as f32 * step - 0.5), &mut stats);
                    traced[x] = true;
                    work[x] = count(stats.work() - before.work());
                    secondary[x] = count(stats.secondary() - before.secondary());
                }
            }
            progress.inc(1);
            stats
        })
        .reduce(RayStats::default, |mut a, b| {
            a += b;
            a
        })
}
