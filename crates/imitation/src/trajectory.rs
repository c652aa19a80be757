//! Joining joint trajectories: the pick-and-places of a plan, or the steps of a composite as
//! they ran, end to end.

use mimesis_motor::{GripperEvent, JointTrajectory, RosDuration};

/// Appends trajectory `b` (which starts where `a` ends) to `a`: its points after the first,
/// its gripper events and its segments, shifted to follow `a` in time and index.
pub(crate) fn concat(mut a: JointTrajectory, b: &JointTrajectory) -> JointTrajectory {
    let offset = a.points.len() - 1;
    let t0 = a.duration();
    let shift = |d: &RosDuration| RosDuration::from_secs(d.as_secs() + t0);
    for p in b.points.iter().skip(1) {
        let mut p = p.clone();
        p.time_from_start = shift(&p.time_from_start);
        a.points.push(p);
    }
    for e in &b.gripper_events {
        a.gripper_events
            .push(GripperEvent { time_from_start: shift(&e.time_from_start), command: e.command });
    }
    for s in &b.segments {
        let mut s = *s;
        s.start_index += offset;
        s.end_index += offset;
        a.segments.push(s);
    }
    a
}

/// `b` after `a`, or `b` alone when nothing came before it.
pub(crate) fn then(a: Option<JointTrajectory>, b: &JointTrajectory) -> JointTrajectory {
    match a {
        None => b.clone(),
        Some(a) => concat(a, b),
    }
}
