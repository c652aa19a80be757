//! Imitation mode (paper §4): a task and a new scene → anchoring and the engine's query → the
//! best binding whose plan survives every check → absolute targets → the simple motions
//! generated from the Action Space (eq. 7) → a joint trajectory → checked before anything
//! moves → executed by an [`Arm`] → the outcome judged on the scene as it ends up.
//!
//! The checks, in order, for each binding best first (the next binding is tried when one
//! fails; when none passes the answer is "cannot" with every binding's reason):
//! 1. the conceptual simulation of the plan ([`predict`]): the hand holds what it acts on, every
//!    placement stays on the table and clear of the other objects;
//! 2. the object fits between the fingers (its minor axis across the grip);
//! 3. a joint trajectory exists on one IK branch within the joint and speed limits
//!    (otherwise: which segment, where, and the IK's or the limit's reason);
//! 4. what forward kinematics predicts the trajectory does ([`motor::predict_placement`]):
//!    it grasps this object (no other is nearer the fingers) and sets it down at the target
//!    within [`ImitationParams::placement_tolerance`].
//!
//! This module knows no world: the arm is any [`Arm`], and the scene after execution comes
//! from a callback (a camera and perception in the lab, the simulated arm's scene here).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::generate::{generate_motion, Choice, GeneratedMotion};
use super::geometry::resolve_offset;
use super::plan::{
    default_offset, goal_holds, in_zone, predict, zone_spots, Action, GOAL_TOLERANCE, NEXT_TO_GAP,
};
use super::steps::{calls_of, CallPlan, CallSpan, FailedStep, Failure, Planned, SubtaskOutcome};
use mimesis_concepts::{ActionSpace, ConceptError, Knowledge};
use mimesis_core::geom::angle_diff_mod;
use mimesis_core::scene::{Pose, Scene, SceneObject, SCHEMA_VERSION};
use mimesis_logic::load::LoadError;
use mimesis_logic::model::{Model, ModelError};
use mimesis_logic::program::Program;
use mimesis_logic::query::{AnchoredFact, Explanation, QueryError, Want};
use mimesis_logic::situation::{Concepts, NoConcepts, Situation};
use mimesis_motor::primitives::{self, Primitive, Segment};
use mimesis_motor::{
    check_trajectory, grasp_choices, plan_trajectory, predict_placement, Arm, ArmError, Config,
    GraspChoice, JointTrajectory, Robot, RobotError, SamplingParams, ToolPose, TrajectoryError,
};

/// Tunables of imitation mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImitationParams {
    /// How the motor samples and times the plan (heights, speeds, control rate).
    pub sampling: SamplingParams,
    /// Largest distance (metres) between where FK predicts the object ends and its target.
    pub placement_tolerance: f64,
    /// Largest orientation difference (radians, modulo the half turn) between the FK
    /// prediction and the target.
    pub yaw_tolerance: f64,
}

impl Default for ImitationParams {
    /// 1 mm and 0.1°: FK and the plan agree far better than that when the plan is sound.
    fn default() -> Self {
        ImitationParams {
            sampling: SamplingParams::default(),
            placement_tolerance: 1e-3,
            yaw_tolerance: 0.1f64.to_radians(),
        }
    }
}

