//! The concepts of one domain: convex regions (the prototype's cell — Voronoi bisectors moved
//! by the concepts' spreads — ∩ the ellipsoid of its members), learned from labelled examples or by k-means, saved under `kb/`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::cluster::kmeans;
use super::{Concept, ConceptError, Domain, Member, RegionParams};
use mimesis_core::scene::SCHEMA_VERSION;

/// The name given to points that fall in no region.
pub const UNKNOWN: &str = "unknown";

/// The concepts of one domain, as stored in `kb/concepts/<domain>.json` (or inside
/// `kb/actions.json` for the action domain).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConceptSet {
    /// Schema version (1).
    pub version: u32,
    /// The domain, its dimensions and weights.
    pub domain: Domain,
    /// How the regions were fitted.
    pub params: RegionParams,
    /// The regions; several may share a name (a symbol whose motions need more than one
    /// convex region).
    pub concepts: Vec<Concept>,
    /// The metric of the cells' boundaries and of "nearest prototype", when it is not the
    /// domain's diagonal weights: a symmetric positive-definite matrix `M`, row by row (the
    /// inverse of the pooled within-concept covariance, in quality units⁻²), so bisectors
    /// follow how concepts actually spread (linear discriminant analysis). Absent in files
    /// written before it existed, which keep the domain metric.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metric: Option<Vec<Vec<f64>>>,
}

/// Where a point falls among a domain's concepts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Judgement {
    /// The concept whose region holds the point, `None` when it lies in none ("unknown").
    pub concept: Option<String>,
    /// The concept whose cell holds the point (or, in a gap between cells, of the nearest
    /// prototype).
    pub nearest: String,
    /// Index of that region in [`ConceptSet::concepts`].
    pub region: usize,
    /// Typicality of the point for the nearest concept, in `(0, 1]`.
    pub typicality: f64,
}

impl Judgement {
    /// The concept's name, or `"unknown"`.
    pub fn label(&self) -> &str {
        self.concept.as_deref().unwrap_or(UNKNOWN)
    }
}

/// Membership of a point in one named concept.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Membership {
    /// Whether the point lies in (one of) the concept's region(s).
    pub member: bool,
    /// Graded typicality, 1 at the prototype (the best over the concept's regions).
    pub typicality: f64,
}

impl ConceptSet {
    /// An empty set of concepts for `domain`.
    pub fn new(domain: Domain, params: RegionParams) -> ConceptSet {
        ConceptSet { version: SCHEMA_VERSION, domain, params, concepts: Vec::new(), metric: None }
    }

    /// Learns one region per label from labelled examples `(label, member)`; labels are taken
    /// in sorted order so the result does not depend on the examples' order.
    pub fn learn_labelled(
        domain: Domain,
        params: RegionParams,
        examples: Vec<(String, Member)>,
    ) -> Result<ConceptSet, ConceptError> {
        let mut by_label: BTreeMap<String, Vec<Member>> = BTreeMap::new();
        for (label, m) in examples {
            domain.check(&m.point)?;
            by_label.entry(label).or_default().push(m);
        }
        let mut set = ConceptSet::new(domain, params);
        for (label, members) in by_label {
            set.add(Concept::fit(&label, members, &params)?);
        }
        Ok(set)
    }

    /// Learns `k` regions without labels by k-means (on coordinates scaled by √weight, so
    /// k-means sees the domain's metric); they are named `cluster1` … `clusterK` until
    /// [`ConceptSet::name_clusters`] names them.
    pub fn learn_clusters(
        domain: Domain,
        params: RegionParams,
        members: Vec<Member>,
        k: usize,
        seed: u64,
    ) -> Result<ConceptSet, ConceptError> {
        for m in &members {
            domain.check(&m.point)?;
        }
        let w: Vec<f64> = domain.dimensions.iter().map(|d| d.weight.sqrt()).collect();
        let scaled: Vec<Vec<f64>> =
            members.iter().map(|m| m.point.iter().zip(&w).map(|(x, w)| x * w).collect()).collect();
        let refs: Vec<&[f64]> = scaled.iter().map(|p| p.as_slice()).collect();
        let (_, assign) = kmeans(&refs, domain.len(), k, seed)?;
        let mut groups: Vec<Vec<Member>> = vec![Vec::new(); k];
        for (m, c) in members.into_iter().zip(assign) {
            groups[c].push(m);
        }
        let mut set = ConceptSet::new(domain, params);
        for (i, g) in groups.into_iter().enumerate() {
            if g.len() >= 2 {
                set.add(Concept::fit(&format!("cluster{}", i + 1), g, &params)?);
            }
        }
        Ok(set)
    }

