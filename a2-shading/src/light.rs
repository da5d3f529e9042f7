//! What a light delivers to a surface point: the unit direction L towards it, its
//! distance, and the irradiance-like factor E of the shading equation.
//!
//! ```text
//! point:        L = (p_light − P)/|…|,  E = colour / (c0 + c1·d + c2·d²)
//! directional:  L = −direction,         E = colour                    (d = ∞)
//! spot:         as point, times cos(φ)^falloff inside the cone (φ ≤ angle), else 0,
//!               cos φ = axis · (−L)
//! area:         as a point light at its centre (soft shadows, sampling the area, arrive in a5)
//! ```

use common::color::Rgb;
use common::math::Vec3;
use common::scene::Light;

/// One light as seen from one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit vector from the point towards the light.
    pub direction: Vec3,
    /// Distance to the light (`f32::INFINITY` for a directional light): a shadow ray
    /// checks for blockers closer than this.
    pub distance: f32,
    /// E, the light's colour after attenuation (and the spot cone).
    pub irradiance: Rgb,
}

/// How `light` reaches point `p`; `None` where it cannot (a point light exactly at
/// `p`, where L is undefined, or a spot light's outside).
#[inline]
#[must_use]
pub fn sample(light: &Light, p: Vec3) -> Option<LightSample> {
    match *light {
        Light::Directional { direction, color } => {
            Some(LightSample { direction: -direction, distance: f32::INFINITY, irradiance: color })
        }
        Light::Point { position, color, attenuation } => point(position, color, attenuation, p),
        Light::Area { shape, color, attenuation, .. } => point(shape.center(), color, attenuation, p),
        Light::Spot { position, direction, cone_angle, falloff, color, attenuation } => {
            let s = point(position, color, attenuation, p)?;
            let cos_phi = direction.dot(-s.direction);
            if cos_phi < cone_angle.cos() || cos_phi <= 0.0 {
                return None;
            }
            Some(LightSample { irradiance: s.irradiance * cos_phi.powf(falloff), ..s })
        }
    }
}

/// A point light at `position` seen from `p`: the unit direction, the distance, and
/// E = colour / (c0 + c1·d + c2·d²); `None` where the direction is undefined.
#[must_use]
pub fn point(position: Vec3, color: Rgb, attenuation: Vec3, p: Vec3) -> Option<LightSample> {
    // assignment: begin a point light: direction, distance and attenuated colour
    let to_light = position - p;
    // Scale by the largest component before squaring, so a light beyond √f32::MAX
    // (≈ 1.8e19) away still has a finite length and a unit direction.
    let m = to_light.abs().max_element();
    // Zero (the light is on the point), NaN or ∞: no direction to the light.
    if m.is_nan() || m <= 0.0 || m.is_infinite() {
        return None;
    }
    let scaled = to_light / m;
    let length = scaled.length();
    let distance = m * length;
    // Only the terms in use: 0·∞ would be NaN should the distance still overflow.
    let term = |c: f32, d: f32| if c == 0.0 { 0.0 } else { c * d };
    let falloff = attenuation.x + term(attenuation.y, distance) + term(attenuation.z, distance * distance);
    Some(LightSample { direction: scaled / length, distance, irradiance: color / falloff })
    // assignment: end
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_with_attenuation() {
        let l = Light::Point {
            position: Vec3::new(0.0, 3.0, 0.0),
            color: Rgb::splat(2.0),
            attenuation: Vec3::new(1.0, 1.0, 0.0),
        };
        let s = sample(&l, Vec3::ZERO).unwrap();
        assert_eq!(s.direction, Vec3::Y);
        assert_eq!(s.distance, 3.0);
        assert_eq!(s.irradiance, Rgb::splat(0.5)); // 2 / (1 + 3)
        assert_eq!(sample(&l, Vec3::new(0.0, 3.0, 0.0)), None, "light on the point");
    }

    #[test]
    fn spot_cone_and_falloff() {
        let l = Light::Spot {
            position: Vec3::new(0.0, 1.0, 0.0),
            direction: -Vec3::Y,
            cone_angle: 30f32.to_radians(),
            falloff: 2.0,
            color: Rgb::ONE,
            attenuation: Vec3::X,
        };
        assert_eq!(sample(&l, Vec3::ZERO).unwrap().irradiance, Rgb::ONE);
        // 20° off the axis: cos² 20°; 40° off: outside.
        let p20 = Vec3::new(20f32.to_radians().tan(), 0.0, 0.0);
        let e = sample(&l, p20).unwrap().irradiance.x;
        assert!((e - 20f32.to_radians().cos().powi(2)).abs() < 1e-6);
        assert_eq!(sample(&l, Vec3::new(40f32.to_radians().tan(), 0.0, 0.0)), None);
    }
}
