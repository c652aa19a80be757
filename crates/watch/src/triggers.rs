//! The triggers at every settled scene: the logic's firings, each (trigger, arguments) once
//! (`logic::triggers::TriggerMonitor`), logged with their grounding, optionally executed.
//! Pure Rust.

use std::collections::BTreeSet;

use super::event::{Event, Execution, ExecutionStatus, FiredEvent, WarningEvent};
use super::{EndReason, OnSettled, Reaction, Snapshot};
use mimesis_core::scene::Scene;
use mimesis_logic::model::Model;
use mimesis_logic::program::Program;
use mimesis_logic::situation::{Concepts, Situation};
use mimesis_logic::triggers::{Firing, TriggerMonitor};

/// Why the triggers cannot be watched for.
#[derive(Debug, thiserror::Error)]
pub enum TriggerError {
    /// The rules have no `when` rule.
    #[error("the rules have no trigger (`when BODY => TASK(ARGS).`): nothing to watch for")]
    NoTriggers,
}

/// Runs a fired task in the scene it fired in; the outcome is logged with the firing.
pub type Executor<'a> = &'a mut dyn FnMut(&FiredEvent, &Scene) -> Execution;

/// Evaluates the program's triggers on each settled scene.
pub struct TriggerWatch<'a> {
    program: &'a Program,
    concepts: &'a dyn Concepts,
    monitor: TriggerMonitor,
    executor: Option<Executor<'a>>,
    /// Warnings already logged (each once per watch).
    warned: BTreeSet<String>,
}

impl<'a> TriggerWatch<'a> {
    /// Watches for `program`'s triggers, anchored with `concepts`. A program without a
    /// trigger is refused. (A trigger that can never fire is refused when the program loads.)
    pub fn new(
        program: &'a Program,
        concepts: &'a dyn Concepts,
    ) -> Result<TriggerWatch<'a>, TriggerError> {
        if program.triggers().is_empty() {
            return Err(TriggerError::NoTriggers);
        }
        Ok(TriggerWatch {
            program,
            concepts,
            monitor: TriggerMonitor::new(),
            executor: None,
            warned: BTreeSet::new(),
        })
    }

    /// Runs each fired task with `executor`.
    pub fn with_executor(mut self, executor: Executor<'a>) -> TriggerWatch<'a> {
        self.executor = Some(executor);
        self
    }

    /// The new firings in `scene` (none fired before) and the warnings not logged before.
    pub fn evaluate(&mut self, scene: &Scene) -> Result<(Vec<Firing>, Vec<String>), String> {
        let sit = Situation { scene: scene.clone(), motions: Vec::new() };
        let model = Model::build_for_triggers(self.program, &sit, self.concepts)
            .map_err(|e| format!("the triggers cannot be evaluated on this scene: {e}"))?;
        let warnings = model
            .trigger_warnings()
            .into_iter()
            .map(|w| {
                let rule = self.program.triggers().get(w.trigger).map(|t| t.text());
                format!(
                    "trigger {} ({}) {}: {}",
                    w.trigger,
                    rule.unwrap_or("?"),
                    w.location,
                    w.message
                )
            })
            .filter(|m| self.warned.insert(m.clone()))
            .collect();
        let firings = self
            .monitor
            .check(&model)
            .map_err(|e| format!("the triggers cannot be evaluated on this scene: {e}"))?;
        Ok((firings, warnings))
    }
}

impl OnSettled for TriggerWatch<'_> {
    fn on_settled(&mut self, snap: &Snapshot, log: &mut dyn FnMut(Event)) -> Reaction {
        let warn =
            |message: String| Event::Warning(WarningEvent { frame: Some(snap.frame), message });
        let (firings, warnings) = match self.evaluate(&snap.scene) {
            Ok(x) => x,
            Err(m) => {
                log(warn(m));
                return Reaction::Continue;
            }
        };
        for w in warnings {
            log(warn(w));
        }
        for f in firings {
            let mut ev = FiredEvent {
                snapshot: snap.index,
                frame: snap.frame,
                time: snap.time,
                trigger: f.trigger,
                rule: f.source.clone(),
                task: f.task.clone(),
                args: f.args.clone(),
                vars: f.vars.iter().cloned().collect(),
                score: f.score,
                grounding: f.grounding.clone(),
                execution: None,
            };
            let stop = match self.executor.as_mut() {
                Some(run) => {
                    let x = run(&ev, &snap.scene);
                    let failed =
                        matches!(x.status, ExecutionStatus::GoalNotHeld | ExecutionStatus::Error);
                    let message = x.message.clone();
                    ev.execution = Some(x);
                    failed.then(|| {
                        format!(
                            "{} failed in execution{}: stopped",
                            f.call(),
                            message.map(|m| format!(" ({m})")).unwrap_or_default()
                        )
                    })
                }
                None => None,
            };
            log(Event::Fired(ev));
            if let Some(message) = stop {
                return Reaction::Stop { reason: EndReason::ExecutionFailed, message };
            }
        }
        Reaction::Continue
    }
}
