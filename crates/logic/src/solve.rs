//! Solving a rule (a task's precondition, a trigger's condition) in a model: its distinct
//! head bindings ranked by score — all of them, the best few, or whether there is one — and
//! the anchored facts a binding rests on.

use std::ops::ControlFlow;

use rustc_hash::{FxHashMap, FxHashSet};

use super::answer::AnchoredFact;
use super::bind::widen;
use super::ir::{Arg, CRule, LitKind};
use super::meta;
use super::model::{FactOrigin, Model};
use super::topdown::search;
use super::value::{Env, Tuple, Val, WideEnv, MAX_ARITY, MAX_VARS, NARROW_VARS};

/// How many bindings a query asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Want {
    /// Every binding (by the [`TaskEngine`] asked for).
    All,
    /// The `n` best bindings (top-down search with branch and bound; ties at the cut resolved
    /// in search order).
    Limit(usize),
    /// Whether there is one: the first binding found.
    Exists,
}

/// Which engine enumerates all bindings of a task's precondition (both give the same
/// answers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TaskEngine {
    /// Top-down search over the planned body (the default: a precondition is one
    /// non-recursive conjunctive query, and this stores no partial bindings).
    #[default]
    TopDown,
    /// One run of the crepe meta-interpreter on the precondition (one of more than
    /// [`NARROW_VARS`] variables, which crepe's relations cannot hold, is searched top-down).
    Crepe,
}

/// A rule's distinct head bindings, best first, each with its score, on the binding the rule
/// runs on: the narrow one, or for a rule of more than [`NARROW_VARS`] variables (`CRule::wide`)
/// the wide one. Variable `i` of the rule is value `i` of a binding.
#[derive(Debug, Clone, PartialEq)]
pub enum Solutions {
    /// Bindings of a rule of at most [`NARROW_VARS`] variables.
    Narrow(Vec<(Env, f64)>),
    /// Bindings of a wider rule.
    Wide(Vec<(WideEnv, f64)>),
}

impl Solutions {
    /// How many bindings.
    pub fn len(&self) -> usize {
        match self {
            Solutions::Narrow(v) => v.len(),
            Solutions::Wide(v) => v.len(),
        }
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bindings in order, each as its values (by variable number) and its score.
    pub fn iter(&self) -> Box<dyn Iterator<Item = (&[Val], f64)> + '_> {
        match self {
            Solutions::Narrow(v) => Box::new(v.iter().map(|(e, s)| (&e[..], *s))),
            Solutions::Wide(v) => Box::new(v.iter().map(|(e, s)| (&e[..], *s))),
        }
    }
}

/// The best binding found so far of each distinct instantiation of a rule's head.
struct Best<const V: usize> {
    head_vars: Vec<u8>,
    by_head: FxHashMap<[Val; MAX_ARITY], ([Val; V], f64)>,
}

impl<const V: usize> Best<V> {
    fn new(rule: &CRule) -> Best<V> {
        let head_vars = rule.head[..rule.head_arity]
            .iter()
            .filter_map(|a| if let Arg::Var(v) = a { Some(*v) } else { None })
            .collect();
        Best { head_vars, by_head: FxHashMap::default() }
    }

    fn key(&self, e: &[Val; V]) -> [Val; MAX_ARITY] {
        let mut k = [Val::NONE; MAX_ARITY];
        for (i, &v) in self.head_vars.iter().enumerate() {
            k[i] = e[v as usize];
        }
        k
    }

    /// Keeps `env` if it is its head's best binding so far. Of equally scored bindings the
    /// least in value order is kept, so the witness (and so the grounding told) does not
    /// depend on the order in which an engine enumerates them.
    fn offer(&mut self, env: &[Val; V], s: f64) {
        let e = self.by_head.entry(self.key(env)).or_insert((*env, s));
        if s > e.1 || (s == e.1 && *env < e.0) {
            *e = (*env, s);
        }
    }

    /// The lowest score kept.
    fn lowest(&self) -> f64 {
        self.by_head.values().map(|x| x.1).fold(f64::INFINITY, f64::min)
    }

