//! Stable `ps<N>` identities across key-frames (paper §2.2.1: each Perceptual Space point has
//! a unique id). An object keeps its id from key-frame to key-frame, the moved one included:
//! objects are matched first where both appearance and position agree (they did not move),
//! then by appearance alone (colour and shape: the object that moved), greedily by cost.
//! Pure Rust.

use mimesis_core::scene::SceneObject;

/// How different two objects look: colour (hue weighted by saturation, so greys are compared
/// by value only) and size, in units of the tolerances perception reaches with margin.
pub fn appearance_distance(p: &SceneObject, q: &SceneObject) -> f64 {
    let dh = {
        let d = (p.color.h - q.color.h).rem_euclid(360.0);
        d.min(360.0 - d)
    };
    let sat = p.color.s.min(q.color.s).clamp(0.0, 1.0);
    let colour = sat * dh / 20.0
        + (p.color.s - q.color.s).abs() / 0.15
        + (p.color.v - q.color.v).abs() / 0.15;
    let size =
        (p.shape.a / q.shape.a).ln().abs() / 0.12 + (p.shape.b / q.shape.b).ln().abs() / 0.12;
    colour + size
}

/// Distance between the centres, metres.
pub fn position_distance(p: &SceneObject, q: &SceneObject) -> f64 {
    (p.pose.x - q.pose.x).hypot(p.pose.y - q.pose.y)
}

/// Assigns ids to the objects of successive key-frames in place: the first key-frame's objects
/// get `ps1, ps2, …` (ordered by x, then y), later ones the id of the object they match among
/// all those seen so far (its latest appearance), or a fresh id.
pub fn assign_ids(frames: &mut [Vec<SceneObject>]) {
    let mut known: Vec<SceneObject> = Vec::new();
    let mut next = 1;
    for objs in frames.iter_mut() {
        if known.is_empty() {
            objs.sort_by(|p, q| p.pose.x.total_cmp(&q.pose.x).then(p.pose.y.total_cmp(&q.pose.y)));
        }
        let mut taken_new = vec![false; objs.len()];
        let mut taken_old = vec![false; known.len()];
        let mut ids: Vec<Option<String>> = vec![None; objs.len()];
        // Stage 1: still objects (same place, same look). Stage 2: moved objects (same look).
        for stage in 0..2 {
            let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
            for (i, o) in objs.iter().enumerate() {
                for (j, k) in known.iter().enumerate() {
                    let app = appearance_distance(o, k);
                    let pos = position_distance(o, k);
                    let cost = match stage {
                        0 if pos < 0.015 && app < 3.0 => app + pos / 0.005,
                        1 if app < 6.0 => app + pos / 0.2,
                        _ => continue,
                    };
                    pairs.push((cost, i, j));
                }
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (_, i, j) in pairs {
                if !taken_new[i] && !taken_old[j] {
                    taken_new[i] = true;
                    taken_old[j] = true;
                    ids[i] = Some(known[j].id.clone());
                }
            }
        }
        for (i, o) in objs.iter_mut().enumerate() {
            o.id = match ids[i].take() {
                Some(id) => id,
                None => {
                    let id = format!("ps{next}");
                    next += 1;
                    id
                }
            };
            match known.iter_mut().find(|k| k.id == o.id) {
                Some(k) => *k = o.clone(),
                None => known.push(o.clone()),
            }
        }
        objs.sort_by_key(|o| id_number(&o.id));
    }
}

/// The number of a perceived id (`ps7` → 7); anything else sorts last.
pub fn id_number(id: &str) -> u64 {
    id.trim_start_matches("ps").parse().unwrap_or(u64::MAX)
}

/// Colour difference in units of what perception's colours vary by (hue weighted by
/// saturation; 20°, 0.15, 0.15) — size left out: a partly hidden object's fit is smaller.
pub fn colour_distance(p: &SceneObject, q: &SceneObject) -> f64 {
    let d = (p.color.h - q.color.h).rem_euclid(360.0);
    let dh = d.min(360.0 - d) * p.color.s.min(q.color.s);
    dh / 20.0 + (p.color.s - q.color.s).abs() / 0.15 + (p.color.v - q.color.v).abs() / 0.15
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    fn obj(h: f64, a: f64, x: f64, y: f64) -> SceneObject {
        SceneObject {
            id: String::new(),
            shape: Shape { a, b: a * 0.7, m: 4.0 },
            pose: Pose { x, y, theta: 0.0 },
            color: Hsv { h, s: 0.85, v: 0.85 },
        }
    }

    #[test]
    fn the_moved_object_keeps_its_id() {
        let k0 =
            vec![obj(55.0, 0.04, 0.5, 0.3), obj(0.0, 0.04, 0.3, 0.3), obj(220.0, 0.03, 0.8, 0.5)];
        // The yellow one moved next to the red one; another yellow object of another size stays.
        let k1 =
            vec![obj(220.0, 0.03, 0.8, 0.5), obj(0.0, 0.04, 0.3, 0.3), obj(55.0, 0.04, 0.38, 0.3)];
        let mut f = vec![k0, k1];
        assign_ids(&mut f);
        let id_at = |k: usize, x: f64| {
            f[k].iter().find(|o| (o.pose.x - x).abs() < 1e-9).unwrap().id.clone()
        };
        assert_eq!(id_at(0, 0.3), "ps1");
        assert_eq!(id_at(0, 0.5), "ps2");
        assert_eq!(id_at(1, 0.38), "ps2");
        assert_eq!(id_at(1, 0.8), id_at(0, 0.8));
    }

    #[test]
    fn a_new_object_gets_a_fresh_id() {
        let mut f = vec![
            vec![obj(0.0, 0.04, 0.3, 0.3)],
            vec![obj(0.0, 0.04, 0.3, 0.3), obj(120.0, 0.03, 0.6, 0.4)],
        ];
        assign_ids(&mut f);
        assert_eq!(f[1][0].id, "ps1");
        assert_eq!(f[1][1].id, "ps2");
    }
}
