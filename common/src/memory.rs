//! Memory budgets: what a render will need, checked before anything is allocated.
//!
//! A render's big allocations are known from its size before the first ray: the
//! image, the AOVs asked for (with the per-pixel counters behind density, cost and
//! tree), the 8-bit copy PNG encoding makes, a stage's own buffers (a2's `--downsample` renders k² times the pixels, a4's
//! adaptive grid holds every point of its finest level) and the BVH over the scene's
//! primitives. [`check`] adds them up and refuses a render that needs more than the
//! limit, naming the largest part and the size, so that an impossible request (an NFF
//! `resolution 99999999 99999999`, `--size 100000x100000`) ends with a clear error and
//! exit 1 instead of the allocator aborting the process.
//!
//! The limit is `--max-memory` if given, else the machine's memory (`MemTotal` of
//! `/proc/meminfo`); where neither is known nothing is checked.

use std::fmt;

/// One part of what a render needs, in bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Need {
    /// What it is for, as the error names it ("the image", "the adaptive grid").
    pub what: String,
    /// Bytes (saturating: a need too big to count is `u64::MAX`).
    pub bytes: u64,
}

impl Need {
    /// `count` items of `bytes_each` bytes (saturating).
    #[must_use]
    pub fn of(what: impl Into<String>, count: u64, bytes_each: u64) -> Self {
        Self { what: what.into(), bytes: count.saturating_mul(bytes_each) }
    }
}

/// The memory a render may use, and where that figure comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: u64,
    /// True for `--max-memory`, false for the machine's memory.
    pub from_option: bool,
}

impl MemoryLimit {
    /// `--max-memory` if given, else the machine's memory, else no limit (`None`).
    #[must_use]
    pub fn new(max_memory: Option<u64>) -> Option<Self> {
        match max_memory {
            Some(bytes) => Some(Self { bytes, from_option: true }),
            None => machine_memory().map(|bytes| Self { bytes, from_option: false }),
        }
    }
}

impl fmt::Display for MemoryLimit {
    /// "this machine has 24 GB" or "--max-memory is 8 GB".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.from_option {
            write!(f, "--max-memory is {}", Bytes(self.bytes))
        } else {
            write!(f, "this machine has {}", Bytes(self.bytes))
        }
    }
}

/// The machine's memory: `MemTotal` of `/proc/meminfo` (Linux), else `None`.
#[must_use]
pub fn machine_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_meminfo(&text)
}

/// `MemTotal:  24576000 kB` → bytes.
fn parse_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let mut words = line.split_whitespace().skip(1);
    let value: u64 = words.next()?.parse().ok()?;
    let unit = match words.next() {
        Some("kB") => 1024,
        None => 1,
        Some(_) => return None,
    };
    value.checked_mul(unit)
}

/// Checks that `needs` fit in `limit` (all of them: they are alive together).
///
/// # Errors
/// "512000×512000 needs 3.1 TB for the image (4.2 TB in all); this machine has 24 GB",
/// with `size` the render's size as the user asked for it.
pub fn check(size: &str, needs: &[Need], limit: Option<MemoryLimit>) -> Result<(), String> {
    let Some(limit) = limit else { return Ok(()) };
    let total = needs.iter().fold(0u64, |sum, n| sum.saturating_add(n.bytes));
    if total <= limit.bytes {
        return Ok(());
    }
    // The largest part (the first of equals: the image before its counters).
    let largest = needs.iter().rev().max_by_key(|n| n.bytes);
    let (what, biggest) = largest.map_or(("the render", total), |n| (n.what.as_str(), n.bytes));
    let all = if needs.len() > 1 { format!(" ({} in all)", Bytes(total)) } else { String::new() };
    Err(format!(
        "{size} needs {} for {what}{all}; {limit}: render smaller (--size), or allow more with --max-memory",
        Bytes(biggest)
    ))
}

/// What every render of a `width` × `height` region holds at once: the linear image,
/// the AOVs asked for (the three per-pixel counts behind density, cost and tree come
/// together) and the 8-bit image PNG encoding makes.
#[must_use]
pub fn render_needs(width: u32, height: u32, aovs: &crate::aov::AovSet) -> Vec<Need> {
    let pixels = u64::from(width) * u64::from(height);
    let mut needs = vec![Need::of("the image", pixels, 12), Need::of("the 8-bit copy for PNG", pixels, 4)];
    if aovs.wants_counts() {
        needs.push(Need::of("the per-pixel ray counts", pixels, 12));
    }
    let aov_bytes = 4 * u64::from(aovs.depth) + 12 * u64::from(aovs.normal) + 4 * u64::from(aovs.id);
    if aov_bytes > 0 {
        needs.push(Need::of("the AOVs", pixels, aov_bytes));
    }
    needs
}

