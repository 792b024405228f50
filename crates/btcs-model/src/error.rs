//! Errors of the model stage.

use std::fmt;

/// One segment of a path into the scenario document (`beams[0].spans[1]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PathSegment {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// A path into the scenario document, used to point an error at its key and line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<PathSegment>);

impl KeyPath {
    /// The empty path (the document itself).
    pub fn root() -> Self {
        Self(Vec::new())
    }
    /// This path extended by a key.
    pub fn key(&self, k: &str) -> Self {
        let mut p = self.clone();
        p.0.push(PathSegment::Key(k.to_string()));
        p
    }
    /// This path extended by an array index.
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(PathSegment::Index(i));
        p
    }
    /// Parses a dotted path as printed by `serde_path_to_error` (`beams[0].element`).
    pub fn parse(s: &str) -> Self {
        let mut out = Vec::new();
        for part in s.split('.').filter(|p| !p.is_empty() && *p != "?") {
            let mut rest = part;
            if let Some(b) = rest.find('[') {
                if b > 0 {
                    out.push(PathSegment::Key(rest[..b].to_string()));
                }
                rest = &rest[b..];
                while let Some(stripped) = rest.strip_prefix('[') {
                    let end = stripped.find(']').unwrap_or(stripped.len());
                    if let Ok(i) = stripped[..end].parse() {
                        out.push(PathSegment::Index(i));
                    }
                    rest = stripped.get(end + 1..).unwrap_or("");
                }
            } else {
                out.push(PathSegment::Key(rest.to_string()));
            }
        }
        Self(out)
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for s in &self.0 {
            match s {
                PathSegment::Key(k) => {
                    if !first {
                        write!(f, ".")?;
                    }
                    write!(f, "{k}")?;
                }
                PathSegment::Index(i) => write!(f, "[{i}]")?,
            }
            first = false;
        }
        Ok(())
    }
}

/// A semantic problem in an otherwise well-formed scenario (a negative length, a probe outside
/// its beam, …), located by its key path.
#[derive(Debug, Clone, PartialEq)]
pub struct Issue {
    /// Where the problem is.
    pub path: KeyPath,
    /// What is wrong and what was expected.
    pub message: String,
}

impl Issue {
    /// A new issue at `path`.
    pub fn new(path: KeyPath, message: impl Into<String>) -> Self {
        Self { path, message: message.into() }
    }
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.path, self.message)
    }
}

/// Pushes an issue unless `value` is finite and strictly positive.
pub fn require_positive(issues: &mut Vec<Issue>, path: KeyPath, value: f64, what: &str) {
    if !(value.is_finite() && value > 0.0) {
        issues.push(Issue::new(path, format!("{what} must be a finite number > 0, got {value}")));
    }
}

/// Pushes an issue unless `name` can label an output column: non-empty, without commas,
/// quotes or newlines (a comma would shift every later column of `histories.csv` or
/// `pareto.csv`).
pub fn require_output_name(issues: &mut Vec<Issue>, path: KeyPath, name: &str, what: &str) {
    if name.is_empty() || name.contains([',', '"', '\n', '\r']) {
        issues.push(Issue::new(
            path,
            format!("{what} `{name}` must be non-empty, without commas, quotes or newlines"),
        ));
    }
}

/// Most elements a mesh may have: a 600 m track at 0.3 m has 2 000; a million would take
/// gigabytes and hours, so more is a mistake of units or of a decimal point.
pub const MAX_ELEMENTS: f64 = 1e6;

/// Shortest beam or span, m: below a millimetre the mesh tolerances (1e-9 of a length) no
/// longer separate nodes.
pub const MIN_LENGTH: f64 = 1e-3;

/// Pushes an issue when meshing `length` m with elements of at most `element_length` m would
/// need more than [`MAX_ELEMENTS`] elements; `path` is the element length's key. Checked
/// before anything is allocated.
pub fn require_mesh_size(
    issues: &mut Vec<Issue>,
    path: KeyPath,
    length: f64,
    element_length: f64,
    what: &str,
) {
    let n = length / element_length;
    if length.is_finite() && element_length.is_finite() && element_length > 0.0 && n > MAX_ELEMENTS {
        issues.push(Issue::new(
            path,
            format!(
                "{what}: {length} m in elements of at most {element_length} m needs {n:.3e} elements \
                 (about {:.1} GiB of matrices); at most {MAX_ELEMENTS:e} are allowed",
                n * 400.0 / (1u64 << 30) as f64
            ),
        ));
    }
}

/// Pushes an issue unless `value` is finite and not negative.
pub fn require_non_negative(issues: &mut Vec<Issue>, path: KeyPath, value: f64, what: &str) {
    if !(value.is_finite() && value >= 0.0) {
        issues.push(Issue::new(path, format!("{what} must be a finite number ≥ 0, got {value}")));
    }
}

/// Errors raised while assembling a model from its description.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The description is inconsistent; every problem found is listed.
    #[error("invalid model: {}", .0.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<Issue>),
    /// A sparse matrix could not be built or factorised.
    #[error("linear algebra failure in {context}: {message}")]
    LinearAlgebra {
        /// What was being done.
        context: String,
        /// What went wrong.
        message: String,
    },
}
