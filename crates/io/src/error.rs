//! Errors in input files, reported as `file:line:column: key: what was expected`.

use std::fmt;
use std::path::{Path, PathBuf};

/// One step of a key path into a TOML document (`material[1].poisson_ratio`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// A table key.
    Key(String),
    /// An index into an array (of tables or values).
    Index(usize),
}

/// A key path, built with [`key`] and [`Path::idx`]-like helpers.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    /// The path of a top-level key.
    pub fn root(k: &str) -> Self {
        KeyPath(vec![Seg::Key(k.to_string())])
    }

    /// Appends a key.
    pub fn key(mut self, k: &str) -> Self {
        self.0.push(Seg::Key(k.to_string()));
        self
    }

    /// Appends an index.
    pub fn idx(mut self, i: usize) -> Self {
        self.0.push(Seg::Index(i));
        self
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for s in &self.0 {
            match s {
                Seg::Key(k) => {
                    if !first {
                        write!(f, ".")?;
                    }
                    write!(f, "{k}")?;
                }
                Seg::Index(i) => write!(f, "[{}]", i + 1)?,
            }
            first = false;
        }
        Ok(())
    }
}

/// An error in an input file, with its location.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file.
    pub file: PathBuf,
    /// 1-based line and column, if known.
    pub location: Option<(usize, usize)>,
    /// The key, if the error concerns one.
    pub key: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((l, c)) = self.location {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "`{k}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for InputError {}

impl InputError {
    /// An error about the file as a whole (missing, unreadable).
    pub fn file(file: &Path, message: impl Into<String>) -> Self {
        InputError {
            file: file.to_path_buf(),
            location: None,
            key: None,
            message: message.into(),
        }
    }
}

/// 1-based line and column of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}

/// Locates the value at `path` in a TOML text (falls back to the nearest enclosing item that
/// has a position). Returns a byte offset.
pub fn locate(text: &str, path: &KeyPath) -> Option<usize> {
    let doc: toml_edit::ImDocument<&str> = toml_edit::ImDocument::parse(text).ok()?;
    let mut best: Option<usize> = None;
    let mut item: &toml_edit::Item = doc.as_item();
    for seg in &path.0 {
        let next: Option<&toml_edit::Item> = match seg {
            Seg::Key(k) => {
                if let Some(t) = item.as_table_like() {
                    if let Some((key, _)) = t.get_key_value(k) {
                        if let Some(span) = key.span() {
                            best = Some(span.start);
                        }
                    }
                    t.get(k)
                } else {
                    None
                }
            }
            Seg::Index(i) => item.get(*i),
        };
        match next {
            Some(n) => {
                if let Some(span) = n.span() {
                    best = Some(span.start);
                }
                item = n;
            }
            None => break,
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "[domain]\nspacing = 0.5\n\n[[material]]\nname = \"a\"\n\n[[material]]\nname = \"b\"\npoisson_ratio = 0.7\n";

    #[test]
    fn locates_keys_in_arrays_of_tables() {
        let p = KeyPath::root("material").idx(1).key("poisson_ratio");
        let off = locate(TEXT, &p).unwrap();
        assert_eq!(line_column(TEXT, off), (9, 17)); // the value
        let p = KeyPath::root("domain").key("spacing");
        assert_eq!(line_column(TEXT, locate(TEXT, &p).unwrap()), (2, 11));
        assert_eq!(p.to_string(), "domain.spacing");
        assert_eq!(
            KeyPath::root("material").idx(1).key("x").to_string(),
            "material[2].x"
        );
    }
}
