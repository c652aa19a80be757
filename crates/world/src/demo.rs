//! A whole demonstration: the scene, the teacher's plan, and the ground truth of `truth.json`
//! (docs/formats.md, with extensions). No pixels here: see `world::render` for the video.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::camera::Camera;
use crate::generate::{
    continue_row, generate_task_scene, inside_zone, line_up_candidates, next_to_candidates,
    GeneratedScene, ObjectClass, LINE_UP_CLEARANCE, NEXT_TO_GAP_MAX,
};
use crate::hand::{HandLook, HandPose};
use crate::task::{task, Goal, TaskSpec};
use crate::teacher::{Demonstration, Phase, Piece, Plan, RestKind, Style};
use crate::{Difficulty, WorldError, FPS};
use mimesis_core::geom::{angle_diff_mod, wrap_angle, Superellipse};
use mimesis_core::scene::{
    Calibration, Hsv, Pose, Scene, SceneObject, Shape, Zone, SCHEMA_VERSION,
};

// truth.json's `hand` and `objects_at_keyframes` entries are those of an observation (the
// formats share these keys, so truth and perception compare field by field).
pub use mimesis_perception::{HandSample, KeyframeObjects};

/// A rest of the planned hand speed (extension of truth.json).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RestTruth {
    /// First frame.
    pub from: usize,
    /// Last frame (inclusive; equal to `from` for a stop of zero length).
    pub to: usize,
    /// `start`, `grasp`, `release`, `stop` or `end`.
    pub kind: RestKind,
    /// Its key-frame (the middle frame).
    pub keyframe: usize,
}

/// A labelled simple motion between two rests (extension of truth.json).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MotionTruth {
    /// First frame (the last frame of the rest before; planned speed zero).
    pub from: usize,
    /// Last frame (the first frame of the rest after; planned speed zero).
    pub to: usize,
    /// Label in the teacher's view (`move_forward`, `move_back`, `move_left`, `move_right`).
    pub label: String,
    /// `reach`, `transfer` or `withdraw`.
    pub phase: Phase,
}

/// One step of a demonstration in `truth.json` (`steps`): a reach–grasp–transfer–release.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepTruth {
    /// Key-frame of the rest before the step's reach: the start rest, or the previous step's
    /// release.
    pub from: usize,
    /// Key-frame of the step's release.
    pub to: usize,
    /// Id of the moved object (`oN`).
    pub object: String,
    /// Id of the object the placement is relative to, or `null`.
    pub reference: Option<String>,
    /// Id of the zone the object is put into, or `null`.
    pub zone: Option<String>,
    /// The pose the teacher aimed the object at (metres, radians, table frame), before the
    /// teacher's placement error (≤ 3 mm, ≤ 0.03 rad) and the tremor at the release.
    pub target: Pose,
}

/// `truth.json`: the fields of docs/formats.md first, then extensions.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Truth {
    /// Schema version (1).
    pub version: u32,
    /// Frames per second.
    pub fps: u32,
    /// Number of frames.
    pub frames: usize,
    /// The task's name.
    pub task: String,
    /// The hand at every frame (the actual pose, tremor included).
    pub hand: Vec<HandSample>,
    /// Key-frames: the middle frame of each rest of the planned hand speed.
    pub keyframes: Vec<usize>,
    /// The objects at each key-frame.
    pub objects_at_keyframes: Vec<KeyframeObjects>,
    /// The scene at the last frame.
    pub final_scene: Scene,
    /// Extension: the seed.
    pub seed: u64,
    /// Extension: the difficulty the video was rendered at.
    pub difficulty: String,
    /// Extension: task role → object id.
    pub roles: BTreeMap<String, String>,
    /// Extension: the catalog classes of every object.
    pub classes: Vec<ObjectClass>,
    /// Extension: the id of the moved object (of the first step).
    pub moved: String,
    /// Extension: the pose the teacher aimed the moved object at (of the first step; before
    /// the teacher's own placement error of ≤ 3 mm and ≤ 0.03 rad).
    pub target: Pose,
    /// Extension: the steps, in time order (one for single-step tasks).
    #[serde(default)]
    pub steps: Vec<StepTruth>,
    /// Extension: the rests of the plan.
    pub rests: Vec<RestTruth>,
    /// Extension: the labelled simple motions.
    pub motions: Vec<MotionTruth>,
    /// Extension: the planned hand speed at every frame, metres per second.
    pub planned_speed: Vec<f64>,
    /// Extension: static non-object distractors drawn on the table (hard difficulty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub distractors: Vec<SceneObject>,
}

