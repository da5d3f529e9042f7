//! Ray/sphere precision, robustness.md §7 test T4 (§2 explains the cancellation and
//! has the measurements the threshold comes from).
//!
//! **Setup.** Radii R ∈ {1e-3, 1e-1, 1, 1e2, 1e4} × origin distances D/R ∈ {2, 10,
//! 1e2, 1e3, 1e4} × centres {0, (1e5, 1e5, 1e5)}; 5·10⁴ rays per cell, each aimed at
//! a random point within 0.9 R of the centre, so every ray hits. Plus the
//! near-surface case: R = 1e4 with origins h ∈ {1e-2, 1, 1e2} above the surface,
//! heading in. The reference is the same f32 inputs evaluated in f64, so only the
//! algorithm's error is counted, not the rounding of the inputs.
//!
//! **Metric and threshold.** The *scaled* error |t − t_ref| / (ε·(|o − c| + R)),
//! ε = 2⁻²³: **max ≤ 4** (the stable forms measure ≤ 2.6), and **0 false misses**.
//! Not the relative t error: near a large sphere it is limited by the conditioning
//! of the problem itself (`|f|² − R²` cancels for every f32 method, relative error
//! ≈ 1e-2 at h = 1e-2), which the test prints to show why.
//!
//! **Negative control.** The slides' quadratic `(−b ± √(b² − 4ac))/2a`
//! ([`a1_casting::sphere::intersect_naive`]) on the same rays: robustness.md measured
//! 24 / 336 / 4 800 scaled ulps at D/R = 10 / 1e2 / 1e3 and 13–21 % false misses at 1e4.

use a1_casting::sphere::{Sphere, intersect_naive};
use common::math::DVec3;
use common::ray::Ray;
use tests::stress::{Rng, percent};

const RAYS_PER_CELL: usize = 50_000;

/// The nearest positive root in f64 of the f32 inputs, with the same stable
/// formulas as the kernel (closest-approach discriminant, Numerical Recipes roots).
fn reference_t(sphere: &Sphere, ray: &Ray) -> Option<f64> {
    let (o, d, c, r) = (ray.origin.as_dvec3(), ray.dir.as_dvec3(), sphere.center.as_dvec3(), f64::from(sphere.radius));
    let f = o - c;
    let a = d.dot(d);
    let half_b = f.dot(d);
    let l = (f - (half_b / a) * d).length();
    let disc = (r - l) * (r + l);
    if disc < 0.0 {
        return None;
    }
    let q = -(half_b + (a * disc).sqrt().copysign(half_b));
    let (t0, t1) = ((f.dot(f) - r * r) / q, q / a);
    let (t0, t1) = (t0.min(t1), t0.max(t1));
    if t0 > 0.0 {
        Some(t0)
    } else if t1 > 0.0 {
        Some(t1)
    } else {
        None
    }
}

/// The worst errors of one kernel over a set of rays.
#[derive(Clone, Copy, Debug, Default)]
struct Errors {
    rays: usize,
    false_misses: usize,
    max_scaled: f64,
    max_relative: f64,
}

impl Errors {
    fn add(&mut self, sphere: &Sphere, ray: &Ray, t_ref: f64, t: Option<f32>) {
        self.rays += 1;
        let Some(t) = t else {
            self.false_misses += 1;
            return;
        };
        let scale = f64::from(f32::EPSILON)
            * ((ray.origin - sphere.center).as_dvec3().length() + f64::from(sphere.radius))
            / ray.dir.as_dvec3().length();
        let err = (f64::from(t) - t_ref).abs();
        self.max_scaled = self.max_scaled.max(err / scale);
        self.max_relative = self.max_relative.max(err / t_ref);
    }

    fn merge(&mut self, o: &Self) {
        self.rays += o.rays;
        self.false_misses += o.false_misses;
        self.max_scaled = self.max_scaled.max(o.max_scaled);
        self.max_relative = self.max_relative.max(o.max_relative);
    }
}

