//! Robots from URDF files: the serial [`Chain`] between a base link and a tip link, parsed by
//! `urdf-rs`, with revolute, continuous, prismatic and fixed joints, origins (xyz, rpy), axes
//! and limits. Visual, collision and inertial elements are ignored (a missing mesh file is not
//! an error: meshes are never opened).
//!
//! Defaults: the base is the tree's root link; the tip is the end of the longest chain of
//! movable joints from it (most movable joints, then most joints, then first in the file), so
//! fixed tool frames after the last joint (`tool0`, a TCP) are included — except that a chain
//! ending in a gripper stops where the gripper's fingers fork off (the first link at which two
//! or more branches with movable joints start, each shorter than the arm above it: a Panda's
//! `panda_hand`, not one finger).
//!
//! A moving joint without `<axis>` takes the specification's default, (1, 0, 0), as ROS's
//! parser does; because a forgotten axis looks the same and makes the arm wrong everywhere,
//! [`UrdfTree::warnings`] names each such joint of the chosen chain, and the CLI prints it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::chain::{Chain, ChainJoint, JointKind, Xform};

mod error;
mod scan;

pub use error::{UrdfError, UrdfWarning};
use scan::scan_joints;

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn fmt3(v: &[f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

/// A URDF joint reduced to what kinematics needs.
#[derive(Debug, Clone)]
struct Edge {
    name: String,
    parent: String,
    child: String,
    origin: Xform,
    moving: Option<(JointKind, Vector3<f64>, f64, f64, f64)>,
    /// Said of this joint when it is in a chain (a defaulted axis).
    warning: Option<UrdfWarning>,
}

/// The parsed tree of a URDF file: links and joints, validated, before a chain is chosen.
#[derive(Debug, Clone)]
pub struct UrdfTree {
    path: PathBuf,
    robot: String,
    links: Vec<String>,
    edges: Vec<Edge>,
    /// child link → index of the joint above it.
    parent_of: HashMap<String, usize>,
}

impl UrdfTree {
    /// What the file leaves to the specification's defaults among `chain`'s joints (a chain
    /// of this tree, from [`UrdfTree::chain`]), in chain order; joints outside it are not said.
    pub fn warnings(&self, chain: &Chain) -> Vec<UrdfWarning> {
        chain
            .joints
            .iter()
            .filter_map(|cj| self.edges.iter().find(|e| e.name == cj.name))
            .filter_map(|e| e.warning.clone())
            .collect()
    }

    /// Reads and validates a URDF file.
    pub fn load(path: &Path) -> Result<UrdfTree, UrdfError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| UrdfError::Read { path: path.to_path_buf(), message: e.to_string() })?;
        UrdfTree::parse(&text, path)
    }

    /// Parses and validates URDF text; `path` names the source in errors.
    pub fn parse(text: &str, path: &Path) -> Result<UrdfTree, UrdfError> {
        let p = || path.to_path_buf();
        let seen = scan_joints(text, path)?;
        for (name, s) in &seen {
            if !matches!(s.kind.as_str(), "revolute" | "continuous" | "prismatic" | "fixed") {
                return Err(UrdfError::JointType {
                    path: p(),
                    line: s.line,
                    joint: name.clone(),
                    kind: s.kind.clone(),
                });
            }
        }
        let robot = urdf_rs::read_from_string(text)
            .map_err(|e| UrdfError::Xml { path: p(), message: e.to_string() })?;
        let links: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
        let mut edges = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let line = seen.get(&j.name).map_or(0, |s| s.line);
            let value_err = |element: &'static str, value: String, reason: &'static str| {
                UrdfError::Value { path: p(), line, joint: j.name.clone(), element, value, reason }
            };
            let (xyz, rpy) = (*j.origin.xyz, *j.origin.rpy);
            if !finite3(&xyz) {
                return Err(value_err("<origin xyz>", fmt3(&xyz), "must be finite numbers"));
            }
            if !finite3(&rpy) {
                return Err(value_err("<origin rpy>", fmt3(&rpy), "must be finite numbers"));
            }
            for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains(link) {
                    return Err(UrdfError::UndefinedLink {
                        path: p(),
                        line,
                        joint: j.name.clone(),
                        role,
                        link: link.clone(),
                    });
                }
            }
            let origin = Xform::from_isometry(&Isometry3::from_parts(
                Translation3::new(xyz[0], xyz[1], xyz[2]),
                UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            ));
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => Some(JointKind::Revolute),
                urdf_rs::JointType::Continuous => Some(JointKind::Continuous),
                urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
                urdf_rs::JointType::Fixed => None,
                ref other => {
                    return Err(UrdfError::JointType {
                        path: p(),
                        line,
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    })
                }
            };
            let moving = match kind {
                None => None,
                Some(kind) => {
                    let a = *j.axis.xyz;
                    if !finite3(&a) {
                        return Err(value_err("<axis xyz>", fmt3(&a), "must be finite numbers"));
                    }
                    let v = Vector3::new(a[0], a[1], a[2]);
                    if v.norm() < 1e-9 {
                        return Err(UrdfError::Axis {
                            path: p(),
                            line,
                            joint: j.name.clone(),
                            problem: format!("<axis xyz=\"{}\"> has no direction", fmt3(&a)),
                        });
                    }
                    let l = &j.limit;
                    let (lower, upper) = if kind == JointKind::Continuous {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    } else {
                        for (what, v) in [("<limit lower>", l.lower), ("<limit upper>", l.upper)] {
                            if !v.is_finite() {
                                return Err(value_err(what, v.to_string(), "must be finite"));
                            }
                        }
                        if l.lower >= l.upper {
                            return Err(value_err(
                                "<limit lower>",
                                format!("{} (upper = {})", l.lower, l.upper),
                                "must be below the upper limit",
                            ));
                        }
                        (l.lower, l.upper)
                    };
                    if !(l.velocity.is_finite() && l.velocity > 0.0) {
                        return Err(value_err(
                            "<limit velocity>",
                            l.velocity.to_string(),
                            "must be > 0 (the trajectories are timed against it)",
                        ));
                    }
                    Some((kind, v.normalize(), lower, upper, l.velocity))
                }
            };
            let warning = seen.get(&j.name).filter(|s| moving.is_some() && !s.has_axis).map(|s| {
                UrdfWarning::DefaultAxis {
                    path: p(),
                    line: s.line,
                    joint: j.name.clone(),
                    kind: s.kind.clone(),
                }
            });
            edges.push(Edge {
                name: j.name.clone(),
                parent: j.parent.link.clone(),
                child: j.child.link.clone(),
                origin,
                moving,
                warning,
            });
        }
        let mut parent_of: HashMap<String, usize> = HashMap::new();
        for (i, e) in edges.iter().enumerate() {
            if let Some(&k) = parent_of.get(&e.child) {
                return Err(UrdfError::Loop {
                    path: p(),
                    detail: format!(
                        "link '{}' is the child of both '{}' and '{}'",
                        e.child, edges[k].name, e.name
                    ),
                });
            }
            parent_of.insert(e.child.clone(), i);
        }
        let tree = UrdfTree { path: p(), robot: robot.name.clone(), links, edges, parent_of };
        // A cycle: walking up from a link never reaches a root.
        for l in &tree.links {
            let mut at = l.as_str();
            let mut steps = 0;
            while let Some(&k) = tree.parent_of.get(at) {
                at = &tree.edges[k].parent;
                steps += 1;
                if steps > tree.edges.len() {
                    return Err(UrdfError::Loop {
                        path: p(),
                        detail: format!("the joints above link '{l}' close a loop"),
                    });
                }
            }
        }
        Ok(tree)
    }

    /// Every link, in file order.
    pub fn links(&self) -> &[String] {
        &self.links
    }

    /// The links without a parent joint.
    pub fn roots(&self) -> Vec<String> {
        self.links.iter().filter(|l| !self.parent_of.contains_key(*l)).cloned().collect()
    }

    /// The ancestors of `link` (nearest first), up to its root.
    fn ancestors(&self, link: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut at = link;
        while let Some(&k) = self.parent_of.get(at) {
            at = &self.edges[k].parent;
            out.push(at.to_string());
        }
        out
    }

    /// Where the arm on the path from `base` to `end` ends: the first link, after at least one
    /// movable joint, at which the tree forks into two or more branches holding movable joints
    /// that each hold fewer of them than the path above (a gripper's fingers: a serial arm
    /// does not fork, and its fingers are not arms); `end` when there is no such fork. A
    /// torso that forks into two arms keeps the longest arm, as its branches are longer than
    /// what is above them.
    fn before_gripper(&self, base: &str, end: &str) -> String {
        let Some(path) = self.path_to(base, end) else { return end.to_string() };
        let below = self.most_moving_below();
        let mut moving = 0;
        for &k in &path {
            let link = &self.edges[k].parent;
            if moving > 0 {
                let branches: Vec<usize> = self
                    .edges
                    .iter()
                    .filter(|e| &e.parent == link)
                    .map(|e| usize::from(e.moving.is_some()) + below[e.child.as_str()])
                    .filter(|&n| n > 0)
                    .collect();
                if branches.len() >= 2 && branches.iter().all(|&n| n < moving) {
                    return link.clone();
                }
            }
            moving += usize::from(self.edges[k].moving.is_some());
        }
        end.to_string()
    }

    /// For every link, the most movable joints on any path down from it: one pass from the
    /// leaves up (the tree is checked acyclic when parsed), so no recursion as deep as the file.
    fn most_moving_below(&self) -> HashMap<&str, usize> {
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        for (k, e) in self.edges.iter().enumerate() {
            children.entry(e.parent.as_str()).or_default().push(k);
        }
        // Every parent before its children: breadth first from the roots.
        let mut order: Vec<&str> = self
            .links
            .iter()
            .map(String::as_str)
            .filter(|l| !self.parent_of.contains_key(*l))
            .collect();
        let mut i = 0;
        while i < order.len() {
            for &k in children.get(order[i]).map_or(&[][..], Vec::as_slice) {
                order.push(self.edges[k].child.as_str());
            }
            i += 1;
        }
        let mut below: HashMap<&str, usize> = self.links.iter().map(|l| (l.as_str(), 0)).collect();
        for &link in order.iter().rev() {
            let most = children.get(link).map_or(0, |ks| {
                ks.iter()
                    .map(|&k| {
                        usize::from(self.edges[k].moving.is_some())
                            + below[self.edges[k].child.as_str()]
                    })
                    .max()
                    .unwrap_or(0)
            });
            below.insert(link, most);
        }
        below
    }

    /// The joints from `base` down to `link` (base first), if `link` hangs below `base`.
    fn path_to(&self, base: &str, link: &str) -> Option<Vec<usize>> {
        let mut out = Vec::new();
        let mut at = link;
        while at != base {
            let &k = self.parent_of.get(at)?;
            out.push(k);
            at = &self.edges[k].parent;
        }
        out.reverse();
        Some(out)
    }

    fn check_link(&self, flag: &'static str, name: &str) -> Result<(), UrdfError> {
        if self.links.iter().any(|l| l == name) {
            Ok(())
        } else {
            Err(UrdfError::NoSuchLink {
                path: self.path.clone(),
                flag,
                name: name.to_string(),
                links: self.links.clone(),
            })
        }
    }

    /// The chain from `base` (default: the root) to `tip` (default: the end of the longest
    /// chain of movable joints below the base, or the link where a gripper's fingers fork off
    /// it; see the module docs).
    pub fn chain(&self, base: Option<&str>, tip: Option<&str>) -> Result<Chain, UrdfError> {
        let base = match base {
            Some(b) => {
                self.check_link("--base", b)?;
                b.to_string()
            }
            None => {
                let roots = self.roots();
                if roots.len() != 1 {
                    let detail = if roots.is_empty() {
                        "no root link".to_string()
                    } else {
                        format!("{} root links ({})", roots.len(), roots.join(", "))
                    };
                    return Err(UrdfError::Root {
                        path: self.path.clone(),
                        detail,
                        links: self.links.clone(),
                    });
                }
                roots[0].clone()
            }
        };
        let tip = match tip {
            Some(t) => {
                self.check_link("--tip", t)?;
                t.to_string()
            }
            None => {
                let mut best: Option<((usize, usize), &String)> = None;
                for l in &self.links {
                    if let Some(path) = self.path_to(&base, l) {
                        let moving = path.iter().filter(|&&k| self.edges[k].moving.is_some());
                        let key = (moving.count(), path.len());
                        if best.as_ref().map_or(true, |(b, _)| key > *b) {
                            best = Some((key, l));
                        }
                    }
                }
                let end = best.map(|(_, l)| l.clone()).unwrap_or_else(|| base.clone());
                self.before_gripper(&base, &end)
            }
        };
        let path = self.path_to(&base, &tip).ok_or_else(|| UrdfError::NoPath {
            path: self.path.clone(),
            base: base.clone(),
            tip: tip.clone(),
            ancestors: self.ancestors(&tip),
        })?;
        let mut joints = Vec::new();
        let mut pending = Xform::identity();
        let mut links = vec![base.clone()];
        for &k in &path {
            let e = &self.edges[k];
            links.push(e.child.clone());
            pending = pending.then(&e.origin);
            if let Some((kind, axis, lower, upper, max_velocity)) = e.moving {
                joints.push(ChainJoint {
                    name: e.name.clone(),
                    kind,
                    origin: pending,
                    axis,
                    lower,
                    upper,
                    max_velocity,
                });
                pending = Xform::identity();
            }
        }
        if joints.is_empty() {
            return Err(UrdfError::NoJoint { path: self.path.clone(), base, tip });
        }
        Ok(Chain {
            robot: self.robot.clone(),
            base_link: base,
            tip_link: tip,
            joints,
            tip: pending,
            links,
        })
    }
}

