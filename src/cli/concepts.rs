//! `mimesis concepts …` and `mimesis kb build`: perceptual concepts and the default knowledge
//! base on the command line (the Action Space's commands are in `actions`).

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::json;

use super::{CliError, CliResult};
use crate::catalog::{COLORS, UNTRAINED_COLORS};
use crate::concepts::{
    build_default_kb, learn_domain, objects_to_csv, read_objects_csv, sample_objects, ConceptError,
    ConceptSet, DefaultKbParams, Knowledge, PerceptionNoise, PerceptualSpace, COLOR, SHAPE,
};
use crate::scene::SCHEMA_VERSION;

/// Perceptual concepts (colour, shape): train, classify, list, inspect, sample.
#[derive(Debug, clap::Args)]
pub struct ConceptsArgs {
    #[command(subcommand)]
    command: ConceptsCommand,
}

#[derive(Debug, clap::Subcommand)]
enum ConceptsCommand {
    /// Learn colour and shape concepts from an objects CSV and write KB/concepts/*.json.
    ///
    /// The objects CSV: header with `id,color,shape,a,b,m,h,s,v` (any order; `color` and
    /// `shape` are labels and may be empty); a, b semi-axes > 0, m > 0, h in [0, 360)
    /// degrees, s and v in [0, 1]. A domain with no labelled object is left untouched.
    Train(ConceptsTrainArgs),
    /// Classify the objects of an objects CSV or a scene JSON by colour and shape.
    Classify(ConceptsClassifyArgs),
    /// List the concepts of the kb (prototype, radius, members).
    List(ConceptsListArgs),
    /// Show one concept's grounding: prototype, region (ellipsoid and cell), bounds, members.
    Show(ConceptsShowArgs),
    /// Write an objects CSV sampled from the world's colour and shape classes, with
    /// perception-like noise (hue ±3°, s/v ±0.03, a/b ±3 %, m ±10 %).
    Sample(ConceptsSampleArgs),
}

#[derive(Debug, clap::Args)]
struct ConceptsTrainArgs {
    /// The labelled objects CSV.
    #[arg(long)]
    csv: PathBuf,
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Learn without labels by k-means with this many clusters per domain, then name the
    /// clusters by the labels of the objects nearest them.
    #[arg(long)]
    clusters: Option<usize>,
    /// Seed of k-means.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ConceptsClassifyArgs {
    /// An objects CSV (labels, if present, give the accuracy).
    #[arg(long, conflicts_with = "scene", required_unless_present = "scene")]
    csv: Option<PathBuf>,
    /// A scene JSON or an observation JSON (its last key-frame's objects; docs/formats.md).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ConceptsListArgs {
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Only this domain (`color`, `shape`, `action`).
    #[arg(long)]
    domain: Option<String>,
    /// JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ConceptsShowArgs {
    /// The concept (`red`, `square`, `move_left`).
    name: String,
    /// Its domain; searched in color, shape, action when omitted.
    #[arg(long)]
    domain: Option<String>,
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
}

