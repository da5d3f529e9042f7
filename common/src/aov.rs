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
//! Every AOV comes from the render's own rays, never from a second pass: depth,
//! normal and id from the primary hit of the camera sample nearest each pixel's
//! centre ([`PrimaryHitAovs`]): of the samples a pixel sampler traced for that pixel
//! (the centre ray itself where it traces one), or, for a sampler that shares samples
//! between pixels (a4's adaptive grid), of those in the pixel's square. They are
//! recorded only when asked for; density, cost and tree are counted by the sampler
//! itself.

use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

use crate::camera::CameraSample;
use crate::image::{Channel, Image, ImageError};
use crate::math::{Vec2, Vec3};
use crate::ray::Hit;
use crate::render::Region;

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

    /// True when an AOV of the primary hit (depth, normal or id) is requested.
    #[must_use]
    pub fn wants_primary_hits(&self) -> bool {
        self.depth || self.normal || self.id
    }

    /// True when an AOV of the per-pixel counts (density, cost or tree) is requested.
    #[must_use]
    pub fn wants_counts(&self) -> bool {
        self.density || self.cost || self.tree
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

/// The primary hit of one camera sample as the depth, normal and id AOVs record it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FirstHit {
    /// t along the unit camera ray.
    pub depth: f32,
    /// The geometric normal.
    pub normal: Vec3,
    /// The object's index in scene order.
    pub id: f32,
}

impl FirstHit {
    /// What a miss records.
    pub const MISS: Self = Self { depth: f32::INFINITY, normal: Vec3::ZERO, id: -1.0 };

    /// The record of `hit` ([`FirstHit::MISS`] for `None`).
    #[inline]
    #[must_use]
    pub fn of(hit: Option<&Hit>) -> Self {
        hit.map_or(Self::MISS, |h| Self { depth: h.t, normal: h.geometric_normal, id: h.object as f32 })
    }
}

/// A sample relative to the centre of the pixel it is ranked for.
#[derive(Clone, Copy, Debug)]
struct Offset {
    dx: f32,
    dy: f32,
    lens: Vec2,
}

impl Offset {
    /// No sample yet (infinitely far from the centre).
    const NONE: Self = Self { dx: f32::INFINITY, dy: 0.0, lens: Vec2::ZERO };

    /// Where `sample` lies from the centre of pixel (j, k).
    #[inline]
    fn of(sample: CameraSample, j: u32, k: u32) -> Self {
        Self { dx: sample.x - j as f32, dy: sample.y - k as f32, lens: sample.lens }
    }

    #[inline]
    fn distance2(&self) -> f32 {
        self.dx * self.dx + self.dy * self.dy
    }

    /// Whether `self` ranks before `other`: nearer the centre; equally near, by row,
    /// column and lens point (a total order on distinct samples, so the winner does
    /// not depend on the order the samples come in).
    #[inline]
    fn before(&self, other: &Self) -> bool {
        let (d, e) = (self.distance2(), other.distance2());
        if d != e {
            return d < e;
        }
        self.tie_before(other)
    }

    /// [`Offset::before`] for samples equally near the centre.
    #[inline]
    fn tie_before(&self, other: &Self) -> bool {
        let key = |o: &Self| [o.dy, o.dx, o.lens.y, o.lens.x];
        let (a, b) = (key(self), key(other));
        a.iter().zip(&b).map(|(p, q)| p.total_cmp(q)).find(|o| o.is_ne()) == Some(std::cmp::Ordering::Less)
    }
}

/// Where the sample nearest one pixel's centre lies, of those offered so far (ties
/// broken by position, then lens point): its hit is what the pixel's depth, normal and
/// id record.
#[derive(Clone, Copy, Debug)]
pub struct NearestSample {
    offset: Offset,
}

impl NearestSample {
    /// No sample yet.
    pub const NONE: Self = Self { offset: Offset::NONE };

    /// Whether `sample`, ranked for pixel (j, k), lies nearer the centre than every
    /// sample offered before; it is then the one kept.
    #[inline]
    pub fn offer(&mut self, j: u32, k: u32, sample: CameraSample) -> bool {
        let offset = Offset::of(sample, j, k);
        let nearer = offset.before(&self.offset);
        if nearer {
            self.offset = offset;
        }
        nearer
    }
}

/// The depth, normal and id AOVs of a render, filled from the primary hits of its own
/// camera samples (no second pass): a pixel sampler's frame loop writes the hit of each
/// pixel's [`NearestSample`] of its own samples through [`PrimaryHitAovs::rows`],
/// without locks; a sampler whose samples are shared between pixels records them in a
/// [`NearestSampleHits`], merged in at the end.
pub struct PrimaryHitAovs {
    region: Region,
    set: AovSet,
    depth: Vec<f32>,
    normal: Vec<Vec3>,
    id: Vec<f32>,
}

