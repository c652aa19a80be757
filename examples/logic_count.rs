//! The scene-level benches' work repeated, for instruction counts
//! (`valgrind --tool=callgrind`): `cargo run --release --example logic_count -- 200 one 41`
//! does `meta_one_task`'s work (one task from scratch) 41 times at 200 objects, `ten` does
//! `meta_engine`'s (derivation and the ten tasks' ranked bindings). The counts of N and 1
//! iterations differ by N − 1 iterations' work, set-up cancelled.

use mimesis::logic::model::Model;
use mimesis::logic::query::Want;

#[path = "../benches/logic/workload.rs"]
mod workload;
use workload::{concepts, program, scene};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(200);
    let what = args.next().unwrap_or_else(|| "one".into());
    let reps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let prog = program();
    let (sit, c) = (scene(n), concepts());
    let mut k = 0;
    for _ in 0..reps {
        if what == "ten" {
            let m = Model::build(&prog, &sit, &c).unwrap();
            for t in prog.tasks() {
                k += m.solve(t.rule(), Want::All).len();
            }
        } else {
            let mut m = Model::build_for(&prog, &sit, &c, Some(&["place_next_to"])).unwrap();
            k += m.query("place_next_to(A, B)", Want::All).unwrap().bindings.len();
        }
    }
    println!("{k}");
}
