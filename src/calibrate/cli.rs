//! `rockfit calibrate`: command-line arguments and entry point.

use anyhow::{bail, Result};

/// Arguments of `rockfit calibrate`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run `rockfit calibrate`.
pub fn run(_args: Args) -> Result<()> {
    bail!("rockfit calibrate is not built yet")
}
