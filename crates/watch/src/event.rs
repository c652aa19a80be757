//! The watch log: one event per settled scene, firing, warning and at the end; as readable
//! lines or as JSON Lines (each line one object with `"version": 1` and `"event"`). Pure Rust.

use std::collections::BTreeMap;

use serde::Serialize;

use super::settle::HandState;
use mimesis_core::scene::{SceneObject, Zone, SCHEMA_VERSION};
use mimesis_logic::query::AnchoredFact;

/// One event of the watch log.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The scene settled and was perceived.
    Settled(SettledEvent),
    /// A trigger fired for a new binding.
    Fired(FiredEvent),
    /// Something the watcher worked around.
    Warning(WarningEvent),
    /// The watch ended (always the last event).
    End(EndEvent),
}

/// A settled scene, perceived.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettledEvent {
    /// 1-based count of settled scenes so far.
    pub snapshot: usize,
    /// The frame the objects were read from (0-based stream index).
    pub frame: usize,
    /// Where the still run began.
    pub since: usize,
    /// Stream time of `frame`, seconds (`frame / fps`).
    pub time: f64,
    /// The frame's file name, for a frames directory.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Whether this is the end of the stream's last still run (shorter than the settle time).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub at_end: bool,
    /// The hand: out of view, or at rest at a pose (metres, radians, table frame).
    pub hand: HandState,
    /// The objects, with ids stable across snapshots (scene JSON objects).
    pub objects: Vec<SceneObject>,
    /// The zones of the calibration.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<Zone>,
}

/// A trigger that fired for a new binding.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FiredEvent {
    /// The settled scene it fired in.
    pub snapshot: usize,
    /// Its frame.
    pub frame: usize,
    /// Its stream time, seconds.
    pub time: f64,
    /// Index of the trigger among the program's triggers (0-based, load order).
    pub trigger: usize,
    /// The trigger's text.
    pub rule: String,
    /// The task it calls.
    pub task: String,
    /// The call's arguments (object ids or constants).
    pub args: Vec<String>,
    /// The trigger's variables → values.
    pub vars: BTreeMap<String, String>,
    /// Product of the typicalities of the anchored facts it rests on.
    pub score: f64,
    /// The anchored facts it rests on: concept, domain, object, typicality.
    pub grounding: Vec<AnchoredFact>,
    /// The execution in the simulated world, with `--execute`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub execution: Option<Execution>,
}

/// How a fired task went in the simulated world.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Execution {
    /// `done` (goal holds), `goal_not_held` (executed, goal missed), `cannot` (refused before
    /// anything moved, explained) or `error` (the run failed).
    pub status: ExecutionStatus,
    /// The binding imitation executed.
    pub binding: BTreeMap<String, String>,
    /// The plan, primitive actions.
    pub plan: Vec<String>,
    /// Why not, or what went wrong.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The directory with outcome.json, plan.json, trajectory.json (and the video).
    pub dir: String,
}

/// The outcome classes of [`Execution`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExecutionStatus {
    /// Executed; the goal holds.
    Done,
    /// Executed; the goal does not hold.
    GoalNotHeld,
    /// Not executed: imitation refused, with the reason.
    Cannot,
    /// The run failed (bad task data, files).
    Error,
}

/// A warning.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WarningEvent {
    /// The frame it concerns, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<usize>,
    /// What happened.
    pub message: String,
}

/// Why the watch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// The video ended (or a frames directory was read to its end with `--idle-timeout 0`).
    EndOfStream,
    /// No new frame in the frames directory for the idle timeout.
    IdleTimeout,
    /// The frame limit was reached.
    FrameLimit,
    /// A fired task failed in execution: the watch stopped.
    ExecutionFailed,
    /// Writing into the output directory failed: the watch stopped.
    WriteFailed,
}

/// The summary at the end.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EndEvent {
    /// Why it ended.
    pub reason: EndReason,
    /// For people.
    pub message: String,
    /// Frames processed.
    pub frames: usize,
    /// Settled scenes perceived.
    pub snapshots: usize,
    /// Firings.
    pub firings: usize,
    /// Warnings logged.
    pub warnings: usize,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Frames processed per second of wall time (polling waits excluded).
    pub frames_per_second: f64,
}

#[derive(Serialize)]
struct Line<'a> {
    version: u32,
    #[serde(flatten)]
    event: &'a Event,
}

