//! Integration tests of the studio: its JSON API over HTTP on loopback (every endpoint, bad
//! requests included), what it may read and write, the `mimesis serve` command, and the page
//! in a real headless browser.

#[path = "../support/mod.rs"]
mod support;

mod api;
mod browser;
mod cli;
mod client;
mod safety;
