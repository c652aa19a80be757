//! Proofs of facts: how a fact holds in a model, rule by rule down to the scene's facts
//! (anchored concepts with their typicality, built-ins computed from poses), through the best
//! derivation the model kept for each derived fact.

use serde::Serialize;

use super::bind::instantiate;
use super::ir::LitKind;
use super::model::{FactOrigin, Model};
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
    /// `derived` (by `rule`, from `premises`), `anchored` (a concept's region holds the
    /// object's point), `built-in` (computed from the scene), `negation` (no such fact),
    /// `comparison`, `shown` (proved above in this tree) or `elided` (past the depth or size
    /// limits).
    pub how: &'static str,
    /// Its score: the typicality of an anchored fact, the best derivation's product for a
    /// derived one; none for conditions.
    pub score: Option<f64>,
    /// For a derived fact: where its rule is (`file:line:col`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
    /// For a derived fact: the rule's body, instantiated, each with its own proof.
    pub premises: Vec<Proof>,
}

impl Proof {
    fn leaf(fact: String, how: &'static str, score: Option<f64>) -> Proof {
        Proof { fact, how, score, rule: None, premises: Vec::new() }
    }
}

impl Model<'_> {
    /// The proof of `pred(args…)` (arguments as object ids, zone ids or numbers), or `None`
    /// when the predicate is unknown or the fact does not hold.
    pub fn proof(&self, pred: &str, args: &[String]) -> Option<Proof> {
        let p = self.prog.pred_id(pred)?;
        if args.len() > MAX_ARITY || args.len() != self.prog.preds[p as usize].arity {
            return None;
        }
        let mut t: Tuple = [Val::NONE; MAX_ARITY];
        for (i, a) in args.iter().enumerate() {
            t[i] = match a.parse::<f64>() {
                Ok(x) => Val::num(x),
                Err(_) => Val::sym(self.syms.get(a)?),
            };
        }
        let score = *self.facts[p as usize].get(&t)?;
        let mut budget = MAX_PROOF_NODES;
        let mut shown = rustc_hash::FxHashSet::default();
        Some(self.prove(p, t, score, 0, &mut budget, &mut shown))
    }

    fn fact_text(&self, p: u32, t: &Tuple) -> String {
        let pred = &self.prog.preds[p as usize];
        let args: Vec<String> = t[..pred.arity].iter().map(|v| self.syms.show(*v)).collect();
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
            Some(FactOrigin::Anchored { typicality, .. }) => {
                Proof::leaf(fact, "anchored", Some(*typicality))
            }
            Some(FactOrigin::Derived { rule, env }) => {
                if !shown.insert((p, t)) {
                    return Proof::leaf(fact, "shown", Some(score));
                }
                if depth >= MAX_PROOF_DEPTH || *budget == 0 {
                    return Proof::leaf(fact, "elided", Some(score));
                }
                let r = &self.prog.rules[*rule as usize];
                let at = self.prog.sources().get(r.file).map(|s| {
                    let (l, c) = s.line_col(r.span.start);
                    format!("{}:{l}:{c}", s.name)
                });
                let mut premises = Vec::new();
                for (i, l) in r.src_lits.iter().enumerate() {
                    let lt = instantiate(&l.args, env);
                    premises.push(match l.kind {
                        LitKind::Base | LitKind::Rec => {
                            let s = self.facts[l.pred as usize].get(&lt).copied().unwrap_or(0.0);
                            self.prove(l.pred, lt, s, depth + 1, budget, shown)
                        }
                        LitKind::Lazy(_) => {
                            Proof::leaf(self.fact_text(l.pred, &lt), "built-in", None)
                        }
                        LitKind::Neg | LitKind::NegLazy(_) => Proof::leaf(
                            r.lit_text.get(i).cloned().unwrap_or_default(),
                            "negation",
                            None,
                        ),
                        LitKind::Cmp(_) => Proof::leaf(
                            r.lit_text.get(i).cloned().unwrap_or_default(),
                            "comparison",
                            None,
                        ),
                        LitKind::Arith(_) => Proof::leaf(
                            r.lit_text.get(i).cloned().unwrap_or_default(),
                            "arithmetic",
                            None,
                        ),
                        LitKind::Agg(_) => Proof::leaf(
                            r.lit_text.get(i).cloned().unwrap_or_default(),
                            "aggregate",
                            None,
                        ),
                    });
                }
                Proof { fact, how: "derived", score: Some(score), rule: at, premises }
            }
            Some(FactOrigin::Builtin) | None => Proof::leaf(fact, "built-in", Some(score)),
        }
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
        assert_eq!(hows[1], ("not on(_, X)", "negation"));
        assert_eq!(hows[3], ("W <= 0.08", "comparison"));
        assert!(p.premises[0].score.unwrap() > 0.0);
        // o2 is not red: no proof; an unknown predicate or id: none either.
        assert!(m.proof("loose", &["o2".into()]).is_none());
        assert!(m.proof("loose", &["o9".into()]).is_none());
        assert!(m.proof("nothing", &[]).is_none());
        assert!(m.proof("loose", &[]).is_none());
    }
}
