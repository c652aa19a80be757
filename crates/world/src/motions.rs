//! Labelled simple motions for training the Action Space, as the trajectory CSV of
//! docs/formats.md (`label,demo,t,x,y,theta`).

use std::fmt::Write;
use std::ops::RangeInclusive;

use crate::teacher::training_motions;
use crate::FPS;

/// How many motions of each label every teacher performs for `mimesis world motions`.
pub const REPS_PER_LABEL: usize = 3;

/// The trajectory CSV of the training motions of the teachers `seeds` (each performs
/// [`REPS_PER_LABEL`] motions of each label): one row per frame of each move, from the rest
/// before it to the rest after it, `t` in seconds from the move's start, the actual hand pose
/// (tremor included) in metres and radians. Demo ids are `t<seed>_m<k>`.
pub fn motions_csv(seeds: RangeInclusive<u64>) -> String {
    let mut out = String::from("label,demo,t,x,y,theta\n");
    for seed in seeds {
        for (k, m) in training_motions(seed, REPS_PER_LABEL).iter().enumerate() {
            for f in m.start..=m.end {
                let p = m.plan.actual(f as f64);
                let t = (f - m.start) as f64 / FPS as f64;
                writeln!(
                    out,
                    "{},t{seed}_m{k},{t:.4},{:.5},{:.5},{:.5}",
                    m.label, p.x, p.y, p.theta
                )
                .expect("writing to a String cannot fail");
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_balanced_labels_and_contiguous_demos() {
        let csv = motions_csv(1..=3);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("label,demo,t,x,y,theta"));
        let mut demos: Vec<(String, String)> = Vec::new();
        let mut last_t = -1.0;
        for l in lines {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 6);
            let t: f64 = f[2].parse().unwrap();
            if demos.last().map(|d| d.1.as_str()) != Some(f[1]) {
                assert!(!demos.iter().any(|d| d.1 == f[1]), "demo rows must be contiguous");
                demos.push((f[0].to_string(), f[1].to_string()));
                assert_eq!(t, 0.0);
            } else {
                assert!(t > last_t);
            }
            last_t = t;
        }
        assert_eq!(demos.len(), 3 * 4 * REPS_PER_LABEL);
        for l in crate::teacher::LABELS {
            assert_eq!(demos.iter().filter(|d| d.0 == l).count(), 3 * REPS_PER_LABEL);
        }
    }
}
