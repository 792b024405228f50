//! Loading a scenario file with errors that point at the file, line, column and key.
//!
//! Four passes, each run only when the previous one succeeded, so that an author sees every
//! problem of one kind at once:
//!
//! 1. **syntax** — the TOML or JSON parser;
//! 2. **schema** — the document against the scenario's JSON Schema (module `schema_check`):
//!    unknown keys (inside plugin tables too), wrong types, missing keys, out-of-range
//!    numbers, unknown plugin `type`s with the list of known ones;
//! 3. **deserialisation** — serde, as a backstop, with the failing key's path;
//! 4. **consistency** — [`Scenario::validate`]: names that must match, points that must lie on
//!    their beam, and the like.

use std::ops::Range;
use std::path::Path;

use btcs_model::error::{Issue, KeyPath, PathSegment};
use serde_json::Value;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::scenario::Scenario;

/// The syntax of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML (the default).
    Toml,
    /// JSON.
    Json,
}

impl Format {
    /// From a file name: `.json` is JSON, anything else TOML.
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => Format::Json,
            _ => Format::Toml,
        }
    }
}

/// One located problem in a scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// File name as given.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters).
    pub column: usize,
    /// Dotted key path (`structure.beams[0].element.youngs_modulus`); empty for the document.
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
    /// Byte range in the source, when known.
    pub span: Option<Range<usize>>,
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}:{}:{}: {}", self.file, self.line, self.column, self.message)
        } else {
            write!(f, "{}:{}:{}: key `{}`: {}", self.file, self.line, self.column, self.key, self.message)
        }
    }
}

/// Why a scenario could not be loaded.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario `{file}`: {source}")]
    Io {
        /// File name.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file was read but is not a valid scenario.
    #[error("{}", .diagnostics.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// File name.
        file: String,
        /// The file's text (for rendering spans).
        source_text: String,
        /// Every problem found.
        diagnostics: Vec<Diagnostic>,
    },
}

/// Reads and validates a scenario file (TOML, or JSON by extension).
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|source| ScenarioError::Io { file: file.clone(), source })?;
    parse(&text, &file, Format::from_path(path))
}

/// Locates `issues` found after loading (by the assembly or the run's set-up, e.g. a
/// criterion naming a probe the model does not record) in the scenario file `path`, as
/// [`parse`] locates its own.
pub fn locate(path: &Path, issues: Vec<Issue>) -> ScenarioError {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => locate_in(&text, &file, Format::from_path(path), issues),
        Err(source) => ScenarioError::Io { file, source },
    }
}

/// As [`locate`], in scenario text held in memory (named `file` in messages).
pub fn locate_in(text: &str, file: &str, format: Format, issues: Vec<Issue>) -> ScenarioError {
    let locator = Locator::new(text, format);
    let mut diagnostics: Vec<Diagnostic> =
        issues.into_iter().map(|i| locator.diagnostic(file, &i.path, i.message)).collect();
    diagnostics.sort_by_key(|d| (d.line, d.column));
    ScenarioError::Invalid { file: file.to_string(), source_text: text.to_string(), diagnostics }
}

/// Parses and validates scenario text; `file` names it in messages, and its folder is where
/// relative file paths inside it (a measured profile) are read from.
pub fn parse(text: &str, file: &str, format: Format) -> Result<Scenario, ScenarioError> {
    let locator = Locator::new(text, format);
    let fail = |diagnostics: Vec<Diagnostic>| ScenarioError::Invalid {
        file: file.to_string(),
        source_text: text.to_string(),
        diagnostics,
    };
    let located = |issues: Vec<Issue>| {
        let mut d: Vec<Diagnostic> =
            issues.into_iter().map(|i| locator.diagnostic(file, &i.path, i.message)).collect();
        d.sort_by_key(|d| (d.line, d.column));
        d
    };

    // 1. Syntax.
    let document: Value = match format {
        Format::Toml => match toml::from_str::<toml::Table>(text) {
            Ok(t) => serde_json::to_value(t).unwrap_or(Value::Null),
            Err(e) => {
                let span = e.span();
                let d = locator.at_offset(
                    file,
                    span.clone().map(|s| s.start).unwrap_or(0),
                    String::new(),
                    e.message().to_string(),
                    span,
                );
                return Err(fail(vec![d]));
            }
        },
        Format::Json => match serde_json::from_str(text) {
            Ok(v) => v,
            Err(e) => {
                return Err(fail(vec![locator.at_line_col(
                    file,
                    e.line(),
                    e.column(),
                    String::new(),
                    e.to_string(),
                )]));
            }
        },
    };

    // 2. Schema.
    let schema = scenario_schema();
    let mut issues = Vec::new();
    crate::schema_check::check(&schema, &schema, &document, &KeyPath::root(), &mut issues);
    if !issues.is_empty() {
        return Err(fail(located(issues)));
    }

    // 3. Deserialisation.
    let scenario: Scenario = match format {
        Format::Toml => {
            let de = toml::Deserializer::parse(text)
                .map_err(|e| fail(vec![locator.diagnostic(file, &KeyPath::root(), e.to_string())]))?;
            serde_path_to_error::deserialize(de).map_err(|e| {
                let path = KeyPath::parse(&e.path().to_string());
                fail(vec![locator.diagnostic(file, &path, e.inner().message().to_string())])
            })?
        }
        Format::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            serde_path_to_error::deserialize(&mut de).map_err(|e| {
                let path = KeyPath::parse(&e.path().to_string());
                fail(vec![locator.diagnostic(file, &path, e.inner().to_string())])
            })?
        }
    };

    // 4. Files the scenario names are relative to its own folder.
    let mut scenario = scenario;
    if let Some(base) = Path::new(file).parent().filter(|b| !b.as_os_str().is_empty()) {
        scenario.contact.irregularity.resolve_paths(base);
    }

    // 5. Consistency.
    let issues = scenario.validate();
    if !issues.is_empty() {
        return Err(fail(located(issues)));
    }
    Ok(scenario)
}

