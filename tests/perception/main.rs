//! Integration tests of the perception area: one test binary, one module per concern.

#[path = "../support/mod.rs"]
mod support;

mod bag;
mod photos;
mod real_video;
mod sleeve;
mod synthetic;
mod video;
mod world;
