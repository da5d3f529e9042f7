//! Reconstruction filters: how much a sample at offset (dx, dy) pixels from a pixel's
//! centre counts towards that pixel. All are separable, f(dx)·f(dy), and zero
//! beyond the radius r; the pixel is the weighted mean Σ f(dᵢ)·cᵢ / Σ f(dᵢ) of its
//! samples, so the weights are normalised whatever their scale.
//!
//! | filter | f(x), for \|x\| ≤ r | default r |
//! |---|---|---|
//! | box | 1 | ½ (the pixel itself) |
//! | tent | 1 − \|x\|/r | 1 |
//! | gaussian | e^(−x²/2σ²) − e^(−r²/2σ²), σ = r/3 | 1.5 |
//! | mitchell | Mitchell–Netravali cubic with B = C = ⅓ on 2\|x\|/r | 2 |

/// The reconstruction filters.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FilterKind {
    /// Constant over the footprint.
    #[default]
    Box,
    /// Linear falloff to the radius.
    Tent,
    /// A Gaussian shifted to reach 0 at the radius.
    Gaussian,
    /// The Mitchell–Netravali cubic (B = C = 1/3), with small negative lobes.
    Mitchell,
}

/// A filter and its radius in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    /// Which filter.
    pub kind: FilterKind,
    /// Its radius in pixels: samples are spread over [−r, r]² around the centre.
    pub radius: f32,
}

impl Filter {
    /// `kind` with its default radius.
    #[must_use]
    pub fn new(kind: FilterKind) -> Self {
        let radius = match kind {
            FilterKind::Box => 0.5,
            FilterKind::Tent => 1.0,
            FilterKind::Gaussian => 1.5,
            FilterKind::Mitchell => 2.0,
        };
        Self { kind, radius }
    }

    /// The weight of a sample at offset (dx, dy) pixels from the pixel centre.
    #[must_use]
    pub fn weight(&self, dx: f32, dy: f32) -> f32 {
        self.weight_1d(dx) * self.weight_1d(dy)
    }

    fn weight_1d(&self, x: f32) -> f32 {
        // assignment: begin the reconstruction filters' 1-D weights
        let (x, r) = (x.abs(), self.radius);
        if x > r {
            return 0.0;
        }
        match self.kind {
            FilterKind::Box => 1.0,
            FilterKind::Tent => 1.0 - x / r,
            FilterKind::Gaussian => {
                let sigma = r / 3.0;
                let g = |t: f32| (-t * t / (2.0 * sigma * sigma)).exp();
                g(x) - g(r)
            }
            FilterKind::Mitchell => mitchell(2.0 * x / r, 1.0 / 3.0, 1.0 / 3.0),
        }
        // assignment: end
    }
}

/// The Mitchell–Netravali cubic for |x| ≤ 2 (1988), as in pbrt: 1/6 × a piecewise
/// cubic in |x| with parameters B and C.
fn mitchell(x: f32, b: f32, c: f32) -> f32 {
    let x = x.abs();
    let v = if x < 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * x * x * x + (-18.0 + 12.0 * b + 6.0 * c) * x * x + (6.0 - 2.0 * b)
    } else if x < 2.0 {
        (-b - 6.0 * c) * x * x * x + (6.0 * b + 30.0 * c) * x * x + (-12.0 * b - 48.0 * c) * x + (8.0 * b + 24.0 * c)
    } else {
        0.0
    };
    v / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫∫ f over its support, by the midpoint rule.
    fn integral(f: &Filter) -> f64 {
        let n = 400;
        let h = 2.0 * f64::from(f.radius) / f64::from(n);
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = -f64::from(f.radius) + (f64::from(i) + 0.5) * h;
                let y = -f64::from(f.radius) + (f64::from(j) + 0.5) * h;
                sum += f64::from(f.weight(x as f32, y as f32)) * h * h;
            }
        }
        sum
    }

    #[test]
    fn filters_are_zero_outside_and_peak_at_the_centre() {
        for kind in [FilterKind::Box, FilterKind::Tent, FilterKind::Gaussian, FilterKind::Mitchell] {
            let f = Filter::new(kind);
            assert_eq!(f.weight(f.radius * 1.01, 0.0), 0.0, "{kind:?}");
            assert!(f.weight(0.0, 0.0) >= f.weight(0.3, 0.2), "{kind:?}");
            assert!(integral(&f) > 0.0);
        }
        // Known closed-form integrals: box (2r)², tent r², Mitchell (B+2C=1 ⇒ ∫f = 1 per axis, × (r/2)²).
        assert!((integral(&Filter::new(FilterKind::Box)) - 1.0).abs() < 1e-3);
        assert!((integral(&Filter::new(FilterKind::Tent)) - 1.0).abs() < 1e-3);
        assert!((integral(&Filter::new(FilterKind::Mitchell)) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn mitchell_has_negative_lobes_and_continuity() {
        assert!(mitchell(1.5, 1.0 / 3.0, 1.0 / 3.0) < 0.0);
        let (l, r) = (mitchell(1.0 - 1e-4, 1.0 / 3.0, 1.0 / 3.0), mitchell(1.0 + 1e-4, 1.0 / 3.0, 1.0 / 3.0));
        assert!((l - r).abs() < 1e-3);
        assert!(mitchell(2.0, 1.0 / 3.0, 1.0 / 3.0).abs() < 1e-6);
    }
}
