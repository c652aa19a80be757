//! A program applied to one scene: the scene's facts (built-ins, anchored concepts), every
//! derived predicate computed stratum by stratum on crepe, fact scores, and the step function
//! both engines use to extend a partial binding by one literal.

#![allow(clippy::needless_range_loop)] // fixed-size arrays indexed in step with an arity

use rustc_hash::{FxHashMap, FxHashSet};

use super::ast::CmpOp;
use super::builtin::{measure, metric, on_holds, pair_holds, unary, Builtin, NEAR_GAP};
use super::concepts::{Concepts, Situation};
use super::program::{Arg, CLit, CRule, Domain, LitKind, PredKind, Program};
use super::value::{Env, Symbols, Tuple, Val, MAX_ARITY, MAX_VARS};
use mimesis_core::geom::Superellipse;

/// A partial binding with nothing bound.
pub const EMPTY_ENV: Env = [Val::NONE; MAX_VARS];

/// An object of the scene as the engine sees it.
#[derive(Debug, Clone)]
pub struct ObjGeom {
    /// Its id as a symbol.
    pub sym: Val,
    /// Its outline in the table frame.
    pub se: Superellipse,
}

/// Where a fact comes from, for grounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Origin {
    /// A built-in computed from poses (or the observation's motion order).
    Builtin,
    /// An anchored concept: the object's or motion's point lies in the region.
    Anchored {
        /// The domain.
        domain: Domain,
        /// The typicality of the point in the region.
        typicality: f64,
    },
    /// Derived by rule `rule` from the binding `env` (its best derivation).
    Derived {
        /// The rule id.
        rule: u32,
        /// The complete binding of the rule's variables.
        env: Env,
    },
}

/// The scene's facts and the derived predicates: the per-scene part of answering queries,
/// done once, shared by every task asked in that scene.
pub struct Model<'p> {
    /// The program.
    pub prog: &'p Program,
    /// The program's symbols plus the scene's ids.
    pub syms: Symbols,
    /// The objects, in scene order.
    pub objs: Vec<ObjGeom>,
    obj_by_sym: FxHashMap<Val, usize>,
    /// The scene's objects as given (for anchoring and grounding).
    pub situation: Situation,
    /// Facts of each predicate with their score (product of the typicalities they rest on).
    pub facts: Vec<FxHashMap<Tuple, f64>>,
    /// How each fact came to be.
    pub origin: FxHashMap<(u32, Tuple), Origin>,
    index: FxHashMap<(u32, u8, Tuple), Vec<(Tuple, f64)>>,
    indexed: FxHashSet<(u32, u8)>,
    /// Anchored predicates whose concept the knowledge base lacks.
    pub missing_concepts: Vec<u32>,
    /// Which engine enumerates all bindings of a task (both give the same answers).
    pub task_engine: super::query::TaskEngine,
    needed: Option<FxHashSet<u32>>,
    /// Graded typicality of objects outside an anchored concept's region, where the concept
    /// knowledge gives one (for explanations).
    pub graded: FxHashMap<(u32, Val), f64>,
}

/// Iterator over the extensions of a partial binding by one literal, with the score of the
/// fact used (1 for tests and built-ins).
pub enum StepIter<'a> {
    /// No extension.
    Empty,
    /// At most one.
    One(Option<(Env, f64)>),
    /// An index join.
    Join {
        /// The literal.
        lit: CLit,
        /// The binding so far.
        env: Env,
        /// The candidate facts.
        it: std::slice::Iter<'a, (Tuple, f64)>,
    },
    /// Computed extensions (dense built-ins).
    Many(std::vec::IntoIter<(Env, f64)>),
}

impl Iterator for StepIter<'_> {
    type Item = (Env, f64);
    fn next(&mut self) -> Option<(Env, f64)> {
        match self {
            StepIter::Empty => None,
            StepIter::One(o) => o.take(),
            StepIter::Join { lit, env, it } => {
                for (t, s) in it.by_ref() {
                    if let Some(e) = unify(lit, env, t) {
                        return Some((e, *s));
                    }
                }
                None
            }
            StepIter::Many(v) => v.next(),
        }
    }
}

/// The value an argument has under a binding (`NONE` if unbound or `_`).
#[inline]
pub fn arg_val(a: &Arg, env: &Env) -> Val {
    match a {
        Arg::Var(v) => env[*v as usize],
        Arg::Const(c) => *c,
        Arg::Any => Val::NONE,
    }
}

