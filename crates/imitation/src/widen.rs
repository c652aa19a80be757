//! Learning a task again from another demonstration: the roles' concepts are widened to what
//! both demonstrations share.
//!
//! A learned task is a conjunction of concepts per role (yellow ∧ rectangle, red ∧
//! rectangle). When the same task is shown again with other objects — the yellow sponge next
//! to an *orange* one, because the scene had no red one — the least general rule covering both
//! demonstrations keeps, for each role, the concepts both objects fell in (rectangle) and drops
//! the others (red, orange): the role's region widens from one colour's region to the whole
//! colour domain. The plan keeps the first demonstration's placement. Two demonstrations whose
//! structure differs (other steps, other references) are not the same task and are refused.

use super::task::{Destination, LearnedRole, LearnedTask, PickPlace};
use mimesis_logic::ast::{Atom, Item, Literal, Term};

/// Why a learned task's text could not be read back, or two demonstrations not merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WidenError {
    /// The file has no task of that name in the learned form.
    #[error("{0}")]
    NotLearned(String),
    /// The demonstrations differ in structure.
    #[error("the new demonstration of {name} is not the same task: {reason}; learn it under another name")]
    Different {
        /// The task.
        name: String,
        /// What differs.
        reason: Difference,
    },
}

/// How two demonstrations of a task differ in structure.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Difference {
    /// Another number of roles.
    #[error("{before} roles before, {now} now")]
    Roles {
        /// The learned task's.
        before: usize,
        /// The new demonstration's.
        now: usize,
    },
    /// Another number of pick-and-places.
    #[error("{before} steps before, {now} now")]
    Steps {
        /// The learned task's.
        before: usize,
        /// The new demonstration's.
        now: usize,
    },
    /// A pick-and-place moves another role, or puts it elsewhere in kind.
    #[error("step {} moves or places differently", index + 1)]
    Step {
        /// The pick-and-place, from 0.
        index: usize,
    },
}

fn num(t: &Term) -> Option<f64> {
    match t {
        Term::Num(v, _) => Some(*v),
        _ => None,
    }
}

fn var(t: &Term) -> Option<&str> {
    match t {
        Term::Var(v, _) => Some(v),
        _ => None,
    }
}

/// Reads back a task written by [`LearnedTask::to_dsl`] (or edited by hand in the same form):
/// its roles with their anchored unary concepts, and its pick-and-place steps.
pub fn parse_learned(name: &str, text: &str) -> Result<LearnedTask, WidenError> {
    let (items, diags) =
        mimesis_logic::parse::parse_file(text, 0, mimesis_logic::ast::Dialect::Mimesis);
    if !diags.is_empty() {
        return Err(WidenError::NotLearned(format!(
            "the rule text of {name} does not parse ({} problem(s))",
            diags.len()
        )));
    }
    let domain_of = anchored_unary(&items);
    let (head, body, plan) = items
        .iter()
        .find_map(|it| match it {
            Item::Task { head, body, plan, .. } if head.name == name => Some((head, body, plan)),
            _ => None,
        })
        .ok_or_else(|| WidenError::NotLearned(format!("no task {name} in its file")))?;
    let vars: Vec<String> =
        head.args.iter().map(|t| var(t).map(String::from)).collect::<Option<_>>().ok_or_else(
            || WidenError::NotLearned(format!("task {name} has a non-variable parameter")),
        )?;
    let roles = roles_of(&vars, body, &domain_of);
    let steps = learned_steps(name, plan, &items, &vars)?;
    let provenance = text
        .lines()
        .next()
        .and_then(|l| l.split_once(" from "))
        .map(|(_, p)| p.trim().to_string())
        .unwrap_or_default();
    Ok(LearnedTask { name: name.to_string(), roles, steps, provenance })
}

/// The anchored unary predicates the items declare, with their domains.
fn anchored_unary(items: &[Item]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for it in items {
        if let Item::Anchored { preds, domain, .. } = it {
            for (p, arity, _) in preds {
                if *arity == 1 {
                    out.push((p.clone(), domain.clone()));
                }
            }
        }
    }
    out
}