impl PrimaryHitAovs {
    /// Empty AOVs (every pixel a miss) for the pixels of `region`, holding only what
    /// `set` asks for.
    #[must_use]
    pub fn new(region: Region, set: &AovSet) -> Self {
        let n = region.width() as usize * region.height() as usize;
        let sized = |wanted: bool| if wanted { n } else { 0 };
        Self {
            region,
            set: *set,
            depth: vec![FirstHit::MISS.depth; sized(set.depth)],
            normal: vec![FirstHit::MISS.normal; sized(set.normal)],
            id: vec![FirstHit::MISS.id; sized(set.id)],
        }
    }

    /// The region's rows, top to bottom, for a frame loop that owns them.
    pub fn rows(&mut self) -> Vec<HitRow<'_>> {
        let (w, h) = ((self.region.width() as usize).max(1), self.region.height() as usize);
        // An AOV not asked for has no pixels, hence no rows: its row slices are empty.
        let (mut depth, mut normal, mut id) =
            (self.depth.chunks_mut(w), self.normal.chunks_mut(w), self.id.chunks_mut(w));
        (0..h)
            .map(|_| HitRow {
                depth: depth.next().unwrap_or_default(),
                normal: normal.next().unwrap_or_default(),
                id: id.next().unwrap_or_default(),
            })
            .collect()
    }

    /// Takes in what `recorder` recorded: every pixel of each row it holds (a pixel
    /// of such a row without a sample records a miss); rows it never allocated are
    /// left as they are.
    pub fn merge(&mut self, recorder: NearestSampleHits) {
        for (mut row, recorded) in self.rows().into_iter().zip(recorder.rows) {
            let recorded = recorded.into_inner().unwrap_or_else(PoisonError::into_inner);
            for (i, (_, hit)) in recorded.iter().enumerate() {
                row.set(i, *hit);
            }
        }
    }

    /// The AOVs recorded.
    #[must_use]
    pub fn into_buffers(self) -> AovBuffers {
        let (w, h) = (self.region.width(), self.region.height());
        AovBuffers {
            depth: self.set.depth.then(|| Channel::from_pixels(w, h, self.depth)),
            normal: self.set.normal.then(|| Image::from_pixels(w, h, self.normal)),
            id: self.set.id.then(|| Channel::from_pixels(w, h, self.id)),
            ..AovBuffers::default()
        }
    }
}

/// One row of [`PrimaryHitAovs`]: its requested AOVs (the others empty; all of them
/// for a render without AOVs, [`HitRow::default`]).
#[derive(Default)]
pub struct HitRow<'a> {
    depth: &'a mut [f32],
    normal: &'a mut [Vec3],
    id: &'a mut [f32],
}

impl HitRow<'_> {
    /// Records `hit` as pixel `i` of the row.
    #[inline]
    pub fn set(&mut self, i: usize, hit: FirstHit) {
        if let Some(d) = self.depth.get_mut(i) {
            *d = hit.depth;
        }
        if let Some(n) = self.normal.get_mut(i) {
            *n = hit.normal;
        }
        if let Some(o) = self.id.get_mut(i) {
            *o = hit.id;
        }
    }
}

/// Records, for each pixel of a region, the primary hit of the camera sample nearest
/// its centre among the samples in its square, offered by any thread in any order
/// (behind a lock per row, whose memory is allocated at its first sample). It serves
/// samplers that share samples between pixels, such as a4's adaptive grid, whose
/// corners belong to four pixels' squares.
///
/// A sample at image-plane point (x, y) belongs to pixel (⌊x + ½⌋, ⌊y + ½⌋), the pixel
/// whose half-open square [j − ½, j + ½) × [k − ½, k + ½) holds it: a4's shared corner
/// (j − ½, k − ½) is pixel (j, k)'s. Of a pixel's samples the nearest to its centre
/// wins; equally near ones are ordered by their point and then their lens point, so
/// the choice is the same in whatever order threads deliver the samples (the AOVs are
/// as deterministic as the image).
///
/// In a `--region` render, a pixel on the region's border can miss a sample that a
/// neighbour outside the region would have traced into its square (a4's adaptive edge
/// points): there its AOVs may come from another sample than in the full render, as
/// its density does.
pub struct NearestSampleHits {
    region: Region,
    /// One lock per row of the region: the samplers work row by row, so a lock is
    /// almost never contended. Empty until the row's first sample.
    rows: Vec<Mutex<Vec<(NearestSample, FirstHit)>>>,
}

impl NearestSampleHits {
    /// Bytes a pixel of a row holds once the row has a sample.
    pub const BYTES_PER_PIXEL: u64 = std::mem::size_of::<(NearestSample, FirstHit)>() as u64;

    /// A recorder for the pixels of `region`, none recorded yet.
    #[must_use]
    pub fn new(region: Region) -> Self {
        Self { region, rows: (0..region.height()).map(|_| Mutex::new(Vec::new())).collect() }
    }

