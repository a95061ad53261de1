//! JSON reading with errors that name the file, the line and the field:
//! reads capped in size, a UTF-8 byte-order mark accepted, text after the
//! document refused, and serde's terse messages ("expected value",
//! "trailing characters") completed with what the schema expects there.

use std::io::Read;
use std::path::Path;

use schemars::JsonSchema;
use serde::de::DeserializeOwned;
use serde_json::Value;

use super::IoError;
use crate::model::ranges::{alternatives, resolve};

/// Largest mission or vehicle file read, bytes (real ones are a few kB).
pub const MAX_JSON_BYTES: u64 = 16 << 20;
/// Largest current grid file read, bytes.
pub const MAX_GRID_BYTES: u64 = 512 << 20;

/// Reads the text file at `path`, refusing more than `cap` bytes (a path to
/// `/dev/zero` or a huge file fails fast instead of filling memory) and
/// text that is not UTF-8.
pub fn read_text(path: &Path, cap: u64) -> Result<String, IoError> {
    let file = path.display().to_string();
    let fail = |source| IoError::Read {
        file: file.clone(),
        source,
    };
    if path.is_dir() {
        return Err(fail(std::io::Error::other("is a folder, not a file")));
    }
    let f = std::fs::File::open(path).map_err(fail)?;
    // A regular file's size refuses it before any byte is read; `take`
    // still bounds what a pipe or device gives.
    if let Ok(m) = f.metadata()
        && m.is_file()
        && m.len() > cap
    {
        return Err(fail(too_large(cap)));
    }
    let mut bytes = Vec::new();
    f.take(cap + 1).read_to_end(&mut bytes).map_err(fail)?;
    if bytes.len() as u64 > cap {
        return Err(fail(too_large(cap)));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        IoError::Parse {
            file: file.clone(),
            line,
            column: 0,
            path: String::new(),
            message: "not UTF-8 text".into(),
        }
    })
}

/// Why a file past `cap` bytes is not read.
fn too_large(cap: u64) -> std::io::Error {
    std::io::Error::other(format!(
        "larger than {} MiB: not an input glider-plan reads",
        cap >> 20
    ))
}

/// Deserializes a JSON array of at most `max` items, refusing it as soon
/// as it runs past (a hostile file listing 10^7 items fails before they
/// are all held); for `#[serde(deserialize_with)]` wrappers.
pub fn at_most<'de, D, T>(d: D, max: usize) -> Result<Vec<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    struct Bounded<T>(usize, std::marker::PhantomData<T>);
    impl<'de, T: serde::Deserialize<'de>> serde::de::Visitor<'de> for Bounded<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "an array of at most {} items", self.0)
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut a: A) -> Result<Vec<T>, A::Error> {
            use serde::de::Error as _;
            let mut out = Vec::with_capacity(a.size_hint().unwrap_or(0).min(self.0).min(1024));
            while let Some(x) = a.next_element()? {
                if out.len() == self.0 {
                    return Err(A::Error::custom(format!(
                        "more than {} items, more than glider-plan ever writes here",
                        self.0
                    )));
                }
                out.push(x);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(Bounded(max, std::marker::PhantomData))
}

/// `text` without a leading UTF-8 byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Parses `text` (read from `file`) into `T`. A syntax or type error names
/// the JSON path and the line serde stopped at; text after the document is
/// an error. (For a type with a schema, [`parse_explained`] also says what
/// the field expects.)
pub fn parse<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, IoError> {
    parse_with(text, file, |_| None)
}

/// As [`parse`], with what `T`'s schema expects at the failing field.
pub fn parse_explained<T: DeserializeOwned + JsonSchema>(
    text: &str,
    file: &str,
) -> Result<T, IoError> {
    parse_with(text, file, |path| {
        expected_at(schemars::schema_for!(T).as_value(), path)
    })
}

fn parse_with<T: DeserializeOwned>(
    text: &str,
    file: &str,
    expected: impl Fn(&str) -> Option<String>,
) -> Result<T, IoError> {
    let text = strip_bom(text);
    let mut de = serde_json::Deserializer::from_str(text);
    let v = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let inner = e.into_inner();
        let message = explain(&inner, &path, text, &expected);
        IoError::Parse {
            file: file.to_string(),
            line: inner.line(),
            column: inner.column(),
            path,
            message,
        }
    })?;
    de.end().map_err(|e| IoError::Parse {
        file: file.to_string(),
        line: e.line(),
        column: e.column(),
        path: String::new(),
        message: "text after the end of the JSON document".into(),
    })?;
    Ok(v)
}

