//! Part 5 of `mimesis demo`: a task of several steps (issue 8). The teacher sorts three
//! objects into the bins of their colours; observation segments the video into its steps
//! and writes one composite task; the composite is imitated step by step in new scenes,
//! the camera's image perceived again after each step; and a scene where a later step
//! cannot be done is refused before anything moves, the step and the literal named.

use std::path::Path;

use super::{imitate_in, io, spinner, DemoError, DemoOptions};
use crate::concepts::Knowledge;
use crate::imitation::learn::ObservedPickPlace;
use crate::imitation::observe::{learn_demo_with, Learned};
use crate::imitation::task::{Destination, LearnedTask};
use crate::perception::plot::{trajectory_png_with_steps, StepSpan};
use crate::report::Section;
use crate::scene::{Pose, Scene};
use crate::world::generate::{clear_of, inside_zone};
use crate::world::{generate_task_scene, task, Demo, Difficulty};

/// The name the demo gives the composite task it learns.
pub const LEARNED_COMPOSITE: &str = "sort_colors";

/// The world task the teacher demonstrates in this part, and its step count.
const TEACHER_TASK: (&str, usize) = ("sort_by_color", 3);

/// How one new scene's step-by-step imitation of the composite ended.
#[derive(Debug, Clone, PartialEq)]
pub struct CompositeRun {
    /// The scene's seed (`world::generate_task_scene`).
    pub seed: u64,
    /// Objects in the scene.
    pub objects: usize,
    /// Per step run, in order: the call (e.g. `sort_colors_step2(o2)`) and whether its goal
    /// held on the scene perceived after it.
    pub steps: Vec<(String, bool)>,
    /// The whole composite's goal held (every step run and its goal held).
    pub goal_holds: bool,
}

/// The refusal of the scene where a later step cannot be done.
#[derive(Debug, Clone, PartialEq)]
pub struct CompositeRefusal {
    /// The scene's seed before the object was put in its bin.
    pub seed: u64,
    /// The sentence said.
    pub message: String,
    /// The step that cannot be done (from 1), when a step was named.
    pub failed_step: Option<usize>,
    /// The precondition literal that fails, when named.
    pub literal: Option<String>,
    /// Nothing was planned for execution and nothing moved.
    pub nothing_moved: bool,
}

/// What part 5 did.
#[derive(Debug, Clone)]
pub struct MultiStepSummary {
    /// Steps the teacher did (the world's truth; observation never reads it).
    pub demonstrated: usize,
    /// Steps observation segmented the video into.
    pub segmented: usize,
    /// The composite's rules as written to `KB/tasks/sort_colors.rules`.
    pub text: String,
    /// Per new scene, the step-by-step imitation.
    pub runs: Vec<CompositeRun>,
    /// The refused scene (`None`: no seed of the search had a scene for it).
    pub refusal: Option<CompositeRefusal>,
}

/// A step as text: `ps3 → red_bin`, `ps2 → next to ps1`, `ps1 → (0.52, 0.40)`.
fn step_text(s: &ObservedPickPlace) -> String {
    let to = match (&s.zone, &s.reference) {
        (Some(z), _) => z.clone(),
        (None, Some((r, _))) => format!("next to {r}"),
        (None, None) => format!("({:.2}, {:.2})", s.final_object.pose.x, s.final_object.pose.y),
    };
    format!("{} → {to}", s.object)
}

/// The rules without comments, one statement a line (a statement ends with a `.`), so that a
/// composite of three steps reads in a few lines on a terminal.
fn one_line_statements(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('%')) {
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(line);
        if line.ends_with('.') {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The objects of `scene` that fall in every concept of role `r` of `task`.
fn candidates<'a>(
    k: &Knowledge,
    task: &LearnedTask,
    r: usize,
    scene: &'a Scene,
) -> Vec<&'a crate::scene::SceneObject> {
    scene
        .objects
        .iter()
        .filter(|o| {
            task.roles[r]
                .concepts
                .iter()
                .all(|(d, n)| k.object_membership(d, n, o).map(|m| m.member).unwrap_or(false))
        })
        .collect()
}

