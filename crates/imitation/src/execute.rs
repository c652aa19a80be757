//! Imitation mode at the arm: a checked plan ([`crate::search`]) executed by any [`Arm`] and
//! judged on the scene as it ends up — whole, or a composite one step at a time, looking again
//! after each step and replanning the rest from what is seen.
//!
//! This module knows no world: the arm is any [`Arm`], and the scene after execution comes
//! from a callback (a camera and perception in the lab, the simulated arm's scene or the
//! world's camera in the simulation).

use super::composite::{associate, SubtaskPlan, SubtaskSpan};
use super::imitator::{ImitationError, Imitator};
use super::outcome::{judge, miss, Outcome, Run, SubtaskOutcome};
use super::pick_place::PickPlacePlan;
use super::plan::Action;
use super::reason::{LookError, Miss, Reason, Stop, SubtaskStop};
use super::search::{Decision, ImitationPlan};
use super::trajectory::{concat, then};
use mimesis_core::scene::Scene;
use mimesis_motor::{Arm, Execution, GripperCommand};

impl Imitator {
    /// Runs a checked plan on `arm` and judges the outcome on the scene `scene_now` reports
    /// afterwards (the goal: every moved object within 1 cm and 10° of its target, modulo its
    /// shape's symmetry). `scene_now` also gives the scene when the arm refuses.
    pub fn execute<A: Arm + ?Sized>(
        &self,
        plan: &ImitationPlan,
        arm: &mut A,
        scene_now: impl FnOnce(&A) -> Result<Scene, LookError>,
    ) -> Run {
        let mut out = Run::planned(plan, plan.trajectory.duration());
        let run = arm.execute(&plan.trajectory);
        out.final_scene = match scene_now(arm) {
            Ok(s) => s,
            Err(error) => {
                out.stop = Some(Stop::Unobserved { error, ran: run.is_ok() });
                return out;
            }
        };
        let exec = match run {
            Ok(e) => e,
            Err(e) => {
                out.stop = Some(Stop::ArmRefused(e));
                return out;
            }
        };
        out.warnings = gripper_warnings(&plan.steps, &exec);
        out.steps = plan.steps.iter().map(|s| judge(&out.final_scene, s)).collect();
        let misses: Vec<Miss> = out.steps.iter().filter_map(miss).collect();
        out.stop = (!misses.is_empty()).then_some(Stop::GoalNotHeld(misses));
        out
    }

    /// Runs a checked composite plan one step at a time on `arm`: each step's trajectory,
    /// then `look` — the scene as seen now (pixels perceived again, in the simulated world) —
    /// named after the scene predicted ([`associate`]); the step's goal is judged on it, and
    /// the remaining steps are planned again from it and from where the arm is (their
    /// preconditions checked again on the scenes predicted from what is seen). Stops with the
    /// reason when the arm refuses, the scene cannot be seen, a step did not have its effect,
    /// or the rest can no longer be done. A plan without steps runs whole, as
    /// [`Imitator::execute`] does.
    pub fn execute_steps<A: Arm + ?Sized>(
        &self,
        plan: &ImitationPlan,
        arm: &mut A,
        mut look: impl FnMut(&A) -> Result<Scene, LookError>,
    ) -> Run {
        if plan.calls.is_empty() {
            return self.execute(plan, arm, |a: &A| look(a));
        }
        let mut out = Run::planned(plan, 0.0);
        let total = plan.calls.len();
        let mut steps: Vec<PickPlacePlan> = plan.steps.clone();
        let mut calls: Vec<SubtaskPlan> = plan.calls.clone();
        let mut replanned = false;
        let mut k = 0;
        while k < calls.len() {
            let c = &calls[k];
            // The step's pick-and-places, with any primitive transfers before the next call.
            let lo = if k == 0 { 0 } else { c.steps[0] };
            let hi = calls.get(k + 1).map_or(steps.len(), |n| n.steps[0]);
            let mut sub = SubtaskOutcome {
                index: c.index,
                task: c.task.clone(),
                call: c.call.clone(),
                steps: Vec::new(),
                replanned,
                stop: None,
            };
            let seen = match run_subtask(arm, &mut look, &steps[lo..hi], c, &mut sub, &mut out) {
                Ran::Nothing => {
                    k += 1;
                    continue;
                }
                Ran::Stopped(why) => {
                    out.stop = Some(Stop::Subtask {
                        index: c.index,
                        total,
                        call: c.call.clone(),
                        why: why.clone(),
                    });
                    sub.stop = Some(why);
                    out.subtasks.push(sub);
                    return out;
                }
                Ran::Held(seen) => seen,
            };
            let index = c.index;
            out.subtasks.push(sub);
            if k + 1 == calls.len() {
                return out;
            }
            match self.replan(&plan.actions, &calls[k + 1..], &seen, &arm.current()) {
                Ok((rest_steps, rest_calls)) => {
                    (steps, calls) = (rest_steps, rest_calls);
                    replanned = true;
                    k = 0;
                }
                Err(reason) => {
                    let reason = Box::new(reason);
                    out.stop = Some(Stop::RestImpossible { index, total, reason });
                    return out;
                }
            }
        }
        // Only steps without a pick-and-place were left: every step that ran held.
        out
    }