/// The roles of the task variables `vars`: the anchored unary concepts (`domain_of`) its
/// precondition `body` asks of each.
fn roles_of(vars: &[String], body: &[Literal], domain_of: &[(String, String)]) -> Vec<LearnedRole> {
    let mut roles: Vec<LearnedRole> = vars
        .iter()
        .map(|v| LearnedRole { var: v.clone(), concepts: Vec::new(), learned_from: String::new() })
        .collect();
    for lit in body {
        if let Literal::Pos(a) = lit {
            if let ([t], Some((_, d))) =
                (a.args.as_slice(), domain_of.iter().find(|(p, _)| *p == a.name))
            {
                if let Some(r) = var(t).and_then(|v| roles.iter_mut().find(|r| r.var == v)) {
                    r.concepts.push((d.clone(), a.name.clone()));
                }
            }
        }
    }
    roles
}

/// The pick-and-places of task `name`'s plan, its roles the variables `vars`: a composite's
/// plan calls its step tasks (same file, among `items`), read with the step's parameters
/// mapped onto the composite's variables through the call.
fn learned_steps(
    name: &str,
    plan: &[Atom],
    items: &[Item],
    vars: &[String],
) -> Result<Vec<PickPlace>, WidenError> {
    let role = |t: &Term| var(t).and_then(|v| vars.iter().position(|x| x == v));
    let tasks: Vec<(&Atom, &Vec<Atom>)> = items
        .iter()
        .filter_map(|it| match it {
            Item::Task { head, plan, .. } => Some((head, plan)),
            _ => None,
        })
        .collect();
    let mut steps = Vec::new();
    for a in plan {
        let Some((sub_head, sub_plan)) =
            tasks.iter().find(|(h, _)| h.name == a.name && h.name != name)
        else {
            steps.extend(primitive_steps(name, std::slice::from_ref(a), &role)?);
            continue;
        };
        if sub_head.args.len() != a.args.len() {
            return Err(WidenError::NotLearned(format!(
                "{name} calls {} with {} argument(s), it has {}",
                a.name,
                a.args.len(),
                sub_head.args.len()
            )));
        }
        let map: Vec<(String, Option<usize>)> = sub_head
            .args
            .iter()
            .zip(&a.args)
            .map(|(p, arg)| (var(p).unwrap_or("").to_string(), role(arg)))
            .collect();
        let sub_role =
            |t: &Term| var(t).and_then(|v| map.iter().find(|(p, _)| p == v).and_then(|(_, r)| *r));
        steps.extend(primitive_steps(name, sub_plan, &sub_role)?);
    }
    Ok(steps)
}

/// The pick-and-place steps of a plan in the learned form (`reach`, `grasp`, one transfer,
/// `release` per step), roles read through `role`.
fn primitive_steps(
    name: &str,
    plan: &[Atom],
    role: &dyn Fn(&Term) -> Option<usize>,
) -> Result<Vec<PickPlace>, WidenError> {
    let mut steps = Vec::new();
    for a in plan {
        let bad = || {
            WidenError::NotLearned(format!(
                "plan step {} of {name} is not in the learned form",
                a.name
            ))
        };
        match a.name.as_str() {
            "transfer_relative" if a.args.len() == 5 => {
                let o = role(&a.args[0]).ok_or_else(bad)?;
                let r = role(&a.args[1]).ok_or_else(bad)?;
                let n: Vec<f64> =
                    a.args[2..].iter().map(num).collect::<Option<_>>().ok_or_else(bad)?;
                steps.push(PickPlace {
                    object: o,
                    placement: Destination::Relative {
                        reference: r,
                        dx: n[0],
                        dy: n[1],
                        dtheta: n[2],
                    },
                });
            }
            "transfer_absolute" if a.args.len() == 4 => {
                let o = role(&a.args[0]).ok_or_else(bad)?;
                let n: Vec<f64> =
                    a.args[1..].iter().map(num).collect::<Option<_>>().ok_or_else(bad)?;
                steps.push(PickPlace {
                    object: o,
                    placement: Destination::Absolute { x: n[0], y: n[1], theta: n[2] },
                });
            }
            "transfer_zone" if a.args.len() == 2 => {
                let o = role(&a.args[0]).ok_or_else(bad)?;
                let Term::Sym(zone, _) = &a.args[1] else { return Err(bad()) };
                steps.push(PickPlace {
                    object: o,
                    placement: Destination::Zone { zone: zone.clone() },
                });
            }
            "reach" | "grasp" | "release" => {}
            _ => return Err(bad()),
        }
    }
    Ok(steps)
}

