//! The tasks the world's teacher can demonstrate, the roles their objects fill, and the steps
//! (pick-and-place moves) a demonstration is made of.
//!
//! A role names a colour class and a shape class of [`mimesis_core::catalog`]; a scene made
//! for a task contains exactly one object of each role's classes (distractors never share a
//! role's colour *and* shape), so the demonstration is unambiguous. A task is one step
//! (`place_next_to`, `place_at`) or several in sequence (`line_up`: two; `sort_by_color`: two
//! to four, one per object), see [`TaskSpec::steps`].

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::WorldError;
use mimesis_core::scene::{Pose, Zone};

/// One object a task needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Role {
    /// The role's name, as a task variable would call it (`Obj`, `Ref`).
    pub name: &'static str,
    /// Colour class name (from the catalog).
    pub color: &'static str,
    /// Shape class name (from the catalog).
    pub shape: &'static str,
}

/// What the teacher does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// Put the first role's object next to the second role's: parallel or crosswise to it,
    /// beside one of its sides, with a gap of 1.2–3 cm between the outlines (so `near/2`
    /// holds). One step.
    NextTo,
    /// Put the first role's object at this absolute pose (metres, radians, table frame). One
    /// step.
    At(Pose),
    /// Three objects in a row, two steps: the second role's object (`B`) next to the first's
    /// (`A`), then the third's (`C`) next to `B` on the far side of `B` from `A`, on the line
    /// through `A` and `B`, parallel to `B` (the step-2 reference is the object moved in
    /// step 1).
    LineUp,
    /// Every role's object into the zone of its colour ([`zone_for_color`]), one step per
    /// object, in role order; the first `n` roles for an `n`-step demonstration.
    SortByColor,
}

/// A task of the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskSpec {
    /// The task's name (`place_next_to`, …).
    pub name: &'static str,
    /// One line for people.
    pub description: &'static str,
    /// The roles; the first is always the object that is moved.
    pub roles: &'static [Role],
    /// Where the moved objects go.
    pub goal: Goal,
    /// The step counts a demonstration of this task can have (inclusive range; one count
    /// for tasks whose length is fixed).
    pub steps: (usize, usize),
}

/// One step of a task: which role's object moves, relative to which role or into which zone.
#[derive(Debug, Clone, PartialEq)]
pub struct StepSpec {
    /// The role whose object is moved.
    pub moved: &'static str,
    /// The role whose object is the reference of the placement, if any.
    pub reference: Option<&'static str>,
    /// The zone the object goes into, if any.
    pub zone: Option<String>,
}

impl TaskSpec {
    /// Whether the task is made of a number of steps chosen per demonstration.
    pub fn variable_steps(&self) -> bool {
        self.steps.0 != self.steps.1
    }

    /// Checks a step count asked for (e.g. `--steps N`): an error naming the task, the count
    /// and the counts it can have.
    pub fn check_steps(&self, steps: usize) -> Result<(), WorldError> {
        if (self.steps.0..=self.steps.1).contains(&steps) {
            Ok(())
        } else {
            Err(WorldError::BadSteps { task: self.name, steps, allowed: self.steps })
        }
    }

    /// The step count of the demonstration (and task scene) of `seed` when none is asked
    /// for: the fixed count, or for `sort_by_color` 2–4 drawn from the seed (ChaCha8 stream
    /// 6, so that adding the task changed no other seed's draws).
    pub fn steps_for_seed(&self, seed: u64) -> usize {
        if !self.variable_steps() {
            return self.steps.0;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(6);
        rng.gen_range(self.steps.0..=self.steps.1)
    }

    /// The roles a demonstration of `steps` steps needs (all of them, but for
    /// `sort_by_color`: one per step). `steps` must pass [`TaskSpec::check_steps`].
    pub fn roles_for(&self, steps: usize) -> &'static [Role] {
        match self.goal {
            Goal::SortByColor => &self.roles[..steps.min(self.roles.len())],
            _ => self.roles,
        }
    }

