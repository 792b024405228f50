//! Overrides of single keys of a scenario file: `--set path.to.key=value`.
//!
//! A study is often a family of runs that differ in one number (a speed, a time step, a
//! damping ratio, a criterion's limit). Rather than a copy of the file per run, an override
//! names the key by its path — table keys joined by `.`, array elements by `[i]`, as
//! `btcs check` names keys in its messages (`analysis.time_step`, `criteria[1].lower`,
//! `zones[2].length`) — and gives the value in TOML syntax (`1e-4`, `true`, `"crh"`,
//! `[0.0, 2.5]`, `{ type = "hht-alpha", alpha = -0.05 }`); a value that is not TOML is
//! taken as a string (`train.name=crh`).
//!
//! The overrides are applied to the parsed document, which is then read exactly as a file
//! is ([`crate::diagnostics::parse`]): every check of the scenario applies to the result. A
//! missing table on the path is created; an index past the end of an array is an error.

use serde_json::Value;

use btcs_model::controls::ControlFunction;

use crate::diagnostics::Format;

/// One step of a key path.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// One `path.to.key=value` override.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyOverride {
    /// The argument as given.
    pub text: String,
    path: Vec<Segment>,
    value: Value,
}

/// The controlling functions' keys, whose `NAME=FILE` form reads a CSV file instead.
pub const CONTROL_FILES: [&str; 3] =
    [ControlFunction::Gamma.key(), ControlFunction::Delta.key(), ControlFunction::Alpha.key()];

/// `true` for the `gamma=pads.csv` form (a controlling function from a CSV file), `false`
/// for a key override.
pub fn is_control_file(arg: &str) -> bool {
    arg.split_once('=').is_some_and(|(name, _)| ControlFunction::from_key(name.trim()).is_some())
}

impl KeyOverride {
    /// Parses `path.to.key=value`.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let (path, value) = arg
            .split_once('=')
            .ok_or_else(|| format!("--set {arg}: expected KEY=VALUE (e.g. analysis.time_step=1e-4)"))?;
        let (key, file) = (path.trim(), value.trim());
        if !key.contains(['.', '[']) && file.to_ascii_lowercase().ends_with(".csv") {
            // Meant as a controlling function from a file, with a name that is not one.
            return Err(format!(
                "--set {arg}: unknown controlling function `{key}`; known: {}",
                CONTROL_FILES.join(", ")
            ));
        }
        let path = parse_path(key).map_err(|e| format!("--set {arg}: {e}"))?;
        Ok(Self { text: arg.to_string(), path, value: parse_value(value.trim()) })
    }
}

fn parse_path(p: &str) -> Result<Vec<Segment>, String> {
    let mut v = Vec::new();
    for part in p.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(format!("`{part}` is not a key (letters, digits, `_`, `-`; arrays as `name[0]`)"));
        }
        v.push(Segment::Key(key.to_string()));
        while let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']').ok_or_else(|| format!("`{part}`: unclosed `[`"))?;
            let i = r[..end].parse().map_err(|_| format!("`{part}`: `{}` is not an index", &r[..end]))?;
            v.push(Segment::Index(i));
            rest = &r[end + 1..];
        }
        if !rest.is_empty() {
            return Err(format!("`{part}`: unexpected `{rest}`"));
        }
    }
    Ok(v)
}

/// A TOML value (`1e-4`, `true`, `"a"`, `[1, 2]`, `{ a = 1 }`), else the text as a string.
fn parse_value(text: &str) -> Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .and_then(|v| serde_json::to_value(v).ok())
        .unwrap_or_else(|| Value::String(text.to_string()))
}