/// Parses `--max-memory`: a number of bytes with an optional unit, decimal (`KB`,
/// `MB`, `GB`, `TB`, also `K`, `M`, `G`, `T`) or binary (`KiB` … `TiB`): `8G`, `512MB`,
/// `1.5GiB`.
///
/// # Errors
/// A message naming the value and the accepted form.
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(t.len());
    let (number, unit) = (&t[..split], t[split..].trim());
    let value: f64 = number.parse().map_err(|_| format!("`{s}` is not a size (e.g. 8G, 512MB, 1.5GiB)"))?;
    let scale: f64 = match unit.to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "m" | "mb" => 1e6,
        "g" | "gb" => 1e9,
        "t" | "tb" => 1e12,
        "kib" => 1024.0,
        "mib" => 1024f64.powi(2),
        "gib" => 1024f64.powi(3),
        "tib" => 1024f64.powi(4),
        _ => return Err(format!("`{unit}` in `{s}` is not a unit of size (B, KB, MB, GB, TB, KiB … TiB)")),
    };
    let bytes = value * scale;
    if !(1.0..1.8e19).contains(&bytes) {
        return Err(format!("`{s}` is not a size between 1 byte and 18 EB"));
    }
    Ok(bytes as u64)
}

/// A byte count for people: `3.1 TB`, `24 GB`, `512 B` (decimal units, two or three
/// significant figures).
#[derive(Clone, Copy, Debug)]
pub struct Bytes(pub u64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const UNITS: [&str; 7] = ["B", "KB", "MB", "GB", "TB", "PB", "EB"];
        let mut value = self.0 as f64;
        let mut unit = 0;
        while value >= 1000.0 && unit + 1 < UNITS.len() {
            value /= 1000.0;
            unit += 1;
        }
        if unit == 0 || value >= 10.0 {
            write!(f, "{value:.0} {}", UNITS[unit])
        } else {
            write!(f, "{value:.1} {}", UNITS[unit])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aov::AovSet;

    #[test]
    fn bytes_read_as_people_write_them() {
        assert_eq!(Bytes(512).to_string(), "512 B");
        assert_eq!(Bytes(3_145_728_000_000).to_string(), "3.1 TB");
        assert_eq!(Bytes(24_000_000_000).to_string(), "24 GB");
        assert_eq!(Bytes(u64::MAX).to_string(), "18 EB");
        assert_eq!(parse_bytes("8G").unwrap(), 8_000_000_000);
        assert_eq!(parse_bytes("512MB").unwrap(), 512_000_000);
        assert_eq!(parse_bytes("1.5GiB").unwrap(), 1_610_612_736);
        assert_eq!(parse_bytes("100").unwrap(), 100);
        assert!(parse_bytes("8 parsecs").unwrap_err().contains("not a unit"));
        assert!(parse_bytes("lots").unwrap_err().contains("not a size"));
        assert!(parse_bytes("0").is_err() && parse_bytes("-5G").is_err());
    }

    #[test]
    fn meminfo_gives_the_machine_total() {
        let text = "MemTotal:       24576000 kB\nMemFree:         1000 kB\n";
        assert_eq!(parse_meminfo(text), Some(24_576_000 * 1024));
        assert_eq!(parse_meminfo("MemFree: 5 kB\n"), None);
    }

    #[test]
    fn a_render_too_big_is_refused_with_its_size_and_the_limit() {
        let limit = Some(MemoryLimit { bytes: 24_000_000_000, from_option: false });
        let needs = render_needs(512_000, 512_000, &AovSet::default());
        let e = check("512000×512000", &needs, limit).unwrap_err();
        assert_eq!(
            e,
            "512000×512000 needs 3.1 TB for the image (4.2 TB in all); this machine has 24 GB: \
             render smaller (--size), or allow more with --max-memory"
        );
        assert!(check("1024×1024", &render_needs(1024, 1024, &AovSet::default()), limit).is_ok());
        // 1024² needs 17 MB (12 + 4 bytes a pixel), 38 MB with depth, normal and id (20
        // more), 50 MB with the counts as well (12 more).
        let small = Some(MemoryLimit { bytes: 30_000_000, from_option: true });
        assert!(check("1024×1024", &render_needs(1024, 1024, &AovSet::default()), small).is_ok());
        let aovs = AovSet { depth: true, normal: true, id: true, ..AovSet::default() };
        let e = check("1024×1024", &render_needs(1024, 1024, &aovs), small).unwrap_err();
        assert!(e.contains("needs 21 MB for the AOVs (38 MB in all); --max-memory is 30 MB"), "{e}");
        let counted = AovSet { cost: true, ..aovs };
        let e = check("1024×1024", &render_needs(1024, 1024, &counted), small).unwrap_err();
        assert!(e.contains("needs 21 MB for the AOVs (50 MB in all)"), "{e}");
        assert!(check("any", &[Need::of("x", u64::MAX, 2)], None).is_ok(), "no limit known: no check");
        let e = check("huge", &[Need::of("x", u64::MAX, 2), Need::of("y", 5, 5)], limit).unwrap_err();
        assert!(e.contains("18 EB for x"), "{e}");
    }
}
