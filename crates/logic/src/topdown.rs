//! Top-down search over a planned body with early stopping: the path for `--exists`,
//! `--limit N` and best-binding questions (crepe has no early stop), and for explanations.
//! Facts are tried best-score first and branches that cannot beat the current k-th best are
//! cut, so the first binding or the best ones come without enumerating a cross product.

use std::ops::ControlFlow;

use super::ir::{CLit, LitKind};
use super::model::Model;
use super::value::Val;

/// What a search calls with each complete binding (of `V` variables) and its score.
pub type Visit<'a, const V: usize> = dyn FnMut(&[Val; V], f64) -> ControlFlow<(), f64> + 'a;

/// Calls `visit` for every complete binding (env, score) of `lits` from `env`, depth first.
/// `visit` returns `Break` to stop, or `Continue(floor)`: branches whose score is not above
/// `floor` are cut from then on (give `-1.0` to see everything).
pub fn search<const V: usize>(
    model: &Model<'_>,
    lits: &[CLit],
    env: &[Val; V],
    score: f64,
    floor: &mut f64,
    visit: &mut Visit<'_, V>,
) -> ControlFlow<()> {
    if score <= *floor {
        return ControlFlow::Continue(());
    }
    let Some((l, rest)) = lits.split_first() else {
        match visit(env, score) {
            ControlFlow::Break(()) => return ControlFlow::Break(()),
            ControlFlow::Continue(f) => {
                *floor = f;
                return ControlFlow::Continue(());
            }
        }
    };
    for (e, s) in model.step(l, env) {
        let sc = score * s;
        if sc <= *floor {
            // Candidates come best first: the rest cannot do better.
            if matches!(l.kind, LitKind::Base) {
                break;
            }
            continue;
        }
        search(model, rest, &e, sc, floor, visit)?;
    }
    ControlFlow::Continue(())
}

/// Counts the complete bindings of `lits` (on bindings of `V` variables), stopping at `cap`.
pub fn count<const V: usize>(model: &Model<'_>, lits: &[CLit], cap: u64) -> u64 {
    let mut n = 0u64;
    let mut floor = -1.0;
    let _ = search(model, lits, &[Val::NONE; V], 1.0, &mut floor, &mut |_, _| {
        n += 1;
        if n >= cap {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(-1.0)
        }
    });
    n
}
