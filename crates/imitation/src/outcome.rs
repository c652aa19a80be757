//! The result of imitation mode: a task that cannot be done here, or a checked plan given to
//! the arm and how it ended; serialised as the imitate JSON of docs/formats.md (`mimesis
//! imitate --json`, `outcome.json`).

use serde::ser::{Error as _, Serialize, SerializeMap, Serializer};

use super::generate::Choice;
use super::pick_place::PickPlacePlan;
use super::plan::{goal_holds, in_zone};
use super::reason::{Cannot, FailedSubtask, Miss, Rejection, Stop, SubtaskStop};
use super::search::ImitationPlan;
use super::vars::VarsMap;
use mimesis_core::scene::{Pose, Scene, SCHEMA_VERSION};
use mimesis_logic::query::Explanation;
use mimesis_motor::JointTrajectory;

/// The result of imitation mode (the imitate JSON).
#[derive(Debug, Clone)]
pub enum Outcome {
    /// No plan passed the checks: nothing moved.
    Cannot(Box<CannotOutcome>),
    /// A checked plan was given to the arm.
    Ran(Box<Run>),
}

/// A task that cannot be done in a scene.
#[derive(Debug, Clone)]
pub struct CannotOutcome {
    /// Why not.
    pub cannot: Cannot,
    /// The scene, as it was (nothing moved).
    pub scene: Scene,
    /// Warnings (e.g. a demonstration that could not be learned).
    pub warnings: Vec<String>,
}

/// A checked plan given to the arm, and how it ended.
#[derive(Debug, Clone)]
pub struct Run {
    /// The task.
    pub task: String,
    /// The binding used, keyed by the task's own variable names, in its parameter order.
    pub binding: Vec<(String, String)>,
    /// The binding's score.
    pub score: f64,
    /// The plan in primitive actions, as text.
    pub plan: Vec<String>,
    /// The simple motions generated (role, primitive, how chosen, typicality).
    pub motions: Vec<MotionSummary>,
    /// Path of the joint trajectory file, when one was written.
    pub trajectory: Option<String>,
    /// Path of the execution video, when one was written.
    pub video: Option<String>,
    /// Path of the execution's ROS 2 bag, when one was written (`imitate --bag`).
    pub bag: Option<String>,
    /// The scene after execution: as seen at the end, or the scene the plan predicts when
    /// nothing could be seen.
    pub final_scene: Scene,
    /// Each pick-and-place's target and how it ended.
    pub steps: Vec<PickPlaceOutcome>,
    /// A composite's steps, executed one at a time, each judged on the scene perceived after
    /// it (empty for a plain task).
    pub subtasks: Vec<SubtaskOutcome>,
    /// Seconds of motion the arm was given.
    pub duration: f64,
    /// Warnings.
    pub warnings: Vec<String>,
    /// The joint trajectories the arm ran, joined (a composite's steps as replanned), when
    /// they differ from the plan's.
    pub executed_trajectory: Option<JointTrajectory>,
    /// Why it did not end with the goal holding; `None` when every step's goal holds on the
    /// scene seen after it.
    pub stop: Option<Stop>,
}

/// How one pick-and-place ended on the scene seen after it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PickPlaceOutcome {
    /// The object.
    pub object: String,
    /// Its target.
    pub target: Pose,
    /// Where it ended (`None`: no longer seen).
    pub actual: Option<Pose>,
    /// Position error, metres.
    pub position_error: Option<f64>,
    /// Orientation error modulo the shape's symmetry, radians.
    pub orientation_error: Option<f64>,
    /// The step's goal holds: within 1 cm and 10° of the target; for a zone transfer, the
    /// object's centre inside the zone.
    pub holds: bool,
    /// The zone of a zone transfer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zone: Option<String>,
}

/// How one step of a composite ended (JSON: `{index, task, call, executed, goal_holds,
/// steps, replanned, message}`).
#[derive(Debug, Clone)]
pub struct SubtaskOutcome {
    /// The step's number, from 1.
    pub index: usize,
    /// The called task.
    pub task: String,
    /// The call with its arguments.
    pub call: String,
    /// Its pick-and-places, judged on the scene perceived after it.
    pub steps: Vec<PickPlaceOutcome>,
    /// It was planned again from the scene perceived after the step before it.
    pub replanned: bool,
    /// What stopped it; `None` when its goal holds on the scene seen after it.
    pub stop: Option<SubtaskStop>,
}

