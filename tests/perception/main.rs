//! Integration tests of the perception area: one test binary, one module per concern.

mod synthetic;
mod video;
mod world;