/// What keeps imitation from starting: bad input, named.
#[derive(Debug, thiserror::Error)]
pub enum ImitationError {
    /// The rules could not be loaded.
    #[error("{0}")]
    Rules(#[from] LoadError),
    /// The kb's concepts or Action Space could not be read.
    #[error("knowledge base: {0}")]
    Concepts(#[from] ConceptError),
    /// The kb has no Action Space to generate motions from.
    #[error("{} is missing: imitation generates its motions from the Action Space (build a kb with `mimesis kb build`)", path.display())]
    NoActionSpace {
        /// The file looked for.
        path: PathBuf,
    },
    /// The robot file could not be read.
    #[error("{0}")]
    Robot(#[from] RobotError),
    /// The query could not be asked (unknown task, wrong arity, concepts missing).
    #[error("{0}")]
    Query(#[from] QueryError),
    /// No task of this name (before any query is built).
    #[error("unknown task `{name}`; known tasks: {}", if known.is_empty() { "none".to_string() } else { known.join(", ") })]
    UnknownTask {
        /// The name asked for.
        name: String,
        /// The tasks the rules define.
        known: Vec<String>,
    },
    /// The scene has no object.
    #[error("the scene has no objects: there is nothing to match task `{task}` to")]
    EmptyScene {
        /// The task asked for.
        task: String,
    },
    /// The scene is unusable for the logic (e.g. duplicate ids).
    #[error("scene: {0}")]
    Scene(#[from] ModelError),
}

/// One pick-and-place of a plan, planned and checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepPlan {
    /// The object moved.
    pub object: String,
    /// The reference object of a relative transfer.
    pub reference: Option<String>,
    /// The zone of a zone transfer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zone: Option<String>,
    /// The offset `(dx, dy, dθ)` in the reference's frame the target was resolved from (one
    /// of the placements [`equivalent_offsets`] gives).
    pub offset: Option<[f64; 3]>,
    /// The object's pose before.
    pub from: Pose,
    /// Its target pose (absolute, table frame; a relative offset resolved against the
    /// reference as it is in this scene).
    pub target: Pose,
    /// Where FK predicts the trajectory leaves it.
    pub predicted: Pose,
    /// Distance between `predicted` and `target`, metres.
    pub predicted_error: f64,
    /// The simple motions generated from the Action Space (reach, transfer).
    pub motions: Vec<GeneratedMotion>,
    /// The motor's plan: reach, grasp, lift, transfer, lower, release, withdraw.
    pub segments: Vec<Segment>,
    /// The joint trajectory of this pick-and-place alone (from the configuration the
    /// previous one ends in).
    #[serde(skip)]
    pub trajectory: JointTrajectory,
}

/// A binding that was not used, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rejection {
    /// The binding (task variable → object).
    #[serde(serialize_with = "ser_vars")]
    pub binding: Vec<(String, String)>,
    /// Its score.
    pub score: f64,
    /// Why its plan was refused.
    pub reason: String,
    /// The step of a composite whose precondition fails on the predicted scene.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_step: Option<Box<FailedStep>>,
}

/// A plan that passed every check: ready to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImitationPlan {
    /// Always 1 (the `plan.json` document).
    pub version: u32,
    /// The task.
    pub task: String,
    /// The binding used (task variable → object), in the task's parameter order.
    #[serde(serialize_with = "ser_vars")]
    pub binding: Vec<(String, String)>,
    /// Its score (product of typicalities).
    pub score: f64,
    /// The plan in primitive actions, as the logic instantiated it (text, as shown).
    pub plan: Vec<String>,
    /// The same plan as data: what is planned and replanned.
    #[serde(skip)]
    pub actions: Vec<Action>,
    /// The anchored facts the binding rests on.
    pub grounding: Vec<AnchoredFact>,
    /// Each pick-and-place.
    pub steps: Vec<StepPlan>,
    /// The joint trajectory of the whole plan, from `start`.
    #[serde(skip)]
    pub trajectory: JointTrajectory,
    /// The configuration the trajectory starts from.
    pub start: Config,
    /// The scene the conceptual simulation predicts at the end.
    pub predicted_scene: Scene,
    /// Better-scored bindings that failed a check.
    pub rejected: Vec<Rejection>,
    /// The steps of a composite task (its calls of other tasks), each checked on the scene
    /// predicted after the steps before it; empty for a plain task.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub calls: Vec<CallPlan>,
}

/// Why a task cannot be done here.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cannot {
    /// The task.
    pub task: String,
    /// One sentence for people.
    pub message: String,
    /// The engine's explanation, when no binding matched.
    pub explanation: Option<Explanation>,
    /// Every binding that matched and why its plan was refused.
    pub rejected: Vec<Rejection>,
    /// True when no binding matched: a demonstration is needed (a robot that cannot reach is
    /// not helped by one).
    pub needs_demonstration: bool,
    /// The step of a composite that would fail (of the best binding), when that is why.
    pub failed_step: Option<Box<FailedStep>>,
}

/// The decision of imitation mode before anything moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    /// A checked plan.
    Ready(Box<ImitationPlan>),
    /// Why not.
    Cannot(Cannot),
}

/// How one step ended on the final scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepOutcome {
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

/// The result of imitation mode: the imitate JSON of docs/formats.md (paths filled in by the
/// caller that writes the files), with extensions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// Always 1.
    pub version: u32,
    /// The task.
    pub task: String,
    /// A binding matched and its plan passed every check.
    pub can_do: bool,
    /// The arm ran the trajectory.
    pub executed: bool,
    /// The goal holds on `final_scene` (every moved object within 1 cm and 10° of its target).
    pub goal_holds: bool,
    /// The binding used, keyed by the task's own variable names (empty when it cannot).
    #[serde(serialize_with = "ser_vars")]
    pub binding: Vec<(String, String)>,
    /// The plan in primitive actions (empty when it cannot).
    pub plan: Vec<String>,
    /// Path of the joint trajectory file, when one was written.
    pub trajectory: Option<String>,
    /// Path of the execution video, when one was written.
    pub video: Option<String>,
    /// The scene after execution (the scene as it was when nothing ran).
    pub final_scene: Scene,
    /// Why not, when it cannot or the goal does not hold: `message` (a sentence), plus the
    /// engine's `literal`, `survivors`, `closest` when nothing matched, and `rejected`
    /// (binding, reason) when plans were refused.
    pub explanation: Option<serde_json::Value>,
    /// True when no binding matched.
    pub needs_demonstration: bool,
    /// Extension: the binding's score.
    pub score: Option<f64>,
    /// Extension: each step's target and how it ended.
    pub steps: Vec<StepOutcome>,
    /// Extension: the simple motions generated (role, primitive, how chosen, typicality).
    pub motions: Vec<MotionSummary>,
    /// Extension: the trajectory's duration, seconds.
    pub duration: Option<f64>,
    /// Extension: warnings.
    pub warnings: Vec<String>,
    /// Extension: a composite's steps, executed one at a time, each judged on the scene
    /// perceived after it (empty for a plain task).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub subtasks: Vec<SubtaskOutcome>,
    /// The joint trajectories the arm ran, joined (a composite's steps as replanned), when
    /// they differ from the plan's.
    #[serde(skip)]
    pub executed_trajectory: Option<JointTrajectory>,
}

impl Outcome {
    /// The outcome of a ready plan before it runs: can do, nothing executed yet, the scene
    /// the plan predicts, `duration` seconds of motion.
    pub(crate) fn planned(plan: &ImitationPlan, duration: f64) -> Outcome {
        Outcome {
            version: SCHEMA_VERSION,
            task: plan.task.clone(),
            can_do: true,
            executed: false,
            goal_holds: false,
            binding: plan.binding.clone(),
            plan: plan.plan.clone(),
            trajectory: None,
            video: None,
            final_scene: plan.predicted_scene.clone(),
            explanation: None,
            needs_demonstration: false,
            score: Some(plan.score),
            steps: Vec::new(),
            motions: motion_summaries(plan),
            duration: Some(duration),
            warnings: Vec::new(),
            subtasks: Vec::new(),
            executed_trajectory: None,
        }
    }
}

/// A generated simple motion, in brief.
#[derive(Debug, Clone, PartialEq, Serialize)]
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

