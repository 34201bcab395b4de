//! `rockfit._rockfit`: the native half of the Python package. Each function fills the
//! library's options struct of its command from its keyword arguments and checks it with
//! the library's validators (so the bounds and messages are the CLI's, naming its
//! `--options`), runs the library's entry point in a worker thread with the GIL released,
//! and answers JSON text that `rockfit/__init__.py` turns into Python objects.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use rockfit::criteria::{CriterionKind, ReadOptions, Sigma2BelowSigma3, StressTable};
use rockfit::params::MicroParams;

/// One run at a time per process: progress, quiet and the stop request are process-wide.
static BUSY: AtomicBool = AtomicBool::new(false);

/// How often the waiting thread looks for Ctrl-C and progress.
const POLL: Duration = Duration::from_millis(50);

/// A library error as a Python exception: OSError when a file could not be read or
/// written, ValueError otherwise (bad input; the message is the CLI's `error:` line).
fn py_err(e: anyhow::Error) -> PyErr {
    let msg = format!("{e:#}");
    if e.chain().any(|c| c.is::<std::io::Error>()) {
        PyOSError::new_err(msg)
    } else {
        PyValueError::new_err(msg)
    }
}

fn to_json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// Progress, quiet and the stop request of one run, reset however it ends.
struct RunState;

impl RunState {
    fn enter(progress: Option<mpsc::Sender<(String, u64, u64)>>) -> PyResult<RunState> {
        if BUSY.swap(true, Ordering::SeqCst) {
            return Err(PyRuntimeError::new_err(
                "rockfit: another run is in progress in this process (one at a time)",
            ));
        }
        rockfit::interrupt::clear_stop();
        rockfit::progress::set_quiet(progress.is_none());
        rockfit::progress::set_hook(progress.map(|tx| {
            let tx = std::sync::Mutex::new(tx);
            std::sync::Arc::new(move |what: &str, done: u64, planned: u64| {
                let _ = tx.lock().unwrap().send((what.to_string(), done, planned));
            }) as rockfit::progress::Hook
        }));
        Ok(RunState)
    }
}

impl Drop for RunState {
    fn drop(&mut self) {
        rockfit::progress::set_hook(None);
        rockfit::progress::set_quiet(false);
        rockfit::interrupt::clear_stop();
        BUSY.store(false, Ordering::SeqCst);
    }
}

/// The command the reports of a run record (its equivalent `rockfit` arguments, not
/// Python's), reset however the run ends.
struct CommandArgs;

impl CommandArgs {
    fn set(args: Vec<String>) -> CommandArgs {
        rockfit::io::set_command_args(Some(args));
        CommandArgs
    }
}

impl Drop for CommandArgs {
    fn drop(&mut self) {
        rockfit::io::set_command_args(None);
    }
}

/// Run `work` in a worker thread with the GIL released. Ctrl-C (or an exception raised by
/// the progress callback) asks the library to stop; the worker is joined before the
/// exception is raised, so nothing runs on after the call returns.
fn run_detached<T, F>(py: Python<'_>, progress: Option<PyObject>, work: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> anyhow::Result<T> + Send + 'static,
{
    let (ptx, prx) = mpsc::channel();
    let _state = RunState::enter(progress.is_some().then_some(ptx))?;
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::Builder::new()
        .name("rockfit".into())
        .spawn(move || {
            let _ = tx.send(work());
        })
        .map_err(|e| PyRuntimeError::new_err(format!("starting the worker thread: {e}")))?;
    let mut raised: Option<PyErr> = None;
    let mut rx = rx;
    let result = loop {
        // The receiver travels into the GIL-free closure and back (it is Send, not Sync).
        let (got, back) = py.allow_threads(move || (rx.recv_timeout(POLL), rx));
        rx = back;
        if raised.is_none() {
            if let Some(cb) = &progress {
                for (what, done, planned) in prx.try_iter() {
                    if let Err(e) = cb.call1(py, (what, done, planned)) {
                        raised = Some(e);
                        rockfit::interrupt::request_stop();
                        break;
                    }
                }
            }
        }
        if raised.is_none() {
            if let Err(e) = py.check_signals() {
                raised = Some(e);
                rockfit::interrupt::request_stop();
            }
        }
        match got {
            Ok(r) => break r,
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                break Err(anyhow::anyhow!("the worker thread panicked"))
            }
        }
    };
    py.allow_threads(|| worker.join())
        .map_err(|_| PyRuntimeError::new_err("the rockfit worker thread panicked"))?;
    // the last steps, sent after the final poll
    if let (None, Some(cb)) = (&raised, &progress) {
        for (what, done, planned) in prx.try_iter() {
            if let Err(e) = cb.call1(py, (what, done, planned)) {
                raised = Some(e);
                break;
            }
        }
    }
    if let Some(e) = raised {
        return Err(e);
    }
    result.map_err(py_err)
}

