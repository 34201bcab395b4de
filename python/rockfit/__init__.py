"""rockfit from Python: virtual rock tests on a bonded-particle (DEM) model, calibration to
lab data, failure-criteria fits, stability studies and diagnosis.

The functions mirror the ``rockfit`` commands and run the same library code, so a result
is bit for bit the one the command writes for the same inputs and seeds. Units are in the
names (``_pa``, ``_mpa``, ``_m``). Long runs release the GIL, stop on Ctrl-C with
``KeyboardInterrupt``, and report progress through ``progress`` (True: lines on
``sys.stderr``; False: silent; a callable: ``progress(what, done, planned)``). Bad input
raises ``ValueError`` with the command's message (file, line and field).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import time
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _rockfit

__version__ = _rockfit.__version__

__all__ = [
    "MicroParams",
    "TestResult",
    "Record",
    "Lab",
    "Fit",
    "FitResult",
    "Stability",
    "Calibration",
    "Diagnosis",
    "table4",
    "simulate",
    "read_lab",
    "calibrate",
    "fit",
    "stability",
    "diagnose",
    "criteria",
    "TESTS",
    "CURVE_COLUMNS",
]

PathLike = Union[str, "os.PathLike[str]"]
Progress = Union[bool, Callable[[str, int, int], Any]]

#: The tests of :func:`simulate` (the command's names).
TESTS = ("ucs", "triaxial", "true-triaxial", "brazilian")

#: The columns of the command's curve CSV, in its order and units.
CURVE_COLUMNS = (
    "step",
    "axial_strain",
    "strain_x",
    "strain_y",
    "lateral_strain",
    "axial_stress_mpa",
    "stress_x_mpa",
    "stress_y_mpa",
    "sphere_axial_mpa",
    "sphere_x_mpa",
    "sphere_y_mpa",
    "cracks_tension",
    "cracks_shear",
    "platen_force_n",
    "core_strain_x",
    "core_strain_y",
    "core_strain_z",
)


class Record:
    """A JSON object of the library as attributes (nested objects are Records too);
    ``to_dict()`` gives the plain data back."""

    __slots__ = ("_data",)

    def __init__(self, data: Mapping[str, Any]):
        object.__setattr__(self, "_data", dict(data))

    def __getattr__(self, name: str) -> Any:
        try:
            return _wrap(self._data[name])
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no field {name!r} (fields: {', '.join(self._data)})"
            ) from None

    def __getitem__(self, name: str) -> Any:
        return _wrap(self._data[name])

    def __contains__(self, name: object) -> bool:
        return name in self._data

    def __dir__(self) -> Iterable[str]:
        return list(self._data) + [a for a in type(self).__dict__ if not a.startswith("_")]

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Record) and self._data == other._data

    def keys(self) -> Iterable[str]:
        return self._data.keys()

    def to_dict(self) -> dict:
        """The plain (JSON) data."""
        return json.loads(json.dumps(self._data))

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={_short(v)}" for k, v in self._data.items())
        return f"{type(self).__name__}({body})"


def _wrap(v: Any) -> Any:
    if isinstance(v, dict):
        return Record(v)
    if isinstance(v, list):
        return [_wrap(x) for x in v]
    return v


def _short(v: Any) -> str:
    r = repr(v)
    return r if len(r) <= 60 else r[:57] + "..."


# --- progress ---------------------------------------------------------------------------


class _StderrProgress:
    """``progress=True``: a line on sys.stderr (a notebook shows it) when a stage starts
    or ends, and every few seconds in between."""

    EVERY_S = 5.0

    def __init__(self):
        self.what: Optional[str] = None
        self.last = 0.0

    def __call__(self, what: str, done: int, planned: int) -> None:
        now = time.monotonic()
        end = planned > 0 and done >= planned
        if what != self.what or end or now - self.last >= self.EVERY_S:
            line = f"{what} {done}/{planned}" if planned else what
            print(f"progress: {line}", file=sys.stderr, flush=True)
            self.what, self.last = what, now


def _progress(progress: Progress) -> Optional[Callable[[str, int, int], Any]]:
    if progress is True:
        return _StderrProgress()
    if progress is False or progress is None:
        return None
    if callable(progress):
        return progress
    raise TypeError(f"progress must be True, False or a callable, got {progress!r}")


# --- micro-parameters ---------------------------------------------------------------------


class MicroParams(Record):
    """Micro-parameters of the particle model, checked with the bounds and messages of a
    params.json file (missing fields take the paper's Table 4).

    ``MicroParams({"friction": 0.5})``, ``MicroParams("params.json")`` or
    ``MicroParams.from_file(path)``; :meth:`replace` gives a checked copy with some
    fields changed. Fields are attributes with their units in the names
    (``contact_modulus_pa``, ``contact_stiffness_ratio`` = kr, ...).
    """

    __slots__ = ()

    def __init__(self, fields: Union[Mapping[str, Any], PathLike, "MicroParams", None] = None):
        if fields is None:
            data = json.loads(_rockfit.table4())
        elif isinstance(fields, MicroParams):
            data = fields._data
        elif isinstance(fields, Mapping):
            try:
                text = json.dumps(dict(fields), allow_nan=False)
            except (TypeError, ValueError) as e:
                raise ValueError(f"params dict: not JSON data: {e}") from None
            data = json.loads(_rockfit.params_parse("<dict>", text))
        elif isinstance(fields, (str, os.PathLike)):
            data = json.loads(_rockfit.params_read(os.fspath(fields)))
        else:
            raise TypeError(
                f"MicroParams takes a dict, a params.json path or None, got {type(fields).__name__}"
            )
        super().__init__(data)

    @classmethod
    def from_file(cls, path: PathLike) -> "MicroParams":
        """Read and check a params.json (as ``--params`` does)."""
        return cls(os.fspath(path))

    @classmethod
    def table4(cls) -> "MicroParams":
        """The paper's Table 4 (Mehranpour & Kulatilake 2016, the GAA rock)."""
        return cls(None)

    def replace(self, **changes: Any) -> "MicroParams":
        """A checked copy with these fields changed."""
        d = self.to_dict()
        d.update(changes)
        return MicroParams(d)

    @property
    def hash(self) -> str:
        """The parameter hash the summaries record (``params_hash``)."""
        return _rockfit.params_hash(json.dumps(self._data))

    def to_json(self) -> str:
        """The parameters as params.json text."""
        return json.dumps(self._data, indent=2)

    def save(self, path: PathLike) -> None:
        """Write a params.json that ``rockfit simulate --params`` reads."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.to_json() + "\n")


def table4() -> MicroParams:
    """The paper's Table 4 micro-parameters (the defaults of every command)."""
    return MicroParams(None)


# --- simulate -----------------------------------------------------------------------------


class TestResult(Record):
    """One virtual test: the summary JSON's keys as attributes with the same names and
    units (``peak_stress_pa``, ``young_modulus_pa``, ``poisson_ratio``,
    ``tensile_strength_pa``, ``cracks_at_peak``, ``sample_info``, ...), the curve as NumPy
    arrays (``curve[column]`` or ``curve_column`` attributes, the columns of the curve CSV
    in its units), and the crack log as arrays (``cracks``)."""

    __test__ = False  # not a pytest class
    __slots__ = ("curve", "cracks")

    def __init__(self, summary: Mapping[str, Any], curve: Sequence[Mapping[str, Any]],
                 cracks: Sequence[Mapping[str, Any]]):
        super().__init__(summary)
        object.__setattr__(self, "curve", _curve_arrays(curve))
        object.__setattr__(self, "cracks", _crack_arrays(cracks))

    @property
    def summary(self) -> dict:
        """The summary JSON the command writes (``<stem>_summary.json``), as plain data."""
        return self.to_dict()

    @property
    def params(self) -> MicroParams:
        """The micro-parameters of the run."""
        return MicroParams(self._data["micro_params"])

    def to_pandas(self):
        """The curve as a pandas DataFrame (the curve CSV's columns); needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("TestResult.to_pandas needs pandas: pip install pandas") from e
        return pd.DataFrame({c: self.curve[c] for c in CURVE_COLUMNS})

    def __repr__(self) -> str:
        d = self._data
        t = d.get("tensile_strength_pa")
        what = (f"tensile_strength_pa={t:.6g}" if t is not None
                else f"peak_stress_pa={d['peak_stress_pa']:.6g}, young_modulus_pa={d['young_modulus_pa']:.6g}")
        return f"TestResult({d['test']!r}, {what}, {len(self.curve['step'])} curve points)"


def _curve_arrays(curve: Sequence[Mapping[str, Any]]) -> dict:
    def col(key: str, dtype=float) -> np.ndarray:
        return np.array([p[key] for p in curve], dtype=dtype)

    # The CSV's MPa columns are the Pa values times 1e-6, the same multiplication as the
    # command's (before it rounds them to 6 decimals).
    mpa = lambda key: col(key) * 1e-6  # noqa: E731
    core = np.array([p["core_strain"] for p in curve], dtype=float).reshape(-1, 3)
    return {
        "step": col("step", np.int64),
        "axial_strain": col("axial_strain"),
        "strain_x": col("strain_x"),
        "strain_y": col("strain_y"),
        "lateral_strain": col("lateral_strain"),
        "axial_stress_mpa": mpa("axial_stress_pa"),
        "stress_x_mpa": mpa("stress_x_pa"),
        "stress_y_mpa": mpa("stress_y_pa"),
        "sphere_axial_mpa": mpa("sphere_axial_pa"),
        "sphere_x_mpa": mpa("sphere_x_pa"),
        "sphere_y_mpa": mpa("sphere_y_pa"),
        "cracks_tension": col("cracks_tension", np.int64),
        "cracks_shear": col("cracks_shear", np.int64),
        "platen_force_n": col("platen_force_n"),
        "core_strain_x": core[:, 0].copy(),
        "core_strain_y": core[:, 1].copy(),
        "core_strain_z": core[:, 2].copy(),
    }


def _crack_arrays(cracks: Sequence[Mapping[str, Any]]) -> dict:
    pos = np.array([c["position_m"] for c in cracks], dtype=float).reshape(-1, 3)
    nrm = np.array([c["normal"] for c in cracks], dtype=float).reshape(-1, 3)
    return {
        "x_m": pos[:, 0].copy(), "y_m": pos[:, 1].copy(), "z_m": pos[:, 2].copy(),
        "nx": nrm[:, 0].copy(), "ny": nrm[:, 1].copy(), "nz": nrm[:, 2].copy(),
        "tensile": np.array([c["tensile"] for c in cracks], dtype=bool),
        "radius_m": np.array([c["radius_m"] for c in cracks], dtype=float),
        "strain": np.array([c["strain"] for c in cracks], dtype=float),
        "step": np.array([c["step"] for c in cracks], dtype=np.int64),
    }


def _num(name: str, v: Any) -> float:
    """A number of an option (the library checks its range)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number, got {type(v).__name__}")
    return float(v)


def _int(name: str, v: Any) -> int:
    """A count or seed of an option: a whole number ≥ 0 (the library checks its range)."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(v).__name__}")
    if v < 0:
        raise ValueError(f"{name} must be a whole number ≥ 0, got {int(v)}")
    return int(v)


def _arg(v: Any) -> str:
    """A checked option's value as the command line's text (repr: the shortest exact form)."""
    return repr(float(v)) if isinstance(v, (float, np.floating)) else str(v)


class _ParamsFile:
    """The ``--params`` path of a params argument (a temporary file for a MicroParams)."""

    def __init__(self, params: Union[MicroParams, Mapping[str, Any], PathLike, None]):
        self.tmp: Optional[str] = None
        if params is None:
            self.path = None
        elif isinstance(params, (str, os.PathLike)):
            self.path = os.fspath(params)
        else:
            p = params if isinstance(params, MicroParams) else MicroParams(params)
            fd, self.tmp = tempfile.mkstemp(prefix="rockfit_params_", suffix=".json")
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(p.to_json())
            self.path = self.tmp

    def __enter__(self):
        return self.path

    def __exit__(self, *exc):
        if self.tmp:
            os.unlink(self.tmp)


def simulate(
    test: str,
    params: Union[MicroParams, Mapping[str, Any], PathLike, None] = None,
    *,
    resolution: Optional[float] = 10,
    seed: int = 1,
    sigma3_mpa: float = 0.0,
    sigma2_mpa: Optional[float] = None,
    threads: Optional[int] = None,
    size_mm: Optional[float] = None,
    radius_ratio: Optional[float] = None,
    strain_per_step: Optional[float] = None,
    density_scale: Optional[float] = None,
    max_strain: Optional[float] = None,
    stop_fraction: Optional[float] = None,
    fast_elastic: Optional[float] = None,
    mid_rate: Optional[float] = None,
    seat_mpa: Optional[float] = None,
    cache: Optional[PathLike] = None,
    yes: bool = False,
    progress: Progress = True,
) -> TestResult:
    """Run one virtual test, as ``rockfit simulate TEST`` does, and return its result.

    ``test``: ``"ucs"``, ``"triaxial"`` (σ2 = σ3 = ``sigma3_mpa``), ``"true-triaxial"``
    (``sigma3_mpa``, ``sigma2_mpa``; default σ3) or ``"brazilian"``. ``params``: a
    :class:`MicroParams`, a dict of fields, a params.json path, or None (Table 4).
    ``resolution``: cube side (disc diameter) over Dmin; None takes the one a calibrated
    params file records, else the command's 15. The other options are the command's
    (``--size-mm``, ``--radius-ratio``, ...; None leaves its default). ``cache``: the
    sample cache folder (None: packings are kept in memory only, none read or written on
    disk). ``yes``: run past the caps that keep a run within about an hour of CPU
    (``--yes``). Nothing else is written. Options out of range raise ValueError with the
    command's message (naming its ``--option``).
    """
    if not isinstance(test, str):
        raise TypeError(f"test must be one of {', '.join(TESTS)}, got {test!r}")
    if test not in TESTS:
        raise ValueError(f"unknown test {test!r} (one of: {', '.join(TESTS)})")
    confined = test in ("triaxial", "true-triaxial")
    opts = {
        "sigma2_mpa": sigma2_mpa, "resolution": resolution, "size_mm": size_mm,
        "radius_ratio": radius_ratio, "strain_per_step": strain_per_step,
        "density_scale": density_scale, "max_strain": max_strain,
        "stop_fraction": stop_fraction, "fast_elastic": fast_elastic,
        "mid_rate": mid_rate, "seat_mpa": seat_mpa,
    }
    opts = {k: _num(k, v) for k, v in opts.items() if v is not None}
    if confined or sigma3_mpa != 0.0:
        opts["sigma3_mpa"] = _num("sigma3_mpa", sigma3_mpa)
    if threads is not None:
        opts["threads"] = _int("threads", threads)
    if cache is not None:
        opts["cache"] = os.fspath(cache)
    if yes:
        opts["yes"] = True
    seed = _int("seed", seed)
    with _ParamsFile(params) as path:
        s, c, k = _rockfit.simulate(test, seed, params=path, progress=_progress(progress), **opts)
    return TestResult(json.loads(s), json.loads(c), json.loads(k))


# --- lab files ----------------------------------------------------------------------------


class Lab(Record):
    """A lab file (``lab``: its tests as read) and the macro properties derived from it
    (``macro``: UCS, E, ν, σt, c, φ, each with its mean, standard deviation and count
    where a Stat), ``summary`` (the command's text) and ``tensile_mismatches``."""

    __slots__ = ()

    @property
    def name(self) -> str:
        """The rock's name."""
        return self._data["lab"]["name"]


def read_lab(path: PathLike) -> Lab:
    """Read a lab data file (format: lab_data/README.md) and derive the macro properties
    with their scatter, as ``rockfit calibrate`` does before calibrating."""
    return Lab(json.loads(_rockfit.read_lab(os.fspath(path))))


# --- criteria -----------------------------------------------------------------------------


def criteria() -> list:
    """The failure criteria: (slug, label) pairs; slugs are what ``criteria=`` takes."""
    return [tuple(c) for c in _rockfit.criteria()]


def _table_args(sigma3, sigma2, sigma1):
    """(path, triples) of a stress-table argument: a CSV path, or three arrays in MPa."""
    if isinstance(sigma3, (str, os.PathLike)):
        if sigma2 is not None or sigma1 is not None:
            raise TypeError("give either a CSV path or the three arrays sigma3, sigma2, sigma1")
        return os.fspath(sigma3), None
    if sigma2 is None or sigma1 is None:
        raise TypeError("fit needs sigma3, sigma2 and sigma1 (MPa), or one CSV path")
    cols = []
    for name, a in (("sigma3", sigma3), ("sigma2", sigma2), ("sigma1", sigma1)):
        v = np.asarray(a, dtype=float)
        if v.ndim != 1:
            raise ValueError(f"{name} must be one-dimensional, got shape {v.shape}")
        cols.append(v)
    if not (len(cols[0]) == len(cols[1]) == len(cols[2])):
        raise ValueError(
            f"sigma3, sigma2 and sigma1 must have the same length, got {len(cols[0])}, {len(cols[1])}, {len(cols[2])}"
        )
    return None, [(float(a), float(b), float(c)) for a, b, c in zip(*cols)]


def _criteria_list(criteria: Optional[Iterable[str]]) -> list:
    if criteria is None:
        return []
    if isinstance(criteria, str):
        return [c for c in criteria.split(",") if c.strip()]
    return [str(c) for c in criteria]


class Fit(Record):
    """One criterion fitted in one mode: ``criterion`` (slug), ``label``, ``mode``
    (``"paper"`` or ``"direct"``), ``params`` (a list of name/value/unit records),
    ``values`` ({name: value}), ``equation``, ``rmse_mpa``, ``n_points``,
    ``flagged_rows`` and per-point ``points``."""

    __slots__ = ()

    @property
    def values(self) -> dict:
        """The fitted parameters as {name: value} (units in :attr:`params`)."""
        return {p["name"]: p["value"] for p in self._data["params"]}

    def predict(self, sigma3, sigma2=None) -> np.ndarray:
        """σ1 at failure (MPa) of the fitted criterion at these σ3 and σ2 (MPa; σ2
        defaults to σ3, the conventional triaxial state), by the library's root solve;
        NaN where no σ1 ≥ σ2 satisfies it. Shapes broadcast."""
        s3 = np.asarray(sigma3, dtype=float)
        s2 = s3 if sigma2 is None else np.asarray(sigma2, dtype=float)
        s3, s2 = np.broadcast_arrays(s3, s2)
        out = _rockfit.predict(json.dumps(self._data["model"]), s2.ravel().tolist(), s3.ravel().tolist())
        return np.array(out, dtype=float).reshape(s3.shape)

    def __repr__(self) -> str:
        vals = ", ".join(f"{p['name']}={p['value']:.6g} {p['unit']}".rstrip() for p in self._data["params"])
        return f"Fit({self._data['criterion']}, {self._data['mode']}, rmse_mpa={self._data['rmse_mpa']:.6g}; {vals})"


class FitResult(Record):
    """The fits of one table (``fits``: a list of :class:`Fit`, the chosen mode(s)),
    ``failures`` (criteria that could not be fitted, and why), ``table`` and lookups
    ``get(criterion, mode)``, ``best()``."""

    __slots__ = ()

    def __init__(self, data: Mapping[str, Any], mode: str):
        fits = [f for f in data["fits"]["fits"] if mode == "both" or f["mode"] == mode]
        d = dict(data["fits"])
        d["fits"] = fits
        d["table"] = data["table"]
        super().__init__(d)

    @property
    def fits(self) -> list:
        return [Fit(f) for f in self._data["fits"]]

    def get(self, criterion: str, mode: str = "direct") -> Fit:
        """The fit of a criterion (slug) in a mode."""
        for f in self._data["fits"]:
            if f["criterion"] == criterion and f["mode"] == mode:
                return Fit(f)
        raise KeyError(f"no {mode} fit of {criterion!r}")

    def best(self) -> Fit:
        """The fit with the least RMSE."""
        return Fit(min(self._data["fits"], key=lambda f: f["rmse_mpa"]))

    def __iter__(self):
        return iter(self.fits)

    def __len__(self) -> int:
        return len(self._data["fits"])

    def __repr__(self) -> str:
        return f"FitResult({len(self)} fits on {self._data['n_points']} points of {self._data['source']})"


def fit(
    sigma3,
    sigma2=None,
    sigma1=None,
    criteria: Optional[Iterable[str]] = None,
    mode: str = "direct",
    *,
    grid: int = 100,
    sigma2_below_sigma3: str = "clamp",
) -> FitResult:
    """Fit the failure criteria to principal stresses at failure (MPa, compression
    positive, σ1 ≥ σ2 ≥ σ3), as ``rockfit fit`` does (its grid and options).

    ``sigma3, sigma2, sigma1``: arrays, or ``sigma3`` a CSV path with columns sigma3_mpa,
    sigma2_mpa, sigma1_mpa. ``criteria``: slugs (see :func:`criteria`), default all that
    the table can test. ``mode``: ``"direct"`` (least squares on σ1), ``"paper"`` (the
    paper's linearised fits) or ``"both"``. Bad rows raise ValueError naming the line
    (for arrays, element n is on line n + 2) and the column.
    """
    if mode not in ("direct", "paper", "both"):
        raise ValueError(f"mode must be 'direct', 'paper' or 'both', got {mode!r}")
    path, triples = _table_args(sigma3, sigma2, sigma1)
    data = json.loads(_rockfit.fit(path, triples, _criteria_list(criteria), _int("grid", grid),
                                   sigma2_below_sigma3))
    return FitResult(data, mode)


class Stability(Record):
    """The stability studies of a table (``limited``, ``leave_level_out``,
    ``leave_one_out``, ``k_fold``, ``bootstrap``, ``ranking``, ``notes``, as
    stability.json holds them) and ``markdown``, the report the command prints."""

    __slots__ = ()


def stability(
    sigma3,
    sigma2=None,
    sigma1=None,
    criteria: Optional[Iterable[str]] = None,
    *,
    limited_lowest: Optional[int] = None,
    k_folds: int = 5,
    bootstrap: int = 100,
    leave_one_out: bool = True,
    seed: int = 20160203,
    grid: int = 30,
    sigma2_below_sigma3: str = "clamp",
    progress: Progress = True,
) -> Stability:
    """The stability studies of the criteria on a stress table, as ``rockfit stability``
    runs them (same defaults): limited data, leave-level-out, leave-one-out, k-fold and
    bootstrap, and the ranking by predictive error. Table arguments as for :func:`fit`."""
    path, triples = _table_args(sigma3, sigma2, sigma1)
    data = json.loads(_rockfit.stability(
        path, triples, _criteria_list(criteria), _int("grid", grid), sigma2_below_sigma3,
        None if limited_lowest is None else _int("limited_lowest", limited_lowest),
        _int("k_folds", k_folds), _int("bootstrap", bootstrap), bool(leave_one_out),
        _int("seed", seed),
        _progress(progress)))
    d = dict(data["report"])
    d["markdown"] = data["markdown"]
    d["table"] = data["table"]
    return Stability(d)


# --- calibrate and diagnose ---------------------------------------------------------------


class _OutDir:
    """The output folder of a command: the one given, or a temporary one removed after."""

    def __init__(self, out: Optional[PathLike], prefix: str):
        self.tmp = out is None
        self.path = tempfile.mkdtemp(prefix=prefix) if out is None else os.fspath(out)

    def __enter__(self):
        return self.path

    def __exit__(self, *exc):
        if self.tmp:
            shutil.rmtree(self.path, ignore_errors=True)


class Calibration(Record):
    """A calibration: ``params`` (the calibrated :class:`MicroParams`, with their
    provenance, as params.json holds them), ``table`` (the Markdown table of lab against
    model the command prints), ``calibration`` (targets, stages, model properties,
    polish, limits) and ``run`` (resolution, seeds, tests computed, wall time), and
    ``out``, the report folder (None when it was temporary)."""

    __slots__ = ()

    @property
    def params(self) -> MicroParams:
        return MicroParams(self._data["params"])


def calibrate(
    lab: PathLike,
    out: Optional[PathLike] = None,
    *,
    resolution: float = 10.0,
    seeds: int = 3,
    seed: int = 1,
    tolerance: float = 0.02,
    max_iters: int = 10,
    polish_iters: int = 2,
    start: Union[MicroParams, Mapping[str, Any], PathLike, None] = None,
    model: Optional[str] = None,
    strain_per_step: Optional[float] = None,
    threads: Optional[int] = None,
    fresh: bool = False,
    sample_cache: PathLike = "cache/samples",
    yes: bool = False,
    progress: Progress = True,
) -> Calibration:
    """Calibrate the micro-parameters to a lab file, as ``rockfit calibrate`` does (same
    stages, defaults and checkpoint): the report, params.json and checkpoint go to
    ``out`` (a rerun resumes from it), or, when ``out`` is None, to a temporary folder
    removed afterwards. Takes minutes to hours: Ctrl-C stops it (what finished stays in
    the checkpoint of ``out``). ``yes``: run past the seed cap (``--yes``)."""
    opts = dict(resolution=_num("resolution", resolution), seeds=_int("seeds", seeds),
                seed=_int("seed", seed), tolerance=_num("tolerance", tolerance),
                max_iters=_int("max_iters", max_iters),
                polish_iters=_int("polish_iters", polish_iters),
                sample_cache=os.fspath(sample_cache))
    # the equivalent command line, which the report records (numbers as they were given)
    argv = ["--lab", os.fspath(lab), "--resolution", _arg(resolution), "--seeds", _arg(seeds),
            "--seed", _arg(seed), "--tolerance", _arg(tolerance), "--max-iters", _arg(max_iters),
            "--polish-iters", _arg(polish_iters), "--sample-cache", opts["sample_cache"]]
    if model is not None:
        opts["model"] = str(model)
        argv += ["--model", opts["model"]]
    if strain_per_step is not None:
        opts["strain_per_step"] = _num("strain_per_step", strain_per_step)
        argv += ["--strain-per-step", _arg(strain_per_step)]
    if threads is not None:
        opts["threads"] = _int("threads", threads)
        argv += ["--threads", _arg(opts["threads"])]
    if fresh:
        opts["fresh"] = True
        argv += ["--fresh"]
    if yes:
        opts["yes"] = True
        argv += ["--yes"]
    with _OutDir(out, "rockfit_calibration_") as dir_, _ParamsFile(start) as start_path:
        argv += ["--out", dir_]
        if start_path is not None:
            argv += ["--start", start_path]
        data = json.loads(_rockfit.calibrate(os.fspath(lab), dir_, command=argv, start=start_path,
                                             progress=_progress(progress), **opts))
        data["params"] = json.loads(_rockfit.params_read(os.path.join(dir_, "params.json")))
        data["out"] = None if out is None else dir_
    return Calibration(data)


class Diagnosis(Record):
    """A diagnosis: ``verdict`` (text), ``observations`` (each lab observation against
    the model: value, model, z, flagged, ...), ``causes`` (the named causes with their
    evidence), ``cause_ids``, ``candidates`` (the extensions calibrated and scored,
    ranked), ``accepted`` (the accepted candidate or None), ``not_tried``,
    ``base_limits``, ``unchecked``, ``assumptions`` and ``base_params``."""

    __slots__ = ()

    @property
    def accepted(self) -> Optional[Record]:
        for c in self._data["candidates"]:
            if c.get("accepted"):
                return Record(c)
        return None

    @property
    def base_params(self) -> MicroParams:
        return MicroParams(self._data["base_params"])


def diagnose(
    lab: PathLike,
    *,
    calibration: Optional[PathLike] = None,
    out: Optional[PathLike] = None,
    resolution: Optional[float] = None,
    seeds: Optional[int] = None,
    calibration_seeds: Optional[int] = None,
    seed: int = 101,
    select: str = "auto",
    candidates: Optional[Iterable[str]] = None,
    max_iters: int = 10,
    polish_iters: int = 2,
    threads: Optional[int] = None,
    sample_cache: PathLike = "cache/samples",
    yes: bool = False,
    progress: Progress = True,
) -> Diagnosis:
    """What the calibrated model gets wrong against a lab file, why, and the extension
    that fixes it, as ``rockfit diagnose`` does (same options and defaults; the base
    calibration from ``calibration``'s params.json, else reports/calibration/<rock>, else
    calibrated into OUT/base). Report and checkpoint go to ``out``, or, when None, to a
    temporary folder removed afterwards. ``select``: ``"auto"``, ``"all"`` or ``"none"``
    (name the causes only, no candidate calibrations). ``yes``: run past the seed cap
    (``--yes``)."""
    opts = dict(seed=_int("seed", seed), select=str(select),
                max_iters=_int("max_iters", max_iters),
                polish_iters=_int("polish_iters", polish_iters),
                sample_cache=os.fspath(sample_cache))
    # the equivalent command line, which the report records
    argv = ["--lab", os.fspath(lab)]
    for k in ("seed", "select", "max_iters", "polish_iters", "sample_cache"):
        argv += ["--" + k.replace("_", "-"), _arg(opts[k])]
    if calibration is not None:
        opts["calibration"] = os.fspath(calibration)
        argv += ["--calibration", opts["calibration"]]
    if resolution is not None:
        opts["resolution"] = _num("resolution", resolution)
        argv += ["--resolution", _arg(resolution)]
    if seeds is not None:
        opts["seeds"] = _int("seeds", seeds)
        argv += ["--seeds", _arg(opts["seeds"])]
    if calibration_seeds is not None:
        opts["calibration_seeds"] = _int("calibration_seeds", calibration_seeds)
        argv += ["--calibration-seeds", _arg(opts["calibration_seeds"])]
    if candidates is not None:
        opts["candidates"] = _criteria_list(candidates)
        argv += ["--candidates", ",".join(opts["candidates"])]
    if threads is not None:
        opts["threads"] = _int("threads", threads)
        argv += ["--threads", _arg(opts["threads"])]
    if yes:
        opts["yes"] = True
        argv += ["--yes"]
    with _OutDir(out, "rockfit_diagnosis_") as dir_:
        argv += ["--out", dir_]
        data = json.loads(_rockfit.diagnose(os.fspath(lab), dir_, command=argv,
                                            progress=_progress(progress), **opts))
    data["out"] = None if out is None else dir_
    return Diagnosis(data)
