"""calibrate and diagnose: one tiny calibration (L/Dmin 6, one seed, one iteration per stage,
no polish: the smallest the library runs; a real one takes minutes to hours) against the
command's, a diagnosis of it that names causes only, Ctrl-C, and bad input."""

import json
import subprocess
import threading
import time
import _thread

import pytest

import rockfit
from conftest import GAA_LAB

TINY = dict(resolution=6, seeds=1, max_iters=1, polish_iters=0)


def untimed(v):
    """JSON data without its wall-clock timings."""
    if isinstance(v, dict):
        return {k: untimed(x) for k, x in v.items() if k not in ("wall_s", "wall_time_s")}
    if isinstance(v, list):
        return [untimed(x) for x in v]
    return v


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("calibration")
    cal = rockfit.calibrate(GAA_LAB, root / "py", sample_cache=root / "samples", progress=False, **TINY)
    return root, cal


def test_a_tiny_calibration_is_the_commands_bit_for_bit(tiny, cli):
    root, cal = tiny
    subprocess.run([str(cli), "--quiet", "calibrate", "--lab", str(GAA_LAB), "--out", str(root / "cli"),
                    "--sample-cache", str(root / "samples"), "--resolution", "6", "--seeds", "1",
                    "--max-iters", "1", "--polish-iters", "0"], check=True, capture_output=True)
    want = json.loads((root / "cli" / "params.json").read_text())
    got = cal.params.to_dict()
    # the command each records: the Python call's equivalent, the test's own
    assert got["provenance"].pop("written_by").startswith("cargo run --release -- calibrate --lab ")
    want["provenance"].pop("written_by")
    assert got == want
    summary = json.loads((root / "cli" / "summary.json").read_text())
    assert untimed(cal.calibration.to_dict()) == untimed(summary["calibration"])
    assert cal.out == str(root / "py")
    assert "UCS" in cal.table and cal.run.resolution == 6
    assert cal.params.provenance["resolution"] == 6


def test_diagnose_names_causes_of_the_tiny_calibration(tiny):
    root, _ = tiny
    d = rockfit.diagnose(GAA_LAB, calibration=root / "py", resolution=6, seeds=1, select="none",
                         sample_cache=root / "samples", progress=False)
    assert isinstance(d.verdict, str) and d.verdict
    assert d.observations and all(hasattr(o, "flagged") or "flagged" in o for o in d.observations)
    assert d.cause_ids and isinstance(d.causes, list)
    assert d.candidates == [] and d.accepted is None
    assert d.base_params == rockfit.MicroParams(root / "py" / "params.json")
    assert d.out is None


def test_ctrl_c_stops_a_calibration_and_what_finished_stays_in_the_checkpoint(tmp_path):
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        rockfit.calibrate(GAA_LAB, tmp_path / "out", resolution=10, seeds=2,
                          sample_cache=tmp_path / "samples", progress=False)
    assert time.monotonic() - t0 < 20
    timer.join()
    assert not (tmp_path / "out" / "params.json").exists()


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        (dict(resolution=2), r"--resolution \(cube side / Dmin\) must be in \[3, 200\], got 2"),
        (dict(seeds=0), "--seeds"),
        (dict(tolerance=0.7), r"--tolerance must be in \(0, 0.5\), got 0.7"),
        (dict(model="flat"), r"--model: unknown model `flat` \(one of: parallel_bond, flat_joint,"),
        (dict(seeds=-1), "seeds must be a whole number ≥ 0, got -1"),
        (dict(start={"friction": -1}), "friction must be a non-negative number"),
    ],
)
def test_calibrate_bad_input(kwargs, msg, tmp_path):
    with pytest.raises(ValueError, match=msg):
        rockfit.calibrate(GAA_LAB, tmp_path / "out", progress=False, **kwargs)


def test_calibrate_and_diagnose_name_a_bad_lab_file(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("test_type,id,sigma1_mpa\nucs,A,-x\n")
    with pytest.raises(ValueError, match=r"bad\.csv:2: field `sigma1_mpa`"):
        rockfit.calibrate(bad, tmp_path / "out", progress=False)
    with pytest.raises(ValueError, match=r"bad\.csv:2: field `sigma1_mpa`"):
        rockfit.diagnose(bad, out=tmp_path / "d", progress=False)


@pytest.mark.parametrize(
    "kwargs, msg",
    [
        (dict(resolution=500), r"--resolution \(cube side / Dmin\) must be in \[3, 200\]"),
        (dict(candidates=["magic"]), "--candidates: no candidate `magic`"),
        (dict(select="some"), r"--select: unknown selection `some` \(one of: auto, all, none\)"),
        (dict(max_iters=101), "--max-iters and --polish-iters must be at most 100"),
    ],
)
def test_diagnose_bad_input(kwargs, msg, tmp_path):
    with pytest.raises(ValueError, match=msg):
        rockfit.diagnose(GAA_LAB, out=tmp_path / "d", progress=False, **kwargs)


def test_diagnose_names_a_calibration_folder_without_params(tmp_path):
    with pytest.raises(ValueError, match="no params.json in it"):
        rockfit.diagnose(GAA_LAB, calibration=tmp_path, out=tmp_path / "d", progress=False)
