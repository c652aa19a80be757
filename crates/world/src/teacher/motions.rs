//! The labelled simple motions a teacher performs alone, to train the Action Space.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::plan::{Builder, Phase, Plan, RestKind};
use super::{label_direction, Style, LABELS};
use crate::hand::HandPose;

/// One labelled simple motion performed alone (for training the Action Space).
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledMotion {
    /// The intended label.
    pub label: &'static str,
    /// The plan: a rest, the move, a rest.
    pub plan: Plan,
    /// First frame of the move.
    pub start: usize,
    /// Last frame of the move.
    pub end: usize,
}

/// The simple motions teacher `seed` performs for training: `reps` of each label, in a
/// shuffled order, each from a random start in the arm's reach, 12–32 cm long, within ±20° of
/// the label's direction, with the teacher's style.
pub fn training_motions(seed: u64, reps: usize) -> Vec<LabelledMotion> {
    use rand::seq::SliceRandom;
    let style = Style::of_seed(seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(4);
    let mut labels: Vec<&'static str> =
        LABELS.iter().flat_map(|l| std::iter::repeat(*l).take(reps)).collect();
    labels.shuffle(&mut rng);
    let mut out = Vec::new();
    for label in labels {
        let d = label_direction(label).expect("a known label");
        let (from, to) = loop {
            let len = rng.gen_range(0.12..0.32);
            let ang = d[1].atan2(d[0]) + rng.gen_range(-0.35..0.35);
            let x0 = rng.gen_range(0.15..1.05);
            let y0 = rng.gen_range(0.12..0.70);
            let (x1, y1) = (x0 + len * ang.cos(), y0 + len * ang.sin());
            if (0.15..=1.05).contains(&x1) && (0.12..=0.70).contains(&y1) {
                let a = HandPose { x: x0, y: y0, theta: style.natural_theta(x0, y0) };
                let b = HandPose { x: x1, y: y1, theta: style.natural_theta(x1, y1) };
                break (a, b);
            }
        };
        let mut b = Builder::new(&style, &mut rng, from);
        b.rest(0.3, RestKind::Start);
        let start = b.frame;
        b.move_to(to, Phase::Motion);
        let end = b.frame;
        b.rest(0.3, RestKind::End);
        let frames = b.frame + 1;
        let plan = Plan { pieces: b.finish(), frames, style };
        out.push(LabelledMotion { label, plan, start, end });
    }
    out
}
