//! Proofs of facts: how a fact holds in a model, rule by rule down to the scene's facts
//! (anchored concepts with their typicality and the object's point in the concept's domain,
//! built-ins computed from poses), through the best derivation the model kept for each derived
//! fact; and [`Model::explain_query`], the proof of a query's best answer (`mimesis explain`).

use serde::Serialize;

use super::answer::Explanation;
use super::bind::instantiate;
use super::ir::{AnchorDomain, CRule, LitKind};
use super::model::{FactOrigin, Model};
use super::parse::parse_query;
use super::query::{QueryError, Want};
use super::relation::RelationLiteral;
use super::value::{Tuple, Val, MAX_ARITY};

/// Deepest proof tree built: deeper premises are listed as `"how": "elided"`.
pub const MAX_PROOF_DEPTH: usize = 12;
/// Most nodes of one proof tree (derivations share facts; each is shown where first met).
pub const MAX_PROOF_NODES: usize = 400;

/// A fact and how it holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Proof {
    /// The fact, e.g. `free(o1)`; for a condition, its text (`not on(_, X)`, `W <= 0.08`).
    pub fact: String,
    /// `task` (a task's precondition, from `premises`), `derived` (by `rule`, from
    /// `premises`), `anchored` (a concept's region holds the object's point), `built-in`
    /// (computed from the scene), `input` (a tuple of an `.input` relation's facts file),
    /// `negation` (no such fact), `arithmetic`,
    /// `comparison`, `shown` (proved above in this tree) or `elided` (past the depth or size
    /// limits).
    pub how: &'static str,
    /// Its score: the typicality of an anchored fact, the best derivation's product for a
    /// derived one; none for conditions.
    pub score: Option<f64>,
    /// For a derived fact: where its rule is (`file:line:col`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
    /// For an anchored fact of an object: the concept's domain (`color`, `shape`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub domain: Option<&'static str>,
    /// For an anchored fact of an object: the object's point in that domain's quality
    /// coordinates (`color`: the HSV cone's x, y, z; `shape`: ln(a/b), ln m), the point the
    /// concept's region holds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec<f64>>,
    /// For a derived fact: the rule's body, instantiated, each with its own proof.
    pub premises: Vec<Proof>,
}

impl Proof {
    fn leaf(fact: String, how: &'static str, score: Option<f64>) -> Proof {
        Proof { fact, how, score, rule: None, domain: None, point: None, premises: Vec::new() }
    }
}

/// What `mimesis explain` tells of a query (the `explain` JSON of docs/formats.md).
#[derive(Debug, Clone, Serialize)]
pub struct Explained {
    /// Format version (1).
    pub version: u32,
    /// The query as asked.
    pub query: String,
    /// `task` or `relation`.
    pub kind: &'static str,
    /// Whether the task can be done (some binding) or some tuple of the relation holds.
    pub holds: bool,
    /// How many tuples match, for a relation (a task's other bindings are not enumerated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tuples: Option<usize>,
    /// The proof of the best binding of a task (its precondition, literal by literal) or of
    /// the best-scored matching tuple of a relation (ties: the least in value order).
    pub proof: Option<Proof>,
    /// Why a task cannot be done: the explanation `query` gives.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub explanation: Option<Explanation>,
}

