//! The 0/1/2 exit contract (docs/formats.md) kept by every command, on the inputs that once
//! broke it: one test binary, one module per family of inputs.

#[path = "../support/mod.rs"]
mod support;

mod bad_files;
mod concurrency;
mod exit_codes;
mod generated;
