//! Composite tasks, step by step (issue 8): a task whose plan calls other tasks is planned
//! with every later step's precondition checked on the scene the conceptual simulation
//! predicts after the earlier steps (the paper's future work: the conceptual spaces as a
//! simulator), before anything moves; it is then executed one step at a time — run the
//! step, look at the scene again (the caller's eyes: in the simulated world, the world's
//! camera image perceived from pixels), check the step's goal on what is seen, and replan the
//! remaining steps from the seen scene, or stop and say why.

use std::ops::Range;

use serde::Serialize;

use super::execute::{
    arm_refused, concat, judge, message_json, miss_text, ImitationPlan, Imitator, Outcome,
    StepOutcome, StepPlan,
};
use mimesis_core::scene::{Scene, SceneObject};
use mimesis_logic::model::Model;
use mimesis_logic::query::{Binding, Want};
use mimesis_logic::situation::Situation;
use mimesis_motor::{Arm, JointTrajectory};

/// A call of another task in an instantiated plan: the step of a composite.
#[derive(Debug, Clone, PartialEq)]
pub struct CallSpan {
    /// The step's number in the composite, from 1.
    pub index: usize,
    /// The called task.
    pub task: String,
    /// Its arguments (object or zone ids, numbers as text).
    pub args: Vec<String>,
    /// Indices of its primitive actions in the plan.
    pub actions: Range<usize>,
}

impl CallSpan {
    /// The call as a query with constants, e.g. `line_up_step2(o3, o2)`.
    pub fn text(&self) -> String {
        format!("{}({})", self.task, self.args.join(", "))
    }
}

/// The steps of a binding: its outermost task calls, in plan order (a call inside another
/// call's range is part of that step).
pub fn calls_of(b: &Binding) -> Vec<CallSpan> {
    let mut calls: Vec<&mimesis_logic::query::SubtaskCall> = b.subtasks.iter().collect();
    calls.sort_by_key(|c| (c.steps.start, std::cmp::Reverse(c.steps.end)));
    let mut out: Vec<CallSpan> = Vec::new();
    for c in calls {
        if out.last().is_some_and(|l| c.steps.start < l.actions.end) {
            continue;
        }
        out.push(CallSpan {
            index: out.len() + 1,
            task: c.task.clone(),
            args: c.args.clone(),
            actions: c.steps.clone(),
        });
    }
    out
}

/// A planned step of a composite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CallPlan {
    /// The step's number in the composite, from 1.
    pub index: usize,
    /// The called task.
    pub task: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// The call as text.
    pub call: String,
    /// Its primitive actions: `[from, to)` indices into the plan.
    pub actions: [usize; 2],
    /// Its pick-and-places: `[from, to)` indices into the plan's `steps`.
    pub steps: [usize; 2],
    /// The scene the conceptual simulation predicts after it.
    #[serde(skip)]
    pub predicted_scene: Scene,
}

/// A composite's step whose precondition fails on the scene predicted before it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailedStep {
    /// The step's number, from 1.
    pub index: usize,
    /// The called task (e.g. `line_up_step2`).
    pub task: String,
    /// The call with its arguments (e.g. `line_up_step2(o3, o2)`).
    pub call: String,
    /// The precondition's literal after which no binding survives (the logic's
    /// explanation), when there is one.
    pub literal: Option<String>,
    /// One sentence for people.
    pub message: String,
}

/// Why a binding's plan was refused.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// For people.
    pub reason: String,
    /// The step whose precondition fails, when that is why.
    pub failed_step: Option<Box<FailedStep>>,
}

impl From<String> for Failure {
    fn from(reason: String) -> Failure {
        Failure { reason, failed_step: None }
    }
}

/// A binding's plan, planned and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// Each pick-and-place.
    pub steps: Vec<StepPlan>,
    /// The whole joint trajectory.
    pub trajectory: JointTrajectory,
    /// The scene predicted at the end.
    pub predicted_scene: Scene,
    /// The composite's steps (empty for a plain task).
    pub calls: Vec<CallPlan>,
}

/// How one step of a composite ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SubtaskOutcome {
    /// The step's number, from 1.
    pub index: usize,
    /// The called task.
    pub task: String,
    /// The call with its arguments.
    pub call: String,
    /// The arm ran it.
    pub executed: bool,
    /// Its goal holds on the scene perceived after it.
    pub goal_holds: bool,
    /// Its pick-and-places, judged on that scene.
    pub steps: Vec<StepOutcome>,
    /// It was planned again from the scene perceived after the step before it.
    pub replanned: bool,
    /// What happened, for people.
    pub message: String,
}

/// Largest distance (metres) between an object where it was expected and where it is seen
/// for the two to be the same object.
pub const SAME_OBJECT_DISTANCE: f64 = 0.06;

