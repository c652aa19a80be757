//! Why a task cannot be done, why a binding's plan was refused, why a run stopped: typed values
//! carried from where the failure happens to the caller, and said for people only by their
//! `Display` (the sentences of the imitate JSON, docs/formats.md, and of the CLI).

use std::fmt;
use std::sync::Arc;

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::plan::{ActionError, PlanError, GOAL_TOLERANCE};
use super::vars::{vars_text, VarsMap};
use mimesis_concepts::ConceptError;
use mimesis_core::scene::Pose;
use mimesis_logic::model::ModelError;
use mimesis_logic::query::{Explanation, QueryError};
use mimesis_motor::{ArmError, TrajectoryError};

/// Why one binding's plan was refused before anything moved (or why the rest of a composite
/// can no longer be planned after a step).
#[derive(Debug, Clone)]
pub enum Reason {
    /// A step of the logic's plan is not a primitive action imitation can run.
    Action(ActionError),
    /// The conceptual simulation refuses the plan (the hand, the table, collisions, zones).
    Simulation(PlanError),
    /// The object of a transfer is no longer in the scene the plan has reached.
    ObjectGone {
        /// Its id.
        object: String,
    },
    /// The object is too wide for the gripper across its minor axis.
    TooWide {
        /// The object.
        object: String,
        /// Its width across the minor axis, metres.
        width: f64,
        /// The gripper's largest opening, metres.
        opening: f64,
    },
    /// The Action Space could not generate the reach or the transfer.
    Generation {
        /// The object of the pick-and-place.
        object: String,
        /// The concepts' error.
        error: Arc<ConceptError>,
    },
    /// No joint trajectory exists for the motion (out of reach, a branch flip, too fast).
    Trajectory {
        /// The object of the pick-and-place.
        object: String,
        /// The motor's error: which segment, where, and why.
        error: TrajectoryError,
    },
    /// The trajectory breaks a joint or speed limit the arm checks.
    Limit {
        /// The object of the pick-and-place.
        object: String,
        /// The arm's check.
        error: ArmError,
    },
    /// Forward kinematics: the gripper would not close on the object.
    NoGrip {
        /// The object.
        object: String,
    },
    /// Forward kinematics: the gripper would close nearer another object.
    WrongObject {
        /// The object meant.
        object: String,
        /// The object nearer the fingers.
        nearer: String,
    },
    /// Forward kinematics sets the object down off its target.
    Misplaced {
        /// The object.
        object: String,
        /// Where FK puts it (table frame).
        predicted: Pose,
        /// Its target.
        target: Pose,
        /// Distance between the two, metres.
        distance: f64,
        /// Orientation difference modulo the half turn, radians.
        angle: f64,
    },
    /// Every candidate placement of a transfer failed: the first one's reason, and how many
    /// others were tried.
    Candidates {
        /// Why the first (literal) candidate failed.
        first: Box<Reason>,
        /// How many other candidates failed too.
        others: usize,
        /// What the candidates were.
        kind: CandidateKind,
    },
    /// A transfer of step `index` of a composite failed.
    InSubtask {
        /// The composite's step, from 1.
        index: usize,
        /// Why.
        reason: Box<Reason>,
    },
    /// The plan moves no object (the robot executes transfers).
    NoTransfer,
    /// A composite's step whose precondition fails on the scene predicted before it.
    Precondition(Box<FailedSubtask>),
}

/// What the candidate placements of a transfer were.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CandidateKind {
    /// The placements equivalent under the reference's symmetry (a relative transfer).
    Placement,
    /// The free spots of a zone (a zone transfer).
    ZoneSpot,
}

