//! The cluster arguments of `rockfit campaign`, `rockfit diagnose` and `rockfit posterior`: which need or exclude
//! which is syntax, said here; the values' meaning is the library's.

use std::path::PathBuf;

use rockfit::calibrate::waves::SlurmOptions as WaveSlurmOptions;
use rockfit::campaign::slurm::{ClusterOptions, SlurmResources};
use rockfit::diagnose::slurm::SlurmOptions;

/// Cluster options of `rockfit campaign` (flattened into its arguments).
#[derive(clap::Args, Debug, Clone)]
pub struct ClusterArgs {
    /// Write a Slurm job array of this run into DIR (tasks.json, campaign.sbatch,
    /// collect.sbatch, submit.sh) and exit; nothing is computed.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["task", "collect", "list_missing"])]
    pub emit_slurm: Option<PathBuf>,
    /// Run only test I (0-based) of the run's task list and store its record; no report.
    #[arg(long, value_name = "I", conflicts_with_all = ["collect", "list_missing"])]
    pub task: Option<usize>,
    /// Build strengths.csv, the fits and the report from stored records only; lists missing
    /// and failed tasks (with their log lines) and fails if any record is missing or stale.
    #[arg(long, conflicts_with = "list_missing")]
    pub collect: bool,
    /// Print the tasks without a valid stored record as a Slurm array list (e.g. `3,7-9`).
    #[arg(long)]
    pub list_missing: bool,
    #[command(flatten)]
    pub resources: SlurmResourcesArgs,
    /// At most this many array tasks at once (`--array=0-(N-1)%M`; default: all).
    #[arg(long, requires = "emit_slurm")]
    pub slurm_throttle: Option<usize>,
}

impl From<ClusterArgs> for ClusterOptions {
    fn from(a: ClusterArgs) -> Self {
        ClusterOptions {
            emit_slurm: a.emit_slurm,
            task: a.task,
            collect: a.collect,
            list_missing: a.list_missing,
            resources: a.resources.into(),
            slurm_throttle: a.slurm_throttle,
        }
    }
}

/// What each job of the emitted scripts asks of the cluster (flattened into the cluster
/// options of `campaign` and `diagnose`; every one needs `--emit-slurm`).
#[derive(clap::Args, Debug, Clone)]
pub struct SlurmResourcesArgs {
    /// Slurm partition (default: the cluster's default partition).
    #[arg(long, requires = "emit_slurm")]
    pub slurm_partition: Option<String>,
    /// Slurm account to charge (default: the user's default account).
    #[arg(long, requires = "emit_slurm")]
    pub slurm_account: Option<String>,
    /// Time limit of one task (a test, or a candidate's calibration), e.g. `02:00:00`
    /// (default: the partition's).
    #[arg(long, requires = "emit_slurm", value_parser = rockfit::campaign::slurm::slurm_time)]
    pub slurm_time: Option<String>,
    /// Memory of one task, e.g. `4G` (default: the partition's).
    #[arg(long, requires = "emit_slurm", value_parser = rockfit::campaign::slurm::slurm_mem)]
    pub slurm_mem: Option<String>,
    /// CPUs (threads) of one task.
    #[arg(long, default_value_t = 1, requires = "emit_slurm")]
    pub slurm_cpus: usize,
}

impl From<SlurmResourcesArgs> for SlurmResources {
    fn from(a: SlurmResourcesArgs) -> Self {
        SlurmResources {
            slurm_partition: a.slurm_partition,
            slurm_account: a.slurm_account,
            slurm_time: a.slurm_time,
            slurm_mem: a.slurm_mem,
            slurm_cpus: a.slurm_cpus,
        }
    }
}

/// Cluster options of `rockfit diagnose` (flattened into its arguments).
#[derive(clap::Args, Debug, Clone)]
pub struct DiagnoseSlurmArgs {
    /// Write the candidates' calibrations as a Slurm job array into DIR (candidates.sbatch,
    /// diagnose.sbatch, submit.sh) instead of running them here, after the comparison; the
    /// diagnosis job then scores them from their checkpoints. No report is written now.
    #[arg(long, value_name = "DIR")]
    pub emit_slurm: Option<PathBuf>,
    #[command(flatten)]
    pub resources: SlurmResourcesArgs,
}

impl From<DiagnoseSlurmArgs> for SlurmOptions {
    fn from(a: DiagnoseSlurmArgs) -> Self {
        SlurmOptions {
            emit_slurm: a.emit_slurm,
            resources: a.resources.into(),
        }
    }
}

/// Cluster options of `rockfit posterior` and `rockfit calibrate` (flattened into their
/// arguments).
#[derive(clap::Args, Debug, Clone)]
pub struct WaveSlurmArgs {
    /// Write the command as Slurm jobs into DIR (<command>.sbatch, tests.sbatch, submit.sh)
    /// and exit; nothing is computed. Each driver job submits the next wave of tests (the
    /// posterior: the design, the refinement, the verification; a corrected calibration:
    /// each step at --resolution, the verification) as a job array and itself after it.
    #[arg(long, value_name = "DIR", conflicts_with = "wave")]
    pub emit_slurm: Option<PathBuf>,
    /// What the emitted scripts run: gather the tasks' records from DIR into the checkpoint,
    /// then plan the next wave into DIR/wave.json or, with none missing, write the report.
    #[arg(long, value_name = "DIR")]
    pub wave: Option<PathBuf>,
    /// With --wave: run test I (0-based) of DIR/wave.json and store its record in DIR/records.
    #[arg(long, value_name = "I", requires = "wave")]
    pub task: Option<usize>,
    #[command(flatten)]
    pub resources: SlurmResourcesArgs,
    /// At most this many array tasks at once (default: all).
    #[arg(long, requires = "emit_slurm")]
    pub slurm_throttle: Option<usize>,
}

impl From<WaveSlurmArgs> for WaveSlurmOptions {
    fn from(a: WaveSlurmArgs) -> Self {
        WaveSlurmOptions {
            emit_slurm: a.emit_slurm,
            wave: a.wave,
            task: a.task,
            resources: a.resources.into(),
            slurm_throttle: a.slurm_throttle,
        }
    }
}
