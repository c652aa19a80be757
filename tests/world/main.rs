//! Integration tests of the world area: one test binary, one module per concern.

mod cli;
mod steps;
mod world_files;