impl Reason {
    /// The composite's step whose precondition fails, when that is the reason.
    pub fn failed_subtask(&self) -> Option<&FailedSubtask> {
        match self {
            Reason::Precondition(f) => Some(f),
            _ => None,
        }
    }
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reason::Action(e) => write!(f, "{e}"),
            Reason::Simulation(e) => write!(f, "{e}"),
            Reason::ObjectGone { .. } => write!(f, "the object vanished"),
            Reason::TooWide { object, width, opening } => write!(
                f,
                "{object} is {:.1} cm across its minor axis, the gripper opens to {:.1} cm",
                100.0 * width,
                100.0 * opening
            ),
            Reason::Generation { object, error } => {
                write!(f, "generating the motions of {object} from the Action Space: {error}")
            }
            Reason::Trajectory { object, error } => match error {
                TrajectoryError::Unreachable { .. } => write!(f, "can't reach for {object}: {error}"),
                TrajectoryError::BranchFlip { .. } | TrajectoryError::Jump { .. } => {
                    write!(f, "can't move {object} on one arm configuration: {error}")
                }
                TrajectoryError::TooFast { .. } => {
                    write!(f, "can't move {object} within the speed limits: {error}")
                }
                _ => write!(f, "can't plan the motion of {object}: {error}"),
            },
            Reason::Limit { object, error } => {
                write!(f, "the trajectory for {object} breaks a limit: {error}")
            }
            Reason::NoGrip { object } => {
                write!(f, "forward kinematics: the gripper would not close on {object}")
            }
            Reason::WrongObject { object, nearer } => write!(
                f,
                "forward kinematics: the gripper would close nearer {nearer} than {object}"
            ),
            Reason::Misplaced { object, predicted: p, target: t, distance, angle } => write!(
                f,
                "forward kinematics puts {object} at ({:.4}, {:.4}, {:.3} rad), {:.1} mm and {:.2}° from its target ({:.4}, {:.4}, {:.3} rad)",
                p.x, p.y, p.theta, distance * 1000.0, angle.to_degrees(), t.x, t.y, t.theta
            ),
            Reason::Candidates { first, others, kind } => {
                let (what, among) = match kind {
                    CandidateKind::Placement => {
                        ("placement", "equivalent under the reference's symmetry")
                    }
                    CandidateKind::ZoneSpot => ("free spot", "in the zone"),
                };
                let one = *others == 1;
                write!(
                    f,
                    "{first}; the {others} other {what}{} {among} fail{} too",
                    if one { "" } else { "s" },
                    if one { "s" } else { "" }
                )
            }
            Reason::InSubtask { index, reason } => write!(f, "step {index}: {reason}"),
            Reason::NoTransfer => {
                write!(f, "the plan moves no object (the robot executes transfers)")
            }
            Reason::Precondition(s) => write!(f, "{s}"),
        }
    }
}

/// A composite's step whose precondition fails on the scene predicted before it (JSON
/// `failed_step`: `{index, task, call, literal, message}`).
#[derive(Debug, Clone)]
pub struct FailedSubtask {
    /// The step's number, from 1.
    pub index: usize,
    /// The called task (e.g. `line_up_step2`).
    pub task: String,
    /// The call with its arguments (e.g. `line_up_step2(o3, o2)`).
    pub call: String,
    /// How many steps come before it (0: it was checked on the scene as it is).
    pub after: usize,
    /// Why its precondition fails.
    pub why: PreconditionFailure,
}

/// Why a composite step's precondition fails on a predicted scene.
#[derive(Debug, Clone)]
pub enum PreconditionFailure {
    /// The predicted scene is unusable for the logic.
    Unusable(Arc<ModelError>),
    /// The precondition cannot be asked.
    Unaskable(Arc<QueryError>),
    /// No binding survives this literal of the precondition (the logic's explanation).
    Literal(String),
    /// The precondition does not hold, without an explanation.
    Unexplained,
}

impl FailedSubtask {
    /// The precondition's literal after which no binding survives, when the logic names it.
    pub fn literal(&self) -> Option<&str> {
        match &self.why {
            PreconditionFailure::Literal(l) => Some(l),
            _ => None,
        }
    }
}

