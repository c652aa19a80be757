//! Integration tests of the logic area: one test binary, one module per concern.

mod cli;
mod composite_props;
mod conformance;
mod engine;
mod examples;
mod fuzz;
mod props;
mod robustness;
mod trigger_props;
mod triggers;
mod wide_facts;
