//! Imitation mode's plan search (paper §4): a task and a new scene → anchoring and the
//! engine's query → the best binding whose plan survives every check → absolute targets →
//! the simple motions generated from the Action Space (eq. 7) → a joint trajectory → checked
//! before anything moves ([`Decision`]); running it is [`crate::execute`]'s.
//!
//! The checks, in order, for each binding best first (the next binding is tried when one
//! fails; when none passes the answer is "cannot" with every binding's reason):
//! 1. the conceptual simulation of the plan ([`predict`]): the hand holds what it acts on, every
//!    placement stays on the table and clear of the other objects;
//! 2. the object fits between the fingers (its minor axis across the grip);
//! 3. a joint trajectory exists on one IK branch within the joint and speed limits
//!    (otherwise: which segment, where, and the IK's or the limit's reason);
//! 4. what forward kinematics predicts the trajectory does ([`mimesis_motor::predict_placement`]):
//!    it grasps this object (no other is nearer the fingers) and sets it down at the target
//!    within [`crate::ImitationParams::placement_tolerance`].

use serde::Serialize;

use super::composite::{subtask_spans, SubtaskPlan, SubtaskSpan};
use super::imitator::{ImitationError, Imitator};
use super::pick_place::PickPlacePlan;
use super::placements::equivalent_offsets;
use super::plan::{predict, zone_spots, Action};
use super::reason::{CandidateKind, Cannot, Reason, Rejection};
use super::trajectory::then;
use super::vars::ser_vars;
use mimesis_core::scene::{Scene, SCHEMA_VERSION};
use mimesis_logic::model::Model;
use mimesis_logic::query::{AnchoredFact, Binding, Want};
use mimesis_logic::situation::Situation;
use mimesis_motor::JointTrajectory;

/// A plan that passed every check: ready to run (the `plan.json` document).
#[derive(Debug, Clone, Serialize)]
pub struct ImitationPlan {
    /// Always 1.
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
    pub steps: Vec<PickPlacePlan>,
    /// The joint trajectory of the whole plan, from `start`.
    #[serde(skip)]
    pub trajectory: JointTrajectory,
    /// The configuration the trajectory starts from.
    pub start: Vec<f64>,
    /// The scene the conceptual simulation predicts at the end.
    pub predicted_scene: Scene,
    /// Better-scored bindings that failed a check.
    pub rejected: Vec<Rejection>,
    /// The steps of a composite task (its calls of other tasks), each checked on the scene
    /// predicted after the steps before it; empty for a plain task.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub calls: Vec<SubtaskPlan>,
}

/// The decision of imitation mode before anything moves.
#[derive(Debug, Clone)]
pub enum Decision {
    /// A checked plan.
    Ready(Box<ImitationPlan>),
    /// Why not.
    Cannot(Cannot),
}

/// A binding's plan, planned and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Each pick-and-place.
    pub steps: Vec<PickPlacePlan>,
    /// The whole joint trajectory.
    pub trajectory: JointTrajectory,
    /// The scene predicted at the end.
    pub predicted_scene: Scene,
    /// The composite's steps (empty for a plain task).
    pub calls: Vec<SubtaskPlan>,
}

/// Where the search of one binding's plan stands: the actions resolved so far (targets
/// chosen) and what they lead to.
struct Progress {
    /// The actions resolved so far.
    resolved: Vec<Action>,
    /// The scene predicted after them.
    scene: Scene,
    /// The arm's configuration after them.
    q: Vec<f64>,
    /// Their pick-and-places.
    steps: Vec<PickPlacePlan>,
    /// Their joint trajectory, joined.
    trajectory: Option<JointTrajectory>,
    /// The composite's steps begun so far.
    calls: Vec<SubtaskPlan>,
}