fn ser_vars<S: serde::Serializer>(v: &[(String, String)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(v.len()))?;
    for (k, x) in v {
        m.serialize_entry(k, x)?;
    }
    m.end()
}

/// Everything imitation mode needs: the rules, the concepts, the Action Space, the robot.
pub struct Imitator {
    /// The rules and learned tasks.
    pub program: Program,
    /// The colour and shape concepts (and the Action Space), when the kb has them.
    pub knowledge: Option<Knowledge>,
    /// The Action Space motions are generated from.
    pub actions: ActionSpace,
    /// The robot.
    pub robot: Robot,
    /// Tunables.
    pub params: ImitationParams,
}

impl Imitator {
    /// Loads `RULES/*.rules` and `KB/tasks/*.rules`, the concepts of `KB/concepts/`, the
    /// Action Space `KB/actions.json` (required) and the robot `KB/robots/puma560.json` (the
    /// built-in PUMA 560 when absent).
    pub fn load(rules: &Path, kb: &Path) -> Result<Imitator, ImitationError> {
        let program = Program::load_dirs(rules, kb)?;
        let knowledge =
            if kb.join("concepts").exists() { Some(Knowledge::load(kb)?) } else { None };
        let actions = match knowledge.as_ref().and_then(|k| k.actions.clone()) {
            Some(a) => a,
            None => {
                let path = ActionSpace::file(kb);
                if !path.exists() {
                    return Err(ImitationError::NoActionSpace { path });
                }
                ActionSpace::load(kb)?
            }
        };
        let robot_file = kb.join("robots").join("puma560.json");
        let robot = if robot_file.exists() { Robot::load(&robot_file)? } else { Robot::puma560() };
        Ok(Imitator { program, knowledge, actions, robot, params: ImitationParams::default() })
    }

    pub(crate) fn concepts(&self) -> &dyn Concepts {
        match &self.knowledge {
            Some(k) => k,
            None => &NoConcepts,
        }
    }

    /// The task's parameters, or the unknown-task error listing the known tasks.
    pub fn task_params(&self, task: &str) -> Result<Vec<String>, ImitationError> {
        self.program.task(task).map(|t| t.params().to_vec()).ok_or_else(|| {
            ImitationError::UnknownTask {
                name: task.to_string(),
                known: self.program.task_names().iter().map(|s| s.to_string()).collect(),
            }
        })
    }

    /// Decides how to do `task` in `scene` from arm configuration `start`: a checked plan, or
    /// why not. Nothing moves.
    pub fn plan(
        &self,
        task: &str,
        scene: &Scene,
        start: &Config,
    ) -> Result<Decision, ImitationError> {
        let params = self.task_params(task)?;
        if scene.objects.is_empty() {
            return Err(ImitationError::EmptyScene { task: task.to_string() });
        }
        let query = format!("{task}({})", params.join(", "));
        let sit = Situation { scene: scene.clone(), motions: Vec::new() };
        let mut model = Model::build(&self.program, &sit, self.concepts())?;
        let answer = model.query(&query, Want::All)?;
        if !answer.can_do {
            let message = cannot_sentence(self, task, scene, answer.explanation.as_ref());
            return Ok(Decision::Cannot(Cannot {
                task: task.to_string(),
                message,
                explanation: answer.explanation,
                rejected: Vec::new(),
                needs_demonstration: true,
                failed_step: None,
            }));
        }
        let mut rejected = Vec::new();
        for b in &answer.bindings {
            let calls = calls_of(b);
            let planned = b
                .steps
                .iter()
                .map(Action::try_from)
                .collect::<Result<Vec<Action>, _>>()
                .map_err(|e| Failure::from(e.to_string()))
                .and_then(|actions| {
                    let p = self.plan_binding(scene, start, &actions, &calls)?;
                    Ok((actions, p))
                });
            match planned {
                Ok((actions, Planned { steps, trajectory, predicted_scene, calls })) => {
                    return Ok(Decision::Ready(Box::new(ImitationPlan {
                        version: SCHEMA_VERSION,
                        task: task.to_string(),
                        binding: b.vars.clone(),
                        score: b.score,
                        plan: b.plan.clone(),
                        actions,
                        grounding: b.grounding.clone(),
                        steps,
                        trajectory,
                        start: *start,
                        predicted_scene,
                        rejected,
                        calls,
                    })))
                }
                Err(f) => rejected.push(Rejection {
                    binding: b.vars.clone(),
                    score: b.score,
                    reason: f.reason,
                    failed_step: f.failed_step,
                }),
            }
        }
        let n = rejected.len();
        let message = format!(
            "I can't do {task} here: {} matching binding{} but no plan passes the checks; {}",
            n,
            if n == 1 { "" } else { "s" },
            rejected
                .iter()
                .map(|r| format!("{}: {}", vars_text(&r.binding), r.reason))
                .collect::<Vec<_>>()
                .join("; ")
        );
        let failed_step = rejected.iter().find_map(|r| r.failed_step.clone());
        Ok(Decision::Cannot(Cannot {
            task: task.to_string(),
            message,
            explanation: None,
            rejected,
            needs_demonstration: false,
            failed_step,
        }))
    }

