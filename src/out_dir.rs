//! The output directory of a run: what btcs may replace, who is writing it, and what an
//! earlier, killed run left beside it.
//!
//! btcs writes a run into a fresh sibling `.NAME.partial-PID-T` of `--out NAME` and renames it
//! onto NAME when complete (`output.rs`). Replacing NAME deletes what was there, so it is done
//! only when NAME is a previous btcs output: a directory carrying the [`MARKER`] file (written
//! into every output), or one of an earlier release that has exactly the files of a run
//! (`summary.json` and `histories.csv`, figures and `report.md` beside them). NAME is refused
//! when it is a regular file, the current directory or one holding it, or when it holds a
//! scenario file of the run. A lock file `.NAME.lock` (with the writer's process id) makes a
//! second run into the same NAME fail at once instead of racing the first; a lock or staging
//! directory whose process is gone is an earlier run's leftover and is removed.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file that marks a directory as a btcs output.
pub const MARKER: &str = ".btcs-output";

/// Why an output directory cannot be used.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    /// The path is a file, the current directory, or holds an input.
    #[error("--out {path}: {reason}")]
    Refused {
        /// The directory given.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Another run holds the lock.
    #[error(
        "--out {path}: another btcs run (process {pid}) is writing it; wait for it or choose another --out"
    )]
    Locked {
        /// The directory given.
        path: PathBuf,
        /// Its writer.
        pid: u32,
    },
    /// The file system said no.
    #[error("--out {path}: {source}")]
    Io {
        /// The directory given.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
}

fn refused(path: &Path, reason: impl Into<String>) -> OutDirError {
    OutDirError::Refused { path: path.to_path_buf(), reason: reason.into() }
}

/// Files an output of an earlier release may hold (before the marker existed).
fn is_run_file(name: &str) -> bool {
    matches!(name, "summary.json" | "histories.csv" | "report.md")
        || name.ends_with(".png")
        || name.ends_with(".svg")
}

/// `dir` made absolute without requiring it to exist (its parent is resolved when it does).
fn absolute(dir: &Path) -> PathBuf {
    if let Ok(c) = dir.canonicalize() {
        return c;
    }
    let name = dir.file_name().map(PathBuf::from).unwrap_or_default();
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    parent.canonicalize().map(|p| p.join(&name)).unwrap_or_else(|_| dir.to_path_buf())
}

/// Checks that the run may write `dir`: that it is not a file, not the current directory or
/// one above it, holds none of `inputs`, and is either absent, empty or a previous btcs output.
pub fn check(dir: &Path, inputs: &[&Path]) -> Result<(), OutDirError> {
    if dir.exists() && !dir.is_dir() {
        return Err(refused(
            dir,
            "is a file, not a directory: btcs replaces only an output directory of its own",
        ));
    }
    let target = absolute(dir);
    if let Ok(cwd) = std::env::current_dir().and_then(|c| c.canonicalize())
        && cwd.starts_with(&target)
    {
        return Err(refused(dir, "is the current directory or holds it: give a directory of its own"));
    }
    for input in inputs {
        let input = absolute(input);
        if input.starts_with(&target) {
            return Err(refused(
                dir,
                format!("holds the scenario {}: the run would replace it", input.display()),
            ));
        }
    }
    if dir.is_dir() && !dir.join(MARKER).exists() {
        let entries: Vec<String> = fs::read_dir(dir)
            .map_err(|source| OutDirError::Io { path: dir.to_path_buf(), source })?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        let earlier_run =
            entries.iter().any(|n| n == "summary.json") && entries.iter().all(|n| is_run_file(n));
        if !entries.is_empty() && !earlier_run {
            let shown: Vec<&str> = entries.iter().take(3).map(String::as_str).collect();
            return Err(refused(
                dir,
                format!(
                    "holds files btcs did not write ({}{}): choose a new directory, or remove it yourself",
                    shown.join(", "),
                    if entries.len() > 3 { ", …" } else { "" }
                ),
            ));
        }
    }
    Ok(())
}

/// `true` when process `pid` is running (Linux `/proc`; elsewhere a lock or staging
/// directory is only taken as stale when it names this very process, never removed).
fn alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    if !Path::new("/proc/self").exists() {
        return true; // no way to tell: assume the holder lives
    }
    // A killed process that nobody has reaped yet (a zombie, state `Z`) writes nothing more.
    match fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => !stat.rsplit_once(')').is_some_and(|(_, rest)| rest.trim_start().starts_with('Z')),
        Err(_) => false,
    }
}

/// The sibling path `.NAME.SUFFIX` of `dir`.
pub(crate) fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    parent.join(format!(".{name}.{suffix}"))
}

/// Removes the staging directories (`.NAME.partial-PID-…`, `.NAME.old-PID-…`) that runs no
/// longer alive left beside `dir`.
pub fn remove_stale_staging(dir: &Path) {
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let Some(name) = dir.file_name().map(|n| n.to_string_lossy().into_owned()) else { return };
    let Ok(entries) = fs::read_dir(parent) else { return };
    for e in entries.filter_map(|e| e.ok()) {
        let file = e.file_name().to_string_lossy().into_owned();
        for kind in ["partial", "old"] {
            let prefix = format!(".{name}.{kind}-");
            if let Some(rest) = file.strip_prefix(&prefix) {
                let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
                if pid.is_some_and(|p| !alive(p)) {
                    let _ = fs::remove_dir_all(e.path());
                }
            }
        }
    }
}

/// The process id of another live run that holds the lock of `dir`, if any.
pub fn held_by_another(dir: &Path) -> Option<u32> {
    let pid = fs::read_to_string(sibling(dir, "lock")).ok()?.trim().parse::<u32>().ok()?;
    (pid != std::process::id() && alive(pid)).then_some(pid)
}

/// The lock of an output directory, held while a run writes it; released when dropped.
#[derive(Debug)]
pub struct Lock {
    file: PathBuf,
}

impl Lock {
    /// Takes the lock of `dir` (`.NAME.lock` beside it), after [`check`]ing the directory and
    /// removing what dead runs left. Fails if a live process holds it.
    pub fn acquire(dir: &Path, inputs: &[&Path]) -> Result<Self, OutDirError> {
        check(dir, inputs)?;
        let io = |source| OutDirError::Io { path: dir.to_path_buf(), source };
        if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
            fs::create_dir_all(parent).map_err(io)?;
        }
        remove_stale_staging(dir);
        let file = sibling(dir, "lock");
        for _ in 0..2 {
            match fs::OpenOptions::new().write(true).create_new(true).open(&file) {
                Ok(mut f) => {
                    writeln!(f, "{}", std::process::id()).map_err(io)?;
                    return Ok(Self { file });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let pid = fs::read_to_string(&file).ok().and_then(|s| s.trim().parse::<u32>().ok());
                    match pid {
                        Some(pid) if alive(pid) => {
                            return Err(OutDirError::Locked { path: dir.to_path_buf(), pid });
                        }
                        // A dead writer's lock (or an unreadable one): taken over.
                        _ => {
                            let _ = fs::remove_file(&file);
                        }
                    }
                }
                Err(e) => return Err(io(e)),
            }
        }
        Err(OutDirError::Refused { path: dir.to_path_buf(), reason: "its lock file cannot be taken".into() })
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.file);
    }
}
