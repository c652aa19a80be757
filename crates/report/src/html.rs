//! A small, dependency-free HTML report: sections of text, tables and figures.

use std::path::{Path, PathBuf};

/// A figure file (PNG or SVG) shown in the report, with its caption.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Path of the image, relative to the report's directory.
    pub path: PathBuf,
    /// Caption shown under the image.
    pub caption: String,
}

/// One part of a section, shown in the order it was added.
#[derive(Debug, Clone)]
pub enum Block {
    /// A paragraph of plain text (escaped when written).
    Para(String),
    /// A preformatted block (rules, JSON), escaped when written.
    Code(String),
    /// A table: header row then rows, all plain text.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure; consecutive figures sit side by side.
    Figure(Figure),
}

/// One section of the report: a heading and its blocks, in order.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// Paragraphs, code, tables and figures, in the order they are shown.
    pub blocks: Vec<Block>,
}

impl Section {
    /// A section with this heading.
    pub fn new(heading: impl Into<String>) -> Self {
        Section { heading: heading.into(), ..Default::default() }
    }
    /// Adds a paragraph.
    pub fn para(mut self, text: impl Into<String>) -> Self {
        self.blocks.push(Block::Para(text.into()));
        self
    }
    /// Adds a preformatted block.
    pub fn code(mut self, text: impl Into<String>) -> Self {
        self.blocks.push(Block::Code(text.into()));
        self
    }
    /// Adds a figure.
    pub fn figure(mut self, path: impl Into<PathBuf>, caption: impl Into<String>) -> Self {
        self.blocks.push(Block::Figure(Figure { path: path.into(), caption: caption.into() }));
        self
    }
    /// Adds a table (header, then rows).
    pub fn table(mut self, header: Vec<String>, rows: Vec<Vec<String>>) -> Self {
        self.blocks.push(Block::Table(header, rows));
        self
    }
}

/// The report: a title and its sections, written as one `index.html`.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Page title.
    pub title: String,
    /// Sections, in order.
    pub sections: Vec<Section>,
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

impl Report {
    /// The page as HTML text.
    pub fn to_html(&self) -> String {
        let mut h = String::new();
        h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
        h.push_str(&format!("<title>{}</title>\n", escape(&self.title)));
        h.push_str(
            "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;\
             color:#222}h1{border-bottom:2px solid #456}h2{margin-top:2em;color:#345}\
             pre{background:#f4f4f4;padding:.8em;overflow-x:auto}table{border-collapse:collapse}\
             td,th{border:1px solid #ccc;padding:.3em .6em;text-align:left}\
             figure{display:inline-block;margin:.5em;vertical-align:top}\
             figure img{max-width:520px;border:1px solid #ddd}figcaption{font-size:.9em;\
             color:#555;max-width:520px}</style>\n</head><body>\n",
        );
        h.push_str(&format!("<h1>{}</h1>\n", escape(&self.title)));
        for s in &self.sections {
            h.push_str(&format!("<h2>{}</h2>\n", escape(&s.heading)));
            for b in &s.blocks {
                match b {
                    Block::Para(p) => h.push_str(&format!("<p>{}</p>\n", escape(p))),
                    Block::Code(c) => h.push_str(&format!("<pre>{}</pre>\n", escape(c))),
                    Block::Table(head, rows) => {
                        h.push_str("<table><tr>");
                        for c in head {
                            h.push_str(&format!("<th>{}</th>", escape(c)));
                        }
                        h.push_str("</tr>\n");
                        for r in rows {
                            h.push_str("<tr>");
                            for c in r {
                                h.push_str(&format!("<td>{}</td>", escape(c)));
                            }
                            h.push_str("</tr>\n");
                        }
                        h.push_str("</table>\n");
                    }
                    Block::Figure(f) => {
                        let p = escape(&f.path.to_string_lossy());
                        h.push_str(&format!(
                            "<figure><a href=\"{p}\"><img src=\"{p}\" alt=\"{c}\"></a>\
                             <figcaption>{c}</figcaption></figure>\n",
                            c = escape(&f.caption)
                        ));
                    }
                }
            }
        }
        h.push_str("</body></html>\n");
        h
    }

    /// Writes `DIR/index.html` atomically and returns its path.
    pub fn write(&self, dir: &Path) -> std::io::Result<PathBuf> {
        let path = dir.join("index.html");
        mimesis_core::kb::write_atomic(&path, self.to_html().as_bytes())?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_lists_figures() {
        let r = Report {
            title: "a <b>".into(),
            sections: vec![Section::new("S").para("x & y").figure("f.png", "cap")],
        };
        let h = r.to_html();
        assert!(h.contains("a &lt;b&gt;") && h.contains("x &amp; y"));
        assert!(h.contains("<img src=\"f.png\""));
    }

    #[test]
    fn blocks_keep_their_order_and_every_table() {
        let r = Report {
            title: "t".into(),
            sections: vec![Section::new("S")
                .table(vec!["a".into()], vec![vec!["1".into()]])
                .para("between")
                .table(vec!["b".into()], vec![vec!["2".into()]])
                .figure("f.png", "cap")
                .code("end")],
        };
        let h = r.to_html();
        let at = |x: &str| h.find(x).unwrap_or_else(|| panic!("{x} missing"));
        assert!(at("<th>a</th>") < at("between") && at("between") < at("<th>b</th>"));
        assert!(at("<th>b</th>") < at("f.png") && at("f.png") < at("<pre>end</pre>"));
    }
}
