//! Grounding inspection (the `ground` JSON of docs/formats.md): what a symbol means in the
//! knowledge base — its domain, region, prototype and the points that formed it — and which
//! objects (or motions) of a situation it holds for, with their typicality.

use mimesis_concepts::{
    color_coords, shape_coords, ConceptError, Grounding, Knowledge, ACTION, COLOR, SHAPE,
};

use super::knowledge::motion_of;
use super::situation::Situation;

/// Why a symbol could not be grounded.
#[derive(Debug, thiserror::Error)]
pub enum GroundError {
    /// No concept of that name in any domain of the knowledge base.
    #[error("no concept {symbol:?} in the knowledge base; known: {}", known.join(", "))]
    Unknown {
        /// The symbol asked for.
        symbol: String,
        /// The concepts the knowledge base has, as `name (domain)`.
        known: Vec<String>,
    },
    /// The concept knowledge failed (a corrupt region, an unknown domain).
    #[error(transparent)]
    Concept(#[from] ConceptError),
}

/// One object's (or motion's) point in the symbol's domain, whether it holds and how typically.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScenePoint {
    /// The object (or motion) id.
    pub object: String,
    /// Its point in the domain's quality coordinates (the `dimensions` of the grounding).
    pub point: Vec<f64>,
    /// Whether the point lies in the concept's region.
    pub member: bool,
    /// Typicality in (0, 1] inside the region, graded (falling with distance) outside.
    pub typicality: f64,
}

/// A symbol's grounding with the situation's objects placed in its domain.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundReport {
    /// The symbol.
    pub symbol: String,
    /// Its domain: `color`, `shape` or `action`.
    pub domain: &'static str,
    /// What the knowledge base keeps of it.
    pub grounding: Grounding,
    /// The objects or motions it holds for, best first: (id, typicality).
    pub holds: Vec<(String, f64)>,
    /// Every object (or motion) of the situation as a point of the domain (empty without one).
    pub scene_points: Vec<ScenePoint>,
}

/// Grounds `symbol` in `k`, and in `situation` when given.
pub fn ground(
    k: &Knowledge,
    symbol: &str,
    situation: Option<&Situation>,
) -> Result<GroundReport, GroundError> {
    let Some(domain) = k.domain_of(symbol) else {
        let mut known: Vec<String> = Vec::new();
        for d in [COLOR, SHAPE, ACTION] {
            if let Ok(n) = k.names(d) {
                known.extend(n.into_iter().map(|s| format!("{s} ({d})")));
            }
        }
        return Err(GroundError::Unknown { symbol: symbol.to_string(), known });
    };
    let grounding = k.grounding(domain, symbol)?;
    let mut scene_points = Vec::new();
    if let Some(sit) = situation {
        if domain == ACTION {
            if let Some(space) = &k.actions {
                for m in sit.motions.iter().filter(|m| m.samples.len() >= 2) {
                    let x = space.encode(&motion_of(m));
                    if let Ok(ms) = k.point_membership(ACTION, symbol, &x) {
                        scene_points.push(ScenePoint {
                            object: m.id.clone(),
                            point: x,
                            member: ms.member,
                            typicality: ms.typicality,
                        });
                    }
                }
            }
        } else {
            for o in &sit.scene.objects {
                let m = k.object_membership(domain, symbol, o)?;
                let point =
                    if domain == COLOR { color_coords(&o.color) } else { shape_coords(&o.shape) };
                scene_points.push(ScenePoint {
                    object: o.id.clone(),
                    point,
                    member: m.member,
                    typicality: m.typicality,
                });
            }
        }
    }
    let mut holds: Vec<(String, f64)> = scene_points
        .iter()
        .filter(|p| p.member)
        .map(|p| (p.object.clone(), p.typicality))
        .collect();
    holds.sort_by(|x, y| y.1.total_cmp(&x.1));
    Ok(GroundReport { symbol: symbol.to_string(), domain, grounding, holds, scene_points })
}

impl GroundReport {
    /// The `ground` JSON document of docs/formats.md.
    pub fn to_json(&self) -> serde_json::Value {
        let g = &self.grounding;
        let region = if g.regions.len() == 1 {
            serde_json::to_value(&g.regions[0]).unwrap_or_default()
        } else {
            serde_json::to_value(&g.regions).unwrap_or_default()
        };
        serde_json::json!({
            "version": 1,
            "symbol": self.symbol,
            "domain": self.domain,
            "dimensions": g.dimensions,
            "prototype": g.regions.first().map(|r| r.prototype.clone()).unwrap_or_default(),
            "region": region,
            "points": g.points(),
            "holds_for": self.holds.iter().map(|(o, t)| serde_json::json!({"object": o, "typicality": t})).collect::<Vec<_>>(),
            "scene_points": self.scene_points,
        })
    }
}
