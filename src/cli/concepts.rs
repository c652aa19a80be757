//! `mimesis concepts …`, `mimesis actions …` and `mimesis kb build`: the Conceptual Area on
//! the command line (perceptual concepts, the Action Space, the default knowledge base).

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::json;

use super::{CliError, CliResult};
use crate::catalog::{COLORS, UNTRAINED_COLORS};
use crate::concepts::synthetic::{recorded, teacher_reaches, world_like_reaches, Recording};
use crate::concepts::{
    build_default_kb, learn_domain, objects_to_csv, plot_action_space, read_objects_csv,
    read_trajectory_csv, sample_objects, ActionParams, ActionSpace, ConceptError, ConceptSet,
    DefaultKbParams, Knowledge, PerceptionNoise, PerceptualSpace, RegionParams, SomParams, COLOR,
    SHAPE, UNKNOWN,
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

/// The Action Space: train, classify, generate, sample, plot.
#[derive(Debug, clap::Args)]
pub struct ActionsArgs {
    #[command(subcommand)]
    command: ActionsCommand,
}

#[derive(Debug, clap::Subcommand)]
enum ActionsCommand {
    /// Learn the Action Space (PCA, primitives, SOM) from a trajectory CSV; writes
    /// KB/actions.json.
    ///
    /// Trajectory CSV: header `label,demo,t,x,y,theta` (`y`, `theta` optional), one row per
    /// sample, each demo's rows contiguous and ordered by t. Any units, any sampling rate.
    Train(ActionsTrainArgs),
    /// Classify the motions of a trajectory CSV against KB/actions.json.
    Classify(ActionsClassifyArgs),
    /// Generate a trajectory of a primitive between two configurations (paper eq. 7).
    Generate(ActionsGenerateArgs),
    /// Write a trajectory CSV of synthetic demonstrations (until perceived ones exist).
    Sample(ActionsSampleArgs),
    /// Draw the Action Space (points, prototypes, SOM grid) to a PNG.
    Plot(ActionsPlotArgs),
}

#[derive(Debug, clap::Args)]
struct ActionsTrainArgs {
    /// The labelled trajectory CSV (any units, 1-D to 3-D).
    #[arg(long, visible_alias = "motions")]
    csv: PathBuf,
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// Number of principal components.
    #[arg(long, default_value_t = 6)]
    k: usize,
    /// Resampled length of a motion.
    #[arg(long, default_value_t = 32)]
    samples: usize,
    /// Most regions per label.
    #[arg(long, default_value_t = 4)]
    max_regions: usize,
    /// Probability that a new motion of a trained primitive falls in its region (sets the
    /// regions' extent; lower rejects more untrained motions as unknown, and more trained
    /// ones). Default: the Action Space's, 0.999999.
    #[arg(long)]
    coverage: Option<f64>,
    /// SOM grid as WxH (`0x0`: no SOM).
    #[arg(long, default_value = "8x6")]
    som: String,
    /// Seed of k-means and the SOM.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Also draw the Action Space to this PNG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// JSON summary on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ActionsClassifyArgs {
    /// The trajectory CSV (labels, if present, give the accuracy).
    #[arg(long, visible_alias = "motions")]
    csv: PathBuf,
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// JSON on stdout (docs/formats.md).
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ActionsGenerateArgs {
    /// The primitive (`move_left`, …).
    #[arg(long)]
    primitive: String,
    /// Start configuration `x,y,theta` in the training data's units.
    #[arg(long, value_parser = parse_config, allow_hyphen_values = true)]
    from: [f64; 3],
    /// End configuration `x,y,theta`.
    #[arg(long, value_parser = parse_config, allow_hyphen_values = true)]
    to: [f64; 3],
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ActionsSampleArgs {
    /// Teachers `A..B` (inclusive).
    #[arg(long, value_parser = parse_range)]
    seeds: (u64, u64),
    /// Demonstrations per label per teacher.
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// `reaches` (8 directions, metres, 30 Hz, x y θ), `world` (the world's 4 labels and
    /// spread, as the default kb), `pen` (pixels, 100 Hz, x y), `mocap` (mm and degrees,
    /// 120 Hz), `slider` (cm, 50 Hz, x only).
    #[arg(long, default_value = "reaches")]
    style: String,
    /// The trajectory CSV to write.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Debug, clap::Args)]
struct ActionsPlotArgs {
    /// The knowledge base directory.
    #[arg(long, default_value = "kb")]
    kb: PathBuf,
    /// The PNG to write.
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

fn parse_config(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<&str> = s.split(',').map(str::trim).collect();
    if v.is_empty() || v.len() > 3 {
        return Err(format!("`{s}`: expected x[,y[,theta]]"));
    }
    let mut out = [0.0; 3];
    for (i, t) in v.iter().enumerate() {
        out[i] = t
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("`{t}` is not a finite number"))?;
    }
    Ok(out)
}

fn parse_range(s: &str) -> Result<(u64, u64), String> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}`: expected A..B"))?;
    let a: u64 = a.trim().parse().map_err(|_| format!("`{a}` is not a seed"))?;
    let b: u64 = b.trim().parse().map_err(|_| format!("`{b}` is not a seed"))?;
    if b < a {
        return Err(format!("`{s}`: B must not be less than A"));
    }
    Ok((a, b))
}

/// Maps a concept error to the CLI: bad input (exit 2) for bad files and parameters, "cannot"
/// (exit 1) for failures to learn or write.
fn cli_err(e: ConceptError) -> CliError {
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

/// Prints a line on stdout; a closed pipe (`| head`) ends the output quietly, not in a panic.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

fn print_json(v: &impl Serialize) {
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

fn write_out(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    crate::kb::write_atomic(path, bytes).map_err(|e| CliError::write(path, e))
}

/// Runs `mimesis actions …`.
pub fn run_actions(a: ActionsArgs) -> CliResult {
    match a.command {
        ActionsCommand::Train(a) => actions_train(a),
        ActionsCommand::Classify(a) => actions_classify(a),
        ActionsCommand::Generate(a) => actions_generate(a),
        ActionsCommand::Sample(a) => actions_sample(a),
        ActionsCommand::Plot(a) => {
            let space = ActionSpace::load(&a.kb).map_err(cli_err)?;
            plot_action_space(&space, &a.out).map_err(cli_err)?;
            eprintln!("wrote {}", a.out.display());
            Ok(0)
        }
    }
}

fn parse_som(s: &str) -> Result<Option<SomParams>, CliError> {
    let bad = || CliError::bad_input(format!("--som `{s}`: expected WxH, e.g. 8x6 (0x0 for none)"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (usize, usize) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if w == 0 && h == 0 {
        return Ok(None);
    }
    if w < 2 || h < 1 {
        return Err(bad());
    }
    Ok(Some(SomParams { width: w, height: h, ..SomParams::default() }))
}

fn actions_train(a: ActionsTrainArgs) -> CliResult {
    let defaults = ActionParams::default();
    let coverage = a.coverage.unwrap_or(defaults.region.coverage);
    if !(coverage > 0.0 && coverage < 1.0) {
        return Err(CliError::bad_input(format!("--coverage {coverage}: expected 0 < P < 1")));
    }
    let params = ActionParams {
        region: RegionParams { coverage, ..defaults.region },
        k: a.k,
        samples: a.samples,
        max_regions_per_label: a.max_regions.max(1),
        som: parse_som(&a.som)?,
        seed: a.seed,
        ..ActionParams::default()
    };
    let set = read_trajectory_csv(&a.csv).map_err(cli_err)?;
    let started = std::time::Instant::now();
    let space = ActionSpace::train(&set, &params).map_err(cli_err)?;
    let secs = started.elapsed().as_secs_f64();
    space.save(&a.kb).map_err(cli_err)?;
    if let Some(p) = &a.plot {
        plot_action_space(&space, p).map_err(cli_err)?;
    }
    let train_acc = {
        let labelled: Vec<_> = set.motions.iter().filter(|m| !m.label.is_empty()).collect();
        let ok = labelled.iter().filter(|m| space.classify(m).label() == m.label).count();
        (!labelled.is_empty()).then(|| ok as f64 / labelled.len() as f64)
    };
    let som = space.som.as_ref().map(|s| {
        json!({"width": s.width, "height": s.height,
               "quantization_error": s.quantization_error, "topographic_error": s.topographic_error})
    });
    let summary = json!({
        "version": SCHEMA_VERSION,
        "motions": set.motions.len(),
        "channels": space.channels,
        "k": space.k(),
        "explained_variance": space.explained_variance,
        "explained_variance_total": space.explained_variance.iter().sum::<f64>(),
        "primitives": space.concepts.names(),
        "regions": space.concepts.concepts.len(),
        "training_accuracy": train_acc,
        "som": som,
        "seconds": secs,
        "file": ActionSpace::file(&a.kb).display().to_string(),
    });
    if a.json {
        print_json(&summary);
    } else {
        say!(
            "{} motions, channels {}, k = {}: explained variance {:.4} ({})",
            set.motions.len(),
            space.channels.join(","),
            space.k(),
            space.explained_variance.iter().sum::<f64>(),
            space
                .explained_variance
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        say!(
            "{} primitives in {} regions: {}",
            space.concepts.names().len(),
            space.concepts.concepts.len(),
            space.concepts.names().join(", ")
        );
        if let Some(t) = train_acc {
            say!("training accuracy {t:.4}");
        }
        if let Some(s) = &space.som {
            say!(
                "SOM {}x{}: quantization error {:.4}, topographic error {:.4}",
                s.width,
                s.height,
                s.quantization_error,
                s.topographic_error
            );
        }
        say!("wrote {} in {secs:.3} s", ActionSpace::file(&a.kb).display());
    }
    Ok(0)
}

/// The output of `actions classify --json` (docs/formats.md).
#[derive(Serialize)]
struct ClassifyOutput<P> {
    version: u32,
    accuracy: Option<f64>,
    predictions: Vec<P>,
}

#[derive(Serialize)]
struct MotionPrediction {
    demo: String,
    label: String,
    predicted: String,
    typicality: f64,
}

fn actions_classify(a: ActionsClassifyArgs) -> CliResult {
    let set = read_trajectory_csv(&a.csv).map_err(cli_err)?;
    let space = ActionSpace::load(&a.kb).map_err(cli_err)?;
    space.check_channels(&set).map_err(cli_err)?;
    let mut preds = Vec::new();
    let (mut ok, mut n) = (0usize, 0usize);
    for m in &set.motions {
        let j = space.classify(m);
        if !m.label.is_empty() {
            n += 1;
            ok += (j.label() == m.label) as usize;
        }
        preds.push(MotionPrediction {
            demo: m.demo.clone(),
            label: m.label.clone(),
            predicted: j.label().to_string(),
            typicality: j.typicality,
        });
    }
    let accuracy = (n > 0).then(|| ok as f64 / n as f64);
    if a.json {
        print_json(&ClassifyOutput { version: SCHEMA_VERSION, accuracy, predictions: preds });
    } else {
        for p in &preds {
            say!("{}: {} → {} ({:.2})", p.demo, p.label, p.predicted, p.typicality);
        }
        let unknown = preds.iter().filter(|p| p.predicted == UNKNOWN).count();
        match accuracy {
            Some(acc) => say!("accuracy {acc:.4} over {n} labelled motions ({unknown} unknown)"),
            None => say!("{} motions, none labelled ({unknown} unknown)", preds.len()),
        }
    }
    Ok(0)
}

fn actions_generate(a: ActionsGenerateArgs) -> CliResult {
    let space = ActionSpace::load(&a.kb).map_err(cli_err)?;
    let g = space.generate(&a.primitive, a.from, a.to).map_err(cli_err)?;
    if a.json {
        print_json(&json!({
            "version": SCHEMA_VERSION,
            "primitive": g.primitive,
            "typicality": g.typicality,
            "coefficients": g.coefficients,
            "path": g.path,
        }));
    } else {
        say!("{} (typicality {:.3}), {} samples:", g.primitive, g.typicality, g.path.len());
        for p in &g.path {
            say!("{:.6} {:.6} {:.6}", p[0], p[1], p[2]);
        }
    }
    Ok(0)
}

fn actions_sample(a: ActionsSampleArgs) -> CliResult {
    let seeds = a.seeds.0..=a.seeds.1;
    let set = match a.style.as_str() {
        "reaches" => teacher_reaches(seeds, a.reps),
        "world" => world_like_reaches(seeds, a.reps),
        "pen" => recorded(Recording::PenStrokes, seeds, a.reps),
        "mocap" => recorded(Recording::Mocap, seeds, a.reps),
        "slider" => recorded(Recording::Slider, seeds, a.reps),
        s => {
            return Err(CliError::bad_input(format!(
                "--style `{s}`: expected reaches, world, pen, mocap or slider"
            )))
        }
    };
    write_out(&a.out, set.to_csv().as_bytes())?;
    eprintln!("wrote {} motions to {}", set.motions.len(), a.out.display());
    Ok(0)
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