    /// The rest of a composite planned again from the scene `seen` and the arm's
    /// configuration `q`: its pick-and-places and its steps, their actions counted in the
    /// whole plan `actions`.
    fn replan(
        &self,
        actions: &[Action],
        rest: &[SubtaskPlan],
        seen: &Scene,
        q: &[f64],
    ) -> Result<(Vec<PickPlacePlan>, Vec<SubtaskPlan>), Reason> {
        let off = rest[0].actions[0];
        let spans: Vec<SubtaskSpan> = rest
            .iter()
            .map(|c| SubtaskSpan {
                index: c.index,
                task: c.task.clone(),
                args: c.args.clone(),
                actions: c.actions[0] - off..c.actions[1] - off,
            })
            .collect();
        let p = self.plan_binding(seen, q, &actions[off..], &spans)?;
        let mut calls = p.calls;
        for c in calls.iter_mut() {
            c.actions = [c.actions[0] + off, c.actions[1] + off];
        }
        Ok((p.steps, calls))
    }

    /// Imitation mode end to end: [`Imitator::plan`] from the arm's current configuration,
    /// then, when a plan passes, [`Imitator::execute`]. Bad input is an error; "cannot" is an
    /// outcome.
    pub fn imitate<A: Arm + ?Sized>(
        &self,
        task: &str,
        scene: &Scene,
        arm: &mut A,
        scene_now: impl FnOnce(&A) -> Result<Scene, LookError>,
    ) -> Result<(Outcome, Option<Box<ImitationPlan>>), ImitationError> {
        match self.plan(task, scene, &arm.current())? {
            Decision::Ready(p) => {
                let o = self.execute(&p, arm, scene_now);
                Ok((Outcome::Ran(Box::new(o)), Some(p)))
            }
            Decision::Cannot(c) => Ok((Outcome::cannot(c, scene.clone()), None)),
        }
    }
}

/// How one step of a composite ran.
enum Ran {
    /// It has no pick-and-place: nothing to run.
    Nothing,
    /// It stopped the run.
    Stopped(SubtaskStop),
    /// Its goal holds on the scene seen after it (named as predicted).
    Held(Scene),
}

/// Runs one step of a composite — its pick-and-places `mine`, planned as `c` — on `arm`,
/// looks, and judges it into `sub`; what ran and what was seen go into `out`.
fn run_subtask<A: Arm + ?Sized>(
    arm: &mut A,
    look: &mut impl FnMut(&A) -> Result<Scene, LookError>,
    mine: &[PickPlacePlan],
    c: &SubtaskPlan,
    sub: &mut SubtaskOutcome,
    out: &mut Run,
) -> Ran {
    let Some(traj) = mine.iter().map(|s| s.trajectory.clone()).reduce(|a, b| concat(a, &b)) else {
        return Ran::Nothing;
    };
    if let Err(e) = arm.execute(&traj) {
        return Ran::Stopped(SubtaskStop::ArmRefused(e));
    }
    out.executed_trajectory = Some(then(out.executed_trajectory.take(), &traj));
    out.duration += traj.duration();
    let seen = match look(arm) {
        Ok(s) => associate(&c.predicted_scene, &s),
        Err(e) => return Ran::Stopped(SubtaskStop::Unobserved(e)),
    };
    sub.steps = mine.iter().map(|s| judge(&seen, s)).collect();
    out.steps.extend(sub.steps.iter().cloned());
    out.final_scene = seen.clone();
    let misses: Vec<Miss> = sub.steps.iter().filter_map(miss).collect();
    if misses.is_empty() {
        Ran::Held(seen)
    } else {
        Ran::Stopped(SubtaskStop::Missed(misses))
    }
}

/// What the gripper did that the plan did not mean: closing on another object, or on
/// nothing.
fn gripper_warnings(steps: &[PickPlacePlan], exec: &Execution) -> Vec<String> {
    let closes = exec.gripper.iter().filter(|g| g.command == GripperCommand::CloseUntilContact);
    let mut out = Vec::new();
    for (step, g) in steps.iter().zip(closes) {
        if let Some(held) = &g.object {
            if *held != step.object {
                out.push(format!("the gripper closed on {held}, the plan meant {}", step.object));
            }
        } else if !g.contact {
            out.push(format!("the gripper closed on nothing at {}", step.object));
        }
    }
    out
}
