//! Triggers (paper §2.3: a task "triggered by a known stimulus in the external world"):
//! `when BODY => task(args).` Loading checks the call and refuses a trigger that can never
//! fire whatever the scene (`compile_trigger.rs`); in a scene, [`Model::firings`] lists every
//! binding of every trigger with its grounding, [`Model::trigger_warnings`] says which
//! triggers cannot fire *in this scene* (a zone it names is not there, a concept it rests on
//! is not in the kb), and [`TriggerMonitor`] keeps only the firings not seen before: each
//! (trigger, arguments) fires once.

use rustc_hash::{FxHashMap, FxHashSet};
use serde::Serialize;

use super::answer::{call_text, ser_vars, AnchoredFact};
use super::ir::{Arg, CLit, LitKind, PlanArg, PredKind, Trigger};
use super::model::Model;
use super::solve::Want;
use super::value::Env;

/// A trigger that holds for a binding: the task to fire, with its arguments and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Firing {
    /// Index of the trigger in [`crate::Program::triggers`].
    pub trigger: usize,
    /// The task to fire.
    pub task: String,
    /// The call's arguments, instantiated (object or zone ids; numbers as text).
    pub args: Vec<String>,
    /// The trigger's named variables and their values, in order of appearance.
    #[serde(serialize_with = "ser_vars")]
    pub vars: Vec<(String, String)>,
    /// Product of the typicalities of the anchored facts the binding rests on (1 if none).
    pub score: f64,
    /// The anchored facts it rests on (best derivation), each traced to its object or motion.
    pub grounding: Vec<AnchoredFact>,
    /// The trigger's source text.
    pub source: String,
    /// Where the trigger is: `file:line:col`.
    pub location: String,
}

impl Firing {
    /// The task call as a query text, e.g. `sort_red(o3)`: ask it (`Model::query`) for the
    /// plan; symbols that are not plain names are quoted.
    pub fn call(&self) -> String {
        call_text(&self.task, &self.args)
    }
}

/// Why a trigger cannot fire in this scene, or rests on something the kb lacks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TriggerWarning {
    /// Index of the trigger in [`crate::Program::triggers`].
    pub trigger: usize,
    /// Where the trigger is: `file:line:col`.
    pub location: String,
    /// What is wrong, e.g. "can never fire in this scene: zone `inbox` is not one of the
    /// scene's zones (red_bin, blue_bin)".
    pub message: String,
}

