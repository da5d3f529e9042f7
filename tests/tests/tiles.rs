//! Tiles (`--region`): a region renders exactly the full render's pixels there, for
//! every sampler (adaptive supersampling's shared corners included), every filter,
//! `--downsample`, the thin lens and a6's recursion, and tiles written with their
//! sidecars assemble into the full image byte for byte.

use common::image::{Channel, Image, encode_png};
use common::render::{Region, RenderOptions, RenderOutput};
use common::scene::{self, Scene};
use common::tile::{self, TileInfo};

use a4_antialias::adaptive::Adaptive;
use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use a4_antialias::{Options, Sampling};

/// Uneven tiles of a `w` × `h` image: columns split at 0, 5, 17, w and rows at 0, 9, h.
fn tiles(w: u32, h: u32) -> Vec<Region> {
    let xs = [0, 5, 17, w];
    let ys = [0, 9, h];
    let mut out = Vec::new();
    for y in ys.windows(2) {
        for x in xs.windows(2) {
            out.push(Region { x0: x[0], y0: y[0], x1: x[1], y1: y[1] });
        }
    }
    out
}

fn scene(w: u32, h: u32) -> Scene {
    let mut s = scene::default_scene(&mut Vec::new()).unwrap();
    (s.settings.width, s.settings.height) = (w, h);
    s
}

fn crop(image: &Image, r: Region) -> Image {
    let mut out = Image::new(r.width(), r.height());
    for y in r.y0..r.y1 {
        for x in r.x0..r.x1 {
            out.set(x - r.x0, y - r.y0, image.get(x, y));
        }
    }
    out
}

fn bits(image: &Image) -> Vec<u32> {
    image.pixels().iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect()
}

/// Renders every tile with `render`, checks each against the full render's pixels,
/// writes the tiles as PNG with their sidecars, assembles them and checks the bytes.
fn check(name: &str, render: &dyn Fn(&RenderOptions) -> RenderOutput) {
    let full = render(&RenderOptions::default());
    let (w, h) = full.frame;
    assert_eq!((full.image.width(), full.image.height()), (w, h));
    let dir = std::env::temp_dir().join(format!("rt-tiles-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for (i, r) in tiles(w, h).into_iter().enumerate() {
        let threads = Some(1 + i % 2);
        let out = render(&RenderOptions { region: Some(r), threads, ..Default::default() });
        assert_eq!((out.region, out.frame), (r, (w, h)), "{name}: tile {r}");
        assert_eq!(bits(&out.image), bits(&crop(&full.image, r)), "{name}: tile {r} differs from the full render");
        let path = dir.join(format!("tile{i}.png"));
        out.image.write_png(&path).unwrap();
        let info = TileInfo {
            region: [r.x0, r.y0, r.x1, r.y1],
            width: w,
            height: h,
            stage: "test".into(),
            scene: name.into(),
        };
        tile::write_sidecar(&path, &info).unwrap();
        files.push(path);
    }
    files.reverse(); // any order
    let (assembled, _) = tile::assemble(&files).unwrap();
    assert_eq!(encode_png(&assembled), encode_png(&full.image), "{name}: assembled PNG differs");
    let _ = std::fs::remove_dir_all(&dir);
}

fn a4(sampling: Sampling, downsample: u32) -> impl Fn(&RenderOptions) -> RenderOutput {
    move |opts: &RenderOptions| {
        let options = Options { sampling, downsample, ..Options::default() };
        a4_antialias::render(&scene(37, 23), &options, opts).unwrap().output
    }
}

fn uniform(kind: SamplerKind, spp: u32, filter: FilterKind) -> Sampling {
    Sampling::Uniform(Supersampler { kind, spp, filter: Filter::new(filter), lens: false })
}

#[test]
fn tiles_of_every_sampler_assemble_to_the_full_render() {
    for kind in [
        SamplerKind::Regular,
        SamplerKind::Random,
        SamplerKind::Jittered,
        SamplerKind::NRooks,
        SamplerKind::MultiJittered,
        SamplerKind::Hammersley,
        SamplerKind::Sobol,
    ] {
        check(&format!("{kind:?}"), &a4(uniform(kind, 4, FilterKind::Box), 1));
    }
    check("one centre ray", &a4(Sampling::default(), 1));
    check("tent filter (samples beyond the pixel)", &a4(uniform(SamplerKind::Jittered, 4, FilterKind::Tent), 1));
}

#[test]
fn adaptive_tiles_keep_their_shared_corners() {
    for max_level in [0, 2, 3] {
        check(&format!("adaptive L{max_level}"), &a4(Sampling::Adaptive(Adaptive { tolerance: 0.02, max_level }), 1));
    }
}

#[test]
fn downsampled_tiles_scale_their_region() {
    check("downsample 2", &a4(Sampling::default(), 2));
    check("downsample 3, adaptive", &a4(Sampling::Adaptive(Adaptive { tolerance: 0.02, max_level: 2 }), 3));
}

#[test]
fn a6_and_a1_tiles_too() {
    check("a6 adaptive", &|opts: &RenderOptions| {
        let s = scene(37, 23);
        let mut options = a5_shadows_reflect::Options::for_scene(&s);
        options.antialias.sampling = Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 });
        a6_refract::render(&s, &options, opts).unwrap().output
    });
    check("a1", &|opts: &RenderOptions| a1_casting::render(&scene(37, 23), opts).unwrap());
    check("a1 thin lens", &|opts: &RenderOptions| {
        let mut s = scene(37, 23);
        s.settings.lens.aperture = 0.2;
        let options = Options { sampling: uniform(SamplerKind::Jittered, 4, FilterKind::Box), ..Options::default() };
        a4_antialias::render(&s, &options, opts).unwrap().output
    });
}