    /// Names clusters afterwards: each region takes the majority label of the labelled points
    /// `(label, point)` that fall nearest its prototype; regions no labelled point reaches keep
    /// their name. Returns the renaming `(old, new)`.
    pub fn name_clusters(&mut self, labelled: &[(String, Vec<f64>)]) -> Vec<(String, String)> {
        let mut votes: Vec<BTreeMap<&str, usize>> = vec![BTreeMap::new(); self.concepts.len()];
        for (label, p) in labelled {
            if let Some((i, _)) = self.nearest(p) {
                *votes[i].entry(label.as_str()).or_default() += 1;
            }
        }
        let mut renamed = Vec::new();
        for (c, v) in self.concepts.iter_mut().zip(votes) {
            // Highest count; ties go to the alphabetically first label (BTreeMap order).
            if let Some((best, _)) = v.iter().fold(None::<(&str, usize)>, |acc, (l, n)| match acc {
                Some((_, m)) if m >= *n => acc,
                _ => Some((l, *n)),
            }) {
                renamed.push((c.name.clone(), best.to_string()));
                c.name = best.to_string();
            }
        }
        renamed
    }

    /// Adds a region.
    pub fn add(&mut self, c: Concept) {
        self.concepts.push(c);
    }

    /// The distinct concept names, sorted.
    pub fn names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self.concepts.iter().map(|c| c.name.as_str()).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Whether a concept of this name exists.
    pub fn has(&self, name: &str) -> bool {
        self.concepts.iter().any(|c| c.name == name)
    }

    /// The region(s) of a concept (empty when it does not exist).
    pub fn regions(&self, name: &str) -> Vec<&Concept> {
        self.concepts.iter().filter(|c| c.name == name).collect()
    }

    /// The regions of a concept, or an error naming the known concepts.
    pub fn require(&self, name: &str) -> Result<Vec<&Concept>, ConceptError> {
        let r = self.regions(name);
        if r.is_empty() {
            return Err(ConceptError::UnknownConcept {
                domain: self.domain.name.clone(),
                name: name.to_string(),
                known: self.names().join(", "),
            });
        }
        Ok(r)
    }