/// The literal's arguments under a binding, as a tuple.
#[inline]
pub fn instantiate(args: &[Arg; MAX_ARITY], env: &Env) -> Tuple {
    let mut t = [Val::NONE; MAX_ARITY];
    for i in 0..MAX_ARITY {
        t[i] = arg_val(&args[i], env);
    }
    t
}

/// The lookup key of a literal: its bound arguments (per its mask), the others `NONE`.
#[inline]
pub fn key_of(l: &CLit, env: &Env) -> Tuple {
    let mut t = [Val::NONE; MAX_ARITY];
    for i in 0..l.arity as usize {
        if l.mask & (1 << i) != 0 {
            t[i] = arg_val(&l.args[i], env);
        }
    }
    t
}

/// A tuple restricted to the positions of `mask`.
#[inline]
pub fn project(t: &Tuple, mask: u8) -> Tuple {
    let mut k = [Val::NONE; MAX_ARITY];
    for i in 0..MAX_ARITY {
        if mask & (1 << i) != 0 {
            k[i] = t[i];
        }
    }
    k
}

/// Extends `env` so that the literal's arguments equal `t`, if consistent.
#[inline]
pub fn unify(l: &CLit, env: &Env, t: &Tuple) -> Option<Env> {
    let mut e = *env;
    for i in 0..l.arity as usize {
        match l.args[i] {
            Arg::Var(v) => {
                let cur = e[v as usize];
                if cur.is_none() {
                    e[v as usize] = t[i];
                } else if cur != t[i] {
                    return None;
                }
            }
            Arg::Const(c) => {
                if c != t[i] {
                    return None;
                }
            }
            Arg::Any => {}
        }
    }
    Some(e)
}

/// Compares two values: `=`/`!=` on any values, orderings on numbers only (false otherwise).
pub fn compare(op: CmpOp, a: Val, b: Val) -> bool {
    match op {
        CmpOp::Eq => a == b,
        CmpOp::Ne => a != b,
        _ => match (a.as_fixed(), b.as_fixed()) {
            (Some(x), Some(y)) => match op {
                CmpOp::Lt => x < y,
                CmpOp::Le => x <= y,
                CmpOp::Gt => x > y,
                _ => x >= y,
            },
            _ => false,
        },
    }
}

/// Why a model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// Two objects share an id, or an object id equals a motion or zone id.
    #[error("id `{0}` is used twice in the scene (objects, zones and motions need distinct ids)")]
    DuplicateId(String),
}

impl<'p> Model<'p> {
    /// Builds the scene's facts and derives every predicate of the program (one crepe run per
    /// stratum). Anchored predicates whose concept `concepts` lacks hold of nothing and are
    /// listed in [`Model::missing_concepts`].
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

    /// The predicates this model derives (`None`: all of them).
    pub fn needed_preds(&self) -> Option<&FxHashSet<u32>> {
        self.needed.as_ref()
    }

