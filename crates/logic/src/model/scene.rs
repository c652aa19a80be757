//! The scene's facts in a model: the built-ins computed from the objects' poses, the zones
//! and the motions, and the anchored concepts (each object's or motion's point in each
//! region, with its typicality).

#![allow(clippy::needless_range_loop)] // fixed-size arrays indexed in step with an arity

use super::{FactOrigin, Model};
use crate::builtin::{on_holds, Builtin};
use crate::ir::{AnchorDomain, PredKind};
use crate::near::near_pairs;
use crate::situation::{Anchoring, Concepts};
use crate::value::Val;

impl Model<'_> {
    /// The materialised built-ins: object, motion, before, near, on, in_zone, zone.
    pub(crate) fn scene_facts(&mut self) {
        let pid = |b: Builtin| self.prog.pred_id(b.name()).unwrap_or(0);
        let (p_obj, p_mot, p_bef, p_near, p_on, p_zone) = (
            pid(Builtin::Object),
            pid(Builtin::Motion),
            pid(Builtin::Before),
            pid(Builtin::Near),
            pid(Builtin::On),
            pid(Builtin::InZone),
        );
        for &(p, t) in &self.prog.input_facts {
            if self.needed.as_ref().map_or(true, |n| n.contains(&p)) {
                self.add_fact(p, t, 1.0, FactOrigin::Builtin);
            }
        }
        for (p, w) in &self.prog.wide_input_facts {
            if self.needed.as_ref().map_or(true, |n| n.contains(p)) {
                let t = self.fact_key(*p, w);
                self.add_fact(*p, t, 1.0, FactOrigin::Builtin);
            }
        }
        let syms: Vec<Val> = self.objs.iter().map(|o| o.sym).collect();
        self.facts[p_obj as usize].reserve(syms.len());
        for &s in &syms {
            self.add_fact(p_obj, Self::tuple(&[s]), 1.0, FactOrigin::Builtin);
        }
        let motions: Vec<Val> = self
            .situation
            .motions
            .iter()
            .map(|m| Val::sym(self.syms.get(&m.id).unwrap_or(0)))
            .collect();
        for (i, &a) in motions.iter().enumerate() {
            self.add_fact(p_mot, Self::tuple(&[a]), 1.0, FactOrigin::Builtin);
            for &b in &motions[i + 1..] {
                self.add_fact(p_bef, Self::tuple(&[a, b]), 1.0, FactOrigin::Builtin);
            }
        }
        let spatial = match &self.needed {
            Some(n) => n.contains(&p_near) || n.contains(&p_on),
            None => self
                .prog
                .rules
                .iter()
                .map(|r| &r.lits)
                .chain(self.prog.tasks.iter().map(|t| &t.rule.lits))
                .chain(self.prog.triggers.iter().map(|t| &t.rule.lits))
                .chain(self.prog.aggs.iter().map(|a| &a.lits))
                .flatten()
                .any(|l| l.pred == p_near || l.pred == p_on),
        };
        let pairs = if spatial { near_pairs(&self.objs) } else { Vec::new() };
        for (i, j) in pairs {
            let (a, b) = (syms[i], syms[j]);
            self.add_fact(p_near, Self::tuple(&[a, b]), 1.0, FactOrigin::Builtin);
            self.add_fact(p_near, Self::tuple(&[b, a]), 1.0, FactOrigin::Builtin);
            if on_holds(&self.objs[i].se, &self.objs[j].se) {
                self.add_fact(p_on, Self::tuple(&[a, b]), 1.0, FactOrigin::Builtin);
            }
            if on_holds(&self.objs[j].se, &self.objs[i].se) {
                self.add_fact(p_on, Self::tuple(&[b, a]), 1.0, FactOrigin::Builtin);
            }
        }
        let p_zone_of = pid(Builtin::Zone);
        let zones = self.situation.scene.zones.clone();
        for z in &zones {
            let zs = Val::sym(self.syms.get(&z.id).unwrap_or(0));
            self.add_fact(p_zone_of, Self::tuple(&[zs]), 1.0, FactOrigin::Builtin);
            for (i, o) in self.objs.clone().iter().enumerate() {
                if z.contains(o.se.x, o.se.y) {
                    self.add_fact(p_zone, Self::tuple(&[syms[i], zs]), 1.0, FactOrigin::Builtin);
                }
            }
        }
    }

    /// The anchored predicates: each holds of the objects (shape, color) or motions (action)
    /// whose point lies in its concept's region, with that typicality as the fact's score.
    pub(crate) fn anchor(&mut self, concepts: &dyn Concepts) {
        for &p in &self.prog.anchored {
            if self.needed.as_ref().is_some_and(|n| !n.contains(&p)) {
                continue;
            }
            let pred = &self.prog.preds[p as usize];
            let PredKind::Anchored(dom) = pred.kind else { continue };
            if !concepts.has(dom.name(), &pred.name) {
                self.missing_concepts.push(p);
                continue;
            }
            let mut found = Vec::new();
            match dom {
                AnchorDomain::Action => {
                    for m in &self.situation.motions {
                        if let Some(t) = concepts.motion_membership(&pred.name, m) {
                            found.push((Val::sym(self.syms.get(&m.id).unwrap_or(0)), t));
                        }
                    }
                }
                _ => {
                    self.graded.reserve(self.objs.len());
                    for (i, o) in self.situation.scene.objects.iter().enumerate() {
                        match concepts.anchoring(dom.name(), &pred.name, o) {
                            Anchoring::Member(t) => found.push((self.objs[i].sym, t)),
                            Anchoring::Outside(Some(g)) => {
                                self.graded.insert((p, self.objs[i].sym), g);
                            }
                            Anchoring::Outside(None) => {}
                        }
                    }
                }
            }
            self.facts[p as usize].reserve(found.len());
            self.origin.reserve(found.len());
            for (s, t) in found {
                if t.is_finite() && t > 0.0 {
                    let t = t.min(1.0);
                    self.add_fact(
                        p,
                        Self::tuple(&[s]),
                        t,
                        FactOrigin::Anchored { domain: dom, typicality: t },
                    );
                }
            }
        }
    }
}
