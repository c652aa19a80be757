//! Integration tests of the imitation area: one test binary, one module per concern.

#[path = "../support/mod.rs"]
mod support;

mod arms;
mod bag;
mod cli;
mod composite;
mod concurrent;
mod demo;
mod sim;
mod steps;