/// A tile's density AOV is the full render's except in its first column and row
/// (when those are not the image's): there the full render also counts points on the
/// shared border that only the neighbour beyond the tile asked for.
#[test]
fn density_aov_of_adaptive_tiles_matches_the_full_render_inside() {
    let render = |region| {
        let opts = RenderOptions {
            region,
            aovs: common::aov::AovSet { density: true, id: true, ..Default::default() },
            ..Default::default()
        };
        let options =
            Options { sampling: Sampling::Adaptive(Adaptive { tolerance: 0.02, max_level: 2 }), ..Options::default() };
        a4_antialias::render(&scene(37, 23), &options, &opts).unwrap().output
    };
    let full = render(None);
    let density = full.aovs.density.as_ref().unwrap();
    for r in tiles(37, 23) {
        let t = render(Some(r));
        let d = t.aovs.density.as_ref().unwrap();
        let id = t.aovs.id.as_ref().unwrap();
        let mut border_differs = 0;
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                let border = (x == r.x0 && x > 0) || (y == r.y0 && y > 0);
                if border {
                    border_differs += usize::from(d.get(x - r.x0, y - r.y0) != density.get(x, y));
                    continue;
                }
                assert_eq!(d.get(x - r.x0, y - r.y0), density.get(x, y), "density at ({x}, {y}) in tile {r}");
                assert_eq!(id.get(x - r.x0, y - r.y0), full.aovs.id.as_ref().unwrap().get(x, y));
            }
        }
        eprintln!("tile {r}: density differs at {border_differs} first-column/row pixels");
    }
}

/// A pixel sampler's depth, normal, id and density come from each pixel's own samples,
/// so every tile's AOVs are exactly the full render's, border pixels included, also
/// with a filter wider than a pixel.
#[test]
fn pixel_sampler_aovs_of_tiles_are_the_full_renders() {
    let tent = Supersampler { kind: SamplerKind::Jittered, spp: 4, filter: Filter::new(FilterKind::Tent), lens: false };
    let aovs = common::aov::AovSet { depth: true, normal: true, id: true, density: true, ..Default::default() };
    let render = |region| {
        let options = Options { sampling: Sampling::Uniform(tent), ..Options::default() };
        a4_antialias::render(&scene(37, 23), &options, &RenderOptions { region, aovs, ..Default::default() })
            .unwrap()
            .output
    };
    // The bits of `channel`'s pixels in `r`.
    let bits = |channel: &Option<Channel>, r: Region| -> Vec<u32> {
        let c = channel.as_ref().unwrap();
        (r.y0..r.y1).flat_map(|y| (r.x0..r.x1).map(move |x| c.get(x, y).to_bits())).collect()
    };
    let full = render(None);
    for r in tiles(37, 23) {
        let (t, own) = (render(Some(r)).aovs, Region { x0: 0, y0: 0, x1: r.width(), y1: r.height() });
        assert_eq!(bits(&t.depth, own), bits(&full.aovs.depth, r), "depth of tile {r}");
        assert_eq!(bits(&t.id, own), bits(&full.aovs.id, r), "id of tile {r}");
        assert_eq!(bits(&t.density, own), bits(&full.aovs.density, r), "density of tile {r}");
        assert_eq!(t.normal.unwrap(), crop(full.aovs.normal.as_ref().unwrap(), r), "normal of tile {r}");
    }
    assert!(full.aovs.id.as_ref().unwrap().pixels().contains(&-1.0), "the view holds misses");
}

#[test]
fn regions_outside_the_image_are_errors() {
    let opts = RenderOptions { region: Some(Region { x0: 0, y0: 0, x1: 38, y1: 5 }), ..Default::default() };
    let err = a1_casting::render(&scene(37, 23), &opts).err().unwrap();
    assert!(err.contains("0,0,38,5") && err.contains("37×23"), "{err}");
    let err =
        a4_antialias::render(&scene(37, 23), &Options { downsample: 2, ..Options::default() }, &opts).err().unwrap();
    assert!(err.contains("37×23"), "the message speaks of the output image: {err}");
    assert!(Region::parse("1,2,3").is_err() && Region::parse("4,0,4,8").is_err() && Region::parse("a,0,1,1").is_err());
    assert_eq!(Region::parse("0, 8,16,24").unwrap(), Region { x0: 0, y0: 8, x1: 16, y1: 24 });
}