/// The near-skin-coloured static distractor of the hard difficulty for `seed`: an elongated
/// wooden-looking block in the strip in front of the object area (y ≈ 0.07 m), clear of the
/// fiducials. Not an object of the scene.
pub fn hard_distractor(seed: u64) -> SceneObject {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(5);
    let x = if rng.gen_bool(0.5) { rng.gen_range(0.25..0.38) } else { rng.gen_range(0.82..0.95) };
    SceneObject {
        id: "d1".into(),
        shape: Shape { a: rng.gen_range(0.06..0.08), b: rng.gen_range(0.016..0.022), m: 4.0 },
        pose: Pose { x, y: rng.gen_range(0.065..0.075), theta: rng.gen_range(-0.12..0.12) },
        color: Hsv {
            h: rng.gen_range(24.0..30.0),
            s: rng.gen_range(0.33..0.45),
            v: rng.gen_range(0.62..0.74),
        },
    }
}

/// Writes `DIR/calibration.json` (of `camera`, with the scene's zones: they belong to the
/// setup) and `DIR/scene.json`, creating `DIR`; returns the two paths.
pub fn write_scene_json_files(
    dir: &Path,
    camera: &Camera,
    scene: &Scene,
) -> Result<[PathBuf; 2], WorldError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| WorldError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let calib = dir.join("calibration.json");
    let calibration = Calibration { zones: scene.zones.clone(), ..camera.calibration() };
    calibration.save(&calib).map_err(io(&calib))?;
    let sc = dir.join("scene.json");
    scene.save(&sc).map_err(io(&sc))?;
    Ok([calib, sc])
}

/// One step of a demonstration as the teacher planned it: which object moves, relative to
/// which object or into which zone, and the pose it is aimed at.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedStep {
    /// Index of the moved object in the initial scene.
    pub moved: usize,
    /// Index of the reference object (placements next to an object), if any.
    pub reference: Option<usize>,
    /// The zone the object is put into (`sort_by_color`), if any.
    pub zone: Option<Zone>,
    /// The pose the teacher aimed the object at (metres, radians, table frame; before the
    /// teacher's placement error of ≤ 3 mm and ≤ 0.03 rad, and the tremor at the release).
    pub target: Pose,
}

/// A demonstration of a task by the teacher of a seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Demo {
    /// The task.
    pub task: &'static TaskSpec,
    /// The seed (scene, teacher and pixels all follow from it).
    pub seed: u64,
    /// The difficulty of the pixels.
    pub difficulty: Difficulty,
    /// The initial scene with its classes, roles and zones.
    pub generated: GeneratedScene,
    /// The teacher's style.
    pub style: Style,
    /// The teacher's plan and the carried objects.
    pub demonstration: Demonstration,
    /// The steps, in time order (one for `place_next_to` and `place_at`).
    pub steps: Vec<PlannedStep>,
    /// The camera.
    pub camera: Camera,
}