    /// The steps of a demonstration of `steps` steps, in order.
    pub fn step_specs(&self, steps: usize) -> Vec<StepSpec> {
        let r = self.roles;
        match self.goal {
            Goal::NextTo => {
                vec![StepSpec { moved: r[0].name, reference: Some(r[1].name), zone: None }]
            }
            Goal::At(_) => vec![StepSpec { moved: r[0].name, reference: None, zone: None }],
            Goal::LineUp => vec![
                StepSpec { moved: r[1].name, reference: Some(r[0].name), zone: None },
                StepSpec { moved: r[2].name, reference: Some(r[1].name), zone: None },
            ],
            Goal::SortByColor => self
                .roles_for(steps)
                .iter()
                .map(|role| StepSpec {
                    moved: role.name,
                    reference: None,
                    zone: Some(zone_id(role.color)),
                })
                .collect(),
        }
    }
}

/// Side of every sorting zone (a square), metres.
pub const ZONE_SIDE: f64 = 0.16;

/// The sorting zones the world knows: `(colour class, centre x, centre y)`, metres, table
/// frame. A fixed row of taped squares along the robot's side of the object area (y from
/// 0.13 to 0.29 m), inside the arm's reach, clear of the fiducials; objects of a sorting scene
/// start behind them (y > 0.31 m).
pub const ZONE_LAYOUT: [(&str, f64, f64); 4] =
    [("red", 0.28, 0.21), ("blue", 0.49, 0.21), ("green", 0.70, 0.21), ("yellow", 0.91, 0.21)];

/// The id of the zone of a colour class (`red` → `red_bin`).
pub fn zone_id(color: &str) -> String {
    format!("{color}_bin")
}

/// The zone of a colour class, if the world has one (`red`, `blue`, `green`, `yellow`).
pub fn zone_for_color(color: &str) -> Option<Zone> {
    ZONE_LAYOUT.iter().find(|(c, _, _)| *c == color).map(|&(c, x, y)| Zone {
        id: zone_id(c),
        x,
        y,
        w: ZONE_SIDE,
        h: ZONE_SIDE,
        theta: 0.0,
    })
}

/// The absolute goal pose of `place_at`: a spot in the robot's right-hand part of the table.
pub const PLACE_AT_POSE: Pose = Pose { x: 0.90, y: 0.22, theta: 0.0 };

/// The tasks the world knows.
pub const TASKS: &[TaskSpec] = &[
    TaskSpec {
        name: "place_next_to",
        description: "the paper's example: put the yellow sponge (a yellow rectangle) next to \
                      the red sponge (a red rectangle), among distractors",
        roles: &[
            Role { name: "Obj", color: "yellow", shape: "rectangle" },
            Role { name: "Ref", color: "red", shape: "rectangle" },
        ],
        goal: Goal::NextTo,
        steps: (1, 1),
    },
    TaskSpec {
        name: "place_next_to_orange",
        description: "the paper's example where no red sponge is at hand: put the yellow sponge \
                      (a yellow rectangle) next to the orange sponge (an orange rectangle), among \
                      distractors",
        roles: &[
            Role { name: "Obj", color: "yellow", shape: "rectangle" },
            Role { name: "Ref", color: "orange", shape: "rectangle" },
        ],
        goal: Goal::NextTo,
        steps: (1, 1),
    },
    TaskSpec {
        name: "place_at",
        description: "put the blue rectangle at the absolute pose (0.90 m, 0.22 m, 0 rad), \
                      among distractors",
        roles: &[Role { name: "Obj", color: "blue", shape: "rectangle" }],
        goal: Goal::At(PLACE_AT_POSE),
        steps: (1, 1),
    },
    TaskSpec {
        name: "line_up",
        description: "put three objects in a row, in two steps: the green circle next to the \
                      red square, then the blue circle next to the green circle on its far side \
                      from the red square, on the same line; among distractors",
        roles: &[
            Role { name: "A", color: "red", shape: "square" },
            Role { name: "B", color: "green", shape: "circle" },
            Role { name: "C", color: "blue", shape: "circle" },
        ],
        goal: Goal::LineUp,
        steps: (2, 2),
    },
    TaskSpec {
        name: "sort_by_color",
        description: "move each of 2-4 objects (by seed, or --steps) into the taped zone of its \
                      colour, one step each, in this order: the red square into red_bin, the \
                      blue circle into blue_bin, the green rectangle into green_bin, the yellow \
                      circle into yellow_bin; among distractors",
        roles: &[
            Role { name: "R", color: "red", shape: "square" },
            Role { name: "B", color: "blue", shape: "circle" },
            Role { name: "G", color: "green", shape: "rectangle" },
            Role { name: "Y", color: "yellow", shape: "circle" },
        ],
        goal: Goal::SortByColor,
        steps: (2, 4),
    },
];

