//! `mimesis demo`: the paper's story on embedded defaults, end to end in the simulated world.
//!
//! 1. The teacher demonstrates the paper's task: the yellow sponge put next to the red one.
//! 2. Observation mode: perception reads only the video and the calibration; the objects
//!    become Perceptual Space points, the motions Action Space points; the task is written as
//!    rules to `OUT/kb/tasks/`.
//! 3. Imitation mode in several new scenes (other positions, orientations, distractors);
//!    3b. the same task by other arms, the UR5e and the 7-joint Panda of their URDFs at their
//!    mounts.
//! 4. A scene where the task cannot be done (no red sponge): the system explains and asks for
//!    a demonstration; the demo answers by generating one, the task is widened and tried again.
//! 5. A task of several steps: the teacher sorts three objects into their bins; observation
//!    segments the video into its steps and writes one composite task; it is imitated step by
//!    step in new scenes (perceiving again after each step), and refused before anything
//!    moves in a scene where a later step cannot be done (the step and the literal named).
//! 6. `OUT/index.html` with the figures (the trajectory plot of part 5 with its steps).
//!
//! This module uses the world (it is not an area: like the CLI it wires areas to the
//! simulation).

mod story;

pub use story::{
    run, CompositeRefusal, CompositeRun, DemoOptions, DemoSummary, MultiStepSummary,
    LEARNED_COMPOSITE,
};
