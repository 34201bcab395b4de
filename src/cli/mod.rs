//! The `rockfit` binary's command line: one file per command with its clap arguments
//! (syntax, defaults and help), each turned into the library's options struct, whose own
//! checks hold every bound and every option that does not apply. The library has no clap.

pub mod bench;
pub mod calibrate;
pub mod campaign;
pub mod diagnose;
pub mod fit;
pub mod posterior;
pub mod simulate;
pub mod slurm;
pub mod stability;

use rockfit::criteria::Sigma2BelowSigma3;
use rockfit::measured::LabChecks;

/// Whether `lab_data`'s plausibility checks are enforced (`--allow-implausible` lifts them).
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct LabChecksArgs {
    /// Run with a lab file whose values lie outside the ranges of rock (lab_data/README.md,
    /// "Plausible ranges"); each is printed as a warning and listed in the report.
    #[arg(long)]
    pub allow_implausible: bool,
}

impl From<LabChecksArgs> for LabChecks {
    fn from(a: LabChecksArgs) -> Self {
        LabChecks {
            allow_implausible: a.allow_implausible,
        }
    }
}

/// What to do with σ2 slightly below σ3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Sigma2BelowSigma3Arg {
    /// Set σ2 = σ3 and record a warning.
    Clamp,
    /// Refuse the file.
    Refuse,
}

impl From<Sigma2BelowSigma3Arg> for Sigma2BelowSigma3 {
    fn from(a: Sigma2BelowSigma3Arg) -> Self {
        match a {
            Sigma2BelowSigma3Arg::Clamp => Sigma2BelowSigma3::Clamp,
            Sigma2BelowSigma3Arg::Refuse => Sigma2BelowSigma3::Refuse,
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::{Parser, ValueEnum};

    /// One command's arguments parsed alone, as `rockfit <command> ARGV` parses them.
    #[derive(Parser)]
    struct One<A: clap::Args> {
        #[command(flatten)]
        a: A,
    }

    fn parse<A: clap::Args>(argv: &[&str]) -> A {
        One::<A>::try_parse_from(std::iter::once("rockfit").chain(argv.iter().copied()))
            .unwrap_or_else(|e| panic!("{argv:?}: {e}"))
            .a
    }

    /// The command line's defaults are the library's: an option left out means what the
    /// options struct's `Default` says (the Python package builds on those).
    #[test]
    fn every_commands_defaults_are_the_librarys() {
        use rockfit::calibrate::CalibrateOptions;
        use rockfit::campaign::command::CampaignCommandOptions;
        use rockfit::diagnose::command::DiagnoseOptions;
        use rockfit::stability::command::StabilityOptions;
        use rockfit::stability::fit_command::FitCommandOptions;
        use rockfit::virtual_lab::command::SimulateOptions;
        let cal: CalibrateOptions = parse::<super::calibrate::Args>(&["--lab", "l.csv"]).into();
        let want = CalibrateOptions {
            lab: "l.csv".into(),
            ..Default::default()
        };
        assert_eq!(cal, want);
        let sim: SimulateOptions = parse::<super::simulate::Args>(&["ucs"]).into();
        assert_eq!(sim, SimulateOptions::default());
        let camp: CampaignCommandOptions = parse::<super::campaign::Args>(&["--out", "o"]).into();
        let want = CampaignCommandOptions {
            out: "o".into(),
            ..Default::default()
        };
        assert_eq!(camp, want);
        let fit: FitCommandOptions = parse::<super::fit::Args>(&["t.csv", "--out", "o"]).into();
        let want = FitCommandOptions {
            data: vec!["t.csv".into()],
            out: "o".into(),
            ..Default::default()
        };
        assert_eq!(fit, want);
        let st: StabilityOptions = parse::<super::stability::Args>(&["t.csv"]).into();
        let want = StabilityOptions {
            data: "t.csv".into(),
            ..Default::default()
        };
        assert_eq!(st, want);
        let bench: rockfit::bench::command::BenchOptions = parse::<super::bench::Args>(&[]).into();
        assert_eq!(bench, Default::default());
        let d: DiagnoseOptions = parse::<super::diagnose::Args>(&["--lab", "l.csv"]).into();
        let want = DiagnoseOptions {
            lab: "l.csv".into(),
            ..Default::default()
        };
        assert_eq!(d, want);
    }

    /// The choices `--model` and `--select` offer are the library's, by the same ids.
    #[test]
    fn the_value_enums_name_the_librarys_choices() {
        use rockfit::calibrate::Model;
        use rockfit::diagnose::select::Select;
        let ids = |v: &[Option<clap::builder::PossibleValue>]| -> Vec<String> {
            v.iter()
                .map(|p| p.as_ref().unwrap().get_name().to_string())
                .collect()
        };
        let models: Vec<_> = super::calibrate::ModelArg::value_variants()
            .iter()
            .map(|m| m.to_possible_value())
            .collect();
        assert_eq!(
            ids(&models),
            Model::ALL.iter().map(|m| m.id()).collect::<Vec<_>>()
        );
        for m in super::calibrate::ModelArg::value_variants() {
            let name = m.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(Model::from(*m).id(), name);
        }
        for s in super::diagnose::SelectArg::value_variants() {
            let name = s.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(Select::from(*s).id(), name);
        }
        assert_eq!(
            Select::ALL.len(),
            super::diagnose::SelectArg::value_variants().len()
        );
    }

    /// The Slurm task runs the very calibration `refit` runs: its command line parses back
    /// into the same options (threads and the test limit aside).
    #[test]
    fn a_candidates_command_line_is_its_refit() {
        use rockfit::calibrate::{CalibrateOptions, Model};
        use rockfit::diagnose::select::{calibrate_args, calibrate_argv, catalogue, RefitSetup};
        let setup = RefitSetup {
            lab: "lab data/x.csv".into(),
            dir: "out/candidates".into(),
            resolution: 10.0,
            seeds: 2,
            first_seed: 101,
            max_iters: 7,
            polish_iters: 3,
            threads: None,
            sample_cache: "cache/samples".into(),
            max_runs: None,
            checks: rockfit::measured::LabChecks {
                allow_implausible: true,
            },
            base: None,
        };
        for cand in catalogue(Model::ParallelBond) {
            let a = calibrate_args(&cand, &setup).unwrap();
            let argv = calibrate_argv(&a);
            let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
            let back: CalibrateOptions = parse::<super::calibrate::Args>(&argv).into();
            assert_eq!(back, a, "{}", cand.id);
        }
    }
}
