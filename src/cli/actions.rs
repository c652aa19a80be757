//! `mimesis actions …`: the Action Space on the command line (train, classify, generate,
//! sample, plot).

use std::path::PathBuf;

use serde::Serialize;
use serde_json::json;

use super::concepts::{cli_err, print_json, write_out};
use super::{CliError, CliResult};
use crate::concepts::synthetic::{recorded, teacher_reaches, world_like_reaches, Recording};
use crate::concepts::{
    plot_action_space, read_trajectory_csv, ActionParams, ActionSpace, RegionParams, SomParams,
    UNKNOWN,
};
use crate::scene::SCHEMA_VERSION;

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
    /// Add each motion's roughness (the log of how far it lies off the basis) to its
    /// coordinates: tells apart motions whose mean paths agree but whose departures from
    /// them differ (a stand and a walk recorded by an accelerometer).
    #[arg(long)]
    roughness: bool,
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
        roughness: a.roughness,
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