impl fmt::Display for FailedSubtask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "step {} ({}) cannot be done ", self.index, self.call)?;
        match self.after {
            0 => write!(f, "on the scene as it is")?,
            1 => write!(f, "on the scene predicted after step 1")?,
            n => write!(f, "on the scene predicted after steps 1–{n}")?,
        }
        match &self.why {
            PreconditionFailure::Unusable(e) => {
                write!(f, ": the predicted scene is unusable: {e}")
            }
            PreconditionFailure::Unaskable(e) => {
                write!(f, ": its precondition cannot be asked: {e}")
            }
            PreconditionFailure::Literal(l) => write!(f, ": {l} does not hold"),
            PreconditionFailure::Unexplained => write!(f, ": its precondition does not hold"),
        }
    }
}

impl Serialize for FailedSubtask {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(5))?;
        m.serialize_entry("index", &self.index)?;
        m.serialize_entry("task", &self.task)?;
        m.serialize_entry("call", &self.call)?;
        m.serialize_entry("literal", &self.literal())?;
        m.serialize_entry("message", &self.to_string())?;
        m.end()
    }
}

/// A binding that was not used, and why (JSON: `{binding, score, reason, failed_step?}`).
#[derive(Debug, Clone)]
pub struct Rejection {
    /// The binding (task variable → object).
    pub binding: Vec<(String, String)>,
    /// Its score.
    pub score: f64,
    /// Why its plan was refused.
    pub reason: Reason,
}

impl Serialize for Rejection {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let failed = self.reason.failed_subtask();
        let mut m = s.serialize_map(Some(3 + usize::from(failed.is_some())))?;
        m.serialize_entry("binding", &VarsMap(&self.binding))?;
        m.serialize_entry("score", &self.score)?;
        m.serialize_entry("reason", &self.reason.to_string())?;
        if let Some(f) = failed {
            m.serialize_entry("failed_step", f)?;
        }
        m.end()
    }
}

/// Why a task cannot be done here: nothing is planned, nothing moves.
#[derive(Debug, Clone)]
pub enum Cannot {
    /// No binding of the task's variables satisfies its precondition: a demonstration is
    /// needed.
    NoBinding(NoBinding),
    /// Bindings matched, but every one's plan was refused (a robot that cannot reach is not
    /// helped by a demonstration).
    NoPlan {
        /// The task.
        task: String,
        /// Every binding that matched, best first, and why its plan was refused.
        rejected: Vec<Rejection>,
    },
}

impl Cannot {
    /// The task.
    pub fn task(&self) -> &str {
        match self {
            Cannot::NoBinding(n) => &n.task,
            Cannot::NoPlan { task, .. } => task,
        }
    }

    /// True when no binding matched: a demonstration is needed.
    pub fn needs_demonstration(&self) -> bool {
        matches!(self, Cannot::NoBinding(_))
    }

    /// The bindings that matched and were refused (empty when none matched).
    pub fn rejected(&self) -> &[Rejection] {
        match self {
            Cannot::NoBinding(_) => &[],
            Cannot::NoPlan { rejected, .. } => rejected,
        }
    }

    /// The engine's explanation, when no binding matched and it gave one.
    pub fn explanation(&self) -> Option<&Explanation> {
        match self {
            Cannot::NoBinding(n) => n.explained.as_ref().map(|e| &e.explanation),
            Cannot::NoPlan { .. } => None,
        }
    }

    /// The step of a composite that would fail, of the best binding refused for that.
    pub fn failed_step(&self) -> Option<&FailedSubtask> {
        self.rejected().iter().find_map(|r| r.reason.failed_subtask())
    }
}

impl fmt::Display for Cannot {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cannot::NoBinding(n) => write!(f, "{n}"),
            Cannot::NoPlan { task, rejected } => {
                let n = rejected.len();
                write!(
                    f,
                    "I can't do {task} here: {n} matching binding{} but no plan passes the checks; ",
                    if n == 1 { "" } else { "s" }
                )?;
                for (i, r) in rejected.iter().enumerate() {
                    let sep = if i == 0 { "" } else { "; " };
                    write!(f, "{sep}{}: {}", vars_text(&r.binding), r.reason)?;
                }
                Ok(())
            }
        }
    }
}

