//! Errors in user input: which file, which line and column, and what is wrong.

use std::fmt;
use std::path::{Path, PathBuf};

/// An error in a scene or in a file it refers to. It displays as
/// `file:line:column: message`, leaving out what is unknown.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// The file at fault (`None` for the embedded default scene).
    pub file: Option<PathBuf>,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known.
    pub column: Option<usize>,
    /// What is wrong, in words.
    pub message: String,
}

impl SceneError {
    /// An error about `file` as a whole.
    pub fn in_file(file: impl AsRef<Path>, message: impl Into<String>) -> Self {
        Self { file: Some(file.as_ref().to_path_buf()), line: None, column: None, message: message.into() }
    }

    /// An error at `line` (1-based) of `file`.
    pub fn at_line(file: impl AsRef<Path>, line: usize, message: impl Into<String>) -> Self {
        Self { line: Some(line), ..Self::in_file(file, message) }
    }

    /// An error at `line`:`column` (both 1-based) of `file`.
    pub fn at(file: impl AsRef<Path>, line: usize, column: usize, message: impl Into<String>) -> Self {
        Self { line: Some(line), column: Some(column), ..Self::in_file(file, message) }
    }

    /// An error with no file (e.g. about command-line options).
    pub fn general(message: impl Into<String>) -> Self {
        Self { file: None, line: None, column: None, message: message.into() }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}", file.display())?;
            if let Some(line) = self.line {
                write!(f, ":{line}")?;
                if let Some(col) = self.column {
                    write!(f, ":{col}")?;
                }
            }
            write!(f, ": ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for SceneError {}

/// 1-based (line, column) of byte offset `offset` in `text`.
#[must_use]
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(offset, |nl| offset - nl - 1) + 1;
    (line, col)
}

/// The candidate closest to `word` by edit distance, if it is close enough to be a
/// plausible typo (used for "unknown key … did you mean …?").
#[must_use]
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|&(d, c)| d <= (c.len().max(word.len()) / 3).max(1))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// Edit distance counting an insertion, deletion, substitution or swap of two
/// neighbouring characters as one edit (optimal string alignment), so the typo
/// `rde` is one edit from `red`.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    // d[i][j] = distance between a[..i] and b[..j].
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    d[0] = (0..=b.len()).collect();
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            d[i][j] = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[a.len()][b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_file_line_column() {
        let e = SceneError::at("a.toml", 3, 7, "bad");
        assert_eq!(e.to_string(), "a.toml:3:7: bad");
        assert_eq!(SceneError::at_line("m.smf", 9, "x").to_string(), "m.smf:9: x");
        assert_eq!(SceneError::general("y").to_string(), "y");
    }

    #[test]
    fn line_column_counts_from_one() {
        let t = "ab\ncd\nef";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 4), (2, 2));
        assert_eq!(line_column(t, 6), (3, 1));
    }

    #[test]
    fn suggestions_catch_typos_only() {
        let keys = ["radius", "center", "material"];
        assert_eq!(suggest("raduis", keys), Some("radius"));
        assert_eq!(suggest("centre", keys), Some("center"));
        assert_eq!(suggest("banana", keys), None);
        assert_eq!(suggest("rde", ["red", "blue"]), Some("red"));
    }
}
