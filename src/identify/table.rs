//! The CSV inputs of identification: a header row, then one row per sample in the order it
//! was acquired. Every error names the file, the line and the field.

use std::path::Path;

use anyhow::{Context, bail};

/// A CSV file read whole: its header and its rows with their line numbers.
pub struct Table {
    /// The file, as the user named it.
    pub file: String,
    header: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Reads `path`.
    pub fn read(path: &Path) -> anyhow::Result<Table> {
        let text = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        Table::parse(&path.display().to_string(), &text)
    }

    /// Parses the CSV `bytes` of `file`.
    pub fn parse(file: &str, bytes: &[u8]) -> anyhow::Result<Table> {
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .flexible(false)
            .from_reader(bytes);
        let header: Vec<String> = rdr
            .headers()
            .map_err(|e| anyhow::anyhow!("{file}: {}", csv_error(&e)))?
            .iter()
            .map(str::to_string)
            .collect();
        if header.iter().all(String::is_empty) {
            bail!("{file}: empty file (a header row and data rows are needed)");
        }
        let mut rows = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| anyhow::anyhow!("{file}: {}", csv_error(&e)))?;
            let line = rec.position().map_or(0, |p| p.line() as usize);
            rows.push((line, rec.iter().map(str::to_string).collect()));
        }
        if rows.is_empty() {
            bail!("{file}: no data rows after the header");
        }
        Ok(Table {
            file: file.to_string(),
            header,
            rows,
        })
    }

    /// The header's column names.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// Whether the header has `name`.
    pub fn has(&self, name: &str) -> bool {
        self.header.iter().any(|h| h == name)
    }

    /// The index of column `name`; the error lists the columns `expected`.
    pub fn column(&self, name: &str, expected: &str) -> anyhow::Result<usize> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            anyhow::anyhow!(
                "{} line 1: missing column `{name}` (the header is `{}`; expected {expected})",
                self.file,
                self.header.join(",")
            )
        })
    }

    /// The rows: (line number, fields).
    pub fn rows(&self) -> impl Iterator<Item = (usize, &[String])> {
        self.rows.iter().map(|(l, r)| (*l, r.as_slice()))
    }

    /// Field `col` of a row as a finite number.
    pub fn number(&self, line: usize, row: &[String], col: usize) -> anyhow::Result<f64> {
        let text = &row[col];
        let name = &self.header[col];
        let v: f64 = text.parse().map_err(|_| {
            anyhow::anyhow!(
                "{} line {line}, field `{name}`: `{text}` is not a number",
                self.file
            )
        })?;
        if !v.is_finite() {
            bail!(
                "{} line {line}, field `{name}`: {text} (a finite number is needed)",
                self.file
            );
        }
        Ok(v)
    }

    /// Field `col` of a row as a number > 0.
    pub fn positive(&self, line: usize, row: &[String], col: usize) -> anyhow::Result<f64> {
        let v = self.number(line, row, col)?;
        if v <= 0.0 {
            bail!(
                "{} line {line}, field `{}`: {v} (must be > 0)",
                self.file,
                self.header[col]
            );
        }
        Ok(v)
    }
}

/// The csv crate's error with its line, as a user reads it.
fn csv_error(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => format!(
            "line {}: {len} fields where the header has {expected_len}",
            pos.as_ref().map_or(0, |p| p.line())
        ),
        csv::ErrorKind::Utf8 { pos, .. } => {
            format!("line {}: not UTF-8 text", pos.as_ref().map_or(0, |p| p.line()))
        }
        _ => e.to_string(),
    }
}