    fn build_needed(
        prog: &'p Program,
        situation: &Situation,
        concepts: &dyn Concepts,
        needed: Option<FxHashSet<u32>>,
    ) -> Result<Model<'p>, ModelError> {
        let mut syms = prog.symbols.clone();
        let mut objs = Vec::with_capacity(situation.scene.objects.len());
        let mut obj_by_sym = FxHashMap::default();
        let mut ids = FxHashSet::default();
        for o in &situation.scene.objects {
            if !ids.insert(o.id.as_str()) {
                return Err(ModelError::DuplicateId(o.id.clone()));
            }
            let sym = Val::sym(syms.intern(&o.id));
            obj_by_sym.insert(sym, objs.len());
            objs.push(ObjGeom { sym, se: o.superellipse() });
        }
        for z in &situation.scene.zones {
            if !ids.insert(z.id.as_str()) {
                return Err(ModelError::DuplicateId(z.id.clone()));
            }
            syms.intern(&z.id);
        }
        for m in &situation.motions {
            if !ids.insert(m.id.as_str()) {
                return Err(ModelError::DuplicateId(m.id.clone()));
            }
            syms.intern(&m.id);
        }
        let mut model = Model {
            prog,
            syms,
            objs,
            obj_by_sym,
            situation: situation.clone(),
            facts: vec![FxHashMap::default(); prog.preds.len()],
            origin: FxHashMap::default(),
            index: FxHashMap::default(),
            indexed: FxHashSet::default(),
            missing_concepts: Vec::new(),
            task_engine: super::query::TaskEngine::default(),
            needed: needed.clone(),
            graded: FxHashMap::default(),
        };
        model.scene_facts();
        model.anchor(concepts, needed.as_ref());
        for s in 0..prog.strata.len() {
            let rules: Vec<&CRule> = prog.strata[s]
                .iter()
                .map(|&r| &prog.rules[r as usize])
                .filter(|r| needed.as_ref().map_or(true, |n| n.contains(&r.head_pred)))
                .collect();
            if rules.is_empty() {
                continue;
            }
            for r in &rules {
                model.ensure_indexes(r);
            }
            let complete = super::meta::run(&model, &rules);
            model.absorb(&rules, complete);
        }
        for t in &prog.tasks {
            model.ensure_indexes(&t.rule);
        }
        for t in &prog.triggers {
            model.ensure_indexes(&t.rule);
        }
        Ok(model)
    }

    fn add_fact(&mut self, pred: u32, t: Tuple, score: f64, origin: Origin) {
        self.facts[pred as usize].insert(t, score);
        if !matches!(origin, Origin::Builtin) {
            self.origin.insert((pred, t), origin);
        }
    }

    fn tuple(vals: &[Val]) -> Tuple {
        let mut t = [Val::NONE; MAX_ARITY];
        t[..vals.len()].copy_from_slice(vals);
        t
    }

    /// The materialised built-ins: object, motion, before, near, on, in_zone, zone.
    fn scene_facts(&mut self) {
        let pid = |b: Builtin| self.prog.pred_id(b.name()).unwrap_or(0);
        let (p_obj, p_mot, p_bef, p_near, p_on, p_zone) = (
            pid(Builtin::Object),
            pid(Builtin::Motion),
            pid(Builtin::Before),
            pid(Builtin::Near),
            pid(Builtin::On),
            pid(Builtin::InZone),
        );
        let syms: Vec<Val> = self.objs.iter().map(|o| o.sym).collect();
        for &s in &syms {
            self.add_fact(p_obj, Self::tuple(&[s]), 1.0, Origin::Builtin);
        }
        let motions: Vec<Val> = self
            .situation
            .motions
            .iter()
            .map(|m| Val::sym(self.syms.get(&m.id).unwrap_or(0)))
            .collect();
        for (i, &a) in motions.iter().enumerate() {
            self.add_fact(p_mot, Self::tuple(&[a]), 1.0, Origin::Builtin);
            for &b in &motions[i + 1..] {
                self.add_fact(p_bef, Self::tuple(&[a, b]), 1.0, Origin::Builtin);
            }
        }
        let spatial = match &self.needed {
            Some(n) => n.contains(&p_near) || n.contains(&p_on),
            None => self
                .prog
                .rules
                .iter()
                .map(|r| &r.lits)
                .chain(self.prog.tasks.iter().map(|t| &t.rule.lits))
                .chain(self.prog.triggers.iter().map(|t| &t.rule.lits))
                .flatten()
                .any(|l| l.pred == p_near || l.pred == p_on),
        };
        let pairs = if spatial { near_pairs(&self.objs) } else { Vec::new() };
        for (i, j) in pairs {
            let (a, b) = (syms[i], syms[j]);
            self.add_fact(p_near, Self::tuple(&[a, b]), 1.0, Origin::Builtin);
            self.add_fact(p_near, Self::tuple(&[b, a]), 1.0, Origin::Builtin);
            if on_holds(&self.objs[i].se, &self.objs[j].se) {
                self.add_fact(p_on, Self::tuple(&[a, b]), 1.0, Origin::Builtin);
            }
            if on_holds(&self.objs[j].se, &self.objs[i].se) {
                self.add_fact(p_on, Self::tuple(&[b, a]), 1.0, Origin::Builtin);
            }
        }
        let p_zone_of = pid(Builtin::Zone);
        let zones = self.situation.scene.zones.clone();
        for z in &zones {
            let zs = Val::sym(self.syms.get(&z.id).unwrap_or(0));
            self.add_fact(p_zone_of, Self::tuple(&[zs]), 1.0, Origin::Builtin);
            for (i, o) in self.objs.clone().iter().enumerate() {
                if z.contains(o.se.x, o.se.y) {
                    self.add_fact(p_zone, Self::tuple(&[syms[i], zs]), 1.0, Origin::Builtin);
                }
            }
        }
    }

    /// The anchored predicates: each holds of the objects (shape, color) or motions (action)
    /// whose point lies in its concept's region, with that typicality as the fact's score.
    fn anchor(&mut self, concepts: &dyn Concepts, needed: Option<&FxHashSet<u32>>) {
        for &p in &self.prog.anchored {
            if needed.is_some_and(|n| !n.contains(&p)) {
                continue;
            }
            let pred = &self.prog.preds[p as usize];
            let PredKind::Anchored(dom) = pred.kind else { continue };
            if !concepts.has(dom.name(), &pred.name) {
                self.missing_concepts.push(p);
                continue;
            }
            let mut found = Vec::new();
            match dom {
                Domain::Action => {
                    for m in &self.situation.motions {
                        if let Some(t) = concepts.motion_membership(&pred.name, m) {
                            found.push((Val::sym(self.syms.get(&m.id).unwrap_or(0)), t));
                        }
                    }
                }
                _ => {
                    for (i, o) in self.situation.scene.objects.iter().enumerate() {
                        if let Some(t) = concepts.membership(dom.name(), &pred.name, o) {
                            found.push((self.objs[i].sym, t));
                        } else if let Some(g) = concepts.graded(dom.name(), &pred.name, o) {
                            self.graded.insert((p, self.objs[i].sym), g);
                        }
                    }
                }
            }
            for (s, t) in found {
                if t.is_finite() && t > 0.0 {
                    let t = t.min(1.0);
                    self.add_fact(
                        p,
                        Self::tuple(&[s]),
                        t,
                        Origin::Anchored { domain: dom, typicality: t },
                    );
                }
            }
        }
    }

    /// Builds the indexes the rule's positive and negated literals look up.
    pub fn ensure_indexes(&mut self, r: &CRule) {
        for l in &r.lits {
            let full = (1u8 << l.arity) - 1;
            let needs = match l.kind {
                LitKind::Base => l.mask != full,
                LitKind::Neg => l.args[..l.arity as usize].iter().any(|a| matches!(a, Arg::Any)),
                _ => false,
            };
            if needs && self.indexed.insert((l.pred, l.mask)) {
                let mut groups: FxHashMap<Tuple, Vec<(Tuple, f64)>> = FxHashMap::default();
                for (t, s) in &self.facts[l.pred as usize] {
                    groups.entry(project(t, l.mask)).or_default().push((*t, *s));
                }
                for (k, mut v) in groups {
                    // Best first, so searches for the best binding find it early; ties in a
                    // fixed order so results do not depend on hashing.
                    v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
                    self.index.insert((l.pred, l.mask, k), v);
                }
            }
        }
    }

    /// Folds a stratum's complete bindings into facts, scoring each derived fact by its best
    /// derivation (max over derivations of the product of the body facts' scores).
    fn absorb(&mut self, rules: &[&CRule], complete: Vec<(u32, Env)>) {
        let by_id: FxHashMap<u32, &CRule> = rules.iter().map(|r| (r.id, *r)).collect();
        let mut score: FxHashMap<(u32, Tuple), (f64, u32, Env)> = FxHashMap::default();
        for _round in 0..64 {
            let mut changed = false;
            for (rid, env) in &complete {
                let r = by_id[rid];
                let mut s = 1.0;
                for l in &r.lits {
                    match l.kind {
                        LitKind::Base => {
                            s *= self.facts[l.pred as usize]
                                .get(&instantiate(&l.args, env))
                                .copied()
                                .unwrap_or(0.0)
                        }
                        LitKind::Rec => {
                            s *=
                                score.get(&(l.pred, instantiate(&l.args, env))).map_or(0.0, |x| x.0)
                        }
                        _ => {}
                    }
                }
                let head = instantiate(&r.head, env);
                let e = score.entry((r.head_pred, head)).or_insert((0.0, *rid, *env));
                if s > e.0 + 1e-12 {
                    *e = (s, *rid, *env);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        for ((p, t), (s, rule, env)) in score {
            self.add_fact(p, t, s, Origin::Derived { rule, env });
        }
    }

    /// The object index of a value, if it names an object.
    pub fn object_of(&self, v: Val) -> Option<usize> {
        self.obj_by_sym.get(&v).copied()
    }

    /// Whether a fact holds (any predicate but the dense built-ins).
    pub fn holds(&self, pred: u32, t: &Tuple) -> bool {
        self.facts[pred as usize].contains_key(t)
    }

    /// The extensions of `env` by literal `l` (not `Rec`, which crepe joins itself).
    pub fn step<'a>(&'a self, l: &CLit, env: &Env) -> StepIter<'a> {
        match l.kind {
            LitKind::Base => {
                let full = (1u8 << l.arity) - 1;
                if l.mask == full {
                    match self.facts[l.pred as usize].get(&instantiate(&l.args, env)) {
                        Some(&s) => StepIter::One(Some((*env, s))),
                        None => StepIter::Empty,
                    }
                } else {
                    match self.index.get(&(l.pred, l.mask, key_of(l, env))) {
                        Some(v) => StepIter::Join { lit: *l, env: *env, it: v.iter() },
                        None => StepIter::Empty,
                    }
                }
            }
            LitKind::Rec => StepIter::Empty,
            LitKind::Neg => {
                let any = l.args[..l.arity as usize].iter().any(|a| matches!(a, Arg::Any));
                let exists = if any {
                    self.index.contains_key(&(l.pred, l.mask, key_of(l, env)))
                } else {
                    self.facts[l.pred as usize].contains_key(&instantiate(&l.args, env))
                };
                StepIter::One((!exists).then_some((*env, 1.0)))
            }
            LitKind::Lazy(b) => StepIter::Many(self.lazy(b, l, env).into_iter()),
            LitKind::NegLazy(b) => {
                let none = self.lazy(b, l, env).is_empty();
                StepIter::One(none.then_some((*env, 1.0)))
            }
            LitKind::Cmp(op) => {
                let (a, b) = (arg_val(&l.args[0], env), arg_val(&l.args[1], env));
                if op == CmpOp::Eq && (a.is_none() || b.is_none()) {
                    let mut e = *env;
                    match (l.args[0], l.args[1]) {
                        (Arg::Var(v), _) if a.is_none() && !b.is_none() => e[v as usize] = b,
                        (_, Arg::Var(v)) if b.is_none() && !a.is_none() => e[v as usize] = a,
                        _ => return StepIter::Empty,
                    }
                    StepIter::One(Some((e, 1.0)))
                } else if !a.is_none() && !b.is_none() && compare(op, a, b) {
                    StepIter::One(Some((*env, 1.0)))
                } else {
                    StepIter::Empty
                }
            }
        }
    }

    /// The candidate objects of an argument: the one it is bound to, or all.
    fn candidates(&self, a: &Arg, env: &Env) -> Vec<usize> {
        let v = arg_val(a, env);
        if v.is_none() {
            (0..self.objs.len()).collect()
        } else {
            self.object_of(v).into_iter().collect()
        }
    }

    /// A dense built-in's extensions of `env`.
    fn lazy(&self, b: Builtin, l: &CLit, env: &Env) -> Vec<(Env, f64)> {
        let mut out = Vec::new();
        let xs = self.candidates(&l.args[0], env);
        if unary(b) {
            for &i in &xs {
                let x = &self.objs[i];
                let t = [x.sym, Val::num(measure(b, &x.se)), Val::NONE, Val::NONE];
                if let Some(e) = unify(l, env, &t) {
                    out.push((e, 1.0));
                }
            }
            return out;
        }
        let ys = self.candidates(&l.args[1], env);
        for &i in &xs {
            for &j in &ys {
                if i == j {
                    continue;
                }
                let (x, y) = (&self.objs[i], &self.objs[j]);
                let mut t = [x.sym, y.sym, Val::NONE, Val::NONE];
                match b {
                    Builtin::Distance | Builtin::Gap => t[2] = Val::num(metric(b, &x.se, &y.se)),
                    Builtin::Offset => {
                        t[2] = Val::num(y.se.x - x.se.x);
                        t[3] = Val::num(y.se.y - x.se.y);
                    }
                    _ => {
                        if !pair_holds(b, &x.se, &y.se) {
                            continue;
                        }
                    }
                }
                if let Some(e) = unify(l, env, &t) {
                    out.push((e, 1.0));
                }
            }
        }
        out
    }
}