impl Imitator {
    /// Decides how to do `task` in `scene` from arm configuration `start`: a checked plan, or
    /// why not. Nothing moves.
    pub fn plan(
        &self,
        task: &str,
        scene: &Scene,
        start: &[f64],
    ) -> Result<Decision, ImitationError> {
        let params = self.task_params(task)?;
        let query = format!("{task}({})", params.join(", "));
        let sit = Situation { scene: scene.clone(), motions: Vec::new() };
        let mut model = Model::build(&self.program, &sit, self.concepts())?;
        let answer = model.query(&query, Want::All)?;
        if !answer.can_do {
            let why = self.no_binding(task, scene, answer.explanation);
            return Ok(Decision::Cannot(Cannot::NoBinding(why)));
        }
        let mut rejected = Vec::new();
        for b in &answer.bindings {
            match self.plan_typed(scene, start, b) {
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
                        start: start.to_vec(),
                        predicted_scene,
                        rejected,
                        calls,
                    })))
                }
                Err(reason) => {
                    rejected.push(Rejection { binding: b.vars.clone(), score: b.score, reason })
                }
            }
        }
        Ok(Decision::Cannot(Cannot::NoPlan { task: task.to_string(), rejected }))
    }

    /// A binding's typed plan ([`Binding::steps`]) as primitive actions, planned.
    fn plan_typed(
        &self,
        scene: &Scene,
        start: &[f64],
        b: &Binding,
    ) -> Result<(Vec<Action>, Planned), Reason> {
        let actions = b
            .steps
            .iter()
            .map(Action::try_from)
            .collect::<Result<Vec<Action>, _>>()
            .map_err(Reason::Action)?;
        let planned = self.plan_binding(scene, start, &actions, &subtask_spans(b))?;
        Ok((actions, planned))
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
        start: &[f64],
        actions: &[Action],
        calls: &[SubtaskSpan],
    ) -> Result<Planned, Reason> {
        let mut p = Progress {
            resolved: Vec::new(),
            scene: scene.clone(),
            q: start.to_vec(),
            steps: Vec::new(),
            trajectory: None,
            calls: Vec::new(),
        };
        for (ai, a) in actions.iter().enumerate() {
            for c in calls.iter().filter(|c| c.actions.start == ai) {
                self.check_subtask(&p.scene, c, p.calls.len())?;
                p.calls.push(SubtaskPlan {
                    index: c.index,
                    task: c.task.clone(),
                    args: c.args.clone(),
                    call: c.text(),
                    actions: [c.actions.start, c.actions.end],
                    steps: [p.steps.len(), p.steps.len()],
                    predicted_scene: p.scene.clone(),
                });
            }
            self.resolve(scene, &mut p, a)?;
            for c in p.calls.iter_mut().filter(|c| c.actions[1] == ai + 1) {
                c.steps[1] = p.steps.len();
                c.predicted_scene = p.scene.clone();
            }
        }
        let Some(trajectory) = p.trajectory else {
            return Err(Reason::NoTransfer);
        };
        let prediction = predict(scene, &p.resolved).map_err(Reason::Simulation)?;
        Ok(Planned {
            steps: p.steps,
            trajectory,
            predicted_scene: prediction.final_scene(scene).clone(),
            calls: p.calls,
        })
    }

    /// Resolves action `a` after those of `p` (on the plan's initial `scene`): the first of
    /// its candidates the conceptual simulation accepts and, for a transfer, whose
    /// pick-and-place passes the checks. The first candidate's reason when none does.
    fn resolve(&self, scene: &Scene, p: &mut Progress, a: &Action) -> Result<(), Reason> {
        let candidates = candidates(&p.scene, a);
        let is_transfer = matches!(
            a,
            Action::TransferRelative { .. }
                | Action::TransferAbsolute { .. }
                | Action::TransferZone { .. }
        );
        let mut first: Option<Reason> = None;
        for (cand, offset) in &candidates {
            let mut trial = p.resolved.clone();
            trial.push(cand.clone());
            let prediction = match predict(scene, &trial) {
                Ok(x) => x,
                Err(e) => {
                    first.get_or_insert(Reason::Simulation(e));
                    continue;
                }
            };
            if !is_transfer {
                p.resolved = trial;
                return Ok(());
            }
            let t = prediction.transfers.last().expect("a transfer was simulated").clone();
            let obj = p
                .scene
                .object(&t.object)
                .cloned()
                .ok_or_else(|| Reason::ObjectGone { object: t.object.clone() })?;
            let mut step = match self.plan_pick_place(&p.scene, &obj, t.to, &p.q) {
                Ok(s) => s,
                Err(e) => {
                    first.get_or_insert(e);
                    continue;
                }
            };
            p.q = step.trajectory.q(step.trajectory.points.len() - 1).to_vec();
            p.trajectory = Some(then(p.trajectory.take(), &step.trajectory));
            match cand {
                Action::TransferRelative { reference, .. } => {
                    step.reference = Some(reference.clone())
                }
                Action::TransferZone { zone, .. } => step.zone = Some(zone.clone()),
                _ => {}
            }
            step.offset = *offset;
            p.steps.push(step);
            for o in p.scene.objects.iter_mut().filter(|o| o.id == t.object) {
                o.pose = t.to;
            }
            p.resolved = trial;
            return Ok(());
        }
        let mut reason = first.expect("every candidate failed with a reason");
        if candidates.len() > 1 {
            let kind = match a {
                Action::TransferZone { .. } => CandidateKind::ZoneSpot,
                _ => CandidateKind::Placement,
            };
            reason =
                Reason::Candidates { first: Box::new(reason), others: candidates.len() - 1, kind };
        }
        Err(match p.calls.last() {
            Some(c) => Reason::InSubtask { index: c.index, reason: Box::new(reason) },
            None => reason,
        })
    }
}

/// The candidates of action `a` in `scene`, in the order they are tried, each with the
/// offset it resolves a relative transfer to: the placements equivalent to a relative
/// transfer's, the free spots of a zone transfer's zone, or the action itself.
fn candidates(scene: &Scene, a: &Action) -> Vec<(Action, Option<[f64; 3]>)> {
    match a {
        Action::TransferRelative { object, reference, offset } => {
            match (scene.object(object), scene.object(reference)) {
                (Some(o), Some(r)) => equivalent_offsets(o, r, *offset)
                    .into_iter()
                    .map(|off| {
                        let cand = Action::TransferRelative {
                            object: object.clone(),
                            reference: reference.clone(),
                            offset: Some(off),
                        };
                        (cand, Some(off))
                    })
                    .collect(),
                // Unknown ids: let the simulation name them.
                _ => vec![(a.clone(), None)],
            }
        }
        Action::TransferZone { object, zone, pose: None } => {
            let spots = match (scene.object(object), scene.zones.iter().find(|z| z.id == *zone)) {
                (Some(o), Some(z)) => zone_spots(scene, o, z),
                _ => Vec::new(),
            };
            if spots.is_empty() {
                // No zone, no object or no room: the simulation says which.
                return vec![(a.clone(), None)];
            }
            spots
                .into_iter()
                .map(|p| {
                    let cand = Action::TransferZone {
                        object: object.clone(),
                        zone: zone.clone(),
                        pose: Some(p),
                    };
                    (cand, None)
                })
                .collect()
        }
        _ => vec![(a.clone(), None)],
    }
}