    /// Plans and checks one binding's plan; the reason it fails otherwise. The actions are
    /// resolved in order: each transfer's target is simulated in the conceptual space with
    /// what came before it ([`predict`]), then planned down to joints and checked; a relative
    /// transfer tries the placements equivalent to its offset ([`equivalent_offsets`]), a
    /// zone transfer the free spots of its zone ([`zone_spots`]), until one passes. Where a
    /// call of `calls` begins, the called task's precondition is checked (a query with the
    /// call's arguments) on the scene predicted after everything before it: the conceptual
    /// spaces as a simulator, before anything moves.
    pub(crate) fn plan_binding(
        &self,
        scene: &Scene,
        start: &Config,
        actions: &[Action],
        calls: &[CallSpan],
    ) -> Result<Planned, Failure> {
        let mut resolved: Vec<Action> = Vec::new();
        let mut cur = scene.clone();
        let mut q = *start;
        let mut steps: Vec<StepPlan> = Vec::new();
        let mut whole: Option<JointTrajectory> = None;
        let mut call_plans: Vec<CallPlan> = Vec::new();
        for (ai, a) in actions.iter().enumerate() {
            for c in calls.iter().filter(|c| c.actions.start == ai) {
                self.check_call(&cur, c, call_plans.len())?;
                call_plans.push(CallPlan {
                    index: c.index,
                    task: c.task.clone(),
                    args: c.args.clone(),
                    call: c.text(),
                    actions: [c.actions.start, c.actions.end],
                    steps: [steps.len(), steps.len()],
                    predicted_scene: cur.clone(),
                });
            }
            let candidates: Vec<(Action, Option<[f64; 3]>)> = match a {
                Action::TransferRelative { object, reference, offset } => {
                    match (cur.object(object), cur.object(reference)) {
                        (Some(o), Some(r)) => equivalent_offsets(o, r, *offset)
                            .into_iter()
                            .map(|off| {
                                (
                                    Action::TransferRelative {
                                        object: object.clone(),
                                        reference: reference.clone(),
                                        offset: Some(off),
                                    },
                                    Some(off),
                                )
                            })
                            .collect(),
                        // Unknown ids: let the simulation name them.
                        _ => vec![(a.clone(), None)],
                    }
                }
                Action::TransferZone { object, zone, pose: None } => {
                    let spots = match (cur.object(object), cur.zones.iter().find(|z| z.id == *zone))
                    {
                        (Some(o), Some(z)) => zone_spots(&cur, o, z),
                        _ => Vec::new(),
                    };
                    if spots.is_empty() {
                        // No zone, no object or no room: the simulation says which.
                        vec![(a.clone(), None)]
                    } else {
                        spots
                            .into_iter()
                            .map(|p| {
                                (
                                    Action::TransferZone {
                                        object: object.clone(),
                                        zone: zone.clone(),
                                        pose: Some(p),
                                    },
                                    None,
                                )
                            })
                            .collect()
                    }
                }
                _ => vec![(a.clone(), None)],
            };
            let is_transfer = matches!(
                a,
                Action::TransferRelative { .. }
                    | Action::TransferAbsolute { .. }
                    | Action::TransferZone { .. }
            );
            let mut errors: Vec<String> = Vec::new();
            let mut done = false;
            for (cand, offset) in candidates.iter() {
                let mut trial = resolved.clone();
                trial.push(cand.clone());
                let prediction = match predict(scene, &trial) {
                    Ok(p) => p,
                    Err(e) => {
                        errors.push(e.to_string());
                        continue;
                    }
                };
                if !is_transfer {
                    resolved = trial;
                    done = true;
                    break;
                }
                let t = prediction.transfers.last().expect("a transfer was simulated").clone();
                let obj = cur
                    .object(&t.object)
                    .cloned()
                    .ok_or_else(|| Failure::from("the object vanished".to_string()))?;
                match self.plan_step(&cur, &obj, t.to, &q) {
                    Ok(mut step) => {
                        q = step.trajectory.q(step.trajectory.points.len() - 1);
                        whole = Some(match whole.take() {
                            None => step.trajectory.clone(),
                            Some(w) => concat(w, &step.trajectory),
                        });
                        match cand {
                            Action::TransferRelative { reference, .. } => {
                                step.reference = Some(reference.clone())
                            }
                            Action::TransferZone { zone, .. } => step.zone = Some(zone.clone()),
                            _ => {}
                        }
                        step.offset = *offset;
                        steps.push(step);
                        for o in cur.objects.iter_mut().filter(|o| o.id == t.object) {
                            o.pose = t.to;
                        }
                        resolved = trial;
                        done = true;
                        break;
                    }
                    Err(e) => errors.push(e),
                }
            }
            if !done {
                let mut msg = errors.first().cloned().unwrap_or_else(|| "no placement".into());
                if candidates.len() > 1 {
                    let what = if matches!(a, Action::TransferZone { .. }) {
                        "free spot"
                    } else {
                        "placement"
                    };
                    msg += &format!(
                        "; the {} other {what}{} {} fail{} too",
                        candidates.len() - 1,
                        if candidates.len() == 2 { "" } else { "s" },
                        if what == "placement" {
                            "equivalent under the reference's symmetry"
                        } else {
                            "in the zone"
                        },
                        if candidates.len() == 2 { "s" } else { "" }
                    );
                }
                let step = call_plans.last().map(|c| c.index);
                return Err(Failure {
                    reason: match step {
                        Some(k) => format!("step {k}: {msg}"),
                        None => msg,
                    },
                    failed_step: None,
                });
            }
            for c in call_plans.iter_mut().filter(|c| c.actions[1] == ai + 1) {
                c.steps[1] = steps.len();
                c.predicted_scene = cur.clone();
            }
        }
        let Some(whole) = whole else {
            return Err(Failure::from(
                "the plan moves no object (the robot executes transfers)".to_string(),
            ));
        };
        let final_scene = predict(scene, &resolved).map_err(|e| Failure::from(e.to_string()))?;
        Ok(Planned {
            steps,
            trajectory: whole,
            predicted_scene: final_scene.final_scene(scene).clone(),
            calls: call_plans,
        })
    }

