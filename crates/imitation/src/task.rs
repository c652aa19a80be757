//! Learned tasks: what a demonstration taught, as data and as DSL text in `kb/tasks/`.

use std::path::{Path, PathBuf};

/// A role of a learned task: a variable of the task and the concepts its object fell in when
/// the task was demonstrated (e.g. `Obj`: yellow ∧ rectangle).
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedRole {
    /// The task's variable name (capitalised, e.g. `Obj`).
    pub var: String,
    /// `(domain, concept)` pairs the object must fall in, e.g. `("color", "yellow")`.
    pub concepts: Vec<(String, String)>,
    /// The demonstration's object id this role was learned from (e.g. `ps1`), for provenance.
    pub learned_from: String,
}

/// Where a pick-and-place puts its object (a learned task's destination; not the motor's
/// FK-predicted `Placement`).
#[derive(Debug, Clone, PartialEq)]
pub enum Destination {
    /// Next to the object of another role: offset `(dx, dy)` metres in the reference
    /// object's frame and `dtheta` radians relative to its orientation.
    Relative {
        /// Index of the reference role.
        reference: usize,
        /// Offset along the reference's major axis, metres.
        dx: f64,
        /// Offset along the reference's minor axis, metres.
        dy: f64,
        /// Orientation relative to the reference's, radians.
        dtheta: f64,
    },
    /// Into a zone of the scene (a free spot inside it; see `plan::zone_spots`).
    Zone {
        /// The zone's id, e.g. `red_bin`.
        zone: String,
    },
    /// An absolute table pose (metres, radians, table frame).
    Absolute {
        /// Target x.
        x: f64,
        /// Target y.
        y: f64,
        /// Target orientation.
        theta: f64,
    },
}

/// One pick-and-place of a learned task: reach, grasp, transfer, release.
#[derive(Debug, Clone, PartialEq)]
pub struct PickPlace {
    /// Index of the role whose object is moved.
    pub object: usize,
    /// Where it goes.
    pub placement: Destination,
}

/// A task learned from a demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnedTask {
    /// The task's name, a plain identifier.
    pub name: String,
    /// Its roles (the task's variables, in order).
    pub roles: Vec<LearnedRole>,
    /// Its pick-and-places, in order (a composite calls one sub-task per pick-and-place).
    pub steps: Vec<PickPlace>,
    /// Where it was learned from, written as a comment.
    pub provenance: String,
}