/// A generated simple motion, in brief.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MotionSummary {
    /// The object of the step.
    pub object: String,
    /// `reach` or `transfer`.
    pub role: String,
    /// The primitive followed.
    pub primitive: String,
    /// How it was chosen.
    pub choice: Choice,
    /// Typicality of the generated point in the primitive's region.
    pub typicality: f64,
    /// Number of straight legs handed to the motor.
    pub legs: usize,
}

impl SubtaskOutcome {
    /// The arm ran it.
    pub fn executed(&self) -> bool {
        !matches!(self.stop, Some(SubtaskStop::ArmRefused(_)))
    }

    /// Its goal holds on the scene perceived after it.
    pub fn goal_holds(&self) -> bool {
        self.stop.is_none()
    }

    /// What happened, for people.
    pub fn message(&self) -> String {
        match &self.stop {
            None => "its goal holds on the scene seen after it".to_string(),
            Some(s) => s.to_string(),
        }
    }
}

impl Run {
    /// The run of a ready plan before the arm moves: `duration` seconds of motion, the
    /// scene the plan predicts, no verdict yet (the caller sets [`Run::stop`]).
    pub(crate) fn planned(plan: &ImitationPlan, duration: f64) -> Run {
        Run {
            task: plan.task.clone(),
            binding: plan.binding.clone(),
            score: plan.score,
            plan: plan.plan.clone(),
            motions: motion_summaries(plan),
            trajectory: None,
            video: None,
            bag: None,
            final_scene: plan.predicted_scene.clone(),
            steps: Vec::new(),
            subtasks: Vec::new(),
            duration,
            warnings: Vec::new(),
            executed_trajectory: None,
            stop: None,
        }
    }

    /// The arm ran the trajectory (a composite: at least one of its steps).
    pub fn executed(&self) -> bool {
        match &self.stop {
            None | Some(Stop::GoalNotHeld(_) | Stop::RestImpossible { .. }) => true,
            Some(Stop::ArmRefused(_)) => false,
            Some(Stop::Unobserved { ran, .. }) => *ran,
            Some(Stop::Subtask { why: SubtaskStop::ArmRefused(_), .. }) => {
                self.subtasks.iter().any(SubtaskOutcome::executed)
            }
            Some(Stop::Subtask { .. }) => true,
        }
    }

    /// The goal holds on the final scene (every moved object within 1 cm and 10° of its
    /// target; a composite: every step's goal on the scene seen after it).
    pub fn goal_holds(&self) -> bool {
        self.stop.is_none()
    }

    /// Why not, for people, when the goal does not hold.
    pub fn message(&self) -> Option<String> {
        self.stop.as_ref().map(|s| s.to_string())
    }
}

impl Outcome {
    /// The outcome of a task that cannot be done in `scene`: nothing executed, the scene
    /// unchanged.
    pub fn cannot(cannot: Cannot, scene: Scene) -> Outcome {
        Outcome::Cannot(Box::new(CannotOutcome { cannot, scene, warnings: Vec::new() }))
    }

    /// The task.
    pub fn task(&self) -> &str {
        match self {
            Outcome::Cannot(c) => c.cannot.task(),
            Outcome::Ran(r) => &r.task,
        }
    }

    /// Why not, when the task cannot be done.
    pub fn cannot_reason(&self) -> Option<&Cannot> {
        match self {
            Outcome::Cannot(c) => Some(&c.cannot),
            Outcome::Ran(_) => None,
        }
    }

    /// The run, when a plan passed the checks.
    pub fn run(&self) -> Option<&Run> {
        match self {
            Outcome::Cannot(_) => None,
            Outcome::Ran(r) => Some(r),
        }
    }

    /// A binding matched and its plan passed every check.
    pub fn can_do(&self) -> bool {
        matches!(self, Outcome::Ran(_))
    }

