//! Facts files: the tuples of the `.input` relations, read as Soufflé reads them —
//! `NAME.facts` (tab-separated, one tuple per line, no header) or `NAME.csv` (comma-separated,
//! a header line) in a facts directory — and the `.output` relations written back as
//! `NAME.facts`. Every fault names the file and line (and the column) at fault.

use std::path::{Path, PathBuf};

use super::ast::ColType;
use super::ir::{Pred, PredKind};
use super::program::Program;
use super::value::{parse_number, Val, MAX_ARITY, NARROW_ARITY};

/// Why the facts of a program could not be read.
#[derive(Debug, thiserror::Error)]
pub enum FactsError {
    /// An `.input` relation has neither `NAME.facts` nor `NAME.csv` in the facts directory.
    #[error("{location}: `.input {relation}`: no `{relation}.facts` or `{relation}.csv` in {}", dir.display())]
    Missing {
        /// The relation.
        relation: String,
        /// `file:line:col` of the `.input` directive.
        location: String,
        /// The facts directory searched.
        dir: PathBuf,
    },
    /// An `.input` relation's `filename` is not in the facts directory.
    #[error("{location}: `.input {relation}`: no file {}", path.display())]
    MissingFile {
        /// The relation.
        relation: String,
        /// `file:line:col` of the `.input` directive.
        location: String,
        /// The file looked for.
        path: PathBuf,
    },
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A line has another number of fields than the relation has columns.
    #[error("{}:{line}: {found} field{} where `{relation}` has {expected} column{}", path.display(), if *found == 1 { "" } else { "s" }, if *expected == 1 { "" } else { "s" })]
    Columns {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The relation.
        relation: String,
        /// Its arity.
        expected: usize,
        /// The fields on the line.
        found: usize,
    },
    /// A field of a `number` column is not a number (or is out of range).
    #[error("{}:{line}: column {column} (`{name}`) of `{relation}` is a number, found `{text}`", path.display())]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The column's declared name.
        name: String,
        /// The relation.
        relation: String,
        /// The field's text.
        text: String,
    },
    /// The facts directory does not exist.
    #[error("facts directory {} does not exist", dir.display())]
    NoDir {
        /// The directory.
        dir: PathBuf,
    },
}

/// Where `mimesis run` writes an `.output` relation, from its I/O parameters.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputTarget {
    /// The file, relative to the output directory (`NAME.facts` by default); `None` for
    /// `IO=stdout`, printed on standard output as Soufflé prints it.
    pub file: Option<String>,
    /// The field separator (a tab by default).
    pub delimiter: char,
    /// The header line of column names (`headers=true`), without its line end.
    pub header: Option<String>,
}

impl Program {
    /// Reads the tuples of every `.input` relation from `dir` (`NAME.facts`, else
    /// `NAME.csv`); returns how many were read. Replaces the tuples of an earlier call.
    /// Symbols are interned into the program, so a model of it sees them.
    pub fn load_facts(&mut self, dir: &Path) -> Result<usize, FactsError> {
        if !dir.is_dir() {
            return Err(FactsError::NoDir { dir: dir.to_path_buf() });
        }
        let mut out = Vec::new();
        for id in 0..self.preds.len() {
            let p = &self.preds[id];
            let Some((file, span)) = p.input.clone() else { continue };
            let name = p.name.clone();
            let io = p.input_file.clone();
            let location = || {
                let src = &self.sources[file];
                let (l, c) = src.line_col(span.start);
                format!("{}:{l}:{c}", src.name)
            };
            let tsv = dir.join(format!("{name}.facts"));
            let csv = dir.join(format!("{name}.csv"));
            let (path, sep, header) = if io.is_set() {
                // Soufflé's parameters: its defaults (`NAME.facts`, a tab, no header) for the
                // ones not given.
                let path = dir.join(io.filename.as_deref().unwrap_or(&format!("{name}.facts")));
                if !path.is_file() {
                    let location = location();
                    return Err(FactsError::MissingFile { relation: name, location, path });
                }
                (path, io.delimiter.unwrap_or('\t'), io.headers)
            } else if tsv.is_file() {
                (tsv, '\t', false)
            } else if csv.is_file() {
                (csv, ',', true)
            } else {
                let location = location();
                return Err(FactsError::Missing { relation: name, location, dir: dir.into() });
            };
            let text = std::fs::read_to_string(&path)
                .map_err(|source| FactsError::Io { path: path.clone(), source })?;
            self.read_tuples(id as u32, &path, &text, sep, header, &mut out)?;
        }
        let n = out.len();
        // Relations of more than four arguments are held wide (`Program::wide_input_facts`).
        let (wide, narrow): (Vec<_>, Vec<_>) =
            out.into_iter().partition(|(id, _)| self.preds[*id as usize].arity > NARROW_ARITY);
        self.input_facts = narrow
            .into_iter()
            .map(|(id, w)| {
                let mut t = [Val::NONE; NARROW_ARITY];
                t.copy_from_slice(&w[..NARROW_ARITY]);
                (id, t)
            })
            .collect();
        self.wide_input_facts = wide;
        Ok(n)
    }