impl Model<'_> {
    /// The proof of `pred(args…)` (arguments as object ids, zone ids or numbers), or `None`
    /// when the predicate is unknown or the fact does not hold.
    pub fn proof(&self, pred: &str, args: &[String]) -> Option<Proof> {
        let p = self.prog.pred_id(pred)?;
        if args.len() > MAX_ARITY || args.len() != self.prog.preds[p as usize].arity {
            return None;
        }
        let mut w = [Val::NONE; MAX_ARITY];
        for (i, a) in args.iter().enumerate() {
            w[i] = match a.parse::<f64>() {
                Ok(x) => Val::num(x),
                Err(_) => Val::sym(self.syms.get(a)?),
            };
        }
        let t: Tuple = self.find_key(p, &w)?;
        let score = *self.facts[p as usize].get(&t)?;
        let mut budget = MAX_PROOF_NODES;
        let mut shown = rustc_hash::FxHashSet::default();
        Some(self.prove(p, t, score, 0, &mut budget, &mut shown))
    }

    fn fact_text(&self, p: u32, t: &Tuple) -> String {
        let pred = &self.prog.preds[p as usize];
        let args: Vec<String> = self.fact_args(p, t).iter().map(|v| self.syms.show(*v)).collect();
        format!("{}({})", pred.name, args.join(", "))
    }

    fn prove(
        &self,
        p: u32,
        t: Tuple,
        score: f64,
        depth: usize,
        budget: &mut usize,
        shown: &mut rustc_hash::FxHashSet<(u32, Tuple)>,
    ) -> Proof {
        let fact = self.fact_text(p, &t);
        *budget = budget.saturating_sub(1);
        match self.origin.get(&(p, t)) {
            Some(FactOrigin::Anchored { typicality, domain }) => {
                let mut leaf = Proof::leaf(fact, "anchored", Some(*typicality));
                if let Some(o) = self.object_of(t[0]).map(|i| &self.situation.scene.objects[i]) {
                    leaf.point = match domain {
                        AnchorDomain::Color => Some(mimesis_concepts::color_coords(&o.color)),
                        AnchorDomain::Shape => Some(mimesis_concepts::shape_coords(&o.shape)),
                        AnchorDomain::Action => None,
                    };
                    leaf.domain = leaf.point.as_ref().map(|_| domain.name());
                }
                leaf
            }
            Some(FactOrigin::Derived { rule, env }) => {
                if !shown.insert((p, t)) {
                    return Proof::leaf(fact, "shown", Some(score));
                }
                if depth >= MAX_PROOF_DEPTH || *budget == 0 {
                    return Proof::leaf(fact, "elided", Some(score));
                }
                let r = &self.prog.rules[*rule as usize];
                let at = self.rule_at(r);
                let premises = if r.wide {
                    self.premises(r, &self.wide_env(env), 0, depth, budget, shown)
                } else {
                    self.premises(r, env, 0, depth, budget, shown)
                };
                Proof {
                    fact,
                    how: "derived",
                    score: Some(score),
                    rule: at,
                    domain: None,
                    point: None,
                    premises,
                }
            }
            Some(FactOrigin::Builtin) | None => {
                let how = match self.prog.preds[p as usize].kind {
                    // Without kept derivations an input tuple and a derived fact look alike.
                    super::ir::PredKind::Derived if !self.prog.keep_derivations => "elided",
                    super::ir::PredKind::Derived => "input",
                    _ => "built-in",
                };
                Proof::leaf(fact, how, Some(score))
            }
        }
    }

    /// The proofs of `rule`'s source literals from the `skip`-th on, instantiated by `env`.
    fn premises<const V: usize>(
        &self,
        r: &CRule,
        env: &[Val; V],
        skip: usize,
        depth: usize,
        budget: &mut usize,
        shown: &mut rustc_hash::FxHashSet<(u32, Tuple)>,
    ) -> Vec<Proof> {
        let mut premises = Vec::new();
        for (i, l) in r.src_lits.iter().enumerate().skip(skip) {
            let lt = match l.kind {
                LitKind::Base | LitKind::Rec => {
                    self.key_found(l.pred, l.arity as usize, &l.args, env).unwrap_or_default()
                }
                _ => instantiate(&l.args, env),
            };
            premises.push(match l.kind {
                LitKind::Base | LitKind::Rec => {
                    let s = self.facts[l.pred as usize].get(&lt).copied().unwrap_or(0.0);
                    self.prove(l.pred, lt, s, depth + 1, budget, shown)
                }
                LitKind::Lazy(_) => Proof::leaf(self.fact_text(l.pred, &lt), "built-in", None),
                LitKind::Neg | LitKind::NegLazy(_) => {
                    Proof::leaf(self.condition_text(r, i, env), "negation", None)
                }
                LitKind::Cmp(_) => Proof::leaf(self.condition_text(r, i, env), "comparison", None),
                LitKind::Arith(_) => {
                    Proof::leaf(self.condition_text(r, i, env), "arithmetic", None)
                }
                LitKind::Agg(_) => Proof::leaf(self.condition_text(r, i, env), "aggregate", None),
            });
        }
        premises
    }

    /// A condition's source text followed by the values its variables have in `env`:
    /// `W <= 0.08 (W = 0.056103)`.
    fn condition_text<const V: usize>(&self, r: &CRule, i: usize, env: &[Val; V]) -> String {
        let text = r.lit_text.get(i).cloned().unwrap_or_default();
        let mut vals: Vec<String> = Vec::new();
        let mut seen = Vec::new();
        for a in &r.src_lits[i].args {
            if let super::ir::Arg::Var(v) = *a {
                let (Some(name), val) = (r.var_names.get(v as usize), env[v as usize]) else {
                    continue;
                };
                if val == Val::NONE || name.starts_with('_') || seen.contains(&v) {
                    continue;
                }
                seen.push(v);
                vals.push(format!("{name} = {}", self.syms.show(val)));
            }
        }
        if vals.is_empty() {
            text
        } else {
            format!("{text} ({})", vals.join(", "))
        }
    }

    /// The rule's place, `file:line:col`.
    fn rule_at(&self, r: &CRule) -> Option<String> {
        self.prog.sources().get(r.file).map(|s| {
            let (l, c) = s.line_col(r.span.start);
            format!("{}:{l}:{c}", s.name)
        })
    }

    /// Explains query `text`, a task (`place_next_to(o1, B)`) or any relation (`path(a, B)`):
    /// whether it holds and the proof of its best answer, or, for a task that cannot be done,
    /// the explanation [`Model::query`] gives.
    pub fn explain_query(&mut self, text: &str) -> Result<Explained, QueryError> {
        let atom = parse_query(text).map_err(QueryError::Syntax)?;
        let query = text.trim().to_string();
        let prog = self.prog;
        if let Some(task) = prog.task(&atom.name) {
            // One solve: the query's best binding is the one proved.
            let (answer, c, found) =
                self.query_found(text, Want::Limit(1), super::solve::TaskEngine::default())?;
            let mut proof = None;
            // Bindings are found only when the task can be done.
            if let Some((env, score)) = &found {
                let args: Vec<String> =
                    c.params.iter().map(|(v, _)| self.syms.show(env[*v as usize])).collect();
                let mut budget = MAX_PROOF_NODES;
                let mut shown = rustc_hash::FxHashSet::default();
                let premises = self.premises(&c.rule, env, c.npins, 0, &mut budget, &mut shown);
                proof = Some(Proof {
                    fact: format!("{}({})", task.name, args.join(", ")),
                    how: "task",
                    score: Some(*score),
                    rule: self.rule_at(&task.rule),
                    domain: None,
                    point: None,
                    premises,
                });
            }
            return Ok(Explained {
                version: 1,
                query,
                kind: "task",
                holds: answer.can_do,
                tuples: None,
                proof,
                explanation: answer.explanation,
            });
        }
        let RelationLiteral { pred, lit, .. } = self.relation_literal(text)?;
        // The wide binding: a query may name up to 16 variables.
        let mut found: Vec<(Tuple, f64)> = self
            .step(&lit, &super::bind::EMPTY_WIDE_ENV)
            .filter_map(|(e, s)| {
                let w: [Val; MAX_ARITY] = instantiate(&lit.args, &e);
                Some((self.find_key(pred, &w)?, s))
            })
            .collect();
        found.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let proof = found.first().map(|&(t, s)| {
            let mut budget = MAX_PROOF_NODES;
            let mut shown = rustc_hash::FxHashSet::default();
            let score = self.facts[pred as usize].get(&t).copied().unwrap_or(s);
            self.prove(pred, t, score, 0, &mut budget, &mut shown)
        });
        Ok(Explained {
            version: 1,
            query,
            kind: "relation",
            holds: proof.is_some(),
            tuples: Some(found.len()),
            proof,
            explanation: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::{EllipsoidConcepts, Model, Program, Situation};
    use mimesis_core::scene::{Hsv, Pose, Scene, SceneObject, Shape};

    #[test]
    fn a_derived_fact_is_proved_down_to_its_anchored_facts() {
        let rules = "anchored red/1 in color.\n\
                     loose(X) :- red(X), not on(_, X), width(X, W), W <= 0.08.\n\
                     task take(X) :- loose(X) => reach(X), grasp(X).\n";
        let program = Program::from_sources(&[("p.rules".into(), rules.into())]).unwrap();
        let concepts =
            EllipsoidConcepts::default().with("color", "red", &[0.0, 0.85, 0.9], &[20.0, 0.4, 0.4]);
        let object = |id: &str, x: f64, h: f64| SceneObject {
            id: id.into(),
            shape: Shape { a: 0.04, b: 0.02, m: 4.0 },
            pose: Pose { x, y: 0.3, theta: 0.0 },
            color: Hsv { h, s: 0.85, v: 0.9 },
        };
        let scene = Scene {
            objects: vec![object("o1", 0.3, 5.0), object("o2", 0.6, 120.0)],
            ..Scene::default()
        };
        let m =
            Model::build(&program, &Situation { scene, motions: Vec::new() }, &concepts).unwrap();
        let p = m.proof("loose", &["o1".into()]).expect("loose(o1) holds");
        assert_eq!((p.fact.as_str(), p.how), ("loose(o1)", "derived"));
        assert_eq!(p.rule.as_deref(), Some("p.rules:2:1"));
        let hows: Vec<(&str, &str)> = p.premises.iter().map(|q| (q.fact.as_str(), q.how)).collect();
        assert_eq!(hows[0], ("red(o1)", "anchored"));
        assert_eq!(hows[1], ("not on(_, X) (X = o1)", "negation"));
        assert_eq!(hows[3], ("W <= 0.08 (W = 0.04)", "comparison"));
        assert_eq!(p.premises[0].domain, Some("color"));
        assert_eq!(p.premises[0].point.as_ref().map(Vec::len), Some(3));
        assert!(p.premises[0].score.unwrap() > 0.0);
        // o2 is not red: no proof; an unknown predicate or id: none either.
        assert!(m.proof("loose", &["o2".into()]).is_none());
        assert!(m.proof("loose", &["o9".into()]).is_none());
        assert!(m.proof("nothing", &[]).is_none());
        assert!(m.proof("loose", &[]).is_none());
    }
}