/// serde_json appends " at line L column C"; the error carries those apart.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// serde's message, said plainly, with what the schema expects at `path`.
fn explain(
    e: &serde_json::Error,
    path: &str,
    text: &str,
    expected: &dyn Fn(&str) -> Option<String>,
) -> String {
    let raw = strip_position(&e.to_string());
    if raw.starts_with("unknown field")
        || raw.starts_with("missing field")
        || raw.starts_with("duplicate field")
    {
        return raw;
    }
    let plain = match raw.as_str() {
        _ if text.trim().is_empty() => "the file is empty".to_string(),
        "expected value" => what_is_at(text, e.line(), e.column()),
        "trailing characters" => "more than this field holds".into(),
        "EOF while parsing a value" | "EOF while parsing an object" => {
            "the file ends inside the document".into()
        }
        _ => raw,
    };
    match expected(path) {
        Some(want) => format!("{plain}; expected {want}"),
        None => plain,
    }
}

/// Why the token at `line`:`column` (1-based, serde's position just past
/// where it stopped) is no value here.
fn what_is_at(text: &str, line: usize, column: usize) -> String {
    let rest = text
        .lines()
        .nth(line.saturating_sub(1))
        .and_then(|l| l.get(column.saturating_sub(1)..))
        .unwrap_or("")
        .trim_start();
    let rest_lower = rest.to_ascii_lowercase();
    if rest.starts_with("null") {
        "null is not allowed here".into()
    } else if ["nan", "inf", "-inf", "+inf"]
        .iter()
        .any(|t| rest_lower.starts_with(t))
    {
        "NaN and Infinity are not JSON numbers".into()
    } else if rest.starts_with('}') {
        "the object is empty or ends too soon".into()
    } else if rest.is_empty() || rest.starts_with([',', ']']) {
        "a value is missing here".into()
    } else {
        "not a JSON value here".into()
    }
}

/// Splits a serde path `a.b[2].c` into keys and indices.
fn segments(path: &str) -> Vec<Result<String, usize>> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if !key.is_empty() {
            out.push(Ok(key.to_string()));
        }
        for idx in rest.split('[') {
            if let Ok(i) = idx.trim_end_matches(']').parse() {
                out.push(Err(i));
            }
        }
    }
    out
}

/// What the schema expects at `path`, in words.
fn expected_at(root: &Value, path: &str) -> Option<String> {
    let mut cur = vec![root];
    for seg in segments(path) {
        let mut next = Vec::new();
        for s in cur.iter().flat_map(|s| alternatives(root, s)) {
            let child = match &seg {
                Ok(k) => s.get("properties").and_then(|p| p.get(k.as_str())),
                Err(i) => s
                    .get("prefixItems")
                    .and_then(|p| p.get(*i))
                    .or_else(|| s.get("items")),
            };
            next.extend(child);
        }
        if next.is_empty() {
            return None;
        }
        cur = next;
    }
    let words: Vec<String> = cur
        .iter()
        .flat_map(|s| alternatives(root, s))
        .map(|s| describe(root, s))
        .collect();
    (!words.is_empty()).then(|| words.join(" or "))
}

fn type_word(t: &str) -> &'static str {
    match t {
        "number" => "a number",
        "integer" => "a whole number",
        "string" => "a string",
        "boolean" => "true or false",
        "array" => "an array",
        "object" => "an object",
        "null" => "null",
        _ => "a value",
    }
}

/// One schema alternative in words.
fn describe(root: &Value, s: &Value) -> String {
    let s = resolve(root, s);
    if let Some(v) = s.get("const") {
        return v.to_string();
    }
    if let Some(e) = s.get("enum").and_then(Value::as_array) {
        let vals: Vec<String> = e.iter().map(Value::to_string).collect();
        return format!("one of {}", vals.join(", "));
    }
    let types: Vec<&str> = match s.get("type") {
        Some(Value::String(t)) => vec![t.as_str()],
        Some(Value::Array(a)) => a.iter().filter_map(Value::as_str).collect(),
        _ => vec![],
    };
    let props = s.get("properties").and_then(Value::as_object);
    let required: Vec<&str> = s
        .get("required")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let mut words = Vec::new();
    for t in &types {
        let w = match *t {
            "object" => match props {
                // An enum variant: an object with exactly this key.
                Some(p) if p.len() == 1 && required.len() == 1 => {
                    format!("an object {{\"{}\": ...}}", required[0])
                }
                Some(p) if !p.is_empty() => {
                    let keys: Vec<&str> = p.keys().map(String::as_str).collect();
                    format!("an object with fields {}", keys.join(", "))
                }
                _ => "an object".into(),
            },
            "array" => {
                let item = s
                    .get("items")
                    .map(|i| describe(root, i))
                    .unwrap_or_else(|| "value".into());
                let item = item.trim_start_matches("a ").trim_start_matches("an ");
                match (
                    s.get("minItems").and_then(Value::as_u64),
                    s.get("maxItems").and_then(Value::as_u64),
                ) {
                    (Some(a), Some(b)) if a == b => format!("an array of {a} {item}s"),
                    (Some(a), _) if a > 0 => format!("an array of at least {a} {item}s"),
                    _ => format!("an array of {item}s"),
                }
            }
            t => type_word(t).to_string(),
        };
        words.push(w);
    }
    if words.is_empty() {
        "a value".into()
    } else {
        words.join(" or ")
    }
}