/// The paper's Table 4 micro-parameters as JSON.
#[pyfunction]
fn table4() -> PyResult<String> {
    to_json(&MicroParams::paper_table4())
}

/// Micro-parameters from JSON text, checked as a params.json is (`file` names it in
/// errors); answered as JSON with every field.
#[pyfunction]
fn params_parse(file: &str, text: &str) -> PyResult<String> {
    to_json(&MicroParams::parse(file, text).map_err(py_err)?)
}

/// Micro-parameters from a params.json file, checked; answered as JSON.
#[pyfunction]
fn params_read(path: PathBuf) -> PyResult<String> {
    to_json(&MicroParams::read_file(&path).map_err(py_err)?)
}

/// The hash the summaries record for a parameter set (JSON of MicroParams).
#[pyfunction]
fn params_hash(json: &str) -> PyResult<String> {
    let p: MicroParams =
        serde_json::from_str(json).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(p.hash_hex())
}

/// `rockfit simulate TEST` for one seed without writing the outputs: (summary JSON as the
/// CLI writes it, curve JSON, crack JSON). None leaves an option at the command's default;
/// `cache` None reads and writes no sample cache (`--no-cache`).
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (test, seed, sigma3_mpa=None, sigma2_mpa=None, resolution=None, size_mm=None, radius_ratio=None, strain_per_step=None, density_scale=None, max_strain=None, stop_fraction=None, fast_elastic=None, mid_rate=None, seat_mpa=None, threads=None, cache=None, params=None, yes=false, progress=None))]
fn simulate(
    py: Python<'_>,
    test: &str,
    seed: u64,
    sigma3_mpa: Option<f64>,
    sigma2_mpa: Option<f64>,
    resolution: Option<f64>,
    size_mm: Option<f64>,
    radius_ratio: Option<f64>,
    strain_per_step: Option<f64>,
    density_scale: Option<f64>,
    max_strain: Option<f64>,
    stop_fraction: Option<f64>,
    fast_elastic: Option<f64>,
    mid_rate: Option<f64>,
    seat_mpa: Option<f64>,
    threads: Option<usize>,
    cache: Option<PathBuf>,
    params: Option<PathBuf>,
    yes: bool,
    progress: Option<PyObject>,
) -> PyResult<(String, String, String)> {
    use rockfit::virtual_lab::command::{SimulateOptions, Simulation};
    let d = SimulateOptions::default();
    let opts = SimulateOptions {
        test: rockfit::virtual_lab::TestSpec::from_name(test).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown test `{test}` (one of: {})",
                rockfit::virtual_lab::TestSpec::NAMES.join(", ")
            ))
        })?,
        params,
        sigma3_mpa,
        sigma2_mpa,
        resolution,
        size_mm,
        radius_ratio: radius_ratio.unwrap_or(d.radius_ratio),
        seed,
        strain_per_step,
        density_scale,
        max_strain,
        stop_fraction,
        fast_elastic: fast_elastic.unwrap_or(d.fast_elastic),
        mid_rate: mid_rate.unwrap_or(d.mid_rate),
        seat_mpa: seat_mpa.unwrap_or(d.seat_mpa),
        no_cache: cache.is_none(),
        cache: cache.unwrap_or(d.cache.clone()),
        threads,
        yes,
        ..d
    };
    let sim = Simulation::new(opts).map_err(py_err)?;
    run_detached(py, progress, move || {
        let r = sim.run(sim.args.seed)?;
        let summary = rockfit::virtual_lab::output::summary_json(&r, &sim.params)?;
        Ok((
            serde_json::to_string(&summary)?,
            serde_json::to_string(&r.curve)?,
            serde_json::to_string(&r.cracks)?,
        ))
    })
}

