//! A program applied to one scene: the scene's facts (built-ins, anchored concepts:
//! `scene`), the derived facts with their scores (filled stratum by stratum by `derive.rs`,
//! folded in by `fold`), the indexes, and the step function both engines use to extend a
//! partial binding by one literal (`step`).

#![allow(clippy::needless_range_loop)] // fixed-size arrays indexed in step with an arity

mod fold;
mod scene;
mod step;

use std::sync::Mutex;

use rustc_hash::{FxHashMap, FxHashSet};

use super::bind::{instantiate, project};
use super::ir::{AnchorDomain, Arg, CLit, CRule, LitKind};
use super::near::ObjGeom;
use super::program::Program;
use super::situation::Situation;
use super::value::{ArithFault, Env, SceneSymbols, Tuple, Val};
use super::value::{Rows, WideTuple, MAX_ARITY, NARROW_ARITY};

/// The facts of one relation held as `A`-value tuples, with their scores.
pub(crate) type FactMap<const A: usize> = FxHashMap<[Val; A], f64>;
/// The indexes of relations held as `A`-value tuples (narrow or wide): per (predicate,
/// lookup shape, key) the facts that match, best first.
pub(crate) type Index<const A: usize> = FxHashMap<(u32, u16, [Val; A]), Vec<([Val; A], f64)>>;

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
    pub(crate) syms: SceneSymbols<'p>,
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
    index: Index<NARROW_ARITY>,
    indexed: FxHashSet<(u32, u16)>,
    /// The interned rows: wide relations' tuples and wide rules' bindings (the keys `facts`
    /// and `origin` hold for them).
    pub(crate) rows: Rows,
    /// The facts of each wide relation (more than [`NARROW_ARITY`] arguments) as the wide
    /// path joins them, with their scores (the same facts as `facts`, keyed by row there).
    pub(crate) wide_facts: FxHashMap<u32, FactMap<MAX_ARITY>>,
    wide_index: Index<MAX_ARITY>,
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

pub(crate) use step::StepIter;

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
        let scene = &situation.scene;
        let ids_count = scene.objects.len() + scene.zones.len() + situation.motions.len();
        let mut syms = SceneSymbols::new(&prog.symbols, ids_count);
        let mut objs = Vec::with_capacity(situation.scene.objects.len());
        let mut obj_by_sym =
            FxHashMap::with_capacity_and_hasher(scene.objects.len(), Default::default());
        let mut ids = FxHashSet::with_capacity_and_hasher(ids_count, Default::default());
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

    /// The key `facts` holds for `pred(args)` (of `arity` arguments) under `env`: the
    /// arguments themselves, or for a wide relation its row, interned if new.
    #[inline(always)]
    pub(crate) fn key_interned<const V: usize>(
        &mut self,
        pred: u32,
        arity: usize,
        args: &[Arg; MAX_ARITY],
        env: &[Val; V],
    ) -> Tuple {
        if arity > NARROW_ARITY {
            self.fact_key(pred, &instantiate::<MAX_ARITY, V>(args, env))
        } else {
            instantiate::<NARROW_ARITY, V>(args, env)
        }
    }

    /// The key of `pred(args)` under `env`, as [`Model::key_interned`], if the fact's row is
    /// interned (always, for narrow relations).
    #[inline(always)]
    pub(crate) fn key_found<const V: usize>(
        &self,
        pred: u32,
        arity: usize,
        args: &[Arg; MAX_ARITY],
        env: &[Val; V],
    ) -> Option<Tuple> {
        if arity > NARROW_ARITY {
            self.find_key(pred, &instantiate::<MAX_ARITY, V>(args, env))
        } else {
            Some(instantiate::<NARROW_ARITY, V>(args, env))
        }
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
        if !needs || !self.indexed.insert((l.pred, l.mask)) {
            return;
        }
        if l.is_wide() {
            build_index(
                self.wide_facts.get(&l.pred).into_iter().flatten(),
                l,
                &mut self.wide_index,
            );
        } else {
            build_index(&self.facts[l.pred as usize], l, &mut self.index);
        }
    }
}

/// Adds to `index` the facts of `l`'s relation (held as `A`-value tuples) grouped by `l`'s
/// lookup shape.
fn build_index<'f, const A: usize>(
    facts: impl IntoIterator<Item = (&'f [Val; A], &'f f64)>,
    l: &CLit,
    index: &mut Index<A>,
) {
    let mut groups: FxHashMap<[Val; A], Vec<([Val; A], f64)>> = FxHashMap::default();
    for (t, s) in facts {
        groups.entry(project(t, l.mask)).or_default().push((*t, *s));
    }
    for (k, mut v) in groups {
        // Best first, so searches for the best binding find it early; ties in a fixed order
        // so results do not depend on hashing.
        v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        index.insert((l.pred, l.mask, k), v);
    }
}
