//! Loading RON files (vehicles, scenarios) with errors that name the file, the field and the
//! line, and `PATH=VALUE` overrides for sweeps.

use std::path::{Path, PathBuf};

use ron::extensions::Extensions;
use serde::{Serialize, de::DeserializeOwned};

use crate::model::{SpecError, VehicleModel, VehicleSpec, physical_limits};

/// Why a file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("{path}: cannot read the file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not valid RON for this kind of file (syntax, a missing or unknown field,
    /// a value of the wrong type).
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser says.
        message: String,
    },
    /// The file parses but a value is physically invalid.
    #[error("{path}{}: field `{field}`: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted path of the field.
        field: String,
        /// 1-based line of the field where it could be found in the text.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A `PATH=VALUE` override could not be applied.
    #[error("{path}: override `{spec}`: {message}")]
    Override {
        /// The file it was applied to.
        path: PathBuf,
        /// The override as given.
        spec: String,
        /// What is wrong.
        message: String,
    },
}

impl FileError {
    /// An [`FileError::Invalid`] for `field` of the file at `path` whose text is `text`.
    pub fn invalid(path: &Path, text: &str, error: SpecError) -> Self {
        FileError::Invalid {
            path: path.to_path_buf(),
            line: line_of_field(text, &error.field),
            field: error.field,
            message: error.message,
        }
    }
}

/// RON options used for every file: `Some(..)` may be left out, and a newtype enum variant
/// holding a struct is written `Variant(field: ..)`.
pub fn ron_options() -> ron::Options {
    ron::Options::default()
        .with_default_extension(Extensions::IMPLICIT_SOME | Extensions::UNWRAP_VARIANT_NEWTYPES)
}

/// Reads a file to a string; text that is not UTF-8 is a parse error at the line and column
/// of its first bad byte.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        FileError::Parse {
            path: path.to_path_buf(),
            line: good.iter().filter(|&&b| b == b'\n').count() + 1,
            column: String::from_utf8_lossy(&good[line_start..]).chars().count() + 1,
            message: "the file is not valid UTF-8 text".into(),
        }
    })
}

