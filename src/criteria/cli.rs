//! `rockfit fit`: command-line arguments and entry point.

use anyhow::{bail, Result};

/// Arguments of `rockfit fit`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run `rockfit fit`.
pub fn run(_args: Args) -> Result<()> {
    bail!("rockfit fit is not built yet")
}
