//! The steps of `mimesis demo`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use crate::concepts::{build_default_kb, DefaultKbParams, Knowledge};
use crate::imitation::observe::{learn_demo_with, Learned, ObserveError};
use crate::imitation::unmatched::cannot_sentence;
use crate::imitation::{Imitator, Outcome};
use crate::report::{Report, Section};
use crate::scene::Scene;
use crate::world::{generate_scene, task, Demo, Difficulty};

mod multistep;

pub use multistep::{CompositeRefusal, CompositeRun, MultiStepSummary, LEARNED_COMPOSITE};

/// The name the demo gives the task it learns.
pub const LEARNED_TASK: &str = "place_beside";

/// Options of the demo.
#[derive(Debug, Clone)]
pub struct DemoOptions {
    /// Output directory (created).
    pub out: PathBuf,
    /// Seed of the story: the teacher, the scenes.
    pub seed: u64,
    /// Number of new scenes the task is imitated in.
    pub scenes: usize,
    /// Knowledge base to start from (its concepts, Action Space and robot; not its tasks);
    /// `None` or a missing directory: built with `mimesis kb build --seed 1`.
    pub kb: Option<PathBuf>,
    /// Rules directory; `None` or missing: the rules shipped in the binary.
    pub rules: Option<PathBuf>,
    /// Number of new scenes the composite task of part 5 is imitated in, step by step.
    pub composite_scenes: usize,
    /// Render the execution videos.
    pub video: bool,
}

