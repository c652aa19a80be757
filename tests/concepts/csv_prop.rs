//! Property tests of the trajectory and objects CSV parsers: random and mutated input never
//! panics; errors name a line of the file; valid files round-trip.

use std::path::Path;

use mimesis::catalog::COLORS;
use mimesis::concepts::synthetic::teacher_reaches;
use mimesis::concepts::{
    objects_to_csv, parse_objects_csv, parse_trajectory_csv, sample_objects, PerceptionNoise,
};
use proptest::prelude::*;

fn valid_trajectories() -> String {
    let mut s = teacher_reaches(1..=1, 1);
    s.motions.truncate(3);
    for m in &mut s.motions {
        m.t.truncate(5);
        for q in &mut m.q {
            q.truncate(5);
        }
    }
    s.to_csv()
}

fn valid_objects() -> String {
    objects_to_csv(&sample_objects(3, 6, COLORS, &PerceptionNoise::default(), "o"))
}

/// Applies byte-level mutations at positions given as fractions of the length.
fn mutate(base: &str, edits: &[(f64, u8, u8)]) -> String {
    let mut b = base.as_bytes().to_vec();
    for &(at, op, byte) in edits {
        if b.is_empty() {
            b.push(byte);
            continue;
        }
        let i = ((at * b.len() as f64) as usize).min(b.len() - 1);
        match op % 4 {
            0 => b[i] = byte,
            1 => {
                b.remove(i);
            }
            2 => b.insert(i, byte),
            _ => {
                let j = (i + 7).min(b.len());
                let chunk: Vec<u8> = b[i..j].to_vec();
                b.splice(i..i, chunk);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn lines(s: &str) -> usize {
    s.split('\n').count().max(1)
}

const ALPHABET: &[u8] = b"0123456789.,-eE\nNaNinf xyzt_labeldemotheta\r";

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_text_never_panics(s in "[0-9a-z,.\\-\\n NaE]{0,300}") {
        if let Err(e) = parse_trajectory_csv(&s, Path::new("f.csv")) {
            prop_assert!(e.line >= 1 && e.line <= lines(&s));
        }
        if let Err(e) = parse_objects_csv(&s, Path::new("f.csv")) {
            prop_assert!(e.line >= 1 && e.line <= lines(&s));
        }
    }

    #[test]
    fn mutated_trajectories_never_panic(edits in prop::collection::vec((0.0f64..1.0, 0u8..4, prop::sample::select(ALPHABET)), 1..6)) {
        let s = mutate(&valid_trajectories(), &edits);
        match parse_trajectory_csv(&s, Path::new("f.csv")) {
            Err(e) => prop_assert!(e.line >= 1 && e.line <= lines(&s), "{e}"),
            Ok(set) => {
                for m in &set.motions {
                    prop_assert!(m.t.len() >= 2);
                    prop_assert!(m.t.windows(2).all(|w| w[1] > w[0]));
                    prop_assert!(m.q.iter().all(|q| q.len() == m.t.len() && q.iter().all(|v| v.is_finite())));
                }
            }
        }
    }

    #[test]
    fn mutated_objects_never_panic(edits in prop::collection::vec((0.0f64..1.0, 0u8..4, prop::sample::select(ALPHABET)), 1..6)) {
        let s = mutate(&valid_objects(), &edits);
        match parse_objects_csv(&s, Path::new("f.csv")) {
            Err(e) => prop_assert!(e.line >= 1 && e.line <= lines(&s), "{e}"),
            Ok(objs) => {
                for o in &objs {
                    prop_assert!(o.object.shape.a > 0.0 && o.object.shape.b > 0.0 && o.object.shape.m > 0.0);
                    prop_assert!((0.0..360.0).contains(&o.object.color.h));
                }
            }
        }
    }
}

#[test]
fn valid_files_round_trip() {
    let s = valid_trajectories();
    let set = parse_trajectory_csv(&s, Path::new("f.csv")).unwrap();
    assert_eq!(set.motions.len(), 3);
    assert_eq!(parse_trajectory_csv(&set.to_csv(), Path::new("g.csv")).unwrap(), set);
    let objs = parse_objects_csv(&valid_objects(), Path::new("o.csv")).unwrap();
    assert_eq!(objs.len(), 6);
    assert_eq!(objs[0].color.as_deref(), Some("red"));
}
