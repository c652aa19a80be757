//! The scoring fold: a stratum's complete bindings become facts, each scored by its best
//! derivation, with the binding that derived it kept as its origin.

use rustc_hash::FxHashMap;

use super::{FactOrigin, Model};
use crate::bind::instantiate;
use crate::ir::{CRule, LitKind};
use crate::value::{Env, Tuple, Val};

impl Model<'_> {
    /// Folds a stratum's complete bindings into facts, scoring each derived fact by its best
    /// derivation (max over derivations of the product of the body facts' scores).
    ///
    /// Within a stratum a fact's score rests on other facts of the stratum, through chains as
    /// long as the data makes them. Knuth's generalisation of Dijkstra finds every best score
    /// exactly, at any depth: scores lie in [0, 1] and a product never exceeds its factors, so
    /// the best candidate left is final when taken. Each binding is scored once, when every
    /// same-stratum fact it uses is final: O(n log n) in the bindings, no round to run out of.
    ///
    /// Facts present before the stratum runs (tuples of `.input` relations the stratum also
    /// derives) enter as final with their score and keep their origin.
    ///
    /// `unit`: every derivation of the stratum scores 1 (no literal on a fact scoring less)
    /// and no fact of it is known before it runs; then the fold keeps each fact's first
    /// binding (the highest score, the earliest on ties), which needs no numbering and no
    /// queue.
    pub(crate) fn absorb(&mut self, rules: &[&CRule], complete: Vec<(u32, Env)>, unit: bool) {
        let by_id: FxHashMap<u32, &CRule> = rules.iter().map(|r| (r.id, *r)).collect();
        if unit {
            for (rule, env) in complete {
                let r = by_id[&rule];
                let t: Tuple = instantiate(&r.head, &env);
                if !self.facts[r.head_pred as usize].contains_key(&t) {
                    self.add_fact(r.head_pred, t, 1.0, FactOrigin::Derived { rule, env });
                }
            }
            return;
        }
        // The stratum's facts (the bindings' heads), numbered.
        let mut fact_ix: FxHashMap<(u32, Tuple), u32> = FxHashMap::default();
        let mut fact_key: Vec<(u32, Tuple)> = Vec::new();
        let mut number = |key: (u32, Tuple), fact_key: &mut Vec<(u32, Tuple)>| {
            *fact_ix.entry(key).or_insert_with(|| {
                fact_key.push(key);
                fact_key.len() as u32 - 1
            })
        };
        // Per binding: its head, the product of its lower-strata facts' scores, and the
        // same-stratum facts it uses (`rec[rec_at[i]..rec_at[i + 1]]`).
        let mut head = Vec::with_capacity(complete.len());
        let mut base = Vec::with_capacity(complete.len());
        let mut rec: Vec<u32> = Vec::new();
        let mut rec_at: Vec<usize> = Vec::with_capacity(complete.len() + 1);
        for (rid, env) in &complete {
            let r = by_id[rid];
            rec_at.push(rec.len());
            // A wide rule's binding is an interned row; its facts are wide tuples or rows.
            let (h, s) = if r.wide {
                let we = self.wide_env(env);
                self.score_binding(r, &we, &mut number, &mut fact_key, &mut rec)
            } else {
                self.score_binding(r, env, &mut number, &mut fact_key, &mut rec)
            };
            head.push(h);
            base.push(s);
        }
        // Seeds: pseudo-bindings (numbered after the real ones) of the facts already known.
        let nreal = complete.len();
        for f in 0..fact_key.len() {
            let (p, t) = fact_key[f];
            if let Some(&s) = self.facts[p as usize].get(&t) {
                head.push(f as u32);
                base.push(s);
                rec_at.push(rec.len());
            }
        }
        rec_at.push(rec.len());
        let nall = head.len();
        let mut best: Vec<Option<(f64, u32)>> = vec![None; fact_key.len()];
        if rec.is_empty() {
            // No binding waits for another (a stratum without recursion): each fact's best
            // binding is the highest-scoring, the earliest on ties — what the queue below
            // would take first.
            for i in 0..nall {
                let b = &mut best[head[i] as usize];
                if b.map_or(true, |(s, _)| base[i].total_cmp(&s).is_gt()) {
                    *b = Some((base[i], i as u32));
                }
            }
            return self.absorb_best(&complete, &fact_key, best, nreal);
        }
        // Who waits for each fact, and for how many facts each binding still waits.
        // The waiters of fact f are `waiters[wait_at[f]..wait_at[f + 1]]` (one allocation,
        // not one per fact).
        let mut wait_at: Vec<usize> = vec![0; fact_key.len() + 1];
        for &f in &rec {
            wait_at[f as usize + 1] += 1;
        }
        for f in 0..fact_key.len() {
            wait_at[f + 1] += wait_at[f];
        }
        let mut fill = wait_at.clone();
        let mut waiters: Vec<u32> = vec![0; rec.len()];
        let mut waiting: Vec<usize> = vec![0; nall];
        for i in 0..nall {
            waiting[i] = rec_at[i + 1] - rec_at[i];
            for &f in &rec[rec_at[i]..rec_at[i + 1]] {
                waiters[fill[f as usize]] = i as u32;
                fill[f as usize] += 1;
            }
        }
        // Best candidate first; ties to the earlier binding, so the result does not depend on
        // the heap's internals.
        #[derive(PartialEq)]
        struct Candidate(f64, u32);
        impl Eq for Candidate {}
        impl Ord for Candidate {
            fn cmp(&self, o: &Self) -> std::cmp::Ordering {
                self.0.total_cmp(&o.0).then(o.1.cmp(&self.1))
            }
        }
        impl PartialOrd for Candidate {
            fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(o))
            }
        }
        let mut heap: std::collections::BinaryHeap<Candidate> =
            (0..nall).filter(|&i| waiting[i] == 0).map(|i| Candidate(base[i], i as u32)).collect();
        while let Some(Candidate(s, i)) = heap.pop() {
            let f = head[i as usize] as usize;
            if best[f].is_some() {
                continue;
            }
            best[f] = Some((s, i));
            for &w in &waiters[wait_at[f]..wait_at[f + 1]] {
                let w = w as usize;
                waiting[w] -= 1;
                if waiting[w] == 0 {
                    let uses = &rec[rec_at[w]..rec_at[w + 1]];
                    let s = uses
                        .iter()
                        .fold(base[w], |s, &u| s * best[u as usize].map_or(0.0, |b| b.0));
                    heap.push(Candidate(s, w as u32));
                }
            }
        }
        // A head whose every binding waits on a fact never derived (none: crepe's facts are
        // derived from the bottom up) would keep score 0 and its first binding.
        for (i, &f) in head.iter().enumerate() {
            let f = f as usize;
            if best[f].is_none() {
                best[f] = Some((0.0, i as u32));
            }
        }
        self.absorb_best(&complete, &fact_key, best, nreal);
    }

    /// Whether every fact of `pred` so far has score 1.
    pub(crate) fn unit_score(&self, pred: u32) -> bool {
        self.unit_scores[pred as usize]
    }

    /// One binding's part of the fold: its head's number (`number`, over `fact_key`), the
    /// product of the scores of its lower strata's facts, and the numbers of the same-stratum
    /// facts it uses, appended to `rec`.
    #[inline]
    fn score_binding<const V: usize>(
        &mut self,
        r: &CRule,
        env: &[Val; V],
        number: &mut impl FnMut((u32, Tuple), &mut Vec<(u32, Tuple)>) -> u32,
        fact_key: &mut Vec<(u32, Tuple)>,
        rec: &mut Vec<u32>,
    ) -> (u32, f64) {
        let hk = self.key_interned(r.head_pred, r.head_arity, &r.head, env);
        let h = number((r.head_pred, hk), fact_key);
        let mut s = 1.0;
        for l in &r.lits {
            match l.kind {
                // A factor of 1 changes no product.
                LitKind::Base if self.unit_scores[l.pred as usize] => {}
                LitKind::Base => {
                    s *= self
                        .key_found(l.pred, l.arity as usize, &l.args, env)
                        .and_then(|k| self.facts[l.pred as usize].get(&k))
                        .copied()
                        .unwrap_or(0.0)
                }
                LitKind::Rec => {
                    let k = self.key_interned(l.pred, l.arity as usize, &l.args, env);
                    rec.push(number((l.pred, k), fact_key))
                }
                _ => {}
            }
        }
        (h, s)
    }

    /// Adds a stratum's facts found by [`seminaive`](crate::seminaive) when every derivation scores 1:
    /// each fact with the first binding that derived it, which is the derivation the scoring
    /// fold ([`Model::absorb`]) keeps then (`derive.rs` says why).
    pub(crate) fn absorb_firsts(&mut self, firsts: Vec<(u32, Tuple, u32)>, envs: Vec<Env>) {
        // Without kept derivations there are no bindings, and `add_fact` keeps no origin.
        for (i, (p, t, rule)) in firsts.into_iter().enumerate() {
            let env = envs.get(i).copied().unwrap_or([Val::NONE; crate::value::NARROW_VARS]);
            self.add_fact(p, t, 1.0, FactOrigin::Derived { rule, env });
        }
    }

    /// Adds each fact of `fact_key` with its best binding (`best`: score and index into
    /// `complete`; indexes from `nreal` on are seeds, already facts).
    fn absorb_best(
        &mut self,
        complete: &[(u32, Env)],
        fact_key: &[(u32, Tuple)],
        best: Vec<Option<(f64, u32)>>,
        nreal: usize,
    ) {
        for (f, b) in best.into_iter().enumerate() {
            let Some((s, i)) = b else { continue };
            let (p, t) = fact_key[f];
            if i as usize >= nreal {
                continue; // a seed: already a fact
            }
            let (rule, env) = complete[i as usize];
            self.add_fact(p, t, s, FactOrigin::Derived { rule, env });
        }
    }
}