/// What the demo did.
#[derive(Debug, Clone)]
pub struct DemoSummary {
    /// The HTML report.
    pub report: PathBuf,
    /// The learned task's rules.
    pub learned: String,
    /// Per new scene: its seed and whether the goal held.
    pub imitations: Vec<(u64, bool)>,
    /// Part 3b, the learned task by other arms than the PUMA (the UR5e and the Panda from their
    /// URDFs): per arm its robot name, its new scene's seed and whether the goal held.
    pub other_arms: Vec<(&'static str, u64, bool)>,
    /// Whether the impossible scene was refused before anything moved.
    pub refused: bool,
    /// Whether, after the second demonstration, the task was done in that scene.
    pub after_teaching: bool,
    /// Part 5: the task of several steps learned, imitated step by step, and refused where a
    /// later step cannot be done.
    pub multistep: MultiStepSummary,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// Why the demo stopped.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// Writing an output file or directory failed.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The world could not stage a scene or demonstration.
    #[error(transparent)]
    World(#[from] crate::world::WorldError),
    /// Observation mode failed.
    #[error(transparent)]
    Learn(#[from] ObserveError),
    /// Building or reading the concepts failed.
    #[error(transparent)]
    Concepts(#[from] crate::concepts::ConceptError),
    /// Imitation mode failed on bad input.
    #[error(transparent)]
    Imitation(#[from] crate::imitation::ImitationError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::report::PlotError),
    /// The simulated imitation could not be run or written.
    #[error("{0}")]
    Run(#[from] crate::world::sim::SimError),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> DemoError + '_ {
    move |source| DemoError::Io { path: path.to_path_buf(), source }
}

const PAPER_RULES: &str = include_str!("../../rules/paper.rules");
const LIBRARY_RULES: &str = include_str!("../../rules/library.rules");

fn copy_tree(from: &Path, to: &Path) -> Result<(), DemoError> {
    std::fs::create_dir_all(to).map_err(io(to))?;
    for e in std::fs::read_dir(from).map_err(io(from))? {
        let e = e.map_err(io(from))?;
        let (src, dst) = (e.path(), to.join(e.file_name()));
        if src.is_dir() {
            copy_tree(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst).map_err(io(&src))?;
        }
    }
    Ok(())
}

/// Prepares `OUT/kb` (concepts, Action Space, robot; no tasks) and `OUT/rules`.
fn setup(opts: &DemoOptions) -> Result<(PathBuf, PathBuf), DemoError> {
    let kb = opts.out.join("kb");
    let rules = opts.out.join("rules");
    if kb.exists() {
        std::fs::remove_dir_all(&kb).map_err(io(&kb))?;
    }
    match opts.kb.as_deref().filter(|k| k.join("concepts").is_dir()) {
        Some(src) => {
            for part in ["concepts", "robots"] {
                if src.join(part).is_dir() {
                    copy_tree(&src.join(part), &kb.join(part))?;
                }
            }
            let a = src.join("actions.json");
            if a.is_file() {
                std::fs::copy(&a, kb.join("actions.json")).map_err(io(&a))?;
            }
        }
        None => {
            build_default_kb(&DefaultKbParams::new(1), &kb)?;
        }
    }
    std::fs::create_dir_all(kb.join("tasks")).map_err(io(&kb))?;
    match opts.rules.as_deref().filter(|r| r.is_dir()) {
        Some(src) => copy_tree(src, &rules)?,
        None => {
            std::fs::create_dir_all(&rules).map_err(io(&rules))?;
            for (name, text) in [("paper.rules", PAPER_RULES), ("library.rules", LIBRARY_RULES)] {
                let p = rules.join(name);
                crate::kb::write_atomic(&p, text.as_bytes()).map_err(io(&p))?;
            }
        }
    }
    Ok((kb, rules))
}

fn spinner(msg: &str) -> ProgressBar {
    let pb = ProgressBar::new_spinner();
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{elapsed}]").expect("a valid template"),
    );
    pb.set_message(msg.to_string());
    pb.enable_steady_tick(std::time::Duration::from_millis(120));
    pb
}

/// Imitates `task` in `scene` on a fresh simulated arm with the runner `mimesis imitate`
/// uses, writing `dir/outcome.json`, `dir/trajectory.json`, `dir/plan.json` and (with
/// `video`) `dir/imitation.avi` with its stills.
fn imitate_in(
    im: &Imitator,
    task: &str,
    scene: &Scene,
    dir: &Path,
    video: bool,
) -> Result<(Outcome, Vec<PathBuf>), DemoError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    scene.save(&dir.join("scene.json")).map_err(io(dir))?;
    let run =
        crate::world::sim::imitate_in_sim(im, task, scene, dir, video).map_err(DemoError::Run)?;
    Ok((run.outcome, run.files.stills))
}

/// A scene for the "cannot" part: the orange-sponge task's scene of the first seed from
/// `from` whose objects include no red rectangle (found by a deterministic search).
fn scene_without_red(from: u64) -> Result<Demo, DemoError> {
    let mut seed = from;
    loop {
        let d = Demo::new("place_next_to_orange", seed, Difficulty::Normal)?;
        let red_rect =
            d.generated.classes.iter().any(|c| c.color == "red" && c.shape == "rectangle");
        if !red_rect {
            return Ok(d);
        }
        seed += 1;
    }
}

fn rows_of_grounding(k: &Knowledge, learned: &Learned, scene: &Scene) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    for role in &learned.task.roles {
        for (domain, name) in &role.concepts {
            let Ok(g) = k.grounding(domain, name) else { continue };
            let proto = g
                .regions
                .first()
                .map(|r| {
                    r.prototype.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", ")
                })
                .unwrap_or_default();
            let holds: Vec<String> = scene
                .objects
                .iter()
                .filter_map(|o| {
                    let m = k.object_membership(domain, name, o).ok()?;
                    m.member.then(|| format!("{} ({:.2})", o.id, m.typicality))
                })
                .collect();
            rows.push(vec![
                format!("{name}({})", role.var),
                domain.clone(),
                format!("[{proto}] in {}", g.dimensions.join(", ")),
                g.points().len().to_string(),
                if holds.is_empty() { "none".into() } else { holds.join(", ") },
            ]);
        }
    }
    rows
}

/// Runs the whole story; prints a summary on stdout and progress on stderr.
pub fn run(opts: &DemoOptions) -> Result<DemoSummary, DemoError> {
    let t0 = Instant::now();
    let out = &opts.out;
    std::fs::create_dir_all(out).map_err(io(out))?;
    let (kb, rules) = setup(opts)?;
    let mut report = Report {
        title: "mimesis — learning a task by watching, doing it in new scenes".into(),
        sections: Vec::new(),
    };

    // 1. The demonstration.
    let sp = spinner("the teacher demonstrates: the yellow sponge next to the red one");
    let demo = Demo::new("place_next_to", opts.seed, Difficulty::Normal)?;
    let demo_dir = out.join("demonstration");
    crate::world::write_demo_with(&demo, &demo_dir, false, crate::world::VideoCodec::H264)?;
    sp.finish_and_clear();
    println!(
        "1. demonstration: {} ({} frames, {} objects) by teacher {}",
        demo_dir.join("demo.avi").display(),
        demo.frames(),
        demo.scene().objects.len(),
        opts.seed
    );

    // 2. Observation mode.
    let learned = learn_demo_with(&demo_dir, LEARNED_TASK, &kb, true)?;
    println!(
        "2. observed {} key-frames {:?}, {} motions; learned task {} → {}:",
        learned.observation.keyframes.len(),
        learned.observation.keyframes,
        learned.observation.motions.len(),
        LEARNED_TASK,
        learned.path.display()
    );
    for line in learned.text.lines().filter(|l| !l.starts_with('%')) {
        println!("     {line}");
    }
    let traj_png = out.join("trajectory.png");
    crate::perception::plot::trajectory_png(&learned.observation, &traj_png)?;
    let knowledge = Knowledge::load(&kb)?;
    let motions: Vec<Vec<String>> = learned
        .observation
        .motions
        .iter()
        .map(|m| {
            vec![
                format!("{}–{}", m.from, m.to),
                m.primitive.clone().unwrap_or_else(|| "unknown".into()),
                m.typicality.map(|t| format!("{t:.2}")).unwrap_or_default(),
            ]
        })
        .collect();
    report.sections.push(
        Section::new("1–2. The demonstration, observed")
            .para(format!(
                "The teacher of seed {} puts the yellow sponge next to the red one. Perception reads \
                 only demo.avi and calibration.json: the hand's trajectory on the table, the key-frames \
                 where it rests (low-pass filter, zero-velocity crossings), and at each key-frame the \
                 objects as superellipses with their colours.",
                opts.seed
            ))
            .figure("trajectory.png", "The hand's trajectory and speed with its key-frames (paper Fig. 2).")
            .table(vec!["motion (frames)".into(), "primitive".into(), "typicality".into()], motions)
            .para("The task read from the observation, written as rules a user can edit:")
            .code(learned.text.clone()),
    );

    // 3. Imitation in new scenes.
    let im = Imitator::load(&rules, &kb)?;
    let spec = task("place_next_to")?;
    let mut imitations = Vec::new();
    let mut rows = Vec::new();
    let mut first_scene: Option<Scene> = None;
    let mut first_stills: Vec<PathBuf> = Vec::new();
    for i in 0..opts.scenes {
        let seed = opts.seed * 1000 + 100 + i as u64;
        let g = generate_scene(seed, 2 + i % 3, Some(spec))?;
        let dir = out.join(format!("imitation-{}", i + 1));
        let sp = spinner(&format!("imitating {LEARNED_TASK} in new scene {} (seed {seed})", i + 1));
        let (o, stills) = imitate_in(&im, LEARNED_TASK, &g.scene, &dir, opts.video)?;
        sp.finish_and_clear();
        println!(
            "3.{} new scene (seed {seed}, {} objects): {}{}",
            i + 1,
            g.scene.objects.len(),
            match (o.can_do(), o.executed(), o.goal_holds()) {
                (true, true, true) => "done, goal holds",
                (true, true, false) => "executed, but the goal does not hold",
                (true, false, _) => "planned, not executed",
                _ => "cannot",
            },
            o.plan()
                .first()
                .map(|_| format!(" — plan {}", o.plan().join(", ")))
                .unwrap_or_default()
        );
        imitations.push((seed, o.goal_holds()));
        rows.push(vec![
            format!("{}", i + 1),
            seed.to_string(),
            g.scene.objects.len().to_string(),
            o.binding().iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", "),
            o.goal_holds().to_string(),
        ]);
        if first_scene.is_none() {
            first_scene = Some(g.scene.clone());
            first_stills = stills;
        }
    }
    let mut sec = Section::new("3. Imitation in new scenes")
        .para(
            "Each new scene has other positions, orientations and distractors. The task's \
             precondition is a query to the crepe engine over the anchored concepts; the best \
             binding's plan is simulated in the conceptual space, its motions are generated from \
             the Action Space between the targets (eq. 7), turned into a PUMA joint trajectory by \
             closed-form IK, checked by FK, and executed on the simulated arm.",
        )
        .table(
            vec![
                "scene".into(),
                "seed".into(),
                "objects".into(),
                "binding".into(),
                "goal holds".into(),
            ],
            rows,
        );
    for (k, f) in first_stills.iter().enumerate() {
        let rel = f.strip_prefix(out).unwrap_or(f).to_path_buf();
        sec = sec.figure(
            rel,
            format!(
                "The arm imitating in new scene 1, still {} of {} (paper Fig. 5).",
                k + 1,
                first_stills.len()
            ),
        );
    }
    report.sections.push(sec);