/// The names of the known tasks.
pub fn task_names() -> Vec<&'static str> {
    TASKS.iter().map(|t| t.name).collect()
}

/// The task of this name, or an error listing the known tasks.
pub fn task(name: &str) -> Result<&'static TaskSpec, WorldError> {
    TASKS
        .iter()
        .find(|t| t.name == name)
        .ok_or_else(|| WorldError::UnknownTask { name: name.to_string(), known: task_names() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::catalog;

    #[test]
    fn roles_name_catalog_classes() {
        for t in TASKS {
            for r in t.roles {
                assert!(catalog::color(r.color).is_some(), "{}", r.color);
                assert!(catalog::shape(r.shape).is_some(), "{}", r.shape);
            }
        }
    }

    #[test]
    fn steps_name_roles_and_zones() {
        for t in TASKS {
            for n in t.steps.0..=t.steps.1 {
                t.check_steps(n).unwrap();
                let specs = t.step_specs(n);
                assert_eq!(specs.len(), n, "{}", t.name);
                let roles = t.roles_for(n);
                for s in &specs {
                    assert!(roles.iter().any(|r| r.name == s.moved));
                    if let Some(r) = s.reference {
                        assert!(roles.iter().any(|x| x.name == r));
                    }
                    if let Some(z) = &s.zone {
                        let role = roles.iter().find(|r| r.name == s.moved).unwrap();
                        assert_eq!(zone_for_color(role.color).unwrap().id, *z);
                    }
                }
            }
            assert!(t.check_steps(t.steps.1 + 1).is_err());
            assert!(t.check_steps(t.steps.0 - 1).is_err());
        }
        let e = task("line_up").unwrap().check_steps(3).unwrap_err().to_string();
        assert!(e.contains("line_up") && e.contains('3') && e.contains('2'), "{e}");
    }

    #[test]
    fn zones_are_disjoint_squares_in_reach() {
        use crate::generate::{REACH_X, REACH_Y};
        let zones: Vec<Zone> = ZONE_LAYOUT.iter().map(|z| zone_for_color(z.0).unwrap()).collect();
        for (i, z) in zones.iter().enumerate() {
            assert!(z.x - z.w / 2.0 >= REACH_X.0 && z.x + z.w / 2.0 <= REACH_X.1);
            assert!(z.y - z.h / 2.0 >= REACH_Y.0 && z.y + z.h / 2.0 <= REACH_Y.1);
            for o in &zones[..i] {
                assert!((o.x - z.x).abs() >= ZONE_SIDE + 0.04, "{} {}", o.id, z.id);
            }
        }
    }

    #[test]
    fn unknown_task_lists_the_known_ones() {
        let e = task("stack").unwrap_err().to_string();
        assert!(
            e.contains("stack") && e.contains("place_next_to") && e.contains("place_at"),
            "{e}"
        );
    }
}
