//! `rockfit bench`: command-line arguments and entry point.

use anyhow::{bail, Result};

/// Arguments of `rockfit bench`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run `rockfit bench`.
pub fn run(_args: Args) -> Result<()> {
    bail!("rockfit bench is not built yet")
}