fn same_structure(a: &LearnedTask, b: &LearnedTask) -> Result<(), Difference> {
    if a.roles.len() != b.roles.len() {
        return Err(Difference::Roles { before: a.roles.len(), now: b.roles.len() });
    }
    if a.steps.len() != b.steps.len() {
        return Err(Difference::Steps { before: a.steps.len(), now: b.steps.len() });
    }
    for (i, (x, y)) in a.steps.iter().zip(&b.steps).enumerate() {
        let kind = |p: &Destination| match p {
            Destination::Relative { reference, .. } => format!("next to role {reference}"),
            Destination::Zone { zone } => format!("into {zone}"),
            Destination::Absolute { .. } => "at a pose".to_string(),
        };
        if x.object != y.object || kind(&x.placement) != kind(&y.placement) {
            return Err(Difference::Step { index: i });
        }
    }
    Ok(())
}

/// The least general task covering both demonstrations: for each role, the concepts both
/// objects fell in; the old task's plan and role names.
pub fn widen(old: &LearnedTask, new: &LearnedTask) -> Result<LearnedTask, WidenError> {
    same_structure(old, new)
        .map_err(|reason| WidenError::Different { name: old.name.clone(), reason })?;
    let roles = old
        .roles
        .iter()
        .zip(&new.roles)
        .map(|(a, b)| LearnedRole {
            var: a.var.clone(),
            concepts: a.concepts.iter().filter(|c| b.concepts.contains(c)).cloned().collect(),
            learned_from: join_sources(&a.learned_from, &b.learned_from),
        })
        .collect();
    Ok(LearnedTask {
        name: old.name.clone(),
        roles,
        steps: old.steps.clone(),
        provenance: join_sources(&old.provenance, &new.provenance),
    })
}