    /// Parses one facts file's lines into tuples of relation `id`.
    fn read_tuples(
        &mut self,
        id: u32,
        path: &Path,
        text: &str,
        sep: char,
        header: bool,
        out: &mut Vec<(u32, [Val; MAX_ARITY])>,
    ) -> Result<(), FactsError> {
        let p = &self.preds[id as usize];
        let (arity, relation) = (p.arity, p.name.clone());
        let cols: Vec<ColType> = p.cols.clone().unwrap_or_else(|| vec![ColType::Any; arity]);
        for (i, raw) in text.lines().enumerate().skip(usize::from(header)) {
            let line = raw.strip_suffix('\r').unwrap_or(raw);
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(sep).collect();
            // A relation of no columns has one empty line per (the one) tuple.
            let found = if arity == 0 && fields == [""] { 0 } else { fields.len() };
            if found != arity {
                let (path, relation) = (path.to_path_buf(), relation.clone());
                return Err(FactsError::Columns {
                    path,
                    line: i + 1,
                    relation,
                    expected: arity,
                    found,
                });
            }
            let mut t = [Val::NONE; MAX_ARITY];
            for (c, f) in fields.iter().enumerate().take(arity) {
                let f = if sep == ',' { f.trim() } else { f };
                t[c] = match cols[c] {
                    ColType::Symbol => Val::sym(self.symbols.intern(f)),
                    ColType::Number => {
                        parse_number(f.trim()).ok_or_else(|| FactsError::NotANumber {
                            path: path.to_path_buf(),
                            line: i + 1,
                            column: c + 1,
                            name: self.column_name(id, c),
                            relation: relation.clone(),
                            text: f.to_string(),
                        })?
                    }
                    ColType::Any => match parse_number(f) {
                        Some(v) => v,
                        None => Val::sym(self.symbols.intern(f)),
                    },
                };
            }
            out.push((id, t));
        }
        Ok(())
    }

    /// Where and how `.output` relation `id` is written ([`OutputTarget`]).
    pub fn output_target(&self, id: u32) -> OutputTarget {
        let p = &self.preds[id as usize];
        let io = &p.output_file;
        let delimiter = io.delimiter.unwrap_or('\t');
        let header = io.headers.then(|| {
            let names: Vec<String> = (0..p.arity).map(|c| self.column_name(id, c)).collect();
            names.join(&delimiter.to_string())
        });
        let file = io.filename.clone().unwrap_or_else(|| format!("{}.facts", p.name));
        OutputTarget { file: (!io.stdout).then_some(file), delimiter, header }
    }

    /// The declared name of column `c` of relation `id` (`x1`, `x2`, … when not named).
    fn column_name(&self, id: u32, c: usize) -> String {
        let p = &self.preds[id as usize];
        p.defined_at
            .as_ref()
            .and_then(|(f, s)| {
                let text = self.sources[*f].text.get(s.clone())?;
                let inner = text.split_once('(')?.1.split(')').next()?;
                inner.split(',').nth(c)?.split(':').next().map(|n| n.trim().to_string())
            })
            .filter(|n| !n.is_empty())
            .unwrap_or_else(|| format!("x{}", c + 1))
    }

    /// The `.output` relations' ids, in declaration order.
    pub fn output_relations(&self) -> Vec<u32> {
        self.relations_where(|p| p.output)
    }

    /// The `.printsize` relations' ids, in declaration order.
    pub fn printsize_relations(&self) -> Vec<u32> {
        self.relations_where(|p| p.printsize)
    }

    fn relations_where(&self, marked: impl Fn(&Pred) -> bool) -> Vec<u32> {
        (0..self.preds.len() as u32)
            .filter(|&i| {
                let p = &self.preds[i as usize];
                marked(p) && p.kind == PredKind::Derived
            })
            .collect()
    }
}