    /// The arm ran the trajectory.
    pub fn executed(&self) -> bool {
        self.run().is_some_and(Run::executed)
    }

    /// The goal holds on the final scene.
    pub fn goal_holds(&self) -> bool {
        self.run().is_some_and(Run::goal_holds)
    }

    /// True when no binding matched: a demonstration is needed.
    pub fn needs_demonstration(&self) -> bool {
        self.cannot_reason().is_some_and(Cannot::needs_demonstration)
    }

    /// The binding used (empty when it cannot).
    pub fn binding(&self) -> &[(String, String)] {
        self.run().map_or(&[], |r| &r.binding)
    }

    /// The plan in primitive actions, as text (empty when it cannot).
    pub fn plan(&self) -> &[String] {
        self.run().map_or(&[], |r| &r.plan)
    }

    /// The scene after execution (the scene as it was when nothing ran).
    pub fn final_scene(&self) -> &Scene {
        match self {
            Outcome::Cannot(c) => &c.scene,
            Outcome::Ran(r) => &r.final_scene,
        }
    }

    /// Each pick-and-place's target and how it ended (empty when it cannot).
    pub fn steps(&self) -> &[PickPlaceOutcome] {
        self.run().map_or(&[], |r| &r.steps)
    }

    /// A composite's steps as they ran (empty for a plain task or when it cannot).
    pub fn subtasks(&self) -> &[SubtaskOutcome] {
        self.run().map_or(&[], |r| &r.subtasks)
    }

    /// The warnings.
    pub fn warnings(&self) -> &[String] {
        match self {
            Outcome::Cannot(c) => &c.warnings,
            Outcome::Ran(r) => &r.warnings,
        }
    }

    /// The warnings, to add to.
    pub fn warnings_mut(&mut self) -> &mut Vec<String> {
        match self {
            Outcome::Cannot(c) => &mut c.warnings,
            Outcome::Ran(r) => &mut r.warnings,
        }
    }

    /// Why not, for people (the explanation's `message`), when it cannot be done or the goal
    /// does not hold.
    pub fn message(&self) -> Option<String> {
        match self {
            Outcome::Cannot(c) => Some(c.cannot.to_string()),
            Outcome::Ran(r) => r.message(),
        }
    }
}

/// How a pick-and-place ended on `scene`: at its target within the goal tolerance, or, for a
/// zone transfer, inside its zone (the errors to the planned spot are reported too).
pub(crate) fn judge(scene: &Scene, s: &PickPlacePlan) -> PickPlaceOutcome {
    match goal_holds(scene, &s.object, s.target) {
        Some((holds, d, r)) => PickPlaceOutcome {
            object: s.object.clone(),
            target: s.target,
            actual: scene.object(&s.object).map(|o| o.pose),
            position_error: Some(d),
            orientation_error: Some(r),
            holds: match &s.zone {
                Some(z) => in_zone(scene, &s.object, z).unwrap_or(false),
                None => holds,
            },
            zone: s.zone.clone(),
        },
        None => PickPlaceOutcome {
            object: s.object.clone(),
            target: s.target,
            actual: None,
            position_error: None,
            orientation_error: None,
            holds: false,
            zone: s.zone.clone(),
        },
    }
}

/// Why a pick-and-place's goal does not hold; `None` when it holds.
pub(crate) fn miss(s: &PickPlaceOutcome) -> Option<Miss> {
    if s.holds {
        return None;
    }
    let object = s.object.clone();
    Some(match (s.position_error, s.orientation_error, &s.zone) {
        (Some(_), Some(_), Some(zone)) => Miss::NotInZone { object, zone: zone.clone() },
        (Some(position_error), Some(orientation_error), None) => {
            Miss::OffTarget { object, position_error, orientation_error }
        }
        _ => Miss::Gone { object },
    })
}

fn motion_summaries(plan: &ImitationPlan) -> Vec<MotionSummary> {
    plan.steps
        .iter()
        .flat_map(|s| {
            s.motions.iter().map(|m| MotionSummary {
                object: s.object.clone(),
                role: m.role.clone(),
                primitive: m.primitive.clone(),
                choice: m.choice,
                typicality: m.typicality,
                legs: m.waypoints.len().saturating_sub(1),
            })
        })
        .collect()
}

