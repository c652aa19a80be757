//! Labelled objects: sampled from the world's classes, read from and written to the objects
//! CSV, and used to learn the colour and shape concepts.
//!
//! **Objects CSV** (the way in for perceptual concepts): header with the columns
//! `id,color,shape,a,b,m,h,s,v` in any order; `color` and `shape` are the labels and may be
//! absent or empty (the object is then unlabelled in that domain); `a, b` semi-axes (any one
//! length unit, > 0), `m` exponent (> 0), `h` hue in degrees `[0, 360)`, `s, v` in `[0, 1]`.
//! One object per row, ids unique. Errors name the line (the header is line 1).

use std::path::Path;

use rand::Rng;
use rand::SeedableRng;

use super::csv_util::{Header, Rows};
use super::objects_noise::PerceptionNoise;
use super::perceptual::{color_coords, color_domain, shape_coords, shape_domain};
use super::{
    ConceptError, ConceptSet, CsvError, CsvErrorKind, Member, PerceptualSpace, RegionParams, COLOR,
    SHAPE,
};
use mimesis_core::catalog::{ColorClass, COLORS, SHAPES};
use mimesis_core::scene::{Hsv, Pose, SceneObject, Shape};

/// An object with its (optional) colour and shape labels.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledObject {
    /// The object (pose is irrelevant to concepts and set to 0 when read from CSV).
    pub object: SceneObject,
    /// Its colour label, if any.
    pub color: Option<String>,
    /// Its shape label, if any.
    pub shape: Option<String>,
}

/// Samples `n` objects from the world's classes, colour `i mod 8` and shape `(i / 8) mod 5`
/// (balanced when `n` is a multiple of 40), with measurement noise. Colour classes default to
/// `world::catalog::COLORS`; pass `UNTRAINED_COLORS` to make objects of colours never trained.
pub fn sample_objects(
    seed: u64,
    n: usize,
    colors: &[ColorClass],
    noise: &PerceptionNoise,
    id_prefix: &str,
) -> Vec<LabelledObject> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let cc = &colors[i % colors.len()];
            let sc = &SHAPES[(i / colors.len()) % SHAPES.len()];
            let color = noise.color(cc.sample(&mut rng), &mut rng);
            let shape = noise.shape(sc.sample(&mut rng), &mut rng);
            let pose = Pose {
                x: rng.gen_range(0.1..1.1),
                y: rng.gen_range(0.1..0.7),
                theta: rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI),
            };
            LabelledObject {
                object: SceneObject { id: format!("{id_prefix}{}", i + 1), shape, pose, color },
                color: Some(cc.name.to_string()),
                shape: Some(sc.name.to_string()),
            }
        })
        .collect()
}

/// The default training objects: 40 × `per_40` objects of the trained classes
/// (`world::catalog::{COLORS, SHAPES}`) with perception-like noise.
pub fn catalog_training_set(seed: u64, per_40: usize) -> Vec<LabelledObject> {
    sample_objects(seed, 40 * per_40, COLORS, &PerceptionNoise::default(), "s")
}

/// How perceptual regions are fitted: 99.9 % coverage, light shrinkage, a 0.01 floor (in
/// chroma/value units and in log units — below the noise of perception).
pub fn perceptual_params() -> RegionParams {
    RegionParams { coverage: 0.999, shrinkage: 0.05, floor: 0.01 }
}

/// An object's coordinates in `domain` (`color` or `shape`) and its label there.
fn point_of(domain: &str, o: &LabelledObject) -> Result<(Option<String>, Member), ConceptError> {
    let (label, point) = match domain {
        COLOR => (o.color.clone(), color_coords(&o.object.color)),
        SHAPE => (o.shape.clone(), shape_coords(&o.object.shape)),
        _ => return Err(ConceptError::UnknownDomain(domain.to_string())),
    };
    Ok((label, Member { id: o.object.id.clone(), point }))
}

