"""Type stubs of the native module (the public API, typed in ``rockfit/__init__.py``,
wraps it). Every function answers JSON text; long runs release the GIL."""

from os import PathLike
from typing import Callable, Optional, Sequence, Tuple, Union

_Path = Union[str, PathLike[str]]
_Progress = Optional[Callable[[str, int, int], object]]

__version__: str

def table4() -> str: ...
def params_parse(file: str, text: str) -> str: ...
def params_read(path: _Path) -> str: ...
def params_hash(json: str) -> str: ...
def simulate(
    test: str,
    seed: int,
    sigma3_mpa: Optional[float] = None,
    sigma2_mpa: Optional[float] = None,
    resolution: Optional[float] = None,
    size_mm: Optional[float] = None,
    radius_ratio: Optional[float] = None,
    strain_per_step: Optional[float] = None,
    density_scale: Optional[float] = None,
    max_strain: Optional[float] = None,
    stop_fraction: Optional[float] = None,
    fast_elastic: Optional[float] = None,
    mid_rate: Optional[float] = None,
    seat_mpa: Optional[float] = None,
    threads: Optional[int] = None,
    cache: Optional[_Path] = None,
    params: Optional[_Path] = None,
    yes: bool = False,
    progress: _Progress = None,
) -> Tuple[str, str, str]: ...
def read_lab(path: _Path) -> str: ...
def calibrate(
    lab: _Path,
    out: _Path,
    resolution: float,
    seeds: int,
    seed: int,
    tolerance: float,
    max_iters: int,
    polish_iters: int,
    sample_cache: _Path,
    command: Sequence[str],
    model: Optional[str] = None,
    strain_per_step: Optional[float] = None,
    threads: Optional[int] = None,
    fresh: bool = False,
    start: Optional[_Path] = None,
    yes: bool = False,
    progress: _Progress = None,
) -> str: ...
def diagnose(
    lab: _Path,
    out: _Path,
    seed: int,
    select: str,
    max_iters: int,
    polish_iters: int,
    sample_cache: _Path,
    command: Sequence[str],
    calibration: Optional[_Path] = None,
    resolution: Optional[float] = None,
    seeds: Optional[int] = None,
    calibration_seeds: Optional[int] = None,
    candidates: Optional[Sequence[str]] = None,
    threads: Optional[int] = None,
    yes: bool = False,
    progress: _Progress = None,
) -> str: ...
def fit(
    path: Optional[_Path],
    triples: Optional[Sequence[Tuple[float, float, float]]],
    criteria: Sequence[str],
    grid: int,
    sigma2_below_sigma3: str,
) -> str: ...
def stability(
    path: Optional[_Path],
    triples: Optional[Sequence[Tuple[float, float, float]]],
    criteria: Sequence[str],
    grid: int,
    sigma2_below_sigma3: str,
    limited_lowest: Optional[int],
    k_folds: int,
    bootstrap: int,
    leave_one_out: bool,
    seed: int,
    progress: _Progress = None,
) -> str: ...
def criteria() -> list[Tuple[str, str]]: ...
def predict(model: str, sigma2_mpa: Sequence[float], sigma3_mpa: Sequence[float]) -> list[float]: ...
