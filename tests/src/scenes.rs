//! Small scenes built in code, for analytic tests.

use common::camera::CameraSpec;
use common::math::Vec3;
use common::scene::{Light, Material, Object, RenderSettings, Scene, Shape};

/// A camera at (0, 0, 5) looking down −z at the origin, 40° wide, `size`² pixels.
#[must_use]
pub fn looking_down_z(size: u32) -> Scene {
    Scene {
        source: None,
        camera: CameraSpec {
            eye: Vec3::new(0.0, 0.0, 5.0),
            view: -Vec3::Z,
            up: Vec3::Y,
            fov_degrees: 40.0,
            distance: 1.0,
        },
        settings: RenderSettings { width: size, height: size, ..Default::default() },
        background: Vec3::ZERO,
        ambient: Vec3::ONE,
        materials: vec![Material::default()],
        lights: Vec::new(),
        objects: Vec::new(),
        textures: Vec::new(),
    }
}

/// The unit sphere at the origin with material 0.
#[must_use]
pub fn unit_sphere() -> Object {
    Object {
        name: None,
        shape: Shape::Sphere { center: Vec3::ZERO, radius: 1.0 },
        material: 0,
        transform: None,
        inside_out: false,
    }
}

/// A white point light without attenuation.
#[must_use]
pub fn white_point_light(position: Vec3) -> Light {
    Light::Point { position, color: Vec3::ONE, attenuation: Vec3::X }
}
