//! Finding a robot by name or path (`--robot NAME|PATH`): a path that exists is read (`.urdf`
//! as URDF, anything else as a DH robot file); a name looks for `NAME.json` then `NAME.urdf`
//! in the knowledge base's `robots/` directory, then among the built-in arms (the same bytes as
//! the repository's `kb/robots/`), so `puma560`, `ur5e` and `panda` work anywhere.

use std::path::{Path, PathBuf};

use super::robot::{Robot, RobotError};
use super::urdf::{UrdfError, UrdfTree};

/// The built-in URDF arms: name and text.
pub const BUILTIN_URDF: [(&str, &str); 2] = [
    ("ur5e", include_str!("../../../kb/robots/ur5e.urdf")),
    ("panda", include_str!("../../../kb/robots/panda.urdf")),
];

/// A robot description found for a `--robot` argument.
#[derive(Debug, Clone)]
pub enum RobotSource {
    /// A six-joint DH robot file (`kb/robots/*.json`).
    Dh(Box<Robot>),
    /// A URDF file's tree, from which a chain is chosen with base and tip links.
    Urdf(Box<UrdfTree>),
}

/// Why a robot could not be found or read.
#[derive(Debug, thiserror::Error)]
pub enum FindRobotError {
    /// Neither a file nor a known name.
    #[error("no robot '{name}': not a file, not in {dir}, and not built in; known names: {known}", dir = .dir.display(), known = .known.join(", "))]
    Unknown {
        /// What was asked for.
        name: String,
        /// The robots directory searched.
        dir: PathBuf,
        /// The names that would work.
        known: Vec<String>,
    },
    /// The DH file is unusable.
    #[error(transparent)]
    Dh(#[from] RobotError),
    /// The URDF file is unusable.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
}

fn load_path(path: &Path) -> Result<RobotSource, FindRobotError> {
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf")) {
        Ok(RobotSource::Urdf(Box::new(UrdfTree::load(path)?)))
    } else {
        Ok(RobotSource::Dh(Box::new(Robot::load(path)?)))
    }
}

/// Resolves `--robot` (None: the built-in PUMA 560) against the knowledge base `kb`.
pub fn find_robot(arg: Option<&str>, kb: &Path) -> Result<RobotSource, FindRobotError> {
    let Some(name) = arg else {
        return Ok(RobotSource::Dh(Box::new(Robot::puma560())));
    };
    let as_path = Path::new(name);
    if as_path.is_file() {
        return load_path(as_path);
    }
    let dir = kb.join("robots");
    for ext in ["json", "urdf"] {
        let p = dir.join(format!("{name}.{ext}"));
        if p.is_file() {
            return load_path(&p);
        }
    }
    if name == "puma560" {
        return Ok(RobotSource::Dh(Box::new(Robot::puma560())));
    }
    if let Some((n, text)) = BUILTIN_URDF.iter().find(|(n, _)| *n == name) {
        let shown = format!("<built-in {n}.urdf>");
        return Ok(RobotSource::Urdf(Box::new(UrdfTree::parse(text, Path::new(&shown))?)));
    }
    let mut known: Vec<String> = vec!["puma560".into()];
    known.extend(BUILTIN_URDF.iter().map(|(n, _)| n.to_string()));
    if let Ok(rd) = std::fs::read_dir(&dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "json" || x == "urdf") {
                if let Some(s) = p.file_stem().and_then(|s| s.to_str()) {
                    // NAME.mount.json places NAME at the table (crate::mount): not a robot.
                    if !s.ends_with(".mount") && !known.iter().any(|k| k == s) {
                        known.push(s.to_string());
                    }
                }
            }
        }
    }
    known.sort();
    Err(FindRobotError::Unknown { name: name.to_string(), dir, known })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_paths_and_built_ins() {
        let none = Path::new("/nonexistent-kb");
        assert!(matches!(find_robot(None, none).unwrap(), RobotSource::Dh(_)));
        assert!(matches!(find_robot(Some("puma560"), none).unwrap(), RobotSource::Dh(_)));
        for n in ["ur5e", "panda"] {
            let RobotSource::Urdf(t) = find_robot(Some(n), none).unwrap() else { panic!("{n}") };
            assert!(t.chain(None, None).is_ok());
        }
        let e = find_robot(Some("kuka"), none).unwrap_err().to_string();
        assert!(e.contains("no robot 'kuka'") && e.contains("panda, puma560"), "{e}");
        let repo_kb = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../kb"));
        let e = find_robot(Some("kuka"), repo_kb).unwrap_err().to_string();
        assert!(!e.contains("mount"), "{e}");
        assert!(matches!(find_robot(Some("ur5e"), repo_kb).unwrap(), RobotSource::Urdf(_)));
    }
}
