//! Refraction, total internal reflection and Fresnel (a6's math), robustness.md §7
//! test T10 plus its part of T11 (NaN fuzz). §5 lists the failure modes; the exact
//! values are Mitsuba's `test_fresnel.py`.
//!
//! **Properties** (proptest, fixed seed, 20 000 cases): random unit wᵢ and n,
//! η ∈ [1/2.5, 2.5], either side of the surface:
//! * Snell: |sin θᵢ − η sin θₜ| **≤ 1e-5**; ||wₜ| − 1| **≤ 1e-5** (Mitsuba's atol);
//!   wₜ leaves through the other side, in the plane of incidence (|wₜ · (wᵢ × n)|
//!   **≤ 1e-5**);
//! * the TIR decision equals the f64 one except within **1e-6** of the critical
//!   cosine; F ∈ **[0, 1]**, F = **1 under TIR**, and F within 1e-5 of f64 (where
//!   cos θₜ > 0.05: nearer the critical angle F is too steep for that).
//!
//! **Exact values and edge inputs:** F(1, 1.5) = 0.04 ± 1e-6; F(0, 1.5) = 1; glass
//! in air against Fresnel's sine/tangent form at five angles, the printed 45° values
//! and Brewster's angle; glass → air at 45° is TIR; Snell over 20 angles; η = 1 gives
//! F = 0 and wₜ = −wᵢ (5e-7);
//! cos θ ∈ {±1, 0, −0.0, 1 + ulp} and non-unit, zero and NaN vectors never give NaN.
//!
//! **Negative controls:** the unguarded square root ([`refract_naive`]) is NaN past
//! the critical angle; Schlick on the wrong cosine ([`fresnel_schlick_naive`]) gives
//! ≈ 0.04–0.1 where the exact F is 1.

use a6_refract::fresnel::{fresnel_dielectric, fresnel_schlick_naive};
use a6_refract::refract::{reflect, refract, refract_naive};
use common::math::{DVec3, Vec3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(seed: u64, cases: u32) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(seed), failure_persistence: None, ..Config::default() }
}

/// A unit vector from two uniform numbers (normalised in f32, as a renderer's are:
/// its length may be 1 ± 1 ulp).
fn unit(z: f64, phi: f64) -> Vec3 {
    let s = (1.0 - z * z).max(0.0).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z).as_vec3().normalize()
}

/// The f64 reference: TIR or not, and F, for the same f32 inputs.
fn reference(cos_i: f32, eta: f32) -> (bool, f64) {
    let (mut c, mut eta) = (f64::from(cos_i).clamp(-1.0, 1.0), f64::from(eta));
    if c < 0.0 {
        eta = 1.0 / eta;
        c = -c;
    }
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if sin2_t >= 1.0 {
        return (true, 1.0);
    }
    let ct = (1.0 - sin2_t).sqrt();
    let rp = (eta * c - ct) / (eta * c + ct);
    let rs = (c - eta * ct) / (c + eta * ct);
    (false, 0.5 * (rp * rp + rs * rs))
}

fn arb_eta() -> impl Strategy<Value = f32> {
    (-1.0f64..1.0).prop_map(|x| 2.5f64.powf(x) as f32)
}

