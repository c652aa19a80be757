//! Errors of the Conceptual Area, typed so callers can act on them.

use std::path::PathBuf;

use mimesis_core::kb::KbError;
use mimesis_core::number::Readable;

/// What is wrong with one line of an input CSV (trajectories or objects).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CsvErrorKind {
    /// The file has no header line.
    #[error("the file is empty (expected a header line)")]
    Empty,
    /// A required column is missing from the header.
    #[error("missing column `{column}` in the header (expected {expected})")]
    MissingColumn {
        /// The missing column.
        column: String,
        /// The columns the format expects.
        expected: String,
    },
    /// A column appears twice in the header.
    #[error("column `{column}` appears twice in the header")]
    DuplicateColumn {
        /// The column.
        column: String,
    },
    /// A row has the wrong number of fields.
    #[error("expected {expected} fields, found {found}")]
    FieldCount {
        /// Fields in the header.
        expected: usize,
        /// Fields on this line.
        found: usize,
    },
    /// A numeric field does not parse as a number.
    #[error("column `{column}`: `{value}` is not a number")]
    NonNumeric {
        /// The column.
        column: String,
        /// The text found.
        value: String,
    },
    /// A numeric field is NaN or infinite.
    #[error("column `{column}`: `{value}` is not a finite number")]
    NotFinite {
        /// The column.
        column: String,
        /// The text found.
        value: String,
    },
    /// A field that must not be empty is empty.
    #[error("column `{column}` is empty")]
    EmptyField {
        /// The column.
        column: String,
    },
    /// A value is outside the range the format allows.
    #[error("column `{column}`: {} is out of range ({range})", Readable(*value))]
    OutOfRange {
        /// The column.
        column: String,
        /// The value.
        value: f64,
        /// The allowed range, for people.
        range: String,
    },
    /// A number too large for the arithmetic (its square overflows the variances).
    #[error("column `{column}`: `{value}` is beyond ±{limit:e}, too large for any unit")]
    TooLarge {
        /// The column.
        column: String,
        /// The text found.
        value: String,
        /// The largest magnitude accepted.
        limit: f64,
    },
    /// A demonstration has fewer than two samples.
    #[error("demo `{demo}` has {samples} sample(s); a motion needs at least 2")]
    TooFewSamples {
        /// The demo.
        demo: String,
        /// Its number of samples.
        samples: usize,
    },
    /// Times of a demonstration do not strictly increase.
    #[error("demo `{demo}`: time {} does not come after the previous sample's {} (rows must be ordered by t)", Readable(*t), Readable(*previous))]
    UnorderedTime {
        /// The demo.
        demo: String,
        /// The previous time.
        previous: f64,
        /// This row's time.
        t: f64,
    },
    /// A demonstration's rows are not contiguous.
    #[error("demo `{demo}` continues here but its rows were interrupted (it started on line {first_line}); each demo's rows must be contiguous")]
    NotContiguous {
        /// The demo.
        demo: String,
        /// Line of its first row.
        first_line: usize,
    },
    /// The label changes inside one demonstration.
    #[error("demo `{demo}` has label `{found}` here but `{label}` before")]
    LabelChanges {
        /// The demo.
        demo: String,
        /// The label of its first row.
        label: String,
        /// The label on this line.
        found: String,
    },
    /// Two rows name the same object.
    #[error("object id `{id}` appears twice (first on line {first_line})")]
    DuplicateId {
        /// The id.
        id: String,
        /// Line of its first row.
        first_line: usize,
    },
    /// The file has a header but no data.
    #[error("no data rows after the header")]
    NoRows,
}

/// An error in an input CSV, naming the file and the line (the header is line 1).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{line}: {kind}", path.display())]
pub struct CsvError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line; the header is line 1.
    pub line: usize,
    /// What is wrong.
    pub kind: CsvErrorKind,
}

/// Errors of the Conceptual Area.
#[derive(Debug, thiserror::Error)]
pub enum ConceptError {
    /// An input file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// An input CSV is malformed.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// A knowledge file could not be read or written.
    #[error(transparent)]
    Kb(#[from] KbError),
    /// A point has the wrong number of coordinates for its domain.
    #[error("domain `{domain}` has {expected} quality dimensions, the point has {found}")]
    DimensionMismatch {
        /// The domain.
        domain: String,
        /// Dimensions of the domain.
        expected: usize,
        /// Coordinates of the point.
        found: usize,
    },
    /// No concept of this name in the domain.
    #[error("domain `{domain}` has no concept `{name}` (known: {known})")]
    UnknownConcept {
        /// The domain.
        domain: String,
        /// The name asked for.
        name: String,
        /// The names it has, comma-separated.
        known: String,
    },
    /// No domain of this name.
    #[error("no domain `{0}` (the domains are shape, color, action)")]
    UnknownDomain(String),
    /// Too few examples to learn a concept.
    #[error("{what}: {found} example(s), at least {needed} needed")]
    TooFewExamples {
        /// What was being learned.
        what: String,
        /// Examples given.
        found: usize,
        /// Examples needed.
        needed: usize,
    },
    /// The motions to classify have channels the model was not trained on, or lack some.
    #[error("the Action Space was trained on channels [{model}], the motions have [{data}]")]
    ChannelMismatch {
        /// Channels of the model.
        model: String,
        /// Channels of the data.
        data: String,
    },
    /// A parameter is out of its range.
    #[error("{0}")]
    BadParameter(String),
    /// PCA or k-means failed.
    #[error("{what} failed: {message}")]
    Numeric {
        /// The step.
        what: String,
        /// The library's message.
        message: String,
    },
    /// The requested end configuration cannot be met by the basis (e.g. θ on a model trained
    /// without orientation).
    #[error("the Action Space basis cannot reach the requested end: residual {residual:.3e} on channel `{channel}`")]
    Unreachable {
        /// The channel that cannot be met.
        channel: String,
        /// The residual, in the channel's units.
        residual: f64,
    },
    /// Drawing a figure failed.
    #[error("cannot draw {}: {message}", path.display())]
    Plot {
        /// The figure file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
}
