//! The engine at scale: the points-to analysis of tests/logic/pointsto.rules (21 rules,
//! recursive through the call graph, one negation) on generated programs
//! (benches/pointsto/generate.rs) of about 2,000, 8,000 and 50,000 input facts, against the
//! same rules written as a compiled `crepe!` program (benches/pointsto/compiled.rs, the
//! yardstick) and, when Debian's `clingo` is installed, clingo 5 on the same rules and facts.
//!
//! `engine` times what `mimesis run` spends evaluating (deriving every relation: the model's
//! build, facts already read); `engine_with_facts` adds reading the facts files. Before each
//! bench the peak heap of one run is printed (a counting allocator: bytes live at once above
//! what was live before), which is the memory figure of docs/internals.md.
//!
//! Run: `cargo bench --bench pointsto` (`-- engine` for the engine alone).

#[path = "pointsto/compiled.rs"]
mod compiled;
#[path = "pointsto/generate.rs"]
mod generate;

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use divan::{black_box, Bencher};
use mimesis::logic::program::Program;

/// Modules of the generated program (about 1,000 facts each).
const SIZES: [usize; 3] = [2, 8, 52];
const RULES: &str = "tests/logic/pointsto.rules";

/// The system allocator, counting the bytes live and their peak.
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = System.alloc(l);
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l);
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let q = System.realloc(p, l, new);
        if !q.is_null() {
            if new >= l.size() {
                let now = LIVE.fetch_add(new - l.size(), Ordering::Relaxed) + new - l.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(l.size() - new, Ordering::Relaxed);
            }
        }
        q
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// The peak heap (MB) `f` adds to what is live before it.
fn peak_mb<T>(f: impl FnOnce() -> T) -> f64 {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    black_box(f());
    (PEAK.load(Ordering::Relaxed) - base) as f64 / 1e6
}

fn main() {
    divan::main();
}

/// The facts directory of a size, written once per bench run (under the target directory).
fn facts_dir(modules: usize) -> PathBuf {
    let facts = generate::generate(modules, 7);
    generate::bench_dir("pointsto", modules, &facts)
}

fn program(facts: &Path) -> Program {
    generate::program(RULES, facts)
}

use generate::derive;

#[divan::bench(args = SIZES, sample_count = 5)]
fn engine(b: Bencher, modules: usize) {
    let p = program(&facts_dir(modules));
    let n = generate::count(&generate::generate(modules, 7));
    let mb = peak_mb(|| derive(&p));
    eprintln!("engine, {modules} modules ({n} facts): peak heap {mb:.1} MB");
    b.bench(|| derive(black_box(&p)));
}

#[divan::bench(args = SIZES, sample_count = 5)]
fn engine_with_facts(b: Bencher, modules: usize) {
    let dir = facts_dir(modules);
    b.bench(|| derive(&program(black_box(&dir))));
}

#[divan::bench(args = SIZES, sample_count = 5)]
fn compiled_crepe(b: Bencher, modules: usize) {
    let i = compiled::intern(&generate::generate(modules, 7));
    let mb = peak_mb(|| compiled::run(&i));
    eprintln!("compiled crepe, {modules} modules: peak heap {mb:.1} MB");
    b.bench(|| compiled::run(black_box(&i)));
}

/// clingo 5 on the same rules (the `.rules` file less its directives, which ASP reads as
/// is) and facts, as a process: skipped when `clingo` is not on PATH.
#[divan::bench(args = SIZES, sample_count = 3)]
fn clingo(b: Bencher, modules: usize) {
    let dir = facts_dir(modules);
    let Some(lp) = generate::clingo_program(RULES, &dir, "pointsto") else { return };
    b.bench(|| generate::run_clingo(&lp, &dir));
}
