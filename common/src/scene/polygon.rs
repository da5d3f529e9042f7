//! Triangulating planar polygons, convex or not (NFF's `p` and `pp`).
//!
//! See [`triangulate`] for the method. The result indexes the input points, so a
//! caller can keep per-vertex data (normals) beside the positions.

use crate::math::{DVec3, Vec3};

/// Splits the planar polygon `points` (n ≥ 3 vertices, counter-clockwise as seen
/// from its front, not self-intersecting) into n − 2 triangles of indices into
/// `points`. Every triangle keeps the polygon's winding: its (b − a) × (c − a)
/// points to the polygon's front (or is zero, see below).
///
/// The method, ear clipping:
///
/// 1. **Plane.** The polygon's normal is its Newell normal, Σ (pᵢ − p₀) × (pᵢ₊₁ − p₀)
///    (twice the vector area; computed in `f64`). It does not depend on any one corner,
///    so collinear or repeated vertices do not disturb it.
/// 2. **Projection.** The axis where the normal is largest is dropped, and the other two
///    are ordered so that the polygon stays counter-clockwise in 2D (its signed area is
///    positive). Projection along an axis keeps straight lines straight and insideness
///    intact, so a triangulation in 2D is one in 3D.
/// 3. **Convex polygons** (every corner turns left or goes straight on) are cut as the
///    fan (0, i, i + 1) from vertex 0: triangles and convex quads give the obvious result.
/// 4. **Ears.** Otherwise walk around the polygon. A corner (a, b, c) of consecutive
///    vertices is an *ear* when it turns left and no reflex (right-turning) vertex of the
///    rest of the polygon lies inside or on the triangle abc; then abc lies inside the
///    polygon, so cut it off and remove b (every simple polygon with more than three
///    vertices has at least two ears). A corner that is exactly straight (collinear
///    vertices, or a repeated point) is cut at once: its triangle has zero area and
///    removing b does not change the shape. The caller drops zero-area triangles.
///    Orientation tests use `f64` on the `f32` coordinates, which makes them
///    (practically) exact.
///
/// Degenerate input never loops or panics: a polygon with no area (all points on a
/// line, or all equal) is returned as the fan from vertex 0, and if a whole walk around
/// the remaining polygon finds no ear (only possible when it is not simple, e.g. it
/// crosses itself), the remainder is cut as a fan too.
///
/// # Errors
/// Fewer than 3 points, or more than `u32::MAX`.
pub fn triangulate(points: &[Vec3]) -> Result<Vec<[u32; 3]>, String> {
    let n = points.len();
    if n < 3 {
        return Err(format!("a polygon needs at least 3 vertices, not {n}"));
    }
    if u32::try_from(n).is_err() {
        return Err(format!("a polygon of {n} vertices is too large"));
    }
    let fan = || (1..n - 1).map(|i| [0, i as u32, i as u32 + 1]).collect();
    if n == 3 {
        return Ok(fan());
    }
    let p0 = points[0].as_dvec3();
    let normal: DVec3 = points
        .iter()
        .zip(points.iter().cycle().skip(1))
        .map(|(a, b)| (a.as_dvec3() - p0).cross(b.as_dvec3() - p0))
        .sum();
    let a = normal.abs();
    let k = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    if normal[k] == 0.0 || !normal.is_finite() {
        return Ok(fan()); // no area (or not finite): nothing to get right
    }
    // (u, v) = the two other axes in cyclic order, swapped if the normal points down that axis.
    let (u, v) = if normal[k] > 0.0 { ((k + 1) % 3, (k + 2) % 3) } else { ((k + 2) % 3, (k + 1) % 3) };
    let p: Vec<[f64; 2]> = points.iter().map(|q| [f64::from(q[u]), f64::from(q[v])]).collect();
    if is_convex(&p) { Ok(fan()) } else { Ok(ear_clip(&p)) }
}

/// Twice the signed area of the 2D triangle abc: > 0 when a → b → c turns left.
fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether every corner turns left or goes straight on (not back, not a repeated point).
fn is_convex(p: &[[f64; 2]]) -> bool {
    let n = p.len();
    (0..n).all(|i| {
        let (a, b, c) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
        let o = orient(a, b, c);
        o > 0.0 || (o == 0.0 && (b[0] - a[0]) * (c[0] - b[0]) + (b[1] - a[1]) * (c[1] - b[1]) > 0.0)
    })
}

