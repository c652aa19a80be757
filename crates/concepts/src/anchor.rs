//! What the logic's anchoring needs from the Conceptual Area, in one place: does a concept
//! exist, membership and typicality of an object or point, the concepts of a domain, and a
//! concept's grounding (prototype, region, bounds, member points).

use std::path::Path;

use serde::Serialize;

use super::perceptual::{color_coords, shape_coords};
use super::{
    ActionSpace, ConceptError, ConceptSet, Member, Membership, Motion, PerceptualSpace, ACTION,
    COLOR, SHAPE,
};
use mimesis_core::scene::{SceneObject, SCHEMA_VERSION};

/// All learned concepts of a kb/ directory.
#[derive(Debug, Clone, PartialEq)]
pub struct Knowledge {
    /// Colour and shape concepts (`KB/concepts/*.json`).
    pub perceptual: PerceptualSpace,
    /// The Action Space (`KB/actions.json`), when the kb has one.
    pub actions: Option<ActionSpace>,
}

/// One convex region of a concept, described for people and for checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionDescription {
    /// The prototype, in the domain's quality coordinates.
    pub prototype: Vec<f64>,
    /// Covariance of the ellipsoid (quality units²).
    pub covariance: Vec<Vec<f64>>,
    /// Mahalanobis radius: the ellipsoid is `(x − p)ᵀ Σ⁻¹ (x − p) ≤ r²`.
    pub radius: f64,
    /// Axis-aligned bounds of the ellipsoid per dimension, `[lo, hi]`.
    pub bounds: Vec<[f64; 2]>,
    /// The cell as half-spaces `normal · x ≤ offset`, one per other region of the domain,
    /// with the other region's concept name (see [`ConceptSet::boundary`]).
    pub cell: Vec<HalfSpace>,
    /// The points it was formed from.
    pub members: Vec<Member>,
}

/// A half-space `normal · x ≤ offset` bounding a cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HalfSpace {
    /// The neighbouring region's concept.
    pub against: String,
    /// Normal vector.
    pub normal: Vec<f64>,
    /// Offset.
    pub offset: f64,
}

/// A concept's grounding: what the symbol means in its domain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grounding {
    /// Schema version (1).
    pub version: u32,
    /// The symbol.
    pub symbol: String,
    /// Its domain.
    pub domain: String,
    /// Names of the domain's quality dimensions.
    pub dimensions: Vec<String>,
    /// Its regions (one for perceptual concepts; one or more for action primitives).
    pub regions: Vec<RegionDescription>,
}

impl Grounding {
    /// Ids of the member points of all regions.
    pub fn points(&self) -> Vec<&str> {
        self.regions.iter().flat_map(|r| r.members.iter().map(|m| m.id.as_str())).collect()
    }
}

impl Knowledge {
    /// Reads `KB/concepts/color.json`, `KB/concepts/shape.json` and, if present,
    /// `KB/actions.json`.
    pub fn load(kb: &Path) -> Result<Knowledge, ConceptError> {
        let perceptual = PerceptualSpace::load(kb)?;
        let actions =
            if ActionSpace::file(kb).exists() { Some(ActionSpace::load(kb)?) } else { None };
        Ok(Knowledge { perceptual, actions })
    }

    /// The concepts of a domain (`shape`, `color`, `action`).
    pub fn set(&self, domain: &str) -> Result<&ConceptSet, ConceptError> {
        match domain {
            COLOR => Ok(&self.perceptual.color),
            SHAPE => Ok(&self.perceptual.shape),
            ACTION => self.actions.as_ref().map(|a| &a.concepts).ok_or_else(|| {
                ConceptError::UnknownDomain(format!("{ACTION} (this kb has no actions.json)"))
            }),
            _ => Err(ConceptError::UnknownDomain(domain.to_string())),
        }
    }

    /// Whether `name` is a concept of `domain`.
    pub fn has(&self, domain: &str, name: &str) -> bool {
        self.set(domain).map(|s| s.has(name)).unwrap_or(false)
    }

    /// The domain a concept name belongs to, searching `color`, `shape`, `action` in that
    /// order.
    pub fn domain_of(&self, name: &str) -> Option<&'static str> {
        [COLOR, SHAPE, ACTION].into_iter().find(|d| self.has(d, name))
    }

    /// The concept names of a domain, sorted.
    pub fn names(&self, domain: &str) -> Result<Vec<&str>, ConceptError> {
        Ok(self.set(domain)?.names())
    }

    /// Membership and typicality of a scene object in a colour or shape concept.
    pub fn object_membership(
        &self,
        domain: &str,
        name: &str,
        o: &SceneObject,
    ) -> Result<Membership, ConceptError> {
        let x = match domain {
            COLOR => color_coords(&o.color),
            SHAPE => shape_coords(&o.shape),
            _ => {
                return Err(ConceptError::UnknownDomain(format!(
                    "{domain} (objects have colour and shape)"
                )))
            }
        };
        self.set(domain)?.membership(name, &x)
    }

    /// Membership and typicality of a point given in a domain's quality coordinates (e.g. an
    /// Action Space point from [`ActionSpace::encode`]).
    pub fn point_membership(
        &self,
        domain: &str,
        name: &str,
        x: &[f64],
    ) -> Result<Membership, ConceptError> {
        self.set(domain)?.membership(name, x)
    }

    /// Membership and typicality of a motion in an action primitive: member when the motion
    /// is classified into (one of) the primitive's regions; typicality for that primitive's
    /// nearest region.
    pub fn motion_membership(&self, name: &str, m: &Motion) -> Result<Membership, ConceptError> {
        let a = self.actions.as_ref().ok_or_else(|| {
            ConceptError::UnknownDomain(format!("{ACTION} (this kb has no actions.json)"))
        })?;
        let regions = a.concepts.require(name)?;
        let c = a.encode(m);
        let typicality = regions.iter().map(|r| r.typicality(&c)).fold(0.0, f64::max);
        Ok(Membership { member: a.classify(m).concept.as_deref() == Some(name), typicality })
    }

    /// The grounding of a concept.
    pub fn grounding(&self, domain: &str, name: &str) -> Result<Grounding, ConceptError> {
        grounding(self.set(domain)?, name)
    }
}

/// The grounding of a concept of a set.
pub fn grounding(set: &ConceptSet, name: &str) -> Result<Grounding, ConceptError> {
    set.require(name)?;
    let regions = set
        .concepts
        .iter()
        .enumerate()
        .filter(|(_, c)| c.name == name)
        .map(|(i, c)| {
            let voronoi = (0..set.concepts.len())
                .filter(|j| *j != i)
                .map(|j| {
                    let (normal, offset) = set.boundary(i, j);
                    HalfSpace { against: set.concepts[j].name.clone(), normal, offset }
                })
                .collect();
            RegionDescription {
                prototype: c.prototype.clone(),
                covariance: c.covariance.clone(),
                radius: c.radius,
                bounds: c.bounds().into_iter().map(|(a, b)| [a, b]).collect(),
                cell: voronoi,
                members: c.members.clone(),
            }
        })
        .collect();
    Ok(Grounding {
        version: SCHEMA_VERSION,
        symbol: name.to_string(),
        domain: set.domain.name.clone(),
        dimensions: set.domain.dimensions.iter().map(|d| d.name.clone()).collect(),
        regions,
    })
}
