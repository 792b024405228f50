//! Validation of a parsed document against the scenario's JSON Schema.
//!
//! Serde stops at the first error and, inside typetag's buffered plugin tables, neither sees
//! unknown keys nor names the key of a type error. Walking the document against the schema
//! (the same one `btcs schema` prints, with plugin slots built from the registry) finds every
//! unknown key, wrong type, missing key, out-of-range number and unknown plugin `type` at
//! once, each with its key path, so the loader can point at its line.
//!
//! Supported keywords: `$ref` (to `#/$defs`), `type`, `properties`, `required`,
//! `additionalProperties: false`, `items`, `minItems`/`maxItems`, `enum`, `const`, `oneOf`,
//! `anyOf`, `minimum`, `maximum`, `exclusiveMinimum`, and the registry's plugin-slot marker.

use btcs_model::error::{Issue, KeyPath};
use btcs_model::registry::{PLUGIN_KIND_KEY, known_names};
use serde_json::Value;

/// Checks `value` against `schema` (whose `$defs` live in `root`), appending issues.
pub fn check(root: &Value, schema: &Value, value: &Value, path: &KeyPath, out: &mut Vec<Issue>) {
    let schema = resolve(root, schema);
    let Some(obj) = schema.as_object() else {
        return;
    };
    let what = description(schema);

    if let Some(kind) = obj.get(PLUGIN_KIND_KEY).and_then(Value::as_str) {
        check_plugin(root, schema, kind, value, path, out);
        return;
    }
    for key in ["oneOf", "anyOf"] {
        if let Some(branches) = obj.get(key).and_then(Value::as_array) {
            check_alternatives(root, branches, value, path, &what, out);
            return;
        }
    }
    if let Some(t) = obj.get("type")
        && !type_matches(t, value)
    {
        out.push(Issue::new(
            path.clone(),
            format!("expected {}{}, found {}", type_words(t), what, found(value)),
        ));
        return;
    }
    if let Some(c) = obj.get("const")
        && c != value
    {
        out.push(Issue::new(path.clone(), format!("expected {c}, found {value}")));
    }
    if let Some(e) = obj.get("enum").and_then(Value::as_array)
        && !e.contains(value)
    {
        let names: Vec<String> = e.iter().map(|v| v.to_string()).collect();
        out.push(Issue::new(path.clone(), format!("expected one of {}, found {value}", names.join(", "))));
    }
    if let Some(x) = value.as_f64() {
        let bound = |k: &str| obj.get(k).and_then(Value::as_f64);
        if let Some(m) = bound("exclusiveMinimum").filter(|&m| x <= m) {
            out.push(Issue::new(path.clone(), format!("must be > {m}{what}, found {x}")));
        }
        if let Some(m) = bound("minimum").filter(|&m| x < m) {
            out.push(Issue::new(path.clone(), format!("must be ≥ {m}{what}, found {x}")));
        }
        if let Some(m) = bound("maximum").filter(|&m| x > m) {
            out.push(Issue::new(path.clone(), format!("must be ≤ {m}{what}, found {x}")));
        }
    }
    match value {
        Value::Object(map) => {
            let props = obj.get("properties").and_then(Value::as_object);
            let closed = obj.get("additionalProperties") == Some(&Value::Bool(false));
            for (k, v) in map {
                match props.and_then(|p| p.get(k)) {
                    Some(s) => check(root, s, v, &path.key(k), out),
                    None if closed => {
                        let known: Vec<&str> =
                            props.map(|p| p.keys().map(String::as_str).collect()).unwrap_or_default();
                        out.push(Issue::new(
                            path.key(k),
                            format!("unknown key `{k}`; expected one of: {}", known.join(", ")),
                        ));
                    }
                    None => {}
                }
            }
            if let Some(req) = obj.get("required").and_then(Value::as_array) {
                for r in req.iter().filter_map(Value::as_str) {
                    if !map.contains_key(r) {
                        let d = props
                            .and_then(|p| p.get(r))
                            .map(|s| description(resolve(root, s)))
                            .unwrap_or_default();
                        out.push(Issue::new(path.clone(), format!("missing key `{r}`{d}")));
                    }
                }
            }
        }
        Value::Array(items) => {
            let n = items.len() as u64;
            if let Some(m) = obj.get("minItems").and_then(Value::as_u64).filter(|&m| n < m) {
                out.push(Issue::new(path.clone(), format!("expected at least {m} items{what}, found {n}")));
            }
            if let Some(m) = obj.get("maxItems").and_then(Value::as_u64).filter(|&m| n > m) {
                out.push(Issue::new(path.clone(), format!("expected at most {m} items{what}, found {n}")));
            }
            if let Some(s) = obj.get("items") {
                for (i, v) in items.iter().enumerate() {
                    check(root, s, v, &path.index(i), out);
                }
            }
        }
        _ => {}
    }
}

