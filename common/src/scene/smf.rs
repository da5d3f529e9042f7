//! Michael Garland's SMF ("Simple Model Format"), the course's mesh format.
//!
//! An SMF file is a list of lines, each read on its own:
//!
//! ```text
//! # a comment; blank lines are ignored too
//! v 0.5 -0.5 2.6e-05      a vertex; vertices are numbered 1, 2, 3, … in file order
//! f 1 2 3                 a face: 1-based vertex numbers, counter-clockwise from the front
//! f 1 3 4 5               more than three: a convex polygon, split into a fan of triangles
//! bind n vertex           SMF 2.0: the `n x y z` lines that follow are per-vertex normals
//! n 0 0 1
//! ```
//!
//! What this reader does with the rest of SMF 2.0:
//!
//! | line | effect |
//! |---|---|
//! | `bind n vertex` + one `n x y z` per vertex | [`Mesh::normals`] (made unit length) |
//! | `bind n face`, `bind c …` + `c r g b`, `bind r …` + `r u v` | ignored, one warning each |
//! | `t …`, `tex file` | ignored, one warning |
//! | `begin`, `end` | ignored (they scope transforms, which this reader rejects) |
//! | `trans`, `rot`, `scale` | an error: ignoring a transform would give wrong geometry |
//! | anything else | an error naming the line and the command |
//!
//! Every error names the line: a missing, non-numeric or non-finite (`nan`, `inf`)
//! coordinate, a face with fewer than three vertices, an index 0 (SMF counts from 1) or
//! past the last vertex, and a normal count that differs from the vertex count.
//! Faces of zero area are dropped and counted ([`Mesh::drop_degenerate`]).
//! CRLF line ends, a missing final newline and trailing spaces are all fine.

use std::path::Path;

use super::{Mesh, SceneError};
use crate::math::Vec3;

/// Reads the SMF file at `path`; see the [module documentation](self) for the format.
/// Things it ignores are reported in `warnings`.
pub fn load(path: &Path, warnings: &mut Vec<String>) -> Result<Mesh, SceneError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| SceneError::in_file(path, format!("cannot read mesh: {e}")))?;
    parse(&text, path, warnings)
}

/// Parses SMF `text`; `path` is only used in messages and as [`Mesh::source`].
pub fn parse(text: &str, path: &Path, warnings: &mut Vec<String>) -> Result<Mesh, SceneError> {
    let err = |line: usize, msg: String| SceneError::at_line(path, line, msg);
    let mut mesh = Mesh { source: path.display().to_string(), ..Mesh::default() };
    // Faces that refer to a vertex not read yet (legal if a `v` line follows): (line, index).
    let mut forward: Vec<(usize, u32)> = Vec::new();
    // The line of `bind n vertex`, once seen.
    let mut normals_bound: Option<usize> = None;
    // First line of each ignored feature, with a description, for one warning each.
    let mut ignored: Vec<(usize, &str)> = Vec::new();
    let mut ignore = |line: usize, what: &'static str| {
        if !ignored.iter().any(|&(_, w)| w == what) {
            ignored.push((line, what));
        }
    };

    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let line = line.find('#').map_or(line, |c| &line[..c]);
        let mut words = line.split_ascii_whitespace();
        let Some(command) = words.next() else { continue };
        match command {
            "v" => mesh.positions.push(parse_xyz(&mut words, "v").map_err(|m| err(n, m))?),
            "f" => {
                let mut face = [0u32; 3];
                let mut count = 0;
                for word in words {
                    let index = match word.parse::<u32>() {
                        Ok(0) => return Err(err(n, "vertex index 0: SMF vertices are numbered from 1".into())),
                        Ok(k) => k,
                        Err(_) => {
                            return Err(err(n, format!("bad vertex index `{word}` (expected a whole number ≥ 1)")));
                        }
                    };
                    if index as usize > mesh.positions.len() {
                        forward.push((n, index));
                    }
                    // Fan triangulation: (1 2 3), (1 3 4), (1 4 5), …
                    match count {
                        0..=2 => face[count] = index - 1,
                        _ => face = [face[0], face[2], index - 1],
                    }
                    count += 1;
                    if count >= 3 {
                        mesh.triangles.push(face);
                    }
                }
                if count < 3 {
                    return Err(err(n, format!("a face needs at least 3 vertices, this one has {count}")));
                }
            }
            "bind" => match (words.next(), words.next()) {
                (Some("n"), Some("vertex")) => normals_bound = Some(n),
                (Some("n"), Some("face")) => ignore(n, "per-face normals (bind n face)"),
                (Some("c"), _) => ignore(n, "colours (bind c)"),
                (Some("r"), _) => ignore(n, "texture coordinates (bind r)"),
                _ => return Err(err(n, format!("bad bind `{}`: expected `bind n|c|r vertex|face`", line.trim()))),
            },
            "n" => match normals_bound {
                Some(_) => mesh.normals.push(parse_xyz(&mut words, "n").map_err(|m| err(n, m))?),
                None => ignore(n, "normals without `bind n vertex`"),
            },
            "c" | "r" => {} // reported with their `bind`
            "t" | "tex" => ignore(n, "textures (t, tex)"),
            "begin" | "end" => {}
            "trans" | "rot" | "scale" => {
                return Err(err(
                    n,
                    format!("SMF transform `{command}` is not supported: transform the object in the scene"),
                ));
            }
            _ => return Err(err(n, format!("unknown SMF command `{command}`"))),
        }
    }

    let vertex_count = mesh.positions.len();
    if let Some(&(line, index)) = forward.iter().find(|&&(_, k)| k as usize > vertex_count) {
        return Err(err(line, format!("vertex index {index} is past the last vertex (the file has {vertex_count})")));
    }
    if let Some(line) = normals_bound {
        if mesh.normals.len() != vertex_count {
            let got = mesh.normals.len();
            return Err(err(
                line,
                format!("`bind n vertex` needs one normal per vertex: {got} normals for {vertex_count} vertices"),
            ));
        }
        // SMF normals need not be unit length; a zero one cannot be made so.
        match mesh.normals.iter().map(|v| v.try_normalize()).collect::<Option<Vec<_>>>() {
            Some(unit) => mesh.normals = unit,
            None => {
                warnings.push(err(line, "ignoring the normals: one of them has zero length".into()).to_string());
                mesh.normals.clear();
            }
        }
    }
    for (line, what) in ignored {
        warnings.push(err(line, format!("ignoring {what}")).to_string());
    }
    mesh.drop_degenerate();
    Ok(mesh)
}

