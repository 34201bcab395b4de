//! `rockfit simulate`: command-line arguments and entry point.

use anyhow::{bail, Result};

/// Arguments of `rockfit simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run `rockfit simulate`.
pub fn run(_args: Args) -> Result<()> {
    bail!("rockfit simulate is not built yet")
}
