//! Objects never seen whole at any key-frame (the arm or the image border always hides some
//! of them): one shape for all the key-frames where such an object is seen in part. Pure
//! Rust, on the table frame (metres, radians).
//!
//! The free fit of one partial outline can put the centre centimetres off (a short arc is
//! explained as well by a larger shape farther away); the parts seen at other key-frames
//! constrain it. Partial views of one colour whose visible outlines one superellipse fits
//! together are one object lying still: every view takes that shape and pose and one id. A
//! view whose outline that fit rejects (a shadow or the arm's rim taken for its edge) but
//! which lies within the object's footprint there is that object too, as a piece of a known
//! object is (`occlusion`, [`lies_within`]).

use mimesis_core::geom::Superellipse;
use mimesis_core::scene::{Pose, SceneObject, Shape};

use super::fit::{fit_points_from, MIN_POINTS};
use super::footprint::lies_within;
use super::identity::{colour_distance, id_number};

/// The largest RMS radial distance, metres, of each view's visible outline from the shape
/// fitted to all of them for the views to be one object at one place (a single view's fit
/// leaves ≈ 0.2–0.4 mm; two places or two shapes leave millimetres).
pub const JOINT_FIT_RMS: f64 = 0.0008;

/// How far beyond its bounding radius a view's outline may lie from an object's centre and
/// still be tried as a part of it, metres (a cheap bound before fitting).
const NEAR: f64 = 0.03;

/// One key-frame's view of an object seen only in part and known nowhere whole.
#[derive(Debug, Clone, PartialEq)]
pub struct PartView {
    /// The key-frame's index (in the observation's key-frames).
    pub k: usize,
    /// The object as reported at that key-frame (its fresh id, the free fit of the view).
    pub object: SceneObject,
    /// Its visible outline points (table frame, metres): those not next to the arm or the
    /// border.
    pub points: Vec<[f64; 2]>,
    /// All its edge points (table frame, metres), those along the arm or the border
    /// included: they bound what of the object is visible.
    pub edge: Vec<[f64; 2]>,
}

/// Views that are one object, with the shape fitted to all their outlines.
struct Group {
    members: Vec<usize>,
    points: Vec<[f64; 2]>,
    fit: Superellipse,
}

/// Which views are one object lying still, and its shape: groups of views from distinct
/// key-frames, of one colour, whose outlines one superellipse fits within
/// [`JOINT_FIT_RMS`] each. Views are taken longest outline first (the best constrained
/// starts a group), each joining the group whose joint fit is tightest.
fn group_views(views: &[PartView]) -> Vec<Group> {
    let mut order: Vec<usize> = (0..views.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(views[i].points.len()));
    let rms_of = |s: &Superellipse, pts: &[[f64; 2]]| {
        (pts.iter().map(|p| s.radial_distance(p[0], p[1]).powi(2)).sum::<f64>()
            / pts.len().max(1) as f64)
            .sqrt()
    };
    let mut groups: Vec<Group> = Vec::new();
    for i in order {
        let v = &views[i];
        let mut best: Option<(f64, usize, Superellipse)> = None;
        // Too short an outline to weigh in a joint fit (it could join any group).
        let fits = v.points.len() >= MIN_POINTS;
        for (gi, g) in groups.iter().enumerate().filter(|_| fits) {
            let first = &views[g.members[0]];
            if g.members.iter().any(|&m| views[m].k == v.k)
                || colour_distance(&first.object, &v.object) >= 1.0
            {
                continue;
            }
            let reach = g.fit.bounding_radius() + NEAR;
            if !v.points.iter().all(|p| (p[0] - g.fit.x).hypot(p[1] - g.fit.y) <= reach) {
                continue;
            }
            let mut pts = g.points.clone();
            pts.extend_from_slice(&v.points);
            let Ok(f) = fit_points_from(&pts, &[g.fit, v.object.superellipse()]) else { continue };
            let worst = g
                .members
                .iter()
                .map(|&m| rms_of(&f.shape, &views[m].points))
                .fold(rms_of(&f.shape, &v.points), f64::max);
            if worst <= JOINT_FIT_RMS && best.as_ref().map_or(true, |b| worst < b.0) {
                best = Some((worst, gi, f.shape));
            }
        }
        match best {
            Some((_, gi, fit)) => {
                let g = &mut groups[gi];
                g.members.push(i);
                g.points.extend_from_slice(&v.points);
                g.fit = fit;
            }
            None => groups.push(Group {
                members: vec![i],
                points: v.points.clone(),
                fit: v.object.superellipse(),
            }),
        }
    }
    // Views left alone that lie within the footprint of an object several views agree on.
    let alone: Vec<usize> =
        groups.iter().filter(|g| g.members.len() == 1).map(|g| g.members[0]).collect();
    for i in alone {
        let v = &views[i];
        let Some(gi) = groups.iter().position(|g| {
            g.members.len() > 1
                && g.members.iter().all(|&m| views[m].k != v.k)
                && colour_distance(&views[g.members[0]].object, &v.object) < 1.0
                && lies_within(&v.edge, &g.fit)
        }) else {
            continue;
        };
        groups[gi].members.push(i);
        if let Some(own) = groups.iter().position(|g| g.members == [i]) {
            groups.remove(own);
        }
    }
    groups
}

