//! Integration tests of the watch area: one test binary, one module per concern.

mod cli;
mod stream;
