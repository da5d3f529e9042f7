//! How deep the ray tree grows: a hard depth limit and Hall's adaptive cut-off.
//!
//! Every secondary ray carries the product of the reflection (and, from a6,
//! transmission) factors along its path, its *weight* w: the most it can add to the
//! pixel. Hall and Greenberg (1983) stop spawning rays whose weight is too small to
//! matter; a hard `max_depth` caps what the cut-off cannot (two facing perfect
//! mirrors). DESIGN §5 decides the details:
//!
//! ```text
//! a ray at depth d (camera rays: d = 0) spawns children only while d < max_depth;
//! a child of weight w is traced iff  max(w.r, w.g, w.b) ≥ min_weight  and  w ≠ 0
//! ```
//!
//! A ray at `max_depth` still gets its local shading (shadow rays included) and a
//! miss there returns the background. Two facing mirrors with kr = 0.5 therefore
//! trace min(max_depth, ⌊ln min_weight / ln 0.5⌋) = 13 reflection rays per eye ray at
//! the default 1e-4 (0.5¹³ ≥ 10⁻⁴ > 0.5¹⁴).
//!
//! **Haines' statistics mode** (`--spd`, [`RayTree::HAINES`]): the SPD Readme's rules
//! for counting rays. Tree depth 5 counting the eye ray as 1 (our `max_depth` 4), no
//! cut-off at all, and every ray the rules spawn is traced — zero-weight ones too
//! (a reflection ray off a transmitter with Ks = 0) — so that the counts compare with
//! other tracers'.

/// The limits of the ray tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayTree {
    /// Depth at which rays spawn no children (camera rays have depth 0).
    pub max_depth: u32,
    /// Children whose weight's largest component is below this are not traced.
    pub min_weight: f32,
    /// Haines' counting rules: no cut-off, and zero-weight children traced too.
    pub haines: bool,
}

/// The deepest ray tree allowed: beyond a thousand levels a Whitted tracer only
/// bounces between mirrors, and each level takes stack space (checked by a test that
/// renders facing mirrors at this depth).
pub const MAX_DEPTH: u32 = 1000;

impl Default for RayTree {
    /// DESIGN §5's defaults: `max_depth` 5, `min_weight` 1e-4.
    fn default() -> Self {
        Self { max_depth: 5, min_weight: 1e-4, haines: false }
    }
}

impl RayTree {
    /// Haines' SPD testing procedure: tree depth 5 with the eye ray at depth 1, no
    /// weight cut-off, zero-weight rays traced and counted.
    pub const HAINES: Self = Self { max_depth: 4, min_weight: 0.0, haines: true };

    /// The limits a scene asks for (its `[render]` table, else the defaults).
    #[must_use]
    pub fn of(scene: &common::scene::Scene) -> Self {
        Self { max_depth: scene.settings.max_depth, min_weight: scene.settings.min_weight, haines: false }
    }

    /// Whether a ray at `depth` may spawn children.
    #[inline]
    #[must_use]
    pub fn spawns_at(&self, depth: u32) -> bool {
        // assignment: begin whether a ray at this depth spawns children (max_depth)
        depth < self.max_depth
        // assignment: end
    }

    /// Whether a child whose accumulated weight is `weight` is traced.
    #[inline]
    #[must_use]
    pub fn traces(&self, weight: common::color::Rgb) -> bool {
        // assignment: begin whether a child of this weight is traced (min_weight)
        let w = weight.max_element();
        self.haines || (w > 0.0 && w >= self.min_weight)
        // assignment: end
    }

    /// Checks the limits given on the command line or in a scene.
    ///
    /// # Errors
    /// A depth above [`MAX_DEPTH`], or a weight that is negative or not a number.
    pub fn check(&self) -> Result<(), String> {
        if self.max_depth > MAX_DEPTH {
            return Err(format!("max_depth {} is above the limit of {MAX_DEPTH}", self.max_depth));
        }
        if !(self.min_weight >= 0.0 && self.min_weight.is_finite()) {
            return Err(format!("min_weight must be a number ≥ 0, not {}", self.min_weight));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use common::color::Rgb;

    #[test]
    fn the_cut_off_compares_the_largest_component() {
        let t = RayTree::default();
        assert!(t.traces(Rgb::new(1e-4, 0.0, 0.0)));
        assert!(!t.traces(Rgb::splat(0.99e-4)));
        assert!(!t.traces(Rgb::ZERO));
        // With no cut-off a zero weight is still not worth a ray — except in Haines' mode.
        let none = RayTree { min_weight: 0.0, ..t };
        assert!(!none.traces(Rgb::ZERO) && none.traces(Rgb::splat(1e-30)));
        assert!(RayTree::HAINES.traces(Rgb::ZERO));
    }

    #[test]
    fn half_mirrors_reach_thirteen_levels() {
        let t = RayTree { max_depth: 100, ..RayTree::default() };
        let levels = (1..).take_while(|&k| t.traces(Rgb::splat(0.5f32.powi(k)))).count();
        assert_eq!(levels, 13);
    }
}