    /// Index of the region whose prototype is nearest `x` under the domain metric and the
    /// squared distance; `None` for an empty set.
    #[inline]
    pub fn nearest(&self, x: &[f64]) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (i, c) in self.concepts.iter().enumerate() {
            let d = match &self.metric {
                Some(m) => {
                    let e: Vec<f64> = x.iter().zip(&c.prototype).map(|(a, b)| a - b).collect();
                    quadratic(m, &e)
                }
                None => self.domain.distance2(x, &c.prototype),
            };
            if best.map_or(true, |(_, b)| d < b) {
                best = Some((i, d));
            }
        }
        best
    }

    /// The boundary between regions `i` and `j` as the half-space `normal · x ≤ offset` on
    /// `i`'s side.
    ///
    /// It is the Voronoi bisector of the two prototypes under the domain metric (normal
    /// `W(pⱼ − pᵢ)`, or `M(pⱼ − pᵢ)` with the set's [`ConceptSet::metric`]), moved along the segment from `pᵢ` to `pⱼ` in proportion to the two
    /// concepts' spreads along that segment: at `t* = σᵢ/(σᵢ + σⱼ)` instead of ½ (σ: the
    /// members' standard deviation of the position along the segment). A concept whose
    /// members vary more towards a neighbour claims more of the space between them; with equal
    /// spreads it is the plain Voronoi bisector. The half-spaces of `i` against `j` and `j`
    /// against `i` share one hyperplane, so cells never overlap; each cell is an intersection
    /// of half-spaces, hence convex. Points in none of the cells (a gap where three cells
    /// meet) are unknown.
    pub fn boundary(&self, i: usize, j: usize) -> (Vec<f64>, f64) {
        let (p, q) = (&self.concepts[i].prototype, &self.concepts[j].prototype);
        let normal: Vec<f64> = match &self.metric {
            Some(m) => {
                let e: Vec<f64> = q.iter().zip(p).map(|(b, a)| b - a).collect();
                m.iter().map(|row| row.iter().zip(&e).map(|(r, v)| r * v).sum()).collect()
            }
            None => {
                let w = self.domain.dimensions.iter().map(|d| d.weight);
                w.zip(p.iter().zip(q)).map(|(w, (a, b))| w * (b - a)).collect()
            }
        };
        let dd: f64 = normal.iter().zip(p.iter().zip(q)).map(|(n, (a, b))| n * (b - a)).sum();
        let si = self.concepts[i].variance_along(&normal).sqrt();
        let sj = self.concepts[j].variance_along(&normal).sqrt();
        let mut t = if si + sj > 0.0 { si / (si + sj) } else { 0.5 };
        if self.metric.is_none() && dd > 0.0 {
            // Perceptual concepts learned from sources of unequal spread (the world's tight
            // palette, people's wide names): a wide neighbour's share never reaches into a
            // tight concept's own ellipsoid short of the midpoint; each keeps the segment up
            // to its ellipsoid's extent along the normal (r·σ) or to ½, whichever is nearer.
            // Symmetric in i and j. (The Action Space's LDA metric keeps the plain shift.)
            let ei = self.concepts[i].radius * si / dd;
            let ej = self.concepts[j].radius * sj / dd;
            t = t.clamp(ei.min(0.5), (1.0 - ej).max(0.5));
        }
        let offset = normal.iter().zip(p).map(|(n, a)| n * a).sum::<f64>() + t * dd;
        (normal, offset)
    }

    #[inline]
    fn on_side(&self, i: usize, j: usize, x: &[f64]) -> bool {
        let (n, o) = self.boundary(i, j);
        n.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() <= o
    }

    /// The region whose cell holds `x` (see [`ConceptSet::boundary`]), if any.
    pub fn cell(&self, x: &[f64]) -> Option<usize> {
        let n = self.concepts.len();
        if n == 0 {
            return None;
        }
        // Tournament: the winner of every pairwise boundary test is the only candidate.
        let mut cand = 0;
        for j in 1..n {
            if !self.on_side(cand, j, x) {
                cand = j;
            }
        }
        (0..n).all(|j| j == cand || self.on_side(cand, j, x)).then_some(cand)
    }

    /// Classifies a point: the concept whose region (cell ∩ ellipsoid) holds it, or
    /// none. Errors when the point has the wrong dimension or the set is empty.
    pub fn classify(&self, x: &[f64]) -> Result<Judgement, ConceptError> {
        self.domain.check(x)?;
        let cell = self.cell(x);
        let i = match cell {
            Some(i) => i,
            None => {
                self.nearest(x).map(|(i, _)| i).ok_or_else(|| ConceptError::UnknownConcept {
                    domain: self.domain.name.clone(),
                    name: "(any)".into(),
                    known: String::new(),
                })?
            }
        };
        let c = &self.concepts[i];
        Ok(Judgement {
            concept: (cell.is_some() && c.in_ellipsoid(x)).then(|| c.name.clone()),
            nearest: c.name.clone(),
            region: i,
            typicality: c.typicality(x),
        })
    }

    /// Membership and typicality of `x` in the concept `name`.
    pub fn membership(&self, name: &str, x: &[f64]) -> Result<Membership, ConceptError> {
        self.domain.check(x)?;
        let regions = self.require(name)?;
        let typicality = regions.iter().map(|c| c.typicality(x)).fold(0.0, f64::max);
        let member = match self.cell(x) {
            Some(i) => {
                let c = &self.concepts[i];
                c.name == name && c.in_ellipsoid(x)
            }
            None => false,
        };
        Ok(Membership { member, typicality })
    }

    /// Writes the set atomically as versioned JSON.
    pub fn save(&self, path: &Path) -> Result<(), ConceptError> {
        Ok(mimesis_core::kb::save_json(path, self)?)
    }

    /// Reads a set written by [`ConceptSet::save`], checking version and dimensions.
    pub fn load(path: &Path) -> Result<ConceptSet, ConceptError> {
        let set: ConceptSet = mimesis_core::kb::load_json(path)?;
        set.check_consistent(path)?;
        Ok(set)
    }

    /// Checks that every region has the domain's dimension (a hand-edited file may not).
    pub fn check_consistent(&self, path: &Path) -> Result<(), ConceptError> {
        let n = self.domain.len();
        if self.concepts.is_empty() || n == 0 {
            return Err(mimesis_core::kb::KbError::Corrupt {
                path: path.to_path_buf(),
                line: 0,
                column: 0,
                message: format!("domain `{}` has no concepts or no dimensions", self.domain.name),
            }
            .into());
        }
        if let Some(m) = &self.metric {
            if m.len() != n || m.iter().any(|r| r.len() != n || r.iter().any(|v| !v.is_finite())) {
                return Err(mimesis_core::kb::KbError::Corrupt {
                    path: path.to_path_buf(),
                    line: 0,
                    column: 0,
                    message: format!(
                        "the metric of domain `{}` is not a finite {n}×{n} matrix",
                        self.domain.name
                    ),
                }
                .into());
            }
        }
        for c in &self.concepts {
            let ok = c.prototype.len() == n
                && c.covariance.len() == n
                && c.precision.len() == n
                && c.covariance.iter().chain(&c.precision).all(|r| r.len() == n)
                && c.members.iter().all(|m| m.point.len() == n)
                && c.radius > 0.0;
            if !ok {
                return Err(mimesis_core::kb::KbError::Corrupt {
                    path: path.to_path_buf(),
                    line: 0,
                    column: 0,
                    message: format!(
                        "concept `{}` does not have the {n} dimensions of domain `{}` (or its radius is not positive)",
                        c.name, self.domain.name
                    ),
                }
                .into());
            }
        }
        Ok(())
    }
}

