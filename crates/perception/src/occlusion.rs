//! Objects the teacher's arm hides in part or whole at a key-frame: which known object a
//! partly seen one is, and where it is (paper §2.2.1: an object keeps its identity while
//! hidden). Pure Rust, on the table frame (metres, radians).
//!
//! A piece is taken as a known object's whole appearance only where it lies within that
//! appearance's footprint: an object carried in the hand, seen in part a few centimetres from
//! where it lay, is not also reported whole at its old place. Such a piece is placed by
//! fitting the known object's shape to its visible outline ([`fit_pose`](super::fit::fit_pose)), the free fit of a
//! partial outline being unreliable for its centre.

use mimesis_core::geom::Superellipse;
use mimesis_core::scene::SceneObject;

use super::fit::fit_pose;
pub use super::footprint::{lies_within, FOOTPRINT_MARGIN, FOOTPRINT_SHARE};
use super::identity::{assign_ids, colour_distance, id_number, position_distance};
use super::observation::KeyframeObjects;
use super::seen_in_part::{join_part_views, PartView};

/// An object as one key-frame shows it, for identity and occlusion.
#[derive(Debug, Clone, PartialEq)]
pub struct Sighting {
    /// The fit to what is visible (id empty until identities are assigned).
    pub object: SceneObject,
    /// Whether part of its outline is hidden (by the arm or the image border).
    pub occluded: bool,
    /// Its edge points on the table (metres, table frame), the hidden ones included: those
    /// along the arm bound what of the object is visible.
    pub edge: Vec<[f64; 2]>,
    /// Per edge point, whether it is the object's own outline (not next to the arm or the
    /// border).
    pub visible: Vec<bool>,
}

impl Sighting {
    /// A sighting of an object seen whole: its outline is the fitted one.
    pub fn whole(object: SceneObject) -> Sighting {
        let edge = object.superellipse().outline(64);
        let visible = vec![true; edge.len()];
        Sighting { object, occluded: false, edge, visible }
    }
}

/// How far the fit of a carried object's shape to its visible outline may lie from where the
/// hand's motion since it took the object puts it before the hand's is taken, metres (the
/// hand's own error is ≈ 3 mm).
pub const CARRIED_FIT_OFF: f64 = 0.01;
/// The share of a carried object's outline below which what is visible of it is too short
/// to place its shape (a fit to more is kept: the hand's pose is less precise, 4 mm RMS on
/// hard demos).
pub const CARRIED_SEEN_SHORT: f64 = 0.2;

/// The colour distance ([`colour_distance`]) within which a piece whose visible outline the
/// shape of a known object missing here fits is that object (the hand's shadow on a carried
/// object changes its saturation and value by ≈ 0.1; distinct colours of the catalogue are
/// farther apart).
pub const SHADED_COLOUR: f64 = 2.0;

/// How far beyond the footprints of the known objects a blob enclosing them must reach to
/// hold one more object, metres: twice the footprint's margin. The smallest object of the
/// catalogue is centimetres across, while a lossy codec's chroma and the hand's shadow beside
/// a just-placed object grow its blob by up to 4.4 mm on one side (one more object, new id,
/// a phantom).
pub const HOLDS_MORE_BEYOND: f64 = 2.0 * FOOTPRINT_MARGIN;

/// The colour distance within which a piece is the carried object when that object's shape,
/// fitted to the piece's visible outline, lies within [`CARRIED_FIT_OFF`] of where the hand's
/// motion puts it: two cues of place agree, so the colour only has to tell the catalogue's
/// colours apart. Through a lossy codec a carried blue seen between the fingers, its chroma
/// mixed with the sleeve's, strays 2.5 from its whole appearance.
pub const CARRIED_COLOUR: f64 = 2.0 * SHADED_COLOUR;