/// A scene where the composite's last zone step cannot be done: the first scene from seed
/// `from` (a new `sort_by_color` scene of 3 steps) in which every role has exactly one object
/// that fits it, with the object of that step already lying in its zone (moved to the zone's
/// centre, turned as the zone, wholly inside it and clear of the others). As taught, a step
/// into a zone asks that its object is not in it yet: the step is refused on the scene
/// predicted after the steps before it. Returns the seed, the scene, the step (from 1) and
/// the object moved; `None` when the task has no zone step after its first, or no seed of
/// 200 gives such a scene.
fn scene_with_a_step_done(
    k: &Knowledge,
    learned: &LearnedTask,
    from: u64,
) -> Result<Option<(u64, Scene, usize, String)>, DemoError> {
    let Some((si, zone)) =
        learned.steps.iter().enumerate().skip(1).rev().find_map(|(i, s)| match &s.placement {
            Destination::Zone { zone } => Some((i, zone.clone())),
            _ => None,
        })
    else {
        return Ok(None);
    };
    let spec = task(TEACHER_TASK.0)?;
    for seed in from..from + 200 {
        let g = generate_task_scene(seed, 2 + (seed % 3) as usize, Some((spec, TEACHER_TASK.1)))?;
        let mut scene = g.scene;
        let Some(z) = scene.zones.iter().find(|z| z.id == zone).cloned() else { continue };
        let mut chosen: Vec<String> = Vec::new();
        let unique = (0..learned.roles.len()).all(|r| {
            let c = candidates(k, learned, r, &scene);
            if c.len() == 1 && !chosen.contains(&c[0].id) {
                chosen.push(c[0].id.clone());
                true
            } else {
                false
            }
        });
        if !unique {
            continue;
        }
        let id = chosen[learned.steps[si].object].clone();
        let Some(i) = scene.objects.iter().position(|o| o.id == id) else { continue };
        let mut o = scene.objects[i].clone();
        o.pose = Pose { x: z.x, y: z.y, theta: z.theta };
        let s = o.superellipse();
        let clear = scene
            .objects
            .iter()
            .filter(|q| q.id != id)
            .all(|q| clear_of(&s, &q.superellipse(), 0.01));
        if inside_zone(&s, &z, 0.005) && clear {
            scene.objects[i] = o;
            return Ok(Some((seed, scene, si + 1, id)));
        }
    }
    Ok(None)
}