impl Serialize for SubtaskOutcome {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(8))?;
        m.serialize_entry("index", &self.index)?;
        m.serialize_entry("task", &self.task)?;
        m.serialize_entry("call", &self.call)?;
        m.serialize_entry("executed", &self.executed())?;
        m.serialize_entry("goal_holds", &self.goal_holds())?;
        m.serialize_entry("steps", &self.steps)?;
        m.serialize_entry("replanned", &self.replanned)?;
        m.serialize_entry("message", &self.message())?;
        m.end()
    }
}

/// The imitate JSON as it goes on the wire: the flags derived from the outcome's state.
#[derive(serde::Serialize)]
struct Wire<'a> {
    version: u32,
    task: &'a str,
    can_do: bool,
    executed: bool,
    goal_holds: bool,
    binding: VarsMap<'a>,
    plan: &'a [String],
    trajectory: Option<&'a str>,
    video: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    bag: Option<&'a str>,
    final_scene: &'a Scene,
    explanation: Option<ExplanationJson<'a>>,
    needs_demonstration: bool,
    score: Option<f64>,
    steps: &'a [PickPlaceOutcome],
    motions: &'a [MotionSummary],
    duration: Option<f64>,
    warnings: &'a [String],
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    subtasks: &'a [SubtaskOutcome],
}

/// The `explanation` object: `message` (a sentence), plus the engine's `literal`,
/// `survivors`, `closest` when nothing matched, `rejected` (binding, reason) when plans were
/// refused, and `failed_step` when a composite's step is why.
#[derive(serde::Serialize)]
struct ExplanationWire<'a> {
    message: String,
    #[serde(flatten)]
    engine: Option<&'a Explanation>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rejected: Option<&'a [Rejection]>,
    /// Absent, or the step (`null` when the reason names none).
    #[serde(skip_serializing_if = "Option::is_none")]
    failed_step: Option<Option<&'a FailedSubtask>>,
}

/// The explanation, its keys in alphabetical order at every depth: the imitate JSON has
/// always had them so (it was assembled as a `serde_json::Value`, whose maps are sorted), and
/// readers comparing files byte for byte keep working.
struct ExplanationJson<'a>(ExplanationWire<'a>);

impl Serialize for ExplanationJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        serde_json::to_value(&self.0).map_err(S::Error::custom)?.serialize(s)
    }
}

fn explanation(o: &Outcome) -> Option<ExplanationJson<'_>> {
    let wire = match o {
        Outcome::Cannot(c) => {
            let rejected = c.cannot.rejected();
            ExplanationWire {
                message: c.cannot.to_string(),
                engine: c.cannot.explanation(),
                rejected: (!rejected.is_empty()).then_some(rejected),
                failed_step: c.cannot.failed_step().map(Some),
            }
        }
        Outcome::Ran(r) => {
            let stop = r.stop.as_ref()?;
            let failed_step = match stop {
                Stop::RestImpossible { reason, .. } => Some(reason.failed_subtask()),
                _ => None,
            };
            ExplanationWire { message: stop.to_string(), engine: None, rejected: None, failed_step }
        }
    };
    Some(ExplanationJson(wire))
}

impl Serialize for Outcome {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let run = self.run();
        Wire {
            version: SCHEMA_VERSION,
            task: self.task(),
            can_do: self.can_do(),
            executed: self.executed(),
            goal_holds: self.goal_holds(),
            binding: VarsMap(self.binding()),
            plan: self.plan(),
            trajectory: run.and_then(|r| r.trajectory.as_deref()),
            video: run.and_then(|r| r.video.as_deref()),
            bag: run.and_then(|r| r.bag.as_deref()),
            final_scene: self.final_scene(),
            explanation: explanation(self),
            needs_demonstration: self.needs_demonstration(),
            score: run.map(|r| r.score),
            steps: self.steps(),
            motions: run.map_or(&[], |r| &r.motions),
            duration: run.map(|r| r.duration),
            warnings: self.warnings(),
            subtasks: self.subtasks(),
        }
        .serialize(s)
    }
}