/// Line (1-based) where the value at JSON path `target` starts in `text`
/// (paths as `a.b[2].c`), or `None` if the path is absent.
pub fn line_of_path(text: &str, target: &str) -> Option<usize> {
    let mut s = Scanner {
        b: text.as_bytes(),
        i: 0,
        line: 1,
        target,
        found: None,
    };
    s.value(&mut String::new());
    s.found
}

struct Scanner<'a> {
    b: &'a [u8],
    i: usize,
    line: usize,
    target: &'a str,
    found: Option<usize>,
}

impl Scanner<'_> {
    fn ws(&mut self) {
        while let Some(&c) = self.b.get(self.i) {
            match c {
                b'\n' => {
                    self.line += 1;
                    self.i += 1;
                }
                b' ' | b'\t' | b'\r' => self.i += 1,
                _ => break,
            }
        }
    }

    fn string(&mut self) -> Option<String> {
        // At the opening quote.
        self.i += 1;
        let start = self.i;
        while let Some(&c) = self.b.get(self.i) {
            match c {
                b'\\' => self.i += 2,
                b'"' => {
                    let s = String::from_utf8_lossy(&self.b[start..self.i]).into_owned();
                    self.i += 1;
                    return Some(s);
                }
                b'\n' => {
                    self.line += 1;
                    self.i += 1;
                }
                _ => self.i += 1,
            }
        }
        None
    }

    /// Scans one value at `path`; returns false on malformed input or once found.
    fn value(&mut self, path: &mut String) -> bool {
        self.ws();
        if self.found.is_some() {
            return false;
        }
        if path == self.target {
            self.found = Some(self.line);
            return false;
        }
        match self.b.get(self.i) {
            Some(b'{') => {
                self.i += 1;
                loop {
                    self.ws();
                    match self.b.get(self.i) {
                        Some(b'}') => {
                            self.i += 1;
                            return true;
                        }
                        Some(b',') => self.i += 1,
                        Some(b'"') => {
                            let key_line = self.line;
                            let Some(key) = self.string() else {
                                return false;
                            };
                            self.ws();
                            if self.b.get(self.i) != Some(&b':') {
                                return false;
                            }
                            self.i += 1;
                            let len = path.len();
                            if !path.is_empty() {
                                path.push('.');
                            }
                            path.push_str(&key);
                            if path == self.target {
                                self.found = Some(key_line);
                                return false;
                            }
                            let ok = self.value(path);
                            path.truncate(len);
                            if !ok {
                                return false;
                            }
                        }
                        _ => return false,
                    }
                }
            }
            Some(b'[') => {
                self.i += 1;
                let mut k = 0;
                loop {
                    self.ws();
                    match self.b.get(self.i) {
                        Some(b']') => {
                            self.i += 1;
                            return true;
                        }
                        Some(b',') => self.i += 1,
                        Some(_) => {
                            let len = path.len();
                            path.push_str(&format!("[{k}]"));
                            k += 1;
                            let ok = self.value(path);
                            path.truncate(len);
                            if !ok {
                                return false;
                            }
                        }
                        None => return false,
                    }
                }
            }
            Some(b'"') => self.string().is_some(),
            Some(_) => {
                while let Some(&c) = self.b.get(self.i) {
                    if matches!(c, b',' | b'}' | b']' | b' ' | b'\n' | b'\t' | b'\r') {
                        break;
                    }
                    self.i += 1;
                }
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_paths() {
        let t = "{\n \"a\": {\n  \"b\": [1,\n 2, {\"c\": 3}]\n },\n \"d\": true\n}";
        assert_eq!(line_of_path(t, "a"), Some(2));
        assert_eq!(line_of_path(t, "a.b"), Some(3));
        assert_eq!(line_of_path(t, "a.b[1]"), Some(4));
        assert_eq!(line_of_path(t, "a.b[2].c"), Some(4));
        assert_eq!(line_of_path(t, "d"), Some(6));
        assert_eq!(line_of_path(t, "e"), None);
    }
}
