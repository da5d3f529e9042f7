//! Supersampling: n samples per pixel from a [`SamplerKind`], spread over the
//! filter's footprint [−r, r]² around the pixel centre and averaged with the
//! filter's weights:
//!
//! ```text
//! pixel(j, k) = Σᵢ f(dᵢ)·trace(j + dᵢ) / Σᵢ f(dᵢ),   dᵢ = (2uᵢ − 1)·r,  uᵢ ∈ [0, 1)²
//! ```
//!
//! With the box filter (r = ½) the footprint is the pixel: the rectangle of half a
//! pixel spacing around its centre (DESIGN §4). One regular sample lands exactly on
//! the centre, which is a3's ray: that case gives a3's image bit for bit.
//!
//! For a thin-lens camera each sample also carries a lens point: the same kind of
//! pattern, drawn with a seed of its own and with its indices shuffled (sample i
//! takes lens point π(i) for a per-pixel permutation π), so the lens is stratified
//! as well as the pixel but which lens stratum goes with which pixel stratum is
//! random — the two dimension pairs are decorrelated. A pinhole ignores it.

use common::color::Rgb;
use common::math::Vec2;
use common::render::{CameraSample, PixelSampler};

use crate::filter::Filter;
use crate::hash::{LENS, hash_all, pixel_seed};
use crate::samplers::{SamplerKind, permute};

/// A supersampling pixel sampler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Supersampler {
    /// Where the samples go.
    pub kind: SamplerKind,
    /// Samples per pixel (checked by [`SamplerKind::check`]).
    pub spp: u32,
    /// How they are weighted.
    pub filter: Filter,
    /// Whether samples carry lens points. A pinhole ignores them, and drawing them
    /// costs a sampler evaluation and a permutation per sample (18 % of a 16-spp
    /// Sobol render), so [`crate::render`] sets this from the camera.
    pub lens: bool,
}

impl Supersampler {
    /// The offset from the pixel centre of sample `i` of pixel (j, k), in pixels.
    #[inline]
    #[must_use]
    pub fn offset(&self, j: u32, k: u32, i: u32) -> Vec2 {
        let u = self.kind.sample(i, self.spp, pixel_seed(j, k));
        (2.0 * u - Vec2::ONE) * self.filter.radius
    }

    /// The lens point, in [0, 1)², of sample `i` of pixel (j, k): point π(i) of the
    /// sampler's pattern for the seed hash(pixel seed, LENS), π a permutation of 0..n
    /// from the same seed.
    #[inline]
    #[must_use]
    pub fn lens(&self, j: u32, k: u32, i: u32) -> Vec2 {
        let seed = hash_all(&[pixel_seed(j, k), LENS]);
        self.kind.sample(permute(i, self.spp, seed), self.spp, seed)
    }

    /// Whether this sampler is a3's one ray through the pixel centre (and the lens
    /// centre): one regular sample lands on the centre, and with a filter weight of
    /// exactly 1 there (box and tent) `1·c / 1` is `c` bit for bit. The render then
    /// uses a3's [`common::render::PixelCenter`], which gives the same image without
    /// this sampler's arithmetic per pixel (a square root, two integer divisions and
    /// the filter's weight: 0.078 s → 0.066 s for a5's one-sample render of the bunny).
    #[must_use]
    pub fn is_pixel_centre(&self) -> bool {
        self.spp == 1 && self.kind == SamplerKind::Regular && self.filter.weight(0.0, 0.0) == 1.0
    }
}

impl PixelSampler for Supersampler {
    fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, mut trace: F) -> Rgb {
        // assignment: begin n filtered samples per pixel
        let (mut sum, mut weights) = (Rgb::ZERO, 0.0f32);
        for i in 0..self.spp {
            let d = self.offset(j, k, i);
            let w = self.filter.weight(d.x, d.y);
            if w == 0.0 {
                continue;
            }
            let (x, y) = (j as f32 + d.x, k as f32 + d.y);
            let sample =
                if self.lens { CameraSample { x, y, lens: self.lens(j, k, i) } } else { CameraSample::at(x, y) };
            sum += w * trace(sample);
            weights += w;
        }
        if weights == 0.0 { Rgb::ZERO } else { sum / weights }
        // assignment: end
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::FilterKind;

    /// What [`Supersampler::is_pixel_centre`] promises, so that rendering with a3's
    /// `PixelCenter` instead gives the same image: its one sample is the pixel centre
    /// through the lens centre, and the pixel is that sample's colour, bit for bit.
    #[test]
    fn a_pixel_centre_sampler_is_a3s_centre_ray_bit_for_bit() {
        let mut centre_samplers = 0;
        for kind in SamplerKind::ALL {
            for filter in [FilterKind::Box, FilterKind::Tent, FilterKind::Gaussian, FilterKind::Mitchell] {
                for (spp, lens) in [(1, false), (1, true), (4, false)] {
                    let s = Supersampler { kind, spp, filter: Filter::new(filter), lens };
                    if !s.is_pixel_centre() {
                        continue;
                    }
                    centre_samplers += 1;
                    for (j, k) in [(0, 0), (7, 3), (1023, 4095)] {
                        for colour in [Rgb::new(0.1, 1e-30, 3e38), Rgb::new(1.0 / 3.0, 0.7, f32::MIN_POSITIVE)] {
                            let mut samples = Vec::new();
                            let c = s.sample_pixel(j, k, |sample| {
                                samples.push(sample);
                                colour
                            });
                            assert_eq!(samples, [CameraSample::at(j as f32, k as f32)], "{s:?}");
                            assert_eq!(c.to_array().map(f32::to_bits), colour.to_array().map(f32::to_bits), "{s:?}");
                        }
                    }
                }
            }
        }
        // One regular sample with the box or the tent filter, with or without a lens.
        assert_eq!(centre_samplers, 4);
    }
}