    // 3b. The same learned task by other arms, in the same new scene: the UR5e and the 7-joint
    // Panda of their URDFs, at their mounts.
    let mut other_arms = Vec::new();
    let seed = opts.seed * 1000 + 200;
    let g = generate_scene(seed, 3, Some(spec))?;
    for (robot, name, how) in [
        ("ur5e", "UR5e", "closed-form IK of its three parallel axes"),
        (
            "panda",
            "Panda",
            "seven joints, numerical IK, the redundancy resolved by the least joint motion \
             along the path and its self-motion away from the joint limits",
        ),
    ] {
        let arm = crate::motor::load_arm(Some(robot), &kb, None, None, None)
            .map_err(crate::imitation::ImitationError::from)?;
        let im_arm = Imitator::load_with_arm(&rules, &kb, arm)?;
        let sp = spinner(&format!("imitating {LEARNED_TASK} with the {name} (seed {seed})"));
        let dir = out.join(format!("imitation-{robot}"));
        let (o, stills) = imitate_in(&im_arm, LEARNED_TASK, &g.scene, &dir, opts.video)?;
        sp.finish_and_clear();
        let status = if o.goal_holds() {
            "done, goal holds".to_string()
        } else {
            o.message().unwrap_or_else(|| "the goal does not hold".into())
        };
        println!("3b. the {name} in a new scene (seed {seed}): {status}");
        other_arms.push((robot, seed, o.goal_holds()));
        let mut sec = Section::new(format!("3b. Another arm: the {name}")).para(format!(
            "The same learned task, planned for a {name} read from its URDF \
             (kb/robots/{robot}.urdf) and placed by kb/robots/{robot}.mount.json: {how}; the \
             same checks, the arm drawn from its chain's link frames. Goal holds: {}.",
            o.goal_holds()
        ));
        for (k, f) in stills.iter().enumerate().filter(|(k, _)| k % 2 == 1) {
            let rel = f.strip_prefix(out).unwrap_or(f).to_path_buf();
            sec = sec
                .figure(rel, format!("The {name} imitating, still {} of {}.", k + 1, stills.len()));
        }
        report.sections.push(sec);
    }