/// Reads a URDF file and returns the chain from `base` to `tip` (defaults as in the module
/// documentation).
pub fn load_chain(path: &Path, base: Option<&str>, tip: Option<&str>) -> Result<Chain, UrdfError> {
    UrdfTree::load(path)?.chain(base, tip)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str = r#"<robot name="two">
  <link name="base"/><link name="l1"/><link name="l2"><visual><geometry><mesh filename="package://nowhere/x.stl"/></geometry></visual></link><link name="tcp"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 2"/><limit lower="0" upper="0.3" velocity="0.5" effort="1"/></joint>
  <joint name="tool" type="fixed"><parent link="l2"/><child link="tcp"/><origin xyz="0 0 0.1"/></joint>
</robot>"#;

    fn parse(t: &str) -> Result<Chain, UrdfError> {
        UrdfTree::parse(t, Path::new("t.urdf"))?.chain(None, None)
    }

    #[test]
    fn a_small_chain_with_defaults() {
        let c = parse(TWO).unwrap();
        assert_eq!((c.base_link.as_str(), c.tip_link.as_str()), ("base", "tcp"));
        assert_eq!(c.joint_names(), ["j1", "j2"]);
        assert_eq!(c.links, ["base", "l1", "l2", "tcp"]);
        assert!((c.joints[1].axis.norm() - 1.0).abs() < 1e-15);
        // q = (π/2, 0.1): slide along the rotated z (now along world y after j1), then 0.1 more.
        let t = c.fk(&[std::f64::consts::FRAC_PI_2, 0.1]);
        let p = t.translation.vector;
        assert!((p - Vector3::new(0.0, 0.4, 0.5)).norm() < 1e-12, "{p}");
    }

    #[test]
    fn a_joint_without_axis_turns_about_x_and_is_said() {
        let text = TWO.replace("<axis xyz=\"0 0 1\"/>", "");
        let tree = UrdfTree::parse(&text, Path::new("t.urdf")).unwrap();
        let c = tree.chain(None, None).unwrap();
        assert_eq!(c.joints[0].axis, Vector3::x());
        let w = tree.warnings(&c);
        assert!(
            matches!(&w[..], [UrdfWarning::DefaultAxis { line: 3, joint, .. }] if joint == "j1"),
            "{w:?}"
        );
        assert!(w[0].to_string().starts_with("t.urdf:3: revolute joint 'j1' has no <axis>"));
        // A joint outside the chosen chain is not the arm's concern.
        let c1 = tree.chain(None, Some("l1")).unwrap();
        assert_eq!(tree.warnings(&c1).len(), 1);
        let c2 = tree.chain(Some("l1"), None).unwrap();
        assert!(tree.warnings(&c2).is_empty());
        assert!(UrdfTree::parse(TWO, Path::new("t.urdf")).unwrap().warnings(&c).is_empty());
    }

    #[test]
    fn bad_files_name_the_element() {
        let e = parse(&TWO.replace("type=\"prismatic\"", "type=\"planar\"")).unwrap_err();
        assert!(matches!(e, UrdfError::JointType { line: 5, .. }), "{e}");
        let e = parse(&TWO.replace("type=\"prismatic\"", "type=\"wobbly\"")).unwrap_err();
        assert!(e.to_string().contains("wobbly"), "{e}");
        let e = parse(&TWO.replace("0 0 2", "0 0 0")).unwrap_err();
        assert!(e.to_string().contains("no direction"), "{e}");
        let e = parse(&TWO.replace("0 0 0.5", "0 NaN 0.5")).unwrap_err();
        assert!(e.to_string().contains("<origin xyz>"), "{e}");
        let e = parse(&TWO.replace("<child link=\"tcp\"/>", "<child link=\"l1\"/>")).unwrap_err();
        assert!(matches!(e, UrdfError::Loop { .. }), "{e}");
        let looped = TWO.replace("<parent link=\"base\"/>", "<parent link=\"tcp\"/>");
        assert!(matches!(parse(&looped).unwrap_err(), UrdfError::Loop { .. }));
        let e = parse(&TWO.replace("<parent link=\"l2\"/>", "<parent link=\"l9\"/>")).unwrap_err();
        assert!(matches!(e, UrdfError::UndefinedLink { .. }), "{e}");
        let e = parse("<robot name=\"x\"><link name=").unwrap_err();
        assert!(matches!(e, UrdfError::Xml { .. }), "{e}");
        let e = parse(&TWO.replace("velocity=\"1\"", "")).unwrap_err();
        assert!(e.to_string().contains("velocity"), "{e}");
        let e = parse(&TWO.replace("velocity=\"1\"", "velocity=\"0\"")).unwrap_err();
        assert!(e.to_string().contains("<limit velocity>"), "{e}");
        let tree = UrdfTree::parse(TWO, Path::new("t.urdf")).unwrap();
        let e = tree.chain(None, Some("hand")).unwrap_err().to_string();
        assert!(e.contains("no link 'hand' for --tip") && e.contains("base, l1, l2, tcp"), "{e}");
        let e = tree.chain(Some("tcp"), Some("l1")).unwrap_err();
        assert!(matches!(e, UrdfError::NoPath { .. }), "{e}");
        let e = tree.chain(Some("l2"), Some("tcp")).unwrap_err();
        assert!(matches!(e, UrdfError::NoJoint { .. }), "{e}");
        let c = tree.chain(Some("l1"), Some("l2")).unwrap();
        assert_eq!(c.dof(), 1);
    }

    /// A URDF text of `joints` (name, type, parent, child), every moving one about z.
    fn tree_text(joints: &[(&str, &str, &str, &str)]) -> String {
        let mut links: Vec<&str> = Vec::new();
        for (_, _, p, c) in joints {
            for l in [p, c] {
                if !links.contains(l) {
                    links.push(l);
                }
            }
        }
        let mut t = String::from("<robot name=\"t\">");
        for l in links {
            t += &format!("<link name=\"{l}\"/>");
        }
        for (n, kind, p, c) in joints {
            t += &format!(
                "<joint name=\"{n}\" type=\"{kind}\"><parent link=\"{p}\"/><child link=\"{c}\"/>\
                 <origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/>\
                 <limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>"
            );
        }
        t + "</robot>"
    }

    #[test]
    fn the_default_tip_stops_where_a_gripper_forks_off_but_not_at_a_torso() {
        let arm = |n: usize, from: &str| -> Vec<(String, String, String, String)> {
            (0..n)
                .map(|i| {
                    let p = if i == 0 { from.to_string() } else { format!("{from}_l{i}") };
                    (
                        format!("{from}_j{}", i + 1),
                        "revolute".into(),
                        p,
                        format!("{from}_l{}", i + 1),
                    )
                })
                .collect()
        };
        let text = |js: &[(String, String, String, String)]| {
            let v: Vec<(&str, &str, &str, &str)> = js
                .iter()
                .map(|(a, b, c, d)| (a.as_str(), b.as_str(), c.as_str(), d.as_str()))
                .collect();
            tree_text(&v)
        };
        let s = |a: &str, b: &str, c: &str, d: &str| {
            (a.to_string(), b.to_string(), c.to_string(), d.to_string())
        };
        // Seven joints, a hand, two sliding fingers and a fixed grasp frame (a Panda's shape).
        let mut panda = arm(7, "base");
        panda.push(s("hand_joint", "fixed", "base_l7", "hand"));
        panda.push(s("finger1", "prismatic", "hand", "left"));
        panda.push(s("finger2", "prismatic", "hand", "right"));
        panda.push(s("grasp", "fixed", "hand", "grasp_target"));
        let c = parse(&text(&panda)).unwrap();
        assert_eq!((c.tip_link.as_str(), c.dof()), ("hand", 7));
        // Six joints and a gripper whose fingers have two joints each (an xArm's shape).
        let mut xarm = arm(6, "base");
        xarm.push(s("fix", "fixed", "base_l6", "gripper"));
        for side in ["l", "r"] {
            xarm.push(s(&format!("{side}k"), "revolute", "gripper", &format!("{side}_knuckle")));
            xarm.push(s(
                &format!("{side}f"),
                "revolute",
                &format!("{side}_knuckle"),
                &format!("{side}_finger"),
            ));
        }
        let c = parse(&text(&xarm)).unwrap();
        assert_eq!((c.tip_link.as_str(), c.dof()), ("gripper", 6));
        // A one-joint torso forking into two three-joint arms keeps the first longest arm.
        let mut torso = vec![s("waist", "revolute", "base", "torso")];
        torso.extend(arm(3, "torso"));
        let mut right = arm(3, "torso");
        for j in &mut right {
            j.0 = j.0.replace("torso_j", "right_j");
            j.3 = j.3.replace("torso_l", "right_l");
            if j.2 != "torso" {
                j.2 = j.2.replace("torso_l", "right_l");
            }
        }
        torso.extend(right);
        let c = parse(&text(&torso)).unwrap();
        assert_eq!((c.tip_link.as_str(), c.dof()), ("torso_l3", 4));
        // A single chain is unchanged, and an explicit tip still reaches a finger.
        let tree = UrdfTree::parse(&text(&panda), Path::new("t.urdf")).unwrap();
        assert_eq!(tree.chain(None, Some("left")).unwrap().dof(), 8);
    }
}
