//! What a scene contains, counted: primitives by kind, triangles, lights, materials
//! by kind, bounds. `aN-name info SCENE` prints it, and each stage uses it to say
//! once what it ignores ("a1-casting: ignoring 3 lights (shading arrives in
//! a2-shading)") and to skip work a scene does not need.

use std::fmt;

use super::{Material, Scene, Shape};
use crate::math::Vec3;

/// Counts of what a scene holds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneSummary {
    /// Sphere objects.
    pub spheres: usize,
    /// Cone and cylinder objects.
    pub cones: usize,
    /// Single-triangle objects.
    pub triangles: usize,
    /// Mesh objects.
    pub meshes: usize,
    /// Triangles over all meshes and single triangles.
    pub total_triangles: usize,
    /// Objects with a transform.
    pub transformed: usize,
    /// Point lights.
    pub point_lights: usize,
    /// Directional lights.
    pub directional_lights: usize,
    /// Spot lights.
    pub spot_lights: usize,
    /// Area lights (rectangle, disk, sphere).
    pub area_lights: usize,
    /// Materials used by some object, by kind (a material can be of several kinds).
    pub materials: MaterialKinds,
    /// World-space bounds of all objects: (min, max); inverted (min > max) when empty.
    pub bounds: (Vec3, Vec3),
    /// Whether the camera has a thin lens (aperture > 0).
    pub thin_lens: bool,
}

/// How many of the materials in use are of each kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaterialKinds {
    /// Neither mirror, glass nor textured.
    pub opaque: usize,
    /// kr > 0: mirror reflection (a5).
    pub mirror: usize,
    /// kt > 0: transparent, refracting (a6).
    pub glass: usize,
    /// With a texture bound to C, ks, kr or the bump (a7).
    pub textured: usize,
}

impl MaterialKinds {
    fn count(&mut self, m: &Material) {
        let mirror = m.kr.max_element() > 0.0;
        let glass = m.kt.max_element() > 0.0;
        let textured = !m.textures.is_empty();
        self.mirror += usize::from(mirror);
        self.glass += usize::from(glass);
        self.textured += usize::from(textured);
        self.opaque += usize::from(!(mirror || glass || textured));
    }
}

impl SceneSummary {
    /// Counts what `scene` holds.
    #[must_use]
    pub fn of(scene: &Scene) -> Self {
        let mut s = Self {
            bounds: (Vec3::INFINITY, Vec3::NEG_INFINITY),
            thin_lens: !scene.settings.lens.is_pinhole(),
            ..Self::default()
        };
        let mut used = vec![false; scene.materials.len()];
        for o in &scene.objects {
            used[o.material as usize] = true;
            s.transformed += usize::from(o.transform.is_some());
            let (lo, hi) = match &o.shape {
                Shape::Sphere { center, radius } => {
                    s.spheres += 1;
                    (*center - *radius, *center + *radius)
                }
                Shape::Cone { base, base_radius, apex, apex_radius, .. } => {
                    s.cones += 1;
                    let r = base_radius.max(*apex_radius);
                    (base.min(*apex) - r, base.max(*apex) + r)
                }
                Shape::Triangle { vertices } => {
                    s.triangles += 1;
                    s.total_triangles += 1;
                    (vertices[0].min(vertices[1]).min(vertices[2]), vertices[0].max(vertices[1]).max(vertices[2]))
                }
                Shape::Mesh(mesh) => {
                    s.meshes += 1;
                    s.total_triangles += mesh.triangles.len();
                    for &m in &mesh.triangle_materials {
                        used[m as usize] = true;
                    }
                    mesh.bounds()
                }
            };
            let (lo, hi) = match &o.transform {
                None => (lo, hi),
                Some(t) => {
                    // The box of the transformed corners bounds the transformed object.
                    let corners = (0..8).map(|i| {
                        t.point_to_world(Vec3::new(
                            if i & 1 == 0 { lo.x } else { hi.x },
                            if i & 2 == 0 { lo.y } else { hi.y },
                            if i & 4 == 0 { lo.z } else { hi.z },
                        ))
                    });
                    corners.fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), p| (a.min(p), b.max(p)))
                }
            };
            s.bounds = (s.bounds.0.min(lo), s.bounds.1.max(hi));
        }
        for (m, _) in scene.materials.iter().zip(&used).filter(|(_, u)| **u) {
            s.materials.count(m);
        }
        for l in &scene.lights {
            match l {
                super::Light::Point { .. } => s.point_lights += 1,
                super::Light::Directional { .. } => s.directional_lights += 1,
                super::Light::Spot { .. } => s.spot_lights += 1,
                super::Light::Area { .. } => s.area_lights += 1,
            }
        }
        s
    }

    /// All lights.
    #[must_use]
    pub fn lights(&self) -> usize {
        self.point_lights + self.directional_lights + self.spot_lights + self.area_lights
    }

    /// All objects.
    #[must_use]
    pub fn objects(&self) -> usize {
        self.spheres + self.cones + self.triangles + self.meshes
    }
}