/// Reads the three finite numbers of a `v` or `n` line; the error says what is wrong.
fn parse_xyz<'a>(words: &mut impl Iterator<Item = &'a str>, command: &str) -> Result<Vec3, String> {
    let mut xyz = [0.0f32; 3];
    for (k, slot) in xyz.iter_mut().enumerate() {
        let word = words.next().ok_or_else(|| format!("`{command}` needs 3 numbers, found {k}"))?;
        *slot = word.parse().map_err(|_| format!("`{word}` is not a number"))?;
        if !slot.is_finite() {
            return Err(format!("`{word}` is not a finite number"));
        }
    }
    match words.count() {
        0 => Ok(Vec3::from(xyz)),
        extra => Err(format!("`{command}` needs 3 numbers, found {}", 3 + extra)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn smf(text: &str) -> Result<Mesh, SceneError> {
        parse(text, Path::new("t.smf"), &mut Vec::new())
    }

    /// The line and message of the error `text` gives.
    fn error(text: &str) -> (usize, String) {
        let e = smf(text).expect_err("should be an error");
        assert_eq!(e.file.as_deref(), Some(Path::new("t.smf")));
        (e.line.expect("the error names a line"), e.message)
    }

    #[test]
    fn reads_comments_blank_lines_crlf_and_no_final_newline() {
        let text = " \r\n# a square\r\nv 0 0 0\r\n\r\n   \r\nv 1 0 0 \r\nv 1 1 0\r\nv 0 1 2.5e-1\r\nf 1 2 3 4 # quad";
        let m = smf(text).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.positions[3], Vec3::new(0.0, 1.0, 0.25));
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(m.normals.is_empty());
        assert_eq!(m.source, "t.smf");
    }

    #[test]
    fn a_pentagon_is_a_fan() {
        let m = smf("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }

    #[test]
    fn vertices_may_follow_faces() {
        let m = smf("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(m.triangles.len(), 1);
    }

    #[test]
    fn bad_input_names_the_line() {
        let v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let cases: &[(&str, usize, &str)] = &[
            ("v 0 0 0\nv 1 x 0\n", 2, "`x` is not a number"),
            ("\nv 1 2\n", 2, "needs 3 numbers, found 2"),
            ("v 1 2 3 4\n", 1, "found 4"),
            ("v nan 0 0\n", 1, "not a finite"),
            ("v 0 -inf 0\n", 1, "not a finite"),
            (&format!("{v3}f 1 2\n"), 4, "at least 3 vertices, this one has 2"),
            (&format!("{v3}f\n"), 4, "has 0"),
            (&format!("{v3}f 0 1 2\n"), 4, "index 0"),
            (&format!("{v3}f 1 2 -3\n"), 4, "bad vertex index `-3`"),
            (&format!("{v3}f 1 2 3\nf 1 2 4\nf 1 2 9\n"), 5, "vertex index 4 is past the last vertex (the file has 3)"),
            (&format!("{v3}bind n vertex\nn 0 0 1\nn 0 0 1\n"), 4, "2 normals for 3 vertices"),
            (&format!("{v3}bind n vertex\nn 0 0 1\nn 0 0 1\nn 0 zero 1\n"), 7, "`zero` is not a number"),
            (&format!("{v3}g group\n"), 4, "unknown SMF command `g`"),
            (&format!("{v3}rot x 90\n"), 4, "transform `rot`"),
            ("bind q vertex\n", 1, "bad bind"),
        ];
        for &(text, line, message) in cases {
            let (l, m) = error(text);
            assert_eq!(l, line, "{text:?}: {m}");
            assert!(m.contains(message), "{text:?}: `{m}` should contain `{message}`");
        }
    }

    #[test]
    fn reads_bound_normals_and_warns_once_about_colours() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nbind c vertex\nc 1 0 0\nc 1 0 0\nc 1 0 0\n\
                    bind n vertex\nn 0 0 2\nn 0 0 1\nn 0 0 1\nbegin\nend\n";
        let mut warnings = Vec::new();
        let m = parse(text, Path::new("frog.smf"), &mut warnings).unwrap();
        assert_eq!(m.normals, vec![Vec3::Z; 3]);
        assert_eq!(warnings, vec!["frog.smf:5: ignoring colours (bind c)".to_string()]);
    }

    #[test]
    fn zero_area_faces_are_dropped_and_counted() {
        let m = smf("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 3 3 3\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.dropped_degenerate, 2);
    }
}