/// The sources of a widened task: the old ones, then the new one unless it is already among
/// them (learning twice from the same demonstration must not grow "d1 and d1 and d1").
fn join_sources(old: &str, new: &str) -> String {
    let mut parts: Vec<&str> = old.split(" and ").filter(|s| !s.is_empty()).collect();
    for n in new.split(" and ").filter(|s| !s.is_empty()) {
        if !parts.contains(&n) {
            parts.push(n);
        }
    }
    parts.join(" and ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_are_listed_once() {
        assert_eq!(join_sources("d1", "d1"), "d1");
        assert_eq!(join_sources("d1 and d2", "d1"), "d1 and d2");
        assert_eq!(join_sources("d1", "d2"), "d1 and d2");
        assert_eq!(join_sources("", "d2"), "d2");
    }

    fn task(ref_color: &str) -> LearnedTask {
        LearnedTask {
            name: "put".into(),
            roles: vec![
                LearnedRole {
                    var: "Obj".into(),
                    concepts: vec![
                        ("color".into(), "yellow".into()),
                        ("shape".into(), "rectangle".into()),
                    ],
                    learned_from: "ps1".into(),
                },
                LearnedRole {
                    var: "Ref".into(),
                    concepts: vec![
                        ("color".into(), ref_color.into()),
                        ("shape".into(), "rectangle".into()),
                    ],
                    learned_from: "ps2".into(),
                },
            ],
            steps: vec![PickPlace {
                object: 0,
                placement: Destination::Relative { reference: 1, dx: 0.0, dy: 0.09, dtheta: -1.5 },
            }],
            provenance: "demo-a".into(),
        }
    }

    #[test]
    fn the_text_reads_back() {
        let t = task("red");
        let back = parse_learned("put", &t.to_dsl()).unwrap();
        assert_eq!(
            back.roles.iter().map(|r| r.concepts.clone()).collect::<Vec<_>>(),
            t.roles.iter().map(|r| r.concepts.clone()).collect::<Vec<_>>()
        );
        assert_eq!(back.steps, t.steps);
        assert_eq!(back.provenance, "demo-a");
    }

    #[test]
    fn widening_keeps_what_both_share() {
        let w = widen(&task("red"), &task("orange")).unwrap();
        assert_eq!(w.roles[1].concepts, vec![("shape".to_string(), "rectangle".to_string())]);
        assert_eq!(w.roles[0].concepts.len(), 2);
        assert!(w.to_dsl().contains("rectangle(Ref)") && !w.to_dsl().contains("red(Ref)"));
        let mut other = task("orange");
        other.steps[0].placement = Destination::Absolute { x: 0.5, y: 0.4, theta: 0.0 };
        assert!(matches!(widen(&task("red"), &other), Err(WidenError::Different { .. })));
    }

    fn role(var: &str, color: &str, shape: &str, from: &str) -> LearnedRole {
        LearnedRole {
            var: var.into(),
            concepts: vec![("color".into(), color.into()), ("shape".into(), shape.into())],
            learned_from: from.into(),
        }
    }

    /// line_up, then the green circle into the bin: three steps, roles shared across them.
    fn composite(b_shape: &str) -> LearnedTask {
        LearnedTask {
            name: "tidy".into(),
            roles: vec![
                role("A", "red", "square", "ps1"),
                role("B", "green", b_shape, "ps2"),
                role("C", "blue", "circle", "ps3"),
            ],
            steps: vec![
                PickPlace {
                    object: 1,
                    placement: Destination::Relative {
                        reference: 0,
                        dx: 0.09,
                        dy: 0.0,
                        dtheta: 0.0,
                    },
                },
                PickPlace {
                    object: 2,
                    placement: Destination::Relative {
                        reference: 1,
                        dx: 0.09,
                        dy: 0.0,
                        dtheta: 0.0,
                    },
                },
                PickPlace { object: 0, placement: Destination::Zone { zone: "red_bin".into() } },
            ],
            provenance: "demo-a".into(),
        }
    }

    #[test]
    fn a_composite_is_written_loads_reads_back_and_widens() {
        let t = composite("circle");
        let text = t.to_dsl();
        for part in [
            "task tidy_step1(B, A) :-",
            "task tidy_step2(C, B) :-",
            "task tidy_step3(A) :-",
            "not in_zone(A, red_bin)",
            "transfer_zone(A, red_bin)",
            "task tidy(A, B, C) :-",
            "=> tidy_step1(B, A),\n       tidy_step2(C, B),\n       tidy_step3(A).",
        ] {
            assert!(text.contains(part), "{part}:\n{text}");
        }
        mimesis_logic::program::Program::from_sources(&[("tasks/tidy.rules".into(), text.clone())])
            .unwrap_or_else(|d| panic!("{d}\n{text}"));
        let back = parse_learned("tidy", &text).unwrap();
        assert_eq!(back.steps, t.steps);
        assert_eq!(back.roles.len(), 3);
        assert_eq!(back.roles[1].concepts, t.roles[1].concepts);
        // Shown again with a green ellipse as B: B keeps only its colour, in every step.
        let w = widen(&back, &composite("ellipse")).unwrap();
        assert_eq!(w.roles[1].concepts, vec![("color".to_string(), "green".to_string())]);
        let wt = w.to_dsl();
        assert!(!wt.contains("circle(B)") && wt.contains("circle(C)"), "{wt}");
        mimesis_logic::program::Program::from_sources(&[("tasks/tidy.rules".into(), wt.clone())])
            .unwrap_or_else(|d| panic!("{d}\n{wt}"));
        // Other steps: not the same task.
        let mut other = composite("circle");
        other.steps[2].placement = Destination::Zone { zone: "blue_bin".into() };
        assert!(matches!(widen(&back, &other), Err(WidenError::Different { .. })));
        other.steps.pop();
        assert!(matches!(widen(&back, &other), Err(WidenError::Different { .. })));
    }
}
