//! `rockfit stability`: command-line arguments and entry point.

use anyhow::{bail, Result};

/// Arguments of `rockfit stability`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run `rockfit stability`.
pub fn run(_args: Args) -> Result<()> {
    bail!("rockfit stability is not built yet")
}