impl fmt::Display for SceneSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "objects      {}", self.objects())?;
        writeln!(f, "  spheres    {}", self.spheres)?;
        writeln!(f, "  cones      {}", self.cones)?;
        writeln!(f, "  triangles  {}", self.triangles)?;
        writeln!(f, "  meshes     {}", self.meshes)?;
        writeln!(f, "  transformed {}", self.transformed)?;
        writeln!(f, "triangles    {} (in meshes and single)", self.total_triangles)?;
        writeln!(
            f,
            "lights       {} ({} point, {} directional, {} spot, {} area)",
            self.lights(),
            self.point_lights,
            self.directional_lights,
            self.spot_lights,
            self.area_lights
        )?;
        let m = self.materials;
        writeln!(
            f,
            "materials    {} opaque, {} mirror, {} glass, {} textured (in use)",
            m.opaque, m.mirror, m.glass, m.textured
        )?;
        let (lo, hi) = self.bounds;
        write!(f, "bounds       [{:.4}, {:.4}, {:.4}] – [{:.4}, {:.4}, {:.4}]", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z)
    }
}

/// A scene feature some stages cannot render yet, and the stage that adds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// Lights (and with them any shading beyond flat colour): a2-shading.
    Lights,
    /// A thin-lens camera (depth of field): a4-antialias.
    ThinLens,
    /// Area lights, rendered as point lights at their centres before a5 (soft
    /// shadows): a5-shadows-reflect.
    AreaLights,
    /// Mirror reflection (kr > 0): a5-shadows-reflect.
    Reflection,
    /// Transparency and refraction (kt > 0): a6-refract.
    Refraction,
    /// Image textures: a7-textures.
    Textures,
}

impl Feature {
    /// Every feature, in the order of the stages that add them.
    pub const ALL: [Feature; 6] = [
        Feature::Lights,
        Feature::ThinLens,
        Feature::AreaLights,
        Feature::Reflection,
        Feature::Refraction,
        Feature::Textures,
    ];

    /// The stage that adds it and what it is called in a message.
    #[must_use]
    pub fn arrives_in(self) -> (&'static str, &'static str) {
        match self {
            Feature::Lights => ("a2-shading", "shading"),
            Feature::ThinLens => ("a4-antialias", "depth of field"),
            Feature::AreaLights => ("a5-shadows-reflect", "soft shadows"),
            Feature::Reflection => ("a5-shadows-reflect", "reflection"),
            Feature::Refraction => ("a6-refract", "refraction"),
            Feature::Textures => ("a7-textures", "texturing"),
        }
    }

    /// How many things in the scene use it, and what they are.
    #[must_use]
    pub fn count(self, s: &SceneSummary) -> (usize, &'static str) {
        match self {
            Feature::Lights => (s.lights(), "lights"),
            Feature::ThinLens => (usize::from(s.thin_lens), "thin-lens camera"),
            Feature::AreaLights => (s.area_lights, "area lights' sizes (each is a point light at its centre)"),
            Feature::Reflection => (s.materials.mirror, "mirror materials"),
            Feature::Refraction => (s.materials.glass, "transparent materials"),
            Feature::Textures => (s.materials.textured, "textured materials"),
        }
    }
}

/// One line per feature in `ignored` that the scene uses, e.g.
/// `a1-casting: ignoring 3 lights (shading arrives in a2-shading)`.
#[must_use]
pub fn ignored_features(stage: &str, summary: &SceneSummary, ignored: &[Feature]) -> Vec<String> {
    ignored
        .iter()
        .filter_map(|&f| {
            let (n, what) = f.count(summary);
            let (adds, name) = f.arrives_in();
            (n > 0).then(|| format!("{stage}: ignoring {n} {what} ({name} arrives in {adds})"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scene_counted() {
        let scene = super::super::default_scene(&mut Vec::new()).unwrap();
        let s = SceneSummary::of(&scene);
        assert_eq!((s.spheres, s.triangles, s.meshes, s.lights()), (3, 2, 2, 2));
        assert_eq!(s.materials, MaterialKinds { opaque: 3, mirror: 2, glass: 1, textured: 0 });
        assert!(s.bounds.0.x <= -6.0 && s.bounds.1.x >= 6.0);
        let lines = ignored_features("a1-casting", &s, &Feature::ALL);
        assert_eq!(
            lines,
            [
                "a1-casting: ignoring 2 lights (shading arrives in a2-shading)",
                "a1-casting: ignoring 2 mirror materials (reflection arrives in a5-shadows-reflect)",
                "a1-casting: ignoring 1 transparent materials (refraction arrives in a6-refract)",
            ]
        );
        assert!(ignored_features("a7-textures", &s, &[]).is_empty());
    }

    /// What a sphere costs in the scene description: a transform is boxed, so a
    /// scene without transforms does not carry 164 bytes of nothing per object
    /// (80 bytes an object instead of 272; for 10⁷ spheres, 1.9 GB less).
    #[test]
    fn an_object_without_a_transform_is_small() {
        let size = std::mem::size_of::<crate::scene::Object>();
        assert!(size <= 112, "{size} bytes");
    }

    #[test]
    fn a_thin_lens_is_reported_by_the_stages_before_a4() {
        let mut scene = super::super::default_scene(&mut Vec::new()).unwrap();
        assert!(!SceneSummary::of(&scene).thin_lens);
        scene.settings.lens.aperture = 0.1;
        let lines = ignored_features("a3-accel", &SceneSummary::of(&scene), &[Feature::ThinLens]);
        assert_eq!(lines, ["a3-accel: ignoring 1 thin-lens camera (depth of field arrives in a4-antialias)"]);
    }
}
