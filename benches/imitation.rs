//! Imitation benchmarks (divan): deciding (query + Action Space motions + joint trajectory +
//! checks) and one imitation end to end on the simulated arm (decide, execute, judge), in a
//! world scene with the paper's task. Run: `cargo bench --bench imitation`. (The execution
//! video is timed through the CLI: see docs/imitation.md.)

use divan::black_box;
use mimesis::imitation::Imitator;
use mimesis::world::arm::SimArm;
use mimesis::world::{generate_scene, task};

fn main() {
    divan::main();
}

fn setup() -> (Imitator, mimesis::scene::Scene) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let im = Imitator::load(&root.join("rules"), &root.join("kb")).expect("repository kb");
    let g = generate_scene(5001, 4, Some(task("place_next_to").unwrap())).unwrap();
    (im, g.scene)
}

/// Query, motions from the Action Space, joint trajectory, FK and conceptual checks.
#[divan::bench(sample_count = 20)]
fn plan_place_next_to(b: divan::Bencher) {
    let (im, scene) = setup();
    let home = im.robot.home();
    b.bench_local(|| black_box(im.plan("place_next_to", black_box(&scene), &home).unwrap()));
}

/// The whole imitation on SimArm: plan, execute, judge the final scene.
#[divan::bench(sample_count = 20)]
fn imitate_place_next_to(b: divan::Bencher) {
    let (im, scene) = setup();
    b.bench_local(|| {
        let mut arm = SimArm::new(im.robot.clone(), im.robot.home(), scene.clone());
        let (o, _) = im
            .imitate("place_next_to", &scene, &mut arm, |a: &SimArm| Ok(a.scene().clone()))
            .unwrap();
        assert!(o.goal_holds());
        black_box(o)
    });
}

/// The same decision planned for the UR5e (URDF chain at its mount, closed-form IK of its
/// three parallel axes at every sample).
#[divan::bench(sample_count = 20)]
fn plan_place_next_to_ur5e(b: divan::Bencher) {
    let (im, scene) = setup();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let arm = mimesis::motor::load_arm(Some("ur5e"), &root.join("kb"), None, None, None).unwrap();
    let im = Imitator { robot: arm, ..im };
    let home = im.robot.home();
    b.bench_local(|| black_box(im.plan("place_next_to", black_box(&scene), &home).unwrap()));
}

/// A 3-step composite (`sort_by_color` in 3 steps, written as a learned composite is):
/// query, each step's precondition on the predicted scene, zone spots, motions, trajectory.
#[divan::bench(sample_count = 10)]
fn plan_sort3_composite(b: divan::Bencher) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let kb = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(kb.path().join("concepts")).unwrap();
    std::fs::create_dir_all(kb.path().join("tasks")).unwrap();
    for f in ["color.json", "shape.json"] {
        std::fs::copy(root.join("kb/concepts").join(f), kb.path().join("concepts").join(f))
            .unwrap();
    }
    std::fs::copy(root.join("kb/actions.json"), kb.path().join("actions.json")).unwrap();
    let step = |i: usize, v: &str, c: &str, s: &str| {
        format!(
            "task sort3_step{i}({v}) :- {c}({v}), {s}({v}), not in_zone({v}, {c}_bin)\n    \
             => reach({v}), grasp({v}), transfer_zone({v}, {c}_bin), release({v}).\n"
        )
    };
    let text = format!(
        "anchored red/1, blue/1, green/1 in color.\nanchored square/1, circle/1, rectangle/1 in shape.\n{}{}{}\
         task sort3(A, B, C) :- red(A), square(A), blue(B), circle(B), green(C), rectangle(C), \
         A != B, A != C, B != C\n    => sort3_step1(A), sort3_step2(B), sort3_step3(C).\n",
        step(1, "A", "red", "square"),
        step(2, "B", "blue", "circle"),
        step(3, "C", "green", "rectangle")
    );
    std::fs::write(kb.path().join("tasks/sort3.rules"), text).unwrap();
    let im = Imitator::load(&root.join("rules"), kb.path()).expect("kb");
    let spec = task("sort_by_color").unwrap();
    let g = mimesis::world::generate_task_scene(6001, 3, Some((spec, 3))).unwrap();
    let home = im.robot.home();
    b.bench_local(|| {
        let d = im.plan("sort3", black_box(&g.scene), &home).unwrap();
        assert!(matches!(d, mimesis::imitation::Decision::Ready(_)));
        black_box(d)
    });
}
