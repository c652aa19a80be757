//! Writes the input facts of the points-to analysis (tests/logic/pointsto.rules) for a
//! generated program of MODULES modules (40 methods, about 1,000 facts each) into DIR, as
//! tab-separated `NAME.facts` files for `mimesis run`, plus `facts.lp` (the same tuples as ASP
//! facts, for clingo) and `expected/NAME.facts`: the `.output` relations as the compiled
//! `crepe!` version of the rules (benches/pointsto/compiled.rs) derives them, sorted, to
//! compare with what `mimesis run` writes.
//!
//! Run: `cargo run --release --example pointsto_facts -- 48 /tmp/pt` (about 50,000 facts),
//! then `mimesis run tests/logic/pointsto.rules --facts /tmp/pt --output /tmp/pt/out` and
//! `diff -r /tmp/pt/expected /tmp/pt/out`.

#[path = "../benches/pointsto/compiled.rs"]
mod compiled;
#[path = "../benches/pointsto/generate.rs"]
mod generate;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(modules), Some(dir)) = (args.get(1).and_then(|m| m.parse().ok()), args.get(2)) else {
        eprintln!("usage: pointsto_facts MODULES DIR");
        std::process::exit(2);
    };
    let facts = generate::generate(modules, 7);
    let dir = std::path::Path::new(dir);
    let t = std::time::Instant::now();
    let interned = compiled::intern(&facts);
    let out = compiled::run(&interned);
    let secs = t.elapsed().as_secs_f64();
    let mut written = generate::write_facts(&facts, dir)
        .and_then(|()| std::fs::write(dir.join("facts.lp"), generate::asp_facts(&facts)));
    let expected = dir.join("expected");
    for (rel, tuples) in &out {
        let mut lines: Vec<String> = tuples
            .iter()
            .map(|t| {
                let f: Vec<&str> = t.iter().map(|&i| interned.names[i as usize].as_str()).collect();
                f.join("\t") + "\n"
            })
            .collect();
        lines.sort();
        written = written
            .and_then(|()| std::fs::create_dir_all(&expected))
            .and_then(|()| std::fs::write(expected.join(format!("{rel}.facts")), lines.concat()));
    }
    if let Err(e) = written {
        eprintln!("cannot write {}: {e}", dir.display());
        std::process::exit(1);
    }
    let sizes: Vec<String> = out.iter().map(|(r, t)| format!("{r} {}", t.len())).collect();
    eprintln!(
        "{} facts -> {}; compiled crepe: {secs:.3} s, {}",
        generate::count(&facts),
        dir.display(),
        sizes.join(", ")
    );
}
