//! Input facts of the university ontology (tests/logic/university.rules) in the shape of the
//! Lehigh University Benchmark's generator (UBA): deterministic for a (size, seed), with UBA's
//! proportions per department — 7–10 full, 10–14 associate and 8–11 assistant professors and
//! 5–7 lecturers; 8–14 undergraduates and 3–4 graduate students per faculty member; one or
//! two undergraduate and graduate courses per faculty member; 10–20 research groups; the
//! chair a full professor; publications by rank (15–20, 10–18, 5–10, 0–5); degrees from any
//! of 100 universities; advisors, teaching and research assistants — in universities of 15
//! departments. About 4,000 facts per department: 25 departments (two universities) give
//! about 101,000.
//!
//! Shared by the ontology bench (`benches/university.rs`) and `examples/university_facts.rs`,
//! which wrote the conformance case's facts (tests/logic/facts/university: 1 department).

#![allow(dead_code)] // each includer uses part of it

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[path = "../common/facts_io.rs"]
mod facts_io;
pub use facts_io::*;

const DEPARTMENTS_PER_UNIVERSITY: usize = 15;
/// Universities degrees may come from (UBA takes 1,000; the rules only join on them).
const DEGREE_UNIVERSITIES: usize = 100;

/// The facts of `departments` departments, in universities of 15 (`u0_d0` … `u0_d14`, `u1_d0`
/// …), from `seed`.
pub fn generate(departments: usize, seed: u64) -> Facts {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rels = [
        "university",
        "department",
        "research_group",
        "sub_organization_of",
        "full_professor",
        "associate_professor",
        "assistant_professor",
        "lecturer",
        "undergraduate_student",
        "graduate_student",
        "course",
        "graduate_course",
        "works_for",
        "head_of",
        "member_of",
        "teacher_of",
        "takes_course",
        "teaching_assistant_of",
        "advisor",
        "undergraduate_degree_from",
        "masters_degree_from",
        "doctoral_degree_from",
        "publication",
        "publication_author",
    ];
    let mut out: Facts = rels.iter().map(|r| (*r, Vec::new())).collect();
    let ix = |name: &str| rels.iter().position(|r| *r == name).expect("a relation");
    let add = |out: &mut Facts, rel: &str, fields: &[&str]| {
        out[ix(rel)].1.push(fields.iter().map(|f| f.to_string()).collect());
    };
    let uni = |rng: &mut ChaCha8Rng| format!("u{}", rng.gen_range(0..DEGREE_UNIVERSITIES));
    let universities = departments.div_ceil(DEPARTMENTS_PER_UNIVERSITY);
    for u in 0..universities {
        add(&mut out, "university", &[&format!("u{u}")]);
    }
    for d in 0..departments {
        let u = format!("u{}", d / DEPARTMENTS_PER_UNIVERSITY);
        let dept = format!("{u}_d{}", d % DEPARTMENTS_PER_UNIVERSITY);
        add(&mut out, "department", &[&dept]);
        add(&mut out, "sub_organization_of", &[&dept, &u]);
        for g in 0..rng.gen_range(10..=20) {
            let group = format!("{dept}_rg{g}");
            add(&mut out, "research_group", &[&group]);
            add(&mut out, "sub_organization_of", &[&group, &dept]);
        }
        // Faculty: (rank relation, name prefix, how many, publications).
        let ranks = [
            ("full_professor", "fp", rng.gen_range(7..=10), (15, 20)),
            ("associate_professor", "ap", rng.gen_range(10..=14), (10, 18)),
            ("assistant_professor", "sp", rng.gen_range(8..=11), (5, 10)),
            ("lecturer", "l", rng.gen_range(5..=7), (0, 5)),
        ];
        let mut faculty = Vec::new();
        let mut professors = Vec::new();
        let (mut courses, mut grad_courses) = (Vec::new(), Vec::new());
        for (rel, prefix, n, (pmin, pmax)) in ranks {
            for i in 0..n {
                let f = format!("{dept}_{prefix}{i}");
                add(&mut out, rel, &[&f]);
                add(&mut out, "works_for", &[&f, &dept]);
                for deg in ["undergraduate", "masters", "doctoral"] {
                    let from = uni(&mut rng);
                    add(&mut out, &format!("{deg}_degree_from"), &[&f, &from]);
                }
                for _ in 0..rng.gen_range(1..=2) {
                    let c = format!("{dept}_c{}", courses.len());
                    add(&mut out, "course", &[&c]);
                    add(&mut out, "teacher_of", &[&f, &c]);
                    courses.push(c);
                }
                if rel != "lecturer" {
                    for _ in 0..rng.gen_range(1..=2) {
                        let c = format!("{dept}_gc{}", grad_courses.len());
                        add(&mut out, "graduate_course", &[&c]);
                        add(&mut out, "teacher_of", &[&f, &c]);
                        grad_courses.push(c);
                    }
                    professors.push(f.clone());
                }
                for p in 0..rng.gen_range(pmin..=pmax) {
                    let pubn = format!("{f}_p{p}");
                    add(&mut out, "publication", &[&pubn]);
                    add(&mut out, "publication_author", &[&pubn, &f]);
                }
                faculty.push(f);
            }
        }
        // The chair: one of the full professors.
        add(&mut out, "head_of", &[&faculty[0], &dept]);
        let nfac = faculty.len();
        for s in 0..nfac * rng.gen_range(8..=14) {
            let st = format!("{dept}_us{s}");
            add(&mut out, "undergraduate_student", &[&st]);
            add(&mut out, "member_of", &[&st, &dept]);
            for _ in 0..rng.gen_range(2..=4) {
                let c = &courses[rng.gen_range(0..courses.len())];
                add(&mut out, "takes_course", &[&st, c]);
            }
            if rng.gen_ratio(1, 5) {
                let p = &professors[rng.gen_range(0..professors.len())];
                add(&mut out, "advisor", &[&st, p]);
            }
        }
        for s in 0..nfac * rng.gen_range(3..=4) {
            let st = format!("{dept}_gs{s}");
            add(&mut out, "graduate_student", &[&st]);
            add(&mut out, "member_of", &[&st, &dept]);
            let from = uni(&mut rng);
            add(&mut out, "undergraduate_degree_from", &[&st, &from]);
            for _ in 0..rng.gen_range(1..=3) {
                let c = &grad_courses[rng.gen_range(0..grad_courses.len())];
                add(&mut out, "takes_course", &[&st, c]);
            }
            let p = &professors[rng.gen_range(0..professors.len())];
            add(&mut out, "advisor", &[&st, p]);
            if rng.gen_ratio(1, 5) {
                let c = &courses[rng.gen_range(0..courses.len())];
                add(&mut out, "teaching_assistant_of", &[&st, c]);
            }
            if rng.gen_ratio(1, 4) {
                let g = format!("{dept}_rg{}", rng.gen_range(0..10));
                add(&mut out, "works_for", &[&st, &g]);
            }
            // Graduate students co-author some of their advisor's publications.
            if rng.gen_ratio(1, 2) {
                let n = out[ix("publication")].1.len();
                let pubn = out[ix("publication")].1[rng.gen_range(0..n)][0].clone();
                add(&mut out, "publication_author", &[&pubn, &st]);
            }
        }
    }
    for (_, tuples) in &mut out {
        tuples.sort();
        tuples.dedup();
    }
    out
}
