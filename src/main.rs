//! The `rockfit` command line: a thin layer over the library.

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
    Calibrate(rockfit::calibrate::cli::Args),
    /// Run one virtual laboratory test.
    Simulate(rockfit::virtual_lab::cli::Args),
    /// Run a true-triaxial campaign and fit criteria to its strengths.
    Campaign(rockfit::campaign::cli::Args),
    /// Fit the failure criteria to a σ3, σ2, σ1 table and write a report.
    Fit(rockfit::stability::fit_cli::Args),
    /// Stability studies of the criteria on a σ3, σ2, σ1 table.
    Stability(rockfit::stability::cli::Args),
    /// Benchmark the DEM engine.
    Bench(rockfit::bench::cli::Args),
    /// What the calibrated model gets wrong against a lab file, why, and the extension that fixes it.
    Diagnose(DiagnoseCmd),
    /// How sure the calibration is: a posterior over the micro-parameters (GP emulator of the DEM, MCMC, DEM-verified).
    Posterior(rockfit::posterior::cli::Args),
}

/// `rockfit diagnose`'s arguments and the lab file's plausibility checks.
#[derive(clap::Args)]
struct DiagnoseCmd {
    #[command(flatten)]
    args: rockfit::diagnose::cli::Args,
    #[command(flatten)]
    checks: rockfit::measured::LabChecks,
}

fn main() {
    let cli = Cli::parse();
    rockfit::progress::set_quiet(cli.quiet);
    let result = match cli.command {
        Command::Calibrate(a) => rockfit::calibrate::cli::run(a),
        Command::Simulate(a) => rockfit::virtual_lab::cli::run(a),
        Command::Campaign(a) => rockfit::campaign::cli::run(a),
        Command::Fit(a) => rockfit::stability::fit_cli::run(a),
        Command::Stability(a) => rockfit::stability::cli::run(a),
        Command::Bench(a) => rockfit::bench::cli::run(a),
        Command::Diagnose(d) => rockfit::diagnose::cli::run(d.args, d.checks),
        Command::Posterior(a) => rockfit::posterior::cli::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