proptest! {
    #![proptest_config(config(100, 20_000))]

    #[test]
    fn t10_snell_unit_length_tir_and_fresnel(
        zi in -1.0f64..1.0, pi in 0.0f64..std::f64::consts::TAU,
        zn in -1.0f64..1.0, pn in 0.0f64..std::f64::consts::TAU,
        eta in arb_eta(),
    ) {
        let (wi, n) = (unit(zi, pi), unit(zn, pn));
        let cos_i = n.dot(wi);
        let eta_eff = if cos_i < 0.0 { 1.0 / eta } else { eta };
        let (tir_ref, f_ref) = reference(cos_i, eta);
        let critical = (1.0 - f64::from(eta_eff).powi(2)).max(0.0).sqrt();
        let near_critical = (f64::from(cos_i.abs()) - critical).abs() < 1e-6;
        let f = fresnel_dielectric(cos_i, eta);
        prop_assert!((0.0..=1.0).contains(&f), "F = {f}");
        match refract(wi, n, eta) {
            None => {
                prop_assert!(tir_ref || near_critical, "TIR where f64 refracts: cos {cos_i}, η {eta}");
                prop_assert_eq!(f, 1.0);
            }
            Some(wt) => {
                prop_assert!(!tir_ref || near_critical, "refracts where f64 has TIR: cos {cos_i}, η {eta}");
                prop_assert!(wt.is_finite());
                prop_assert!(((wt.length() - 1.0).abs()) <= 1e-5, "|wt| = {}", wt.length());
                let (sin_i, sin_t) = (wi.cross(n).length(), wt.cross(n).length());
                prop_assert!((sin_i - eta_eff * sin_t).abs() <= 1e-5, "Snell residual {}", sin_i - eta_eff * sin_t);
                prop_assert!(wt.dot(n) * cos_i <= 0.0, "wt on the same side as wi");
                // wt stays in the plane of incidence, spanned by wi and n.
                let out_of_plane = wt.dot(wi.cross(n));
                prop_assert!(out_of_plane.abs() <= 1e-5, "wt leaves the plane of incidence by {out_of_plane}");
                // F against f64, except near the critical angle, where F is steep
                // (dF/dcos θ → ∞) and f32's cos θ decides it.
                let cos_t_ref = (1.0 - (1.0 - f64::from(cos_i).powi(2)) / f64::from(eta_eff).powi(2)).max(0.0).sqrt();
                if cos_t_ref > 0.05 {
                    prop_assert!((f64::from(f) - f_ref).abs() <= 1e-5, "F {f} vs f64 {f_ref}");
                }
            }
        }
    }

    /// T11's fuzz of the same functions: arbitrary finite vectors (not unit, zero)
    /// and η over many decades never give NaN.
    #[test]
    fn t11_refraction_fuzz_never_nan(
        wi in prop::array::uniform3(-1e3f32..1e3), n in prop::array::uniform3(-1e3f32..1e3),
        eta in (-6.0f64..6.0).prop_map(|x| 10f64.powf(x) as f32),
        cos in -2.0f32..2.0,
    ) {
        let (wi, n) = (Vec3::from_array(wi), Vec3::from_array(n));
        if let Some(wt) = refract(wi, n, eta) {
            prop_assert!(wt.is_finite(), "refract({wi}, {n}, {eta}) = {wt}");
        }
        prop_assert!(reflect(wi, n).is_finite());
        let f = fresnel_dielectric(cos, eta);
        prop_assert!((0.0..=1.0).contains(&f), "F({cos}, {eta}) = {f}");
    }
}