#[derive(Debug, clap::Args)]
struct ConceptsSampleArgs {
    /// Seed of the sampling.
    #[arg(long)]
    seed: u64,
    /// Number of objects (balanced over classes when a multiple of 40, or of 10 with
    /// `--untrained`).
    #[arg(long, default_value_t = 400)]
    count: usize,
    /// Use the colours never trained (cyan, magenta) instead of the trained ones.
    #[arg(long)]
    untrained: bool,
    /// Without measurement noise.
    #[arg(long)]
    exact: bool,
    /// The objects CSV to write.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `mimesis kb build`: build the default kb deterministically from a seed —
/// KB/concepts/color.json, KB/concepts/shape.json (objects of the world's classes with
/// perception-like noise) and KB/actions.json (synthetic reaches of 20 teachers). The
/// committed kb/ is `mimesis kb build --seed 1 --kb kb`.
#[derive(Debug, clap::Args)]
pub struct KbBuildArgs {
    /// The seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// JSON summary on stdout.
    #[arg(long)]
    json: bool,
}

/// Maps a concept error to the CLI: bad input (exit 2) for bad files and parameters, "cannot"
/// (exit 1) for failures to learn or write.
pub(super) fn cli_err(e: ConceptError) -> CliError {
    match e {
        ConceptError::Io { .. }
        | ConceptError::Csv(_)
        | ConceptError::Kb(_)
        | ConceptError::DimensionMismatch { .. }
        | ConceptError::UnknownConcept { .. }
        | ConceptError::UnknownDomain(_)
        | ConceptError::TooFewExamples { .. }
        | ConceptError::ChannelMismatch { .. }
        | ConceptError::BadParameter(_)
        | ConceptError::Unreachable { .. } => CliError::bad_input(e),
        ConceptError::Numeric { .. } | ConceptError::Plot { .. } => CliError::cannot(e),
    }
}

pub(super) fn print_json(v: &impl Serialize) {
    say!("{}", serde_json::to_string_pretty(v).expect("JSON values serialise"));
}

/// Runs `mimesis concepts …`.
pub fn run_concepts(a: ConceptsArgs) -> CliResult {
    match a.command {
        ConceptsCommand::Train(a) => concepts_train(a),
        ConceptsCommand::Classify(a) => concepts_classify(a),
        ConceptsCommand::List(a) => concepts_list(a),
        ConceptsCommand::Show(a) => concepts_show(a),
        ConceptsCommand::Sample(a) => concepts_sample(a),
    }
}

fn concepts_train(a: ConceptsTrainArgs) -> CliResult {
    let objects = read_objects_csv(&a.csv).map_err(cli_err)?;
    let clusters = a.clusters.map(|k| (k, a.seed));
    if clusters.is_some_and(|(k, _)| k == 0) {
        return Err(CliError::bad_input("--clusters must be at least 1"));
    }
    let mut learned: Vec<ConceptSet> = Vec::new();
    for domain in [COLOR, SHAPE] {
        let labelled =
            objects
                .iter()
                .any(|o| if domain == COLOR { o.color.is_some() } else { o.shape.is_some() });
        if clusters.is_none() && !labelled {
            continue;
        }
        learned.push(learn_domain(domain, &objects, clusters).map_err(cli_err)?);
    }
    if learned.is_empty() {
        return Err(CliError::bad_input(format!(
            "{}: no object has a `color` or `shape` label (use --clusters K to learn without labels)",
            a.csv.display()
        )));
    }
    let mut files = Vec::new();
    // Every domain's file under one hold of the kb's write lock: no reader sees a mix of two
    // trainings.
    let _lock = crate::kb::lock(&a.kb).map_err(CliError::bad_input)?;
    for set in &learned {
        let path = PerceptualSpace::file(&a.kb, &set.domain.name);
        set.save(&path).map_err(cli_err)?;
        files.push(path.display().to_string());
    }
    let summary: Vec<_> = learned
        .iter()
        .map(|s| json!({"domain": s.domain.name, "concepts": s.names(), "regions": s.concepts.len()}))
        .collect();
    if a.json {
        print_json(
            &json!({"version": SCHEMA_VERSION, "objects": objects.len(), "files": files, "domains": summary}),
        );
    } else {
        for s in &learned {
            say!("{}: {} concepts: {}", s.domain.name, s.names().len(), s.names().join(", "));
        }
        say!("wrote {}", files.join(", "));
    }
    Ok(0)
}

#[derive(Serialize)]
struct DomainPrediction {
    label: Option<String>,
    predicted: String,
    typicality: f64,
}

#[derive(Serialize)]
struct ObjectPrediction {
    id: String,
    color: DomainPrediction,
    shape: DomainPrediction,
}

fn concepts_classify(a: ConceptsClassifyArgs) -> CliResult {
    let objects: Vec<(crate::scene::SceneObject, Option<String>, Option<String>)> =
        if let Some(csv) = &a.csv {
            read_objects_csv(csv)
                .map_err(cli_err)?
                .into_iter()
                .map(|o| (o.object, o.color, o.shape))
                .collect()
        } else {
            let path = a.scene.as_ref().expect("clap requires --csv or --scene");
            let sit =
                crate::imitation::input::load_situation(path, None).map_err(CliError::bad_input)?;
            sit.scene.objects.into_iter().map(|o| (o, None, None)).collect()
        };
    let space = PerceptualSpace::load(&a.kb).map_err(cli_err)?;
    let mut preds = Vec::new();
    let (mut c_ok, mut c_n, mut s_ok, mut s_n) = (0usize, 0usize, 0usize, 0usize);
    for (o, cl, sl) in objects {
        let j = space.classify(&o);
        if let Some(l) = &cl {
            c_n += 1;
            c_ok += (j.color.label() == l) as usize;
        }
        if let Some(l) = &sl {
            s_n += 1;
            s_ok += (j.shape.label() == l) as usize;
        }
        preds.push(ObjectPrediction {
            id: o.id.clone(),
            color: DomainPrediction {
                label: cl,
                predicted: j.color.label().to_string(),
                typicality: j.color.typicality,
            },
            shape: DomainPrediction {
                label: sl,
                predicted: j.shape.label().to_string(),
                typicality: j.shape.typicality,
            },
        });
    }
    let acc = |ok: usize, n: usize| (n > 0).then(|| ok as f64 / n as f64);
    let (ca, sa) = (acc(c_ok, c_n), acc(s_ok, s_n));
    if a.json {
        #[derive(Serialize)]
        struct Accuracy {
            color: Option<f64>,
            shape: Option<f64>,
        }
        #[derive(Serialize)]
        struct Output {
            version: u32,
            accuracy: Accuracy,
            predictions: Vec<ObjectPrediction>,
        }
        print_json(&Output {
            version: SCHEMA_VERSION,
            accuracy: Accuracy { color: ca, shape: sa },
            predictions: preds,
        });
    } else {
        for p in &preds {
            say!(
                "{}: {} ({:.2}) {} ({:.2})",
                p.id,
                p.color.predicted,
                p.color.typicality,
                p.shape.predicted,
                p.shape.typicality
            );
        }
        if let Some(c) = ca {
            say!("colour accuracy {c:.4} over {c_n} labelled objects");
        }
        if let Some(s) = sa {
            say!("shape accuracy {s:.4} over {s_n} labelled objects");
        }
    }
    Ok(0)
}

fn concepts_list(a: ConceptsListArgs) -> CliResult {
    let k = Knowledge::load(&a.kb).map_err(cli_err)?;
    let domains: Vec<&str> = match &a.domain {
        Some(d) => vec![d.as_str()],
        None => {
            let mut d = vec![COLOR, SHAPE];
            if k.actions.is_some() {
                d.push(crate::concepts::ACTION);
            }
            d
        }
    };
    let mut out = Vec::new();
    for d in domains {
        let set = k.set(d).map_err(cli_err)?;
        let concepts: Vec<_> = set
            .names()
            .into_iter()
            .map(|n| {
                let regions: Vec<_> = set
                    .regions(n)
                    .iter()
                    .map(|c| json!({"prototype": c.prototype, "radius": c.radius, "members": c.members.len()}))
                    .collect();
                json!({"name": n, "regions": regions})
            })
            .collect();
        out.push(json!({
            "domain": d,
            "dimensions": set.domain.dimensions.iter().map(|x| x.name.clone()).collect::<Vec<_>>(),
            "concepts": concepts,
        }));
    }
    if a.json {
        print_json(&json!({"version": SCHEMA_VERSION, "domains": out}));
    } else {
        for d in &out {
            let dims: Vec<String> = d["dimensions"]
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(|x| x.as_str().map(String::from))
                .collect();
            say!("{} [{}]", d["domain"].as_str().unwrap_or(""), dims.join(", "));
            for c in d["concepts"].as_array().into_iter().flatten() {
                let regions = c["regions"].as_array().map(|r| r.len()).unwrap_or(0);
                let members: u64 = c["regions"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(|r| r["members"].as_u64())
                    .sum();
                let proto: Vec<String> = c["regions"][0]["prototype"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(|v| v.as_f64().map(|v| format!("{v:.3}")))
                    .collect();
                say!(
                    "  {:<20} {} region(s), {} members, prototype [{}]",
                    c["name"].as_str().unwrap_or(""),
                    regions,
                    members,
                    proto.join(", ")
                );
            }
        }
    }
    Ok(0)
}

fn concepts_show(a: ConceptsShowArgs) -> CliResult {
    let k = Knowledge::load(&a.kb).map_err(cli_err)?;
    let domain = match &a.domain {
        Some(d) => d.clone(),
        None => k
            .domain_of(&a.name)
            .ok_or_else(|| {
                CliError::bad_input(format!("no concept `{}` in {}", a.name, a.kb.display()))
            })?
            .to_string(),
    };
    print_json(&k.grounding(&domain, &a.name).map_err(cli_err)?);
    Ok(0)
}

fn concepts_sample(a: ConceptsSampleArgs) -> CliResult {
    let colors = if a.untrained { UNTRAINED_COLORS } else { COLORS };
    let noise = if a.exact { PerceptionNoise::none() } else { PerceptionNoise::default() };
    let objects = sample_objects(a.seed, a.count, colors, &noise, "o");
    write_out(&a.out, objects_to_csv(&objects).as_bytes())?;
    eprintln!("wrote {} objects to {}", objects.len(), a.out.display());
    Ok(0)
}

pub(super) fn write_out(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    crate::kb::write_atomic(path, bytes).map_err(|e| CliError::write(path, e))
}

/// Runs `mimesis kb build`.
pub fn run_kb_build(b: KbBuildArgs) -> CliResult {
    let report = build_default_kb(&DefaultKbParams::new(b.seed), &b.kb).map_err(cli_err)?;
    if b.json {
        print_json(&report);
    } else {
        say!(
            "{} objects → {} colours, {} shapes; {} motions → {} primitives (explained variance {:.4})",
            report.objects,
            report.colors.len(),
            report.shapes.len(),
            report.motions,
            report.actions.len(),
            report.explained_variance.iter().sum::<f64>()
        );
        say!("wrote {}", report.files.join(", "));
    }
    Ok(0)
}