/// Runs part 5, pushing its report section; prints its lines on stdout.
pub(super) fn run(
    opts: &DemoOptions,
    kb: &Path,
    rules: &Path,
    sections: &mut Vec<Section>,
) -> Result<MultiStepSummary, DemoError> {
    let out = &opts.out;
    let dir = out.join("multistep");
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;

    // The teacher sorts three objects into their bins.
    let (world_task, n_steps) = TEACHER_TASK;
    let sp = spinner("the teacher demonstrates a task of 3 steps: three objects into their bins");
    let demo = Demo::new_with_steps(world_task, opts.seed, Difficulty::Normal, n_steps)?;
    let demo_dir = dir.join("demonstration");
    crate::world::write_demo_with(&demo, &demo_dir, false, crate::world::VideoCodec::H264)?;
    sp.finish_and_clear();
    println!(
        "5. a task of several steps: the teacher sorts {n_steps} objects into the bins of their \
         colours ({}, {} frames, {} objects)",
        demo_dir.join("demo.avi").display(),
        demo.frames(),
        demo.scene().objects.len()
    );

    // Observation segments it and writes one composite.
    let learned: Learned = learn_demo_with(&demo_dir, LEARNED_COMPOSITE, kb, true)?;
    println!(
        "   observed {} key-frames; segmented into {} step{}:",
        learned.observation.keyframes.len(),
        learned.observed.len(),
        if learned.observed.len() == 1 { "" } else { "s" }
    );
    let mut spans = Vec::new();
    let mut seg_rows = Vec::new();
    for (i, s) in learned.observed.iter().enumerate() {
        let what = step_text(s);
        println!("     step {}: {what} (frames {}–{})", i + 1, s.from, s.to);
        spans.push(StepSpan { from: s.from, to: s.to, label: format!("{}: {what}", i + 1) });
        seg_rows.push(vec![
            (i + 1).to_string(),
            s.object.clone(),
            match (&s.zone, &s.reference) {
                (Some(z), _) => format!("into {z}"),
                (None, Some((r, _))) => format!("next to {r}"),
                (None, None) => "absolute".into(),
            },
            format!("{}–{}", s.from, s.to),
        ]);
    }
    println!("   learned {LEARNED_COMPOSITE} → {}:", learned.path.display());
    for line in one_line_statements(&learned.text) {
        println!("     {line}");
    }
    let png = dir.join("trajectory_steps.png");
    trajectory_png_with_steps(&learned.observation, &spans, &png)?;

    // Imitation, step by step, in new scenes.
    let im = crate::imitation::Imitator::load(rules, kb)?;
    let spec = task(world_task)?;
    let mut runs = Vec::new();
    let mut step_rows = Vec::new();
    let mut stills = Vec::new();
    for i in 0..opts.composite_scenes {
        let seed = opts.seed * 1000 + 700 + i as u64;
        let g = generate_task_scene(seed, 2 + i % 3, Some((spec, n_steps)))?;
        let sdir = dir.join(format!("imitation-{}", i + 1));
        let sp = spinner(&format!(
            "imitating {LEARNED_COMPOSITE} step by step in new scene {} (seed {seed})",
            i + 1
        ));
        // The video of the first scene only: the others add time, not understanding.
        let (o, st) = imitate_in(&im, LEARNED_COMPOSITE, &g.scene, &sdir, opts.video && i == 0)?;
        sp.finish_and_clear();
        if i == 0 {
            stills = st;
        }
        let steps: Vec<(String, bool)> =
            o.subtasks().iter().map(|s| (s.call.clone(), s.goal_holds())).collect();
        let held = steps.iter().filter(|(_, ok)| *ok).count();
        let why = o.message().map(|m| format!(" — {m}")).unwrap_or_default();
        println!(
            "5.{} new scene (seed {seed}, {} objects), step by step, looking after each: {held}/{} \
             steps' goals hold{}",
            i + 1,
            g.scene.objects.len(),
            learned.task.steps.len(),
            if o.goal_holds() { String::new() } else { why }
        );
        for s in o.subtasks() {
            let target = s
                .steps
                .iter()
                .map(|p| match &p.zone {
                    Some(z) => format!("{} → {z}", p.object),
                    None => format!("{} → ({:.3}, {:.3})", p.object, p.target.x, p.target.y),
                })
                .collect::<Vec<_>>()
                .join(", ");
            step_rows.push(vec![
                (i + 1).to_string(),
                seed.to_string(),
                s.index.to_string(),
                s.call.clone(),
                target,
                if s.replanned { "yes".into() } else { "no".into() },
                s.goal_holds().to_string(),
            ]);
        }
        runs.push(CompositeRun {
            seed,
            objects: g.scene.objects.len(),
            steps,
            goal_holds: o.goal_holds(),
        });
    }

    // A scene where a later step cannot be done.
    let knowledge = Knowledge::load(kb)?;
    let found = scene_with_a_step_done(&knowledge, &learned.task, opts.seed * 1000 + 900)?;
    let mut refusal = None;
    let mut refusal_para = String::from(
        "No scene of the search had every role filled by one object only: the refusal was not shown.",
    );
    if let Some((seed, scene, step, object)) = found {
        let role = learned.task.steps[step - 1].object;
        let what = learned.task.roles[role]
            .concepts
            .iter()
            .map(|(_, n)| n.as_str())
            .collect::<Vec<_>>()
            .join(" ∧ ");
        let zone = match &learned.task.steps[step - 1].placement {
            Destination::Zone { zone } => zone.clone(),
            _ => String::new(),
        };
        let rdir = dir.join("step-already-done");
        std::fs::create_dir_all(&rdir).map_err(io(&rdir))?;
        scene.save(&rdir.join("scene.json")).map_err(io(&rdir))?;
        let run = crate::world::sim::imitate_in_sim(&im, LEARNED_COMPOSITE, &scene, &rdir, false)
            .map_err(DemoError::Run)?;
        let failed = run.outcome.cannot_reason().and_then(|c| c.failed_step());
        let message = run.outcome.message().unwrap_or_else(|| "it was done".to_string());
        let nothing_moved = !run.outcome.can_do() && !run.outcome.executed() && run.plan.is_none();
        println!(
            "5.{} a scene where {object} ({what}) already lies in {zone} (seed {seed}): {message}",
            opts.composite_scenes + 1
        );
        println!(
            "   {}",
            if nothing_moved { "nothing moved" } else { "it was NOT refused before moving" }
        );
        refusal_para = format!(
            "A new scene (seed {seed}) where {object} ({what}) already lies in {zone}. As \
             taught, step {step} puts an object into {zone} that is not in it yet. The composite's \
             own precondition holds (every role is filled), so each step is checked in turn on the \
             scene the conceptual simulation predicts after the steps before it — and before \
             anything moves: {message}"
        );
        refusal = Some(CompositeRefusal {
            seed,
            message,
            failed_step: failed.map(|f| f.index),
            literal: failed.and_then(|f| f.literal().map(String::from)),
            nothing_moved,
        });
    }

    // One section per stage: a section holds one table, and its paragraphs come first.
    sections.push(
        Section::new("5. A task of several steps, observed and segmented")
            .para(format!(
                "The teacher of seed {} sorts {n_steps} objects into the bins of their colours. \
                 Observation cuts the video into its simple tasks — a step is a run of key-frame \
                 intervals in which the same object moves, the hand near it — and reads each \
                 step's placement on the scene it left behind: into a zone, next to an object, \
                 or absolute. The demonstration is written as one composite task (below): one \
                 sub-task per step, and the composite calling them in order.",
                opts.seed
            ))
            .code(learned.text.clone())
            .table(vec!["step".into(), "object".into(), "placed".into(), "frames".into()], seg_rows)
            .figure(
                "multistep/trajectory_steps.png",
                "The hand's trajectory with its key-frames and, shaded, the steps segmented from \
                 it (frames from the rest before each reach to its release).",
            ),
    );
    let mut sec = Section::new("5.1 The composite imitated step by step in new scenes")
        .para(
            "Each step's trajectory runs on the simulated arm, then the camera's image of the \
             table is perceived again (pixels only), the step's goal judged on what is seen, and \
             the remaining steps planned again from it.",
        )
        .table(
            vec![
                "scene".into(),
                "seed".into(),
                "step".into(),
                "call".into(),
                "object → target".into(),
                "replanned".into(),
                "goal holds (seen)".into(),
            ],
            step_rows,
        );
    let n = stills.len();
    for (k, f) in stills.iter().enumerate().filter(|(k, _)| *k == 0 || *k == n / 2 || *k + 1 == n) {
        let rel = f.strip_prefix(out).unwrap_or(f).to_path_buf();
        sec = sec.figure(rel, format!("The arm sorting in new scene 1, still {} of {n}.", k + 1));
    }
    sections.push(sec);
    sections.push(Section::new("5.2 When a later step cannot be done").para(refusal_para));
    Ok(MultiStepSummary {
        demonstrated: demo.step_truths().len(),
        segmented: learned.observed.len(),
        text: learned.text,
        runs,
        refusal,
    })
}