    /// Drops the worst binding.
    fn drop_worst(&mut self) {
        let worst = self.by_head.iter().min_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map(|(k, _)| *k);
        if let Some(w) = worst {
            self.by_head.remove(&w);
        }
    }
}

impl Model<'_> {
    /// The distinct bindings of the rule's head, best score first (ties by values), every
    /// binding enumerated by the default [`TaskEngine`].
    pub fn solve(&self, rule: &CRule, want: Want) -> Solutions {
        self.solve_with(rule, want, TaskEngine::default())
    }

    /// Like [`Model::solve`], with `engine` enumerating every binding for [`Want::All`].
    pub fn solve_with(&self, rule: &CRule, want: Want, engine: TaskEngine) -> Solutions {
        if rule.wide {
            Solutions::Wide(self.solve_at::<MAX_VARS>(rule, want, engine))
        } else {
            Solutions::Narrow(self.solve_at::<NARROW_VARS>(rule, want, engine))
        }
    }

    /// [`Model::solve_with`] on bindings of `V` variables (at least the rule's). crepe's
    /// relations hold the narrow binding, so a wide rule is enumerated top-down whichever
    /// engine is asked.
    pub(crate) fn solve_at<const V: usize>(
        &self,
        rule: &CRule,
        want: Want,
        engine: TaskEngine,
    ) -> Vec<([Val; V], f64)> {
        let mut best = Best::<V>::new(rule);
        match (want, engine) {
            (Want::All, TaskEngine::Crepe) if !rule.wide => {
                for (_, env) in meta::run(self, &[rule]) {
                    best.offer(&widen(&env), self.env_score(rule, &env));
                }
            }
            (Want::All, _) => {
                // A task's precondition is one conjunctive query over complete facts (tasks
                // are not predicates, so never recursive): enumerate it top-down, storing no
                // partial bindings.
                // Every complete binding counts against the evaluation's bound, so a cross
                // product of witnesses stops there instead of running for hours.
                let (limit, mut n) = (self.prog.max_derivations, 0usize);
                let mut floor = -1.0;
                let start = [Val::NONE; V];
                let _ = search(self, &rule.lits, &start, 1.0, &mut floor, &mut |env, s| {
                    best.offer(env, s);
                    n += 1;
                    if n > limit {
                        return ControlFlow::Break(());
                    }
                    ControlFlow::Continue(-1.0)
                });
                if n > limit {
                    self.over_bound.store(true, std::sync::atomic::Ordering::Relaxed);
                    return Vec::new();
                }
            }
            (Want::Exists, _) => self.search_best(rule, 1, true, &mut best),
            (Want::Limit(0), _) => return Vec::new(),
            (Want::Limit(k), _) => self.search_best(rule, k, false, &mut best),
        }
        // Best score first; ties in the order of the values' names: each distinct value's
        // name is made once and ranked (equal names, equal ranks), so a binding's sort key is
        // its head values' ranks, compared as the names would be, with no text per binding.
        let mut names: FxHashMap<Val, u32> = FxHashMap::default();
        for (e, _) in best.by_head.values() {
            for &v in &best.head_vars {
                names.entry(e[v as usize]).or_insert(0);
            }
        }
        let mut shown: Vec<(String, Val)> = names.keys().map(|&v| (self.syms.show(v), v)).collect();
        shown.sort_unstable();
        let (mut rank, mut prev) = (0u32, None);
        for (name, v) in &shown {
            if prev.is_some_and(|p: &String| p != name) {
                rank += 1;
            }
            names.insert(*v, rank);
            prev = Some(name);
        }
        // Sorted as (score, index) pairs, each binding's ranks in one flat vector: the
        // bindings themselves are moved once, not at every step of the sort.
        let n = best.head_vars.len();
        let found: Vec<([Val; V], f64)> = best.by_head.into_values().collect();
        let mut ranks: Vec<u32> = Vec::with_capacity(found.len() * n);
        for (e, _) in &found {
            ranks.extend(best.head_vars.iter().map(|&v| names[&e[v as usize]]));
        }
        let mut order: Vec<(f64, u32)> =
            found.iter().enumerate().map(|(i, (_, s))| (*s, i as u32)).collect();
        let key = |i: u32| &ranks[i as usize * n..(i as usize + 1) * n];
        // Distinct bindings have distinct heads, so two compare equal only when two values
        // share a name; their order was the map's before too.
        order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then_with(|| key(a.1).cmp(key(b.1))));
        if let Want::Limit(k) = want {
            order.truncate(k);
        }
        order.into_iter().map(|(_, i)| found[i as usize]).collect()
    }

    /// The `k` best bindings by branch and bound (the first one found if `first`).
    fn search_best<const V: usize>(&self, rule: &CRule, k: usize, first: bool, best: &mut Best<V>) {
        let mut floor = 0.0;
        let _ = search(self, &rule.lits, &[Val::NONE; V], 1.0, &mut floor, &mut |env, s| {
            best.offer(env, s);
            if first {
                return ControlFlow::Break(());
            }
            if best.by_head.len() > k {
                // Drop the worst; the k-th best is the new floor.
                best.drop_worst();
            }
            if best.by_head.len() >= k {
                ControlFlow::Continue(best.lowest())
            } else {
                ControlFlow::Continue(0.0)
            }
        });
    }

    /// Score of a complete binding: product of the scores of its positive facts.
    pub(crate) fn env_score<const V: usize>(&self, rule: &CRule, env: &[Val; V]) -> f64 {
        rule.lits
            .iter()
            .filter(|l| l.kind == LitKind::Base)
            .map(|l| {
                self.key_found(l.pred, l.arity as usize, &l.args, env)
                    .and_then(|k| self.facts[l.pred as usize].get(&k))
                    .copied()
                    .unwrap_or(0.0)
            })
            .product()
    }

    /// The anchored facts a complete binding of `rule` rests on, through the best derivation
    /// of every derived fact it uses, in depth-first source order.
    ///
    /// Iterative, each derived fact expanded once: derivations are as deep as the data's
    /// chains (thousands of facts), and the facts they share would otherwise be revisited
    /// once per path.
    pub(crate) fn ground_rule<const V: usize>(
        &self,
        rule: &CRule,
        env: &[Val; V],
        out: &mut Vec<AnchoredFact>,
    ) {
        /// A rule's binding on the walk: narrow, or a wide rule's (its interned row expanded).
        enum Binding {
            Narrow(Env),
            Wide(Box<WideEnv>),
        }
        let mut seen: FxHashSet<(u32, Tuple)> = FxHashSet::default();
        // (rule, binding, next source literal)
        let start = if V <= NARROW_VARS {
            Binding::Narrow(widen(env))
        } else {
            Binding::Wide(Box::new(widen(env)))
        };
        let mut stack: Vec<(&CRule, Binding, usize)> = vec![(rule, start, 0)];
        while let Some(top) = stack.last_mut() {
            let (r, i) = (top.0, top.2);
            let Some(l) = r.src_lits.get(i) else {
                stack.pop();
                continue;
            };
            top.2 += 1;
            if !matches!(l.kind, LitKind::Base | LitKind::Rec) {
                continue;
            }
            // A wide literal's (and every literal of a wide rule's) fact is keyed by its
            // interned row; a row never interned was never derived: nothing to ground.
            let key = match &top.1 {
                Binding::Narrow(e) => self.key_found(l.pred, l.arity as usize, &l.args, e),
                Binding::Wide(e) => self.key_found(l.pred, l.arity as usize, &l.args, e.as_ref()),
            };
            let Some(t) = key else { continue };
            match self.origin.get(&(l.pred, t)) {
                Some(FactOrigin::Anchored { domain, typicality }) => {
                    let g = AnchoredFact {
                        symbol: self.prog.preds[l.pred as usize].name.clone(),
                        domain: domain.name().to_string(),
                        object: self.syms.show(t[0]),
                        typicality: *typicality,
                    };
                    if !out.contains(&g) {
                        out.push(g);
                    }
                }
                Some(FactOrigin::Derived { rule, env }) if seen.insert((l.pred, t)) => {
                    let r = &self.prog.rules[*rule as usize];
                    let b = if r.wide {
                        Binding::Wide(Box::new(self.wide_env(env)))
                    } else {
                        Binding::Narrow(*env)
                    };
                    stack.push((r, b, 0));
                }
                _ => {}
            }
        }
    }
}