impl Model<'_> {
    /// Every current firing of every trigger in this scene: for each trigger (in order), each
    /// distinct instantiation of its call, best score first, with the best binding's
    /// variables and grounding. Triggers whose condition the model was not built to derive
    /// (a model built for some tasks only: use [`Model::build_for_triggers`]) are skipped and
    /// reported by [`Model::trigger_warnings`].
    pub fn firings(&self) -> Vec<Firing> {
        let mut out = Vec::new();
        for t in &self.prog.triggers {
            if !self.derives(&t.deps) {
                continue;
            }
            for (env, score) in self.solve(&t.rule, Want::All) {
                out.push(self.firing(t, &env, score));
            }
        }
        out
    }

    /// The firings of one trigger (see [`Model::firings`]).
    pub fn firings_of(&self, trigger: usize) -> Vec<Firing> {
        let Some(t) = self.prog.triggers.get(trigger) else { return Vec::new() };
        if !self.derives(&t.deps) {
            return Vec::new();
        }
        self.solve(&t.rule, Want::All).into_iter().map(|(e, s)| self.firing(t, &e, s)).collect()
    }

    /// The call's arguments under a binding, as text.
    fn call_args(&self, t: &Trigger, env: &Env) -> Vec<String> {
        t.args
            .iter()
            .map(|a| match a {
                PlanArg::Var(v) => self.syms.show(env[*v as usize]),
                PlanArg::Const(x) => self.syms.show(*x),
            })
            .collect()
    }

    fn firing(&self, t: &Trigger, env: &Env, score: f64) -> Firing {
        let vars = t
            .rule
            .var_names
            .iter()
            .enumerate()
            // Not `_`, not an expression's fresh value (`#…`), not an aggregate's own variable
            // (never bound outside it).
            .filter(|(i, n)| !is_wild_name(n) && !n.starts_with('#') && !env[*i].is_none())
            .map(|(i, n)| (n.clone(), self.syms.show(env[i])))
            .collect();
        let mut grounding = Vec::new();
        self.ground_rule(&t.rule, env, &mut grounding);
        Firing {
            trigger: t.index,
            task: t.task.clone(),
            args: self.call_args(t, env),
            vars,
            score,
            grounding,
            source: t.text.clone(),
            location: self.prog.trigger_location(t),
        }
    }

    /// Scene-time warnings: a trigger that can never fire in this scene (its condition needs
    /// a zone the scene does not have, or a concept the kb lacks, on every derivation), a
    /// concept it rests on otherwise missing from the kb, a trigger this model cannot
    /// evaluate.
    pub fn trigger_warnings(&self) -> Vec<TriggerWarning> {
        let mut out = Vec::new();
        let mut memo: FxHashMap<u32, Option<String>> = FxHashMap::default();
        for t in &self.prog.triggers {
            let warn = |message: String| TriggerWarning {
                trigger: t.index,
                location: self.prog.trigger_location(t),
                message,
            };
            if !self.derives(&t.deps) {
                out.push(warn("not evaluated: the model was built for other tasks; build it with Model::build_for_triggers".into()));
                continue;
            }
            let dead = self.dead_lits(&t.rule.src_lits, &mut memo, 0);
            let mut said: Vec<u32> = Vec::new();
            let alive = dead.is_none();
            if let Some((reason, pred)) = dead {
                out.push(warn(format!("can never fire in this scene: {reason}")));
                said.extend(pred);
            }
            // A trigger that can fire here, calling a task into a zone the scene lacks.
            for z in self.call_zones(t).into_iter().filter(|_| alive) {
                if !self.situation.scene.zones.iter().any(|x| x.id == z) {
                    out.push(warn(format!(
                        "fires `{}`, whose plan carries an object into zone `{z}`, not one of the scene's zones ({})",
                        t.task,
                        self.zone_list()
                    )));
                }
            }
            for &p in &self.missing_concepts {
                if t.deps.contains(&p) && !said.contains(&p) {
                    let pr = &self.prog.preds[p as usize];
                    let d = match pr.kind {
                        PredKind::Anchored(d) => d.name(),
                        _ => "?",
                    };
                    out.push(warn(format!(
                        "concept `{}` not in kb (domain {d}): `{}` holds of nothing",
                        pr.name, pr.name
                    )));
                }
            }
        }
        out
    }

    /// The scene's zone ids, for messages.
    fn zone_list(&self) -> String {
        let have: Vec<&str> = self.situation.scene.zones.iter().map(|x| x.id.as_str()).collect();
        if have.is_empty() {
            "it has none".into()
        } else {
            have.join(", ")
        }
    }

    /// The zones the called task's plan carries objects into (`transfer_zone`), where the
    /// trigger fixes them: constants in the plan or constants the call passes.
    fn call_zones(&self, t: &Trigger) -> Vec<String> {
        let Some(task) = self.prog.task(&t.task) else { return Vec::new() };
        let mut out: Vec<String> = Vec::new();
        for s in task.plan.iter().filter(|s| s.action == "transfer_zone") {
            let z = match s.args.get(1) {
                Some(PlanArg::Const(z)) => Some(*z),
                Some(PlanArg::Var(v)) => task.rule.head[..task.rule.head_arity]
                    .iter()
                    .position(|h| *h == Arg::Var(*v))
                    .and_then(|i| match t.args.get(i) {
                        Some(PlanArg::Const(z)) => Some(*z),
                        _ => None,
                    }),
                None => None,
            };
            if let Some(name) = z.filter(|z| z.as_sym().is_some()).map(|z| self.syms.show(z)) {
                if !out.contains(&name) {
                    out.push(name);
                }
            }
        }
        out
    }

    fn derives(&self, deps: &[u32]) -> bool {
        self.needed_preds().map_or(true, |n| deps.iter().all(|d| n.contains(d)))
    }

    /// Whether a conjunction can never hold in this scene: the reason, and the missing
    /// concept's predicate if that is the reason.
    fn dead_lits(
        &self,
        lits: &[CLit],
        memo: &mut FxHashMap<u32, Option<String>>,
        depth: usize,
    ) -> Option<(String, Option<u32>)> {
        let in_zone = self.prog.pred_id("in_zone");
        let zone = self.prog.pred_id("zone");
        for l in lits {
            if !matches!(l.kind, LitKind::Base | LitKind::Rec) {
                continue;
            }
            // `in_zone(_, z)` and `zone(z)` with a zone the scene lacks hold of nothing.
            let zone_arg = if Some(l.pred) == in_zone {
                Some(1)
            } else if Some(l.pred) == zone {
                Some(0)
            } else {
                None
            };
            if let Some(i) = zone_arg {
                if let Arg::Const(z) = l.args[i] {
                    let name = self.syms.show(z);
                    let zones = &self.situation.scene.zones;
                    if !zones.iter().any(|x| x.id == name) {
                        return Some((
                            format!(
                                "zone `{name}` is not one of the scene's zones ({})",
                                self.zone_list()
                            ),
                            None,
                        ));
                    }
                }
                continue;
            }
            let pr = &self.prog.preds[l.pred as usize];
            match pr.kind {
                PredKind::Anchored(d) if self.missing_concepts.contains(&l.pred) => {
                    return Some((
                        format!("concept `{}` not in kb (domain {})", pr.name, d.name()),
                        Some(l.pred),
                    ));
                }
                PredKind::Derived if depth < 32 => {
                    if let Some(r) = self.dead_pred(l.pred, memo, depth + 1) {
                        return Some((r, None));
                    }
                }
                _ => {}
            }
        }
        None
    }

    fn dead_pred(
        &self,
        p: u32,
        memo: &mut FxHashMap<u32, Option<String>>,
        depth: usize,
    ) -> Option<String> {
        if let Some(r) = memo.get(&p) {
            return r.clone();
        }
        // In progress: a cycle is not evidence of death.
        memo.insert(p, None);
        let mut first = None;
        let mut all_dead = true;
        for r in self.prog.rules.iter().filter(|r| r.head_pred == p) {
            match self.dead_lits(&r.src_lits, memo, depth) {
                Some((reason, _)) => {
                    first.get_or_insert(reason);
                }
                None => {
                    all_dead = false;
                    break;
                }
            }
        }
        let out = if all_dead {
            first.map(|r| format!("{r}, which `{}` needs", self.prog.preds[p as usize].name))
        } else {
            None
        };
        memo.insert(p, out.clone());
        out
    }
}

