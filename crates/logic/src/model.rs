//! A program applied to one scene: the scene's facts (built-ins, anchored concepts), the
//! derived facts with their scores (filled stratum by stratum by `derive.rs`), the indexes,
//! and the step function both engines use to extend a partial binding by one literal.

#![allow(clippy::needless_range_loop)] // fixed-size arrays indexed in step with an arity

use std::sync::Mutex;

use rustc_hash::{FxHashMap, FxHashSet};

use super::ast::CmpOp;
use super::bind::{arg_val, compare, instantiate, key_of, project, unify};
use super::builtin::{measure, metric, on_holds, pair_holds, unary, Builtin};
use super::ir::{AnchorDomain, Arg, CLit, CRule, LitKind, PredKind};
use super::near::{near_pairs, ObjGeom};
use super::program::Program;
use super::situation::{Concepts, Situation};
use super::value::{arith, ArithFault, Env, Symbols, Tuple, Val};
use super::value::{Rows, WideTuple, NARROW_ARITY};

/// Where a fact comes from, for grounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum FactOrigin {
    /// A built-in computed from poses (or the observation's motion order), or a tuple of an
    /// `.input` relation read from its facts file.
    Builtin,
    /// An anchored concept: the object's or motion's point lies in the region.
    Anchored {
        /// The domain.
        domain: AnchorDomain,
        /// The typicality of the point in the region.
        typicality: f64,
    },
    /// Derived by rule `rule` from the binding `env` (its best derivation).
    Derived {
        /// The rule id.
        rule: u32,
        /// The complete binding of the rule's variables (a wide rule's: `env[0]` is the
        /// interned row of its binding, [`Model::wide_env`]).
        env: Env,
    },
}

