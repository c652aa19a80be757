//! Plans in primitive actions, and the conceptual-space simulation of a plan before it runs
//! (the paper's future work): the scene predicted after each step, checked for sense.
//!
//! Here: the primitive actions and how a step of the logic's plan becomes one; `zones` (where an
//! object goes beside another or into a zone) and `predict` (the simulation) add to it.

mod predict;
mod zones;

pub use predict::{
    goal_holds, in_zone, predict, HandProblem, PlanError, Prediction, Transfer, GOAL_TOLERANCE,
};
pub use zones::{
    default_offset, fits_in_zone, zone_spots, NEXT_TO_GAP, PLACEMENT_CLEARANCE, ZONE_GRID,
    ZONE_MARGIN, ZONE_SPOTS_PER_TURN,
};

use std::fmt;

use mimesis_core::scene::Pose;
use mimesis_logic::answer::{PrimitiveStep, StepArg};

/// A primitive action of a plan, with its arguments resolved to object ids and numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Move the open hand above the object.
    Reach(String),
    /// Close the hand on the object (reactive: until contact).
    Grasp(String),
    /// Carry the held object next to the reference object: to the offset `(dx, dy, dθ)` in the
    /// reference's frame (metres, radians), or, without an offset, beside the reference (see
    /// [`default_offset`]).
    TransferRelative {
        /// The carried object.
        object: String,
        /// The reference object.
        reference: String,
        /// Offset in the reference's frame.
        offset: Option<[f64; 3]>,
    },
    /// Carry the held object to an absolute table pose.
    TransferAbsolute {
        /// The carried object.
        object: String,
        /// Target pose, table frame.
        pose: Pose,
    },
    /// Carry the held object into a zone of the scene: to `pose` when given (a spot chosen
    /// by the planner), else to the first free spot [`zone_spots`] gives.
    TransferZone {
        /// The carried object.
        object: String,
        /// The zone's id.
        zone: String,
        /// The spot, table frame.
        pose: Option<Pose>,
    },
    /// Open the hand, setting the object down.
    Release(String),
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Action::Reach(o) => write!(f, "reach({o})"),
            Action::Grasp(o) => write!(f, "grasp({o})"),
            Action::TransferRelative { object, reference, offset } => {
                if let Some(offset) = offset {
                    write!(
                        f,
                        "transfer_relative({object}, {reference}, {:.3}, {:.3}, {:.3})",
                        offset[0], offset[1], offset[2]
                    )
                } else {
                    write!(f, "transfer_relative({object}, {reference})")
                }
            }
            Action::TransferAbsolute { object, pose } => write!(
                f,
                "transfer_absolute({object}, {:.3}, {:.3}, {:.3})",
                pose.x, pose.y, pose.theta
            ),
            Action::TransferZone { object, zone, .. } => {
                write!(f, "transfer_zone({object}, {zone})")
            }
            Action::Release(o) => write!(f, "release({o})"),
        }
    }
}

/// Why a step of the logic's instantiated plan is not a primitive action imitation can run
/// (the logic checks the primitives' names and arities when it loads the rules; the kinds of
/// the arguments are known only once they are bound).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("plan step {text:?}: {problem}")]
pub struct ActionError {
    /// The step as text, e.g. `transfer_absolute(o1, o2, 0.4, 0)`.
    pub text: String,
    /// What is wrong with it.
    pub problem: ActionProblem,
}

/// What is wrong with a plan step (see [`ActionError`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActionProblem {
    /// The step names no primitive action.
    #[error("not a primitive action (reach, grasp, release, transfer_relative, transfer_absolute, transfer_zone)")]
    NotPrimitive,
    /// The primitive takes another number of arguments.
    #[error("{action} takes {expected:?} arguments, found {found}")]
    Arity {
        /// The primitive.
        action: &'static str,
        /// The numbers of arguments it takes.
        expected: &'static [usize],
        /// The number given.
        found: usize,
    },
    /// An argument that must name an object (or a zone) is a number.
    #[error("argument {} must be an object id, found {found:?}", index + 1)]
    NotSymbol {
        /// 0-based argument index.
        index: usize,
        /// The argument as text.
        found: String,
    },
    /// An argument that must be a number (metres, radians) is a symbol or not finite.
    #[error("argument {} must be a finite number, found {found:?}", index + 1)]
    NotNumber {
        /// 0-based argument index.
        index: usize,
        /// The argument as text.
        found: String,
    },
}

fn arg_text(a: &StepArg) -> String {
    match a {
        StepArg::Symbol(s) => s.clone(),
        StepArg::Number(x) => x.to_string(),
    }
}

impl TryFrom<&PrimitiveStep> for Action {
    type Error = ActionError;

