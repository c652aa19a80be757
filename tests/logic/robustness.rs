//! Programs at the edge of what the engine is built for — deep derivations, long
//! chains, huge bodies — answered right (or refused with a clear error), never silently wrong.

use std::fmt::Write as _;
use std::time::Instant;

use mimesis::logic::model::Model;
use mimesis::logic::program::Program;
use mimesis::logic::query::Want;
use mimesis::logic::situation::{NoConcepts, Situation};
use mimesis::scene::{Hsv, Pose, Scene, SceneObject, Shape};

const OBJECTS: usize = 6;

fn prog(src: &str) -> Program {
    match Program::from_sources(&[("t.rules".into(), src.into())]) {
        Ok(p) => p,
        Err(d) => panic!("{d}"),
    }
}

/// Six objects far apart.
fn situation() -> Situation {
    let objects = (0..OBJECTS)
        .map(|i| SceneObject {
            id: format!("o{}", i + 1),
            shape: Shape { a: 0.03, b: 0.02, m: 4.0 },
            pose: Pose { x: 0.2 + 0.3 * (i % 3) as f64, y: 0.3 + 0.3 * (i / 3) as f64, theta: 0.0 },
            color: Hsv { h: 40.0 * i as f64, s: 0.8, v: 0.8 },
        })
        .collect();
    Situation { scene: Scene { objects, ..Scene::default() }, motions: Vec::new() }
}

/// Asks `query` every way (all, the best one, exists), on a model of every predicate and on
/// one of the task's (as `mimesis query` builds it), and checks each answers every object with
/// score 1 (every fact here is certain); prints the time taken.
fn assert_all_objects(src: &str, query: &str, what: &str) {
    let started = Instant::now();
    let p = prog(src);
    println!("{what}: loaded in {:?}", started.elapsed());
    let task = query.split('(').next().unwrap();
    for only_task in [false, true] {
        let started = Instant::now();
        let tasks = [task];
        let needed = only_task.then_some(&tasks[..]);
        let mut m = Model::build_for(&p, &situation(), &NoConcepts, needed).unwrap();
        let built = started.elapsed();
        for want in [Want::All, Want::Limit(1), Want::Exists] {
            let a = m.query(query, want).unwrap();
            assert!(a.can_do, "{what}, {want:?}: cannot ({:?})", a.explanation);
            let expected = if want == Want::All { OBJECTS } else { 1 };
            assert_eq!(a.bindings.len(), expected, "{what}, {want:?}");
            for b in &a.bindings {
                assert!((b.score - 1.0).abs() < 1e-9, "{what}, {want:?}: score {}", b.score);
            }
        }
        let scope = if only_task { "the task's predicates" } else { "every predicate" };
        println!(
            "  model of {scope} built in {built:?}, answered all three ways at {:?}",
            started.elapsed()
        );
    }
}

/// `e(n{k-1}, n{k})` for k = depth down to 1 (the worst order for a forward pass), a
/// recursive reachability from n0, and a task that needs n{depth} reached.
fn recursive_chain(depth: usize) -> String {
    let mut s = String::new();
    for k in (1..=depth).rev() {
        writeln!(s, "e(n{}, n{k}).", k - 1).unwrap();
    }
    s.push_str("r(Y) :- e(n0, Y).\nr(Z) :- r(Y), e(Y, Z).\n");
    writeln!(s, "task t{depth}(X) :- object(X), r(n{depth}) => reach(X).").unwrap();
    s
}

#[test]
fn recursive_chain_of_depth_100_is_answered_with_its_score() {
    assert_all_objects(&recursive_chain(100), "t100(X)", "recursive chain, depth 100");
}

#[test]
fn recursive_chain_of_depth_1000_is_answered_with_its_score() {
    assert_all_objects(&recursive_chain(1000), "t1000(X)", "recursive chain, depth 1000");
}

#[test]
fn recursive_chain_of_5000_facts_is_answered_with_its_score() {
    assert_all_objects(&recursive_chain(5000), "t5000(X)", "recursive chain, depth 5000");
}

#[test]
fn non_recursive_chain_of_81_predicates_is_answered_with_its_score() {
    // Positive rules share one stratum, so the chain is one crepe run whatever its order:
    // written forwards and backwards, from a ground fact and from a built-in.
    for (base, base_name) in [("p0(n0).\n", "ground"), ("p0(X) :- object(X).\n", "built-in")] {
        let arg = if base_name == "ground" { "n0" } else { "X" };
        let links: Vec<String> = (1..=80).map(|k| format!("p{k}(X) :- p{}(X).\n", k - 1)).collect();
        for (order, backwards) in [("forwards", false), ("backwards", true)] {
            let mut s = String::from(base);
            let mut l = links.clone();
            if backwards {
                l.reverse();
            }
            s.extend(l);
            writeln!(s, "task t(X) :- object(X), p80({arg}), p75({arg}) => reach(X).").unwrap();
            let what = format!("non-recursive chain p0..p80 from a {base_name} fact, {order}");
            assert_all_objects(&s, "t(X)", &what);
        }
    }
}