/// The scene's facts and the derived predicates: the per-scene part of answering queries,
/// done once, shared by every task asked in that scene.
///
/// ```
/// use mimesis_core::scene::{Hsv, Pose, Scene, SceneObject, Shape};
/// use mimesis_logic::{EllipsoidConcepts, Model, Program, Situation, Want};
///
/// let rules = "anchored red/1 in color.\n\
///              task stack(X, Y) :- red(X), object(Y), X != Y, not on(_, Y) => reach(X), grasp(X), transfer_relative(X, Y).\n";
/// let program = Program::from_sources(&[("demo.rules".into(), rules.into())])?;
/// let concepts =
///     EllipsoidConcepts::default().with("color", "red", &[0.0, 0.85, 0.9], &[20.0, 0.4, 0.4]);
/// let object = |id: &str, x: f64, h: f64| SceneObject {
///     id: id.into(),
///     shape: Shape { a: 0.04, b: 0.02, m: 4.0 },
///     pose: Pose { x, y: 0.3, theta: 0.0 },
///     color: Hsv { h, s: 0.85, v: 0.9 },
/// };
/// let scene = Scene {
///     objects: vec![object("o1", 0.3, 5.0), object("o2", 0.6, 120.0)],
///     ..Scene::default()
/// };
/// let mut model = Model::build(&program, &Situation { scene, motions: Vec::new() }, &concepts)?;
///
/// let yes = model.query("stack(X, Y)", Want::All)?;
/// assert_eq!(yes.bindings.len(), 1);
/// assert_eq!(yes.bindings[0].plan[2], "transfer_relative(o1, o2)");
/// assert_eq!(yes.bindings[0].grounding[0].symbol, "red");
///
/// // o2 is not red: the explanation names the literal that fails.
/// let no = model.query("stack(o2, Y)", Want::All)?;
/// assert!(!no.can_do && no.needs_demonstration);
/// assert_eq!(no.explanation.unwrap().literal, "red(o2)");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Model<'p> {
    /// The program.
    pub(crate) prog: &'p Program,
    /// The program's symbols plus the scene's ids.
    pub(crate) syms: Symbols,
    /// The objects, in scene order.
    pub(crate) objs: Vec<ObjGeom>,
    obj_by_sym: FxHashMap<Val, usize>,
    /// The scene's objects as given (for anchoring and grounding).
    pub(crate) situation: Situation,
    /// Facts of each predicate with their score (product of the typicalities they rest on).
    pub(crate) facts: Vec<FxHashMap<Tuple, f64>>,
    /// How each fact came to be.
    pub(crate) origin: FxHashMap<(u32, Tuple), FactOrigin>,
    /// Per predicate: whether every fact of it so far has score 1 (facts files, built-ins),
    /// so that scoring a binding need not look its facts up.
    unit_scores: Vec<bool>,
    index: FxHashMap<(u32, u16, Tuple), Vec<(Tuple, f64)>>,
    indexed: FxHashSet<(u32, u16)>,
    /// The interned rows: wide relations' tuples and wide rules' bindings (the keys `facts`
    /// and `origin` hold for them).
    pub(crate) rows: Rows,
    /// The facts of each wide relation (more than [`NARROW_ARITY`] arguments) as the wide
    /// path joins them, with their scores (the same facts as `facts`, keyed by row there).
    pub(crate) wide_facts: FxHashMap<u32, FxHashMap<WideTuple, f64>>,
    wide_index: FxHashMap<(u32, u16, WideTuple), Vec<(WideTuple, f64)>>,
    /// Anchored predicates whose concept the knowledge base lacks.
    pub(crate) missing_concepts: Vec<u32>,
    /// The predicates derived (`None`: all).
    needed: Option<FxHashSet<u32>>,
    /// Graded typicality of objects outside an anchored concept's region, where the concept
    /// knowledge gives one (for explanations).
    pub(crate) graded: FxHashMap<(u32, Val), f64>,
    /// The first arithmetic fault met (site, fault, operands), reported after the run.
    pub(crate) arith_fault: Mutex<Option<(u32, ArithFault, Val, Val)>>,
    /// Whether a query's enumeration passed the evaluation's bound (reported after it).
    pub(crate) over_bound: std::sync::atomic::AtomicBool,
    /// Whether the process's heap passed the program's memory bound during an evaluation
    /// (every step then finds nothing, so the evaluation winds down and fails).
    over_memory: std::sync::atomic::AtomicBool,
    /// Steps taken since the heap was last looked at ([`Model::out_of_memory`]).
    ticks: std::sync::atomic::AtomicU32,
    /// The aggregates' values computed so far, by (aggregate, group key values); `None`: no
    /// value for that key (`aggregate.rs`).
    #[allow(clippy::type_complexity)]
    pub(crate) agg_cache: Mutex<FxHashMap<(u32, Vec<Val>), Option<Val>>>,
}

/// Iterator over the extensions of a partial binding (of `V` variables) by one literal, with
/// the score of the fact used (1 for tests and built-ins).
pub(crate) enum StepIter<'a, const V: usize = { super::value::NARROW_VARS }> {
    /// No extension.
    Empty,
    /// At most one.
    One(Option<([Val; V], f64)>),
    /// An index join.
    Join {
        /// The literal.
        lit: &'a CLit,
        /// The binding so far.
        env: [Val; V],
        /// The candidate facts.
        it: std::slice::Iter<'a, (Tuple, f64)>,
    },
    /// An index join on a wide relation.
    JoinWide {
        /// The literal.
        lit: &'a CLit,
        /// The binding so far.
        env: [Val; V],
        /// The candidate facts.
        it: std::slice::Iter<'a, (WideTuple, f64)>,
    },
    /// Computed extensions (dense built-ins).
    Many(std::vec::IntoIter<([Val; V], f64)>),
}

