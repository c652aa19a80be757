//! Observation mode (paper §4): a demonstration video → perception → the Perceptual Space
//! points of the objects at each key-frame and the Action Space points of the simple motions
//! between them → a symbolic task, written as DSL text to `KB/tasks/NAME.rules`.

use std::path::{Path, PathBuf};

use super::learn::{describe, observed_steps, ConceptNamer, LearnError};
use super::task::{LearnedTask, TaskError, TaskStore};
use mimesis_concepts::{ActionSpace, Knowledge, Motion as ActionMotion, COLOR, SHAPE};
use mimesis_core::scene::{SceneObject, Zone};
use mimesis_perception::Observation;

/// Why a demonstration could not be learned.
#[derive(Debug, thiserror::Error)]
pub enum ObserveError {
    /// The demonstration directory lacks a file.
    #[error("{0}: missing (a demonstration directory holds demo.avi, or demo.mp4, .mkv or .mov, or a ROS 2 bag demo.mcap, and calibration.json)")]
    Missing(PathBuf),
    /// The calibration is unusable.
    #[error(transparent)]
    Calibration(#[from] mimesis_core::scene::CalibrationError),
    /// Perception failed on the video.
    #[cfg(feature = "vision")]
    #[error(transparent)]
    Perception(#[from] mimesis_perception::PerceptionError),
    /// No task could be read from what was seen.
    #[error("{dir}: {source}")]
    Learn {
        /// The demonstration.
        dir: PathBuf,
        /// Why.
        source: LearnError,
    },
    /// The knowledge base's concepts could not be read.
    #[error(transparent)]
    Concepts(#[from] mimesis_concepts::ConceptError),
    /// The task name or file.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// The kb's lock could not be taken.
    #[error(transparent)]
    Kb(#[from] mimesis_core::kb::KbError),
    /// The new demonstration cannot be merged with the task already learned under its name.
    #[error(transparent)]
    Widen(#[from] super::widen::WidenError),
    /// The generated rule text does not load (a bug: it is refused rather than written).
    #[error("the learned task does not load as rules:\n{0}")]
    Rules(String),
}

/// The concepts of the knowledge base name objects: the colour and the shape concept whose
/// regions hold the object's point (none for a domain where it falls in no region).
impl ConceptNamer for Knowledge {
    fn concepts_of(&self, o: &SceneObject) -> Vec<(String, String)> {
        let j = self.perceptual.classify(o);
        let mut out = Vec::new();
        if let Some(c) = j.color.concept {
            out.push((COLOR.to_string(), c));
        }
        if let Some(c) = j.shape.concept {
            out.push((SHAPE.to_string(), c));
        }
        out
    }
}

/// Labels every simple motion of an observation with its Action Space primitive (or leaves
/// it unlabelled when it falls in no region, or has fewer than two samples).
pub fn classify_motions(obs: &mut Observation, actions: &ActionSpace) {
    let trajectories: Vec<Vec<[f64; 4]>> =
        obs.motions.iter().map(|m| obs.motion_trajectory(m)).collect();
    for (m, tr) in obs.motions.iter_mut().zip(trajectories) {
        m.primitive = None;
        m.typicality = None;
        if tr.len() < 2 {
            continue;
        }
        let motion = ActionMotion {
            label: String::new(),
            demo: format!("{}-{}", m.from, m.to),
            line: 0,
            t: tr.iter().map(|r| r[0]).collect(),
            q: [0, 1, 2].map(|k| tr.iter().map(|r| r[k + 1]).collect()),
        };
        let j = actions.classify(&motion);
        if let Some(c) = j.concept {
            m.primitive = Some(c);
            m.typicality = Some(j.typicality);
        }
    }
}

/// Reads the task of an observation: its steps ([`observed_steps`]: segmented at the
/// key-frames, each with the object moved and where it went — into one of `zones`, relative
/// to what, or absolute), and the concepts each role's object falls in (as first seen).
pub fn task_from_observation(
    name: &str,
    obs: &Observation,
    zones: &[Zone],
    knowledge: &Knowledge,
    provenance: &str,
) -> Result<LearnedTask, LearnError> {
    let steps = observed_steps(&obs.objects_at_keyframes, &obs.hand, zones)?;
    let mut initial: Vec<SceneObject> = Vec::new();
    for k in &obs.objects_at_keyframes {
        for o in &k.objects {
            if !initial.iter().any(|q| q.id == o.id) {
                initial.push(o.clone());
            }
        }
    }
    Ok(describe(name, &steps, &initial, knowledge, provenance))
}

/// What was learned from a demonstration.
#[derive(Debug, Clone)]
pub struct Learned {
    /// The task.
    pub task: LearnedTask,
    /// Its DSL text, as written.
    pub text: String,
    /// The file it was written to.
    pub path: PathBuf,
    /// The observation it was read from (motions classified).
    pub observation: Observation,
    /// The table's zones the placements were judged against.
    pub zones: Vec<Zone>,
    /// The steps the demonstration was segmented into (ids of the observation).
    pub observed: Vec<super::learn::ObservedPickPlace>,
    /// Whether a task of that name existed and was widened to cover this demonstration too.
    pub widened: bool,
}

impl Learned {
    /// The `mimesis learn --json` document (docs/formats.md): the task, whether it widened a
    /// known one, its file and rule text, its roles with their concepts, its steps with the
    /// key-frames each was seen between, the observation's key-frames and motions.
    pub fn to_json(&self) -> serde_json::Value {
        let motions: Vec<serde_json::Value> = self
            .observation
            .motions
            .iter()
            .map(|m| {
                serde_json::json!({"from": m.from, "to": m.to, "primitive": m.primitive,
                               "typicality": m.typicality})
            })
            .collect();
        let t = &self.task;
        let role = |i: usize| t.roles[i].var.clone();
        let steps: Vec<serde_json::Value> = t
            .steps
            .iter()
            .enumerate()
            .map(|(i, st)| {
                let seen = self.observed.get(i);
                let (reference, zone) = match &st.placement {
                    crate::Destination::Relative { reference, .. } => {
                        (Some(role(*reference)), None)
                    }
                    crate::Destination::Zone { zone } => (None, Some(zone.clone())),
                    crate::Destination::Absolute { .. } => (None, None),
                };
                serde_json::json!({
                    "task": if t.is_composite() { t.step_name(i) } else { t.name.clone() },
                    "object": role(st.object),
                    "reference": reference,
                    "zone": zone,
                    "placement": match (&reference, &zone) {
                        (_, Some(_)) => "zone", (Some(_), None) => "relative", _ => "absolute" },
                    "seen_object": seen.map(|s| s.object.clone()),
                    "seen_reference": seen.and_then(|s| s.reference.as_ref().map(|r| r.0.clone())),
                    "from": seen.map(|s| s.from),
                    "to": seen.map(|s| s.to),
                })
            })
            .collect();
        serde_json::json!({
            "version": 1,
            "task": self.task.name,
            "widened": self.widened,
            "file": self.path,
            "rules": self.text,
            "roles": self.task.roles.iter().map(|r| serde_json::json!({
                "var": r.var, "learned_from": r.learned_from,
                "concepts": r.concepts.iter().map(|c| format!("{}:{}", c.0, c.1)).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "composite": self.task.is_composite(),
            "steps": steps,
            "keyframes": self.observation.keyframes,
            "motions": motions,
            "warnings": self.observation.warnings,
        })
    }
}

/// Checks that a learned task's text loads as rules, so that nothing unusable reaches kb/.
pub fn check_loads(task: &LearnedTask, text: &str) -> Result<(), ObserveError> {
    mimesis_logic::program::Program::from_sources(&[(
        format!("tasks/{}.rules", task.name),
        text.to_string(),
    )])
    .map(|_| ())
    .map_err(|d| ObserveError::Rules(d.to_string()))
}

/// Writes a learned task to `KB/tasks/NAME.rules` (atomically) after checking it loads.
pub fn save_task(task: &LearnedTask, kb: &Path) -> Result<(PathBuf, String), ObserveError> {
    let text = task.to_dsl();
    check_loads(task, &text)?;
    let path = TaskStore::new(kb).write(task)?;
    Ok((path, text))
}

/// The recording of a demonstration directory: `DIR/demo.avi`, or as a phone or camera names
/// it, `demo.mp4`, `demo.mkv` or `demo.mov`, or a ROS 2 bag: `demo.mcap`, else the directory's
/// only `*.mcap` file (rosbag2 names its files `NAME_0.mcap`) — the first that exists;
/// `demo.avi` when none does.
pub fn demo_video(dir: &Path) -> PathBuf {
    if let Some(p) = ["demo.avi", "demo.mp4", "demo.mkv", "demo.mov", "demo.mcap"]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.is_file())
    {
        return p;
    }
    let bags: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    match bags.as_slice() {
        [one] => one.clone(),
        _ => dir.join("demo.avi"),
    }
}

/// A learned task as recorded in the kb.
#[derive(Debug, Clone)]
pub struct Recorded {
    /// The task as written: widened with the kb's task of that name, if there was one.
    pub task: LearnedTask,
    /// `KB/tasks/NAME.rules`.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// Whether a known task was widened.
    pub widened: bool,
}

/// Records a newly learned task in the kb: learning a known task again widens it to what
/// both demonstrations share. The read, widen and write happen under the kb's lock
/// ([`mimesis_core::kb::lock`]), so learners running at once lose no demonstration.
pub fn record_task(task: LearnedTask, kb: &Path) -> Result<Recorded, ObserveError> {
    let _lock = mimesis_core::kb::lock(kb)?;
    let name = task.name.clone();
    let store = TaskStore::new(kb);
    let (task, widened) = match store.read(&name) {
        Ok(old_text) => {
            let old = super::widen::parse_learned(&name, &old_text)?;
            (super::widen::widen(&old, &task)?, true)
        }
        Err(TaskError::Unknown { .. }) => (task, false),
        Err(e) => return Err(e.into()),
    };
    let (path, text) = save_task(&task, kb)?;
    Ok(Recorded { task, path, text, widened })
}

/// Observes a demonstration directory ([`demo_video`] and `DIR/calibration.json`; never
/// `truth.json`), classifying its simple motions with the kb's Action Space when it has one.
#[cfg(feature = "vision")]
pub fn observe_demo(
    dir: &Path,
    knowledge: &Knowledge,
    progress: bool,
) -> Result<Observation, ObserveError> {
    observe_demo_zones(dir, knowledge, progress).map(|(o, _)| o)
}

/// [`observe_demo`] with the table's zones (the calibration's: the bins belong to the setup).
#[cfg(feature = "vision")]
pub fn observe_demo_zones(
    dir: &Path,
    knowledge: &Knowledge,
    progress: bool,
) -> Result<(Observation, Vec<Zone>), ObserveError> {
    let video = demo_video(dir);
    let calib = dir.join("calibration.json");
    for p in [&video, &calib] {
        if !p.is_file() {
            return Err(ObserveError::Missing(p.clone()));
        }
    }
    let calibration = mimesis_core::scene::Calibration::load(&calib)?;
    let opts = mimesis_perception::ObserveOptions { progress, ..Default::default() };
    let mut obs = mimesis_perception::observe_with(&video, &calibration, &opts)?;
    if let Some(actions) = &knowledge.actions {
        classify_motions(&mut obs, actions);
    }
    Ok((obs, calibration.zones))
}

/// Learns task `name` from the demonstration in `dir` and writes it to `KB/tasks/NAME.rules`.
/// When the kb already has a task of that name, it is widened to cover both demonstrations
/// (see [`super::widen`]). The name is checked first and nothing is written unless the whole
/// chain succeeds.
#[cfg(feature = "vision")]
pub fn learn_demo(dir: &Path, name: &str, kb: &Path) -> Result<Learned, ObserveError> {
    learn_demo_with(dir, name, kb, false)
}

/// [`learn_demo`] with a progress bar on stderr when `progress`.
#[cfg(feature = "vision")]
pub fn learn_demo_with(
    dir: &Path,
    name: &str,
    kb: &Path,
    progress: bool,
) -> Result<Learned, ObserveError> {
    super::task::check_name(name)?;
    let knowledge = Knowledge::load(kb)?;
    let (observation, zones) = observe_demo_zones(dir, &knowledge, progress)?;
    let task =
        task_from_observation(name, &observation, &zones, &knowledge, &dir.display().to_string())
            .map_err(|source| ObserveError::Learn { dir: dir.to_path_buf(), source })?;
    let Recorded { task, path, text, widened } = record_task(task, kb)?;
    let observed = observed_steps(&observation.objects_at_keyframes, &observation.hand, &zones)
        .unwrap_or_default();
    Ok(Learned { task, text, path, observation, zones, observed, widened })
}