fn check_plugin(
    root: &Value,
    schema: &Value,
    kind: &str,
    value: &Value,
    path: &KeyPath,
    out: &mut Vec<Issue>,
) {
    let known = known_names(kind).join(", ");
    let Some(map) = value.as_object() else {
        out.push(Issue::new(
            path.clone(),
            format!(
                "expected a table selecting a {kind} with `type` (one of: {known}), found {}",
                found(value)
            ),
        ));
        return;
    };
    let Some(t) = map.get("type") else {
        out.push(Issue::new(path.clone(), format!("missing key `type`: which {kind} (one of: {known})")));
        return;
    };
    let Some(name) = t.as_str() else {
        out.push(Issue::new(
            path.key("type"),
            format!("expected a string naming a {kind} (one of: {known}), found {}", found(t)),
        ));
        return;
    };
    let branch = schema.get("oneOf").and_then(Value::as_array).and_then(|bs| {
        bs.iter().find(|b| {
            resolve(root, b).pointer("/properties/type/const").and_then(Value::as_str) == Some(name)
        })
    });
    match branch {
        Some(b) => check(root, b, value, path, out),
        None => {
            out.push(Issue::new(path.key("type"), format!("unknown {kind} type `{name}`; known: {known}")))
        }
    }
}

fn check_alternatives(
    root: &Value,
    branches: &[Value],
    value: &Value,
    path: &KeyPath,
    what: &str,
    out: &mut Vec<Issue>,
) {
    let mut best: Option<Vec<Issue>> = None;
    // What each branch expected, where it refused the value itself (its type or constant).
    let mut expected: Vec<Option<String>> = Vec::new();
    for b in branches {
        let mut issues = Vec::new();
        check(root, b, value, path, &mut issues);
        if issues.is_empty() {
            return;
        }
        // A `null` branch (an optional key) is no alternative to name for a value given.
        if resolve(root, b).get("type").and_then(Value::as_str) != Some("null") {
            expected.push(match issues.as_slice() {
                [i] if i.path == *path => i
                    .message
                    .strip_prefix("expected ")
                    .and_then(|m| m.rsplit_once(", found "))
                    .map(|(e, _)| e.to_string()),
                _ => None,
            });
        }
        if best.as_ref().is_none_or(|x| issues.len() < x.len()) {
            best = Some(issues);
        }
    }
    // Each alternative refused the value's very type or name: say every one that would do
    // (`[t_from, t_to]` or "each-in-zone"), not only the first.
    if expected.len() > 1 && expected.iter().all(Option::is_some) {
        let all: Vec<String> = expected.into_iter().flatten().collect();
        out.push(Issue::new(path.clone(), format!("expected {}, found {}", all.join(" or "), found(value))));
        return;
    }
    let consts: Vec<String> = branches
        .iter()
        .filter_map(|b| {
            let b = resolve(root, b);
            b.get("const").map(|c| c.to_string()).or_else(|| b.get("enum").map(|e| e.to_string()))
        })
        .collect();
    if consts.len() == branches.len() && !consts.is_empty() {
        out.push(Issue::new(
            path.clone(),
            format!("expected one of {}{what}, found {value}", consts.join(", ")),
        ));
    } else if let Some(b) = best {
        out.extend(b);
    }
}

fn resolve<'a>(root: &'a Value, schema: &'a Value) -> &'a Value {
    let mut s = schema;
    for _ in 0..32 {
        match s.get("$ref").and_then(Value::as_str).and_then(|r| r.strip_prefix('#')) {
            Some(pointer) => match root.pointer(pointer) {
                Some(t) => s = t,
                None => return s,
            },
            None => return s,
        }
    }
    s
}

fn description(schema: &Value) -> String {
    // The first clause of the description: what the key is and its unit.
    match schema.get("description").and_then(Value::as_str) {
        Some(d) => {
            let d = d.replace('\n', " ");
            let end = d.find("; ").or_else(|| d.find(". ")).unwrap_or(d.len());
            format!(" ({})", d[..end].trim_end_matches('.'))
        }
        None => String::new(),
    }
}

fn type_matches(t: &Value, v: &Value) -> bool {
    let one = |name: &str| match name {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "integer" => v.is_i64() || v.is_u64(),
        "number" => v.is_number(),
        "string" => v.is_string(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        _ => true,
    };
    match t {
        Value::String(s) => one(s),
        Value::Array(ts) => ts.iter().filter_map(Value::as_str).any(one),
        _ => true,
    }
}

fn type_words(t: &Value) -> String {
    let word = |s: &str| match s {
        "integer" => "an integer",
        "number" => "a number",
        "string" => "a string",
        "boolean" => "true or false",
        "array" => "an array",
        "object" => "a table",
        "null" => "nothing",
        _ => "a value",
    };
    match t {
        Value::String(s) => word(s).to_string(),
        Value::Array(ts) => ts
            .iter()
            .filter_map(Value::as_str)
            .filter(|s| *s != "null")
            .map(word)
            .collect::<Vec<_>>()
            .join(" or "),
        _ => "a value".into(),
    }
}

fn found(v: &Value) -> String {
    match v {
        Value::Null => "nothing".into(),
        Value::Bool(b) => format!("boolean {b}"),
        Value::Number(n) => format!("number {n}"),
        Value::String(s) => format!("string \"{s}\""),
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "a table".into(),
    }
}