impl Event {
    /// The JSON Lines form: one line, `{"version":1,"event":…,…}`, no trailing newline.
    pub fn json_line(&self) -> String {
        serde_json::to_string(&Line { version: SCHEMA_VERSION, event: self }).unwrap_or_else(|e| {
            format!("{{\"version\":1,\"event\":\"warning\",\"message\":\"{e}\"}}")
        })
    }

    /// The readable form: one or a few lines, ending with a newline.
    pub fn human(&self) -> String {
        match self {
            Event::Settled(s) => {
                let hand = match s.hand {
                    HandState::OutOfView => "hand out of view".to_string(),
                    HandState::AtRest { x, y, .. } => format!("hand at rest at ({x:.3}, {y:.3})"),
                };
                let objs: Vec<String> = s
                    .objects
                    .iter()
                    .map(|o| {
                        format!(
                            "{} ({:.3}, {:.3}) h{:.0}",
                            o.id, o.pose.x, o.pose.y, o.color.h
                        )
                    })
                    .collect();
                format!(
                    "[{:7.2} s] frame {}{}: settled #{} ({hand}{}): {} object{}: {}\n",
                    s.time,
                    s.frame,
                    s.file.as_ref().map(|f| format!(" ({f})")).unwrap_or_default(),
                    s.snapshot,
                    if s.at_end { ", end of stream" } else { "" },
                    s.objects.len(),
                    if s.objects.len() == 1 { "" } else { "s" },
                    objs.join(", ")
                )
            }
            Event::Fired(f) => {
                let mut out = format!(
                    "[{:7.2} s] frame {}: FIRED {}({}) — trigger {}: {} (score {:.3})\n",
                    f.time,
                    f.frame,
                    f.task,
                    f.args.join(", "),
                    f.trigger,
                    f.rule,
                    f.score
                );
                for g in &f.grounding {
                    out += &format!(
                        "    {}({}) [{}] typicality {:.3}\n",
                        g.symbol, g.object, g.domain, g.typicality
                    );
                }
                if let Some(x) = &f.execution {
                    let status = match x.status {
                        ExecutionStatus::Done => "done, the goal holds",
                        ExecutionStatus::GoalNotHeld => "executed, but the goal does not hold",
                        ExecutionStatus::Cannot => "not executed",
                        ExecutionStatus::Error => "failed",
                    };
                    out += &format!("    executed {}: {status}", f.task);
                    if let Some(m) = &x.message {
                        out += &format!(" — {m}");
                    }
                    out += &format!(" ({})\n", x.dir);
                }
                out
            }
            Event::Warning(w) => match w.frame {
                Some(f) => format!("warning: frame {f}: {}\n", w.message),
                None => format!("warning: {}\n", w.message),
            },
            Event::End(e) => format!(
                "end: {} — {} frames, {} settled scene{}, {} firing{}, {} warning{}, {:.1} s ({:.1} frames/s)\n",
                e.message,
                e.frames,
                e.snapshots,
                if e.snapshots == 1 { "" } else { "s" },
                e.firings,
                if e.firings == 1 { "" } else { "s" },
                e.warnings,
                if e.warnings == 1 { "" } else { "s" },
                e.seconds,
                e.frames_per_second
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_line_has_version_and_event() {
        let events = [
            Event::Warning(WarningEvent { frame: Some(3), message: "x".into() }),
            Event::Settled(SettledEvent {
                snapshot: 1,
                frame: 9,
                since: 0,
                time: 0.3,
                file: None,
                at_end: false,
                hand: HandState::AtRest { x: 0.5, y: 0.6, theta: 0.1 },
                objects: vec![],
                zones: vec![],
            }),
            Event::End(EndEvent {
                reason: EndReason::IdleTimeout,
                message: "m".into(),
                frames: 1,
                snapshots: 0,
                firings: 0,
                warnings: 0,
                seconds: 1.0,
                frames_per_second: 1.0,
            }),
        ];
        let kinds = ["warning", "settled", "end"];
        for (e, k) in events.iter().zip(kinds) {
            let line = e.json_line();
            assert!(!line.contains('\n'));
            let v: serde_json::Value = serde_json::from_str(&line).unwrap();
            assert_eq!(v["version"], 1);
            assert_eq!(v["event"], k);
        }
        let v: serde_json::Value = serde_json::from_str(&events[1].json_line()).unwrap();
        assert_eq!(v["hand"]["state"], "at_rest");
        let v: serde_json::Value = serde_json::from_str(&events[2].json_line()).unwrap();
        assert_eq!(v["reason"], "idle_timeout");
    }
}
