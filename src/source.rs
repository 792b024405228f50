//! Where a scenario comes from — a file or text in memory — and the `--set` overrides applied
//! to it on the way in.
//!
//! Every front end reads a scenario the same way: the command line (`btcs simulate FILE
//! --set …`), the Python package (`btcs.simulate("file.toml", set={...})`, or a TOML string or
//! a dict) and a library user. The order is fixed: `KEY=VALUE` overrides rewrite the
//! document before it is read ([`crate::overrides`]), so every check of the scenario applies
//! to the result and its errors point at the rewritten text; then `NAME=FILE` controlling
//! functions are read from their CSV files; then the scenario is validated once more.

use std::borrow::Cow;
use std::path::Path;

use btcs_model::error::Issue;

use crate::diagnostics::{self, Format, ScenarioError};
use crate::overrides::{self, KeyOverride};
use crate::scenario::Scenario;

/// A scenario's text and the name it goes by in messages.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// A file, TOML or (by its extension) JSON; relative paths inside it are read from its
    /// folder.
    File(&'a Path),
    /// Text in memory; relative paths inside it are read from the folder of `name` (the
    /// current directory for a bare name such as `<string>`).
    Text {
        /// The document.
        text: &'a str,
        /// What messages call it.
        name: &'a str,
        /// Its syntax.
        format: Format,
    },
}

impl Source<'_> {
    /// The name messages give it.
    pub fn name(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::Text { name, .. } => (*name).to_string(),
        }
    }

    /// The file it was read from, if any (an input an output directory must not hold, and
    /// the copy provenance keeps).
    pub fn file(&self) -> Option<&Path> {
        match *self {
            Source::File(p) => Some(p),
            Source::Text { .. } => None,
        }
    }

    /// Every file a run of this source with `overrides` reads: the scenario file, if any,
    /// and the CSV files of `NAME=FILE` overrides — what an output directory must not hold.
    pub fn input_files(&self, overrides: &[String]) -> Vec<std::path::PathBuf> {
        let csvs = overrides
            .iter()
            .filter(|o| overrides::is_control_file(o))
            .filter_map(|o| o.split_once('=').map(|(_, f)| std::path::PathBuf::from(f)));
        self.file().map(Path::to_path_buf).into_iter().chain(csvs).collect()
    }

    /// Its syntax.
    pub fn format(&self) -> Format {
        match self {
            Source::File(p) => Format::from_path(p),
            Source::Text { format, .. } => *format,
        }
    }

    /// Its text.
    pub fn text(&self) -> Result<Cow<'_, str>, ScenarioError> {
        match self {
            Source::File(p) => std::fs::read_to_string(p)
                .map(Cow::Owned)
                .map_err(|source| ScenarioError::Io { file: self.name(), source }),
            Source::Text { text, .. } => Ok(Cow::Borrowed(text)),
        }
    }

    /// Locates `issues` found after loading (by the assembly, say) in this source's text.
    pub fn locate(&self, issues: Vec<Issue>) -> ScenarioError {
        match self.text() {
            Ok(text) => diagnostics::locate_in(&text, &self.name(), self.format(), issues),
            Err(e) => e,
        }
    }
}

/// Why a scenario with its overrides could not be loaded.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The document (as rewritten by `rewritten_by`, when any) is not a valid scenario.
    #[error("{error}")]
    Scenario {
        /// The located problems.
        error: ScenarioError,
        /// The `KEY=VALUE` overrides that rewrote the document, as given; empty for the
        /// document as written.
        rewritten_by: Vec<String>,
    },
    /// A `--set KEY=VALUE` argument is not of that form or its key is not a key path.
    #[error("{0}")]
    MalformedOverride(String),
    /// An override's key cannot be set in the document (it walks through a value that is
    /// not a table or an array).
    #[error("{file}: {reason}")]
    OverrideTarget {
        /// The document's name.
        file: String,
        /// What stood in the way.
        reason: String,
    },
    /// `--set NAME=FILE` names no controlling function.
    #[error("--set {argument}: unknown controlling function `{name}`; known: {}", .known.join(", "))]
    UnknownControl {
        /// The argument, as given.
        argument: String,
        /// The name it gave.
        name: String,
        /// The names a file can set.
        known: Vec<&'static str>,
    },
    /// The CSV file of `--set NAME=FILE` cannot be read.
    #[error("--set {argument}: cannot read `{path}`: {source}")]
    ControlFile {
        /// The argument, as given.
        argument: String,
        /// The file.
        path: String,
        /// Why it could not be read.
        source: std::io::Error,
    },
    /// The CSV file of `--set NAME=FILE` is not a table of knots and values.
    #[error("{path}: {reason}")]
    ControlTable {
        /// The file.
        path: String,
        /// What is wrong, with its line.
        reason: String,
    },
    /// The overrides leave a scenario that is inconsistent.
    #[error("after --set {}: {}", .overrides.join(", "), .issues.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))]
    AfterOverrides {
        /// The overrides, as given.
        overrides: Vec<String>,
        /// What is wrong.
        issues: Vec<Issue>,
    },
}

/// Reads the scenario of `source` with `overrides` (`KEY=VALUE` or `NAME=FILE` arguments of
/// `--set`, applied in the order described in the module docs).
pub fn load(source: &Source, overrides: &[String]) -> Result<Scenario, LoadError> {
    let (controls, keys): (Vec<&String>, Vec<&String>) =
        overrides.iter().partition(|o| overrides::is_control_file(o));
    let keys: Vec<KeyOverride> = keys
        .iter()
        .map(|k| KeyOverride::parse(k))
        .collect::<Result<_, _>>()
        .map_err(LoadError::MalformedOverride)?;
    let text = source.text().map_err(|error| LoadError::Scenario { error, rewritten_by: vec![] })?;
    let name = source.name();
    let mut s = if keys.is_empty() {
        diagnostics::parse(&text, &name, source.format())
            .map_err(|error| LoadError::Scenario { error, rewritten_by: vec![] })?
    } else {
        let rewritten = overrides::apply(&text, source.format(), &keys)
            .map_err(|reason| LoadError::OverrideTarget { file: name.clone(), reason })?;
        diagnostics::parse(&rewritten, &name, source.format()).map_err(|error| LoadError::Scenario {
            error,
            rewritten_by: keys.iter().map(|k| k.text.clone()).collect(),
        })?
    };
    for o in controls {
        let Some((name, path)) = o.split_once('=') else { unreachable!("partitioned on `=`") };
        let slot = s.controls.by_name(name).ok_or_else(|| LoadError::UnknownControl {
            argument: o.clone(),
            name: name.to_string(),
            known: overrides::CONTROL_FILES.to_vec(),
        })?;
        let csv = std::fs::read_to_string(path).map_err(|source| LoadError::ControlFile {
            argument: o.clone(),
            path: path.to_string(),
            source,
        })?;
        let mut control = slot.clone().unwrap_or_else(|| btcs_model::Control {
            interpolation: btcs_model::controls::Interpolation::Linear,
            ..btcs_model::Control::constant(1.0)
        });
        control
            .set_from_csv(name, &csv)
            .map_err(|reason| LoadError::ControlTable { path: path.to_string(), reason })?;
        *slot = Some(control);
    }
    if !overrides.is_empty() {
        let issues = s.validate();
        if !issues.is_empty() {
            return Err(LoadError::AfterOverrides { overrides: overrides.to_vec(), issues });
        }
    }
    Ok(s)
}