/// Parses RON text into `T` (errors name the line and column).
fn parse<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, FileError> {
    ron_options().from_str(text).map_err(|e| FileError::Parse {
        path: path.to_path_buf(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    })
}

/// Parses RON text into `T`, then applies `overrides` (`a.b[2]=value`, value as JSON or a bare
/// string) to one JSON copy of it. A value that the type refuses is blamed on the last
/// override that wrote it, alone; one no override wrote is the file's own (a NaN or inf, which
/// JSON cannot hold), reported at its field and line.
pub fn parse_with_overrides<T: DeserializeOwned + Serialize>(
    path: &Path,
    text: &str,
    overrides: &[String],
) -> Result<T, FileError> {
    let value: T = parse(path, text)?;
    if overrides.is_empty() {
        return Ok(value);
    }
    apply_overrides(path, text, value, overrides)
}

/// Applies `overrides` to `value`, parsed from `text` ([`parse_with_overrides`]).
pub fn apply_overrides<T: DeserializeOwned + Serialize>(
    path: &Path,
    text: &str,
    value: T,
    overrides: &[String],
) -> Result<T, FileError> {
    let err = |spec: &str, message: String| FileError::Override {
        path: path.to_path_buf(),
        spec: spec.to_string(),
        message,
    };
    let mut json = serde_json::to_value(&value).map_err(|e| err("", e.to_string()))?;
    drop(value);
    for spec in overrides {
        apply_override(&mut json, spec).map_err(|m| err(spec, m))?;
    }
    serde_path_to_error::deserialize(&json).map_err(|e| {
        let field = e.path().to_string();
        let at = path_segments(&field);
        let culprit = overrides.iter().rev().find(|o| {
            let written = path_segments(o.split_once('=').map_or("", |(p, _)| p.trim()));
            at.starts_with(&written) || written.starts_with(&at)
        });
        match culprit {
            Some(spec) => {
                let hint = variant_hint(&json, &field).unwrap_or_default();
                err(spec, format!("field `{field}`: {}{hint}", e.inner()))
            }
            None => FileError::Invalid {
                path: path.to_path_buf(),
                line: line_of_field(text, &field),
                field,
                message: "not a finite number (NaN or inf)".into(),
            },
        }
    })
}

/// When the value at `field` of `json` is one of several kinds written `Kind(…)` in the file
/// (an enum: `{"Kind": {…}}` in the tree) and an override added a field beside the kind, how
/// to reach the kind's own fields: through its name, `actuators[0].Thruster.diameter`.
fn variant_hint(json: &serde_json::Value, field: &str) -> Option<String> {
    let node = path_segments(field)
        .iter()
        .try_fold(json, |node, seg| match node {
            serde_json::Value::Array(items) => items.get(seg.parse::<usize>().ok()?),
            other => other.get(seg),
        })?
        .as_object()?;
    let is_kind = |k: &String, v: &serde_json::Value| {
        k.starts_with(|c: char| c.is_ascii_uppercase()) && (v.is_object() || v.is_array())
    };
    let (kind, _) = node.iter().find(|(k, v)| is_kind(k, v))?;
    let added = node.keys().find(|k| *k != kind)?;
    Some(format!(
        " (`{field}` is a `{kind}(…)`: its fields are set through its kind, `{field}.{kind}.{added}`)"
    ))
}

/// Splits `a.b[2].c` into `["a", "b", "2", "c"]`.
fn path_segments(path: &str) -> Vec<String> {
    path.replace('[', ".")
        .replace(']', "")
        .split('.')
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// Sets the value at a dotted path of a JSON tree from `PATH=VALUE`.
pub fn apply_override(root: &mut serde_json::Value, spec: &str) -> Result<(), String> {
    let (path, raw) = spec.split_once('=').ok_or("expected PATH=VALUE")?;
    let new: serde_json::Value = serde_json::from_str(raw.trim())
        .unwrap_or_else(|_| serde_json::Value::String(raw.trim().to_string()));
    let mut node = root;
    let segments = path_segments(path.trim());
    for (k, seg) in segments.iter().enumerate() {
        node = match node {
            serde_json::Value::Object(map) => {
                // a new last key is added (a map entry: `inputs[0].commands.rudder`); the
                // file's type then says whether it may be there
                if k + 1 < segments.len() && !map.contains_key(seg) {
                    let known: Vec<String> = map.keys().cloned().collect();
                    return Err(format!(
                        "no field `{seg}` here (fields: {})",
                        known.join(", ")
                    ));
                }
                map.entry(seg.clone()).or_insert(serde_json::Value::Null)
            }
            serde_json::Value::Array(items) => {
                let len = items.len();
                let i: usize = seg
                    .parse()
                    .map_err(|_| format!("`{seg}` is not an index into a list"))?;
                items
                    .get_mut(i)
                    .ok_or_else(|| format!("index {i} is out of range (length {len})"))?
            }
            other => return Err(format!("`{seg}`: {other} has no fields")),
        };
    }
    *node = new;
    Ok(())
}

/// 1-based line where the dotted `field` path is written in RON `text`, found by looking for
/// each segment (`name:`, `"name":` or `Name(`) after the previous one, and for an index `[n]`
/// the n-th element of the list that follows. `None` when not written there.
pub fn line_of_field(text: &str, field: &str) -> Option<usize> {
    let mut at = 0;
    for seg in path_segments(field) {
        at += match seg.parse::<usize>() {
            Ok(n) => find_element(&text[at..], n)?,
            Err(_) => find_key(&text[at..], &seg)?,
        };
    }
    Some(text[..at].matches('\n').count() + 1)
}

/// Offset of the n-th element of the first list or tuple in `text` (strings and `//` comments
/// skipped).
fn find_element(text: &str, n: usize) -> Option<usize> {
    let open = text.find(['[', '('])?;
    let (mut depth, mut count, mut chars) =
        (0usize, 0usize, text[open..].char_indices().peekable());
    let mut in_string = false;
    while let Some((i, c)) = chars.next() {
        if in_string {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => in_string = false,
                _ => {}
            }
            continue;
        }
        if c == '/' && chars.peek().is_some_and(|(_, c)| *c == '/') {
            while chars.next_if(|(_, c)| *c != '\n').is_some() {}
            continue;
        }
        let closing = matches!(c, ']' | ')' | '}');
        if depth == 1 && count == n && !c.is_whitespace() && c != ',' && !closing {
            return Some(open + i);
        }
        match c {
            '"' => in_string = true,
            '[' | '(' | '{' => depth += 1,
            ']' | ')' | '}' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    return None;
                }
            }
            ',' if depth == 1 => count += 1,
            _ => {}
        }
    }
    None
}

fn find_key(text: &str, key: &str) -> Option<usize> {
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut from = 0;
    while let Some(i) = text[from..].find(key) {
        let start = from + i;
        let end = start + key.len();
        let before_ok = text[..start]
            .chars()
            .next_back()
            .is_none_or(|c| !is_ident(c));
        let after = text[end..].trim_start();
        let after = after.strip_prefix('"').unwrap_or(after).trim_start();
        // a word in a `//` comment is not a key
        let line_start = text[..start].rfind('\n').map_or(0, |k| k + 1);
        let in_comment = text[line_start..start].contains("//");
        if before_ok && !in_comment && (after.starts_with(':') || after.starts_with('(')) {
            return Some(start);
        }
        from = end;
    }
    None
}

/// Loads, overrides and validates a vehicle file.
pub fn load_vehicle(path: &Path, overrides: &[String]) -> Result<VehicleModel, FileError> {
    let text = read_text(path)?;
    vehicle_from_str(path, &text, overrides)
}

/// Parses, overrides and validates vehicle text (`path` is only used in errors).
pub fn vehicle_from_str(
    path: &Path,
    text: &str,
    overrides: &[String],
) -> Result<VehicleModel, FileError> {
    let file: VehicleSpec = parse(path, text)?;
    vehicle_with_overrides(path, text, file, overrides)
}

