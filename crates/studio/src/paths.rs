//! Names of the files the studio may read and write, checked before any file is touched:
//! `NAME.rules` or `NAME.dl` (a file of `--rules`, in mimesis' or Soufflé's syntax) or
//! `tasks/NAME.rules` / `tasks/NAME.dl` (a task of `--kb`), NAME a plain word (letters,
//! digits, `_`, `-`; at most 64). Nothing else is accepted — no `..`, no absolute path, no
//! other directory — and a name whose file (or whose `tasks/` directory) is a symbolic link
//! leading out of its directory is refused.

use std::path::{Path, PathBuf};

/// Longest NAME accepted.
pub const MAX_NAME: usize = 64;

/// Which directory a rule file lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Root {
    /// The `--rules` directory.
    Rules,
    /// `--kb`'s `tasks/` directory (the learned tasks).
    KbTasks,
}

/// Why a file name is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    /// Not `NAME.rules`, `NAME.dl`, `tasks/NAME.rules` nor `tasks/NAME.dl`.
    #[error("bad rule file name {name:?}: give NAME.rules or NAME.dl (a file of the rules directory) or tasks/NAME.rules or tasks/NAME.dl (a learned task), NAME of letters, digits, '_' or '-' (at most {MAX_NAME})")]
    BadName {
        /// The name given.
        name: String,
    },
    /// A symbolic link leads out of the directory served.
    #[error("{name}: a symbolic link leading out of {}", dir.display())]
    OutsideLink {
        /// The name given.
        name: String,
        /// The directory it should stay in.
        dir: PathBuf,
    },
    /// The file system refused a check.
    #[error("{}: {reason}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        reason: String,
    },
}

/// Whether `s` is a plain NAME.
pub fn plain_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= MAX_NAME
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// The endings of the rule files the studio serves: mimesis' syntax and Soufflé's (the dialect
/// follows the ending, as for every command).
pub const RULE_ENDINGS: [&str; 2] = [".rules", ".dl"];

/// Parses a rule file name: its directory and its base name (`NAME.rules` or `NAME.dl`).
pub fn parse_rule_name(name: &str) -> Result<(Root, String), PathError> {
    let bad = || PathError::BadName { name: name.to_string() };
    let (root, base) = match name.strip_prefix("tasks/") {
        Some(rest) => (Root::KbTasks, rest),
        None => (Root::Rules, name),
    };
    let stem = RULE_ENDINGS.iter().find_map(|e| base.strip_suffix(e)).ok_or_else(bad)?;
    if !plain_name(stem) {
        return Err(bad());
    }
    Ok((root, base.to_string()))
}

/// The path of `base` inside `dir`, refused when `dir` (relative to `top`, the directory
/// served) or the file is a symbolic link leading out of `top`. The file need not exist.
pub fn inside(top: &Path, dir: &Path, base: &str, name: &str) -> Result<PathBuf, PathError> {
    let io = |p: &Path, e: std::io::Error| PathError::Io {
        path: p.to_path_buf(),
        reason: e.to_string(),
    };
    let top_c = top.canonicalize().map_err(|e| io(top, e))?;
    let outside = || PathError::OutsideLink { name: name.to_string(), dir: top.to_path_buf() };
    if dir.exists() {
        let dir_c = dir.canonicalize().map_err(|e| io(dir, e))?;
        if !dir_c.starts_with(&top_c) {
            return Err(outside());
        }
    }
    let p = dir.join(base);
    if let Ok(m) = std::fs::symlink_metadata(&p) {
        if m.file_type().is_symlink() {
            // A dangling link, or one to anywhere but inside: refused.
            let target = p.canonicalize().map_err(|_| outside())?;
            if !target.starts_with(&top_c) {
                return Err(outside());
            }
        } else if !m.is_file() {
            return Err(PathError::Io { path: p, reason: "not a regular file".into() });
        }
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(
            parse_rule_name("library.rules").unwrap(),
            (Root::Rules, "library.rules".into())
        );
        assert_eq!(parse_rule_name("tasks/t1.rules").unwrap(), (Root::KbTasks, "t1.rules".into()));
        assert_eq!(parse_rule_name("paths.dl").unwrap(), (Root::Rules, "paths.dl".into()));
        for bad in [
            "../x.rules",
            "/etc/passwd",
            "a/b.rules",
            "tasks/../x.rules",
            ".rules",
            "x.txt",
            "tasks/",
            "x.rules/",
            "x y.rules",
            "..",
            "tasks/a/b.rules",
            "x.rules\0",
            "\\x.rules",
            "~.rules",
            ".dl",
            "x.dl.txt",
            "x.DL",
            "../x.dl",
        ] {
            assert!(parse_rule_name(bad).is_err(), "{bad} accepted");
        }
        assert!(parse_rule_name(&format!("{}.rules", "a".repeat(MAX_NAME + 1))).is_err());
    }

    proptest::proptest! {
        /// Whatever the name, parsing never panics, and a name accepted stays in its
        /// directory: one plain file name ending in `.rules` or `.dl`, under `tasks/` at most.
        #[test]
        fn accepted_names_stay_inside(name in "(tasks/)?[a-z./\\\\%~_-]{0,12}(\\.rules|\\.dl)?|\\PC{0,20}") {
            if let Ok((root, base)) = parse_rule_name(&name) {
                proptest::prop_assert!(!base.contains('/') && !base.contains('\\'));
                proptest::prop_assert!(!base.contains("..") && !base.starts_with('.'));
                proptest::prop_assert!(RULE_ENDINGS
                    .iter()
                    .any(|e| base.ends_with(e) && base.len() > e.len()));
                let expect = if root == Root::KbTasks { format!("tasks/{base}") } else { base.clone() };
                proptest::prop_assert_eq!(expect, name);
            }
        }
    }

    #[cfg(unix)]
    #[test]
    fn links_out_refused() {
        let top = tempfile::tempdir().unwrap();
        let out = tempfile::tempdir().unwrap();
        std::fs::write(out.path().join("secret.rules"), "x").unwrap();
        std::os::unix::fs::symlink(out.path().join("secret.rules"), top.path().join("s.rules"))
            .unwrap();
        std::fs::write(top.path().join("in.rules"), "x").unwrap();
        std::os::unix::fs::symlink(top.path().join("in.rules"), top.path().join("alias.rules"))
            .unwrap();
        assert!(matches!(
            inside(top.path(), top.path(), "s.rules", "s.rules"),
            Err(PathError::OutsideLink { .. })
        ));
        assert!(inside(top.path(), top.path(), "alias.rules", "alias.rules").is_ok());
        assert!(inside(top.path(), top.path(), "new.rules", "new.rules").is_ok());
        std::os::unix::fs::symlink(out.path(), top.path().join("tasks")).unwrap();
        assert!(matches!(
            inside(top.path(), &top.path().join("tasks"), "secret.rules", "tasks/secret.rules"),
            Err(PathError::OutsideLink { .. })
        ));
    }
}
