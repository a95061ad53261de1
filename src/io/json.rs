//! JSON reading with errors that name the file, the line and the field.

use serde::de::DeserializeOwned;

use super::IoError;

/// Parses `text` (read from `file`) into `T`. A syntax or type error names
/// the JSON path and the line serde stopped at.
pub fn parse<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, IoError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        IoError::Parse {
            file: file.to_string(),
            line: inner.line(),
            column: inner.column(),
            path: if path == "." { String::new() } else { path },
            message: strip_position(&inner.to_string()),
        }
    })
}

/// serde_json appends " at line L column C"; the error carries those apart.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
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