/// Learns the concepts of one perceptual domain from objects.
///
/// * `clusters = None`: one region per label, from the objects labelled in that domain
///   (unlabelled objects are skipped).
/// * `clusters = Some((k, seed))`: k-means over all objects, labels ignored; the clusters are
///   then named by the majority label of the labelled objects nearest them (clusters no
///   labelled object reaches keep their names `cluster<N>`).
pub fn learn_domain(
    domain: &str,
    objects: &[LabelledObject],
    clusters: Option<(usize, u64)>,
) -> Result<ConceptSet, ConceptError> {
    let dom = match domain {
        COLOR => color_domain(),
        SHAPE => shape_domain(),
        _ => return Err(ConceptError::UnknownDomain(domain.to_string())),
    };
    let points = objects.iter().map(|o| point_of(domain, o)).collect::<Result<Vec<_>, _>>()?;
    match clusters {
        None => {
            let labelled: Vec<(String, Member)> =
                points.into_iter().filter_map(|(l, m)| l.map(|l| (l, m))).collect();
            if labelled.is_empty() {
                return Err(ConceptError::TooFewExamples {
                    what: format!("`{domain}` concepts (objects labelled in column `{domain}`)"),
                    found: 0,
                    needed: 2,
                });
            }
            ConceptSet::learn_labelled(dom, perceptual_params(), labelled)
        }
        Some((k, seed)) => {
            let names: Vec<(String, Vec<f64>)> = points
                .iter()
                .filter_map(|(l, m)| l.clone().map(|l| (l, m.point.clone())))
                .collect();
            let mut set = ConceptSet::learn_clusters(
                dom,
                perceptual_params(),
                points.into_iter().map(|(_, m)| m).collect(),
                k,
                seed,
            )?;
            set.name_clusters(&names);
            Ok(set)
        }
    }
}

/// Learns the colour and shape concepts from labelled objects.
pub fn learn_perceptual(objects: &[LabelledObject]) -> Result<PerceptualSpace, ConceptError> {
    Ok(PerceptualSpace {
        color: learn_domain(COLOR, objects, None)?,
        shape: learn_domain(SHAPE, objects, None)?,
    })
}

/// Writes objects in the objects CSV format.
pub fn objects_to_csv(objects: &[LabelledObject]) -> String {
    let mut s = String::from("id,color,shape,a,b,m,h,s,v\n");
    for o in objects {
        let (sh, c) = (o.object.shape, o.object.color);
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            o.object.id,
            o.color.as_deref().unwrap_or(""),
            o.shape.as_deref().unwrap_or(""),
            sh.a,
            sh.b,
            sh.m,
            c.h,
            c.s,
            c.v
        ));
    }
    s
}

/// Reads an objects CSV file.
pub fn read_objects_csv(path: &Path) -> Result<Vec<LabelledObject>, ConceptError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| ConceptError::Io { path: path.to_path_buf(), source })?;
    Ok(parse_objects_csv(&text, path)?)
}

/// Parses objects CSV text; `path` only names the file in errors.
pub fn parse_objects_csv(text: &str, path: &Path) -> Result<Vec<LabelledObject>, CsvError> {
    let mut rows = Rows::new(text, path);
    let header =
        Header::parse(&mut rows, &["id", "a", "b", "m", "h", "s", "v"], &["color", "shape"])?;
    let mut out = Vec::new();
    let mut seen = std::collections::HashMap::new();
    while let Some((line, fields)) = rows.next_row(header.columns())? {
        let err = |kind| CsvError { path: path.to_path_buf(), line, kind };
        let id = header.text(&fields, "id").unwrap_or("");
        if id.is_empty() {
            return Err(err(CsvErrorKind::EmptyField { column: "id".into() }));
        }
        if let Some(first) = seen.insert(id.to_string(), line) {
            return Err(err(CsvErrorKind::DuplicateId { id: id.into(), first_line: first }));
        }
        let num = |c: &str| header.number(&fields, c, line, path);
        let range = |c: &str, v: f64, ok: bool, r: &str| {
            if ok {
                Ok(v)
            } else {
                Err(err(CsvErrorKind::OutOfRange { column: c.into(), value: v, range: r.into() }))
            }
        };
        let a = num("a")?;
        let a = range("a", a, a > 0.0, "> 0")?;
        let b = num("b")?;
        let b = range("b", b, b > 0.0, "> 0")?;
        let m = num("m")?;
        let m = range("m", m, m > 0.0, "> 0")?;
        let h = num("h")?;
        let h = range("h", h, (0.0..360.0).contains(&h), "[0, 360) degrees")?;
        let s = num("s")?;
        let s = range("s", s, (0.0..=1.0).contains(&s), "[0, 1]")?;
        let v = num("v")?;
        let v = range("v", v, (0.0..=1.0).contains(&v), "[0, 1]")?;
        let label = |c: &str| header.text(&fields, c).filter(|t| !t.is_empty()).map(str::to_string);
        out.push(LabelledObject {
            object: SceneObject {
                id: id.to_string(),
                shape: Shape { a, b, m },
                pose: Pose { x: 0.0, y: 0.0, theta: 0.0 },
                color: Hsv { h, s, v },
            },
            color: label("color"),
            shape: label("shape"),
        });
    }
    if out.is_empty() {
        return Err(CsvError { path: path.to_path_buf(), line: 1, kind: CsvErrorKind::NoRows });
    }
    Ok(out)
}
