//! World timings: planning a demonstration (one step, or several), rendering one frame per difficulty, and writing a
//! whole demo (render + FFV1 encode) — `cargo bench --bench world_render`.

use mimesis::world::render::render_demo_frame;
use mimesis::world::{write_demo, Demo, Difficulty, Renderer};

fn main() {
    divan::main();
}

#[divan::bench]
fn plan_demo() -> Demo {
    Demo::new("place_next_to", divan::black_box(1), Difficulty::Normal).unwrap()
}

/// Planning multi-step demonstrations: `line_up` (2 steps), `sort_by_color` in 2 and 4 steps.
#[divan::bench(args = [("line_up", 2), ("sort_by_color", 2), ("sort_by_color", 4)])]
fn plan_multi_step_demo(task: (&str, usize)) -> Demo {
    Demo::new_with_steps(task.0, divan::black_box(1), Difficulty::Normal, task.1).unwrap()
}

#[divan::bench(args = [Difficulty::Easy, Difficulty::Normal, Difficulty::Hard])]
fn render_frame(bencher: divan::Bencher, difficulty: Difficulty) {
    let demo = Demo::new("place_next_to", 1, difficulty).unwrap();
    let mut r = Renderer::new(&demo.camera, difficulty, 1).unwrap();
    let mut k = 0;
    bencher.bench_local(|| {
        k = (k + 7) % demo.frames();
        render_demo_frame(&demo, &mut r, k).unwrap()
    });
}

#[divan::bench(sample_count = 3, sample_size = 1)]
fn write_whole_demo() {
    let dir = tempfile::tempdir().unwrap();
    let demo = Demo::new("place_next_to", 1, Difficulty::Normal).unwrap();
    write_demo(&demo, dir.path(), false).unwrap();
}
