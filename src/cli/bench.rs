//! `rockfit bench`'s arguments: their syntax, defaults and help; the checks are the
//! library's (in `rockfit::bench::command::run`, before any timing starts).

use std::path::PathBuf;

use rockfit::bench::command::BenchOptions;
use rockfit::bench::genesis::GenesisBenchOptions;
use rockfit::virtual_lab::genesis::GenesisSchedule;

/// Arguments of `rockfit bench`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// About this many balls in the 160 mm bench cube (sets the resolution L/Dmin of
    /// virtual_lab's genesis; the packing decides the exact count).
    #[arg(long, default_value_t = 7000)]
    pub balls: usize,
    /// Timed loading steps per thread count.
    #[arg(long, default_value_t = 1000)]
    pub steps: u64,
    /// Untimed loading steps before the timed ones.
    #[arg(long, default_value_t = 50)]
    pub warmup: u64,
    /// Thread counts to time, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Seed of the sample (packing and bond strengths).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Bonding range: pairs with a gap below this × their mean radius are bonded.
    /// Default 0.4 = YADE's JCFpm sample (bonds within 1.2 × (R1 + R2)).
    #[arg(long, default_value_t = rockfit::bench::YADE_BOND_GAP_RATIO)]
    pub bond_gap_ratio: f64,
    /// Bond installed at genesis: parallel, contact or flat-joint (flat_joint also works).
    #[arg(long, default_value = "parallel", value_parser = rockfit::params::LawKind::genesis_bond)]
    pub bond_kind: rockfit::params::LawKind,
    /// Fraction of genesis contacts made gapped contacts (0 = none).
    #[arg(long, default_value_t = 0.0)]
    pub gapped_contact_fraction: f64,
    /// Fraction of flat-joint elements installed slit (unbonded, closed), as
    /// `calibrate --model slit_flat_joint` does (0 = none; needs --bond-kind flat_joint).
    #[arg(long, default_value_t = 0.0)]
    pub fj_slit_fraction: f64,
    /// Platen speed of the uniaxial loading, m/s (YADE's script moves its top layer at 0.05).
    #[arg(long, default_value_t = 0.05)]
    pub platen_speed: f64,
    /// Also run YADE's peer benchmark (`yade -n -x -jT SCRIPT 10000 STEPS`) on each thread
    /// count after the timings and take the ratios to those figures, measured in this run.
    /// Without YADE on PATH the bench says so and uses the quoted anchor.
    #[arg(long)]
    pub yade: bool,
    /// The YADE peer script.
    #[arg(long, default_value = "../shared/peers/yade_bonded_uniax.py")]
    pub yade_script: PathBuf,
    /// Target ball count passed to the YADE script (it packs about 7,000 for 10000).
    #[arg(long, default_value_t = 10_000)]
    pub yade_balls: usize,
    /// Alternate the timings this many times (rockfit on every thread count, then YADE with
    /// `--yade`, then again) and print each round's lines and the median and spread of the
    /// ratios over the rounds: one round on a shared machine says more about its neighbours.
    #[arg(long, default_value_t = 1)]
    pub rounds: usize,
    /// Loading steps of each YADE run.
    #[arg(long, default_value_t = 1000)]
    pub yade_steps: u64,
    /// YADE's one-thread particle-steps/s measured earlier, to take the ratios to (labelled
    /// "given"). Default without `--yade`: 1.25e6, quoted from the engine issue.
    #[arg(long)]
    pub yade_particle_steps_per_s: Option<f64>,
    /// Cache folder: packed geometry in DIR/samples (virtual_lab's), bonded bench samples as
    /// snapshots in DIR/bench, both keyed by the sample spec.
    #[arg(long, default_value = "cache")]
    pub cache: PathBuf,
    /// Build the sample afresh and do not cache it.
    #[arg(long)]
    pub no_cache: bool,
    /// Balls of the world whose memory is measured; 0 skips the measurement.
    #[arg(long, default_value_t = 100_000)]
    pub memory_balls: usize,
    /// Also write the loaded sample as VTK (ParaView) files into this folder.
    #[arg(long)]
    pub vtk: Option<PathBuf>,
    /// Print the report as JSON instead of text lines.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub genesis: GenesisArgs,
    /// After the bench, time whole UCS tests (genesis, bonding, loading to the post-peak
    /// stop) on Table 4's 160 mm cube at these L/Dmin (comma separated, ascending), and one
    /// true-triaxial test at the first; print them and project to L/Dmin 59.3 and the
    /// 29-state campaign.
    #[arg(long, value_delimiter = ',')]
    pub time_to_solution: Vec<f64>,
    /// With --time-to-solution: also run the timed true-triaxial state and a second one at
    /// this L/Dmin side by side, as `rockfit campaign` runs its states (59.3 is the paper's:
    /// half an hour on 2 cores), check the projection against the first (balls, genesis and
    /// test CPU time) and estimate the campaign from the pair, then a UCS test on the sample.
    #[arg(long)]
    pub measured_true_triaxial: Option<f64>,
    /// Output of YADE's bonded UCS test (`yade -n -x -j1 ../shared/peers/yade_bonded_ucs.py
    /// 10000 0.1 > FILE`), compared with rockfit's test on the most similar sample.
    #[arg(long)]
    pub yade_ucs_log: Option<PathBuf>,
    /// With --time-to-solution: also run YADE's bonded UCS test (`yade -n -x -j1 SCRIPT
    /// 10000 0.1`, after rockfit's tests, never beside them). With it or --report, YADE's
    /// figure is compared with a rockfit UCS test on a sample of the same ball count.
    #[arg(long)]
    pub yade_ucs: bool,
    /// YADE's bonded UCS script.
    #[arg(long, default_value = "../shared/peers/yade_bonded_ucs.py")]
    pub yade_ucs_script: PathBuf,
    /// With --time-to-solution: also check the loading-rate schedule (`simulate
    /// --fast-elastic F`; the default is 4) on a UCS, a triaxial (σ3 2.256 MPa) and the timed
    /// true-triaxial test at the first L/Dmin, 3 seeds each: steps and peaks at the constant
    /// rate, with the schedule, and with the schedule at half the rate. 1 = skip.
    #[arg(long, default_value_t = 1.0)]
    pub fast_elastic: f64,
    /// With --fast-elastic: the schedule checked has this middle stage (`simulate
    /// --mid-rate F`; the default is 4; 1 = the two-stage schedule).
    #[arg(long, default_value_t = rockfit::virtual_lab::spec::DEFAULT_MID_RATE)]
    pub mid_rate: f64,
    /// With --time-to-solution: the campaign run whole at the first L/Dmin (one seed) for
    /// its mix of states (MPa states only).
    #[arg(long, default_value = "experiments/paper_true_triaxial.json")]
    pub campaign_schedule: PathBuf,
    /// Write the bench and time-to-solution figures as DIR/README.md (with
    /// --time-to-solution; reports/performance is the committed one).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Project a multi-resolution calibration folder's measured run (summary.json,
    /// history.json) to --to-resolution and write the projection as --report DIR/README.md;
    /// runs no test.
    #[arg(long)]
    pub project_calibration: Option<PathBuf>,
    /// With --project-calibration: the L/Dmin to project to (the paper's: 59.26).
    #[arg(long, default_value_t = 59.26)]
    pub to_resolution: f64,
}