/// A lab file read and its macro properties derived: JSON {lab, macro, summary,
/// tensile_mismatches}.
#[pyfunction]
fn read_lab(path: PathBuf) -> PyResult<String> {
    let lab = rockfit::measured::read::read_lab_file(&path).map_err(|e| py_err(e.into()))?;
    let mac = rockfit::measured::MacroProps::from_lab(&lab);
    let mismatches: Vec<_> = mac.tensile_mismatches().into_iter().cloned().collect();
    to_json(&serde_json::json!({
        "lab": lab,
        "macro": mac,
        "summary": mac.summary(),
        "tensile_mismatches": mismatches,
    }))
}

/// `rockfit calibrate` into its output folder: JSON {calibration, run, table}. `command`:
/// the equivalent `rockfit calibrate` arguments, which the report records.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (lab, out, resolution, seeds, seed, tolerance, max_iters, polish_iters, sample_cache, command, model=None, strain_per_step=None, threads=None, fresh=false, start=None, yes=false, progress=None))]
fn calibrate(
    py: Python<'_>,
    lab: PathBuf,
    out: PathBuf,
    resolution: f64,
    seeds: usize,
    seed: u64,
    tolerance: f64,
    max_iters: u64,
    polish_iters: u64,
    sample_cache: PathBuf,
    command: Vec<String>,
    model: Option<&str>,
    strain_per_step: Option<f64>,
    threads: Option<usize>,
    fresh: bool,
    start: Option<PathBuf>,
    yes: bool,
    progress: Option<PyObject>,
) -> PyResult<String> {
    use rockfit::calibrate::{CalibrateOptions, Model};
    let args = CalibrateOptions {
        lab,
        out: Some(out),
        resolution,
        seeds,
        seed,
        tolerance,
        max_iters,
        polish_iters,
        start,
        model: model
            .map(Model::from_id)
            .transpose()
            .map_err(PyValueError::new_err)?,
        strain_per_step,
        threads,
        fresh,
        sample_cache,
        yes,
        ..Default::default()
    };
    rockfit::calibrate::command::validate(&args).map_err(py_err)?;
    let command = [vec!["calibrate".to_string()], command].concat();
    let json = run_detached(py, progress, move || {
        let _command = CommandArgs::set(command);
        let (cal, run) = rockfit::calibrate::command::run_calibration(&args, false)?;
        let lab = rockfit::measured::read::read_lab_file(&args.lab)?;
        let mac = rockfit::measured::MacroProps::from_lab(&lab);
        let table = rockfit::calibrate::report::table_md(&lab, &mac, &cal, &run);
        Ok(serde_json::to_string(&serde_json::json!({
            "calibration": cal,
            "run": run,
            "table": table,
        }))?)
    })?;
    Ok(json)
}

