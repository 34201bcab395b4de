//! The `rockfit` command line: clap parses the arguments (src/cli/, one file per command)
//! into the library's options, and the library checks and runs them.

mod cli;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "rockfit",
    version,
    about = "Calibrate a bonded-particle model of rock, run virtual true-triaxial tests, fit failure criteria"
)]
struct Cli {
    /// No progress output on stderr (bars on a terminal, plain lines otherwise).
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Calibrate micro-parameters to a laboratory data file.
    Calibrate(cli::calibrate::Args),
    /// Run one virtual laboratory test.
    Simulate(cli::simulate::Args),
    /// Run a true-triaxial campaign and fit criteria to its strengths.
    Campaign(cli::campaign::Args),
    /// Fit the failure criteria to a σ3, σ2, σ1 table and write a report.
    Fit(cli::fit::Args),
    /// Stability studies of the criteria on a σ3, σ2, σ1 table.
    Stability(cli::stability::Args),
    /// Benchmark the DEM engine.
    Bench(cli::bench::Args),
    /// What the calibrated model gets wrong against a lab file, why, and the extension that fixes it.
    Diagnose(cli::diagnose::Args),
    /// How sure the calibration is: a posterior over the micro-parameters (GP emulator of the DEM, MCMC, DEM-verified).
    Posterior(cli::posterior::Args),
}

fn main() {
    let cli = Cli::parse();
    rockfit::progress::set_quiet(cli.quiet);
    let result = match cli.command {
        Command::Calibrate(a) => rockfit::calibrate::command::run(&a.into()),
        Command::Simulate(a) => rockfit::virtual_lab::command::run(&a.into()),
        Command::Campaign(a) => rockfit::campaign::command::run(&a.into()),
        Command::Fit(a) => rockfit::stability::fit_command::run(&a.into()),
        Command::Stability(a) => rockfit::stability::command::run(&a.into()),
        Command::Bench(a) => rockfit::bench::command::run(&a.into()),
        Command::Diagnose(a) => rockfit::diagnose::command::run(&a.into()),
        Command::Posterior(a) => rockfit::posterior::command::run_request(&a.request()),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
