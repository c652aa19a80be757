//! Where an object goes: beside a reference without an explicit offset, and the free spots of
//! a zone.

use mimesis_core::geom::angle_diff_mod;
use mimesis_core::scene::{Pose, Scene, SceneObject, Zone, TABLE_LENGTH, TABLE_WIDTH};

/// Gap (metres) between the outlines of an object placed next to a reference without an
/// explicit offset.
pub const NEXT_TO_GAP: f64 = 0.02;

/// Where `transfer_relative(Obj, Ref)` without an offset puts the object: beside the
/// reference, across its minor axis on the side the object comes from, turned parallel to it,
/// with [`NEXT_TO_GAP`] between the outlines.
pub fn default_offset(obj: &SceneObject, reference: &SceneObject) -> [f64; 3] {
    let (_, v) = reference.superellipse().to_local(obj.pose.x, obj.pose.y);
    let side = if v < 0.0 { -1.0 } else { 1.0 };
    [0.0, side * (reference.shape.b + obj.shape.b + NEXT_TO_GAP), 0.0]
}

/// Minimum gap (metres) a placed object must keep from every other object.
pub const PLACEMENT_CLEARANCE: f64 = 0.003;

/// Spacing (metres) of the grid of candidate spots inside a zone.
pub const ZONE_GRID: f64 = 0.01;
/// Spots [`zone_spots`] gives per orientation (the planner tries them in turn).
pub const ZONE_SPOTS_PER_TURN: usize = 6;
/// Margin (metres) kept between a placed object's outline and a zone's border.
pub const ZONE_MARGIN: f64 = 0.005;

pub(super) fn zone_list(scene: &Scene) -> String {
    if scene.zones.is_empty() {
        "none".into()
    } else {
        scene.zones.iter().map(|z| z.id.as_str()).collect::<Vec<_>>().join(", ")
    }
}

/// Whether `obj` put at `pose` lies wholly inside zone `z`, [`ZONE_MARGIN`] from its border.
pub fn fits_in_zone(obj: &SceneObject, pose: Pose, z: &Zone) -> bool {
    let mut o = obj.clone();
    o.pose = pose;
    let shrunk = Zone { w: z.w - 2.0 * ZONE_MARGIN, h: z.h - 2.0 * ZONE_MARGIN, ..z.clone() };
    shrunk.w > 0.0
        && shrunk.h > 0.0
        && o.superellipse().outline(72).iter().all(|p| shrunk.contains(p[0], p[1]))
}

/// The free spots of zone `z` for `obj`, best first: the object wholly inside the zone
/// ([`fits_in_zone`]), on the table and [`PLACEMENT_CLEARANCE`] clear of every other object;
/// orientations with the least turn first (the object's own, then the zone's axes, a quarter
/// turn apart, nearest the object's first), spots nearest the zone's centre first, on a
/// [`ZONE_GRID`] grid, at most [`ZONE_SPOTS_PER_TURN`] per orientation. Empty when nothing
/// fits.
pub fn zone_spots(scene: &Scene, obj: &SceneObject, z: &Zone) -> Vec<Pose> {
    use std::f64::consts::FRAC_PI_2;
    let mut thetas = vec![obj.pose.theta];
    let period = obj.superellipse().symmetry_period().unwrap_or(std::f64::consts::TAU);
    let mut axes: Vec<f64> = (0..4).map(|k| z.theta + k as f64 * FRAC_PI_2).collect();
    axes.sort_by(|a, b| {
        angle_diff_mod(*a, obj.pose.theta, period).total_cmp(&angle_diff_mod(
            *b,
            obj.pose.theta,
            period,
        ))
    });
    for t in axes {
        if thetas.iter().all(|u| angle_diff_mod(*u, t, period) > 1e-6) {
            thetas.push(mimesis_core::geom::wrap_angle(t));
        }
    }
    let (nu, nv) = ((z.w / 2.0 / ZONE_GRID).floor() as i64, (z.h / 2.0 / ZONE_GRID).floor() as i64);
    let mut offsets: Vec<(f64, f64)> = Vec::new();
    for i in -nu..=nu {
        for j in -nv..=nv {
            offsets.push((i as f64 * ZONE_GRID, j as f64 * ZONE_GRID));
        }
    }
    offsets.sort_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)));
    let (s, c) = z.theta.sin_cos();
    let others: Vec<_> =
        scene.objects.iter().filter(|o| o.id != obj.id).map(|o| o.superellipse()).collect();
    let mut out = Vec::new();
    for &theta in &thetas {
        let mut found = 0;
        for &(u, v) in &offsets {
            if found == ZONE_SPOTS_PER_TURN {
                break;
            }
            let pose = Pose { x: z.x + c * u - s * v, y: z.y + s * u + c * v, theta };
            if !fits_in_zone(obj, pose, z) {
                continue;
            }
            let mut placed = obj.clone();
            placed.pose = pose;
            let (lo, hi) = placed.superellipse().bounding_box();
            if lo[0] < 0.0 || lo[1] < 0.0 || hi[0] > TABLE_LENGTH || hi[1] > TABLE_WIDTH {
                continue;
            }
            let se = placed.superellipse();
            if others.iter().all(|o| se.gap(o) >= PLACEMENT_CLEARANCE) {
                out.push(pose);
                found += 1;
            }
        }
    }
    out
}
