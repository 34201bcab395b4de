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
def simulate(argv: Sequence[str], progress: _Progress = None) -> Tuple[str, str, str]: ...
def read_lab(path: _Path) -> str: ...
def calibrate(argv: Sequence[str], progress: _Progress = None) -> str: ...
def diagnose(argv: Sequence[str], progress: _Progress = None) -> str: ...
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
    limited_lowest: int,
    k_folds: int,
    bootstrap: int,
    leave_one_out: bool,
    seed: int,
    progress: _Progress = None,
) -> str: ...
def criteria() -> list[Tuple[str, str]]: ...
def predict(model: str, sigma2_mpa: Sequence[float], sigma3_mpa: Sequence[float]) -> list[float]: ...