/// No binding of a task's variables satisfies its precondition, in the words of the concepts:
/// what the first failing literal asks and what the nearest miss is instead.
#[derive(Debug, Clone)]
pub struct NoBinding {
    /// The task.
    pub task: String,
    /// The engine's explanation and what it says, when it gave one.
    pub explained: Option<Explained>,
}

/// The engine's explanation of a failed match, with what it means for people.
#[derive(Debug, Clone)]
pub struct Explained {
    /// The engine's explanation (JSON: `literal`, `survivors`, `closest`).
    pub explanation: Explanation,
    /// What the failing literal asks.
    pub unmet: Unmet,
    /// The nearest miss, when there is one.
    pub closest: Option<Closest>,
}

/// What the first failing literal of a precondition asks.
#[derive(Debug, Clone, PartialEq)]
pub enum Unmet {
    /// Anchored properties of one object: every one the task asks of that variable (e.g.
    /// `red`, `rectangle`).
    Properties(Vec<String>),
    /// Any other literal, instantiated as the engine reports it.
    Literal {
        /// The literal.
        literal: String,
        /// How many bindings satisfy what comes before it.
        survivors: u64,
    },
}

/// The nearest miss of a failed match.
#[derive(Debug, Clone, PartialEq)]
pub enum Closest {
    /// Described in the missed concept's domain: what it is instead and how typical it is of
    /// the concept asked for.
    Described {
        /// The object.
        object: String,
        /// What it is in that domain (e.g. `orange`).
        is: String,
        /// Its typicality in the concept asked for.
        typicality: f64,
    },
    /// As the engine reports it: the literals it misses and the score of what it satisfies.
    Missing {
        /// The object.
        object: String,
        /// The literals it fails.
        missing: Vec<String>,
        /// The score of what it does satisfy.
        typicality: f64,
    },
}

impl fmt::Display for NoBinding {
    /// E.g. `I can't do place_next_to here: no object is red ∧ rectangle (closest: o4,
    /// orange, typicality 0.41)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let task = &self.task;
        let Some(e) = &self.explained else {
            return write!(f, "I can't do {task} here: no binding of its variables satisfies it");
        };
        match &e.unmet {
            Unmet::Properties(p) => write!(f, "I can't do {task} here: no object is {}", p.join(" ∧ "))?,
            Unmet::Literal { literal, survivors } => write!(
                f,
                "I can't do {task} here: no binding satisfies {literal} ({survivors} satisf{} what comes before it)",
                if *survivors == 1 { "ies" } else { "y" }
            )?,
        }
        match &e.closest {
            Some(Closest::Described { object, is, typicality }) => {
                write!(f, " (closest: {object}, {is}, typicality {typicality:.2})")
            }
            Some(Closest::Missing { object, missing, typicality }) => write!(
                f,
                " (closest: {object}, missing {}, typicality {typicality:.2})",
                missing.join(", ")
            ),
            None => Ok(()),
        }
    }
}

/// Why a step's goal does not hold on the scene seen after it.
#[derive(Debug, Clone, PartialEq)]
pub enum Miss {
    /// A zone transfer's object is not inside its zone.
    NotInZone {
        /// The object.
        object: String,
        /// The zone.
        zone: String,
    },
    /// The object ended farther from its target than the goal's tolerance.
    OffTarget {
        /// The object.
        object: String,
        /// Its distance from the target, metres.
        position_error: f64,
        /// Its orientation error modulo its shape's symmetry, radians.
        orientation_error: f64,
    },
    /// The object is no longer seen.
    Gone {
        /// The object.
        object: String,
    },
}

impl fmt::Display for Miss {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Miss::NotInZone { object, zone } => write!(f, "{object} is not inside {zone}"),
            Miss::OffTarget { object, position_error, orientation_error } => write!(
                f,
                "{object} ended {:.1} mm and {:.1}° from its target (tolerance {:.0} mm, {:.0}°)",
                position_error * 1000.0,
                orientation_error.to_degrees(),
                GOAL_TOLERANCE.0 * 1000.0,
                GOAL_TOLERANCE.1.to_degrees()
            ),
            Miss::Gone { object } => write!(f, "{object} is no longer in the scene"),
        }
    }
}