/// Robust and naive errors for rays from origins at distance `dist(R)` from the
/// centre (random direction) aimed within 0.9 R of it.
fn sweep_cell(center: DVec3, radius: f64, dist: f64, seed: u64) -> (Errors, Errors) {
    let sphere = Sphere { center: center.as_vec3(), radius: radius as f32 };
    let mut rng = Rng::new(seed);
    let (mut robust, mut naive) = (Errors::default(), Errors::default());
    for _ in 0..RAYS_PER_CELL {
        let origin = (center + rng.unit_vector() * dist).as_vec3();
        let target = sphere.center.as_dvec3() + rng.in_ball(0.9 * radius);
        let ray = Ray::new(origin, (target - origin.as_dvec3()).normalize().as_vec3());
        let t_ref = reference_t(&sphere, &ray).expect("every ray is aimed inside the sphere");
        robust.add(&sphere, &ray, t_ref, sphere.intersect(&ray, f32::INFINITY));
        naive.add(&sphere, &ray, t_ref, intersect_naive(&sphere, &ray, f32::INFINITY));
    }
    (robust, naive)
}

#[test]
fn t4_sphere_precision_sweep() {
    let mut all_robust = Errors::default();
    let mut naive_worst = Errors::default();
    let mut seed = 40;
    for center in [DVec3::ZERO, DVec3::splat(1e5)] {
        for radius in [1e-3, 1e-1, 1.0, 1e2, 1e4] {
            for d_over_r in [2.0, 10.0, 1e2, 1e3, 1e4] {
                seed += 1;
                let (robust, naive) = sweep_cell(center, radius, d_over_r * radius, seed);
                if center == DVec3::ZERO && radius == 1.0 {
                    eprintln!(
                        "T4 R=1, D/R={d_over_r:e}: robust max {:.2} scaled ulps, {} false misses; \
                         naive max {:.1}, {:.2} % false misses",
                        robust.max_scaled,
                        robust.false_misses,
                        naive.max_scaled,
                        percent(naive.false_misses, naive.rays)
                    );
                }
                assert!(
                    robust.false_misses == 0 && robust.max_scaled <= 4.0,
                    "T4 centre {center}, R={radius:e}, D/R={d_over_r:e}: {robust:?}"
                );
                all_robust.merge(&robust);
                naive_worst.merge(&naive);
            }
        }
    }
    eprintln!("T4 sweep, robust over all 50 cells: {all_robust:?}");
    eprintln!("T4 sweep, negative control (naive quadratic), worst cell values: {naive_worst:?}");
    assert!(
        naive_worst.max_scaled > 4.0 && naive_worst.false_misses > 0,
        "T4: the negative control should fail the sweep"
    );
}

/// R = 1e4, origins h above the surface heading in: the scaled error stays small,
/// while the relative error is large for every f32 method (the problem's own
/// conditioning), which is why T4 uses the scaled metric.
#[test]
fn t4_sphere_near_surface() {
    let radius = 1e4;
    for (i, h) in [1e-2, 1.0, 1e2].into_iter().enumerate() {
        for center in [DVec3::ZERO, DVec3::splat(1e5)] {
            let sphere = Sphere { center: center.as_vec3(), radius: radius as f32 };
            let mut rng = Rng::new(50 + i as u64);
            let (mut robust, mut naive) = (Errors::default(), Errors::default());
            for _ in 0..RAYS_PER_CELL {
                let n = rng.unit_vector();
                let origin = (center + n * (radius + h)).as_vec3();
                let target = sphere.center.as_dvec3() + rng.in_ball(0.9 * radius);
                let ray = Ray::new(origin, (target - origin.as_dvec3()).normalize().as_vec3());
                let Some(t_ref) = reference_t(&sphere, &ray) else { continue };
                robust.add(&sphere, &ray, t_ref, sphere.intersect(&ray, f32::INFINITY));
                naive.add(&sphere, &ray, t_ref, intersect_naive(&sphere, &ray, f32::INFINITY));
            }
            eprintln!(
                "T4 near surface h={h:e}, centre {center}: robust max {:.2} scaled ulps (relative {:.1e}), {} false \
                 misses; naive max {:.2} (relative {:.1e}), {} false misses",
                robust.max_scaled,
                robust.max_relative,
                robust.false_misses,
                naive.max_scaled,
                naive.max_relative,
                naive.false_misses
            );
            assert!(robust.rays >= RAYS_PER_CELL / 2, "T4 near surface: too few rays hit");
            assert!(
                robust.false_misses == 0 && robust.max_scaled <= 4.0,
                "T4 near surface h={h:e}, centre {center}: {robust:?}"
            );
            if h == 1e-2 && center == DVec3::ZERO {
                // The naive relative-error criterion ("< 1e-5") would fail the robust
                // kernel here: the metric, not the kernel, is wrong for this case.
                assert!(robust.max_relative > 1e-5, "T4: expected conditioning-limited relative error");
            }
        }
    }
}