/// Pairs (i < j) of objects whose outline gap is under [`NEAR_GAP`]: a grid finds candidates,
/// circle bounds settle most pairs, a refined polygon gap all but a ±0.5 mm band around the
/// threshold, where `Superellipse::gap` decides.
pub fn near_pairs(objs: &[ObjGeom]) -> Vec<(usize, usize)> {
    let rmax: Vec<f64> = objs.iter().map(|o| o.se.bounding_radius()).collect();
    let polys: Vec<Vec<[f64; 2]>> = objs.iter().map(|o| o.se.outline(64)).collect();
    let rmin: Vec<f64> = objs
        .iter()
        .zip(&polys)
        .map(|(o, p)| {
            p.iter().map(|q| (q[0] - o.se.x).hypot(q[1] - o.se.y)).fold(f64::INFINITY, f64::min)
                * 0.99
        })
        .collect();
    let cell = 2.0 * rmax.iter().copied().fold(0.0, f64::max) + NEAR_GAP + 1e-9;
    let mut grid: FxHashMap<(i64, i64), Vec<usize>> = FxHashMap::default();
    let key = |o: &ObjGeom| ((o.se.x / cell).floor() as i64, (o.se.y / cell).floor() as i64);
    for (i, o) in objs.iter().enumerate() {
        grid.entry(key(o)).or_default().push(i);
    }
    let mut out = Vec::new();
    for (i, o) in objs.iter().enumerate() {
        let (cx, cy) = key(o);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(cands) = grid.get(&(cx + dx, cy + dy)) else { continue };
                for &j in cands {
                    if j <= i {
                        continue;
                    }
                    let d = (o.se.x - objs[j].se.x).hypot(o.se.y - objs[j].se.y);
                    if d - rmax[i] - rmax[j] >= NEAR_GAP {
                        continue;
                    }
                    let near = d - rmin[i] - rmin[j] < NEAR_GAP || {
                        let g = poly_gap(&polys[i], &polys[j], &o.se, &objs[j].se);
                        if (g - NEAR_GAP).abs() > 0.0005 {
                            g < NEAR_GAP
                        } else {
                            o.se.gap(&objs[j].se) < NEAR_GAP
                        }
                    };
                    if near {
                        out.push((i, j));
                    }
                }
            }
        }
    }
    out
}