/// The teacher's choice among spots for `obj` (candidate poses): the spot that is near and
/// needs the least turn of the wrist (most of the time), else any.
fn pick_spot(
    style: &Style,
    rng: &mut ChaCha8Rng,
    obj: &SceneObject,
    mut c: Vec<Pose>,
) -> Option<Pose> {
    let o = obj.pose;
    let period = obj.superellipse().symmetry_period();
    let cost = |p: &Pose| {
        let turn = style.natural_theta(p.x, p.y) - style.natural_theta(o.x, o.y);
        let dev = period.map_or(0.0, |period| angle_diff_mod(p.theta, o.theta + turn, period));
        (p.x - o.x).hypot(p.y - o.y) + 0.08 * dev
    };
    c.sort_by(|a, b| cost(a).total_cmp(&cost(b)));
    if rng.gen_bool(0.7) {
        c.first().copied()
    } else {
        c.choose(rng).copied()
    }
}

/// Where the teacher puts `obj` in zone `z`: near the zone's centre (± 1.2 cm), turned as the
/// hand brings it without an extra turn of the wrist when it then lies wholly inside the zone
/// (5 mm from the tape), else aligned with the zone's sides (then 3 mm).
fn zone_spot(style: &Style, rng: &mut ChaCha8Rng, obj: &SceneObject, z: &Zone) -> Option<Pose> {
    let x = z.x + rng.gen_range(-0.012..0.012);
    let y = z.y + rng.gen_range(-0.012..0.012);
    let o = obj.pose;
    let natural = o.theta + style.natural_theta(x, y) - style.natural_theta(o.x, o.y);
    let fits = |theta: f64, margin: f64| {
        let s = Superellipse { x, y, theta, ..obj.superellipse() };
        inside_zone(&s, z, margin)
    };
    let half = std::f64::consts::FRAC_PI_2;
    [(natural, 0.005), (z.theta, 0.003), (z.theta + half, 0.003)]
        .into_iter()
        .find(|&(t, m)| fits(t, m))
        .map(|(theta, _)| Pose { x, y, theta: wrap_angle(theta) })
}

/// The number of distractors of the demo scene of `seed` (2–4, the first draw of the demo's
/// ChaCha8 stream 3).
pub fn distractors_for_seed(seed: u64) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(3);
    rng.gen_range(2..=4)
}

/// Why the teacher cannot do a step.
fn no_spot(objects: &[SceneObject], reason: crate::PlaceProblem) -> WorldError {
    WorldError::CannotPlace { requested: objects.len(), reason }
}

impl Demo {
    /// Plans the demonstration of `task_name` by the teacher of `seed` in a scene of `seed`:
    /// the task's objects plus 2–4 distractors, with the step count of the seed
    /// ([`TaskSpec::steps_for_seed`]: fixed but for `sort_by_color`, 2–4).
    pub fn new(task_name: &str, seed: u64, difficulty: Difficulty) -> Result<Demo, WorldError> {
        let task = task(task_name)?;
        Demo::new_with_steps(task_name, seed, difficulty, task.steps_for_seed(seed))
    }

