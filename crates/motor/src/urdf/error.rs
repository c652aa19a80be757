//! What is wrong with a URDF file.

use std::path::PathBuf;

/// What is wrong with a URDF file, naming the file and the element at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfError {
    /// The file could not be read.
    #[error("{path}: cannot read: {message}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// Not well-formed XML or not a URDF document.
    #[error("{path}: not a URDF document: {message}")]
    Xml {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A joint type this module does not know or cannot use in a serial chain.
    #[error("{path}:{line}: joint '{joint}': type \"{kind}\" is not supported (revolute, continuous, prismatic, fixed)")]
    JointType {
        /// The file.
        path: PathBuf,
        /// 1-based line of the `<joint>` element.
        line: usize,
        /// The joint.
        joint: String,
        /// The type as written.
        kind: String,
    },
    /// A moving joint whose `<axis>` has no direction.
    #[error("{path}:{line}: joint '{joint}': {problem}")]
    Axis {
        /// The file.
        path: PathBuf,
        /// 1-based line of the `<joint>` element.
        line: usize,
        /// The joint.
        joint: String,
        /// What is wrong.
        problem: String,
    },
    /// A number that is NaN or infinite, or a limit that makes no sense.
    #[error("{path}:{line}: joint '{joint}': {element} = {value}: {reason}")]
    Value {
        /// The file.
        path: PathBuf,
        /// 1-based line of the `<joint>` element.
        line: usize,
        /// The joint.
        joint: String,
        /// The element and attribute, e.g. `<origin xyz>`.
        element: &'static str,
        /// The value as text.
        value: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A joint names a link the file does not define.
    #[error("{path}:{line}: joint '{joint}': {role} link '{link}' is not defined")]
    UndefinedLink {
        /// The file.
        path: PathBuf,
        /// 1-based line of the `<joint>` element.
        line: usize,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The link named.
        link: String,
    },
    /// The links do not form a tree: a link is the child of two joints, or the joints close a
    /// loop.
    #[error("{path}: the joints do not form a tree: {detail}")]
    Loop {
        /// The file.
        path: PathBuf,
        /// Which link and joints.
        detail: String,
    },
    /// No root, or several: the base must be given.
    #[error("{path}: {detail}; give --base (links: {links})", links = .links.join(", "))]
    Root {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        detail: String,
        /// Every link.
        links: Vec<String>,
    },
    /// `--base` or `--tip` names no link of the file.
    #[error("{path}: no link '{name}' for {flag}; the links are: {links}", links = .links.join(", "))]
    NoSuchLink {
        /// The file.
        path: PathBuf,
        /// `--base` or `--tip`.
        flag: &'static str,
        /// The name given.
        name: String,
        /// Every link.
        links: Vec<String>,
    },
    /// The tip does not hang below the base.
    #[error("{path}: no path from base link '{base}' to tip link '{tip}' (the tip's ancestors: {ancestors})", ancestors = .ancestors.join(", "))]
    NoPath {
        /// The file.
        path: PathBuf,
        /// The base.
        base: String,
        /// The tip.
        tip: String,
        /// The tip's ancestors up to the root.
        ancestors: Vec<String>,
    },
    /// The chain has no movable joint.
    #[error("{path}: no movable joint between '{base}' and '{tip}'")]
    NoJoint {
        /// The file.
        path: PathBuf,
        /// The base.
        base: String,
        /// The tip.
        tip: String,
    },
}

/// What a URDF file leaves to the specification's defaults and is worth telling its author:
/// the file is read, but the arm may not be the one meant.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfWarning {
    /// A moving joint without `<axis>`: the specification's default axis, x = (1, 0, 0) in
    /// the joint's frame, is used. Often right, but also what a forgotten axis looks like.
    #[error("{path}:{line}: {kind} joint '{joint}' has no <axis>: the URDF default x axis (1 0 0) is used")]
    DefaultAxis {
        /// The file.
        path: PathBuf,
        /// 1-based line of the `<joint>` element.
        line: usize,
        /// The joint.
        joint: String,
        /// The joint's type as written (`revolute`, `continuous`, `prismatic`).
        kind: String,
    },
}
