//! Errors of the data files: always the file, and the line where one is known.

use std::fmt;

/// A problem in a soil or vehicle file.
#[derive(Debug, Clone, PartialEq)]
pub struct DataError {
    /// The file (or `<built-in soils>` for the compiled-in copy).
    pub file: String,
    /// 1-based line of the offending value, when known.
    pub line: Option<usize>,
    /// What is wrong, naming the record and the field.
    pub message: String,
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{}: {}", self.file, line, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for DataError {}

impl DataError {
    /// From a TOML parse/deserialise error, whose span gives the line.
    pub fn from_toml(file: &str, text: &str, err: &toml::de::Error) -> DataError {
        let line = err.span().map(|s| super::line_of(text, s.start));
        // toml's own message repeats the location and quotes the source; keep its first line,
        // and name the key of the offending line (toml's type errors do not).
        let msg = err.message().lines().next().unwrap_or("invalid TOML").to_string();
        let key = line
            .and_then(|l| text.lines().nth(l - 1))
            .and_then(|l| l.split_once('='))
            .map(|(k, _)| k.trim())
            .filter(|k| !k.is_empty() && !k.starts_with('[') && !k.contains(' '));
        let message = match key {
            Some(k) if !msg.contains(k) => format!("field {k}: {msg}"),
            _ => msg,
        };
        DataError {
            file: file.to_string(),
            line,
            message,
        }
    }
}
