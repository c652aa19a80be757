//! Deriving a scene's model: the scene's facts and the anchored concepts first, then each
//! stratum's rules run on crepe (the meta-interpreter, `meta.rs`), lowest stratum first, each
//! run's bindings folded into scored facts before the next stratum reads them.

use rustc_hash::FxHashSet;

use super::ir::{CRule, LitKind};
use super::meta;
use super::model::{Model, ModelError};
use super::program::Program;
use super::seminaive;
use super::situation::{Concepts, Situation};
use super::value::Tuple;

impl<'p> Model<'p> {
    /// Builds the scene's facts and derives every predicate of the program (one crepe run per
    /// stratum). Anchored predicates whose concept `concepts` lacks hold of nothing and are
    /// listed by [`Model::missing_concepts`].
    pub fn build(
        prog: &'p Program,
        situation: &Situation,
        concepts: &dyn Concepts,
    ) -> Result<Model<'p>, ModelError> {
        Self::build_for(prog, situation, concepts, None)
    }

    /// Like [`Model::build`], but derives only the predicates the named tasks rest on (all
    /// of them with `None`): the per-scene work for a query about one task. Unknown names
    /// are ignored (the query reports them).
    pub fn build_for(
        prog: &'p Program,
        situation: &Situation,
        concepts: &dyn Concepts,
        tasks: Option<&[&str]>,
    ) -> Result<Model<'p>, ModelError> {
        let needed: Option<FxHashSet<u32>> = tasks.map(|names| {
            names
                .iter()
                .filter_map(|n| prog.task(n))
                .flat_map(|t| prog.task_dependencies(t))
                .collect()
        });
        Self::build_needed(prog, situation, concepts, needed)
    }

    /// Like [`Model::build`], but derives only what the program's triggers rest on and what
    /// the tasks they call rest on: the per-scene work of evaluating the triggers
    /// ([`Model::firings`]) and querying the fired tasks.
    pub fn build_for_triggers(
        prog: &'p Program,
        situation: &Situation,
        concepts: &dyn Concepts,
    ) -> Result<Model<'p>, ModelError> {
        Self::build_needed(prog, situation, concepts, Some(prog.trigger_needs()))
    }

    /// Like [`Model::build`], but derives only the predicates in `needed` (e.g.
    /// [`Program::relation_dependencies`] of a relation asked).
    pub fn build_needed_preds(
        prog: &'p Program,
        situation: &Situation,
        concepts: &dyn Concepts,
        needed: FxHashSet<u32>,
    ) -> Result<Model<'p>, ModelError> {
        Self::build_needed(prog, situation, concepts, Some(needed))
    }

    fn build_needed(
        prog: &'p Program,
        situation: &Situation,
        concepts: &dyn Concepts,
        needed: Option<FxHashSet<u32>>,
    ) -> Result<Model<'p>, ModelError> {
        let mut model = Model::new(prog, situation, needed)?;
        model.scene_facts();
        model.anchor(concepts);
        let mut derivations = 0usize;
        for stratum in &prog.strata {
            let rules: Vec<&CRule> = stratum
                .iter()
                .map(|&r| &prog.rules[r as usize])
                .filter(|r| model.needed_preds().map_or(true, |n| n.contains(&r.head_pred)))
                .collect();
            if rules.is_empty() {
                continue;
            }
            for r in &rules {
                model.ensure_indexes(r);
            }
            // Tuples of `.input` relations of this stratum (all same-stratum literals join
            // inside crepe): seeds of its derived relation.
            let heads: FxHashSet<u32> = rules
                .iter()
                .flat_map(|r| {
                    let rec = r.lits.iter().filter(|l| l.kind == LitKind::Rec).map(|l| l.pred);
                    rec.chain([r.head_pred])
                })
                .collect();
            let seeds: Vec<(u32, Tuple)> = heads
                .iter()
                .flat_map(|&p| model.facts[p as usize].keys().map(move |t| (p, *t)))
                .collect();
            // A stratum with recursion runs semi-naively beside crepe (`seminaive.rs` says
            // why); the others on crepe.
            // So does a stratum with a wide rule (crepe holds narrow bindings only).
            let recursive = !seeds.is_empty()
                || rules.iter().any(|r| r.wide || r.lits.iter().any(|l| l.kind == LitKind::Rec));
            // Every derivation scores 1 when no literal reads a fact scoring less (facts
            // files and built-ins score 1; anchored concepts their typicality) and no fact of
            // the stratum is known before it: then the best derivation of each fact is its
            // first, in the order the engines find them (the fold's queue takes the earliest
            // of equal scores, and a fact's first binding is found before any that uses it).
            let unit = seeds.is_empty()
                && rules.iter().all(|r| {
                    !r.wide
                        && r.lits
                            .iter()
                            .all(|l| l.kind != LitKind::Base || model.unit_score(l.pred))
                });
            let found = if recursive {
                seminaive::run(&mut model, &rules, seeds, prog.max_derivations, unit)?
            } else {
                let complete = meta::run_seeded(&model, &rules, seeds);
                seminaive::Found {
                    count: complete.len(),
                    bindings: complete,
                    ..seminaive::Found::default()
                }
            };
            if let Some(e) = model.take_arith_fault() {
                return Err(e);
            }
            if let Some(e) = model.take_bound_error() {
                return Err(e);
            }
            // Also after each stratum: one too small to take 4,096 steps is looked at here.
            if mimesis_core::memory::over(prog.max_memory) {
                return Err(ModelError::Memory { limit: prog.max_memory });
            }
            derivations += found.count;
            if derivations > prog.max_derivations {
                return Err(ModelError::Limit { limit: prog.max_derivations });
            }
            if found.firsts.is_empty() {
                model.absorb(&rules, found.bindings, unit);
            } else {
                model.absorb_firsts(found.firsts, found.first_envs);
            }
        }
        for t in &prog.tasks {
            model.ensure_indexes(&t.rule);
        }
        for t in &prog.triggers {
            model.ensure_indexes(&t.rule);
        }
        Ok(model)
    }
}
