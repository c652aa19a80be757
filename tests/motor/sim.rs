//! End to end on the simulated arm: random scenes, random pick-and-place tasks anywhere on the
//! table, table pose → planner → trajectory → `Arm::execute` → final scene.

use mimesis::catalog::{COLORS, SHAPES};
use mimesis::geom::angle_diff_mod;
use mimesis::motor::{plan_pick_and_place, Arm, Robot, SamplingParams};
use mimesis::scene::{Pose, Scene, SceneObject};
use mimesis::world::arm::SimArm;
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

fn random_scene(rng: &mut impl Rng, n: usize) -> Scene {
    let mut objects: Vec<SceneObject> = Vec::new();
    while objects.len() < n {
        let shape = SHAPES[rng.gen_range(0..SHAPES.len())].sample(rng);
        let pose = Pose {
            x: rng.gen_range(0.06..1.14),
            y: rng.gen_range(0.06..0.74),
            theta: rng.gen_range(-PI..PI),
        };
        let o = SceneObject {
            id: format!("o{}", objects.len() + 1),
            shape,
            pose,
            color: COLORS[rng.gen_range(0..COLORS.len())].sample(rng),
        };
        // Keep objects apart so the gripper's choice is unambiguous.
        if objects.iter().all(|p| (p.pose.x - pose.x).hypot(p.pose.y - pose.y) > 0.15) {
            objects.push(o);
        }
    }
    Scene { objects, ..Scene::default() }
}

#[test]
fn random_tasks_end_where_planned() {
    let robot = Robot::puma560();
    let params = SamplingParams::default();
    for seed in 1000..1040u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let scene = random_scene(&mut rng, 4);
        let mut arm = SimArm::new(robot.clone(), robot.home(), scene.clone());
        // Two tasks in a row: the second starts wherever the first left the arm.
        for task in 0..2 {
            let k = rng.gen_range(0..scene.objects.len());
            let id = scene.objects[k].id.clone();
            let object = arm.scene().object(&id).unwrap().pose;
            let target = Pose {
                x: rng.gen_range(0.0..1.2),
                y: rng.gen_range(0.0..0.8),
                theta: rng.gen_range(-PI..PI),
            };
            let before = arm.scene().clone();
            let motion = plan_pick_and_place(&robot, &arm.current(), &object, &target, &params)
                .unwrap_or_else(|e| panic!("seed {seed} task {task}: {e}"));
            // What FK predicts before running equals what the simulated arm then does.
            let predicted =
                mimesis::motor::predict_placement(&robot, &motion.trajectory, &object).unwrap();
            let exec = arm.execute(&motion.trajectory).unwrap();
            assert_eq!(exec.states.len(), motion.trajectory.points.len());
            assert!(exec.gripper[0].contact, "seed {seed}: the gripper closed on nothing");
            assert_eq!(exec.gripper[0].object.as_deref(), Some(id.as_str()));
            let after = arm.scene().object(&id).unwrap().pose;
            assert!(
                (after.x - target.x).hypot(after.y - target.y) < 1e-6,
                "seed {seed}: {after:?} vs {target:?}"
            );
            assert!(angle_diff_mod(after.theta, target.theta, PI) < 1e-6);
            assert!(
                (predicted.object.x - after.x).abs() < 1e-9
                    && (predicted.object.y - after.y).abs() < 1e-9
            );
            assert!(angle_diff_mod(predicted.object.theta, after.theta, 2.0 * PI) < 1e-9);
            for (a, b) in arm.scene().objects.iter().zip(&before.objects) {
                if a.id != id {
                    assert_eq!(a, b, "seed {seed}: {} moved", a.id);
                }
            }
            assert!(arm.holding().is_none());
        }
    }
}
