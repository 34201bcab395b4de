//! `rockfit campaign`: command-line arguments and entry point.

use anyhow::{bail, Result};

/// Arguments of `rockfit campaign`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run `rockfit campaign`.
pub fn run(_args: Args) -> Result<()> {
    bail!("rockfit campaign is not built yet")
}