    /// One pick-and-place of `obj` to `target` from configuration `start`, with its simple
    /// motions from the Action Space; tries the motor's [`grasp_choices`] in turn (least
    /// rotation first), as its planner does; checked as the module docs say.
    fn plan_step(
        &self,
        scene: &Scene,
        obj: &SceneObject,
        target: Pose,
        start: &Config,
    ) -> Result<StepPlan, String> {
        let g = self.robot.gripper();
        if 2.0 * obj.shape.b > g.max_opening + 1e-9 {
            return Err(format!(
                "{} is {:.1} cm across its minor axis, the gripper opens to {:.1} cm",
                obj.id,
                200.0 * obj.shape.b,
                100.0 * g.max_opening
            ));
        }
        let from = self.robot.tool_pose(start);
        let mut first_error: Option<String> = None;
        for GraspChoice { yaw, turn } in grasp_choices(from.theta, obj.pose.theta, target.theta) {
            let (segments, motions) =
                self.segments(from, &obj.pose, &target, yaw, turn).map_err(|e| {
                    format!("generating the motions of {} from the Action Space: {e}", obj.id)
                })?;
            let traj = match plan_trajectory(&self.robot, start, &segments, &self.params.sampling) {
                Ok(t) => t,
                Err(e) => {
                    first_error.get_or_insert_with(|| cannot_reach(&obj.id, &e));
                    continue;
                }
            };
            match self.check(scene, obj, &target, start, &traj) {
                Ok(predicted) => {
                    let predicted_error = (predicted.x - target.x).hypot(predicted.y - target.y);
                    return Ok(StepPlan {
                        object: obj.id.clone(),
                        reference: None,
                        zone: None,
                        offset: None,
                        from: obj.pose,
                        target,
                        predicted,
                        predicted_error,
                        motions,
                        segments,
                        trajectory: traj,
                    });
                }
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        Err(first_error.expect("four choices were tried"))
    }

    /// The motor's plan with the reach's and the transfer's planar paths generated from the
    /// Action Space; lift, grasp, lower, release and withdraw are the motor's primitives.
    fn segments(
        &self,
        from: ToolPose,
        object: &Pose,
        target: &Pose,
        yaw: f64,
        turn: f64,
    ) -> Result<(Vec<Segment>, Vec<GeneratedMotion>), ConceptError> {
        let p = &self.params.sampling.motion;
        let g = self.robot.gripper();
        // Reach: up to the approach height, across along the generated path (descending to
        // the approach height if it started higher), down to the grasp height.
        let up = from.at_height(from.z.max(p.approach_height));
        let reach_m = generate_motion(
            &self.actions,
            "reach",
            [up.x, up.y, up.theta],
            [object.x, object.y, yaw],
        )?;
        let mut w = vec![from, up];
        w.extend(at_heights(&reach_m.waypoints, up.z, p.approach_height).into_iter().skip(1));
        w.push(ToolPose::new(object.x, object.y, p.grasp_height, yaw));
        let reach =
            Segment { primitive: Primitive::Reach, waypoints: dedup(w), gripper: None, dwell: 0.0 };
        let grasp = primitives::grasp(reach.end(), g);
        let lift = primitives::lift(grasp.end(), p);
        let a = lift.end();
        let transfer_m = generate_motion(
            &self.actions,
            "transfer",
            [a.x, a.y, a.theta],
            [target.x, target.y, yaw + turn],
        )?;
        let transfer = Segment {
            primitive: Primitive::Transfer,
            waypoints: dedup(at_heights(&transfer_m.waypoints, a.z, p.carry_height)),
            gripper: None,
            dwell: 0.0,
        };
        let lower = primitives::lower(transfer.end(), p);
        let release = primitives::release(lower.end(), g);
        let withdraw = primitives::withdraw(release.end(), p);
        Ok((
            vec![reach, grasp, lift, transfer, lower, release, withdraw],
            vec![reach_m, transfer_m],
        ))
    }

    /// Checks a step's trajectory before anything moves; returns the object's pose FK
    /// predicts.
    fn check(
        &self,
        scene: &Scene,
        obj: &SceneObject,
        target: &Pose,
        start: &Config,
        traj: &JointTrajectory,
    ) -> Result<Pose, String> {
        check_trajectory(&self.robot, traj, start)
            .map_err(|e| format!("the trajectory for {} breaks a limit: {e}", obj.id))?;
        let Some(p) = predict_placement(&self.robot, traj, &obj.pose) else {
            return Err(format!("forward kinematics: the gripper would not close on {}", obj.id));
        };
        let d_target = (obj.pose.x - p.grasp.x).hypot(obj.pose.y - p.grasp.y);
        if let Some(other) = scene.objects.iter().find(|o| {
            o.id != obj.id && (o.pose.x - p.grasp.x).hypot(o.pose.y - p.grasp.y) < d_target
        }) {
            return Err(format!(
                "forward kinematics: the gripper would close nearer {} than {}",
                other.id, obj.id
            ));
        }
        let d = (p.object.x - target.x).hypot(p.object.y - target.y);
        let r = angle_diff_mod(p.object.theta, target.theta, std::f64::consts::PI);
        if d > self.params.placement_tolerance || r > self.params.yaw_tolerance {
            return Err(format!(
                "forward kinematics puts {} at ({:.4}, {:.4}, {:.3} rad), {:.1} mm and {:.2}° from its target ({:.4}, {:.4}, {:.3} rad)",
                obj.id, p.object.x, p.object.y, p.object.theta, d * 1000.0, r.to_degrees(),
                target.x, target.y, target.theta
            ));
        }
        Ok(p.object)
    }

    /// Runs a checked plan on `arm` and judges the outcome on the scene `scene_now` reports
    /// afterwards (the goal: every moved object within 1 cm and 10° of its target, modulo its
    /// shape's symmetry). `scene_now` also gives the scene when the arm refuses.
    pub fn execute<A: Arm + ?Sized>(
        &self,
        plan: &ImitationPlan,
        arm: &mut A,
        scene_now: impl FnOnce(&A) -> Result<Scene, String>,
    ) -> Outcome {
        let mut out = Outcome::planned(plan, plan.trajectory.duration());
        let run = arm.execute(&plan.trajectory);
        let seen = scene_now(arm);
        let scene = match seen {
            Ok(s) => s,
            Err(e) => {
                out.executed = run.is_ok();
                out.explanation = Some(message_json(format!(
                    "the scene could not be observed after execution: {e}"
                )));
                return out;
            }
        };
        out.final_scene = scene;
        let exec = match run {
            Ok(e) => e,
            Err(e) => {
                out.explanation = Some(message_json(arm_refused(&e)));
                return out;
            }
        };
        out.executed = true;
        for (step, g) in plan.steps.iter().zip(
            exec.gripper
                .iter()
                .filter(|g| g.command == mimesis_motor::GripperCommand::CloseUntilContact),
        ) {
            if let Some(held) = &g.object {
                if *held != step.object {
                    out.warnings.push(format!(
                        "the gripper closed on {held}, the plan meant {}",
                        step.object
                    ));
                }
            } else if !g.contact {
                out.warnings.push(format!("the gripper closed on nothing at {}", step.object));
            }
        }
        out.steps = plan.steps.iter().map(|s| judge(&out.final_scene, s)).collect();
        out.goal_holds = out.steps.iter().all(|s| s.holds);
        if !out.goal_holds {
            let bad: Vec<String> = out.steps.iter().filter(|s| !s.holds).map(miss_text).collect();
            out.explanation =
                Some(message_json(format!("the goal does not hold: {}", bad.join("; "))));
        }
        out
    }

    /// Imitation mode end to end: [`Imitator::plan`] from the arm's current configuration,
    /// then, when a plan passes, [`Imitator::execute`]. Bad input is an error; "cannot" is an
    /// outcome with `can_do: false` and its explanation.
    pub fn imitate<A: Arm + ?Sized>(
        &self,
        task: &str,
        scene: &Scene,
        arm: &mut A,
        scene_now: impl FnOnce(&A) -> Result<Scene, String>,
    ) -> Result<(Outcome, Option<Box<ImitationPlan>>), ImitationError> {
        match self.plan(task, scene, &arm.current())? {
            Decision::Ready(p) => {
                let o = self.execute(&p, arm, scene_now);
                Ok((o, Some(p)))
            }
            Decision::Cannot(c) => Ok((cannot_outcome(&c, scene), None)),
        }
    }
}

/// The outcome of a task that cannot be done: nothing executed, the scene unchanged.
pub fn cannot_outcome(c: &Cannot, scene: &Scene) -> Outcome {
    let mut e = serde_json::Map::new();
    e.insert("message".into(), c.message.clone().into());
    if let Some(x) = &c.explanation {
        if let Ok(serde_json::Value::Object(m)) = serde_json::to_value(x) {
            e.extend(m);
        }
    }
    if !c.rejected.is_empty() {
        e.insert("rejected".into(), serde_json::to_value(&c.rejected).unwrap_or_default());
    }
    if let Some(f) = &c.failed_step {
        e.insert("failed_step".into(), serde_json::to_value(f).unwrap_or_default());
    }
    Outcome {
        version: SCHEMA_VERSION,
        task: c.task.clone(),
        can_do: false,
        executed: false,
        goal_holds: false,
        binding: Vec::new(),
        plan: Vec::new(),
        trajectory: None,
        video: None,
        final_scene: scene.clone(),
        explanation: Some(serde_json::Value::Object(e)),
        needs_demonstration: c.needs_demonstration,
        score: None,
        steps: Vec::new(),
        motions: Vec::new(),
        duration: None,
        warnings: Vec::new(),
        subtasks: Vec::new(),
        executed_trajectory: None,
    }
}

pub(crate) fn message_json(m: String) -> serde_json::Value {
    serde_json::json!({ "message": m })
}

pub(crate) fn motion_summaries(plan: &ImitationPlan) -> Vec<MotionSummary> {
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

/// How a step ended on `scene`: at its target within the goal tolerance, or, for a zone
/// transfer, inside its zone (the errors to the planned spot are reported too).
pub(crate) fn judge(scene: &Scene, s: &StepPlan) -> StepOutcome {
    match goal_holds(scene, &s.object, s.target) {
        Some((holds, d, r)) => StepOutcome {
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
        None => StepOutcome {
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

/// Why a step's goal does not hold, for people.
pub(crate) fn miss_text(s: &StepOutcome) -> String {
    match (s.position_error, s.orientation_error, &s.zone) {
        (Some(_), Some(_), Some(z)) => format!("{} is not inside {z}", s.object),
        (Some(d), Some(r), None) => format!(
            "{} ended {:.1} mm and {:.1}° from its target (tolerance {:.0} mm, {:.0}°)",
            s.object,
            d * 1000.0,
            r.to_degrees(),
            GOAL_TOLERANCE.0 * 1000.0,
            GOAL_TOLERANCE.1.to_degrees()
        ),
        _ => format!("{} is no longer in the scene", s.object),
    }
}

pub(crate) fn arm_refused(e: &ArmError) -> String {
    format!("the arm refused the trajectory: {e}")
}

/// "can't reach": the trajectory error, said for people.
fn cannot_reach(object: &str, e: &TrajectoryError) -> String {
    match e {
        TrajectoryError::Unreachable { .. } => format!("can't reach for {object}: {e}"),
        TrajectoryError::BranchFlip { .. } | TrajectoryError::Jump { .. } => {
            format!("can't move {object} on one arm configuration: {e}")
        }
        TrajectoryError::TooFast { .. } => {
            format!("can't move {object} within the speed limits: {e}")
        }
        _ => format!("can't plan the motion of {object}: {e}"),
    }
}

fn at_heights(w: &[[f64; 3]], z0: f64, z1: f64) -> Vec<ToolPose> {
    let n = w.len().max(2) - 1;
    w.iter()
        .enumerate()
        .map(|(i, p)| ToolPose::new(p[0], p[1], z0 + (z1 - z0) * i as f64 / n as f64, p[2]))
        .collect()
}

fn dedup(mut w: Vec<ToolPose>) -> Vec<ToolPose> {
    w.dedup_by(|b, a| a.distance(b) < 1e-9 && (a.theta - b.theta).abs() < 1e-9);
    w
}

/// Appends trajectory `b` (which starts where `a` ends) to `a`.
pub(crate) fn concat(mut a: JointTrajectory, b: &JointTrajectory) -> JointTrajectory {
    let offset = a.points.len() - 1;
    let t0 = a.duration();
    let shift =
        |d: &mimesis_motor::RosDuration| mimesis_motor::RosDuration::from_secs(d.as_secs() + t0);
    for p in b.points.iter().skip(1) {
        let mut p = p.clone();
        p.time_from_start = shift(&p.time_from_start);
        a.points.push(p);
    }
    for e in &b.gripper_events {
        a.gripper_events.push(mimesis_motor::GripperEvent {
            time_from_start: shift(&e.time_from_start),
            command: e.command,
        });
    }
    for s in &b.segments {
        let mut s = *s;
        s.start_index += offset;
        s.end_index += offset;
        a.segments.push(s);
    }
    a
}

pub(crate) fn vars_text(v: &[(String, String)]) -> String {
    v.iter().map(|(k, x)| format!("{k} = {x}")).collect::<Vec<_>>().join(", ")
}

/// The explanation of a failed match as one sentence, e.g. `I can't do place_next_to here:
/// no object is red ∧ rectangle (closest: o4, orange, typicality 0.41)`.
pub fn cannot_sentence(
    im: &Imitator,
    task: &str,
    scene: &Scene,
    e: Option<&Explanation>,
) -> String {
    let Some(e) = e else {
        return format!("I can't do {task} here: no binding of its variables satisfies it");
    };
    let (name, args) = split_atom(&e.literal);
    let anchored_domain = |pred: &str| im.program.anchored_domain(pred).map(|d| d.name());
    let mut reason = match (anchored_domain(name), args.as_slice()) {
        (Some(_), [var]) => {
            // Every anchored property the task asks of the same variable.
            let mut props: Vec<String> = Vec::new();
            if let Some(t) = im.program.task(task) {
                for text in t.precondition() {
                    let (n, a) = split_atom(text);
                    if a.len() == 1 && a[0] == *var && anchored_domain(n).is_some() {
                        let n = n.to_string();
                        if !props.contains(&n) {
                            props.push(n);
                        }
                    }
                }
            }
            if props.is_empty() {
                props.push(name.to_string());
            }
            format!("no object is {}", props.join(" ∧ "))
        }
        _ => format!(
            "no binding satisfies {} ({} satisf{} what comes before it)",
            e.literal,
            e.survivors,
            if e.survivors == 1 { "ies" } else { "y" }
        ),
    };
    if let Some(c) = e.closest.first() {
        // What the nearest miss is instead, in the failing literal's domain, and how typical
        // it is of the concept asked for.
        // Describe it by the literal it misses (which may differ from the first failing one).
        let missed = c.missing.first().map(|m| split_atom(m).0).unwrap_or(name);
        let described = anchored_domain(missed).and_then(|d| {
            let k = im.knowledge.as_ref()?;
            let o = scene.object(&c.object)?;
            let j = k.perceptual.classify(o);
            let is = match d {
                mimesis_concepts::COLOR => j.color.label().to_string(),
                mimesis_concepts::SHAPE => j.shape.label().to_string(),
                _ => return None,
            };
            let t = k.object_membership(d, missed, o).ok()?.typicality;
            Some(format!("{}, {is}, typicality {t:.2}", c.object))
        });
        reason += &match described {
            Some(d) => format!(" (closest: {d})"),
            None => format!(
                " (closest: {}, missing {}, typicality {:.2})",
                c.object,
                c.missing.join(", "),
                c.typicality
            ),
        };
    }
    format!("I can't do {task} here: {reason}")
}

fn split_atom(text: &str) -> (&str, Vec<&str>) {
    match text.find('(') {
        Some(i) if text.ends_with(')') => {
            (text[..i].trim(), text[i + 1..text.len() - 1].split(',').map(str::trim).collect())
        }
        _ => (text.trim(), Vec::new()),
    }
}

/// The binding as a map (for JSON built elsewhere).
pub fn binding_map(v: &[(String, String)]) -> BTreeMap<String, String> {
    v.iter().cloned().collect()
}

/// The placements equivalent to putting `obj` at `offset` (metres, radians, in the
/// reference's frame) from `reference`, the literal one first.
///
/// A reference's frame is only defined up to its shape's symmetry: perception cannot tell a
/// rectangle at θ from one at θ + π, and both superellipses are mirror-symmetric, so an
/// offset rotated by the reference's orientation period (π for elongated shapes, π/2 for
/// squarish ones, π/4 steps for circles) or mirrored across the reference's axis
/// (`(dx, −dy, −dθ)`) puts the two objects in a congruent configuration: the same relation.
/// Without an offset ("next to"), the candidates are [`default_offset`] (beside the
/// reference, on the side the object comes from), the other side, then the two ends, all
/// parallel and [`NEXT_TO_GAP`] apart. After the first, candidates come nearest the object
/// first (shortest transfer).
pub fn equivalent_offsets(
    obj: &SceneObject,
    reference: &SceneObject,
    offset: Option<[f64; 3]>,
) -> Vec<[f64; 3]> {
    use std::f64::consts::{FRAC_PI_4, TAU};
    let mut out: Vec<[f64; 3]> = match offset {
        Some(o) => {
            let period = reference.superellipse().symmetry_period().unwrap_or(FRAC_PI_4);
            let n = (TAU / period).round().max(1.0) as usize;
            let mut v = Vec::with_capacity(2 * n);
            for mirror in [false, true] {
                let base = if mirror { [o[0], -o[1], -o[2]] } else { o };
                for k in 0..n {
                    let (s, c) = (k as f64 * period).sin_cos();
                    v.push([
                        c * base[0] - s * base[1],
                        s * base[0] + c * base[1],
                        base[2] + k as f64 * period,
                    ]);
                }
            }
            v
        }
        None => {
            let d = default_offset(obj, reference);
            let along = reference.shape.a + obj.shape.a + NEXT_TO_GAP;
            vec![d, [0.0, -d[1], 0.0], [along, 0.0, 0.0], [-along, 0.0, 0.0]]
        }
    };
    // Drop duplicates (a mirror of a symmetric offset is itself).
    let mut uniq: Vec<[f64; 3]> = Vec::new();
    for c in out.drain(..) {
        let same = |u: &[f64; 3]| {
            (u[0] - c[0]).abs() < 1e-9
                && (u[1] - c[1]).abs() < 1e-9
                && mimesis_core::geom::wrap_angle(u[2] - c[2]).abs() < 1e-9
        };
        if !uniq.iter().any(same) {
            uniq.push(c);
        }
    }
    let dist = |off: &[f64; 3]| {
        let (x, y, _) = resolve_offset(reference, *off);
        (x - obj.pose.x).hypot(y - obj.pose.y)
    };
    uniq[1..].sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    uniq
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Shape};
    use proptest::prelude::*;

    fn obj(id: &str, a: f64, b: f64, m: f64, x: f64, y: f64, theta: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a, b, m },
            pose: Pose { x, y, theta },
            color: Hsv { h: 55.0, s: 0.9, v: 0.9 },
        }
    }

    fn placed(o: &SceneObject, r: &SceneObject, off: [f64; 3]) -> SceneObject {
        let (x, y, theta) = resolve_offset(r, off);
        SceneObject { pose: Pose { x, y, theta }, ..o.clone() }
    }

    proptest! {
        /// The placements equivalent under the reference's symmetry are congruent: the same
        /// distance between the centres and the same gap between the outlines as the literal
        /// one (references whose symmetry is exact: elongated, or a = b).
        #[test]
        fn equivalent_offsets_are_congruent(
            elongated in any::<bool>(),
            b in 0.02f64..0.04, aspect in 1.3f64..2.2, m in 2.0f64..8.0,
            ob in 0.02f64..0.03, oaspect in 1.0f64..2.0,
            rt in -3.0f64..3.0, dir in -3.2f64..3.2, dist in 0.09f64..0.2, dt in -1.5f64..1.5,
        ) {
            let a = if elongated { b * aspect } else { b };
            // a = b: a true circle (m = 2) or a square (m ≥ 2.6); symmetry_period treats m
            // within 0.3 of 2 as a circle, whose π/4 steps are then only nearly symmetries.
            let m = if !elongated && m < 2.6 { 2.0 } else { m };
            let r = obj("r", a, b, m, 0.6, 0.4, rt);
            let o = obj("o", ob * oaspect, ob, 6.0, 0.3, 0.2, 0.0);
            let off = [dist * dir.cos(), dist * dir.sin(), dt];
            let cands = equivalent_offsets(&o, &r, Some(off));
            prop_assert_eq!(cands[0], off);
            // Elongated: D2 (4 placements); squares: D4 (8); circles: π/4 steps and mirrors (16);
            // fewer when a mirror image is the offset itself.
            let n = if elongated { 4 } else if (m - 2.0).abs() < 0.3 { 16 } else { 8 };
            prop_assert!(cands.len() <= n && cands.len() * 2 >= n, "{} of {}", cands.len(), n);
            let g0 = placed(&o, &r, off).superellipse().gap(&r.superellipse());
            for c in &cands {
                prop_assert!((c[0].hypot(c[1]) - dist).abs() < 1e-9);
                let g = placed(&o, &r, *c).superellipse().gap(&r.superellipse());
                prop_assert!((g - g0).abs() < 1e-3, "gap {} vs {}", g, g0);
            }
        }

        /// "Next to" without an offset: both sides and both ends, all parallel to the
        /// reference with NEXT_TO_GAP between the outlines.
        #[test]
        fn next_to_candidates_keep_the_gap(
            b in 0.02f64..0.03, aspect in 1.5f64..2.2, m in 4.0f64..8.0, rt in -3.0f64..3.0,
            ox in 0.1f64..1.1, oy in 0.1f64..0.7,
        ) {
            let r = obj("r", b * aspect, b, m, 0.6, 0.4, rt);
            let o = obj("o", 0.025 * aspect, 0.025, m, ox, oy, 0.3);
            let cands = equivalent_offsets(&o, &r, None);
            prop_assert_eq!(cands.len(), 4);
            prop_assert_eq!(cands[0], default_offset(&o, &r));
            for c in &cands {
                let g = placed(&o, &r, *c).superellipse().gap(&r.superellipse());
                prop_assert!((g - NEXT_TO_GAP).abs() < 1e-3, "gap {}", g);
            }
        }
    }
}
