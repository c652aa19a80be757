//! # mimesis
//!
//! A robot that learns manipulation tasks by watching a person, understands what it saw and
//! repeats the task in a new scene: the cognitive architecture of Chella, Dindo and Infantino,
//! "A cognitive framework for imitation learning", *Robotics and Autonomous Systems* 54 (2006).
//!
//! The crate follows the paper's three areas (see `ARCHITECTURE.md`):
//!
//! * **Subconceptual** — [`perception`] (pixels → hand trajectory, key-frames, superellipse
//!   objects) and [`motor`] (PUMA kinematics, joint trajectories);
//! * **Conceptual** — [`concepts`] (Perceptual and Action Spaces, convex regions);
//! * **Linguistic** — [`logic`] (the task-rule DSL on crepe, anchoring, explanations).
//!
//! [`imitation`] joins them; [`world`] is the simulated table, camera, teacher and arm;
//! [`studio`] is the local web page over all of them (`mimesis serve`).
//! Shared data lives in [`scene`] (the scene JSON contract), [`geom`] (superellipses,
//! homographies), [`motion`] (the minimum-jerk profile of a move) and [`kb`] (versioned,
//! atomically written knowledge files).
//!
//! Conventions everywhere: metres, radians (degrees only for hue), seconds; the table frame has
//! its origin at a table corner, x along the long side, y across, z up, θ from +x towards +y.

pub mod cli;
#[cfg(feature = "vision")]
pub mod demo;

pub use mimesis_bag as bag;
pub use mimesis_concepts as concepts;
pub use mimesis_core::{catalog, geom, kb, memory, motion, scene};
pub use mimesis_imitation as imitation;
pub use mimesis_logic as logic;
#[cfg(feature = "vision")]
pub use mimesis_media as media;
pub use mimesis_motor as motor;
pub use mimesis_perception as perception;
pub use mimesis_report as report;
pub use mimesis_studio as studio;
pub use mimesis_watch as watch;
pub use mimesis_world as world;