/// Ids across key-frames, with occlusion. The whole objects (outline nowhere against the arm
/// or the image border) get their ids first ([`assign_ids`]). A partly hidden object is then
/// the known object within whose whole appearance (at the key-frame nearest in time where it
/// has one) it lies, its centre within 3 cm, taken from there (the visible part's fit is not
/// trusted for shape or pose); a piece lying outside every such footprint is an object that
/// moved: the known object of its colour, placed by fitting that object's shape to its
/// visible outline — or where the hand's motion puts it (`hand_at(k)`: the hand's x, y, θ at
/// the k-th key-frame), from the last key-frame where the arm covered it, when the fit strays
/// from that by more than [`CARRIED_FIT_OFF`] — or failing both the fit of its visible
/// outline, with a warning. The hand's motion is used only when what is visible is under
/// [`CARRIED_SEEN_SHORT`] of the outline. A known
/// object missing at a key-frame where the arm covers its place is carried over from the
/// nearest key-frame.
pub fn resolve_identities(
    keyframes: &[usize],
    per_kf: Vec<Vec<Sighting>>,
    covered: &dyn Fn(usize, &SceneObject) -> bool,
    hand_at: &dyn Fn(usize) -> Option<[f64; 3]>,
    warnings: &mut Vec<String>,
) -> Vec<KeyframeObjects> {
    let nk = per_kf.len();
    let mut whole: Vec<Vec<SceneObject>> = Vec::with_capacity(nk);
    let mut partial: Vec<Vec<Sighting>> = Vec::with_capacity(nk);
    for dets in per_kf {
        let (w, p): (Vec<Sighting>, Vec<Sighting>) = dets.into_iter().partition(|d| !d.occluded);
        whole.push(w.into_iter().map(|d| d.object).collect());
        partial.push(p);
    }
    assign_ids(&mut whole);
    // The nearest key-frame (other than k) where `id` is seen whole.
    let nearest_whole =
        |whole: &[Vec<SceneObject>], id: &str, k: usize| -> Option<(usize, SceneObject)> {
            (0..nk)
                .filter(|&j| j != k)
                .filter_map(|j| whole[j].iter().find(|o| o.id == id).map(|o| (j, o.clone())))
                .min_by_key(|(j, _)| j.abs_diff(k))
        };
    // The nearest key-frame (other than k) where `id` is seen whole with the piece inside it.
    let whole_around = |whole: &[Vec<SceneObject>],
                        id: &str,
                        k: usize,
                        piece: &Sighting|
     -> Option<(usize, SceneObject)> {
        (0..nk)
            .filter(|&j| j != k)
            .filter_map(|j| whole[j].iter().find(|o| o.id == id).map(|o| (j, o.clone())))
            .filter(|(_, o)| lies_within(&piece.edge, &o.superellipse()))
            .min_by_key(|(j, _)| j.abs_diff(k))
    };
    let ids: Vec<String> = {
        let mut v: Vec<String> = whole.iter().flatten().map(|o| o.id.clone()).collect();
        v.sort_by_key(|id| id_number(id));
        v.dedup();
        v
    };
    let mut next_id = ids.iter().map(|id| id_number(id)).max().unwrap_or(0) + 1;
    let mut out: Vec<Vec<SceneObject>> = whole.clone();
    // Views of objects seen whole nowhere, joined after the last key-frame.
    let mut part_views: Vec<PartView> = Vec::new();
    for k in 0..nk {
        let present: Vec<String> = whole[k].iter().map(|o| o.id.clone()).collect();
        // Partly hidden detections ↔ known objects not seen whole here, closest pairs first.
        let mut pairs: Vec<(f64, usize, usize, SceneObject)> = Vec::new();
        for (pi, piece) in partial[k].iter().enumerate() {
            for id in ids.iter().filter(|id| !present.contains(id)) {
                if let Some((j, o)) = whole_around(&whole, id, k, piece) {
                    let d = position_distance(&o, &piece.object);
                    if d < 0.03 {
                        pairs.push((d, pi, j, o));
                    }
                }
            }
        }
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut used = vec![false; partial[k].len()];
        for (_, pi, j, o) in pairs {
            if used[pi] || out[k].iter().any(|q| q.id == o.id) {
                continue;
            }
            used[pi] = true;
            warnings.push(format!(
                "key-frame {}: {} partly hidden, taken from key-frame {} where it is whole",
                keyframes[k], o.id, keyframes[j]
            ));
            out[k].push(o);
        }
        // What is left: pieces of objects the arm cuts in two, or objects only ever seen in part.
        for (pi, piece) in partial[k].iter().enumerate() {
            if used[pi] {
                continue;
            }
            let p = &piece.object;
            // Known objects of its colour lying inside it where they lay: one object held
            // against another of its colour makes one blob. Those are taken whole; what is
            // left of the blob is the other object (below).
            let inside: Vec<(usize, SceneObject)> = ids
                .iter()
                .filter(|id| !out[k].iter().any(|q| &q.id == *id))
                .filter_map(|id| nearest_whole(&whole, id, k))
                .filter(|(_, w)| colour_distance(w, p) < 1.0 && encloses(&piece.edge, w))
                .collect();
            let holds_more = !inside.is_empty()
                && !piece.edge.iter().all(|q| {
                    inside.iter().any(|(_, w)| {
                        w.superellipse().radial_distance(q[0], q[1]) <= HOLDS_MORE_BEYOND
                    })
                });
            for (j, w) in &inside {
                warnings.push(format!(
                    "key-frame {}: {} inside a blob it makes with another object, taken from key-frame {} where it is whole",
                    keyframes[k], w.id, keyframes[*j]
                ));
                out[k].push(w.clone());
            }
            if !inside.is_empty() && !holds_more {
                continue;
            }
            // A fragment of an object here has its colour: a piece of another colour beside
            // it (an object just placed next to it, the hand still on both) is not one.
            if !holds_more
                && out[k].iter().any(|q| {
                    position_distance(q, p) < q.superellipse().bounding_radius() + 0.01
                        && colour_distance(q, p) < 1.0
                })
            {
                warnings.push(format!(
                    "key-frame {}: a fragment at ({:.3}, {:.3}) m of an object the arm cuts, left out",
                    keyframes[k], p.pose.x, p.pose.y
                ));
                continue;
            }
            // A piece of a known object that is not here whole (the arm hides the rest, the
            // piece's fit is off by more than 3 cm), lying where that object lay: that object,
            // taken whole.
            let piece_of = ids
                .iter()
                .filter(|id| !out[k].iter().any(|q| &q.id == *id))
                .filter_map(|id| whole_around(&whole, id, k, piece))
                .filter(|(_, w)| {
                    position_distance(w, p) < w.superellipse().bounding_radius() + 0.01
                        && colour_distance(w, p) < 1.0
                        && covered(k, w)
                })
                .min_by(|x, y| position_distance(&x.1, p).total_cmp(&position_distance(&y.1, p)));
            if let Some((j, w)) = piece_of {
                warnings.push(format!(
                    "key-frame {}: {} partly hidden, taken from key-frame {} where it is whole",
                    keyframes[k], w.id, keyframes[j]
                ));
                out[k].push(w);
                continue;
            }
            let mut o = p.clone();
            // Where the other known objects lay, all but `id` (the carried one may be held
            // over one of them).
            let others_than = |id: &str| -> Vec<Superellipse> {
                ids.iter()
                    .filter(|o| o.as_str() != id)
                    .filter_map(|o| nearest_whole(&whole, o, k))
                    .map(|(_, q)| q.superellipse())
                    .collect()
            };
            // Where the hand's motion puts `w` (x, y, θ) if the hand has held it since the
            // last key-frame where the hand was on it at rest: it moved as the hand did.
            let carried_pose = |w: &SceneObject| -> Option<[f64; 3]> {
                (0..k).rev().find_map(|j| {
                    let q = out[j].iter().find(|q| q.id == w.id)?;
                    if !covered(j, q) {
                        return None;
                    }
                    let (hj, hk) = (hand_at(j)?, hand_at(k)?);
                    let (sn, cs) = (hk[2] - hj[2]).sin_cos();
                    let (dx, dy) = (q.pose.x - hj[0], q.pose.y - hj[1]);
                    Some([
                        hk[0] + cs * dx - sn * dy,
                        hk[1] + sn * dx + cs * dy,
                        q.pose.theta + hk[2] - hj[2],
                    ])
                })
            };
            // Only ever seen in part here: the known object of the same colour that is not
            // here (the moved one, under the hand) keeps its id; else a fresh one.
            // The known objects missing here, with their colour distance from the piece.
            let missing: Vec<(f64, SceneObject)> = ids
                .iter()
                .filter(|id| !out[k].iter().any(|q| &q.id == *id))
                .filter_map(|id| nearest_whole(&whole, id, k))
                .map(|(_, w)| (colour_distance(&w, p), w))
                .collect();
            // The nearest in colour of those within `limit` that `fits`.
            let nearest = |limit: f64, fits: &dyn Fn(&SceneObject) -> bool| {
                missing
                    .iter()
                    .filter(|(d, w)| *d < limit && fits(w))
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .cloned()
            };
            let same_colour = nearest(1.0, &|_| true)
                .or_else(|| {
                    // Shaded by the hand that holds it, a carried object's colour may stray
                    // further: a known object missing here, of a colour near the piece's,
                    // whose shape fits what is visible of the piece, is that object.
                    nearest(SHADED_COLOUR, &|w| {
                        place_known_shape(piece, w, &others_than(&w.id), None)
                            .is_some_and(|(_, seen)| seen >= CARRIED_SEEN_SHORT)
                    })
                })
                .or_else(|| {
                    // Held in the hand, its colour mixed with the fingers' and the sleeve's:
                    // a carried object missing here whose shape, fitted to the piece, lies
                    // where the hand's motion puts it.
                    nearest(CARRIED_COLOUR, &|w| {
                        let Some(c) = carried_pose(w) else { return false };
                        place_known_shape(piece, w, &others_than(&w.id), Some(c)).is_some_and(
                            |(s, seen)| {
                                seen >= CARRIED_SEEN_SHORT
                                    && (s.x - c[0]).hypot(s.y - c[1]) <= CARRIED_FIT_OFF
                            },
                        )
                    })
                });
            o.id = match same_colour {
                // Its shape is the whole appearance's (the visible part's fit is not trusted
                // for it), its pose that shape's fit to the visible outline (or, failing
                // that, the visible part's own fit).
                Some((_, w)) => {
                    o.shape = w.shape;
                    let others = others_than(&w.id);
                    // Held in the hand since the last key-frame where the hand was on it
                    // at rest: it moved as the hand did.
                    let carried = carried_pose(&w);
                    let fitted = place_known_shape(piece, &w, &others, carried);
                    // A short visible outline fits the shape in many places: there the
                    // hand's motion decides, where the fit strays from it.
                    let pose = match (fitted, carried) {
                        (Some((s, seen)), Some(c))
                            if seen < CARRIED_SEEN_SHORT
                                && (s.x - c[0]).hypot(s.y - c[1]) > CARRIED_FIT_OFF =>
                        {
                            Some(c)
                        }
                        (Some((s, _)), _) => Some([s.x, s.y, s.theta]),
                        (None, c) => c,
                    };
                    if let Some([x, y, theta]) = pose {
                        o.pose.x = x;
                        o.pose.y = y;
                        o.pose.theta = theta;
                    }
                    w.id
                }
                None => {
                    next_id += 1;
                    let points = piece
                        .edge
                        .iter()
                        .zip(&piece.visible)
                        .filter(|(p, v)| **v && p[0].is_finite() && p[1].is_finite())
                        .map(|(p, _)| *p)
                        .collect();
                    let id = format!("ps{}", next_id - 1);
                    let mut object = o.clone();
                    object.id = id.clone();
                    part_views.push(PartView { k, object, points, edge: piece.edge.clone() });
                    id
                }
            };
            warnings.push(format!(
                "key-frame {}: {} partly hidden and not seen whole elsewhere: fitted on its visible outline",
                keyframes[k], o.id
            ));
            out[k].push(o);
        }
        // Known objects wholly hidden by the arm (after the partial views: an object seen in
        // part here — the moved one, in the hand — is not also carried from its old place).
        for id in &ids {
            if out[k].iter().any(|o| &o.id == id) {
                continue;
            }
            let Some((j, o)) = nearest_whole(&whole, id, k) else { continue };
            // Seen whole at the same place before and after: it did not go anywhere.
            let before = (0..k).rev().find_map(|i| whole[i].iter().find(|q| &q.id == id));
            let after = (k + 1..nk).find_map(|i| whole[i].iter().find(|q| &q.id == id));
            let stayed =
                matches!((before, after), (Some(b), Some(a)) if position_distance(a, b) < 0.01);
            if covered(k, &o) || stayed {
                warnings.push(format!(
                    "key-frame {}: {} hidden by the arm, taken from key-frame {}",
                    keyframes[k], id, keyframes[j]
                ));
                out[k].push(o);
            }
        }
        out[k].sort_by_key(|o| id_number(&o.id));
    }
    join_part_views(&part_views, &mut out, keyframes, warnings);
    out.into_iter()
        .zip(keyframes)
        .map(|(objects, &frame)| KeyframeObjects { frame, objects })
        .collect()
}