    /// Offers the primary hit of `sample`; it is kept when the sample is the nearest
    /// to its pixel's centre so far (pixels outside the region are not recorded).
    #[inline]
    pub fn offer(&self, sample: CameraSample, hit: FirstHit) {
        let (x, y) = (sample.x + 0.5, sample.y + 0.5);
        // ⌊x + ½⌋ by truncation, for x + ½ ≥ 0 (points before the image's first row or
        // column belong to no pixel; huge ones saturate and fall outside the region).
        if !(x >= 0.0 && y >= 0.0) {
            return;
        }
        let (j, k) = (x as u32, y as u32);
        if !self.region.contains(j, k) {
            return;
        }
        let mut row = self.rows[(k - self.region.y0) as usize].lock().unwrap_or_else(PoisonError::into_inner);
        if row.is_empty() {
            row.resize(self.region.width() as usize, (NearestSample::NONE, FirstHit::MISS));
        }
        let (nearest, kept) = &mut row[(j - self.region.x0) as usize];
        if nearest.offer(j, k, sample) {
            *kept = hit;
        }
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

    fn hit(t: f32, object: u32) -> Hit {
        let (point, z) = (Vec3::ZERO, Vec3::Z);
        let uv = crate::math::Vec2::ZERO;
        Hit {
            t,
            point,
            point_error: point,
            geometric_normal: z,
            shading_normal: z,
            front_face: true,
            uv,
            object,
            primitive: 0,
            material: 0,
        }
    }

    /// Records the samples in the given order and returns the depth AOV.
    fn depths(region: Region, offers: &[(CameraSample, Option<Hit>)]) -> Vec<f32> {
        let mut aovs = PrimaryHitAovs::new(region, &AovSet { depth: true, ..AovSet::default() });
        let record = NearestSampleHits::new(region);
        for (s, h) in offers {
            record.offer(*s, FirstHit::of(h.as_ref()));
        }
        aovs.merge(record);
        aovs.into_buffers().depth.unwrap().pixels().to_vec()
    }

    #[test]
    fn the_sample_nearest_the_centre_wins_in_any_order() {
        let region = Region::full(2, 1);
        let offers = [
            (CameraSample::at(0.3, 0.2), Some(hit(3.0, 0))),
            (CameraSample::at(0.0, 0.0), Some(hit(1.0, 0))), // pixel 0's centre
            (CameraSample::at(-0.4, 0.4), None),
            (CameraSample::at(1.2, 0.0), Some(hit(5.0, 1))), // pixel 1's only sample
        ];
        assert_eq!(depths(region, &offers), [1.0, 5.0]);
        let mut reversed = offers;
        reversed.reverse();
        assert_eq!(depths(region, &reversed), [1.0, 5.0]);
        // Pixel 0 without its centre: the miss at distance 0.57 loses to 0.36.
        assert_eq!(depths(region, &offers[2..]), [f32::INFINITY, 5.0]);
        assert_eq!(depths(region, &[offers[0], offers[2]]), [3.0, f32::INFINITY]);
    }

    #[test]
    fn equally_near_samples_are_chosen_by_position_not_arrival() {
        // Four corners of pixel (0, 0) at the same distance: the top-left one, the only
        // one of them inside the pixel's half-open square, is its own.
        let corners = [(-0.5f32, -0.5f32), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)];
        let offers: Vec<_> =
            corners.iter().enumerate().map(|(i, &(x, y))| (CameraSample::at(x, y), Some(hit(i as f32, 0)))).collect();
        assert_eq!(depths(Region::full(1, 1), &offers), [0.0]);
        // Two samples equally near the centre inside the square: the upper one, then
        // the left one, whichever comes first.
        let a = (CameraSample::at(0.25, -0.25), Some(hit(7.0, 0)));
        let b = (CameraSample::at(-0.25, 0.25), Some(hit(8.0, 0)));
        let c = (CameraSample::at(-0.25, -0.25), Some(hit(9.0, 0)));
        assert_eq!(depths(Region::full(1, 1), &[a, b, c]), [9.0]);
        assert_eq!(depths(Region::full(1, 1), &[b, a]), [7.0]);
        assert_eq!(depths(Region::full(1, 1), &[a, b]), [7.0]);
    }

    #[test]
    fn a_region_records_its_own_pixels_only() {
        let region = Region { x0: 1, y0: 1, x1: 2, y1: 3 };
        let offers = [
            (CameraSample::at(0.0, 1.0), Some(hit(1.0, 0))),
            (CameraSample::at(1.0, 1.0), Some(hit(2.0, 0))),
            (CameraSample::at(1.0, 2.4), Some(hit(3.0, 0))),
            (CameraSample::at(1.0, 3.0), Some(hit(4.0, 0))),
        ];
        assert_eq!(depths(region, &offers), [2.0, 3.0]);
        let set = AovSet { normal: true, id: true, ..AovSet::default() };
        let mut aovs = PrimaryHitAovs::new(region, &set);
        let record = NearestSampleHits::new(region);
        record.offer(offers[1].0, FirstHit::of(offers[1].1.as_ref()));
        aovs.merge(record);
        let b = aovs.into_buffers();
        assert_eq!(b.id.unwrap().pixels(), [0.0, -1.0]);
        assert_eq!(b.normal.unwrap().pixels(), [Vec3::Z, Vec3::ZERO]);
        assert!(b.depth.is_none() && b.density.is_none());
    }

    #[test]
    fn paths_sit_beside_the_output() {
        assert_eq!(aov_path(Path::new("dir/out.png"), "depth"), PathBuf::from("dir/out.depth.exr"));
    }
}
