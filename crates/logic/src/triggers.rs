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
use super::ir::{Arg, CLit, CRule, LitKind, PlanArg, PredKind, Trigger};
use super::model::{Model, ModelError};
use super::solve::Want;
use super::value::{Val, MAX_VARS, NARROW_VARS};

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
    /// reported by [`Model::trigger_warnings`]. A condition with more bindings than the
    /// evaluation's bounds ([`crate::Program::set_max_derivations`], [`crate::Program::set_max_memory`])
    /// is that bound's [`ModelError`], never a silently shorter list.
    pub fn firings(&self) -> Result<Vec<Firing>, ModelError> {
        let mut out = Vec::new();
        for t in 0..self.prog.triggers.len() {
            out.extend(self.firings_of(t)?);
        }
        Ok(out)
    }

    /// The firings of one trigger (see [`Model::firings`]); none for an index past the
    /// program's triggers.
    pub fn firings_of(&self, trigger: usize) -> Result<Vec<Firing>, ModelError> {
        let Some(t) = self.prog.triggers.get(trigger) else { return Ok(Vec::new()) };
        if !self.derives(&t.deps) {
            return Ok(Vec::new());
        }
        if t.rule.wide {
            self.firings_at::<MAX_VARS>(t)
        } else {
            self.firings_at::<NARROW_VARS>(t)
        }
    }

    /// [`Model::firings_of`] on bindings of `V` variables (at least the condition's).
    fn firings_at<const V: usize>(&self, t: &Trigger) -> Result<Vec<Firing>, ModelError> {
        let found = self.solve_at::<V>(&t.rule, Want::All, Default::default());
        if let Some(e) = self.take_bound_error() {
            return Err(e);
        }
        Ok(found.into_iter().map(|(e, s)| self.firing(t, &e, s)).collect())
    }

    /// The call's arguments under a binding, as text.
    fn call_args<const V: usize>(&self, t: &Trigger, env: &[Val; V]) -> Vec<String> {
        t.args
            .iter()
            .map(|a| match a {
                PlanArg::Var(v) => self.syms.show(env[*v as usize]),
                PlanArg::Const(x) => self.syms.show(*x),
            })
            .collect()
    }

    fn firing<const V: usize>(&self, t: &Trigger, env: &[Val; V], score: f64) -> Firing {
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
        let dead_preds =
            if self.prog.triggers.is_empty() { FxHashMap::default() } else { self.dead_preds() };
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
            let dead = self.dead_lits(&t.rule.src_lits, &dead_preds);
            let mut said: Vec<u32> = Vec::new();
            let alive = dead.is_none();
            if let Some((reason, pred)) = dead {
                out.push(warn(format!(
                    "can never fire in this scene: {}",
                    self.dead_text(&reason)
                )));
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

    /// Why literal `l` holds of nothing in this scene on its own: a zone the scene lacks, or
    /// a concept the kb lacks (with the concept's predicate).
    fn lit_cause(&self, l: &CLit) -> Option<(String, Option<u32>)> {
        if !matches!(l.kind, LitKind::Base | LitKind::Rec) {
            return None;
        }
        // `in_zone(_, z)` and `zone(z)` with a zone the scene lacks hold of nothing.
        let zone_arg = if Some(l.pred) == self.prog.pred_id("in_zone") {
            Some(1)
        } else if Some(l.pred) == self.prog.pred_id("zone") {
            Some(0)
        } else {
            None
        };
        if let Some(i) = zone_arg {
            let Arg::Const(z) = l.args[i] else { return None };
            let name = self.syms.show(z);
            if self.situation.scene.zones.iter().any(|x| x.id == name) {
                return None;
            }
            let why =
                format!("zone `{name}` is not one of the scene's zones ({})", self.zone_list());
            return Some((why, None));
        }
        let pr = &self.prog.preds[l.pred as usize];
        match pr.kind {
            PredKind::Anchored(d) if self.missing_concepts.contains(&l.pred) => Some((
                format!("concept `{}` not in kb (domain {})", pr.name, d.name()),
                Some(l.pred),
            )),
            _ => None,
        }
    }

    /// Whether a conjunction can never hold in this scene, given the `dead` predicates: the
    /// reason, and the missing concept's predicate if that is the reason.
    fn dead_lits(&self, lits: &[CLit], dead: &FxHashMap<u32, Dead>) -> Option<(Dead, Option<u32>)> {
        for l in lits {
            if let Some((base, pred)) = self.lit_cause(l) {
                return Some((Dead { base, path: Vec::new() }, pred));
            }
            if matches!(l.kind, LitKind::Base | LitKind::Rec) {
                if let Some(r) = dead.get(&l.pred) {
                    return Some((r.clone(), None));
                }
            }
        }
        None
    }

    /// The derived predicates that hold of nothing in this scene, each with why. Which can
    /// hold is the least fixpoint from the scene's facts up (a rule can fire when none of its
    /// literals lacks its zone or concept and its derived literals can hold), so a chain of
    /// any depth is followed and a cycle with no base case holds of nothing; the others each
    /// get the first cause found beneath them.
    fn dead_preds(&self) -> FxHashMap<u32, Dead> {
        let mut by_head: FxHashMap<u32, Vec<&CRule>> = FxHashMap::default();
        for r in &self.prog.rules {
            by_head.entry(r.head_pred).or_default().push(r);
        }
        let derived = |p: u32| matches!(self.prog.preds[p as usize].kind, PredKind::Derived);
        let mut alive: FxHashSet<u32> = (0..self.prog.preds.len() as u32)
            .filter(|&p| self.prog.preds[p as usize].is_input())
            .collect();
        loop {
            let mut grew = false;
            for (&p, rules) in &by_head {
                if alive.contains(&p) {
                    continue;
                }
                let fires = |r: &&CRule| {
                    r.src_lits.iter().all(|l| {
                        self.lit_cause(l).is_none()
                            && !(matches!(l.kind, LitKind::Base | LitKind::Rec)
                                && derived(l.pred)
                                && !alive.contains(&l.pred))
                    })
                };
                if rules.iter().any(fires) {
                    alive.insert(p);
                    grew = true;
                }
            }
            if !grew {
                break;
            }
        }
        let mut dead: FxHashMap<u32, Dead> = FxHashMap::default();
        loop {
            let mut found = Vec::new();
            for (&p, rules) in &by_head {
                if alive.contains(&p) || dead.contains_key(&p) {
                    continue;
                }
                if let Some((mut why, _)) =
                    rules.iter().find_map(|r| self.dead_lits(&r.src_lits, &dead))
                {
                    why.path.push(p);
                    found.push((p, why));
                }
            }
            if found.is_empty() {
                break;
            }
            dead.extend(found);
        }
        // What is left rests only on itself and on one another.
        for &p in by_head.keys() {
            if !alive.contains(&p) && !dead.contains_key(&p) {
                let base = format!(
                    "`{}` is derived only through a cycle with no base case",
                    self.prog.preds[p as usize].name
                );
                dead.insert(p, Dead { base, path: Vec::new() });
            }
        }
        dead
    }

    /// A reason for people: the cause, then the predicates it kills, innermost first (a long
    /// chain shown by its ends).
    fn dead_text(&self, d: &Dead) -> String {
        let name = |p: &u32| format!(", which `{}` needs", self.prog.preds[*p as usize].name);
        let mut s = d.base.clone();
        if d.path.len() <= 6 {
            d.path.iter().for_each(|p| s += &name(p));
        } else {
            d.path[..3].iter().for_each(|p| s += &name(p));
            s += &format!(", … ({} more) …", d.path.len() - 6);
            d.path[d.path.len() - 3..].iter().for_each(|p| s += &name(p));
        }
        s
    }
}

/// Why a conjunction or a predicate holds of nothing: the cause (a zone, a concept) and the
/// derived predicates through which it reaches, innermost first.
#[derive(Debug, Clone)]
struct Dead {
    base: String,
    path: Vec<u32>,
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
    pub fn check(&mut self, model: &Model<'_>) -> Result<Vec<Firing>, ModelError> {
        let mut out = Vec::new();
        for t in &model.prog.triggers {
            if !model.derives(&t.deps) {
                continue;
            }
            if t.rule.wide {
                self.check_at::<MAX_VARS>(model, t, &mut out)?;
            } else {
                self.check_at::<NARROW_VARS>(model, t, &mut out)?;
            }
        }
        Ok(out)
    }

    /// [`TriggerMonitor::check`] of one trigger on bindings of `V` variables (at least its
    /// condition's): its new firings appended to `out`.
    fn check_at<const V: usize>(
        &mut self,
        model: &Model<'_>,
        t: &Trigger,
        out: &mut Vec<Firing>,
    ) -> Result<(), ModelError> {
        let found = model.solve_at::<V>(&t.rule, Want::All, Default::default());
        if let Some(e) = model.take_bound_error() {
            return Err(e);
        }
        for (env, score) in found {
            let key = (t.index, model.call_args(t, &env));
            if self.fired.contains(&key) {
                continue;
            }
            self.fired.insert(key.clone());
            self.order.push(key);
            out.push(model.firing(t, &env, score));
        }
        Ok(())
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