/// Whether the region bounded by `edge` (a closed contour, table frame) holds the object
/// `w`: at least [`FOOTPRINT_SHARE`] of its outline, shrunk by [`FOOTPRINT_MARGIN`], inside.
fn encloses(edge: &[[f64; 2]], w: &SceneObject) -> bool {
    if edge.len() < 3 {
        return false;
    }
    let mut s = w.superellipse();
    s.a -= FOOTPRINT_MARGIN;
    s.b -= FOOTPRINT_MARGIN;
    if s.b <= 0.0 {
        return false;
    }
    let outline = s.outline(32);
    let inside = outline.iter().filter(|q| inside_polygon(edge, **q)).count();
    inside as f64 >= FOOTPRINT_SHARE * outline.len() as f64
}

/// Even-odd rule: whether `q` lies inside the closed polygon `poly`.
fn inside_polygon(poly: &[[f64; 2]], q: [f64; 2]) -> bool {
    let mut inside = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > q[1]) != (b[1] > q[1])
            && q[0] < (b[0] - a[0]) * (q[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The known object `w`'s shape placed on the visible outline of `piece`, started from the
/// piece's own fit and from the centre of its edge points. Edge points within the footprint
/// of one of `others` are left out: an object held over another of its colour makes one blob
/// with it, and that part of the outline is the other's. `carried`: one more start (x, y, θ).
/// With the pose, the share of the shape's perimeter the visible outline spans.
fn place_known_shape(
    piece: &Sighting,
    w: &SceneObject,
    others: &[Superellipse],
    carried: Option<[f64; 3]>,
) -> Option<(Superellipse, f64)> {
    let finite = |p: &&[f64; 2]| p[0].is_finite() && p[1].is_finite();
    let elsewhere =
        |p: &[f64; 2]| others.iter().any(|o| o.radial_distance(p[0], p[1]) <= FOOTPRINT_MARGIN);
    let used: Vec<bool> = piece
        .edge
        .iter()
        .zip(&piece.visible)
        .map(|(p, v)| *v && finite(&p) && !elsewhere(p))
        .collect();
    let seen: Vec<[f64; 2]> =
        piece.edge.iter().zip(&used).filter(|(_, u)| **u).map(|(p, _)| *p).collect();
    let all: Vec<&[f64; 2]> = piece.edge.iter().filter(finite).collect();
    let n = all.len().max(1) as f64;
    let cx = all.iter().map(|p| p[0]).sum::<f64>() / n;
    let cy = all.iter().map(|p| p[1]).sum::<f64>() / n;
    let fit = &piece.object.pose;
    let mut starts = vec![[fit.x, fit.y, fit.theta], [cx, cy, fit.theta]];
    starts.extend(carried);
    // How much of the outline is visible: the length of the runs of the edge points fitted
    // over the shape's perimeter.
    let run: f64 = piece
        .edge
        .windows(2)
        .zip(used.windows(2))
        .filter(|(_, u)| u[0] && u[1])
        .map(|(p, _)| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
        .sum();
    let outline = w.superellipse().outline(256);
    let perimeter: f64 = outline
        .iter()
        .zip(outline.iter().cycle().skip(1))
        .map(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]))
        .sum();
    fit_pose(&seen, &w.superellipse(), &starts).map(|(s, _)| (s, run / perimeter.max(1e-9)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::{Hsv, Pose, Shape};

    fn object(x: f64, y: f64, theta: f64) -> SceneObject {
        SceneObject {
            id: String::new(),
            shape: Shape { a: 0.02, b: 0.012, m: 4.0 },
            pose: Pose { x, y, theta },
            color: Hsv { h: 10.0, s: 0.8, v: 0.7 },
        }
    }

    /// The part of `o`'s outline left of the line x = `cut` (the arm covers the rest): its
    /// edge points, those along the cut hidden, and a free fit that is off by `off`.
    fn piece(o: &SceneObject, cut: f64, off: [f64; 2]) -> Sighting {
        let s = o.superellipse();
        let mut edge = Vec::new();
        let mut visible = Vec::new();
        for p in s.outline(200) {
            if p[0] < cut {
                edge.push(p);
                visible.push(true);
            }
        }
        let (ylo, yhi) =
            edge.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
        for i in 0..20 {
            edge.push([cut, ylo + (yhi - ylo) * i as f64 / 19.0]);
            visible.push(false);
        }
        let mut fit = o.clone();
        fit.pose.x += off[0];
        fit.pose.y += off[1];
        fit.shape.a *= 0.5;
        Sighting { object: fit, occluded: true, edge, visible }
    }

    #[test]
    fn a_piece_lies_within_its_own_footprint_only() {
        let o = object(0.30, 0.20, 0.3);
        let p = piece(&o, 0.305, [-0.025, 0.0]);
        assert!(lies_within(&p.edge, &o.superellipse()));
        let moved = object(0.30, 0.245, 0.3);
        assert!(!lies_within(&piece(&moved, 0.305, [-0.025, 0.0]).edge, &o.superellipse()));
    }

    /// Resolves three key-frames (at rest, carried, placed) with the arm over everything, and
    /// checks the middle one holds one object, the one at rest, placed where it is carried.
    fn carried_is_the_object_at_rest(
        per_kf: Vec<Vec<Sighting>>,
        carried: &SceneObject,
    ) -> SceneObject {
        let covered = |_: usize, _: &SceneObject| true;
        let mut warnings = Vec::new();
        let kfs = resolve_identities(&[0, 50, 100], per_kf, &covered, &|_| None, &mut warnings);
        let mid = &kfs[1].objects;
        assert_eq!(mid.len(), 1, "{mid:?} ({warnings:?})");
        assert_eq!(mid[0].id, kfs[0].objects[0].id);
        let d = (mid[0].pose.x - carried.pose.x).hypot(mid[0].pose.y - carried.pose.y);
        assert!(d < 0.002, "placed {d} m from where it is: {:?}", mid[0].pose);
        mid[0].clone()
    }

    /// An object carried in the hand, seen in part 4.5 cm from where it lay at a stop on its
    /// way, is that object where it is — not the object whole at its old place, although the
    /// free fit of its visible part falls 1.5 cm from there.
    #[test]
    fn a_carried_object_is_not_left_at_its_old_place() {
        let at_rest = object(0.30, 0.20, 0.3);
        let placed = object(0.40, 0.10, 0.3);
        let carried = object(0.30, 0.245, 0.3);
        let per_kf = vec![
            vec![Sighting::whole(at_rest.clone())],
            vec![piece(&carried, 0.305, [0.0, -0.03])],
            vec![Sighting::whole(placed)],
        ];
        // The arm covers the old place too (it reaches over it).
        let mid = carried_is_the_object_at_rest(per_kf, &carried);
        assert_eq!(mid.shape, at_rest.shape);
    }

    /// A carried object darkened by the hand's shadow (its colour 1.3 units off) is still
    /// the object carried where its shape fits what is visible, not a new one — and not also
    /// left at its old place.
    #[test]
    fn a_shaded_carried_object_is_known_by_its_outline() {
        let at_rest = object(0.30, 0.20, 0.3);
        let placed = object(0.40, 0.10, 0.3);
        let carried = object(0.36, 0.245, 0.5);
        let mut seen = piece(&carried, 0.37, [0.0, -0.03]);
        seen.object.color.v -= 0.2;
        assert!(colour_distance(&seen.object, &at_rest) > 1.0);
        let per_kf =
            vec![vec![Sighting::whole(at_rest.clone())], vec![seen], vec![Sighting::whole(placed)]];
        carried_is_the_object_at_rest(per_kf, &carried);
    }

    /// An object held against a still one of its colour makes one blob with it, cut by the
    /// arm: the still one is taken whole where it lies, the carried one placed on the rest.
    #[test]
    fn a_carried_object_held_against_a_still_one_is_told_from_it() {
        let still = object(0.30, 0.20, 0.0);
        let carried = object(0.335, 0.207, 0.2);
        let (ss, cs) = (still.superellipse(), carried.superellipse());
        let cut = 0.345;
        let mut pts: Vec<([f64; 2], bool)> = Vec::new();
        for p in ss.outline(200) {
            if !cs.contains(p[0], p[1]) {
                pts.push((p, true));
            }
        }
        for p in cs.outline(200) {
            if !ss.contains(p[0], p[1]) && p[0] < cut {
                pts.push((p, true));
            }
        }
        for i in 0..20 {
            pts.push(([cut, 0.19 + 0.035 * i as f64 / 19.0], false));
        }
        let (mx, my) = (0.32, 0.205);
        pts.sort_by(|a, b| {
            (a.0[1] - my).atan2(a.0[0] - mx).total_cmp(&(b.0[1] - my).atan2(b.0[0] - mx))
        });
        let mut fit = still.clone();
        fit.pose.x = 0.317;
        fit.shape.a = 0.035;
        let blob = Sighting {
            object: fit,
            occluded: true,
            edge: pts.iter().map(|p| p.0).collect(),
            visible: pts.iter().map(|p| p.1).collect(),
        };
        let per_kf = vec![
            vec![Sighting::whole(still.clone()), Sighting::whole(object(0.40, 0.30, 0.2))],
            vec![blob],
            vec![Sighting::whole(still.clone()), Sighting::whole(object(0.45, 0.10, 0.2))],
        ];
        let covered = |_: usize, _: &SceneObject| true;
        let mut warnings = Vec::new();
        let kfs = resolve_identities(&[0, 50, 100], per_kf, &covered, &|_| None, &mut warnings);
        let mid = &kfs[1].objects;
        assert_eq!(mid.len(), 2, "{mid:?} ({warnings:?})");
        let at =
            |o: &SceneObject, t: &SceneObject| (o.pose.x - t.pose.x).hypot(o.pose.y - t.pose.y);
        assert!(mid.iter().any(|o| at(o, &still) < 1e-9), "{mid:?}");
        assert!(mid.iter().any(|o| at(o, &carried) < 0.002), "{mid:?} ({warnings:?})");
    }

    /// A carried object of which only a sliver shows (held under another object) is where
    /// the hand's motion since it took the object puts it.
    #[test]
    fn a_carried_sliver_moves_with_the_hand() {
        let at_rest = object(0.30, 0.20, 0.3);
        let carried = object(0.33, 0.245, 0.5);
        let placed = object(0.40, 0.10, 0.3);
        let mut sliver = piece(&carried, carried.pose.x - 0.016, [0.0, -0.03]);
        sliver.object.pose.theta = 1.2;
        let per_kf = vec![
            vec![Sighting::whole(at_rest.clone())],
            vec![sliver],
            vec![Sighting::whole(placed)],
        ];
        let covered = |k: usize, _: &SceneObject| k == 0;
        // The hand took it 1 cm from its centre, then moved and turned by 0.2 rad.
        let hand = [[0.31, 0.20, 1.0], [0.0, 0.0, 1.2], [0.41, 0.10, 1.0]];
        let (sn, cs) = 0.2f64.sin_cos();
        let (dx, dy) = (at_rest.pose.x - 0.31, at_rest.pose.y - 0.20);
        let h1 = [carried.pose.x - (cs * dx - sn * dy), carried.pose.y - (sn * dx + cs * dy), 1.2];
        let hand_at = |k: usize| Some(if k == 1 { h1 } else { hand[k] });
        let mut warnings = Vec::new();
        let kfs = resolve_identities(&[0, 50, 100], per_kf, &covered, &hand_at, &mut warnings);
        let mid = &kfs[1].objects;
        assert_eq!(mid.len(), 1, "{mid:?} ({warnings:?})");
        let d = (mid[0].pose.x - carried.pose.x).hypot(mid[0].pose.y - carried.pose.y);
        assert!(d <= CARRIED_FIT_OFF + 1e-3, "placed {d} m from where it is: {:?}", mid[0].pose);
    }

    /// A carried object seen between the fingers, its colour 2.5 units off (mixed with the
    /// sleeve's through a lossy codec), is the carried object where its shape fitted to the
    /// piece agrees with the hand's motion — and a new object where the hand is elsewhere.
    #[test]
    fn a_carried_object_of_a_mixed_colour_is_known_where_the_hand_carries_it() {
        let at_rest = object(0.30, 0.20, 0.3);
        let placed = object(0.40, 0.10, 0.3);
        let carried = object(0.36, 0.245, 0.5);
        let mut seen = piece(&carried, 0.37, [0.0, -0.03]);
        seen.object.color = Hsv { h: 40.0, s: 0.68, v: 0.62 };
        let d = colour_distance(&seen.object, &at_rest);
        assert!(d > SHADED_COLOUR && d < CARRIED_COLOUR, "{d}");
        let covered = |k: usize, _: &SceneObject| k == 0;
        // The hand took it at its centre and carried it without turning it.
        let resolve = |h1: [f64; 3]| {
            let hand = [[0.30, 0.20, 0.3], h1, [0.40, 0.10, 0.3]];
            let per_kf = vec![
                vec![Sighting::whole(at_rest.clone())],
                vec![seen.clone()],
                vec![Sighting::whole(placed.clone())],
            ];
            let mut warnings = Vec::new();
            resolve_identities(&[0, 50, 100], per_kf, &covered, &|k| Some(hand[k]), &mut warnings)
        };
        let kfs = resolve([0.36, 0.245, 0.5]);
        let mid = &kfs[1].objects;
        assert_eq!(mid.len(), 1, "{mid:?}");
        assert_eq!(mid[0].id, kfs[0].objects[0].id);
        let d = (mid[0].pose.x - carried.pose.x).hypot(mid[0].pose.y - carried.pose.y);
        assert!(d < 0.002, "placed {d} m from where it is: {:?}", mid[0].pose);
        let kfs = resolve([0.36, 0.285, 0.5]);
        assert_ne!(kfs[1].objects[0].id, kfs[0].objects[0].id, "{:?}", kfs[1].objects);
    }

    /// A just-placed object whose blob (the hand still on it) reaches 4 mm beyond its
    /// footprint on one side is that object, not that object and one more.
    #[test]
    fn a_blob_a_few_millimetres_beyond_a_placed_object_holds_no_other() {
        let at_rest = object(0.30, 0.20, 0.3);
        let placed = object(0.40, 0.10, 0.3);
        let s = placed.superellipse();
        let mut edge = Vec::new();
        let mut visible = Vec::new();
        for p in s.outline(200) {
            let (dx, dy) = (p[0] - placed.pose.x, p[1] - placed.pose.y);
            let r = dx.hypot(dy);
            // Grown by up to 4 mm where it faces +x (the hand's side), cut by the arm there.
            let grow = 0.004 * (dx / r).max(0.0);
            edge.push([p[0] + grow * dx / r, p[1] + grow * dy / r]);
            visible.push(dx < 0.01);
        }
        let mut fit = placed.clone();
        fit.pose.x += 0.004;
        let blob = Sighting { object: fit, occluded: true, edge, visible };
        // Another object, of another colour, stays where it is.
        let mut still = object(0.20, 0.30, 0.0);
        still.color.h = 200.0;
        // Key-frames: at rest, carried (hidden), placed (the blob), the hand gone.
        let per_kf = vec![
            vec![Sighting::whole(at_rest.clone()), Sighting::whole(still.clone())],
            vec![Sighting::whole(still.clone())],
            vec![blob, Sighting::whole(still.clone())],
            vec![Sighting::whole(placed.clone()), Sighting::whole(still)],
        ];
        let covered = |k: usize, _: &SceneObject| k == 1 || k == 2;
        let mut warnings = Vec::new();
        let kfs =
            resolve_identities(&[0, 50, 100, 150], per_kf, &covered, &|_| None, &mut warnings);
        let placed_kf = &kfs[2].objects;
        assert_eq!(placed_kf.len(), 2, "{placed_kf:?} ({warnings:?})");
        assert!(placed_kf.iter().any(|o| o.pose == placed.pose), "{placed_kf:?}");
    }

    /// A piece where the object lay (the hand closing on it) is that object, taken whole.
    #[test]
    fn a_grasped_object_is_taken_whole_where_it_lies() {
        let at_rest = object(0.30, 0.20, 0.3);
        let placed = object(0.40, 0.10, 0.3);
        let per_kf = vec![
            vec![Sighting::whole(at_rest.clone())],
            vec![piece(&at_rest, 0.305, [-0.025, 0.0])],
            vec![Sighting::whole(placed)],
        ];
        let covered = |_: usize, _: &SceneObject| true;
        let mut warnings = Vec::new();
        let kfs = resolve_identities(&[0, 50, 100], per_kf, &covered, &|_| None, &mut warnings);
        assert_eq!(kfs[1].objects.len(), 1);
        assert_eq!(kfs[1].objects[0].pose, at_rest.pose);
    }
}
