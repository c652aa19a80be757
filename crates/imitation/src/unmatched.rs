//! When no binding matches: the engine's explanation read in the words of the concepts — the
//! anchored properties the task asks of the object nobody fits, and what the nearest miss is
//! instead (its colour or shape in the missed concept's domain, and how typical it is of the
//! concept asked for).

use super::imitator::Imitator;
use super::reason::{Closest, Explained, NoBinding, Unmet};
use mimesis_core::scene::Scene;
use mimesis_logic::query::Explanation;

impl Imitator {
    /// Why no binding of `task` matches in `scene`, from the engine's explanation `e` (none:
    /// no binding of its variables satisfies it).
    pub fn no_binding(&self, task: &str, scene: &Scene, e: Option<Explanation>) -> NoBinding {
        let explained = e.map(|e| {
            let unmet = self.unmet(task, &e);
            let closest = self.closest(scene, &e);
            Explained { explanation: e, unmet, closest }
        });
        NoBinding { task: task.to_string(), explained }
    }

    /// The domain of `pred` when it is an anchored predicate.
    fn anchored_domain(&self, pred: &str) -> Option<&'static str> {
        self.program.anchored_domain(pred).map(|d| d.name())
    }

    /// What the failing literal asks: for an anchored property of one variable, every
    /// anchored property the task asks of that variable.
    fn unmet(&self, task: &str, e: &Explanation) -> Unmet {
        let (name, args) = split_atom(&e.literal);
        let (Some(_), [var]) = (self.anchored_domain(name), args.as_slice()) else {
            return Unmet::Literal { literal: e.literal.clone(), survivors: e.survivors };
        };
        let mut props: Vec<String> = Vec::new();
        if let Some(t) = self.program.task(task) {
            for text in t.precondition() {
                let (n, a) = split_atom(text);
                if a.len() == 1 && a[0] == *var && self.anchored_domain(n).is_some() {
                    let n = n.to_string();
                    if !props.contains(&n) {
                        props.push(n);
                    }
                }
            }
        }
        if props.is_empty() {
            props.push(name.to_string());
        }
        Unmet::Properties(props)
    }

    /// The nearest miss, described by the literal it misses (which may differ from the first
    /// failing one) in that literal's domain when the concepts can say what it is instead.
    fn closest(&self, scene: &Scene, e: &Explanation) -> Option<Closest> {
        let c = e.closest.first()?;
        let missed = c.missing.first().map(|m| split_atom(m).0).unwrap_or(split_atom(&e.literal).0);
        let described = self.anchored_domain(missed).and_then(|d| {
            let k = self.knowledge.as_ref()?;
            let o = scene.object(&c.object)?;
            let j = k.perceptual.classify(o);
            let is = match d {
                mimesis_concepts::COLOR => j.color.label().to_string(),
                mimesis_concepts::SHAPE => j.shape.label().to_string(),
                _ => return None,
            };
            let typicality = k.object_membership(d, missed, o).ok()?.typicality;
            Some(Closest::Described { object: c.object.clone(), is, typicality })
        });
        Some(described.unwrap_or_else(|| Closest::Missing {
            object: c.object.clone(),
            missing: c.missing.clone(),
            typicality: c.typicality,
        }))
    }
}

/// The explanation of a failed match as one sentence, e.g. `I can't do place_next_to here:
/// no object is red ∧ rectangle (closest: o4, orange, typicality 0.41)` (see
/// [`Imitator::no_binding`]).
pub fn cannot_sentence(
    im: &Imitator,
    task: &str,
    scene: &Scene,
    e: Option<&Explanation>,
) -> String {
    im.no_binding(task, scene, e.cloned()).to_string()
}

/// An atom's text split into its name and arguments: `red(o4)` → (`red`, [`o4`]).
fn split_atom(text: &str) -> (&str, Vec<&str>) {
    match text.find('(') {
        Some(i) if text.ends_with(')') => {
            (text[..i].trim(), text[i + 1..text.len() - 1].split(',').map(str::trim).collect())
        }
        _ => (text.trim(), Vec::new()),
    }
}
