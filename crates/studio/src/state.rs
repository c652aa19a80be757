//! What the server keeps loaded: the rules (with the learned tasks) and the concept knowledge,
//! re-read when one of their files changes. Every request takes a [`Snapshot`]; checking the
//! files' sizes and modification times costs a few `stat` calls, far below a reload.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use mimesis_concepts::Knowledge;
use mimesis_logic::load::rule_files;
use mimesis_logic::{Concepts, LoadError, NoConcepts, Program};

/// The state every handler shares.
#[derive(Debug)]
pub struct Studio {
    rules: PathBuf,
    kb: PathBuf,
    cache: Mutex<Option<Arc<Snapshot>>>,
    /// Serialises the server's own writes into the rules and kb directories.
    pub(crate) write_lock: Mutex<()>,
    pub(crate) jobs: crate::api::kb::Jobs,
}

/// One file's identity for change detection: path, size, modification time.
type Stamp = Vec<(PathBuf, u64, Option<SystemTime>)>;

/// The rules and knowledge as loaded at one moment.
#[derive(Debug)]
pub struct Snapshot {
    stamp: Stamp,
    /// The program of `--rules` and `KB/tasks`, or why it does not load.
    pub program: Result<Program, LoadError>,
    /// The concept knowledge of `KB/concepts` (`None` when the kb has none), or why it does
    /// not load.
    pub knowledge: Result<Option<Knowledge>, String>,
}

impl Snapshot {
    /// The concepts anchoring consults: the kb's, or none.
    pub fn concepts(&self) -> Result<&dyn Concepts, String> {
        match &self.knowledge {
            Ok(Some(k)) => Ok(k),
            Ok(None) => Ok(&NoConcepts),
            Err(e) => Err(e.clone()),
        }
    }
}

// Program and Knowledge hold no interior mutability or thread-bound handles.
const _: fn() = || {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Snapshot>();
};

impl Studio {
    /// A studio over these directories (which must exist).
    pub fn new(rules: &Path, kb: &Path) -> Result<Studio, crate::StudioError> {
        for (p, what) in [(rules, "the rules directory"), (kb, "the knowledge base")] {
            if !p.is_dir() {
                return Err(crate::StudioError::Dir {
                    path: p.to_path_buf(),
                    reason: format!("{what} is not a directory"),
                });
            }
        }
        Ok(Studio {
            rules: rules.to_path_buf(),
            kb: kb.to_path_buf(),
            cache: Mutex::new(None),
            write_lock: Mutex::new(()),
            jobs: Default::default(),
        })
    }

    /// The `--rules` directory.
    pub fn rules_dir(&self) -> &Path {
        &self.rules
    }

    /// The `--kb` directory.
    pub fn kb_dir(&self) -> &Path {
        &self.kb
    }

    /// The files whose change makes the server reload.
    fn stamp(&self) -> Stamp {
        let mut files = rule_files(&self.rules).unwrap_or_default();
        files.extend(rule_files(&self.kb.join("tasks")).unwrap_or_default());
        for f in ["color.json", "shape.json"] {
            files.push(self.kb.join("concepts").join(f));
        }
        files.push(self.kb.join("actions.json"));
        files
            .into_iter()
            .map(|p| {
                let m = std::fs::metadata(&p).ok();
                let len = m.as_ref().map(|m| m.len()).unwrap_or(u64::MAX);
                let t = m.and_then(|m| m.modified().ok());
                (p, len, t)
            })
            .collect()
    }

    /// The rules and knowledge as they are on disk now (reloaded if a file changed).
    pub fn snapshot(&self) -> Arc<Snapshot> {
        let stamp = self.stamp();
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(s) = cache.as_ref() {
            if s.stamp == stamp {
                return s.clone();
            }
        }
        let program = Program::load_dirs(&self.rules, &self.kb);
        let knowledge = if self.kb.join("concepts").exists() {
            Knowledge::load(&self.kb).map(Some).map_err(|e| e.to_string())
        } else {
            Ok(None)
        };
        let s = Arc::new(Snapshot { stamp, program, knowledge });
        *cache = Some(s.clone());
        s
    }
}