/// Joins the views of objects seen only in part (`views`, as reported in `out`, the objects
/// per key-frame) that are one object lying still: each takes the shape and pose fitted to
/// all their visible outlines, and the smallest of their ids. A view that joins none keeps
/// its own fit. `keyframes`: the key-frames' frame numbers, for the warnings.
pub fn join_part_views(
    views: &[PartView],
    out: &mut [Vec<SceneObject>],
    keyframes: &[usize],
    warnings: &mut Vec<String>,
) {
    for g in group_views(views).into_iter().filter(|g| g.members.len() > 1) {
        let id = g
            .members
            .iter()
            .map(|&m| &views[m].object.id)
            .min_by_key(|id| id_number(id))
            .expect("a group has members")
            .clone();
        let s = g.fit;
        let mut frames: Vec<usize> = Vec::new();
        for &m in &g.members {
            let v = &views[m];
            let Some(o) = out[v.k].iter_mut().find(|o| o.id == v.object.id) else { continue };
            o.id = id.clone();
            o.shape = Shape { a: s.a, b: s.b, m: s.m };
            o.pose = Pose { x: s.x, y: s.y, theta: s.theta };
            frames.push(keyframes.get(v.k).copied().unwrap_or(v.k));
        }
        frames.sort_unstable();
        warnings.push(format!(
            "{id} seen only in part, at key-frames {frames:?}: one shape fitted to its visible outlines"
        ));
    }
    for objects in out.iter_mut() {
        objects.sort_by_key(|o| id_number(&o.id));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::Hsv;

    fn object(id: &str, x: f64, y: f64, h: f64) -> SceneObject {
        SceneObject {
            id: id.into(),
            shape: Shape { a: 0.022, b: 0.014, m: 3.0 },
            pose: Pose { x, y, theta: 0.4 },
            color: Hsv { h, s: 0.8, v: 0.7 },
        }
    }

    /// What is visible of `o` where the arm covers the half-plane beyond the line through
    /// `o`'s centre at angle `cut` (outward normal), and a free fit of it `off` away.
    fn view(k: usize, o: &SceneObject, id: &str, cut: f64, off: [f64; 2]) -> PartView {
        let (s, c) = cut.sin_cos();
        let points: Vec<[f64; 2]> = o
            .superellipse()
            .outline(200)
            .into_iter()
            .filter(|p| (p[0] - o.pose.x) * c + (p[1] - o.pose.y) * s < 0.004)
            .collect();
        let mut fit = o.clone();
        fit.id = id.into();
        fit.pose.x += off[0];
        fit.pose.y += off[1];
        fit.shape.a *= 1.6;
        let edge = points.clone();
        PartView { k, object: fit, points, edge }
    }

    /// An object the arm always hides a part of, a different part at each of three
    /// key-frames, one of them with a free fit 3.9 cm off: all three views are the object
    /// where it lies, one id, its own shape.
    #[test]
    fn views_of_an_object_never_seen_whole_are_one_object_where_it_lies() {
        let o = object("", 0.30, 0.20, 40.0);
        let views = vec![
            view(0, &o, "ps4", 0.0, [0.004, 0.0]),
            view(1, &o, "ps5", 2.2, [0.039, 0.0]),
            view(2, &o, "ps6", -2.0, [0.0, -0.006]),
        ];
        let mut out: Vec<Vec<SceneObject>> = views.iter().map(|v| vec![v.object.clone()]).collect();
        let mut warnings = Vec::new();
        join_part_views(&views, &mut out, &[10, 50, 90], &mut warnings);
        for (k, objects) in out.iter().enumerate() {
            let p = &objects[0];
            assert_eq!(p.id, "ps4", "key-frame {k}");
            let d = (p.pose.x - o.pose.x).hypot(p.pose.y - o.pose.y);
            assert!(d < 0.0005, "key-frame {k}: {d} m off ({warnings:?})");
            assert!((p.shape.a / o.shape.a - 1.0).abs() < 0.02, "{:?}", p.shape);
            assert!((p.shape.b / o.shape.b - 1.0).abs() < 0.02, "{:?}", p.shape);
        }
        assert_eq!(warnings.len(), 1, "{warnings:?}");
    }

    /// A view whose visible outline lies 2.5 mm inside the object's (a shadow's edge taken for
    /// its own) fits no joint shape, but lies within the footprint two other views agree on:
    /// it is that object, where they put it.
    #[test]
    fn a_view_within_the_footprint_others_agree_on_is_that_object() {
        let o = object("", 0.30, 0.20, 40.0);
        let mut inner = view(2, &o, "ps6", -2.0, [0.03, 0.0]);
        for p in inner.points.iter_mut().chain(inner.edge.iter_mut()) {
            let (dx, dy) = (p[0] - o.pose.x, p[1] - o.pose.y);
            let r = dx.hypot(dy);
            *p = [o.pose.x + dx * (r - 0.0025) / r, o.pose.y + dy * (r - 0.0025) / r];
        }
        let views = vec![
            view(0, &o, "ps4", 0.0, [0.004, 0.0]),
            view(1, &o, "ps5", 2.2, [0.01, 0.0]),
            inner,
        ];
        let mut out: Vec<Vec<SceneObject>> = views.iter().map(|v| vec![v.object.clone()]).collect();
        let mut warnings = Vec::new();
        join_part_views(&views, &mut out, &[10, 50, 90], &mut warnings);
        let p = &out[2][0];
        assert_eq!(p.id, "ps4", "{warnings:?}");
        let d = (p.pose.x - o.pose.x).hypot(p.pose.y - o.pose.y);
        assert!(d < 0.0005, "{d} m off ({warnings:?})");
    }

    /// A view with no visible outline (all of it along the arm) elsewhere joins nothing.
    #[test]
    fn a_view_with_nothing_visible_joins_nothing() {
        let (p, q) = (object("", 0.30, 0.20, 40.0), object("", 0.40, 0.20, 40.0));
        let mut blind = view(1, &q, "ps5", 0.0, [0.0, 0.0]);
        blind.edge = std::mem::take(&mut blind.points);
        let views =
            vec![view(0, &p, "ps4", 0.0, [0.0, 0.0]), blind, view(2, &p, "ps6", 3.0, [0.0, 0.0])];
        let mut out: Vec<Vec<SceneObject>> = views.iter().map(|v| vec![v.object.clone()]).collect();
        let mut warnings = Vec::new();
        join_part_views(&views, &mut out, &[10, 50, 90], &mut warnings);
        assert_eq!(out[1][0].id, "ps5", "{warnings:?}");
        assert!((out[1][0].pose.x - 0.40).abs() < 1e-9);
        assert_eq!(out[2][0].id, "ps4", "the two views of the other object are one");
    }

    /// Two objects of one colour at two places, each seen in part, and one of another colour
    /// at the first's place: no view joins another.
    #[test]
    fn views_of_distinct_objects_stay_apart() {
        let (p, q) = (object("", 0.30, 0.20, 40.0), object("", 0.345, 0.20, 40.0));
        let r = object("", 0.30, 0.20, 200.0);
        let views = vec![
            view(0, &p, "ps4", 0.0, [0.0, 0.0]),
            view(1, &q, "ps5", 0.0, [0.0, 0.0]),
            view(2, &r, "ps6", 3.0, [0.0, 0.0]),
        ];
        let mut out: Vec<Vec<SceneObject>> = views.iter().map(|v| vec![v.object.clone()]).collect();
        let before = out.clone();
        let mut warnings = Vec::new();
        join_part_views(&views, &mut out, &[10, 50, 90], &mut warnings);
        assert_eq!(out, before, "{warnings:?}");
        assert!(warnings.is_empty());
    }
}