/// `_1`, `_2`, …: the names the loader gives anonymous variables.
fn is_wild_name(n: &str) -> bool {
    n.strip_prefix('_').is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()))
}

/// Remembers which (trigger, arguments) have fired and passes on only new firings: each
/// binding of a trigger's call fires once, however long its condition keeps holding (and
/// even if it stops and holds again). Keyed by trigger index, so use one monitor per loaded
/// program.
#[derive(Debug, Clone, Default)]
pub struct TriggerMonitor {
    fired: FxHashSet<(usize, Vec<String>)>,
    order: Vec<(usize, Vec<String>)>,
}

impl TriggerMonitor {
    /// A monitor that has seen nothing.
    pub fn new() -> TriggerMonitor {
        TriggerMonitor::default()
    }

    /// The firings among `firings` not seen before (in their order), now remembered.
    pub fn new_firings(&mut self, firings: Vec<Firing>) -> Vec<Firing> {
        firings
            .into_iter()
            .filter(|f| {
                let key = (f.trigger, f.args.clone());
                let new = self.fired.insert(key.clone());
                if new {
                    self.order.push(key);
                }
                new
            })
            .collect()
    }

    /// Evaluates every trigger in the model's scene and returns the new firings (as
    /// `new_firings(model.firings())`, but the bindings that fired before are dropped before
    /// their grounding is traced).
    pub fn check(&mut self, model: &Model<'_>) -> Vec<Firing> {
        let mut out = Vec::new();
        for t in &model.prog.triggers {
            if !model.derives(&t.deps) {
                continue;
            }
            for (env, score) in model.solve(&t.rule, Want::All) {
                let key = (t.index, model.call_args(t, &env));
                if self.fired.contains(&key) {
                    continue;
                }
                self.fired.insert(key.clone());
                self.order.push(key);
                out.push(model.firing(t, &env, score));
            }
        }
        out
    }

    /// Whether this (trigger, arguments) has fired.
    pub fn has_fired(&self, trigger: usize, args: &[String]) -> bool {
        self.fired.contains(&(trigger, args.to_vec()))
    }

    /// Every (trigger, arguments) fired so far, in firing order.
    pub fn fired(&self) -> &[(usize, Vec<String>)] {
        &self.order
    }
}
