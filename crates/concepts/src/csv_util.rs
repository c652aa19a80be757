//! A small strict CSV reader shared by the trajectory and objects formats: comma-separated,
//! no quoting, fields trimmed, blank lines skipped, line numbers 1-based (header = line 1).

use std::path::Path;

use super::{CsvError, CsvErrorKind};

/// The lines of a CSV text with their numbers.
pub struct Rows<'a> {
    lines: std::iter::Enumerate<std::str::Split<'a, char>>,
    path: &'a Path,
}

impl<'a> Rows<'a> {
    /// Rows of `text`; `path` names the file in errors.
    pub fn new(text: &'a str, path: &'a Path) -> Rows<'a> {
        Rows { lines: text.split('\n').enumerate(), path }
    }

    /// The next non-blank line as `(line number, fields)`.
    pub fn next_fields(&mut self) -> Option<(usize, Vec<&'a str>)> {
        for (i, l) in self.lines.by_ref() {
            let l = l.strip_suffix('\r').unwrap_or(l);
            if l.trim().is_empty() {
                continue;
            }
            return Some((i + 1, l.split(',').map(str::trim).collect()));
        }
        None
    }

    /// The next data row, checked to have `n` fields.
    pub fn next_row(&mut self, n: usize) -> Result<Option<(usize, Vec<&'a str>)>, CsvError> {
        match self.next_fields() {
            None => Ok(None),
            Some((line, f)) if f.len() != n => Err(CsvError {
                path: self.path.to_path_buf(),
                line,
                kind: CsvErrorKind::FieldCount { expected: n, found: f.len() },
            }),
            Some(r) => Ok(Some(r)),
        }
    }
}

/// A parsed header: column names and their positions.
pub struct Header {
    names: Vec<String>,
}

impl Header {
    /// Reads the header line: every `required` column must be present, `optional` ones may
    /// be; other columns are allowed and ignored (formats are extended, never changed).
    pub fn parse(
        rows: &mut Rows<'_>,
        required: &[&str],
        optional: &[&str],
    ) -> Result<Header, CsvError> {
        let path = rows.path.to_path_buf();
        let Some((line, fields)) = rows.next_fields() else {
            return Err(CsvError { path, line: 1, kind: CsvErrorKind::Empty });
        };
        let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(CsvError {
                    path,
                    line,
                    kind: CsvErrorKind::DuplicateColumn { column: n.clone() },
                });
            }
        }
        for r in required {
            if !names.iter().any(|n| n == r) {
                let mut expected: Vec<String> = required.iter().map(|s| s.to_string()).collect();
                expected.extend(optional.iter().map(|o| format!("[{o}]")));
                return Err(CsvError {
                    path,
                    line,
                    kind: CsvErrorKind::MissingColumn {
                        column: r.to_string(),
                        expected: expected.join(","),
                    },
                });
            }
        }
        Ok(Header { names })
    }

    /// Number of columns.
    pub fn columns(&self) -> usize {
        self.names.len()
    }

    /// Whether a column is present.
    pub fn has(&self, column: &str) -> bool {
        self.names.iter().any(|n| n == column)
    }

    /// The text of a column in a row, `None` when the column is absent.
    pub fn text<'a>(&self, fields: &[&'a str], column: &str) -> Option<&'a str> {
        self.names.iter().position(|n| n == column).map(|i| fields[i])
    }

    /// A finite number from a column (which must exist).
    pub fn number(
        &self,
        fields: &[&str],
        column: &str,
        line: usize,
        path: &Path,
    ) -> Result<f64, CsvError> {
        let t = self.text(fields, column).unwrap_or("");
        let err = |kind| CsvError { path: path.to_path_buf(), line, kind };
        if t.is_empty() {
            return Err(err(CsvErrorKind::EmptyField { column: column.into() }));
        }
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(err(CsvErrorKind::NotFinite { column: column.into(), value: t.into() })),
            Err(_) => Err(err(CsvErrorKind::NonNumeric { column: column.into(), value: t.into() })),
        }
    }
}
