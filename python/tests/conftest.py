"""Shared fixtures: the checkout's paths and the built `rockfit` command (for the
CLI-equality tests)."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
GAA_LAB = REPO / "lab_data" / "gaa.csv"
GAA_CALIBRATION = REPO / "reports" / "calibration" / "gaa"
# a committed virtual σ3, σ2, σ1 table (the GAA true-triaxial campaign)
GAA_STRENGTHS = REPO / "reports" / "true_triaxial" / "gaa" / "strengths.csv"


def _cli_path() -> Path:
    if os.environ.get("ROCKFIT_CLI"):
        return Path(os.environ["ROCKFIT_CLI"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "rockfit"


@pytest.fixture(scope="session")
def cli() -> Path:
    """The release `rockfit` binary of this checkout (ROCKFIT_CLI, else the cargo target
    folder of CARGO_TARGET_DIR or target/); a missing one fails the test (build it first:
    `cargo build --release`), since the equality with the command is what it checks."""
    exe = _cli_path()
    if not exe.exists():
        pytest.fail(f"no rockfit binary at {exe}: run `cargo build --release` (or set ROCKFIT_CLI)")
    return exe