    /// Plans the demonstration of `task_name` in `steps` steps by the teacher of `seed` (e.g.
    /// a 3-step `sort_by_color`); an error when the task cannot have that many steps
    /// ([`TaskSpec::check_steps`]).
    pub fn new_with_steps(
        task_name: &str,
        seed: u64,
        difficulty: Difficulty,
        steps: usize,
    ) -> Result<Demo, WorldError> {
        let task = task(task_name)?;
        task.check_steps(steps)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(3);
        let distractors = rng.gen_range(2..=4);
        debug_assert_eq!(distractors, distractors_for_seed(seed));
        let generated = generate_task_scene(seed, distractors, Some((task, steps)))?;
        let style = Style::of_seed(seed);
        let objects = &generated.scene.objects;
        let specs = task.step_specs(steps);
        let index = |role: &str| generated.role_index(role).expect("the scene fills every role");
        let plan_steps: Vec<(usize, Option<usize>, Option<Zone>)> = specs
            .iter()
            .map(|s| {
                let zone = s.zone.as_ref().map(|id| {
                    generated.scene.zones.iter().find(|z| &z.id == id).cloned().expect("zone")
                });
                (index(s.moved), s.reference.map(index), zone)
            })
            .collect();
        let mut targets: Vec<Pose> = Vec::with_capacity(steps);
        let target_of = |k: usize, now: &[SceneObject], rng: &mut ChaCha8Rng| {
            let (moved, reference, zone) = &plan_steps[k];
            let (moved, obj) = (*moved, &now[*moved]);
            // Every object but the moved one and the reference blocks a spot.
            let others = |skip: &[usize]| -> Vec<&SceneObject> {
                now.iter().enumerate().filter(|(i, _)| !skip.contains(i)).map(|(_, o)| o).collect()
            };
            let target = match (task.goal, k) {
                (Goal::At(p), _) => p,
                (Goal::NextTo, _) => {
                    let r = reference.expect("place_next_to has a Ref");
                    let others = others(&[moved, r]);
                    // Parallel or crosswise to the reference, whichever side.
                    let rt = now[r].pose.theta;
                    let orient = [rt, rt + std::f64::consts::FRAC_PI_2];
                    let mut c = next_to_candidates(obj, &now[r], &others, style.place_gap, &orient);
                    if c.is_empty() {
                        c = next_to_candidates(obj, &now[r], &others, NEXT_TO_GAP_MAX, &orient);
                    }
                    pick_spot(&style, rng, obj, c)
                        .ok_or_else(|| no_spot(now, crate::PlaceProblem::NextTo))?
                }
                (Goal::LineUp, 0) => {
                    let (a, c) = (reference.expect("line_up's B has a reference"), plan_steps[1].0);
                    let others = others(&[moved, a, c]);
                    let mut cand = line_up_candidates(
                        &now[a],
                        obj,
                        &now[c],
                        &others,
                        style.place_gap,
                        LINE_UP_CLEARANCE,
                    );
                    if cand.is_empty() {
                        cand = line_up_candidates(
                            &now[a],
                            obj,
                            &now[c],
                            &others,
                            NEXT_TO_GAP_MAX,
                            LINE_UP_CLEARANCE,
                        );
                    }
                    pick_spot(&style, rng, obj, cand)
                        .ok_or_else(|| no_spot(now, crate::PlaceProblem::RowStart))?
                }
                (Goal::LineUp, _) => {
                    let b = reference.expect("line_up's C has a reference");
                    let a = plan_steps[0].1.expect("line_up's B has a reference");
                    let around = others(&[moved]);
                    continue_row(obj, &now[a], &now[b], &around, style.place_gap, 0.0)
                        .or_else(|| {
                            continue_row(obj, &now[a], &now[b], &around, NEXT_TO_GAP_MAX, 0.0)
                        })
                        .ok_or_else(|| no_spot(now, crate::PlaceProblem::RowNext))?
                }
                (Goal::SortByColor, _) => {
                    let z = zone.as_ref().expect("sort_by_color steps have a zone");
                    zone_spot(&style, rng, obj, z).ok_or_else(|| {
                        no_spot(
                            now,
                            crate::PlaceProblem::Zone {
                                object: obj.id.clone(),
                                zone: z.id.clone(),
                            },
                        )
                    })?
                }
            };
            targets.push(target);
            Ok::<_, WorldError>((moved, target))
        };
        let demonstration = Demonstration::plan_steps(&style, &mut rng, objects, steps, target_of)?;
        let steps = plan_steps
            .into_iter()
            .zip(targets)
            .map(|((moved, reference, zone), target)| PlannedStep {
                moved,
                reference,
                zone,
                target,
            })
            .collect();
        Ok(Demo {
            task,
            seed,
            difficulty,
            generated,
            style,
            demonstration,
            steps,
            camera: Camera::standard(),
        })
    }

    /// The initial scene.
    pub fn scene(&self) -> &Scene {
        &self.generated.scene
    }