/// The scene `seen` with its objects named as in `expected`: each seen object takes the id
/// of the expected object it matches — nearest in position and alike in look (colour and
/// size, as perception's identities compare them), closest pairs first, within
/// [`SAME_OBJECT_DISTANCE`]; then, among those left, the one most alike in look wherever it
/// is (an object that is not where the plan expected it). Seen objects matching none keep
/// their ids (prefixed `new_` when that id is taken); expected objects matching none are
/// missing from the result. The
/// zones are `seen`'s, or `expected`'s when `seen` has none.
pub fn associate(expected: &Scene, seen: &Scene) -> Scene {
    use mimesis_perception::identity::{appearance_distance, position_distance};
    let mut id_of: Vec<Option<String>> = vec![None; seen.objects.len()];
    let mut used = vec![false; expected.objects.len()];
    // First where position and look agree; then, for what is left, by look alone (an object
    // that is not where it was expected: a step that did not have its effect).
    for stage in 0..2 {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (i, s) in seen.objects.iter().enumerate() {
            for (j, e) in expected.objects.iter().enumerate() {
                let d = position_distance(s, e);
                let app = appearance_distance(s, e);
                match stage {
                    0 if d <= SAME_OBJECT_DISTANCE && app < 6.0 => {
                        pairs.push((d / 0.01 + app, i, j))
                    }
                    1 if app < 3.0 => pairs.push((app + d / 0.2, i, j)),
                    _ => {}
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, i, j) in pairs {
            if id_of[i].is_none() && !used[j] {
                used[j] = true;
                id_of[i] = Some(expected.objects[j].id.clone());
            }
        }
    }
    let mut objects: Vec<SceneObject> = Vec::new();
    for (o, id) in seen.objects.iter().zip(&id_of) {
        let mut o = o.clone();
        match id {
            Some(id) => o.id = id.clone(),
            None if expected.object(&o.id).is_some() => o.id = format!("new_{}", o.id),
            None => {}
        }
        objects.push(o);
    }
    let zones = if seen.zones.is_empty() { expected.zones.clone() } else { seen.zones.clone() };
    Scene { objects, zones, ..seen.clone() }
}

impl Imitator {
    /// Checks a composite's step: its task's precondition with the call's arguments, on
    /// `scene` (the scene predicted before it). `done` steps come before it.
    pub(crate) fn check_call(
        &self,
        scene: &Scene,
        call: &CallSpan,
        done: usize,
    ) -> Result<(), Failure> {
        let text = call.text();
        let when = if done == 0 {
            "on the scene as it is".to_string()
        } else if done == 1 {
            "on the scene predicted after step 1".to_string()
        } else {
            format!("on the scene predicted after steps 1–{done}")
        };
        let fail = |literal: Option<String>, why: String| {
            let message = format!("step {} ({text}) cannot be done {when}: {why}", call.index);
            Failure {
                reason: message.clone(),
                failed_step: Some(Box::new(FailedStep {
                    index: call.index,
                    task: call.task.clone(),
                    call: text.clone(),
                    literal,
                    message,
                })),
            }
        };
        let sit = Situation { scene: scene.clone(), motions: Vec::new() };
        let mut model = Model::build(&self.program, &sit, self.concepts())
            .map_err(|e| fail(None, format!("the predicted scene is unusable: {e}")))?;
        let answer = model
            .query(&text, Want::Exists)
            .map_err(|e| fail(None, format!("its precondition cannot be asked: {e}")))?;
        if answer.can_do {
            return Ok(());
        }
        match answer.explanation {
            Some(e) => {
                let why = format!("{} does not hold", e.literal);
                Err(fail(Some(e.literal), why))
            }
            None => Err(fail(None, "its precondition does not hold".into())),
        }
    }

    /// Runs a checked composite plan one step at a time on `arm`: each step's trajectory,
    /// then `look` — the scene as seen now (pixels perceived again, in the simulated world) —
    /// named after the scene predicted ([`associate`]); the step's goal is judged on it, and
    /// the remaining steps are planned again from it and from where the arm is (their
    /// preconditions checked again on the scenes predicted from what is seen). Stops with an
    /// explanation when the arm refuses, the scene cannot be seen, a step did not have its
    /// effect, or the rest can no longer be done. A plan without steps runs whole, as
    /// [`Imitator::execute`] does.
    pub fn execute_steps<A: Arm + ?Sized>(
        &self,
        plan: &ImitationPlan,
        arm: &mut A,
        mut look: impl FnMut(&A) -> Result<Scene, String>,
    ) -> Outcome {
        if plan.calls.is_empty() {
            return self.execute(plan, arm, |a: &A| look(a));
        }
        let mut out = Outcome::planned(plan, 0.0);
        let total = plan.calls.len();
        let mut steps: Vec<StepPlan> = plan.steps.clone();
        let mut calls: Vec<CallPlan> = plan.calls.clone();
        let mut replanned = false;
        let mut k = 0;
        while k < calls.len() {
            let c = calls[k].clone();
            // The step's pick-and-places, with any primitive transfers before the next call.
            let lo = if k == 0 { 0 } else { c.steps[0] };
            let hi = calls.get(k + 1).map_or(steps.len(), |n| n.steps[0]);
            let mine = &steps[lo..hi];
            let Some(traj) = mine.iter().map(|s| s.trajectory.clone()).reduce(|a, b| concat(a, &b))
            else {
                k += 1;
                continue;
            };
            let mut sub = SubtaskOutcome {
                index: c.index,
                task: c.task.clone(),
                call: c.call.clone(),
                executed: false,
                goal_holds: false,
                steps: Vec::new(),
                replanned,
                message: String::new(),
            };
            let run = arm.execute(&traj);
            if let Err(e) = &run {
                sub.message = arm_refused(e);
                out.explanation = Some(message_json(format!(
                    "step {} of {total} ({}): {}",
                    c.index, c.call, sub.message
                )));
                out.subtasks.push(sub);
                break;
            }
            out.executed = true;
            sub.executed = true;
            out.executed_trajectory = Some(match out.executed_trajectory.take() {
                None => traj.clone(),
                Some(w) => concat(w, &traj),
            });
            out.duration = Some(out.duration.unwrap_or(0.0) + traj.duration());
            let seen = match look(arm) {
                Ok(s) => associate(&c.predicted_scene, &s),
                Err(e) => {
                    sub.message = format!("the scene could not be observed after it: {e}");
                    out.explanation = Some(message_json(format!(
                        "step {} of {total} ({}): {}",
                        c.index, c.call, sub.message
                    )));
                    out.subtasks.push(sub);
                    break;
                }
            };
            sub.steps = mine.iter().map(|s| judge(&seen, s)).collect();
            sub.goal_holds = sub.steps.iter().all(|s| s.holds);
            out.steps.extend(sub.steps.iter().cloned());
            out.final_scene = seen.clone();
            if !sub.goal_holds {
                let bad: Vec<String> =
                    sub.steps.iter().filter(|s| !s.holds).map(miss_text).collect();
                sub.message = format!("did not have its effect: {}", bad.join("; "));
                let rest = total - c.index;
                out.explanation = Some(message_json(format!(
                    "step {} of {total} ({}) did not have its effect: {}; stopped{}",
                    c.index,
                    c.call,
                    bad.join("; "),
                    if rest > 0 { format!(", {rest} step(s) not done") } else { String::new() }
                )));
                out.subtasks.push(sub);
                break;
            }
            sub.message = "its goal holds on the scene seen after it".into();
            out.subtasks.push(sub);
            if k + 1 == calls.len() {
                out.goal_holds = true;
                break;
            }
            // Replan the rest from what is seen and where the arm is.
            let next = &calls[k + 1];
            let off = next.actions[0];
            let rest_calls: Vec<CallSpan> = calls[k + 1..]
                .iter()
                .map(|c| CallSpan {
                    index: c.index,
                    task: c.task.clone(),
                    args: c.args.clone(),
                    actions: c.actions[0] - off..c.actions[1] - off,
                })
                .collect();
            match self.plan_binding(&seen, &arm.current(), &plan.actions[off..], &rest_calls) {
                Ok(p) => {
                    steps = p.steps;
                    calls = p.calls;
                    // The replanned rest's actions count from `off` in the whole plan.
                    for c in calls.iter_mut() {
                        c.actions = [c.actions[0] + off, c.actions[1] + off];
                    }
                    replanned = true;
                    k = 0;
                }
                Err(f) => {
                    out.explanation = Some(serde_json::json!({
                        "message": format!(
                            "after step {} of {total} the rest can no longer be done: {}",
                            c.index, f.reason
                        ),
                        "failed_step": f.failed_step,
                    }));
                    break;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape, Zone};

    fn obj(id: &str, h: f64, x: f64, y: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.04, b: 0.025, m: 4.0 },
            pose: Pose { x, y, theta: 0.0 },
            color: Hsv { h, s: 0.8, v: 0.8 },
        }
    }

    #[test]
    fn seen_objects_take_the_expected_ids() {
        let zone = Zone { id: "red_bin".into(), x: 0.2, y: 0.2, w: 0.16, h: 0.16, theta: 0.0 };
        let expected = Scene {
            objects: vec![
                obj("o1", 0.0, 0.3, 0.3),
                obj("o2", 120.0, 0.5, 0.3),
                obj("o3", 0.0, 0.9, 0.6),
            ],
            zones: vec![zone],
            ..Default::default()
        };
        // Perception's ids, a few mm off, o3 gone, a new object.
        let seen = Scene {
            objects: vec![
                obj("ps1", 2.0, 0.303, 0.298),
                obj("ps2", 118.0, 0.497, 0.305),
                obj("o1", 240.0, 0.7, 0.7),
            ],
            ..Default::default()
        };
        let a = associate(&expected, &seen);
        let ids: Vec<&str> = a.objects.iter().map(|o| o.id.as_str()).collect();
        assert_eq!(ids, ["o1", "o2", "new_o1"]);
        assert_eq!(a.zones.len(), 1);
        // Two alike objects swap places by less than the distance between them: position wins.
        let seen = Scene {
            objects: vec![obj("ps1", 0.0, 0.88, 0.6), obj("ps2", 0.0, 0.31, 0.3)],
            ..Default::default()
        };
        let a = associate(&expected, &seen);
        assert_eq!(a.objects[0].id, "o3");
        assert_eq!(a.objects[1].id, "o1");
    }
}
