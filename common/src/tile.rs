//! Tiles of a render for a batch cluster: a render of a `--region` writes, beside
//! its image, a small sidecar `<stem>.tile.json` saying where the tile goes, and
//! [`assemble`] (`aN-… assemble -o full.png TILE…`) stitches tiles back into the
//! whole image after checking that they come from one render and cover it exactly
//! once.
//!
//! A region renders exactly the pixels the full render computes there (see
//! [`crate::render`]), so the assembled image is the full render, byte for byte
//! (PNG tiles hold 8-bit values that decode and re-encode unchanged; EXR tiles
//! hold the linear floats themselves).
//!
//! The sidecar, e.g. for `--region 64,0,128,32` of a 128 × 96 render:
//!
//! ```json
//! { "region": [64, 0, 128, 32], "width": 128, "height": 96,
//!   "stage": "a4-antialias", "scene": "scenes/a4-course.toml" }
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::image::{Image, read_image, write_atomic};
use crate::render::Region;

/// Where a tile lies in the whole image, and what it is a tile of.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TileInfo {
    /// The tile's pixels in the whole image: `[x0, y0, x1, y1]`, half-open.
    pub region: [u32; 4],
    /// Width of the whole image.
    pub width: u32,
    /// Height of the whole image.
    pub height: u32,
    /// The stage that rendered it.
    pub stage: String,
    /// The scene it is a render of (as given on the command line).
    pub scene: String,
}

impl TileInfo {
    /// The region as a [`Region`].
    #[must_use]
    pub fn region(&self) -> Region {
        let [x0, y0, x1, y1] = self.region;
        Region { x0, y0, x1, y1 }
    }
}

/// The sidecar of tile image `image`: `dir/tile.png` → `dir/tile.tile.json`.
#[must_use]
pub fn sidecar_path(image: &Path) -> PathBuf {
    let stem = image.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "render".into());
    image.with_file_name(format!("{stem}.tile.json"))
}

/// Writes the sidecar of tile image `image` (atomically).
///
/// # Errors
/// If the file cannot be written (the message names it).
pub fn write_sidecar(image: &Path, info: &TileInfo) -> Result<PathBuf, String> {
    let path = sidecar_path(image);
    let text = serde_json::to_string_pretty(info).map_err(|e| e.to_string())? + "\n";
    write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
    Ok(path)
}

/// Reads the sidecar of tile image `image`.
///
/// # Errors
/// If it is missing or malformed (the message names it and says what is wrong).
pub fn read_sidecar(image: &Path) -> Result<TileInfo, String> {
    let path = sidecar_path(image);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "{}: cannot read the tile's placement ({e}); was {} rendered with --region?",
            path.display(),
            image.display()
        )
    })?;
    serde_json::from_str(&text).map_err(|e| format!("{}: not a tile description: {e}", path.display()))
}

/// Stitches the tile images `tiles` (each with its sidecar) into the whole image.
///
/// # Errors
/// If there are no tiles; a tile or sidecar cannot be read; the tiles disagree on
/// the image size, stage or scene; a tile's image is not its region's size or its
/// region lies outside the image; two tiles overlap; or some pixel is covered by no
/// tile. Each message names the files concerned.
pub fn assemble(tiles: &[PathBuf]) -> Result<(Image, TileInfo), String> {
    let Some(first) = tiles.first() else {
        return Err("no tiles to assemble".into());
    };
    let info0 = read_sidecar(first)?;
    let (w, h) = (info0.width, info0.height);
    let mut image = Image::new(w, h);
    // Which tile covers each pixel (u32::MAX: none yet).
    let mut owner = vec![u32::MAX; w as usize * h as usize];
    for (i, path) in tiles.iter().enumerate() {
        let info = if i == 0 { info0.clone() } else { read_sidecar(path)? };
        if (info.width, info.height) != (w, h) {
            return Err(format!(
                "{} is a tile of a {}×{} image, but {} is a tile of a {w}×{h} image",
                path.display(),
                info.width,
                info.height,
                first.display()
            ));
        }
        for (what, a, b) in [("stage", &info.stage, &info0.stage), ("scene", &info.scene, &info0.scene)] {
            if a != b {
                return Err(format!(
                    "{} was rendered with {what} {a}, but {} with {what} {b}",
                    path.display(),
                    first.display()
                ));
            }
        }
        let region = info.region();
        region.check(w, h).map_err(|m| format!("{}: {m}", sidecar_path(path).display()))?;
        let tile = read_image(path).map_err(|e| e.to_string())?;
        if (tile.width(), tile.height()) != (region.width(), region.height()) {
            return Err(format!(
                "{} is {}×{}, but its region {region} is {}×{}",
                path.display(),
                tile.width(),
                tile.height(),
                region.width(),
                region.height()
            ));
        }
        for y in region.y0..region.y1 {
            for x in region.x0..region.x1 {
                let o = &mut owner[y as usize * w as usize + x as usize];
                if *o != u32::MAX {
                    return Err(format!(
                        "{} and {} overlap: both cover pixel ({x}, {y})",
                        tiles[*o as usize].display(),
                        path.display()
                    ));
                }
                *o = i as u32;
                image.set(x, y, tile.get(x - region.x0, y - region.y0));
            }
        }
    }
    let uncovered = owner.iter().filter(|&&o| o == u32::MAX).count();
    if let Some(first_gap) = owner.iter().position(|&o| o == u32::MAX) {
        let (x, y) = (first_gap % w as usize, first_gap / w as usize);
        return Err(format!(
            "the tiles do not cover the {w}×{h} image: {uncovered} pixels are in no tile, the first at ({x}, {y})"
        ));
    }
    Ok((image, info0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidecars_sit_beside_the_tile() {
        assert_eq!(sidecar_path(Path::new("out/t3.png")), PathBuf::from("out/t3.tile.json"));
    }

    fn write_tile(dir: &Path, name: &str, region: [u32; 4], value: f32) -> PathBuf {
        let path = dir.join(name);
        let [x0, y0, x1, y1] = region;
        Image::filled(x1 - x0, y1 - y0, crate::color::Rgb::splat(value)).write_exr(&path).unwrap();
        let info = TileInfo { region, width: 4, height: 2, stage: "s".into(), scene: "x.toml".into() };
        write_sidecar(&path, &info).unwrap();
        path
    }

    #[test]
    fn tiles_must_cover_the_image_exactly_once() {
        let dir = std::env::temp_dir().join(format!("common-tiles-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = write_tile(&dir, "a.exr", [0, 0, 2, 2], 0.25);
        let b = write_tile(&dir, "b.exr", [2, 0, 4, 2], 0.5);
        let (image, info) = assemble(&[a.clone(), b.clone()]).unwrap();
        assert_eq!((info.width, info.height), (4, 2));
        assert_eq!((image.get(1, 1).x, image.get(2, 0).x), (0.25, 0.5));

        let gap = assemble(std::slice::from_ref(&a)).unwrap_err();
        assert!(gap.contains("4 pixels are in no tile, the first at (2, 0)"), "{gap}");
        let c = write_tile(&dir, "c.exr", [1, 1, 3, 2], 0.5);
        let overlap = assemble(&[a.clone(), b.clone(), c]).unwrap_err();
        assert!(overlap.contains("overlap") && overlap.contains("(1, 1)"), "{overlap}");
        let plain = dir.join("plain.exr");
        Image::new(2, 2).write_exr(&plain).unwrap();
        assert!(assemble(&[a, plain]).unwrap_err().contains("--region"));
        assert!(assemble(&[]).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