/// `rockfit diagnose`: the diagnosis as JSON (the base model's curves left out). `command`:
/// the equivalent `rockfit diagnose` arguments, which the report records.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (lab, out, seed, select, max_iters, polish_iters, sample_cache, command, calibration=None, resolution=None, seeds=None, calibration_seeds=None, candidates=None, threads=None, yes=false, progress=None))]
fn diagnose(
    py: Python<'_>,
    lab: PathBuf,
    out: PathBuf,
    seed: u64,
    select: &str,
    max_iters: u64,
    polish_iters: u64,
    sample_cache: PathBuf,
    command: Vec<String>,
    calibration: Option<PathBuf>,
    resolution: Option<f64>,
    seeds: Option<usize>,
    calibration_seeds: Option<usize>,
    candidates: Option<Vec<String>>,
    threads: Option<usize>,
    yes: bool,
    progress: Option<PyObject>,
) -> PyResult<String> {
    use rockfit::diagnose::command::DiagnoseOptions;
    let args = DiagnoseOptions {
        lab,
        calibration,
        resolution,
        seeds,
        calibration_seeds,
        seed,
        out: Some(out),
        select: rockfit::diagnose::select::Select::from_id(select)
            .map_err(PyValueError::new_err)?,
        candidates,
        max_iters,
        polish_iters,
        threads,
        sample_cache,
        yes,
        ..Default::default()
    };
    rockfit::diagnose::command::validate(&args).map_err(py_err)?;
    let command = [vec!["diagnose".to_string()], command].concat();
    run_detached(py, progress, move || {
        let _command = CommandArgs::set(command);
        let d = rockfit::diagnose::command::run_diagnosis(&args)?;
        let mut v = serde_json::to_value(&d)?;
        if let Some(o) = v.as_object_mut() {
            o.remove("base_stats");
            o.insert("cause_ids".into(), d.cause_ids().into());
        }
        Ok(serde_json::to_string(&v)?)
    })
}

/// A stress table from a CSV file, or from arrays as CSV text (so the same checks and
/// messages apply; the text's line n + 2 holds element n).
fn stress_table(
    path: Option<PathBuf>,
    triples: Option<Vec<(f64, f64, f64)>>,
    sigma2_below_sigma3: &str,
) -> anyhow::Result<StressTable> {
    let opts = ReadOptions {
        sigma2_below_sigma3: match sigma2_below_sigma3 {
            "clamp" => Sigma2BelowSigma3::Clamp,
            "refuse" => Sigma2BelowSigma3::Refuse,
            o => anyhow::bail!("sigma2_below_sigma3 must be `clamp` or `refuse`, got `{o}`"),
        },
        ..Default::default()
    };
    Ok(match (path, triples) {
        (Some(p), _) => StressTable::read_csv(&p, &opts)?,
        (None, Some(t)) => {
            let mut text = String::from("sigma3_mpa,sigma2_mpa,sigma1_mpa\n");
            for (s3, s2, s1) in t {
                text.push_str(&format!("{s3:?},{s2:?},{s1:?}\n"));
            }
            StressTable::parse_csv("arrays (element n on line n + 2)", &text, &opts)?
        }
        (None, None) => anyhow::bail!("no stress table: give a CSV path or the three arrays"),
    })
}

/// Every chosen criterion fitted in both modes, as `rockfit fit --no-stability` fits a
/// table (its checks and messages): JSON {table, fits}.
#[pyfunction]
#[pyo3(signature = (path, triples, criteria, grid, sigma2_below_sigma3))]
fn fit(
    py: Python<'_>,
    path: Option<PathBuf>,
    triples: Option<Vec<(f64, f64, f64)>>,
    criteria: Vec<String>,
    grid: usize,
    sigma2_below_sigma3: &str,
) -> PyResult<String> {
    let s2 = sigma2_below_sigma3.to_string();
    run_detached(py, None, move || {
        let args = rockfit::stability::fit_command::FitCommandOptions {
            // the one table, by the name its messages give
            data: vec![path
                .clone()
                .unwrap_or_else(|| PathBuf::from("arrays (element n on line n + 2)"))],
            grid,
            criteria,
            no_stability: true,
            ..Default::default()
        };
        let kinds = rockfit::stability::fit_command::validate(&args)?;
        let table = stress_table(path, triples, &s2)?;
        rockfit::stability::fit_command::check_table(&args, &kinds, &table)?;
        let (kinds, left_out) = rockfit::criteria::command::testable_kinds(
            &kinds,
            table.distinct_states(),
            &table.source,
        );
        let opts = rockfit::criteria::FitOptions {
            kinds,
            grid_n: grid,
            ..Default::default()
        };
        let mut fits = rockfit::criteria::fit_all(&table, &opts);
        fits.failures.extend(left_out);
        Ok(serde_json::to_string(
            &serde_json::json!({"table": table, "fits": fits}),
        )?)
    })
}