/// The vehicle `file` (read from `path`, its text `text` for the lines of errors; `""` where
/// there is none, as for a spec a model already holds) with `overrides` applied, built: what a
/// training environment's domain randomisation draws an episode's vehicle with, without
/// reading the file again. `neutral: true` is a claim about the file's own numbers: checked on
/// them, and dropped when an override changes B or m (a sweep over the buoyancy makes no such
/// claim).
pub fn vehicle_with_overrides(
    path: &Path,
    text: &str,
    file: VehicleSpec,
    overrides: &[String],
) -> Result<VehicleModel, FileError> {
    let invalid = |e| FileError::invalid(path, text, e);
    if overrides.is_empty() {
        return VehicleModel::new(file).map_err(invalid);
    }
    physical_limits::check_neutral(&file).map_err(invalid)?;
    let (b, m) = (file.buoyancy.force, file.rigid_body.mass);
    let mut spec = apply_overrides(path, text, file, overrides)?;
    if (spec.buoyancy.force, spec.rigid_body.mass) != (b, m) {
        spec.buoyancy.neutral = false;
    }
    VehicleModel::new(spec).map_err(invalid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_word_in_a_comment_is_not_a_key() {
        let text = "Vehicle(\n  // its fins are actuators (see below)\n  actuators: [\n    A(x: 1),\n    B(x: 2),\n  ],\n)";
        assert_eq!(line_of_field(text, "actuators[1].B.x"), Some(5));
    }

    #[test]
    fn finds_the_line_of_a_nested_field() {
        let text = "Vehicle(\n  name: \"x\",\n  rigid_body: (\n    mass: -1.0,\n  ),\n  buoyancy: (force: 1, mass: 2),\n)";
        assert_eq!(line_of_field(text, "rigid_body.mass"), Some(4));
        assert_eq!(line_of_field(text, "buoyancy.force"), Some(6));
        assert_eq!(line_of_field(text, "rigid_body.r_g[2]"), None);
    }

    #[test]
    fn finds_the_line_of_a_list_element() {
        let text = "V(\n  actuators: [\n    // a comment, with a comma\n    A(name: \"a,b\"),\n    B(\n      d: (1, 2,\n        3),\n    ),\n  ],\n  m: {\"k\": 1},\n)";
        assert_eq!(line_of_field(text, "actuators[0]"), Some(4));
        assert_eq!(line_of_field(text, "actuators[1].B.d"), Some(6));
        assert_eq!(line_of_field(text, "actuators[1].B.d[2]"), Some(7));
        assert_eq!(line_of_field(text, "actuators[2]"), None);
        assert_eq!(line_of_field(text, "m.k"), Some(10));
    }

    #[test]
    fn an_override_of_a_field_a_type_does_not_have_is_refused_by_the_type() {
        let text = "Vehicle(name: \"x\", rigid_body: (mass: 1.0, r_g: (0, 0, 0), inertia: (1, 1, 1)), buoyancy: (force: 1.0, r_b: (0, 0, 0)), hydrodynamics: Physical(added_mass: []), hull: (length: 1.0, diameter: 0.1))";
        let err = parse_with_overrides::<VehicleSpec>(
            Path::new("v.ron"),
            text,
            &["rigid_body.masss=2".into()],
        )
        .expect_err("no such field");
        assert!(err.to_string().contains("masss"), "{err}");
    }

    #[test]
    fn overrides_set_nested_values_and_reject_unknown_fields() {
        let mut v = serde_json::json!({"a": {"b": [1.0, 2.0]}, "s": "x"});
        apply_override(&mut v, "a.b[1]=5.5").expect("valid override");
        apply_override(&mut v, "s=hello").expect("bare string");
        assert_eq!(v, serde_json::json!({"a": {"b": [1.0, 5.5]}, "s": "hello"}));
        // a new last key is added (a map entry); whether the type allows it is the parser's
        apply_override(&mut v, "a.c=1").expect("new key");
        assert_eq!(v["a"]["c"], serde_json::json!(1));
        assert!(
            apply_override(&mut v, "x.c=1")
                .expect_err("unknown")
                .contains("no field `x`")
        );
        assert!(
            apply_override(&mut v, "a.b[7]=1")
                .expect_err("range")
                .contains("out of range")
        );
        assert!(apply_override(&mut v, "nothing").is_err());
    }

    /// A field of a `Kind(…)` value set beside the kind, not through it, is refused with the
    /// path that reaches it; through the kind it is set.
    #[test]
    fn an_override_beside_a_kind_names_the_path_through_it() {
        let remus = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../assets/vehicles/remus100.ron");
        let beside = ["actuators[0].diameter=0.15".to_string()];
        let message = load_vehicle(&remus, &beside)
            .expect_err("beside")
            .to_string();
        assert!(
            message.contains("`actuators[0]` is a `Thruster(…)`: its fields are set through its kind, `actuators[0].Thruster.diameter`"),
            "{message}"
        );
        let through = ["actuators[0].Thruster.diameter=0.15".to_string()];
        load_vehicle(&remus, &through).expect("through the kind");
    }
}
