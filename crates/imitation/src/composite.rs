//! Composite tasks (issue 8), what planning and execution share about them: the steps of a
//! task whose plan calls other tasks (its outermost calls, [`subtask_spans`]); each step's
//! precondition checked on the scene the conceptual simulation predicts before it (the
//! paper's future work: the conceptual spaces as a simulator — `Imitator::check_subtask`,
//! while planning, before anything moves); and what is seen after a step named after what was
//! predicted ([`associate`], while executing one step at a time:
//! [`Imitator::execute_steps`]).

use std::ops::Range;

use serde::Serialize;

use super::imitator::Imitator;
use super::reason::{FailedSubtask, PreconditionFailure, Reason};
use mimesis_core::scene::{Scene, SceneObject};
use mimesis_logic::model::Model;
use mimesis_logic::query::{Binding, Want};
use mimesis_logic::situation::Situation;

/// A call of another task in an instantiated plan: the step of a composite.
#[derive(Debug, Clone, PartialEq)]
pub struct SubtaskSpan {
    /// The step's number in the composite, from 1.
    pub index: usize,
    /// The called task.
    pub task: String,
    /// Its arguments (object or zone ids, numbers as text).
    pub args: Vec<String>,
    /// Indices of its primitive actions in the plan.
    pub actions: Range<usize>,
}

impl SubtaskSpan {
    /// The call as a query with constants, e.g. `line_up_step2(o3, o2)`.
    pub fn text(&self) -> String {
        format!("{}({})", self.task, self.args.join(", "))
    }
}

/// The steps of a binding: its outermost task calls, in plan order (a call inside another
/// call's range is part of that step).
pub fn subtask_spans(b: &Binding) -> Vec<SubtaskSpan> {
    let mut calls: Vec<&mimesis_logic::query::SubtaskCall> = b.subtasks.iter().collect();
    calls.sort_by_key(|c| (c.steps.start, std::cmp::Reverse(c.steps.end)));
    let mut out: Vec<SubtaskSpan> = Vec::new();
    for c in calls {
        if out.last().is_some_and(|l| c.steps.start < l.actions.end) {
            continue;
        }
        out.push(SubtaskSpan {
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
pub struct SubtaskPlan {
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
    /// `scene` (the scene predicted before it). `after` steps come before it.
    pub(crate) fn check_subtask(
        &self,
        scene: &Scene,
        call: &SubtaskSpan,
        after: usize,
    ) -> Result<(), Reason> {
        let text = call.text();
        let fail = |why: PreconditionFailure| {
            Reason::Precondition(Box::new(FailedSubtask {
                index: call.index,
                task: call.task.clone(),
                call: text.clone(),
                after,
                why,
            }))
        };
        let sit = Situation { scene: scene.clone(), motions: Vec::new() };
        let mut model = Model::build(&self.program, &sit, self.concepts())
            .map_err(|e| fail(PreconditionFailure::Unusable(e.into())))?;
        let answer = model
            .query(&text, Want::Exists)
            .map_err(|e| fail(PreconditionFailure::Unaskable(e.into())))?;
        if answer.can_do {
            return Ok(());
        }
        Err(fail(match answer.explanation {
            Some(e) => PreconditionFailure::Literal(e.literal),
            None => PreconditionFailure::Unexplained,
        }))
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