    /// The primitive action of a step of the logic's typed plan ([`Binding::steps`]), e.g.
    /// `reach(o1)`, `transfer_relative(o1, o2)`, `transfer_relative(o1, o2, 0.0, 0.08, 0.0)`,
    /// `transfer_absolute(o1, 0.5, 0.4, 1.57)`, `transfer_zone(o1, red_bin)`, `release(o1)`.
    ///
    /// [`Binding::steps`]: mimesis_logic::answer::Binding::steps
    fn try_from(step: &PrimitiveStep) -> Result<Action, ActionError> {
        let err = |problem: ActionProblem| ActionError {
            text: format!(
                "{}({})",
                step.action,
                step.args.iter().map(arg_text).collect::<Vec<_>>().join(", ")
            ),
            problem,
        };
        let args = &step.args;
        let id = |i: usize| match args.get(i) {
            Some(StepArg::Symbol(s)) => Ok(s.clone()),
            a => Err(err(ActionProblem::NotSymbol {
                index: i,
                found: a.map(arg_text).unwrap_or_default(),
            })),
        };
        let num = |i: usize| match args.get(i) {
            Some(StepArg::Number(x)) if x.is_finite() => Ok(*x),
            a => Err(err(ActionProblem::NotNumber {
                index: i,
                found: a.map(arg_text).unwrap_or_default(),
            })),
        };
        let arity = |expected: &'static [usize]| {
            if expected.contains(&args.len()) {
                Ok(())
            } else {
                Err(err(ActionProblem::Arity { action: step.action, expected, found: args.len() }))
            }
        };
        match step.action {
            "reach" | "grasp" | "release" => {
                arity(&[1])?;
                let o = id(0)?;
                Ok(match step.action {
                    "reach" => Action::Reach(o),
                    "grasp" => Action::Grasp(o),
                    _ => Action::Release(o),
                })
            }
            "transfer_relative" => {
                arity(&[2, 4, 5])?;
                let offset = if args.len() == 2 {
                    None
                } else {
                    let mut o = [0.0; 3];
                    for (k, v) in o.iter_mut().enumerate().take(args.len() - 2) {
                        *v = num(k + 2)?;
                    }
                    Some(o)
                };
                Ok(Action::TransferRelative { object: id(0)?, reference: id(1)?, offset })
            }
            "transfer_zone" => {
                arity(&[2])?;
                Ok(Action::TransferZone { object: id(0)?, zone: id(1)?, pose: None })
            }
            "transfer_absolute" => {
                arity(&[3, 4])?;
                let theta = if args.len() == 4 { num(3)? } else { 0.0 };
                Ok(Action::TransferAbsolute {
                    object: id(0)?,
                    pose: Pose { x: num(1)?, y: num(2)?, theta },
                })
            }
            _ => Err(err(ActionProblem::NotPrimitive)),
        }
    }
}

#[cfg(test)]
mod step_tests {
    use super::*;

    fn step(action: &'static str, args: &[&str]) -> PrimitiveStep {
        let args = args
            .iter()
            .map(|a| match a.parse::<f64>() {
                Ok(x) => StepArg::Number(x),
                Err(_) => StepArg::Symbol(a.to_string()),
            })
            .collect();
        PrimitiveStep { action, args, via: Vec::new() }
    }

    #[test]
    fn reads_the_primitives() {
        assert_eq!(Action::try_from(&step("reach", &["o1"])).unwrap(), Action::Reach("o1".into()));
        let a = Action::try_from(&step("transfer_relative", &["o1", "o2", "0.0", "0.085", "-0.1"]));
        assert_eq!(
            a.unwrap(),
            Action::TransferRelative {
                object: "o1".into(),
                reference: "o2".into(),
                offset: Some([0.0, 0.085, -0.1])
            }
        );
        let a = Action::try_from(&step("transfer_absolute", &["ps1", "0.5", "0.4", "1.5"]));
        assert!(matches!(a, Ok(Action::TransferAbsolute { pose: Pose { x, .. }, .. }) if x == 0.5));
        let a = Action::try_from(&step("transfer_zone", &["o1", "red_bin"])).unwrap();
        assert_eq!(a.to_string(), "transfer_zone(o1, red_bin)");
    }

    #[test]
    fn refuses_what_is_no_primitive_action() {
        let bad = [
            (step("fly", &["o1"]), "not a primitive action"),
            (step("reach", &["o1", "o2"]), "reach takes [1] arguments, found 2"),
            (step("reach", &["0.5"]), "argument 1 must be an object id, found \"0.5\""),
            (
                step("transfer_absolute", &["o1", "o2", "0.4", "0"]),
                "plan step \"transfer_absolute(o1, o2, 0.4, 0)\": argument 2 must be a finite number, found \"o2\"",
            ),
            (step("transfer_absolute", &["o1", "inf", "0.4"]), "must be a finite number"),
        ];
        for (s, expect) in bad {
            let e = Action::try_from(&s).unwrap_err().to_string();
            assert!(e.contains(expect), "{e}");
        }
    }

    #[test]
    fn display_writes_the_plan_language() {
        let o = || "o1".to_string();
        let cases = [
            (Action::Reach(o()), "reach(o1)"),
            (
                Action::TransferRelative { object: o(), reference: "o2".into(), offset: None },
                "transfer_relative(o1, o2)",
            ),
            (
                Action::TransferAbsolute { object: o(), pose: Pose { x: 0.5, y: 0.4, theta: 1.0 } },
                "transfer_absolute(o1, 0.500, 0.400, 1.000)",
            ),
            (
                Action::TransferZone { object: o(), zone: "red_bin".into(), pose: None },
                "transfer_zone(o1, red_bin)",
            ),
        ];
        for (a, t) in cases {
            assert_eq!(a.to_string(), t);
        }
    }
}