    /// The teacher's plan.
    pub fn plan(&self) -> &Plan {
        &self.demonstration.plan
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.demonstration.plan.frames
    }

    /// How the teacher's hand looks.
    pub fn look(&self) -> HandLook {
        self.style.look
    }

    /// The same demonstration by a teacher whose sleeve has colour `sleeve` instead of the
    /// seed's (≈ 220°, 0.35, 0.30): a real teacher's sleeve may be of any colour. The scene, the
    /// motion and the skin stay the seed's, and so does the truth.
    pub fn with_sleeve(mut self, sleeve: Hsv) -> Demo {
        self.style.look.sleeve = sleeve;
        self
    }

    /// The actual hand pose at frame time `f` (fractional frames allowed, for motion blur).
    pub fn hand_at(&self, f: f64) -> HandPose {
        self.demonstration.plan.actual(f)
    }

    /// The objects at frame time `f`.
    pub fn objects_at(&self, f: f64) -> Vec<SceneObject> {
        self.demonstration.objects_at(&self.generated.scene.objects, f)
    }

    /// The key-frames of the plan.
    pub fn keyframes(&self) -> Vec<usize> {
        self.demonstration.plan.keyframes()
    }

    /// The scene at the last frame.
    pub fn final_scene(&self) -> Scene {
        Scene {
            objects: self.objects_at((self.frames() - 1) as f64),
            ..self.generated.scene.clone()
        }
    }

    /// The ground truth of `truth.json`.
    pub fn truth(&self) -> Truth {
        let plan = self.plan();
        let h = self.camera.table_to_image();
        let hand = (0..self.frames())
            .map(|k| {
                let p = self.hand_at(k as f64);
                let visible = h.apply([p.x, p.y]).is_some_and(|q| self.camera.in_image(q));
                HandSample { frame: k, x: p.x, y: p.y, theta: p.theta, visible }
            })
            .collect();
        let keyframes = self.keyframes();
        let objects_at_keyframes = keyframes
            .iter()
            .map(|&k| KeyframeObjects { frame: k, objects: self.objects_at(k as f64) })
            .collect();
        let rests = plan
            .rests()
            .map(|(s, e, kind)| RestTruth { from: s, to: e, kind, keyframe: s + (e - s) / 2 })
            .collect();
        let motions = plan
            .pieces
            .iter()
            .filter_map(|p| match p {
                Piece::Move { start, end, label, phase, .. } => Some(MotionTruth {
                    from: *start,
                    to: *end,
                    label: label.to_string(),
                    phase: *phase,
                }),
                _ => None,
            })
            .collect();
        let g = &self.generated;
        Truth {
            version: SCHEMA_VERSION,
            fps: FPS,
            frames: self.frames(),
            task: self.task.name.to_string(),
            hand,
            keyframes,
            objects_at_keyframes,
            final_scene: self.final_scene(),
            seed: self.seed,
            difficulty: self.difficulty.name().to_string(),
            roles: g.roles.iter().cloned().collect(),
            classes: g.classes.clone(),
            moved: g.scene.objects[self.steps[0].moved].id.clone(),
            target: self.steps[0].target,
            steps: self.step_truths(),
            rests,
            motions,
            planned_speed: (0..self.frames()).map(|k| plan.planned_speed(k)).collect(),
            distractors: if self.difficulty == Difficulty::Hard {
                vec![hard_distractor(self.seed)]
            } else {
                vec![]
            },
        }
    }

    /// The steps as `truth.json` gives them.
    pub fn step_truths(&self) -> Vec<StepTruth> {
        let ids = &self.generated.scene.objects;
        self.steps
            .iter()
            .zip(&self.demonstration.steps)
            .map(|(p, c)| StepTruth {
                from: c.from_frame,
                to: c.release_frame,
                object: ids[p.moved].id.clone(),
                reference: p.reference.map(|r| ids[r].id.clone()),
                zone: p.zone.as_ref().map(|z| z.id.clone()),
                target: p.target,
            })
            .collect()
    }

