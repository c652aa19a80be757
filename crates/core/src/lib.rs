//! # mimesis-core
//!
//! The data every area of mimesis speaks of, with no area logic: the scene and calibration
//! contract of `docs/formats.md` ([`scene`]), the vocabulary of colour and shape classes
//! ([`catalog`]), geometry ([`geom`]: superellipses, homographies, angles), the timing of a
//! move from rest to rest ([`motion`]: the minimum-jerk profile), the names rules can write
//! ([`name`]: object and zone ids, task names), numbers in messages ([`number`]), where a JSON
//! document is wrong ([`json`]), versioned, atomically written knowledge files ([`kb`]) and
//! the heap the process holds ([`memory`]: the counting allocator the binary installs, so
//! long evaluations can stop at a memory bound).
//!
//! Conventions everywhere: metres, radians (degrees only for hue), seconds; the table frame has
//! its origin at a table corner, x along the long side, y across, z up, θ from +x towards +y.

pub mod catalog;
pub mod geom;
pub mod json;
pub mod kb;
pub mod memory;
pub mod motion;
pub mod name;
pub mod number;
pub mod scene;