/// The JSON Schema of a scenario file, as printed by `btcs schema`.
pub fn scenario_schema() -> Value {
    serde_json::to_value(schemars::schema_for!(Scenario)).unwrap_or(Value::Null)
}

/// Maps key paths and byte offsets to lines and columns.
struct Locator<'t> {
    text: &'t str,
    format: Format,
    toml: Option<Spanned<DeTable<'t>>>,
}

impl<'t> Locator<'t> {
    fn new(text: &'t str, format: Format) -> Self {
        let toml = match format {
            Format::Toml => DeTable::parse(text).ok(),
            Format::Json => None,
        };
        Self { text, format, toml }
    }

    fn diagnostic(&self, file: &str, path: &KeyPath, message: String) -> Diagnostic {
        let span = match self.format {
            Format::Toml => self.toml.as_ref().and_then(|t| toml_span(t, path)),
            Format::Json => json_span(self.text, path),
        };
        let offset = span.as_ref().map(|s| s.start).unwrap_or(0);
        self.at_offset(file, offset, path.to_string(), message, span)
    }

    fn at_offset(
        &self,
        file: &str,
        offset: usize,
        key: String,
        message: String,
        span: Option<Range<usize>>,
    ) -> Diagnostic {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map(|l| l.chars().count()).unwrap_or(0) + 1;
        Diagnostic { file: file.to_string(), line, column, key, message, span }
    }

    fn at_line_col(
        &self,
        file: &str,
        line: usize,
        column: usize,
        key: String,
        message: String,
    ) -> Diagnostic {
        Diagnostic {
            file: file.to_string(),
            line: line.max(1),
            column: column.max(1),
            key,
            message,
            span: None,
        }
    }
}

/// Span of the deepest element of `path` present in the TOML document: the key itself when
/// the path's last key exists, else the table that should have held it.
fn toml_span(root: &Spanned<DeTable<'_>>, path: &KeyPath) -> Option<Range<usize>> {
    let mut best = root.span();
    let mut current: Option<&DeValue<'_>> = None;
    let mut table = Some(root.get_ref());
    for seg in &path.0 {
        match seg {
            PathSegment::Key(k) => {
                let t = table?;
                let (key, value) = t.iter().find(|(key, _)| key.get_ref().as_ref() == k.as_str())?;
                best = if key.span().is_empty() { value.span() } else { key.span() };
                current = Some(value.get_ref());
            }
            PathSegment::Index(i) => {
                let DeValue::Array(a) = current? else {
                    return Some(best);
                };
                let item = a.get(*i)?;
                if !item.span().is_empty() {
                    best = item.span();
                }
                current = Some(item.get_ref());
            }
        }
        table = match current {
            Some(DeValue::Table(t)) => Some(t),
            _ => None,
        };
    }
    Some(best)
}

/// Best-effort span for JSON: the quoted keys of the path, searched in order.
fn json_span(text: &str, path: &KeyPath) -> Option<Range<usize>> {
    let mut pos = 0;
    let mut found = None;
    for seg in &path.0 {
        if let PathSegment::Key(k) = seg {
            let needle = format!("\"{k}\"");
            if let Some(i) = text[pos..].find(&needle) {
                found = Some(pos + i..pos + i + needle.len());
                pos += i + needle.len();
            }
        }
    }
    found
}