    /// `truth.json` as text (pretty JSON; the same bytes for the same seed).
    pub fn truth_json(&self) -> String {
        serde_json::to_string_pretty(&self.truth()).expect("truth always serialises")
    }

    /// Writes `DIR/calibration.json`, `DIR/scene.json` (the initial scene) and
    /// `DIR/truth.json` (creating `DIR`): everything of a demo but the video, without OpenCV.
    /// Returns the three paths in that order.
    pub fn write_json_files(&self, dir: &Path) -> Result<[PathBuf; 3], WorldError> {
        let [calib, scene] = write_scene_json_files(dir, &self.camera, self.scene())?;
        let truth = dir.join("truth.json");
        mimesis_core::kb::write_atomic(&truth, self.truth_json().as_bytes())
            .map_err(|source| WorldError::Io { path: truth.clone(), source })?;
        Ok([calib, scene, truth])
    }

    /// Whether the rest of this kind is present (e.g. direction-change stops).
    pub fn has_rest(&self, kind: RestKind) -> bool {
        self.plan().rests().any(|r| r.2 == kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mimesis_core::scene::Strictness;
    use std::path::Path;

    #[test]
    fn keyframes_are_middles_of_zero_speed_runs() {
        for seed in 0..12 {
            let d = Demo::new("place_next_to", seed, Difficulty::Normal).unwrap();
            let t = d.truth();
            let mut runs = Vec::new();
            let mut k = 0;
            while k < t.frames {
                if t.planned_speed[k] == 0.0 {
                    let s = k;
                    while k + 1 < t.frames && t.planned_speed[k + 1] == 0.0 {
                        k += 1;
                    }
                    runs.push(s + (k - s) / 2);
                }
                k += 1;
            }
            assert_eq!(runs, t.keyframes, "seed {seed}");
            assert!(t.planned_speed.iter().all(|v| v.is_finite() && *v >= 0.0));
            assert!(t.keyframes.len() >= 4);
        }
    }

    #[test]
    fn object_ends_next_to_the_reference() {
        for seed in 0..15 {
            let d = Demo::new("place_next_to", seed, Difficulty::Normal).unwrap();
            let f = d.final_scene();
            f.validate(Path::new("final"), Strictness::Physical).unwrap();
            let o = f.object(d.generated.role("Obj").unwrap()).unwrap();
            let r = f.object(d.generated.role("Ref").unwrap()).unwrap();
            let gap = o.superellipse().gap(&r.superellipse());
            assert!(gap > 0.005 && gap < 0.04, "seed {seed}: gap {gap}");
            let start = d.scene().object(&o.id).unwrap();
            assert!((start.pose.x - o.pose.x).hypot(start.pose.y - o.pose.y) > 0.05);
            for other in f.objects.iter().filter(|p| p.id != o.id) {
                assert_eq!(
                    d.scene().object(&other.id).unwrap(),
                    other,
                    "only the moved object moves"
                );
            }
        }
    }

    #[test]
    fn place_at_reaches_its_pose() {
        for seed in 0..20 {
            let d = Demo::new("place_at", seed, Difficulty::Normal).unwrap();
            let f = d.final_scene();
            let o = f.object("o1").unwrap();
            let g = crate::task::PLACE_AT_POSE;
            assert!((o.pose.x - g.x).hypot(o.pose.y - g.y) < 0.01, "seed {seed}");
            let dth =
                mimesis_core::geom::angle_diff_mod(o.pose.theta, g.theta, std::f64::consts::PI);
            assert!(dth < 0.06, "seed {seed} {dth}");
        }
    }

    #[test]
    fn truth_is_deterministic_and_round_trips() {
        let a = Demo::new("place_next_to", 4, Difficulty::Hard).unwrap().truth_json();
        let b = Demo::new("place_next_to", 4, Difficulty::Hard).unwrap().truth_json();
        assert_eq!(a, b);
        let t: Truth = serde_json::from_str(&a).unwrap();
        assert_eq!(
            t.keyframes,
            Demo::new("place_next_to", 4, Difficulty::Hard).unwrap().keyframes()
        );
        assert_eq!(t.distractors.len(), 1);
        assert!(matches!(
            Demo::new("juggle", 1, Difficulty::Easy),
            Err(WorldError::UnknownTask { .. })
        ));
    }
}

#[cfg(test)]
mod style_tests {
    use super::*;

    #[test]
    fn some_teachers_stop_where_the_motion_turns_and_pauses_vary() {
        let demos: Vec<Demo> =
            (0..16).map(|s| Demo::new("place_next_to", s, Difficulty::Normal).unwrap()).collect();
        let stops: Vec<(usize, usize)> = demos
            .iter()
            .flat_map(|d| {
                d.plan()
                    .rests()
                    .filter(|r| r.2 == RestKind::Stop)
                    .map(|r| (r.0, r.1))
                    .collect::<Vec<_>>()
            })
            .collect();
        assert!(!stops.is_empty(), "no teacher stopped at a turn");
        let grasp_len: Vec<usize> = demos
            .iter()
            .map(|d| d.plan().rests().find(|r| r.2 == RestKind::Grasp).map(|r| r.1 - r.0).unwrap())
            .collect();
        let (lo, hi) = (grasp_len.iter().min().unwrap(), grasp_len.iter().max().unwrap());
        assert!(hi - lo >= 8, "grasp pauses should vary between teachers: {grasp_len:?}");
        let frames: Vec<usize> = demos.iter().map(|d| d.frames()).collect();
        assert!(frames.iter().all(|f| (90..=450).contains(f)), "{frames:?}");
    }
}

#[cfg(test)]
mod carry_tests {
    use super::*;
    use mimesis_core::geom::wrap_angle;

    #[test]
    fn the_grasped_object_moves_and_turns_with_the_hand_only_between_grasp_and_release() {
        for seed in [1, 5, 9] {
            let d = Demo::new("place_next_to", seed, Difficulty::Normal).unwrap();
            let st = &d.demonstration.steps[0];
            let (g, r) = (st.grasp_frame, st.release_frame);
            let id = &d.scene().objects[st.moved].id;
            let start = d.scene().object(id).unwrap().pose;
            let rel = |f: usize| {
                let h = d.hand_at(f as f64);
                let o = d.objects_at(f as f64);
                let p = o.iter().find(|o| &o.id == id).unwrap().pose;
                let (s, c) = h.theta.sin_cos();
                let (dx, dy) = (p.x - h.x, p.y - h.y);
                [c * dx + s * dy, -s * dx + c * dy, wrap_angle(p.theta - h.theta)]
            };
            let r0 = rel(g);
            for f in g..=r {
                let q = rel(f);
                assert!(
                    (q[0] - r0[0]).abs() < 1e-9 && (q[1] - r0[1]).abs() < 1e-9,
                    "seed {seed} frame {f}"
                );
                assert!(wrap_angle(q[2] - r0[2]).abs() < 1e-9);
            }
            for f in 0..=g {
                assert_eq!(
                    d.objects_at(f as f64).iter().find(|o| &o.id == id).unwrap().pose,
                    start
                );
            }
            let end = d.objects_at(r as f64);
            for f in r..d.frames() {
                assert_eq!(d.objects_at(f as f64), end, "nothing moves after the release");
            }
            // The hand really turned the object (or the object is round).
            let turned =
                wrap_angle(end.iter().find(|o| &o.id == id).unwrap().pose.theta - start.theta);
            let moved = d.hand_at(r as f64);
            assert!(turned.abs() > 1e-6 || (moved.theta - d.hand_at(g as f64).theta).abs() < 1e-6);
        }
    }
}