impl<const V: usize> Iterator for StepIter<'_, V> {
    type Item = ([Val; V], f64);
    fn next(&mut self) -> Option<([Val; V], f64)> {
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
            StepIter::JoinWide { lit, env, it } => {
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

/// Why a model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// Two objects share an id, or an object id equals a motion or zone id.
    #[error("id `{0}` is used twice in the scene (objects, zones and motions need distinct ids)")]
    DuplicateId(String),
    /// The evaluation found more complete rule bindings (derivations) than its bound.
    #[error("the rules derive more than {limit} facts and derivations (the evaluation's bound)")]
    Limit {
        /// The bound: most derivations (complete rule bindings) one model may hold.
        limit: usize,
    },
    /// The process held more heap than the evaluation's memory bound while the rules were
    /// evaluated ([`Program::set_max_memory`]).
    #[error("the evaluation used more than {} MiB of memory (the evaluation's bound)", limit >> 20)]
    Memory {
        /// The bound, in bytes of heap.
        limit: usize,
    },
    /// An arithmetic step divided by zero or overflowed while the rules were evaluated.
    #[error("{location}: {fault} in `{expression}` (with {operands})")]
    Arithmetic {
        /// `file:line:col` of the expression.
        location: String,
        /// The expression's text.
        expression: String,
        /// What went wrong.
        fault: ArithFault,
        /// The operands' values, e.g. `A = 7, B = 0`… shown as `7 and 0`.
        operands: String,
    },
}

impl<'p> Model<'p> {
    /// An empty model of the situation: its objects, zones and motions interned, no fact yet
    /// (`derive.rs` fills it). Only the predicates in `needed` will be derived (`None`: all).
    pub(crate) fn new(
        prog: &'p Program,
        situation: &Situation,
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
        Ok(Model {
            prog,
            syms,
            objs,
            obj_by_sym,
            situation: situation.clone(),
            facts: vec![FxHashMap::default(); prog.preds.len()],
            origin: FxHashMap::default(),
            unit_scores: vec![true; prog.preds.len()],
            index: FxHashMap::default(),
            indexed: FxHashSet::default(),
            rows: Rows::default(),
            wide_facts: FxHashMap::default(),
            wide_index: FxHashMap::default(),
            missing_concepts: Vec::new(),
            needed,
            graded: FxHashMap::default(),
            arith_fault: Mutex::new(None),
            over_bound: std::sync::atomic::AtomicBool::new(false),
            over_memory: std::sync::atomic::AtomicBool::new(false),
            ticks: std::sync::atomic::AtomicU32::new(0),
            agg_cache: Mutex::default(),
        })
    }

    /// Whether the process holds more heap than the program's bound
    /// ([`Program::set_max_memory`]); looked at once every 4,096 calls, so it costs one
    /// counter per step. Once true it stays true for this model.
    pub(crate) fn out_of_memory(&self) -> bool {
        use std::sync::atomic::Ordering::Relaxed;
        if self.over_memory.load(Relaxed) {
            return true;
        }
        // A plain load and store, not an atomic add: a lost tick under a race only delays
        // the next look.
        let n = self.ticks.load(Relaxed).wrapping_add(1);
        self.ticks.store(n, Relaxed);
        if n % 4096 != 0 || !mimesis_core::memory::over(self.prog.max_memory) {
            return false;
        }
        self.over_memory.store(true, Relaxed);
        true
    }

    /// The bound an evaluation passed (derivations or memory), as an error, if it did; the
    /// derivation flag is forgotten (a later query may stay within it), the memory one kept.
    pub(crate) fn take_bound_error(&self) -> Option<ModelError> {
        use std::sync::atomic::Ordering::Relaxed;
        if self.over_memory.load(Relaxed) {
            return Some(ModelError::Memory { limit: self.prog.max_memory });
        }
        self.over_bound
            .swap(false, Relaxed)
            .then_some(ModelError::Limit { limit: self.prog.max_derivations })
    }

    /// The first arithmetic fault met so far, as an error (and forgets it).
    pub(crate) fn take_arith_fault(&self) -> Option<ModelError> {
        let (site, fault, a, b) = self.arith_fault.lock().ok()?.take()?;
        let (file, span) = self.prog.arith_sites.get(site as usize)?.clone();
        let src = &self.prog.sources[file];
        let (line, col) = src.line_col(span.start);
        Some(ModelError::Arithmetic {
            location: format!("{}:{line}:{col}", src.name),
            expression: src.text.get(span).unwrap_or("").trim().to_string(),
            fault,
            operands: format!("{} and {}", self.syms.show(a), self.syms.show(b)),
        })
    }

    /// The program this model applies.
    pub fn program(&self) -> &'p Program {
        self.prog
    }

    /// The situation (scene and motions) it was built for.
    pub fn situation(&self) -> &Situation {
        &self.situation
    }

    /// The predicates this model derives (`None`: all of them).
    pub fn needed_preds(&self) -> Option<&FxHashSet<u32>> {
        self.needed.as_ref()
    }

    /// The names of the anchored predicates whose concept the knowledge base lacks (they hold
    /// of nothing here).
    pub fn missing_concepts(&self) -> Vec<&str> {
        self.missing_concepts.iter().map(|&p| self.prog.preds[p as usize].name.as_str()).collect()
    }

    /// How many facts hold in this scene, over every materialised predicate.
    pub fn fact_count(&self) -> usize {
        self.facts.iter().map(|f| f.len()).sum()
    }

    fn add_fact(&mut self, pred: u32, t: Tuple, score: f64, origin: FactOrigin) {
        if self.prog.preds[pred as usize].arity > NARROW_ARITY {
            let mut w = [Val::NONE; super::value::MAX_ARITY];
            let row = self.rows.get(t[0]);
            w[..row.len()].copy_from_slice(row);
            self.wide_facts.entry(pred).or_default().insert(w, score);
        }
        self.facts[pred as usize].insert(t, score);
        self.unit_scores[pred as usize] &= score == 1.0;
        let keep = match origin {
            FactOrigin::Builtin => false,
            FactOrigin::Derived { .. } => self.prog.keep_derivations,
            FactOrigin::Anchored { .. } => true,
        };
        if keep {
            self.origin.insert((pred, t), origin);
        }
    }

    fn tuple(vals: &[Val]) -> Tuple {
        let mut t = [Val::NONE; NARROW_ARITY];
        t[..vals.len()].copy_from_slice(vals);
        t
    }

    /// The key `facts` and `origin` hold for a fact of `pred` with these arguments: the
    /// arguments themselves, or for a wide relation its interned row.
    pub(crate) fn fact_key(&mut self, pred: u32, w: &WideTuple) -> Tuple {
        let arity = self.prog.preds[pred as usize].arity;
        let mut t = [Val::NONE; NARROW_ARITY];
        if arity > NARROW_ARITY {
            t[0] = self.rows.intern(&w[..arity]);
        } else {
            t.copy_from_slice(&w[..NARROW_ARITY]);
        }
        t
    }

    /// The key of a fact of `pred`, if the fact's row is interned (always, for narrow
    /// relations).
    pub(crate) fn find_key(&self, pred: u32, vals: &[Val]) -> Option<Tuple> {
        let arity = self.prog.preds[pred as usize].arity;
        let mut t = [Val::NONE; NARROW_ARITY];
        if arity > NARROW_ARITY {
            t[0] = self.rows.find(&vals[..arity])?;
        } else {
            t[..arity].copy_from_slice(&vals[..arity]);
        }
        Some(t)
    }

    /// A fact's arguments from its key (a wide relation's row expanded).
    pub(crate) fn fact_args<'a>(&'a self, pred: u32, t: &'a Tuple) -> &'a [Val] {
        let arity = self.prog.preds[pred as usize].arity;
        if arity > NARROW_ARITY {
            self.rows.get(t[0])
        } else {
            &t[..arity]
        }
    }

    /// A wide rule's binding from the `env` its origin holds (the interned row expanded).
    pub(crate) fn wide_env(&self, env: &Env) -> super::value::WideEnv {
        let mut w = super::bind::EMPTY_WIDE_ENV;
        let row = self.rows.get(env[0]);
        w[..row.len()].copy_from_slice(row);
        w
    }

    /// The materialised built-ins: object, motion, before, near, on, in_zone, zone.
    pub(crate) fn scene_facts(&mut self) {
        let pid = |b: Builtin| self.prog.pred_id(b.name()).unwrap_or(0);
        let (p_obj, p_mot, p_bef, p_near, p_on, p_zone) = (
            pid(Builtin::Object),
            pid(Builtin::Motion),
            pid(Builtin::Before),
            pid(Builtin::Near),
            pid(Builtin::On),
            pid(Builtin::InZone),
        );
        for &(p, t) in &self.prog.input_facts {
            if self.needed.as_ref().map_or(true, |n| n.contains(&p)) {
                self.add_fact(p, t, 1.0, FactOrigin::Builtin);
            }
        }
        for (p, w) in &self.prog.wide_input_facts {
            if self.needed.as_ref().map_or(true, |n| n.contains(p)) {
                let t = self.fact_key(*p, w);
                self.add_fact(*p, t, 1.0, FactOrigin::Builtin);
            }
        }
        let syms: Vec<Val> = self.objs.iter().map(|o| o.sym).collect();
        for &s in &syms {
            self.add_fact(p_obj, Self::tuple(&[s]), 1.0, FactOrigin::Builtin);
        }
        let motions: Vec<Val> = self
            .situation
            .motions
            .iter()
            .map(|m| Val::sym(self.syms.get(&m.id).unwrap_or(0)))
            .collect();
        for (i, &a) in motions.iter().enumerate() {
            self.add_fact(p_mot, Self::tuple(&[a]), 1.0, FactOrigin::Builtin);
            for &b in &motions[i + 1..] {
                self.add_fact(p_bef, Self::tuple(&[a, b]), 1.0, FactOrigin::Builtin);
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
                .chain(self.prog.aggs.iter().map(|a| &a.lits))
                .flatten()
                .any(|l| l.pred == p_near || l.pred == p_on),
        };
        let pairs = if spatial { near_pairs(&self.objs) } else { Vec::new() };
        for (i, j) in pairs {
            let (a, b) = (syms[i], syms[j]);
            self.add_fact(p_near, Self::tuple(&[a, b]), 1.0, FactOrigin::Builtin);
            self.add_fact(p_near, Self::tuple(&[b, a]), 1.0, FactOrigin::Builtin);
            if on_holds(&self.objs[i].se, &self.objs[j].se) {
                self.add_fact(p_on, Self::tuple(&[a, b]), 1.0, FactOrigin::Builtin);
            }
            if on_holds(&self.objs[j].se, &self.objs[i].se) {
                self.add_fact(p_on, Self::tuple(&[b, a]), 1.0, FactOrigin::Builtin);
            }
        }
        let p_zone_of = pid(Builtin::Zone);
        let zones = self.situation.scene.zones.clone();
        for z in &zones {
            let zs = Val::sym(self.syms.get(&z.id).unwrap_or(0));
            self.add_fact(p_zone_of, Self::tuple(&[zs]), 1.0, FactOrigin::Builtin);
            for (i, o) in self.objs.clone().iter().enumerate() {
                if z.contains(o.se.x, o.se.y) {
                    self.add_fact(p_zone, Self::tuple(&[syms[i], zs]), 1.0, FactOrigin::Builtin);
                }
            }
        }
    }

    /// The anchored predicates: each holds of the objects (shape, color) or motions (action)
    /// whose point lies in its concept's region, with that typicality as the fact's score.
    pub(crate) fn anchor(&mut self, concepts: &dyn Concepts) {
        for &p in &self.prog.anchored {
            if self.needed.as_ref().is_some_and(|n| !n.contains(&p)) {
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
                AnchorDomain::Action => {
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
                        FactOrigin::Anchored { domain: dom, typicality: t },
                    );
                }
            }
        }
    }

    /// Builds the indexes the rule's positive and negated literals look up.
    pub(crate) fn ensure_indexes(&mut self, r: &CRule) {
        for l in &r.lits {
            self.ensure_lit_index(l);
        }
    }

    /// Builds the index one literal looks up, if it needs one and it is not built yet.
    pub(crate) fn ensure_lit_index(&mut self, l: &CLit) {
        if let LitKind::Agg(_) = l.kind {
            return self.ensure_aggregate_indexes(l.pred);
        }
        let full = l.full_mask();
        let needs = match l.kind {
            LitKind::Base => l.mask != full,
            LitKind::Neg => l.args[..l.arity as usize].iter().any(|a| matches!(a, Arg::Any)),
            _ => false,
        };
        if needs && l.is_wide() && self.indexed.insert((l.pred, l.mask)) {
            let mut groups: FxHashMap<WideTuple, Vec<(WideTuple, f64)>> = FxHashMap::default();
            for (t, s) in self.wide_facts.get(&l.pred).into_iter().flatten() {
                groups.entry(project(t, l.mask)).or_default().push((*t, *s));
            }
            for (k, mut v) in groups {
                v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
                self.wide_index.insert((l.pred, l.mask, k), v);
            }
        } else if needs && self.indexed.insert((l.pred, l.mask)) {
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
            if r.wide {
                // The binding is an interned row; the facts are wide tuples or rows.
                let we = self.wide_env(env);
                let w = instantiate(&r.head, &we);
                let hk = self.fact_key(r.head_pred, &w);
                head.push(number((r.head_pred, hk), &mut fact_key));
                let mut s = 1.0;
                rec_at.push(rec.len());
                for l in &r.lits {
                    match l.kind {
                        LitKind::Base if self.unit_scores[l.pred as usize] => {}
                        LitKind::Base => {
                            let w: WideTuple = instantiate(&l.args, &we);
                            s *= self
                                .find_key(l.pred, &w)
                                .and_then(|k| self.facts[l.pred as usize].get(&k))
                                .copied()
                                .unwrap_or(0.0)
                        }
                        LitKind::Rec => {
                            let w: WideTuple = instantiate(&l.args, &we);
                            let k = self.fact_key(l.pred, &w);
                            rec.push(number((l.pred, k), &mut fact_key))
                        }
                        _ => {}
                    }
                }
                base.push(s);
                continue;
            }
            head.push(number((r.head_pred, instantiate(&r.head, env)), &mut fact_key));
            let mut s = 1.0;
            rec_at.push(rec.len());
            for l in &r.lits {
                match l.kind {
                    // A factor of 1 changes no product.
                    LitKind::Base if self.unit_scores[l.pred as usize] => {}
                    LitKind::Base => {
                        s *= self.facts[l.pred as usize]
                            .get(&instantiate::<NARROW_ARITY, _>(&l.args, env))
                            .copied()
                            .unwrap_or(0.0)
                    }
                    LitKind::Rec => {
                        rec.push(number((l.pred, instantiate(&l.args, env)), &mut fact_key))
                    }
                    _ => {}
                }
            }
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

    /// Adds a stratum's facts found by [`seminaive`](super) when every derivation scores 1:
    /// each fact with the first binding that derived it, which is the derivation the scoring
    /// fold ([`Model::absorb`]) keeps then (`derive.rs` says why).
    pub(crate) fn absorb_firsts(&mut self, firsts: Vec<(u32, Tuple, u32)>, envs: Vec<Env>) {
        // Without kept derivations there are no bindings, and `add_fact` keeps no origin.
        for (i, (p, t, rule)) in firsts.into_iter().enumerate() {
            let env = envs.get(i).copied().unwrap_or([Val::NONE; super::value::NARROW_VARS]);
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

    /// The object index of a value, if it names an object.
    pub(crate) fn object_of(&self, v: Val) -> Option<usize> {
        self.obj_by_sym.get(&v).copied()
    }

    /// The extensions of `env` by literal `l` without their scores, each counted against the
    /// memory bound (one step can yield thousands: a join on an unbound variable), and none
    /// once the heap is past it.
    pub(crate) fn extensions<'a>(
        &'a self,
        l: &'a CLit,
        env: &Env,
    ) -> impl Iterator<Item = Env> + 'a {
        self.step(l, env).map(|x| x.0).take_while(move |_| !self.out_of_memory())
    }

    /// A literal on a wide relation (positive or negated), on the wide facts and indexes.
    #[cold]
    fn step_wide<'a, const V: usize>(&'a self, l: &'a CLit, env: &[Val; V]) -> StepIter<'a, V> {
        let facts = self.wide_facts.get(&l.pred);
        let full = l.full_mask();
        if l.kind == LitKind::Neg {
            let any = l.args[..l.arity as usize].iter().any(|a| matches!(a, Arg::Any));
            let exists = if any {
                self.wide_index.contains_key(&(l.pred, l.mask, key_of(l, env)))
            } else {
                facts.is_some_and(|f| {
                    f.contains_key(&instantiate::<{ super::value::MAX_ARITY }, V>(&l.args, env))
                })
            };
            return StepIter::One((!exists).then_some((*env, 1.0)));
        }
        if l.mask == full {
            let t: WideTuple = instantiate(&l.args, env);
            match facts.and_then(|f| f.get(&t)) {
                Some(&s) => StepIter::One(Some((*env, s))),
                None => StepIter::Empty,
            }
        } else {
            match self.wide_index.get(&(l.pred, l.mask, key_of(l, env))) {
                Some(v) => StepIter::JoinWide { lit: l, env: *env, it: v.iter() },
                None => StepIter::Empty,
            }
        }
    }

    /// The candidate facts of a positive literal on a narrow relation looked up by a partial
    /// key (what [`Model::step`] joins, in the same order), for the semi-naive joins that bind
    /// in place. Only for such a literal (`seminaive` decides it once per plan).
    #[inline]
    pub(crate) fn join_slice<const V: usize>(&self, l: &CLit, env: &[Val; V]) -> &[(Tuple, f64)] {
        self.index.get(&(l.pred, l.mask, key_of(l, env))).map_or(&[], |v| v.as_slice())
    }

    /// [`Model::passes`] when `test`, else `None`.
    #[inline]
    pub(crate) fn passes_if<const V: usize>(
        &self,
        test: bool,
        l: &CLit,
        env: &[Val; V],
    ) -> Option<bool> {
        if test {
            self.passes(l, env)
        } else {
            None
        }
    }

    /// Whether an evaluation passed the memory bound (the flag [`Model::out_of_memory`]
    /// sets; the heap is not looked at).
    #[inline]
    pub(crate) fn over_memory(&self) -> bool {
        self.over_memory.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Whether `env` passes a literal that binds nothing (a positive narrow literal with every
    /// argument bound, a narrow negation, a comparison of bound values), as [`Model::step`]
    /// decides it; `None` for any other literal.
    #[inline]
    pub(crate) fn passes<const V: usize>(&self, l: &CLit, env: &[Val; V]) -> Option<bool> {
        match l.kind {
            _ if l.is_wide() => None,
            LitKind::Base if l.mask == l.full_mask() => Some(
                self.facts[l.pred as usize]
                    .contains_key(&instantiate::<NARROW_ARITY, V>(&l.args, env)),
            ),
            LitKind::Neg => {
                let any = l.args[..l.arity as usize].iter().any(|a| matches!(a, Arg::Any));
                let exists = if any {
                    self.index.contains_key(&(l.pred, l.mask, key_of(l, env)))
                } else {
                    self.facts[l.pred as usize]
                        .contains_key(&instantiate::<NARROW_ARITY, V>(&l.args, env))
                };
                Some(!exists)
            }
            LitKind::Cmp(op) => {
                let (a, b) = (arg_val(&l.args[0], env), arg_val(&l.args[1], env));
                if op == CmpOp::Eq && (a.is_none() || b.is_none()) {
                    return None; // it binds
                }
                Some(!a.is_none() && !b.is_none() && compare(op, a, b))
            }
            _ => None,
        }
    }

    /// The extensions of `env` by literal `l` (not `Rec`, which crepe joins itself).
    pub(crate) fn step<'a, const V: usize>(
        &'a self,
        l: &'a CLit,
        env: &[Val; V],
    ) -> StepIter<'a, V> {
        if self.out_of_memory() {
            return StepIter::Empty;
        }
        match l.kind {
            LitKind::Base | LitKind::Neg if l.is_wide() => self.step_wide(l, env),
            LitKind::Base => {
                let full = l.full_mask();
                if l.mask == full {
                    match self.facts[l.pred as usize]
                        .get(&instantiate::<NARROW_ARITY, V>(&l.args, env))
                    {
                        Some(&s) => StepIter::One(Some((*env, s))),
                        None => StepIter::Empty,
                    }
                } else {
                    match self.index.get(&(l.pred, l.mask, key_of(l, env))) {
                        Some(v) => StepIter::Join { lit: l, env: *env, it: v.iter() },
                        None => StepIter::Empty,
                    }
                }
            }
            LitKind::Rec => StepIter::Empty,
            LitKind::Agg(_) => self.step_aggregate(l, env),
            LitKind::Neg => {
                let any = l.args[..l.arity as usize].iter().any(|a| matches!(a, Arg::Any));
                let exists = if any {
                    self.index.contains_key(&(l.pred, l.mask, key_of(l, env)))
                } else {
                    self.facts[l.pred as usize]
                        .contains_key(&instantiate::<NARROW_ARITY, V>(&l.args, env))
                };
                StepIter::One((!exists).then_some((*env, 1.0)))
            }
            LitKind::Lazy(b) => StepIter::Many(self.lazy(b, l, env).into_iter()),
            LitKind::NegLazy(b) => {
                let none = self.lazy(b, l, env).is_empty();
                StepIter::One(none.then_some((*env, 1.0)))
            }
            LitKind::Arith(op) => {
                let (a, b) = (arg_val(&l.args[1], env), arg_val(&l.args[2], env));
                match arith(op, a, b) {
                    Ok(Some(r)) => {
                        let mut e = *env;
                        match l.args[0] {
                            Arg::Var(v) if e[v as usize].is_none() => e[v as usize] = r,
                            d if arg_val(&d, env) == r => {}
                            _ => return StepIter::Empty,
                        }
                        StepIter::One(Some((e, 1.0)))
                    }
                    Ok(None) => StepIter::Empty,
                    Err(f) => {
                        // The first fault is kept and reported by whoever ran the rules.
                        if let Ok(mut first) = self.arith_fault.lock() {
                            first.get_or_insert((l.pred, f, a, b));
                        }
                        StepIter::Empty
                    }
                }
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
    fn candidates<const V: usize>(&self, a: &Arg, env: &[Val; V]) -> Vec<usize> {
        let v = arg_val(a, env);
        if v.is_none() {
            (0..self.objs.len()).collect()
        } else {
            self.object_of(v).into_iter().collect()
        }
    }

    /// A dense built-in's extensions of `env`.
    fn lazy<const V: usize>(&self, b: Builtin, l: &CLit, env: &[Val; V]) -> Vec<([Val; V], f64)> {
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