/// What can go wrong with a task's name or file.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The name is not one the rules can write ([`mimesis_core::name::check_name`]).
    #[error("task name {name:?}: {problem}")]
    BadName {
        /// The name given.
        name: String,
        /// What is wrong with it.
        problem: mimesis_core::name::NameProblem,
    },
    /// No learned task of that name.
    #[error("no learned task {name:?} in {dir}; learned tasks: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The tasks directory.
        dir: PathBuf,
        /// The tasks there, comma-separated (or "none").
        known: String,
    },
    /// The knowledge base's write lock could not be taken.
    #[error(transparent)]
    Lock(#[from] mimesis_core::kb::KbError),
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Checks that `name` is a plain identifier usable as a task name and a file name.
pub fn check_name(name: &str) -> Result<(), TaskError> {
    mimesis_core::name::check_name(name)
        .map_err(|problem| TaskError::BadName { name: name.to_string(), problem })
}

/// A number in DSL text: fixed decimals, no exponent, `-0` avoided.
fn num(v: f64) -> String {
    let s = format!("{v:.4}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        "0.0".into()
    } else {
        s
    }
}

impl PickPlace {
    /// The roles a step involves: the object moved, then the reference of a relative
    /// placement.
    pub fn roles(&self) -> Vec<usize> {
        match &self.placement {
            Destination::Relative { reference, .. } => vec![self.object, *reference],
            _ => vec![self.object],
        }
    }

    /// The step's primitive actions, with the roles named by `vars`.
    pub fn actions(&self, vars: &[&str]) -> Vec<String> {
        let o = vars[self.object];
        let transfer = match &self.placement {
            Destination::Relative { reference, dx, dy, dtheta } => format!(
                "transfer_relative({o}, {}, {}, {}, {})",
                vars[*reference],
                num(*dx),
                num(*dy),
                num(*dtheta)
            ),
            Destination::Absolute { x, y, theta } => {
                format!("transfer_absolute({o}, {}, {}, {})", num(*x), num(*y), num(*theta))
            }
            Destination::Zone { zone } => format!("transfer_zone({o}, {zone})"),
        };
        vec![format!("reach({o})"), format!("grasp({o})"), transfer, format!("release({o})")]
    }
}

impl LearnedTask {
    /// Whether the task is a composite of several learned steps (written as one sub-task per
    /// step and a task calling them).
    pub fn is_composite(&self) -> bool {
        self.steps.len() >= 2
    }

    /// The name of step `i` (0-based) of a composite: `NAME_step{i+1}`.
    pub fn step_name(&self, i: usize) -> String {
        format!("{}_step{}", self.name, i + 1)
    }

    /// The precondition of the roles `roles` (indices): each role's concepts (or `object`
    /// when it has none), then the roles pairwise distinct.
    fn body_of(&self, roles: &[usize]) -> Vec<String> {
        let mut body = Vec::new();
        for &i in roles {
            let r = &self.roles[i];
            if r.concepts.is_empty() {
                body.push(format!("object({})", r.var));
            }
            for (_, c) in &r.concepts {
                body.push(format!("{c}({})", r.var));
            }
        }
        for (k, &i) in roles.iter().enumerate() {
            for &j in &roles[k + 1..] {
                body.push(format!("{} != {}", self.roles[i].var, self.roles[j].var));
            }
        }
        body
    }

    /// The task as DSL text: the anchored declarations it needs, then one `task` rule whose
    /// body requires each role's concepts (and distinct objects), and whose plan is the
    /// primitive actions of every step. A task of several steps is written as one sub-task
    /// `NAME_stepK` per step (its own roles' concepts; a step into a zone also requires the
    /// object not to be in it yet, as it was not when demonstrated) and the composite `NAME`
    /// (every role's concepts) whose plan calls them in order, roles shared across steps.
    pub fn to_dsl(&self) -> String {
        let mut out = String::new();
        out.push_str(&format!("% {} — learned by mimesis from {}\n", self.name, self.provenance));
        out.push_str("% Edit freely: this is an ordinary rule file, loaded with the rules.\n");
        let mut decls: Vec<(String, String)> =
            self.roles.iter().flat_map(|r| r.concepts.iter().cloned()).collect();
        decls.sort();
        decls.dedup();
        for (domain, name) in &decls {
            out.push_str(&format!("anchored {name}/1 in {domain}.\n"));
        }
        let vars: Vec<&str> = self.roles.iter().map(|r| r.var.as_str()).collect();
        for r in &self.roles {
            out.push_str(&format!(
                "% {}: learned from {} ({})\n",
                r.var,
                r.learned_from,
                r.concepts.iter().map(|c| c.1.as_str()).collect::<Vec<_>>().join(" ∧ ")
            ));
        }
        let rule = |head: String, body: Vec<String>, plan: Vec<String>| {
            format!(
                "task {head} :-\n    {}\n    => {}.\n",
                body.join(",\n    "),
                plan.join(",\n       ")
            )
        };
        let all: Vec<usize> = (0..self.roles.len()).collect();
        if !self.is_composite() {
            let mut body = self.body_of(&all);
            let mut plan = Vec::new();
            for s in &self.steps {
                if let Destination::Zone { zone } = &s.placement {
                    body.push(format!("not in_zone({}, {zone})", vars[s.object]));
                }
                plan.extend(s.actions(&vars));
            }
            out.push_str(&rule(format!("{}({})", self.name, vars.join(", ")), body, plan));
            return out;
        }
        let mut calls = Vec::new();
        for (i, s) in self.steps.iter().enumerate() {
            let roles = s.roles();
            let args: Vec<&str> = roles.iter().map(|&r| vars[r]).collect();
            let head = format!("{}({})", self.step_name(i), args.join(", "));
            let mut body = self.body_of(&roles);
            if let Destination::Zone { zone } = &s.placement {
                body.push(format!("not in_zone({}, {zone})", vars[s.object]));
            }
            out.push_str(&format!("% step {} of {}\n", i + 1, self.steps.len()));
            out.push_str(&rule(head.clone(), body, s.actions(&vars)));
            calls.push(head);
        }
        out.push_str(&format!("% {}: the {} steps in order\n", self.name, self.steps.len()));
        out.push_str(&rule(
            format!("{}({})", self.name, vars.join(", ")),
            self.body_of(&all),
            calls,
        ));
        out
    }
}

/// The learned tasks of a knowledge base: `KB/tasks/NAME.rules`.
#[derive(Debug, Clone)]
pub struct TaskStore {
    dir: PathBuf,
}

impl TaskStore {
    /// The store of the knowledge base at `kb`.
    pub fn new(kb: &Path) -> Self {
        TaskStore { dir: kb.join("tasks") }
    }

    /// The tasks directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of task `name`.
    pub fn path(&self, name: &str) -> Result<PathBuf, TaskError> {
        check_name(name)?;
        Ok(self.dir.join(format!("{name}.rules")))
    }

    /// The names of the learned tasks, sorted.
    pub fn list(&self) -> Result<Vec<String>, TaskError> {
        let rd = match std::fs::read_dir(&self.dir) {
            Ok(rd) => rd,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(source) => return Err(TaskError::Io { path: self.dir.clone(), source }),
        };
        let mut names: Vec<String> = rd
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let p = e.path();
                (p.extension()? == "rules").then(|| p.file_stem()?.to_str().map(String::from))?
            })
            .filter(|n| check_name(n).is_ok())
            .collect();
        names.sort();
        Ok(names)
    }

    fn unknown(&self, name: &str) -> TaskError {
        let known = self.list().unwrap_or_default();
        TaskError::Unknown {
            name: name.into(),
            dir: self.dir.clone(),
            known: if known.is_empty() { "none".into() } else { known.join(", ") },
        }
    }

    /// The text of task `name`.
    pub fn read(&self, name: &str) -> Result<String, TaskError> {
        let p = self.path(name)?;
        std::fs::read_to_string(&p).map_err(|source| {
            if source.kind() == std::io::ErrorKind::NotFound {
                self.unknown(name)
            } else {
                TaskError::Io { path: p, source }
            }
        })
    }

    /// Writes a task's DSL text atomically; returns its path.
    pub fn write(&self, task: &LearnedTask) -> Result<PathBuf, TaskError> {
        let p = self.path(&task.name)?;
        mimesis_core::kb::write_atomic(&p, task.to_dsl().as_bytes())
            .map_err(|source| TaskError::Io { path: p.clone(), source })?;
        Ok(p)
    }

    /// Deletes task `name`.
    pub fn forget(&self, name: &str) -> Result<PathBuf, TaskError> {
        let p = self.path(name)?;
        // A learner widening this task at the same time must not write it back after.
        let _lock = self.dir.parent().map(mimesis_core::kb::lock).transpose()?;
        match std::fs::remove_file(&p) {
            Ok(()) => Ok(p),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(self.unknown(name)),
            Err(source) => Err(TaskError::Io { path: p, source }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> LearnedTask {
        LearnedTask {
            name: "place_next_to".into(),
            roles: vec![
                LearnedRole {
                    var: "Obj".into(),
                    concepts: vec![
                        ("color".into(), "yellow".into()),
                        ("shape".into(), "rectangle".into()),
                    ],
                    learned_from: "ps1".into(),
                },
                LearnedRole {
                    var: "Ref".into(),
                    concepts: vec![
                        ("color".into(), "red".into()),
                        ("shape".into(), "rectangle".into()),
                    ],
                    learned_from: "ps2".into(),
                },
            ],
            steps: vec![PickPlace {
                object: 0,
                placement: Destination::Relative { reference: 1, dx: 0.0, dy: 0.085, dtheta: -0.0 },
            }],
            provenance: "demo/".into(),
        }
    }

    #[test]
    fn dsl_text_reads_like_a_rule() {
        let t = sample().to_dsl();
        assert!(t.contains("anchored yellow/1 in color."), "{t}");
        assert!(t.contains("task place_next_to(Obj, Ref) :-"), "{t}");
        assert!(t.contains("yellow(Obj),\n    rectangle(Obj)"), "{t}");
        assert!(t.contains("Obj != Ref"), "{t}");
        assert!(t.contains("transfer_relative(Obj, Ref, 0.0, 0.0850, 0.0)"), "{t}");
    }

    #[test]
    fn names_must_be_plain_identifiers() {
        for bad in ["../x", "", "A", "x y", "x/y", "1x", "x.rules"] {
            assert!(check_name(bad).is_err(), "{bad}");
        }
        check_name("place_next_to2").unwrap();
    }

    #[test]
    fn store_writes_lists_and_forgets() {
        let dir = tempfile::tempdir().unwrap();
        let store = TaskStore::new(dir.path());
        assert!(store.list().unwrap().is_empty());
        store.write(&sample()).unwrap();
        assert_eq!(store.list().unwrap(), vec!["place_next_to"]);
        assert!(store.read("place_next_to").unwrap().contains("task place_next_to"));
        store.forget("place_next_to").unwrap();
        let e = store.forget("place_next_to").unwrap_err();
        assert!(e.to_string().contains("none"), "{e}");
    }
}