    // 4. A scene where the task cannot be done.
    let second = scene_without_red(opts.seed * 1000 + 500)?;
    let hard_dir = out.join("no-red-sponge");
    let (first_try, _) = imitate_in(&im, LEARNED_TASK, second.scene(), &hard_dir, false)?;
    let refused = !first_try.can_do() && !first_try.executed();
    let said = first_try
        .message()
        .unwrap_or_else(|| cannot_sentence(&im, LEARNED_TASK, second.scene(), None));
    println!("4. a scene without a red sponge: {said}");
    println!("   Show me a demonstration (path to a demo directory), or press Enter to skip:");
    let teach_dir = out.join("second-demonstration");
    crate::world::write_demo_with(&second, &teach_dir, false, crate::world::VideoCodec::H264)?;
    println!("   (the demo answers: {})", teach_dir.display());
    let widened = learn_demo_with(&teach_dir, LEARNED_TASK, &kb, true)?;
    println!(
        "   {} {LEARNED_TASK}: the roles keep what both demonstrations share:",
        if widened.widened { "widened" } else { "learned" }
    );
    for line in widened.text.lines().filter(|l| !l.starts_with('%')) {
        println!("     {line}");
    }
    let im2 = Imitator::load(&rules, &kb)?;
    let (retry, _) =
        imitate_in(&im2, LEARNED_TASK, second.scene(), &out.join("after-teaching"), opts.video)?;
    println!(
        "   tried again: {}",
        if retry.goal_holds() { "done, goal holds" } else { "still cannot" }
    );
    report.sections.push(
        Section::new("4. When the task cannot be done")
            .para(format!("A scene with no red sponge: {said}"))
            .para(
                "Nothing moved. Asked for a demonstration, the demo generated one in that scene \
                 (the teacher puts the yellow sponge next to the orange one); learning the same task \
                 again widens each role to the concepts both demonstrations share.",
            )
            .code(widened.text.clone())
            .para(format!("Tried again in the same scene: goal holds = {}.", retry.goal_holds())),
    );

