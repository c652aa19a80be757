//! Integration tests of the concepts area: one test binary, one module per concern.

mod actions;
mod anchor;
mod cli;
mod csv_prop;
mod kb;
mod perceptual;
mod recordings;
mod train_prop;