impl From<Args> for BenchOptions {
    fn from(a: Args) -> Self {
        BenchOptions {
            balls: a.balls,
            steps: a.steps,
            warmup: a.warmup,
            threads: a.threads,
            seed: a.seed,
            bond_gap_ratio: a.bond_gap_ratio,
            bond_kind: a.bond_kind,
            gapped_contact_fraction: a.gapped_contact_fraction,
            fj_slit_fraction: a.fj_slit_fraction,
            platen_speed: a.platen_speed,
            yade: a.yade,
            yade_script: a.yade_script,
            yade_balls: a.yade_balls,
            rounds: a.rounds,
            yade_steps: a.yade_steps,
            yade_particle_steps_per_s: a.yade_particle_steps_per_s,
            cache: a.cache,
            no_cache: a.no_cache,
            memory_balls: a.memory_balls,
            vtk: a.vtk,
            json: a.json,
            genesis: a.genesis.into(),
            time_to_solution: a.time_to_solution,
            measured_true_triaxial: a.measured_true_triaxial,
            yade_ucs_log: a.yade_ucs_log,
            yade_ucs: a.yade_ucs,
            yade_ucs_script: a.yade_ucs_script,
            fast_elastic: a.fast_elastic,
            mid_rate: a.mid_rate,
            campaign_schedule: a.campaign_schedule,
            report: a.report,
            project_calibration: a.project_calibration,
            to_resolution: a.to_resolution,
        }
    }
}

/// Arguments of the genesis bench (flattened into `rockfit bench`'s).
#[derive(clap::Args, Debug, Clone)]
pub struct GenesisArgs {
    /// Time the sample genesis instead of the loading steps: one genesis per ball count
    /// of `--genesis-balls`, on a pool of the largest `--threads`, never cached. With
    /// --time-to-solution: after the engine bench, and written into the --report.
    #[arg(long)]
    pub genesis: bool,
    /// About this many balls per genesis (the 160 mm cube's L/Dmin is chosen to give them).
    #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000")]
    pub genesis_balls: Vec<usize>,
    /// Genesis schedule: fast (the default of every cached sample and report since genesis
    /// v5: Morton-ordered balls, the frictionless contacts' longer time step and a settled
    /// isotropic stress) or standard (v4's, the same procedure in simulated time).
    #[arg(long, default_value = "fast", value_parser = rockfit::bench::genesis::parse_schedule)]
    pub genesis_schedule: GenesisSchedule,
}

impl From<GenesisArgs> for GenesisBenchOptions {
    fn from(a: GenesisArgs) -> Self {
        GenesisBenchOptions {
            genesis: a.genesis,
            genesis_balls: a.genesis_balls,
            genesis_schedule: a.genesis_schedule,
        }
    }
}