/// The misses, `; `-separated.
struct Misses<'a>(&'a [Miss]);

impl fmt::Display for Misses<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, m) in self.0.iter().enumerate() {
            write!(f, "{}{m}", if i == 0 { "" } else { "; " })?;
        }
        Ok(())
    }
}

/// Why the scene could not be seen after the arm moved: the eyes' own error, kept whole (a
/// camera and perception in the lab, the world's renderer and perception in the simulation).
#[derive(Debug, Clone, thiserror::Error)]
#[error(transparent)]
pub struct LookError(Arc<dyn std::error::Error + Send + Sync>);

impl LookError {
    /// Wraps the eyes' error.
    pub fn new(e: impl std::error::Error + Send + Sync + 'static) -> LookError {
        LookError(Arc::new(e))
    }

    /// The eyes' error (to downcast to the eyes' own type).
    pub fn inner(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        &*self.0
    }
}

/// Why a run did not end with the goal holding.
#[derive(Debug, Clone)]
pub enum Stop {
    /// The arm refused the plan's trajectory: nothing moved.
    ArmRefused(ArmError),
    /// The scene could not be seen after the arm ran (`ran`), or was refused (the look is
    /// what is reported: without it the scene is unknown).
    Unobserved {
        /// The eyes' error.
        error: LookError,
        /// Whether the arm ran the trajectory.
        ran: bool,
    },
    /// The goal does not hold on the scene seen at the end: the steps that missed.
    GoalNotHeld(Vec<Miss>),
    /// Step `index` of a composite of `total` steps stopped the run.
    Subtask {
        /// The step's number, from 1.
        index: usize,
        /// The composite's number of steps.
        total: usize,
        /// The step's call, e.g. `line_up_step1(o2, o1)`.
        call: String,
        /// What happened to it.
        why: SubtaskStop,
    },
    /// After step `index` of `total`, the rest of a composite can no longer be planned from
    /// the scene seen.
    RestImpossible {
        /// The step after which it was replanned, from 1.
        index: usize,
        /// The composite's number of steps.
        total: usize,
        /// Why the rest's plan is refused.
        reason: Box<Reason>,
    },
}

/// What stopped one step of a composite.
#[derive(Debug, Clone)]
pub enum SubtaskStop {
    /// The arm refused the step's trajectory.
    ArmRefused(ArmError),
    /// The scene could not be seen after it.
    Unobserved(LookError),
    /// It did not have its effect on the scene seen after it.
    Missed(Vec<Miss>),
}

impl fmt::Display for SubtaskStop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SubtaskStop::ArmRefused(e) => write!(f, "the arm refused the trajectory: {e}"),
            SubtaskStop::Unobserved(e) => {
                write!(f, "the scene could not be observed after it: {e}")
            }
            SubtaskStop::Missed(m) => write!(f, "did not have its effect: {}", Misses(m)),
        }
    }
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::ArmRefused(e) => write!(f, "the arm refused the trajectory: {e}"),
            Stop::Unobserved { error, .. } => {
                write!(f, "the scene could not be observed after execution: {error}")
            }
            Stop::GoalNotHeld(m) => write!(f, "the goal does not hold: {}", Misses(m)),
            Stop::Subtask { index, total, call, why: SubtaskStop::Missed(m) } => {
                let rest = total - index;
                write!(
                    f,
                    "step {index} of {total} ({call}) did not have its effect: {}; stopped",
                    Misses(m)
                )?;
                if rest > 0 {
                    write!(f, ", {rest} step(s) not done")?;
                }
                Ok(())
            }
            Stop::Subtask { index, total, call, why } => {
                write!(f, "step {index} of {total} ({call}): {why}")
            }
            Stop::RestImpossible { index, total, reason } => {
                write!(f, "after step {index} of {total} the rest can no longer be done: {reason}")
            }
        }
    }
}
