//! Integration tests of the motor area: one test binary, one module per concern.

mod cli;
mod ik;
mod mount;
mod props;
mod sim;
mod urdf;