#[test]
fn t10_exact_values_and_edge_inputs() {
    // Mitsuba's exact values.
    assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() <= 1e-6);
    assert_eq!(fresnel_dielectric(0.0, 1.5), 1.0);
    assert_eq!(fresnel_dielectric(-0.0, 1.5), 1.0);
    let c45 = std::f32::consts::FRAC_1_SQRT_2;
    let wi45 = Vec3::new(c45, 0.0, c45);
    // Glass → air at 45°: from inside (cos < 0 with η = 1.5), or as η = 1/1.5.
    assert_eq!(refract(wi45, -Vec3::Z, 1.5), None);
    assert_eq!(refract(wi45, Vec3::Z, 1.0 / 1.5), None);
    assert_eq!(fresnel_dielectric(-c45, 1.5), 1.0);
    // Glass (n = 1.5) in air, against values that do not come from the cosine form
    // the code (and `reference`) use: Fresnel's sine and tangent form,
    // R = ½ (sin²(θi − θt)/sin²(θi + θt) + tan²(θi − θt)/tan²(θi + θt)), in f64 at
    // 10°, 30°, 45°, 60° and 80°; the figures optics texts print, R = 4 % at normal
    // incidence and R_s = 9.2 %, R_p = 0.85 % at 45° (to their printed digits); and at
    // Brewster's angle atan 1.5, R_p = 0 and R_s = ((n² − 1)/(n² + 1))², so R = 0.073964.
    let sine_tangent_form = |deg: f64| {
        let (i, t) = (deg.to_radians(), (deg.to_radians().sin() / 1.5).asin());
        0.5 * ((i - t).sin().powi(2) / (i + t).sin().powi(2) + (i - t).tan().powi(2) / (i + t).tan().powi(2))
    };
    let f = |deg: f64| f64::from(fresnel_dielectric(deg.to_radians().cos() as f32, 1.5));
    for deg in [10.0, 30.0, 45.0, 60.0, 80.0] {
        assert!(
            (f(deg) - sine_tangent_form(deg)).abs() <= 1e-6,
            "F at {deg}°: {} vs {}",
            f(deg),
            sine_tangent_form(deg)
        );
    }
    assert!((f(0.0) - 0.04).abs() <= 1e-6, "F at 0°: {}", f(0.0));
    assert!((f(45.0) - 0.5 * (0.092 + 0.0085)).abs() <= 0.5 * (0.0005 + 0.00005), "F at 45°: {}", f(45.0));
    let brewster = 1.5f64.atan().to_degrees();
    assert!((f(brewster) - 0.5 * (1.25f64 / 3.25).powi(2)).abs() <= 1e-6, "F at Brewster's angle: {}", f(brewster));
    // Snell over 20 angles, both ways.
    for i in 0..20 {
        let theta = (i as f32 + 0.5) * std::f32::consts::FRAC_PI_2 / 20.0;
        let wi = Vec3::new(theta.sin(), 0.0, theta.cos());
        for (n, eta) in [(Vec3::Z, 1.5), (-Vec3::Z, 1.5), (Vec3::Z, 1.0 / 1.33)] {
            let eta_eff = if n.dot(wi) < 0.0 { 1.0 / eta } else { eta };
            if let Some(wt) = refract(wi, n, eta) {
                assert!((wi.cross(n).length() - eta_eff * wt.cross(n).length()).abs() <= 1e-5);
            } else {
                assert!(theta.sin() / eta_eff >= 1.0 - 1e-6, "TIR below the critical angle at {theta}");
            }
        }
    }
    // Matched media: no reflection, no bending.
    for i in 1..=20 {
        let c = i as f32 / 20.0;
        let wi = Vec3::new((1.0 - c * c).sqrt(), 0.0, c);
        assert!(fresnel_dielectric(c, 1.0).abs() <= 5e-7);
        assert!((refract(wi, Vec3::Z, 1.0).unwrap() + wi).length() <= 5e-7);
    }
    // Edge cosines and vectors.
    let one_up = f32::from_bits(1.0f32.to_bits() + 1);
    for cos in [1.0, -1.0, 0.0, -0.0, one_up, -one_up, 2.0, f32::NAN, f32::INFINITY] {
        for eta in [1.0, 1.5, 1.0 / 1.5, 2.5, 0.4, 0.0, f32::INFINITY, f32::NAN] {
            let f = fresnel_dielectric(cos, eta);
            assert!((0.0..=1.0).contains(&f), "F({cos}, {eta}) = {f}");
        }
    }
    for wi in [Vec3::Z * one_up, Vec3::ZERO, Vec3::NAN, Vec3::INFINITY, Vec3::new(0.0, 0.0, -0.0)] {
        for n in [Vec3::Z, Vec3::ZERO, Vec3::NAN, -Vec3::Z * one_up] {
            for eta in [1.5, 1.0 / 1.5, 0.0, -1.0, f32::NAN, f32::INFINITY] {
                if let Some(wt) = refract(wi, n, eta) {
                    assert!(wt.is_finite(), "refract({wi}, {n}, {eta}) = {wt}");
                }
            }
        }
    }
}

#[test]
fn t10_negative_controls_fail() {
    // Past the critical angle (41.8° for glass → air), leaving glass at 45°…80°.
    let (mut naive_nan, mut schlick_wrong) = (0, 0);
    for i in 0..=35 {
        let theta = (45.0 + i as f32).to_radians();
        let wi = Vec3::new(theta.sin(), 0.0, theta.cos());
        assert_eq!(refract(wi, Vec3::Z, 1.0 / 1.5), None);
        naive_nan += usize::from(refract_naive(wi, Vec3::Z, 1.0 / 1.5).is_nan());
        let exact = fresnel_dielectric(-theta.cos(), 1.5);
        assert_eq!(exact, 1.0);
        schlick_wrong += usize::from(fresnel_schlick_naive(-theta.cos(), 1.5) < 0.5);
    }
    let just_past = fresnel_schlick_naive(-(42f32.to_radians().cos()), 1.5);
    eprintln!(
        "T10 negative controls: unguarded sqrt NaN in {naive_nan}/36 TIR cases; Schlick(cos θi) < 0.5 in \
         {schlick_wrong}/36 (at 42°: {just_past:.3} instead of 1)"
    );
    assert_eq!(naive_nan, 36, "T10: the unguarded sqrt should be NaN under TIR");
    assert!(schlick_wrong > 0 && just_past < 0.2, "T10: Schlick on the wrong cosine should miss TIR");
}