#[test]
fn transitive_closure_of_a_500_fact_chain() {
    let mut s = String::new();
    for k in (1..=500).rev() {
        writeln!(s, "e(n{}, n{k}).", k - 1).unwrap();
    }
    s.push_str("tc(X, Y) :- e(X, Y).\ntc(X, Z) :- e(X, Y), tc(Y, Z).\n");
    s.push_str(
        "task t(X) :- object(X), tc(n0, n500), tc(n250, n251), not tc(n1, n0) => reach(X).\n",
    );
    assert_all_objects(&s, "t(X)", "transitive closure, 500-fact chain");
}

/// A task whose body is `object(X)` `n` times.
fn long_body(n: usize) -> String {
    format!("task big(X) :- {} => reach(X).\n", vec!["object(X)"; n].join(", "))
}

#[test]
fn a_body_at_the_limit_is_answered() {
    assert_all_objects(&long_body(mimesis::logic::value::MAX_BODY), "big(X)", "200 literals");
}

#[test]
fn a_body_of_20000_or_100000_literals_is_refused_naming_the_limit() {
    // It overflowed the stack (exit 134) in the top-down search.
    for n in [20_000, 100_000] {
        let started = Instant::now();
        let Err(d) = Program::from_sources(&[("t.rules".into(), long_body(n))]) else {
            panic!("a body of {n} literals was accepted");
        };
        let text = d.to_string();
        assert!(text.contains(&format!("{n} literals")) && text.contains("at most 200"), "{text}");
        println!("{n} literals refused in {:?}", started.elapsed());
    }
}

/// A chain of `depth` composite actions, each using the next `width` times, the last one
/// reaching; and a task whose plan is the first.
fn composite_chain(depth: usize, width: usize) -> String {
    let mut s = String::new();
    for i in 0..depth {
        let uses = vec![format!("c{}(X)", i + 1); width].join(", ");
        writeln!(s, "action c{i}(X) => {uses}.").unwrap();
    }
    writeln!(s, "action c{depth}(X) => reach(X).").unwrap();
    writeln!(s, "task t(X) :- object(X) => c0(X).").unwrap();
    s
}

#[test]
fn composite_chains_nest_to_the_limit_and_past_it_are_refused_as_too_deep_not_as_cycles() {
    for depth in [17, 63] {
        let p = prog(&composite_chain(depth, 1));
        let mut m = Model::build(&p, &situation(), &NoConcepts).unwrap();
        let a = m.query("t(X)", Want::Limit(1)).unwrap();
        assert_eq!(a.bindings[0].plan, ["reach(o1)"], "depth {depth}");
    }
    let Err(d) = Program::from_sources(&[("t.rules".into(), composite_chain(64, 1))]) else {
        panic!("a 65-deep nesting must be refused");
    };
    let text = d.to_string();
    assert!(text.contains("nested more than 64 deep") && !text.contains("itself"), "{text}");
    // Doubling at each of 14 levels: 16,384 steps, past the plan's cap, refused at once.
    let started = Instant::now();
    let Err(d) = Program::from_sources(&[("t.rules".into(), composite_chain(14, 2))]) else {
        panic!("a plan of 16,384 steps must be refused");
    };
    assert!(d.to_string().contains("more than 10000 primitive steps"), "{d}");
    assert_eq!(d.items.len(), 1, "one error, not one per step: {d}");
    eprintln!("16,384-step plan refused in {:?}", started.elapsed());
    // 13 levels, 8,192 steps: under the cap, loaded.
    assert!(Program::from_sources(&[("t.rules".into(), composite_chain(13, 2))]).is_ok());
}

/// A task resting on a chain of 20,000 wide derived facts (5 arguments: the engine's wide
/// path): answering it grounds the binding through the whole chain, iteratively.
#[test]
fn a_task_on_a_deep_chain_of_wide_facts_is_grounded() {
    let mut src = String::from("r(n0, 1, 2, 3, 4).\n");
    for i in 0..20_000 {
        writeln!(src, "link(n{i}, n{}).", i + 1).unwrap();
    }
    src.push_str("r(B, P, Q, S, T) :- r(A, P, Q, S, T), link(A, B).\n");
    src.push_str("task t(X) :- object(X), r(n20000, 1, 2, 3, 4) => reach(X).\n");
    assert_all_objects(&src, "t(X)", "a task on 20,000 wide facts");
}