/// The stability studies, as `rockfit stability` runs them (its checks and messages; the
/// `limited_lowest` None is the paper's 3): JSON {table, report, markdown}.
#[allow(clippy::too_many_arguments)]
#[pyfunction]
#[pyo3(signature = (path, triples, criteria, grid, sigma2_below_sigma3, limited_lowest, k_folds, bootstrap, leave_one_out, seed, progress=None))]
fn stability(
    py: Python<'_>,
    path: Option<PathBuf>,
    triples: Option<Vec<(f64, f64, f64)>>,
    criteria: Vec<String>,
    grid: usize,
    sigma2_below_sigma3: &str,
    limited_lowest: Option<usize>,
    k_folds: usize,
    bootstrap: usize,
    leave_one_out: bool,
    seed: u64,
    progress: Option<PyObject>,
) -> PyResult<String> {
    let s2 = sigma2_below_sigma3.to_string();
    run_detached(py, progress, move || {
        let args = rockfit::stability::command::StabilityOptions {
            limited_lowest,
            k_folds,
            bootstrap,
            no_leave_one_out: !leave_one_out,
            seed,
            grid,
            criteria,
            ..Default::default()
        };
        let kinds = rockfit::stability::command::validate(&args)?;
        let table = stress_table(path, triples, &s2)?;
        let (kinds, _) = rockfit::stability::command::check_table(&args, &kinds, &table)?;
        let opts = rockfit::stability::command::study_options(&args, kinds);
        let rep = rockfit::stability::run(&table, &opts);
        let md = rockfit::stability::report::markdown(&rep);
        Ok(serde_json::to_string(
            &serde_json::json!({"table": table, "report": rep, "markdown": md}),
        )?)
    })
}

/// σ1 at failure of a fitted criterion (its `model` JSON) for each (σ2, σ3), MPa; NaN where
/// no σ1 ≥ σ2 satisfies it.
#[pyfunction]
fn predict(model: &str, sigma2_mpa: Vec<f64>, sigma3_mpa: Vec<f64>) -> PyResult<Vec<f64>> {
    let m: rockfit::criteria::Model =
        serde_json::from_str(model).map_err(|e| PyValueError::new_err(format!("model: {e}")))?;
    if sigma2_mpa.len() != sigma3_mpa.len() {
        return Err(PyValueError::new_err(format!(
            "sigma2 and sigma3 must have the same length, got {} and {}",
            sigma2_mpa.len(),
            sigma3_mpa.len()
        )));
    }
    Ok(sigma2_mpa
        .iter()
        .zip(&sigma3_mpa)
        .map(|(&s2, &s3)| {
            let p = m.predict(s2, s3);
            if p.flagged {
                f64::NAN
            } else {
                p.sigma1_mpa
            }
        })
        .collect())
}

/// The criteria's slugs and labels, in the library's order.
#[pyfunction]
fn criteria() -> Vec<(String, String)> {
    CriterionKind::ALL
        .iter()
        .map(|k| (k.slug().to_string(), k.label().to_string()))
        .collect()
}

#[pymodule]
fn _rockfit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(table4, m)?)?;
    m.add_function(wrap_pyfunction!(params_parse, m)?)?;
    m.add_function(wrap_pyfunction!(params_read, m)?)?;
    m.add_function(wrap_pyfunction!(params_hash, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(read_lab, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(diagnose, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    m.add_function(wrap_pyfunction!(criteria, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