/// Ear clipping of a counter-clockwise 2D polygon (see [`triangulate`]).
fn ear_clip(p: &[[f64; 2]]) -> Vec<[u32; 3]> {
    let n = p.len();
    // The remaining polygon, as a doubly linked ring of vertex indices.
    let mut prev: Vec<usize> = (0..n).map(|i| (i + n - 1) % n).collect();
    let mut next: Vec<usize> = (0..n).map(|i| (i + 1) % n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let tri = |a: usize, b: usize, c: usize| [a as u32, b as u32, c as u32];
    let (mut remaining, mut b, mut misses) = (n, 1, 0);
    while remaining > 3 {
        let (a, c) = (prev[b], next[b]);
        if is_ear(p, &prev, &next, a, b, c) {
            out.push(tri(a, b, c));
            next[a] = c;
            prev[c] = a;
            remaining -= 1;
            misses = 0;
        } else {
            misses += 1;
            if misses >= remaining {
                // A whole walk without an ear: the polygon is not simple. Fan the rest.
                let mut j = next[b];
                while next[j] != b {
                    out.push(tri(b, j, next[j]));
                    j = next[j];
                }
                return out;
            }
        }
        b = c;
    }
    out.push(tri(prev[b], b, next[b]));
    out
}

/// Whether corner (a, b, c) of the remaining polygon can be cut off.
fn is_ear(p: &[[f64; 2]], prev: &[usize], next: &[usize], a: usize, b: usize, c: usize) -> bool {
    let (pa, pb, pc) = (p[a], p[b], p[c]);
    let o = orient(pa, pb, pc);
    if o <= 0.0 {
        return o == 0.0; // straight (zero area): always safe to cut; reflex: never
    }
    let (lo_x, hi_x) = (pa[0].min(pb[0]).min(pc[0]), pa[0].max(pb[0]).max(pc[0]));
    let (lo_y, hi_y) = (pa[1].min(pb[1]).min(pc[1]), pa[1].max(pb[1]).max(pc[1]));
    let mut q = next[c];
    while q != a {
        let pq = p[q];
        let blocks = pq[0] >= lo_x
            && pq[0] <= hi_x
            && pq[1] >= lo_y
            && pq[1] <= hi_y
            && pq != pa
            && pq != pb
            && pq != pc
            && orient(pa, pb, pq) >= 0.0
            && orient(pb, pc, pq) >= 0.0
            && orient(pc, pa, pq) >= 0.0
            && orient(p[prev[q]], pq, p[next[q]]) <= 0.0; // only a reflex vertex can poke in
        if blocks {
            return false;
        }
        q = next[q];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed area (shoelace) of a polygon in the xy plane.
    fn shoelace(pts: &[Vec3]) -> f64 {
        let n = pts.len();
        (0..n)
            .map(|i| {
                let (a, b) = (pts[i].as_dvec3(), pts[(i + 1) % n].as_dvec3());
                a.x * b.y - b.x * a.y
            })
            .sum::<f64>()
            / 2.0
    }

    /// Checks a triangulation of `pts` (in the xy plane, counter-clockwise): n − 2
    /// triangles, each counter-clockwise (or flat), areas summing to the shoelace area.
    fn check(pts: &[Vec3]) -> Vec<[u32; 3]> {
        let tris = triangulate(pts).unwrap();
        assert_eq!(tris.len(), pts.len() - 2);
        let mut total = 0.0;
        for t in &tris {
            let [a, b, c] = t.map(|i| pts[i as usize].as_dvec3());
            let area = (b - a).cross(c - a).z / 2.0;
            assert!(area >= 0.0, "triangle {t:?} is clockwise (area {area})");
            total += area;
        }
        let expect = shoelace(pts);
        assert!((total - expect).abs() <= 1e-9 * expect.abs(), "areas sum to {total}, polygon is {expect}");
        tris
    }

    fn xy(coords: &[(f32, f32)]) -> Vec<Vec3> {
        coords.iter().map(|&(x, y)| Vec3::new(x, y, 0.0)).collect()
    }

    #[test]
    fn triangles_and_convex_quads_are_the_fan() {
        let quad = xy(&[(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]);
        assert_eq!(check(&quad), vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(triangulate(&quad[..3]).unwrap(), vec![[0, 1, 2]]);
        // Seen from below (clockwise in xy), in the yz plane: still the fan, winding kept.
        let yz: Vec<Vec3> = quad.iter().map(|p| Vec3::new(5.0, p.y, -p.x)).collect();
        assert_eq!(triangulate(&yz).unwrap(), vec![[0, 1, 2], [0, 2, 3]]);
        assert!(triangulate(&quad[..2]).is_err());
    }

    #[test]
    fn concave_polygons() {
        // An L: the reflex corner is vertex 3; a fan from 0 would cover the notch.
        let l = xy(&[(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)]);
        check(&l);
        // A comb: teeth pointing up, the notches between them reflex.
        let mut comb = vec![(0.0, 0.0), (7.0, 0.0)];
        for i in (0..4).rev() {
            let x = 2.0 * i as f32;
            comb.extend([(x + 1.0, 3.0), (x, 3.0)]);
            if i > 0 {
                comb.extend([(x, 1.0), (x - 1.0, 1.0)]);
            }
        }
        check(&xy(&comb));
        // A star with 7 points, and collinear points on its edges.
        let star: Vec<(f32, f32)> = (0..14)
            .map(|i| {
                let (r, t) = (if i % 2 == 0 { 3.0 } else { 1.0 }, i as f32 * std::f32::consts::TAU / 14.0);
                (r * t.cos(), r * t.sin())
            })
            .collect();
        check(&xy(&star));
        let mut with_collinear = vec![(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0)];
        with_collinear.extend([(1.0, 2.0), (0.0, 2.0), (0.0, 1.0)]);
        check(&xy(&with_collinear));
    }

    #[test]
    fn degenerate_polygons_do_not_panic() {
        let line = xy(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (1.5, 0.0)]);
        assert_eq!(triangulate(&line).unwrap().len(), 3);
        let same = vec![Vec3::ONE; 6];
        assert_eq!(triangulate(&same).unwrap().len(), 4);
        // Repeated points (consecutive and not) in a concave polygon.
        let dup = xy(&[(0.0, 0.0), (0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)]);
        check(&dup);
        // A self-intersecting bow tie and a figure of NaNs: some answer, no panic, no hang.
        let bow = xy(&[(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0), (1.0, 3.0)]);
        assert_eq!(triangulate(&bow).unwrap().len(), 3);
        let nan = vec![Vec3::NAN, Vec3::ONE, Vec3::ZERO, Vec3::X];
        assert_eq!(triangulate(&nan).unwrap().len(), 2);
    }
}