/// Gap between two outlines: the closest pair of edges of the 64-point polygons, refined at
/// the resolution of a 256-point outline around them (what `Superellipse::gap` computes,
/// without its all-pairs cost); 0 if a vertex of one lies inside the other.
fn poly_gap(pa: &[[f64; 2]], pb: &[[f64; 2]], a: &Superellipse, b: &Superellipse) -> f64 {
    if pa.iter().any(|p| b.contains(p[0], p[1])) || pb.iter().any(|p| a.contains(p[0], p[1])) {
        return 0.0;
    }
    let (ia, ib) = closest_vertices(pa, pb);
    let n = pa.len();
    let local = |se: &Superellipse, i: usize| -> Vec<[f64; 2]> {
        // Polar angles from 2 coarse steps before to 2 after, at 4x the resolution.
        (-8i64..=8)
            .map(|k| {
                let phi = std::f64::consts::TAU * (i as f64 + k as f64 / 4.0) / n as f64;
                let r = se.radius(phi);
                let (x, y) = se.to_frame(r * phi.cos(), r * phi.sin());
                [x, y]
            })
            .collect()
    };
    let (la, lb) = (local(a, ia), local(b, ib));
    let mut best = f64::INFINITY;
    for (poly, pts) in [(&la, &lb), (&lb, &la)] {
        for w in poly.windows(2) {
            for q in pts.iter() {
                best = best.min(seg_d2(*q, w[0], w[1]));
            }
        }
    }
    best.sqrt()
}

fn seg_d2(p: [f64; 2], s: [f64; 2], e: [f64; 2]) -> f64 {
    let (dx, dy) = (e[0] - s[0], e[1] - s[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 == 0.0 {
        0.0
    } else {
        (((p[0] - s[0]) * dx + (p[1] - s[1]) * dy) / l2).clamp(0.0, 1.0)
    };
    let (ux, uy) = (p[0] - s[0] - t * dx, p[1] - s[1] - t * dy);
    ux * ux + uy * uy
}

/// Indices of the closest pair of vertices of two polygons.
fn closest_vertices(pa: &[[f64; 2]], pb: &[[f64; 2]]) -> (usize, usize) {
    let mut best = (f64::INFINITY, 0, 0);
    for (i, p) in pa.iter().enumerate() {
        for (j, q) in pb.iter().enumerate() {
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if d < best.0 {
                best = (d, i, j);
            }
        }
    }
    (best.1, best.2)
}