/// `eᵀ M e` for a matrix given row by row.
fn quadratic(m: &[Vec<f64>], e: &[f64]) -> f64 {
    m.iter().zip(e).map(|(row, ei)| ei * row.iter().zip(e).map(|(r, v)| r * v).sum::<f64>()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blob(label: &str, cx: f64, cy: f64, n: usize) -> Vec<(String, Member)> {
        (0..n)
            .map(|i| {
                let a = i as f64 * 2.399;
                let r = 0.1 * ((i % 7) as f64 / 7.0);
                (
                    label.to_string(),
                    Member {
                        id: format!("{label}{i}"),
                        point: vec![cx + r * a.cos(), cy + r * a.sin()],
                    },
                )
            })
            .collect()
    }

    #[test]
    fn labelled_and_clustered_concepts_agree_and_far_points_are_unknown() {
        let domain = Domain::new("shape", &["u", "v"], 1.0);
        let mut ex = blob("a", 0.0, 0.0, 40);
        ex.extend(blob("b", 1.0, 0.0, 40));
        ex.extend(blob("c", 0.0, 1.0, 40));
        let set = ConceptSet::learn_labelled(domain.clone(), RegionParams::default(), ex.clone())
            .unwrap();
        assert_eq!(set.names(), vec!["a", "b", "c"]);
        assert_eq!(set.classify(&[0.98, 0.01]).unwrap().label(), "b");
        let far = set.classify(&[5.0, 5.0]).unwrap();
        assert_eq!(far.label(), UNKNOWN);
        assert!(far.typicality < 0.5);
        let m = set.membership("a", &set.regions("a")[0].prototype.clone()).unwrap();
        assert!(m.member && (m.typicality - 1.0).abs() < 1e-12);
        assert!(!set.membership("b", &[0.0, 0.0]).unwrap().member);
        assert!(set.membership("zzz", &[0.0, 0.0]).is_err());

        let members: Vec<Member> = ex.iter().map(|(_, m)| m.clone()).collect();
        let mut clusters =
            ConceptSet::learn_clusters(domain, RegionParams::default(), members, 3, 1).unwrap();
        let labelled: Vec<(String, Vec<f64>)> =
            ex.iter().map(|(l, m)| (l.clone(), m.point.clone())).collect();
        clusters.name_clusters(&labelled);
        assert_eq!(clusters.names(), vec!["a", "b", "c"]);
        for (l, p) in &labelled {
            assert_eq!(clusters.classify(p).unwrap().label(), l);
        }
    }
}