/// Where `path` leads in `doc`, creating missing tables; names the first key that fails.
fn slot<'a>(doc: &'a mut Value, path: &[Segment]) -> Result<&'a mut Value, String> {
    let mut at = doc;
    let mut walked = String::new();
    for seg in path {
        at = match seg {
            Segment::Key(k) => {
                if at.is_null() {
                    *at = Value::Object(Default::default());
                }
                let Value::Object(m) = at else {
                    return Err(format!("`{walked}` is not a table, so it has no key `{k}`"));
                };
                walked = if walked.is_empty() { k.clone() } else { format!("{walked}.{k}") };
                m.entry(k.clone()).or_insert(Value::Null)
            }
            Segment::Index(i) => {
                let Value::Array(a) = at else {
                    return Err(format!("`{walked}` is not an array, so it has no element [{i}]"));
                };
                let len = a.len();
                walked = format!("{walked}[{i}]");
                a.get_mut(*i).ok_or_else(|| format!("`{walked}`: the file has {len} elements there"))?
            }
        };
    }
    Ok(at)
}

/// Applies `overrides` in order to the scenario document `text` and returns it, rewritten
/// in the same format.
pub fn apply(text: &str, format: Format, overrides: &[KeyOverride]) -> Result<String, String> {
    if overrides.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: Value = match format {
        Format::Toml => {
            let t: toml::Table = toml::from_str(text).map_err(|e| e.message().to_string())?;
            serde_json::to_value(t).map_err(|e| e.to_string())?
        }
        Format::Json => serde_json::from_str(text).map_err(|e| e.to_string())?,
    };
    for o in overrides {
        *slot(&mut doc, &o.path).map_err(|e| format!("--set {}: {e}", o.text))? = o.value.clone();
    }
    match format {
        Format::Toml => toml::to_string(&doc).map_err(|e| e.to_string()),
        Format::Json => serde_json::to_string_pretty(&doc).map_err(|e| e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str =
        "speed = 50.0\n[analysis]\ntime_step = 1e-3\n[[criteria]]\ntype = \"r\"\nlower = 1.0\n";

    fn applied(args: &[&str]) -> Result<toml::Table, String> {
        let o: Vec<KeyOverride> = args.iter().map(|a| KeyOverride::parse(a)).collect::<Result<_, _>>()?;
        Ok(toml::from_str(&apply(TEXT, Format::Toml, &o)?).unwrap())
    }

    #[test]
    fn keys_tables_and_array_elements_are_set() {
        let t = applied(&[
            "speed=83.3",
            "analysis.time_step=1e-4",
            "analysis.duration=2",
            "criteria[0].lower=3e4",
            "title=a run",
            "train={ name = \"crh\", cars = 2 }",
        ])
        .unwrap();
        assert_eq!(t["speed"].as_float(), Some(83.3));
        assert_eq!(t["analysis"]["time_step"].as_float(), Some(1e-4));
        assert_eq!(t["analysis"]["duration"].as_integer(), Some(2));
        assert_eq!(t["criteria"][0]["lower"].as_float(), Some(3e4));
        assert_eq!(t["criteria"][0]["type"].as_str(), Some("r"));
        assert_eq!(t["title"].as_str(), Some("a run"));
        assert_eq!(t["train"]["cars"].as_integer(), Some(2));
    }

    #[test]
    fn bad_paths_are_named() {
        let e = applied(&["criteria[3].lower=1"]).unwrap_err();
        assert!(e.contains("criteria[3]") && e.contains("1 elements"), "{e}");
        let e = applied(&["speed.x=1"]).unwrap_err();
        assert!(e.contains("`speed` is not a table"), "{e}");
        assert!(KeyOverride::parse("analysis..dt=1").is_err());
        assert!(KeyOverride::parse("noequals").is_err());
        assert!(KeyOverride::parse("a[x]=1").is_err());
    }

    #[test]
    fn control_files_are_told_apart() {
        assert!(is_control_file("gamma=pads.csv") && !is_control_file("analysis.time_step=1e-4"));
        assert!(!is_control_file("controls.gamma.values=[1, 2]"));
        let e = KeyOverride::parse("beta=pads.csv").unwrap_err();
        assert!(e.contains("known: gamma, delta, alpha"), "{e}");
    }
}