    // 5. A task of several steps.
    let multistep = multistep::run(opts, &kb, &rules, &mut report.sections)?;

    // 6. The conceptual spaces and the grounding of every symbol used.
    let ps_png = out.join("perceptual_space.png");
    let objs = first_scene.clone().unwrap_or_else(|| demo.scene().clone());
    crate::concepts::perceptual_space_png(&knowledge, &objs.objects, &ps_png)?;
    let mut sec = Section::new("6. The conceptual spaces").figure(
        "perceptual_space.png",
        "The Perceptual Space: colour and shape concepts as convex regions with their member \
         points and prototypes; crosses are the objects of new scene 1 (paper Fig. 3).",
    );
    if let Some(actions) = &knowledge.actions {
        let as_png = out.join("action_space.png");
        crate::concepts::plot_action_space(actions, &as_png)?;
        sec = sec.figure(
            "action_space.png",
            "The Action Space: simple motions as points of the PCA coefficients, clustered into \
             primitives (paper Fig. 4).",
        );
    }
    report.sections.push(sec);
    let mut grounding = Section::new("7. Grounding: every symbol down to points and objects");
    let mut drawn: Vec<(String, String)> = Vec::new();
    for (domain, name) in learned.task.roles.iter().flat_map(|r| r.concepts.iter()) {
        if drawn.contains(&(domain.clone(), name.clone())) {
            continue;
        }
        drawn.push((domain.clone(), name.clone()));
        let f = format!("ground_{name}.png");
        crate::concepts::concept_png(&knowledge, domain, name, &objs.objects, &out.join(&f))?;
        grounding = grounding.figure(
            f,
            format!("{name}: its region in the {domain} domain, the points that formed it, and the objects of new scene 1."),
        );
    }
    report.sections.push(
        grounding
            .para("Each anchored predicate of the learned task, its region's prototype, the points that formed it, and the objects of new scene 1 it holds for (typicality).")
            .table(
                vec!["symbol".into(), "domain".into(), "prototype".into(), "points".into(), "holds for".into()],
                rows_of_grounding(&knowledge, &learned, &objs),
            ),
    );
    let index = report.write(out).map_err(io(out))?;
    let seconds = t0.elapsed().as_secs_f64();
    let done = imitations.iter().filter(|(_, ok)| *ok).count();
    println!(
        "6. {done}/{} new scenes done; impossible scene refused: {refused}; after teaching: {}",
        imitations.len(),
        retry.goal_holds()
    );
    let m = &multistep;
    println!(
        "   several steps: {} of {} steps segmented; {}/{} new scenes sorted step by step \
         ({}/{} steps' goals held); later step refused before moving: {}",
        m.segmented,
        m.demonstrated,
        m.runs.iter().filter(|r| r.goal_holds).count(),
        m.runs.len(),
        m.runs.iter().flat_map(|r| &r.steps).filter(|(_, ok)| *ok).count(),
        m.runs.iter().map(|r| r.steps.len()).sum::<usize>(),
        m.refusal.as_ref().map_or("no scene found".to_string(), |r| {
            match r.failed_step {
                Some(k) if r.nothing_moved => format!("step {k}"),
                _ => "no".to_string(),
            }
        })
    );
    println!("report: {}  ({seconds:.1} s)", index.display());
    Ok(DemoSummary {
        report: index,
        learned: learned.text,
        imitations,
        other_arms,
        refused,
        after_teaching: retry.goal_holds(),
        multistep,
        seconds,
    })
}
